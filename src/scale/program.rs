//! The machine-unit program of a diagram, compiled: what `seda scale`,
//! `seda run --machine-units` and the demo run.

use super::{ScaleError, ScaleReport, scale};
use crate::diagram::schema::DiagramFile;
use crate::engine::Program;
use std::path::Path;

/// Scale `file` (with its pots at the values to use, see
/// [`crate::pots::apply_to_file`]) for time scale `time_scale`, and compile
/// the machine-unit diagram: (compiled program, report, machine diagram).
pub fn machine_program(
    file: &DiagramFile,
    time_scale: f64,
) -> Result<(Program, ScaleReport, DiagramFile), ScaleError> {
    let (report, machine) = scale(file, time_scale)?;
    let compiled = crate::diagram::compile_parsed(Path::new("<machine program>"), "", &machine)
        .map_err(|d| ScaleError::Diagram(d.to_string()))?;
    Ok((compiled.program, report, machine))
}

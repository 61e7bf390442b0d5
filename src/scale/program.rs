//! The machine-unit program of a diagram, compiled: what `seda scale`,
//! `seda run --machine-units` and the demo run (Hallberg App. 5: ±100 V
//! machine units, computer time β × real time). Owns [`machine_program`]
//! and the summaries of the scaling and of the overload check.

use super::{ScaleError, ScaleReport, scale};
use crate::engine::Program;
use crate::model::Diagram;
use std::path::Path;

/// Scale `file` (with its pots at the values to use, see
/// [`crate::pots::apply_to_file`]) for time scale `time_scale`, and compile
/// the machine-unit diagram: (compiled program, report, machine diagram).
pub fn machine_program(
    file: &Diagram,
    time_scale: f64,
) -> Result<(Program, ScaleReport, Diagram), ScaleError> {
    let (report, machine) = scale(file, time_scale)?;
    let compiled = crate::diagram::compile_parsed(Path::new("<machine program>"), "", &machine)
        .map_err(|d| ScaleError::Diagram(d.to_string()))?;
    Ok((compiled.program, report, machine))
}

/// The pot-setting list `seda scale` prints (`Display`; the JSON is the
/// [`ScaleReport`]'s own): diagram title, counts, one line per pot.
#[derive(Debug, Clone)]
pub struct ScaleSummary<'a> {
    /// The diagram's name.
    pub title: &'a str,
    /// Computer time per real time.
    pub time_scale: f64,
    /// The scaling.
    pub report: &'a ScaleReport,
}

impl std::fmt::Display for ScaleSummary<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = self.report;
        write!(
            f,
            "{}: {} pots, {} function generators, {} sign reversers, time scale {}",
            self.title,
            r.pots.len(),
            r.functions.len(),
            r.inverters,
            self.time_scale
        )?;
        for p in &r.pots {
            write!(
                f,
                "\n  {} {:<10} setting {:.4} gain {:>2}{}{}  ({}: {:+.5})",
                p.number,
                p.block,
                p.setting,
                p.gain,
                if p.inverter { " inv." } else { "" },
                if p.realisable { "" } else { "  CANNOT BE SET" },
                p.realises,
                p.coefficient
            )?;
        }
        for w in &r.rescaled {
            write!(f, "\n  rescaled: {w}")?;
        }
        Ok(())
    }
}

/// An overload check (`seda scale`, `seda run --overload-check`): the
/// amplifiers that leave ±100 V (`Display`) and those that use little of
/// their range ([`OverloadSummary::warnings`]).
#[derive(Debug, Clone)]
pub struct OverloadSummary {
    /// Amplifiers beyond ±100 V.
    pub over: Vec<super::Overload>,
    /// Amplifiers that never exceed the low limit.
    pub low: Vec<super::Overload>,
}

impl OverloadSummary {
    /// Check the machine-unit diagram `machine` (see [`super::overload_check`]):
    /// amplifiers under 5 V count as low.
    pub fn check(machine: &Diagram, time_scale: f64) -> Result<Self, ScaleError> {
        let (over, low) = super::overload_check(machine, time_scale, 5.0)?;
        Ok(OverloadSummary { over, low })
    }

    /// One warning per amplifier that uses little of its range.
    pub fn warnings(&self) -> Vec<String> {
        self.low
            .iter()
            .map(|o| format!(
                "amplifier `{}` never exceeds {:.2} V: it uses little of its range, which costs accuracy on a real machine",
                o.block, o.peak_volts
            ))
            .collect()
    }
}

impl std::fmt::Display for OverloadSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut lines = Vec::new();
        if self.over.is_empty() {
            lines.push("overload check: every amplifier stays within ±100 V".to_string());
        }
        for o in &self.over {
            lines.push(format!(
                "OVERLOAD: amplifier `{}` leaves ±100 V at t = {:.4} s (real time), peak {:.1} V",
                o.block,
                o.first_time.unwrap_or(0.0),
                o.peak_volts
            ));
        }
        write!(f, "{}", lines.join("\n"))
    }
}

//! `seda draw`: the wiring diagram with the analog symbols (SVG), as in
//! Hallberg's Figs. 30–31 ([`seda::plot::wiring_svg`]).

use super::{Failure, diagram_files, load};
use clap::Args;
use seda::output::OutputSet;
use std::path::PathBuf;

#[derive(Args)]
pub struct DrawArgs {
    /// The wiring diagram (YAML), e.g. diagrams/hallberg_complete.yaml.
    diagram: PathBuf,
    /// Write the wiring drawing (SVG) here; `--out` is the old name of this flag.
    #[arg(long = "plot", alias = "out", value_name = "FILE.svg")]
    out: PathBuf,
}

pub fn draw(a: &DrawArgs) -> Result<(), Failure> {
    let mut outputs = OutputSet::new();
    outputs.inputs(&diagram_files(&a.diagram));
    outputs.declare(&a.out)?;
    let program = load(&a.diagram)?;
    let file = seda::diagram::load_flat(&a.diagram)?;
    let svg = seda::plot::charts::wiring(&program, &file);
    outputs.stage(&a.out, svg.as_bytes())?;
    outputs.commit()?;
    out!("{} → {}", a.diagram.display(), a.out.display());
    Ok(())
}

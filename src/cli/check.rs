//! `seda check`: validate a diagram and describe what it compiles to
//! (blocks, states, pots, operations, the algebraic loops and how each is
//! solved), or print its positioned errors and exit 2.

use super::{Failure, PotArgs, load};
use clap::Args;
use seda::Machine;
use std::path::PathBuf;

#[derive(Args)]
pub struct CheckArgs {
    /// The wiring diagram (YAML), e.g. diagrams/hallberg_complete.yaml.
    diagram: PathBuf,
    #[command(flatten)]
    pots: PotArgs,
    /// Print the compiled program's summary as JSON (blocks, states, pots with values and units, loops, recorder channels; docs/json.md).
    #[arg(long)]
    json: bool,
}

pub fn check(a: &CheckArgs) -> Result<(), Failure> {
    let program = load(&a.diagram)?;
    let values = seda::pots::values(&program, &a.pots.sources(), &[])?;
    Machine::new(&program, values.clone())?;
    if a.json {
        let r = seda::run::CheckReport::new(&a.diagram, &program, &values);
        super::print_document(seda::json::schema::CHECK, r.units(&program), &r, &[], false);
        return Ok(());
    }
    let summary = seda::run::ProgramSummary {
        path: &a.diagram,
        program: &program,
    };
    out!("{summary}");
    Ok(())
}

//! `seda check`: validate a diagram and describe what it compiles to.

use super::{Failure, PotArgs, load};
use clap::Args;
use seda::Machine;
use std::path::PathBuf;

#[derive(Args)]
pub struct CheckArgs {
    diagram: PathBuf,
    #[command(flatten)]
    pots: PotArgs,
}

pub fn check(a: &CheckArgs) -> Result<(), Failure> {
    let program = load(&a.diagram)?;
    let values = seda::pots::values(&program, &a.pots.sources(), &[])?;
    Machine::new(&program, values)?;
    let n_loops = program.loops.len();
    out!(
        "{}: ok — {} blocks, {} states, {} pots, {} operations, {} algebraic loop{}",
        a.diagram.display(),
        program.blocks.len(),
        program.states.len(),
        program.pots.len(),
        program.ops.len(),
        n_loops,
        if n_loops == 1 { "" } else { "s" }
    );
    for lp in &program.loops {
        let names: Vec<String> = lp.members.iter().map(|&s| program.slot_name(s)).collect();
        let tears: Vec<String> = lp.tears.iter().map(|&s| program.slot_name(s)).collect();
        out!(
            "  loop [{}] torn at [{}], solved {}",
            names.join(", "),
            tears.join(", "),
            if lp.linear {
                "by a linear solve"
            } else {
                "by Newton iteration"
            }
        );
    }
    let channels: Vec<String> = program
        .channels
        .iter()
        .map(|c| format!("{} [{}]", c.name, c.unit))
        .collect();
    out!("  recorder: {}", channels.join(", "));
    Ok(())
}

//! `seda demo`: the end-to-end demonstration ([`seda::demo::run`]): every
//! shipped diagram run, fitted, diagnosed, scaled and drawn, and the strip
//! theory, written to the pictures folder in one transaction.

use super::Failure;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct DemoArgs {
    /// Folder of the shipped diagrams.
    #[arg(long, default_value = "diagrams")]
    diagrams: PathBuf,
    /// Where the pictures go.
    #[arg(long, default_value = "plots")]
    plots: PathBuf,
    /// Folder of the shipped model-test data.
    #[arg(long, default_value = "tests/data")]
    data: PathBuf,
}

pub fn demo(a: &DemoArgs) -> Result<(), Failure> {
    let paths = seda::demo::DemoPaths::new(&a.diagrams, &a.plots, &a.data);
    let summary = seda::demo::run(&paths, &|m: &str| eprintln!("diagnose: {m}"))?;
    for l in &summary.lines {
        out!("{l}");
    }
    Ok(())
}

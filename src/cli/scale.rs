//! `seda scale`: the diagram scaled for the analog machine — ±100 V, time
//! scale, the pot-setting sheet, the machine-unit diagram and its run
//! (Hallberg App. 5; [`seda::scale`]).

use super::{Failure, PotArgs, diagram_files, load};
use clap::Args;
use seda::engine::{self, Machine, Program};
use seda::model::Diagram;
use seda::output::OutputSet;
use seda::scale::{OverloadSummary, ScaleReport, ScaleSummary};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct ScaleArgs {
    /// The wiring diagram (YAML), e.g. diagrams/hallberg_complete.yaml.
    diagram: PathBuf,
    #[command(flatten)]
    pots: PotArgs,
    /// Computer time per real time (Hallberg's SEDA ran 5 × slower).
    #[arg(long, default_value_t = 5.0)]
    time_scale: f64,
    /// Write the machine-unit run as a recorder picture (SVG; ±100 V lanes, computer time).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Write the pot-setting sheet (Markdown).
    #[arg(long, value_name = "FILE.md")]
    sheet: Option<PathBuf>,
    /// Write the machine-unit diagram (YAML; runs with `seda run`).
    #[arg(long, value_name = "FILE.yaml")]
    out: Option<PathBuf>,
    /// Print the scaling as JSON on stdout instead of text (signal maxima and scale factors, pot settings, sign reversers).
    #[arg(long)]
    json: bool,
}

/// The machine-unit program of `diagram` with its pots set from `pots`.
pub(super) fn machine_program(
    diagram: &Path,
    pots: &PotArgs,
    time_scale: f64,
) -> Result<(Program, ScaleReport, Diagram), Failure> {
    super::positive(
        "--time-scale",
        time_scale,
        "the computer time per real time",
    )?;
    let program = load(diagram)?;
    let values = seda::pots::values(&program, &pots.sources(), &[])?;
    // Bind the pots to the program read from the files first: a singular
    // loop is then reported at its blocks' positions in those files (the
    // machine-unit diagram below is compiled from memory, without them).
    Machine::new(&program, values.clone())?;
    let mut file = seda::diagram::load_flat(diagram)?;
    seda::pots::apply_to_file(&mut file, &program, &values);
    Ok(seda::scale::machine_program(&file, time_scale)?)
}

/// Print an overload check (`seda scale`, `seda run --overload-check`).
pub(super) fn print_overloads(o: &OverloadSummary) {
    out!("{o}");
    for w in o.warnings() {
        eprintln!("warning: {w}");
    }
}

pub fn scale(a: &ScaleArgs) -> Result<(), Failure> {
    let mut outputs = OutputSet::new();
    outputs
        .inputs(&diagram_files(&a.diagram))
        .inputs(&a.pots.pots);
    outputs.declare_all(a.out.iter().chain(&a.sheet).chain(&a.plot))?;
    let (program, report, machine) = machine_program(&a.diagram, &a.pots, a.time_scale)?;
    let title = seda::diagram::load(&a.diagram)?.program.name;
    if let Some(out) = &a.out {
        let y = seda::model::yaml::write(
            &machine,
            &[format!(
                "Machine-unit program of {} (±100 V, computer time {} × real time), written by seda scale.",
                a.diagram.display(),
                a.time_scale
            )],
            &[],
        );
        outputs.stage(out, y.as_bytes())?;
    }
    if let Some(sheet) = &a.sheet {
        outputs.stage(
            sheet,
            seda::scale::sheet_markdown(&title, &report).as_bytes(),
        )?;
    }
    if let Some(plot) = &a.plot {
        let mut m = Machine::new(&program, program.pot_values(&[]))?;
        let x0 = m.initial_state();
        let trace = engine::simulate(&mut m, &x0, &program.run)?;
        let svg = seda::plot::charts::machine_svg(&trace, &title, a.time_scale, &report)
            .map_err(Failure::classified)?;
        outputs.stage(plot, svg.as_bytes())?;
    }
    let overloads = if a.json {
        None
    } else {
        Some(OverloadSummary::check(&machine, a.time_scale)?)
    };
    outputs.commit()?;
    if a.json {
        super::print_document(
            seda::json::schema::SCALE,
            seda::json::units([
                ("time_scale", "1 (computer time τ = time_scale · t, in s)"),
                ("signals[].max", "the block's physical unit"),
                ("signals[].k", "V per physical unit"),
                ("signals[].peak_volts", "V"),
                ("pots[].coefficient", "1 (machine units)"),
                ("pots[].setting", "1 (pot fraction in [0, 1])"),
                ("pots[].gain", "1"),
            ]),
            &report,
            &[],
            false,
        );
        return Ok(());
    }
    let summary = ScaleSummary {
        title: &title,
        time_scale: a.time_scale,
        report: &report,
    };
    out!("{summary}");
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(o) = &overloads {
        print_overloads(o);
    }
    Ok(())
}

//! `seda diagnose`: find the physics a diagram leaves out — fit, locate
//! the mismatch, try candidates, select by evidence ([`seda::diagnose`]).

use super::{Failure, PotArgs, RecordArgs, diagram_files, load, selection, usage};
use clap::Args;
use seda::diagnose::{DiagnoseOptions, DiagnoseReport};
use seda::output::OutputSet;
use seda::record::Record;
use std::path::{Path, PathBuf};

/// The most worker threads `--threads` may ask for.
const MAX_THREADS: usize = 256;

#[derive(Args)]
pub struct DiagnoseArgs {
    diagram: PathBuf,
    /// A free-decay record (CSV; repeatable).
    #[arg(long = "record", required = true)]
    records: Vec<PathBuf>,
    /// Pots of the diagram as given to tune (default: its inertia, damping and coupling pots).
    #[arg(long, value_delimiter = ',')]
    tune: Vec<String>,
    #[command(flatten)]
    pots: PotArgs,
    #[command(flatten)]
    rec: RecordArgs,
    /// RK4 step for the fits (s); the diagram's by default.
    #[arg(long)]
    dt: Option<f64>,
    /// Worker threads for trying candidates (default: the machine's cores, at most 4).
    #[arg(long)]
    threads: Option<usize>,
    /// Write the patched diagram (runs with `seda run`, fitted pots included).
    #[arg(long, value_name = "FILE.yaml")]
    out: Option<PathBuf>,
    /// Write the records against the diagram as given and as patched, with residual lanes (SVG).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

/// Where `--plot FILE.svg` puts the decay curves: `FILE_decay.svg`.
fn decay_path(plot: &Path) -> PathBuf {
    let stem = plot
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    plot.with_file_name(format!("{stem}_decay.svg"))
}

pub fn diagnose(a: &DiagnoseArgs) -> Result<(), Failure> {
    let mut outputs = OutputSet::new();
    outputs
        .inputs(&diagram_files(&a.diagram))
        .inputs(&a.records)
        .inputs(&a.pots.pots);
    outputs.declare_all(a.out.iter().chain(&a.plot))?;
    if let Some(plot) = &a.plot {
        outputs.declare(&decay_path(plot))?;
    }
    let dt = super::step(a.dt)?;
    if let Some(t) = a.threads
        && t > MAX_THREADS
    {
        return Err(usage(format!(
            "--threads {t}: give at most {MAX_THREADS} worker threads"
        )));
    }
    let tune = super::tune_list(&a.tune)?;
    let program = load(&a.diagram)?;
    let mut file = seda::diagram::load_flat(&a.diagram)?;
    // --pots / --set change the diagram's start values
    let values = seda::pots::values(&program, &a.pots.sources(), &[])?;
    seda::pots::apply_to_file(&mut file, &program, &values);
    let sel = selection(&a.rec)?;
    let wanted: Vec<String> = program.channels.iter().map(|c| c.name.clone()).collect();
    let required: Vec<String> = sel.map.iter().map(|(c, _)| c.clone()).collect();
    let mut records = Vec::new();
    for path in &a.records {
        records.push(Record::load(path)?.select(&wanted, &required, &sel)?);
    }
    let mut options = DiagnoseOptions {
        tune,
        dt,
        ..DiagnoseOptions::default()
    };
    if let Some(t) = a.threads {
        options.threads = t.max(1);
    }
    let quiet = a.json;
    let progress = move |m: &str| {
        if !quiet || std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            eprintln!("diagnose: {m}");
        }
    };
    // TODO(merge): `?` once the `hostile` branch's Classify for DiagnoseError lands.
    let r = seda::diagnose::diagnose(&file, &records, &options, &progress)
        .map_err(Failure::input)?;
    let names: Vec<String> = a.records.iter().map(|p| p.display().to_string()).collect();
    if let Some(out) = &a.out {
        let mut header = vec![
            format!(
                "Patched by seda diagnose from {} against {}.",
                a.diagram.display(),
                names.join(", ")
            ),
            "Every pot holds its fitted value; the blocks seda added are marked `seda diagnose:`."
                .to_string(),
        ];
        if r.nothing_missing {
            header.push(
                "Nothing was found missing: this is the diagram as given, with fitted pots.".into(),
            );
        }
        for f in r.findings.iter().filter(|f| f.accepted) {
            header.push(format!(
                "Added {} in the {} equation: ΔBIC {:+.1}.",
                f.physics, f.equation, f.delta_bic
            ));
        }
        let y = seda::diagram::emit::to_yaml(&r.patched, &header, &r.notes);
        outputs.stage(out, y.as_bytes())?;
    }
    if let Some(plot) = &a.plot {
        let pictures = seda::plot::charts::diagnosis_svgs(
            &program,
            &r,
            &records,
            dt.unwrap_or(program.run.dt),
            &names,
        )?;
        outputs.stage(plot, pictures.chart.as_bytes())?;
        if let Some(d) = &pictures.decay {
            outputs.stage(&decay_path(plot), d.as_bytes())?;
        }
    }
    outputs.commit()?;
    if a.json {
        let j = serde_json::json!({
            "noise": r.noise.iter().map(|c| serde_json::json!({"record": names.get(c.record), "channel": c.channel, "noise": c.noise})).collect::<Vec<_>>(),
            "baseline": r.baseline,
            "signatures": r.signatures,
            "findings": r.findings,
            "final": r.final_fit,
            "nothing_missing": r.nothing_missing,
            "fits": r.fits,
            "wall_time_s": r.wall_time_s,
        });
        super::print_json(&j);
        return Ok(());
    }
    print_text(&program.name, &names, &r);
    Ok(())
}

fn print_text(name: &str, names: &[String], r: &DiagnoseReport) {
    let record = |i: usize| names.get(i).map(String::as_str).unwrap_or("?");
    out!(
        "{} against {}: {} samples, {} fits in {:.1} s",
        name,
        names.join(", "),
        r.samples,
        r.fits,
        r.wall_time_s
    );
    out!(
        "The diagram as given, fitted (χ² {:.1}, BIC {:.1}):",
        r.baseline.chi2,
        r.baseline.bic
    );
    for c in &r.baseline.rms {
        out!(
            "  {} {:<8} RMS {:.3e} against noise {:.3e} ({:.2}×)",
            record(c.record),
            c.channel,
            c.rms,
            c.noise,
            c.rms / c.noise.max(1e-300)
        );
    }
    out!("Where the solution misses the records:");
    for s in &r.signatures {
        out!("  - {s}");
    }
    let accepted: Vec<_> = r.findings.iter().filter(|f| f.accepted).collect();
    if accepted.is_empty() {
        out!(
            "Nothing is missing: no candidate improves the fit beyond what its extra pots explain and also predicts the held-out halves better."
        );
    }
    for (k, f) in accepted.iter().enumerate() {
        out!(
            "Finding {}: {} in the {} equation",
            k + 1,
            f.physics,
            f.equation
        );
        out!("  {}", f.explanation);
        for (i, p) in f.pots.iter().enumerate() {
            if let (Some(v), Some(e)) = (f.values.get(i), f.stderr.get(i)) {
                out!("  {p} = {v:.5e} ± {e:.2e}");
            }
        }
        for (b, af) in f.rms_before.iter().zip(&f.rms_after) {
            out!(
                "  {} {:<8} RMS {:.3e} → {:.3e} (noise {:.3e})",
                record(b.record),
                b.channel,
                b.rms,
                af.rms,
                b.noise
            );
        }
        if let Some(v) = &f.validation {
            out!(
                "  evidence: ΔBIC {:+.1}; held-out second halves χ² {:.1} → {:.1}",
                f.delta_bic,
                v.chi2_without,
                v.chi2_with
            );
        }
    }
    out!("Other candidates:");
    for f in r.findings.iter().filter(|f| !f.accepted) {
        out!(
            "  {:<30} {:<6} round {}: {}",
            f.physics,
            f.equation,
            f.round,
            f.verdict
        );
    }
    out!(
        "Final: χ² {:.1}, BIC {:.1}",
        r.final_fit.chi2,
        r.final_fit.bic
    );
}

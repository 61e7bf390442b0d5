//! `seda decay`: decay-curve analysis of a record — extremes, Δ against
//! x_m, damping ([`seda::fit::decay`]): Hallberg Fig. 10, ITTC
//! 7.5-02-07-04.5 §3.3 eq. 3.12–3.17 (decay coefficients a, b, c, B1–B3,
//! equivalent damping, Bertin's N). Text, JSON (`--json`) or SVG (`--plot`).

use super::{Failure, RecordArgs, usage};
use clap::Args;
use seda::error::Classify;
use seda::fit::decay::{DecayOptions, analyse};
use seda::output::OutputSet;
use seda::record::Record;
use std::path::PathBuf;

#[derive(Args)]
pub struct DecayArgs {
    /// The free-decay record (CSV or .mat: a time column t or time, one column per channel); FILE:from=0.4,to=12,unit=phi=deg,… sets its options here too.
    #[arg(value_name = "RECORD[:OPTIONS]")]
    record: PathBuf,
    /// The column to analyse (after --map).
    #[arg(long)]
    channel: String,
    #[command(flatten)]
    rec: RecordArgs,
    /// Fit the cubic decay coefficient c too.
    #[arg(long)]
    cubic: bool,
    /// Restoring coefficient C > 0 (e.g. 1697 kp/m for Hallberg's heave): gives B1, B2, B3.
    #[arg(long)]
    restoring: Option<f64>,
    /// The channel is an angle in rad (Bertin's N); automatic for phi, theta, psi and --unit deg/rad.
    #[arg(long)]
    angle: bool,
    /// Write the decay curve (SVG): Δ/x_m against the mean amplitude x_m with the fitted line, and the half period against x_m.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Print the analysis as JSON on stdout instead of text (extremes, Δ/x_m points, a, b, c with standard errors, damping coefficients).
    #[arg(long)]
    json: bool,
}

pub fn decay(a: &DecayArgs) -> Result<(), Failure> {
    let (path, sel) = super::record_specs(std::slice::from_ref(&a.record), &a.rec)?
        .pop()
        .ok_or_else(|| usage("give a record".into()))?;
    let mut outputs = OutputSet::new();
    outputs.input(&path);
    outputs.declare_all(&a.plot)?;
    let rec = Record::load_with(&path, &sel)?;
    let wanted = std::slice::from_ref(&a.channel);
    let trimmed = rec.select(wanted, wanted, &sel)?;
    if let Some(d) = rec.describe(wanted, &sel) {
        eprintln!("note: {d}");
    }
    let windows = super::report_windows(&sel, wanted, &[(path.clone(), rec.clone())]);
    let window_note = windows
        .first()
        .and_then(|w| w.as_ref())
        .map(|w| {
            format!(
                "; release {:.3} s: {}; end {:.3} s: {}",
                w.t_release, w.release_reason, w.t_end, w.end_reason
            )
        })
        .unwrap_or_default();
    let ch = &trimmed.channels[0];
    let conv = rec
        .index_of(&ch.column)
        .map(|i| rec.conversion(&a.channel, i, &sel))
        .transpose()?;
    let dimension = conv.as_ref().and_then(|c| c.dimension);
    let angle = a.angle
        || dimension == Some(seda::record::units::Dimension::Angle)
        || ["phi", "theta", "psi", "roll", "pitch"].contains(&a.channel.as_str());
    let unit = if angle {
        "rad"
    } else {
        conv.as_ref().map(|c| c.to).unwrap_or("")
    };
    if let Some(c) = a.restoring
        && !(c.is_finite() && c > 0.0)
    {
        return Err(usage(format!(
            "--restoring {c}: give the restoring coefficient as a positive number (C in I x'' + … + C x = 0)"
        )));
    }
    let o = DecayOptions {
        cubic: a.cubic,
        restoring: a.restoring,
        angle,
    };
    let r = analyse(&a.channel, unit, &ch.t, &ch.v, ch.noise, &o)
        .map_err(|e| Failure::new(e.kind(), format!("{}: {e}", path.display())))?;
    if let Some(plot) = &a.plot {
        let title = format!(
            "Decay of {} in {} (from t = {:.3} s{window_note})",
            a.channel,
            path.display(),
            trimmed.t0
        );
        let svg = seda::plot::decay_svg_string(&r, &title).map_err(Failure::classified)?;
        outputs.stage(plot, svg.as_bytes())?;
    }
    outputs.commit()?;
    if a.json {
        super::print_document(
            seda::json::schema::DECAY,
            r.units(),
            &DecayJson {
                record: seda::json::RecordRef {
                    index: Some(0),
                    path: Some(a.record.display().to_string()),
                },
                report: &r,
            },
            &[a.record.display().to_string()],
            false,
        );
    } else {
        let summary = seda::fit::summary::DecaySummary {
            record: path.display().to_string(),
            channel: a.channel.clone(),
            t0: trimmed.t0,
            unit: unit.to_string(),
            report: &r,
        };
        out!("{summary}");
    }
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

/// `seda decay --json`: the record analysed and the report.
#[derive(serde::Serialize)]
struct DecayJson<'a> {
    record: seda::json::RecordRef,
    #[serde(flatten)]
    report: &'a seda::fit::decay::DecayReport,
}

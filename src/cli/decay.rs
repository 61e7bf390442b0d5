//! `seda decay`: decay-curve analysis of a record — extremes, Δ against
//! x_m, damping ([`seda::fit::decay`]): Hallberg Fig. 10, ITTC
//! 7.5-02-07-04.5 §3.3 eq. 3.12–3.17 (decay coefficients a, b, c, B1–B3,
//! equivalent damping, Bertin's N). Text, JSON (`--json`) or SVG (`--plot`).

use super::{Failure, RecordArgs, selection, usage};
use clap::Args;
use seda::error::Classify;
use seda::fit::decay::{DecayOptions, analyse};
use seda::output::OutputSet;
use seda::record::Record;
use std::path::PathBuf;

#[derive(Args)]
pub struct DecayArgs {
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
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

pub fn decay(a: &DecayArgs) -> Result<(), Failure> {
    let mut outputs = OutputSet::new();
    outputs.input(&a.record);
    outputs.declare_all(&a.plot)?;
    let rec = Record::load(&a.record)?;
    let sel = selection(&a.rec)?;
    let trimmed = rec.select(
        std::slice::from_ref(&a.channel),
        std::slice::from_ref(&a.channel),
        &sel,
    )?;
    let windows = super::report_windows(
        &sel,
        std::slice::from_ref(&a.channel),
        &[(a.record.clone(), rec.clone())],
    );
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
    let unit_given = sel
        .units
        .iter()
        .find(|(c, _)| *c == a.channel)
        .map(|(_, u)| u.as_str());
    let angle = a.angle
        || matches!(unit_given, Some("deg" | "degree" | "degrees" | "rad"))
        || ["phi", "theta", "psi", "roll", "pitch"].contains(&a.channel.as_str());
    let unit = if angle {
        "rad"
    } else {
        unit_given
            .map(|u| if u == "mm" || u == "cm" { "m" } else { u })
            .unwrap_or("")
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
        .map_err(|e| Failure::new(e.kind(), format!("{}: {e}", a.record.display())))?;
    if let Some(plot) = &a.plot {
        let title = format!(
            "Decay of {} in {} (from t = {:.3} s{window_note})",
            a.channel,
            a.record.display(),
            trimmed.t0
        );
        let svg = seda::plot::decay_svg_string(&r, &title).map_err(Failure::classified)?;
        outputs.stage(plot, svg.as_bytes())?;
    }
    outputs.commit()?;
    if a.json {
        super::print_json(&r);
    } else {
        let summary = seda::fit::summary::DecaySummary {
            record: a.record.display().to_string(),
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

//! `seda decay`: decay-curve analysis of a record — extremes, Δ against
//! x_m, damping ([`seda::fit::decay`]).

use super::{Failure, RecordArgs, selection, usage};
use clap::Args;
use seda::fit::decay::{DecayOptions, DecayReport, analyse};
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
    // TODO(merge): the decay error's own kind once it classifies itself.
    let r = analyse(&a.channel, unit, &ch.t, &ch.v, ch.noise, &o)
        .map_err(|e| Failure::input(format!("{}: {e}", a.record.display())))?;
    if let Some(plot) = &a.plot {
        let title = format!(
            "Decay of {} in {} (from t = {:.3} s)",
            a.channel,
            a.record.display(),
            trimmed.t0
        );
        let svg = seda::plot::decay_svg_string(&r, &title).map_err(Failure::input)?;
        outputs.stage(plot, svg.as_bytes())?;
    }
    outputs.commit()?;
    if a.json {
        super::print_json(&r);
    } else {
        print_text(a, &r, trimmed.t0, unit);
    }
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

fn print_text(a: &DecayArgs, r: &DecayReport, t0: f64, unit: &str) {
    out!(
        "{} `{}` from t = {:.3} s: {} extremes above the noise (σ = {:.2e} {unit}), level {:.3e}, period {:.4} s (ω = {:.4} rad/s)",
        a.record.display(),
        a.channel,
        t0,
        r.extremes.len(),
        r.noise,
        r.level,
        r.period,
        r.omega
    );
    out!(
        "  Δ = a x_m + b x_m²{}: a = {:.5e} ± {:.1e}, b = {:.5e} ± {:.1e} /{unit}{}",
        if r.cubic { " + c x_m³" } else { "" },
        r.a,
        r.a_stderr,
        r.b,
        r.b_stderr,
        if r.cubic {
            format!(", c = {:.4e} ± {:.1e} /{unit}²", r.c, r.c_stderr)
        } else {
            String::new()
        }
    );
    out!(
        "  per unit inertia (ITTC 3.3): α = {:.5} 1/s, β = {:.5} /{unit}, γ = {:.4e}",
        r.per_inertia.alpha,
        r.per_inertia.beta,
        r.per_inertia.gamma
    );
    if let Some(c) = &r.coefficients {
        out!(
            "  with C = {}: B1 = {:.4e}, B2 = {:.4e}, B3 = {:.4e} (Hallberg's n1 = {:.4e}, n2 = {:.4e}), I = C/ω² = {:.4e}",
            c.restoring,
            c.b1,
            c.b2,
            c.b3,
            c.n1,
            c.n2,
            c.inertia
        );
    }
    for e in &r.equivalent {
        out!(
            "  at amplitude {:.4e} {unit}: equivalent α_e = {:.5} 1/s, ζ_e = {:.5}{}",
            e.amplitude,
            e.alpha_e,
            e.zeta_e,
            e.bertin_n
                .map(|n| format!(", Bertin's N = {n:.4} ({:.2}°)", e.amplitude.to_degrees()))
                .unwrap_or_default()
        );
    }
    out!(
        "  half period against amplitude: {:+.3e} ± {:.1e} s per {unit}",
        r.period_slope,
        r.period_slope_stderr
    );
}

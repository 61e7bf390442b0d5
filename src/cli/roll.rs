//! `seda roll`: roll damping by components (Ikeda's method, ITTC
//! 7.5-02-07-04.5 §2), [`seda::roll::damping`] per roll amplitude; the
//! report is a list of [`seda::roll::RollDamping`].

use super::{Failure, load_hull, positive, usage};
use clap::Args;
use seda::roll::{RollCondition, damping};
use std::path::PathBuf;

#[derive(Args)]
pub struct RollArgs {
    /// The hull file (diagrams/hulls/README.md); KG from its `kg`.
    hull: PathBuf,
    /// Roll amplitudes in DEGREES: one value, or FROM:TO:STEP inclusive (e.g. 5:15:1).
    #[arg(long, default_value = "10", value_name = "DEG|FROM:TO:STEP")]
    amplitude: String,
    /// Roll frequency ω (rad/s).
    #[arg(long)]
    omega: f64,
    /// Forward speed V (m/s); default the hull file's `speed`.
    #[arg(long)]
    speed: Option<f64>,
    /// Print the reports as JSON on stdout (SI: B44 in N·m·s/rad, φa in rad) instead of a table.
    #[arg(long)]
    json: bool,
}

fn amplitudes(s: &str) -> Result<Vec<f64>, Failure> {
    let nums: Option<Vec<f64>> = s.split(':').map(|p| p.trim().parse::<f64>().ok()).collect();
    let bad = || {
        usage(format!(
            "--amplitude `{s}`: give degrees, one value or FROM:TO:STEP (e.g. 5:15:1), all > 0"
        ))
    };
    let n = nums.ok_or_else(bad)?;
    let out: Vec<f64> = match n.as_slice() {
        [a] => vec![*a],
        [a, b, h] if *h > 0.0 && b >= a && (b - a) / h <= 10_000.0 => {
            let k = ((b - a) / h + 1e-9).floor() as usize;
            (0..=k).map(|i| a + i as f64 * h).collect()
        }
        _ => return Err(bad()),
    };
    if out
        .iter()
        .any(|a| !(a.is_finite() && *a > 0.0 && *a < 90.0))
    {
        return Err(bad());
    }
    Ok(out)
}

pub fn roll(a: &RollArgs) -> Result<(), Failure> {
    positive("--omega", a.omega, "the roll frequency in rad/s")?;
    if let Some(v) = a.speed
        && !(v.is_finite() && v >= 0.0)
    {
        return Err(usage(format!(
            "--speed {v}: give the forward speed in m/s, a finite number ≥ 0"
        )));
    }
    let amps = amplitudes(&a.amplitude)?;
    let hull = load_hull(&a.hull)?;
    let mut reports = Vec::with_capacity(amps.len());
    for deg in &amps {
        let mut cond = RollCondition::new(&hull, deg.to_radians(), a.omega);
        if let Some(v) = a.speed {
            cond.speed_m_s = v;
        }
        reports.push(damping(&hull, &cond).map_err(Failure::classified)?);
    }
    if a.json {
        let text = serde_json::to_string_pretty(&reports)
            .map_err(|e| Failure::new(seda::error::ErrorKind::Failed, e))?;
        println!("{text}");
        return Ok(());
    }
    let r0 = &reports[0];
    println!(
        "{}: roll damping by components (Ikeda, ITTC 7.5-02-07-04.5), ω = {} rad/s (ω̂ = {:.4}), V = {} m/s, KG = {} m, GM = {:.4} m",
        hull.name, a.omega, r0.omega_hat, r0.condition.speed_m_s, r0.condition.kg_m, r0.gm
    );
    println!("B̂ = B44/(ρ∇B²)·√(B/2g); B44 in N·m·s/rad");
    println!(
        "{:>6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>12} {:>8}",
        "φa °", "wave", "lift", "friction", "eddy", "BK", "B̂44", "B44", "B2", "N"
    );
    for (deg, r) in amps.iter().zip(&reports) {
        let h = &r.hat;
        println!(
            "{:>6.2} {:>9.5} {:>9.5} {:>9.5} {:>9.5} {:>9.5} {:>9.5} {:>10.4e} {:>12.4e} {:>8}",
            deg,
            h.wave,
            h.lift,
            h.friction,
            h.eddy,
            h.bilge_keel_normal + h.bilge_keel_hull + h.bilge_keel_lift,
            r.b44_hat,
            r.b44,
            r.b2,
            r.bertin_n
                .map(|n| format!("{n:.4}"))
                .unwrap_or_else(|| "-".into())
        );
    }
    let mut seen = std::collections::BTreeSet::new();
    for r in &reports {
        for w in &r.warnings {
            let at = w.x.map(|x| format!("x = {x} m: ")).unwrap_or_default();
            if seen.insert(format!("{at}{}", w.message)) {
                println!("warning: {at}{}", w.message);
            }
        }
    }
    Ok(())
}

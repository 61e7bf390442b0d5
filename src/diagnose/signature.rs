//! Where and how a fitted diagram misses its records, in words a test
//! engineer reads: which record, channel and time window the residual
//! exceeds the noise in; whether it grows with amplitude; its content at
//! zero (an offset), at the response frequency and its harmonics; its
//! correlation with the states of its own and the other degree of freedom;
//! and the decay curves of record and model.

use super::library::Dof;
use crate::engine::Program;
use crate::fit::decay::{DecayOptions, analyse};
use crate::fit::{FitReport, solution_at_records};
use crate::record::Trimmed;

use super::residual::pearson as corr;

fn derivative(t: &[f64], v: &[f64]) -> Vec<f64> {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            if b > a {
                (v[b] - v[a]) / (t[b] - t[a])
            } else {
                0.0
            }
        })
        .collect()
}

/// Share of the residual's power at 0 (offset), ω, 2ω, 3ω: a least-squares
/// fit of c0 + Σ a_k cos kωt + b_k sin kωt.
fn spectrum(t: &[f64], r: &[f64], w: f64) -> [f64; 4] {
    let basis = |t: f64| -> [f64; 7] {
        [
            1.0,
            (w * t).cos(),
            (w * t).sin(),
            (2.0 * w * t).cos(),
            (2.0 * w * t).sin(),
            (3.0 * w * t).cos(),
            (3.0 * w * t).sin(),
        ]
    };
    let a = nalgebra::DMatrix::from_fn(t.len(), 7, |i, j| basis(t[i])[j]);
    let y = nalgebra::DVector::from_column_slice(r);
    let Some(c) = (a.transpose() * &a).lu().solve(&(a.transpose() * &y)) else {
        return [0.0; 4];
    };
    let total: f64 = r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64;
    let p0 = c[0] * c[0];
    let pk = |k: usize| 0.5 * (c[2 * k - 1].powi(2) + c[2 * k].powi(2));
    let t = total.max(1e-300);
    [p0 / t, pk(1) / t, pk(2) / t, pk(3) / t]
}

/// The signature of the misfit of `report`'s solution against each record
/// channel, as lines of text for the diagnosis report: the residual's RMS
/// against the noise σ, where it is largest, its growth with amplitude,
/// harmonic content and state correlations, and the decay curves of record
/// and model (Hallberg Fig. 10, ITTC eq. 3.12). `dt` overrides the
/// diagram's step. Empty if the solution cannot be computed.
pub fn signatures(
    program: &Program,
    report: &FitReport,
    records: &[Trimmed],
    dofs: &[Dof],
    dt: Option<f64>,
) -> Vec<String> {
    let mut out = Vec::new();
    let dt = dt.unwrap_or(program.run.dt);
    let Ok(sol) = solution_at_records(program, report, records, dt) else {
        return out;
    };
    for (r, rec) in records.iter().enumerate() {
        let stem = rec
            .path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        for ch in &rec.channels {
            let Some(tc) = program.channels.iter().position(|c| c.name == ch.name) else {
                continue;
            };
            let model = &sol[r][tc];
            let res: Vec<f64> = model.iter().zip(&ch.v).map(|(m, d)| d - m).collect();
            let sigma = ch.noise.max(1e-300);
            let rms = (res.iter().map(|x| x * x).sum::<f64>() / res.len() as f64).sqrt();
            let ratio = rms / sigma;
            let head = format!("{stem} `{}`", ch.name);
            if ratio < 1.2 {
                out.push(format!(
                    "{head}: the residual is the noise (RMS {rms:.2e} = {ratio:.2} σ)"
                ));
                continue;
            }
            out.push(format!(
                "{head}: RMS of the residual {rms:.2e} = {ratio:.1} × the noise σ = {sigma:.2e}"
            ));
            // where: a moving RMS over about a period
            let (period, _) = crate::engine::crossing_period(&ch.t, model);
            let dts = (ch.t[ch.t.len() - 1] - ch.t[0]) / (ch.t.len() - 1) as f64;
            let win = period
                .map(|p| (p / dts).round() as usize)
                .unwrap_or(50)
                .max(5)
                .min(ch.t.len() / 2 + 1);
            let mov: Vec<f64> = (0..res.len())
                .map(|i| {
                    let (a, b) = (i.saturating_sub(win / 2), (i + win / 2 + 1).min(res.len()));
                    (res[a..b].iter().map(|x| x * x).sum::<f64>() / (b - a) as f64).sqrt()
                })
                .collect();
            let above: Vec<usize> = (0..mov.len()).filter(|&i| mov[i] > 2.0 * sigma).collect();
            if let (Some(&a), Some(&b)) = (above.first(), above.last()) {
                out.push(format!(
                    "{head}: the residual exceeds 2σ from t = {:.2} s to {:.2} s (of {:.2} s)",
                    ch.t[a],
                    ch.t[b],
                    ch.t[ch.t.len() - 1]
                ));
            }
            // amplitude dependence: the moving residual against the moving motion
            let mov_x: Vec<f64> = (0..model.len())
                .map(|i| {
                    let (a, b) = (
                        i.saturating_sub(win / 2),
                        (i + win / 2 + 1).min(model.len()),
                    );
                    (model[a..b].iter().map(|x| x * x).sum::<f64>() / (b - a) as f64).sqrt()
                })
                .collect();
            let ca = corr(&mov, &mov_x);
            if ca > 0.5 {
                out.push(format!("{head}: the residual grows with the amplitude (correlation {ca:+.2}): an amplitude-dependent term (non-linear damping or restoring)"));
            } else if ca < -0.5 {
                out.push(format!("{head}: the residual grows as the motion dies (correlation {ca:+.2}): a term that matters at small amplitude (friction, an offset) or a phase drift"));
            }
            // spectrum
            if let Some(p) = period {
                let w = 2.0 * std::f64::consts::PI / p;
                let s = spectrum(&ch.t, &res, w);
                out.push(format!(
                    "{head}: residual power {:.0} % at zero (offset), {:.0} % at the response frequency {w:.2} rad/s, {:.0} % at 2ω, {:.0} % at 3ω",
                    100.0 * s[0],
                    100.0 * s[1],
                    100.0 * s[2],
                    100.0 * s[3]
                ));
            }
            // correlation with the states of this and the other degree of freedom
            let mut cs: Vec<(String, f64)> = Vec::new();
            for d in dofs {
                let Some(oc) = program.channels.iter().position(|c| c.name == d.channel) else {
                    continue;
                };
                let x = &sol[r][oc];
                let v = derivative(&ch.t, x);
                let a = derivative(&ch.t, &v);
                let own = d.channel == ch.name;
                let tag = if own { "its own" } else { "the other DOF's" };
                cs.push((format!("{tag} displacement {}", d.pos), corr(&res, x)));
                cs.push((format!("{tag} velocity {}", d.vel), corr(&res, &v)));
                if !own {
                    cs.push((format!("{tag} acceleration {}", d.acc), corr(&res, &a)));
                }
                let x2: Vec<f64> = x.iter().map(|y| y * y).collect();
                let vv: Vec<f64> = v.iter().map(|y| y * y.abs()).collect();
                cs.push((format!("{tag} {}²", d.pos), corr(&res, &x2)));
                if own {
                    cs.push((format!("{}|{}|", d.vel, d.vel), corr(&res, &vv)));
                }
            }
            cs.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            let top: Vec<String> = cs
                .iter()
                .take(3)
                .map(|(n, c)| format!("{n} ({c:+.2})"))
                .collect();
            out.push(format!(
                "{head}: the residual correlates most with {}",
                top.join(", ")
            ));
            // decay curves of record and model
            let o = DecayOptions {
                cubic: false,
                restoring: None,
                angle: false,
            };
            if let (Ok(dr), Ok(dm)) = (
                analyse(&ch.name, "", &ch.t, &ch.v, ch.noise, &o),
                analyse(&ch.name, "", &ch.t, model, ch.noise, &o),
            ) {
                out.push(format!(
                    "{head}: decay curve Δ/x_m = a + b x_m — record a = {:.3e}, b = {:.3e}; model a = {:.3e}, b = {:.3e}; half period against amplitude: record {:+.2e}, model {:+.2e} s per unit",
                    dr.a, dr.b, dm.a, dm.b, dr.period_slope, dm.period_slope
                ));
            }
        }
    }
    out
}

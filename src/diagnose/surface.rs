//! The restoring-force surface of the force a model misses (Masri &
//! Caughey 1979): the missing force, reconstructed from the residual,
//! binned against displacement and velocity. Its shape is the physics: a
//! surface ∝ x³ that does not change with velocity is a cubic restoring; one
//! ∝ x′|x′| that does not change with displacement is quadratic damping; a
//! step across x′ = 0 is dry friction.
//!
//! **Method.** One degree of freedom of the record y obeys
//! `a y″ = F(y, y′, …) + ΔF`, the model m the same equation without ΔF,
//! with the model's own linear damping and restoring
//! `F = −a (2ζω_n y′ + ω_n² y) + (other terms)`. Subtracting, with the
//! residual r = y − m,
//!
//! ```text
//! ΔF / a = r″ + 2ζω_n r′ + ω_n² r        (the model's operator applied to r)
//! ```
//!
//! exactly when the model's terms in this dof are linear (its coupling to
//! the other dof's *residual* is left out: where the other channel also
//! misses, that part appears in ΔF as a term in the other dof's states),
//! and to first order in r otherwise (the model's non-linear terms
//! linearised about the record). r′ and r″ come from a smoothing
//! differentiator: a local least-squares quartic ([`DEGREE`]) over
//! ±[`SurfaceOptions::half_window`] samples (Savitzky–Golay, on the actual
//! sample times; one-sided windows at the ends). The window smooths a step
//! (friction) over its width and passes harmonics up to about
//! `1.5/(2h+1)` cycles per sample; the noise it passes into ΔF is reported
//! ([`ForceSurface::noise_rms`]). The surface is binned on the record's
//! states, y = m + r and y′ = m′ + r′.
//!
//! Without the inertia a the surface is per unit inertia (the channel's
//! unit/s²); given a, in the equation's force unit.

use serde::Serialize;

/// How the surface is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceOptions {
    /// Half-width h of the smoothing differentiator in samples (≥ 3).
    /// `None`: an eighth of the modal period, at least 3.
    pub half_window: Option<usize>,
    /// Bins along displacement and along velocity.
    pub bins: (usize, usize),
}

impl Default for SurfaceOptions {
    fn default() -> Self {
        SurfaceOptions {
            half_window: None,
            bins: (15, 15),
        }
    }
}

/// One degree of freedom's residual and the model's linear operator.
#[derive(Debug, Clone, Copy)]
pub struct SurfaceInput<'a> {
    /// Channel name (e.g. `z`), for the axis labels.
    pub channel: &'a str,
    /// Unit of the channel (m, rad).
    pub unit: &'a str,
    /// Sample times (s), increasing.
    pub t: &'a [f64],
    /// Residual r = record − model at `t` (channel unit).
    pub r: &'a [f64],
    /// The model's displacement x at `t` (channel unit).
    pub x: &'a [f64],
    /// The model's velocity x′ at `t` (unit/s).
    pub v: &'a [f64],
    /// The model's undamped natural frequency ω_n in this dof (rad/s).
    pub omega_n: f64,
    /// The model's linear damping ratio ζ in this dof.
    pub zeta: f64,
    /// The inertia a of the equation (force unit · s² / unit) and the
    /// force unit (e.g. `(60.0, "kp")`); `None`: per unit inertia.
    pub inertia: Option<(f64, &'a str)>,
}

/// The fit of the reconstructed force by one simple function of the states.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TermFit {
    /// The function: `x`, `x′`, `sign x′`, `x′|x′|`, `x′³`, `x²`, `x|x|`, `x³`, `1`.
    pub term: String,
    /// ΔF ≈ c0 + coefficient · term (least squares).
    pub coefficient: f64,
    /// Share of the force's variance about its mean that it explains (R²), in [0, 1].
    pub share: f64,
}

/// The binned missing force over displacement × velocity.
#[derive(Debug, Clone, Serialize)]
pub struct ForceSurface {
    /// Channel name and unit.
    pub channel: String,
    /// Displacement unit.
    pub x_unit: String,
    /// Velocity unit (unit/s).
    pub v_unit: String,
    /// Force unit: the given one, or `unit/s²` per unit inertia.
    pub force_unit: String,
    /// What is binned: `ΔF` (given the inertia) or `ΔF/a` (per unit inertia).
    pub quantity: String,
    /// Bin edges along displacement (nx + 1, increasing).
    pub x_edges: Vec<f64>,
    /// Bin edges along velocity (nv + 1, increasing).
    pub v_edges: Vec<f64>,
    /// Mean ΔF per bin, row-major `[ix * nv + iv]`; `None` for empty bins.
    pub mean: Vec<Option<f64>>,
    /// Samples per bin, same layout.
    pub count: Vec<usize>,
    /// The states (y, y′) and ΔF of every sample (for the trajectory).
    pub samples: Vec<[f64; 3]>,
    /// RMS of the reconstructed force.
    pub force_rms: f64,
    /// RMS the measurement noise σ alone puts into ΔF through the
    /// differentiator (σ · √(Σ w²)).
    pub noise_rms: f64,
    /// Half-width of the differentiator used (samples).
    pub half_window: usize,
    /// Single-term fits, best first.
    pub terms: Vec<TermFit>,
    /// How it was made, one sentence.
    pub method: String,
}

/// Degree of the local polynomial of the smoothing differentiator: a
/// quartic, whose second derivative is exact for polynomials to degree 5
/// (on a symmetric window), so that at the modal frequency its relative
/// error is O((ω h Δt)⁴) — the operator r″ + ω² r is a small difference of
/// large terms near resonance, and a quadratic's O((ω h Δt)²) error would
/// show as a false force ∝ x.
pub const DEGREE: usize = 4;

/// Local least-squares polynomial of degree [`DEGREE`] about sample i over
/// 2h+1 samples: the index of the window's first sample and, per sample of
/// the window, its weights for (value, first, second derivative) at t_i.
fn local_fit(t: &[f64], i: usize, h: usize) -> (usize, Vec<[f64; 3]>) {
    const P: usize = DEGREE + 1;
    let n = t.len();
    let w = 2 * h + 1;
    let (lo, hi) = if n <= w {
        (0, n)
    } else if i < h {
        (0, w)
    } else if i + h >= n {
        (n - w, n)
    } else {
        (i - h, i + h + 1)
    };
    // normal equations of p(u) = Σ c_j u^j, u = (t − t_i)/scale
    let scale = ((t[hi - 1] - t[lo]) / 2.0).max(1e-300);
    let powers = |u: f64| -> [f64; P] {
        let mut b = [1.0; P];
        for j in 1..P {
            b[j] = b[j - 1] * u;
        }
        b
    };
    let mut m = nalgebra::SMatrix::<f64, P, P>::zeros();
    for &tj in &t[lo..hi] {
        let b = powers((tj - t[i]) / scale);
        for a in 0..P {
            for c in 0..P {
                m[(a, c)] += b[a] * b[c];
            }
        }
    }
    let Some(inv) = m.try_inverse() else {
        return (lo, vec![[0.0; 3]; hi - lo]);
    };
    let ws = t[lo..hi]
        .iter()
        .map(|&tj| {
            let b = nalgebra::SVector::<f64, P>::from(powers((tj - t[i]) / scale));
            let c = inv * b; // coefficient weights of this sample
            [c[0], c[1] / scale, 2.0 * c[2] / (scale * scale)]
        })
        .collect();
    (lo, ws)
}

/// The smoothed value, first and second derivative of `r` at every sample,
/// and for each sample the root-sum-square of the weights of
/// `k·value + c·first + second` (the noise gain of the operator).
fn differentiate(t: &[f64], r: &[f64], h: usize, c: f64, k: f64) -> (Vec<[f64; 3]>, Vec<f64>) {
    let mut out = Vec::with_capacity(r.len());
    let mut gain = Vec::with_capacity(r.len());
    for i in 0..r.len() {
        let (lo, ws) = local_fit(t, i, h);
        let mut d = [0.0; 3];
        let mut g = 0.0;
        for (j, w) in ws.iter().enumerate() {
            for q in 0..3 {
                d[q] += w[q] * r[lo + j];
            }
            g += (k * w[0] + c * w[1] + w[2]).powi(2);
        }
        out.push(d);
        gain.push(g.sqrt());
    }
    (out, gain)
}

/// The terms a surface is compared with, by name and value at (x, v).
pub const TERMS: [&str; 8] = ["x", "x′", "sign x′", "x′|x′|", "x′³", "x²", "x|x|", "x³"];

/// The value of one of [`TERMS`] at displacement x and velocity v.
pub fn term_value(term: &str, x: f64, v: f64) -> f64 {
    match term {
        "x" => x,
        "x′" => v,
        "sign x′" => v.signum(),
        "x′|x′|" => v * v.abs(),
        "x′³" => v * v * v,
        "x²" => x * x,
        "x|x|" => x * x.abs(),
        "x³" => x * x * x,
        _ => 1.0,
    }
}

/// Least squares of f ≈ c0 + c·g: (c, explained sum of squares beyond the
/// mean).
pub(crate) fn single_fit(g: &[f64], f: &[f64]) -> (f64, f64) {
    let n = g.len() as f64;
    let mg = g.iter().sum::<f64>() / n;
    let mf = f.iter().sum::<f64>() / n;
    let (mut sgf, mut sgg) = (0.0, 0.0);
    for (a, b) in g.iter().zip(f) {
        sgf += (a - mg) * (b - mf);
        sgg += (a - mg).powi(2);
    }
    if sgg <= 0.0 {
        return (0.0, 0.0);
    }
    (sgf / sgg, sgf * sgf / sgg)
}

/// Fit `f` (a force at states `xs`, `vs`) by each of [`TERMS`] alone, best
/// first (by R²).
pub fn fit_terms(xs: &[f64], vs: &[f64], f: &[f64]) -> Vec<TermFit> {
    let n = f.len() as f64;
    if f.len() < 3 {
        return Vec::new();
    }
    let mf = f.iter().sum::<f64>() / n;
    let ss: f64 = f.iter().map(|x| (x - mf).powi(2)).sum();
    let signal = ss.max(1e-300);
    let mut out: Vec<TermFit> = TERMS
        .iter()
        .map(|&term| {
            let g: Vec<f64> = xs
                .iter()
                .zip(vs)
                .map(|(&x, &v)| term_value(term, x, v))
                .collect();
            let (c, e) = single_fit(&g, f);
            TermFit {
                term: term.to_string(),
                coefficient: c,
                share: (e / signal).clamp(0.0, 1.0),
            }
        })
        .collect();
    out.sort_by(|a, b| b.share.total_cmp(&a.share));
    out
}

/// Reconstruct the missing force of one dof from its residual and bin it
/// (module docs). `sigma` is the channel's noise σ (for
/// [`ForceSurface::noise_rms`]). `None` with fewer than 2h+1 samples, or
/// inputs of unequal length.
pub fn force_surface(
    input: &SurfaceInput,
    sigma: f64,
    options: &SurfaceOptions,
) -> Option<ForceSurface> {
    let n = input.t.len();
    if input.r.len() != n || input.x.len() != n || input.v.len() != n || n < 7 {
        return None;
    }
    let dt = (input.t[n - 1] - input.t[0]) / (n - 1) as f64;
    let h = options.half_window.unwrap_or_else(|| {
        if input.omega_n > 0.0 && dt > 0.0 {
            ((2.0 * std::f64::consts::PI / input.omega_n / dt / 8.0).round() as usize).max(3)
        } else {
            3
        }
    });
    let h = h.max(3).min((n - 1) / 2);
    let (c, k) = (2.0 * input.zeta * input.omega_n, input.omega_n.powi(2));
    let (d, gain) = differentiate(input.t, input.r, h, c, k);
    let scale = input.inertia.map(|(a, _)| a).unwrap_or(1.0);
    let samples: Vec<[f64; 3]> = d
        .iter()
        .enumerate()
        .map(|(i, di)| {
            let f = scale * (di[2] + c * di[1] + k * di[0]);
            [input.x[i] + input.r[i], input.v[i] + di[1], f]
        })
        .collect();
    let noise_rms = scale * sigma * (gain.iter().map(|g| g * g).sum::<f64>() / n as f64).sqrt();
    let force_rms = (samples.iter().map(|s| s[2] * s[2]).sum::<f64>() / n as f64).sqrt();
    let (nx, nv) = (options.bins.0.max(1), options.bins.1.max(1));
    let edges = |q: usize, m: usize| -> Vec<f64> {
        let lo = samples.iter().map(|s| s[q]).fold(f64::INFINITY, f64::min);
        let hi = samples
            .iter()
            .map(|s| s[q])
            .fold(f64::NEG_INFINITY, f64::max);
        let hi = if hi > lo { hi } else { lo + 1e-12 };
        (0..=m)
            .map(|j| lo + (hi - lo) * j as f64 / m as f64)
            .collect()
    };
    let (x_edges, v_edges) = (edges(0, nx), edges(1, nv));
    let bin = |e: &[f64], v: f64| -> usize {
        let m = e.len() - 1;
        (((v - e[0]) / (e[m] - e[0]) * m as f64) as usize).min(m - 1)
    };
    let mut sum = vec![0.0; nx * nv];
    let mut count = vec![0usize; nx * nv];
    for s in &samples {
        let b = bin(&x_edges, s[0]) * nv + bin(&v_edges, s[1]);
        sum[b] += s[2];
        count[b] += 1;
    }
    let mean = sum
        .iter()
        .zip(&count)
        .map(|(s, &c)| (c > 0).then(|| s / c as f64))
        .collect();
    let xs: Vec<f64> = samples.iter().map(|s| s[0]).collect();
    let vs: Vec<f64> = samples.iter().map(|s| s[1]).collect();
    let fs: Vec<f64> = samples.iter().map(|s| s[2]).collect();
    let terms = fit_terms(&xs, &vs, &fs);
    let force_unit = match input.inertia {
        Some((_, u)) => u.to_string(),
        None => format!("{}/s²", input.unit),
    };
    Some(ForceSurface {
        channel: input.channel.to_string(),
        x_unit: input.unit.to_string(),
        v_unit: format!("{}/s", input.unit),
        force_unit,
        quantity: if input.inertia.is_some() {
            "ΔF"
        } else {
            "ΔF/a"
        }
        .to_string(),
        x_edges,
        v_edges,
        mean,
        count,
        samples,
        force_rms,
        noise_rms,
        half_window: h,
        terms,
        method: format!(
            "ΔF{} = r″ + 2ζω_n r′ + ω_n² r (ω_n = {:.4} rad/s, ζ = {:.4}), r′ and r″ by a local quartic over ±{h} samples (Masri & Caughey 1979)",
            if input.inertia.is_some() { "" } else { "/a" },
            input.omega_n,
            input.zeta
        ),
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A one-dof free decay y″ = −2ζω y′ − ω² y + g(y, y′) by RK4 at `dt`,
    /// sampled every step: (t, y, y′).
    pub(crate) fn decay(
        omega: f64,
        zeta: f64,
        x0: f64,
        dt: f64,
        n: usize,
        g: &dyn Fn(f64, f64) -> f64,
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let f = |x: f64, v: f64| -2.0 * zeta * omega * v - omega * omega * x + g(x, v);
        let (mut x, mut v) = (x0, 0.0);
        let (mut ts, mut xs, mut vs) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..n {
            ts.push(i as f64 * dt);
            xs.push(x);
            vs.push(v);
            let (k1x, k1v) = (v, f(x, v));
            let (k2x, k2v) = (
                v + 0.5 * dt * k1v,
                f(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v),
            );
            let (k3x, k3v) = (
                v + 0.5 * dt * k2v,
                f(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v),
            );
            let (k4x, k4v) = (v + dt * k3v, f(x + dt * k3x, v + dt * k3v));
            x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        (ts, xs, vs)
    }

    /// Record (with the missing term `g`, plus noise σ) against the linear
    /// model from the same start: (t, residual, model x, model v).
    pub(crate) fn case(
        g: &dyn Fn(f64, f64) -> f64,
        sigma: f64,
        seed: u64,
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let (w, z) = (5.4, 0.05);
        let (t, y, _) = decay(w, z, 0.03, 0.01, 1200, g);
        let (_, m, mv) = decay(w, z, 0.03, 0.01, 1200, &|_, _| 0.0);
        let e = crate::diagnose::evidence::tests::gauss(t.len(), seed);
        let r = y
            .iter()
            .zip(&m)
            .zip(&e)
            .map(|((a, b), n)| a - b + sigma * n)
            .collect();
        (t, r, m, mv)
    }

    fn surface_of(g: &dyn Fn(f64, f64) -> f64) -> ForceSurface {
        let (t, r, x, v) = case(g, 1e-5, 5);
        let input = SurfaceInput {
            channel: "z",
            unit: "m",
            t: &t,
            r: &r,
            x: &x,
            v: &v,
            omega_n: 5.4,
            zeta: 0.05,
            inertia: None,
        };
        force_surface(&input, 1e-5, &SurfaceOptions::default()).unwrap()
    }

    /// Largest spread of the binned means along the given axis (0: along v
    /// at fixed x, 1: along x at fixed v), over bins with ≥ 5 samples,
    /// relative to the surface's range.
    fn spread(s: &ForceSurface, along_v: bool) -> f64 {
        let (nx, nv) = (s.x_edges.len() - 1, s.v_edges.len() - 1);
        let vals: Vec<f64> = s.mean.iter().flatten().copied().collect();
        let range = vals.iter().fold(f64::MIN, |a, &b| a.max(b))
            - vals.iter().fold(f64::MAX, |a, &b| a.min(b));
        let (outer, inner) = if along_v { (nx, nv) } else { (nv, nx) };
        let mut worst: f64 = 0.0;
        for o in 0..outer {
            let line: Vec<f64> = (0..inner)
                .filter_map(|i| {
                    let b = if along_v { o * nv + i } else { i * nv + o };
                    (s.count[b] >= 5).then(|| s.mean[b]).flatten()
                })
                .collect();
            if line.len() >= 2 {
                let hi = line.iter().fold(f64::MIN, |a, &b| a.max(b));
                let lo = line.iter().fold(f64::MAX, |a, &b| a.min(b));
                worst = worst.max(hi - lo);
            }
        }
        worst / range
    }

    #[test]
    fn cubic_restoring_is_x_cubed_whatever_the_velocity() {
        let eps = 4000.0; // y″ += −ε y³ (hardening)
        let s = surface_of(&|x, _| -eps * x * x * x);
        assert_eq!(s.terms[0].term, "x³", "{:?}", &s.terms[..3]);
        assert!(s.terms[0].share > 0.95, "{:?}", s.terms[0]);
        let c = s.terms[0].coefficient;
        assert!((c / -eps - 1.0).abs() < 0.05, "coefficient {c}");
        // the binned mean hardly changes with v at fixed x (bin width in x
        // accounts for most of what is left)
        assert!(
            spread(&s, true) < 0.3,
            "spread along v {}",
            spread(&s, true)
        );
    }

    #[test]
    fn quadratic_damping_is_v_abs_v_whatever_the_displacement() {
        let b = 2.0; // y″ += −b y′|y′|
        let s = surface_of(&|_, v| -b * v * v.abs());
        assert_eq!(s.terms[0].term, "x′|x′|", "{:?}", &s.terms[..3]);
        assert!(s.terms[0].share > 0.95);
        assert!((s.terms[0].coefficient / -b - 1.0).abs() < 0.05);
        assert!(
            spread(&s, false) < 0.3,
            "spread along x {}",
            spread(&s, false)
        );
    }

    #[test]
    fn coulomb_friction_is_a_step_in_v() {
        let fc = 0.02; // y″ += −fc sign y′
        let s = surface_of(&|_, v| -fc * v.signum());
        assert_eq!(s.terms[0].term, "sign x′", "{:?}", &s.terms[..3]);
        // far from v = 0 the means are ∓fc on either side
        let nv = s.v_edges.len() - 1;
        let side = |iv: usize| -> f64 {
            let (mut sum, mut c) = (0.0, 0usize);
            for ix in 0..s.x_edges.len() - 1 {
                let b = ix * nv + iv;
                if let Some(m) = s.mean[b] {
                    sum += m * s.count[b] as f64;
                    c += s.count[b];
                }
            }
            sum / c.max(1) as f64
        };
        assert!((side(1) - fc).abs() < 0.2 * fc, "v < 0: {}", side(1));
        assert!(
            (side(nv - 2) + fc).abs() < 0.2 * fc,
            "v > 0: {}",
            side(nv - 2)
        );
    }

    #[test]
    fn noise_alone_gives_a_flat_surface_at_its_noise() {
        let s = surface_of(&|_, _| 0.0);
        assert!(
            s.force_rms < 1.5 * s.noise_rms,
            "{} {}",
            s.force_rms,
            s.noise_rms
        );
        assert!(s.terms[0].share < 0.2, "{:?}", s.terms[0]);
    }
}

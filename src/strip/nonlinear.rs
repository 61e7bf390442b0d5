//! Hallberg's non-linear hydrostatics (Report 29, App. 6, eq. 30–32): the
//! exact hydrostatic heave force and pitch moment over the instantaneous
//! submerged hull, and their least-squares polynomial in heave and pitch.
//!
//! Motions relative to the equilibrium: z the heave of the CG (m, up), θ
//! the pitch about the CG (rad, bow down positive; Hallberg's ψ, whose
//! draughts fore and aft in App. 6 are d_f = d − z + (L/2 + LCG)ψ and
//! d_a = d − z − (L/2 − LCG)ψ: bow down deepens the bow). A station at
//! x_cg = x − LCG forward of the CG is then immersed, measured in the
//! hull's own axes from the base line, to
//!
//! ```text
//! d(x) = KG + (T − KG − z + x_cg sin θ) / cos θ
//! ```
//!
//! (exact for a rigid rotation about the CG; each station's section stays a
//! plane normal to the keel). The force is the change of the buoyancy,
//! F_z = ρ g (∇(z, θ) − ∇₀), upward positive; the moment is that of the
//! buoyancy about the CG, bow down positive, minus its equilibrium value:
//!
//! ```text
//! M_θ = −ρ g ∇ (X_B − X_G) = −ρ g [∇ x_B,cg cos θ + ∇ (z_B − KG) sin θ] + ρ g ∇₀ x_B0,cg
//! ```
//!
//! with x_B, z_B the centre of buoyancy in the hull's axes (the buoyancy
//! is vertical, so its lever is the horizontal distance from the CG).
//! Hallberg's App. 6 took the moment from the displacement and the
//! longitudinal centre of buoyancy in the hull's axes (his Figs. 32–33);
//! [`Lever::ShipLongitudinal`] computes that reading, −ρ g ∇ x_B,cg, which
//! lacks the ρ g ∇ (KB − KG) θ term of the exact moment.
//!
//! Both are fitted, as in eq. 31–32 with every term on the right-hand
//! side, by
//!
//! ```text
//! F_z = b_z1 z + b_z2 z² + b_z3 z³ + p_z1 θ + p_z2 θ² + p_zt z θ
//! M_θ = b_t1 θ + b_t2 θ² + b_t3 θ³ + p_t1 z + p_t2 z² + p_tz θ z
//! ```
//!
//! (the pot names of `diagrams/hallberg_complete.yaml`, t for θ). The
//! linear terms are those of [`HullHydrostatics`](super::hull::HullHydrostatics):
//! b_z1 = −C33 = −ρ g A_wp, p_z1 = p_t1 = −C35 = ρ g A_wp (LCF − LCG),
//! b_t1 = −C55. For the Canada model (REFERENCE §1), with its centre of
//! flotation aft of the CG, p_z1 and p_t1 are negative, as in Hallberg's
//! table.
//!
//! This module owns the exact immersed-hull force and moment
//! ([`force_moment`], by the polygon cut of every station's contour,
//! [`super::hull::immersion`], integrated along x), the sampling grid
//! ([`NonlinearOptions`]) and the least-squares fit of the twelve
//! coefficients ([`fit`] → [`NonlinearHydrostatics`]). Units SI (N, N m,
//! m, rad; see [`UNITS`]); [`super::report`] converts to kp for the pots.

use super::hull::{Hull, immersion, integrate};
use thiserror::Error;

/// How the pitch moment's lever is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lever {
    /// The exact moment of the vertical buoyancy about the CG: the
    /// horizontal distance of the centre of buoyancy from the CG.
    Earth,
    /// The longitudinal distance in the hull's axes only (Hallberg's App. 6
    /// reading, from displacement and LCB curves).
    ShipLongitudinal,
}

/// The grid the exact force and moment are sampled on.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearOptions {
    /// Heave range ±z_max (m).
    pub z_max: f64,
    /// Pitch range ±θ_max (rad).
    pub theta_max: f64,
    /// Grid points in z (odd numbers include the equilibrium); at least 4
    /// for the cubic.
    pub nz: usize,
    /// Grid points in θ, as `nz`.
    pub ntheta: usize,
    /// How the pitch moment's lever is taken (exact, or Hallberg's
    /// App. 6 reading).
    pub lever: Lever,
}

impl NonlinearOptions {
    /// Defaults scaled by the hull: z_max = 0.18 T, and θ_max such that the
    /// immersion changes by z_max at a quarter length from the CG,
    /// θ_max = z_max / (L/4); 9 × 9 points; the exact lever. For the Canada
    /// model (T = 0.226 m, L = 3.936 m) this is ±0.041 m and ±0.041 rad,
    /// the range of Hallberg's Figs. 34–35 (ψ up to ±0.04) and a little
    /// more than the 0.03 m / 0.03 rad of his decay tests.
    pub fn for_hull(hull: &Hull) -> NonlinearOptions {
        let z_max = 0.18 * hull.draught;
        NonlinearOptions {
            z_max,
            theta_max: z_max / (0.25 * hull.lpp),
            nz: 9,
            ntheta: 9,
            lever: Lever::Earth,
        }
    }
}

/// Why the non-linear hydrostatics could not be fitted: a grid that
/// cannot determine the polynomial or is beyond small pitch, a hull that
/// does not float ([`crate::error::ErrorKind::Input`]), or results that are
/// not finite (a run that failed).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NonlinearError {
    /// The heave or pitch range of the grid is not a finite number > 0.
    #[error("invalid grid: ranges z ±{z_max} m, θ ±{theta_max} rad must be positive")]
    Range {
        /// Heave range (m).
        z_max: f64,
        /// Pitch range (rad).
        theta_max: f64,
    },
    /// Fewer than 4 grid points in a direction.
    #[error("invalid grid: {nz} × {ntheta} points; a cubic needs at least 4 in each direction")]
    TooFewPoints {
        /// Points in heave.
        nz: usize,
        /// Points in pitch.
        ntheta: usize,
    },
    /// A pitch range beyond small angles.
    #[error("invalid grid: θ up to {theta_max} rad is not a small pitch")]
    PitchTooLarge {
        /// Pitch range (rad).
        theta_max: f64,
    },
    /// The hull's stations enclose no area below the design waterline:
    /// ∇₀ = 0 at equilibrium, so there is no buoyancy to expand.
    #[error("the hull displaces no water at its draught")]
    NoDisplacement,
    /// The sampled forces or the fitted coefficients are not finite.
    #[error(
        "the non-linear hydrostatics are not finite (the hull's dimensions or mass are beyond any ship)"
    )]
    NotFinite,
}

impl crate::error::Classify for NonlinearError {
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            NonlinearError::NotFinite => crate::error::ErrorKind::Failed,
            _ => crate::error::ErrorKind::Input,
        }
    }
}

/// Coefficient names, in the order of [`NonlinearHydrostatics::values`].
pub const NAMES: [&str; 12] = [
    "b_z1", "b_z2", "b_z3", "p_z1", "p_z2", "p_zt", "b_t1", "b_t2", "b_t3", "p_t1", "p_t2", "p_tz",
];
/// SI units of the coefficients, in the same order.
pub const UNITS: [&str; 12] = [
    "N/m",
    "N/m²",
    "N/m³",
    "N/rad",
    "N/rad²",
    "N/(m rad)",
    "N m/rad",
    "N m/rad²",
    "N m/rad³",
    "N m/m",
    "N m/m²",
    "N m/(rad m)",
];

/// The fitted polynomial of eq. 32 in SI, with the quality of the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearHydrostatics {
    /// b_z1 … p_tz ([`NAMES`]), SI ([`UNITS`]).
    pub values: [f64; 12],
    /// RMS residual of the force fit over the range of the sampled force.
    pub force_rms_rel: f64,
    /// RMS residual of the moment fit over the range of the sampled moment.
    pub moment_rms_rel: f64,
    /// Grid values of the heave z (m, up), from −z_max to z_max.
    pub z: Vec<f64>,
    /// Grid values of the pitch θ (rad, bow down), from −θ_max to θ_max.
    pub theta: Vec<f64>,
    /// Exact hydrostatic heave force F_z (N, up) minus its equilibrium
    /// value at the grid points, `[iz][iθ]`.
    pub force: Vec<Vec<f64>>,
    /// Exact hydrostatic pitch moment M_θ about the CG (N m, bow down)
    /// minus its equilibrium value at the grid points, `[iz][iθ]`.
    pub moment: Vec<Vec<f64>>,
    /// The grid and lever the fit was made with.
    pub options: NonlinearOptions,
    /// Stations immersed above their contour's last point somewhere on the
    /// grid (the contour is then continued wall-sided), by x (m).
    pub beyond_contour: Vec<f64>,
}

impl NonlinearHydrostatics {
    /// A coefficient by name (`b_z1`, …; `b_θ1` is accepted for `b_t1`).
    pub fn get(&self, name: &str) -> Option<f64> {
        let n = name.replace('θ', "t");
        NAMES.iter().position(|k| *k == n).map(|i| self.values[i])
    }

    /// (name, value, unit) triples.
    pub fn table(&self) -> Vec<(&'static str, f64, &'static str)> {
        (0..12)
            .map(|i| (NAMES[i], self.values[i], UNITS[i]))
            .collect()
    }

    /// The fitted force and moment at (z, θ).
    pub fn eval(&self, z: f64, theta: f64) -> (f64, f64) {
        let v = &self.values;
        let f = v[0] * z
            + v[1] * z * z
            + v[2] * z * z * z
            + v[3] * theta
            + v[4] * theta * theta
            + v[5] * z * theta;
        let m = v[6] * theta
            + v[7] * theta * theta
            + v[8] * theta * theta * theta
            + v[9] * z
            + v[10] * z * z
            + v[11] * theta * z;
        (f, m)
    }
}

/// Displaced volume (m³) and its first moments about the CG in the hull's
/// axes, ∫ x_cg S dx (m⁴) and ∫ (z_c − KG) S dx (m⁴), at heave z (m) and
/// pitch θ (rad); also whether any station is immersed above its contour.
fn submerged(hull: &Hull, z: f64, theta: f64) -> (f64, f64, f64, Vec<f64>) {
    let (s, c) = theta.sin_cos();
    let x: Vec<f64> = hull.stations.iter().map(|st| st.x).collect();
    let mut area = Vec::with_capacity(x.len());
    let mut mx = Vec::with_capacity(x.len());
    let mut mz = Vec::with_capacity(x.len());
    let mut beyond = Vec::new();
    for st in &hull.stations {
        let xc = st.x - hull.lcg;
        let d = hull.kg + (hull.draught - hull.kg - z + xc * s) / c;
        if st.contour.last().is_some_and(|p| d > p.1) {
            beyond.push(st.x);
        }
        let im = immersion(&st.contour, d);
        area.push(im.area);
        mx.push(xc * im.area);
        mz.push((im.zc - hull.kg) * im.area);
    }
    (
        integrate(&x, &area),
        integrate(&x, &mx),
        integrate(&x, &mz),
        beyond,
    )
}

/// The exact hydrostatic heave force (N, up) and pitch moment about the CG
/// (N m, bow down positive) at heave z (m, up) and pitch θ (rad, bow
/// down), minus their equilibrium values; see the module documentation.
pub fn force_moment(hull: &Hull, z: f64, theta: f64, lever: Lever) -> (f64, f64) {
    let rg = hull.rho * hull.g;
    let (v0, mx0, _, _) = submerged(hull, 0.0, 0.0);
    let (v, mx, mz, _) = submerged(hull, z, theta);
    let m = match lever {
        Lever::Earth => -rg * (mx * theta.cos() + mz * theta.sin()),
        Lever::ShipLongitudinal => -rg * mx,
    };
    (rg * (v - v0), m + rg * mx0)
}

/// Sample the exact force and moment on the grid of `opts` and fit the
/// polynomial of eq. 32 by least squares (in scaled variables z/z_max,
/// θ/θ_max, by SVD).
pub fn fit(hull: &Hull, opts: &NonlinearOptions) -> Result<NonlinearHydrostatics, NonlinearError> {
    let ok = |v: f64| v > 0.0 && v.is_finite();
    if !(ok(opts.z_max) && ok(opts.theta_max)) {
        return Err(NonlinearError::Range {
            z_max: opts.z_max,
            theta_max: opts.theta_max,
        });
    }
    if opts.nz < 4 || opts.ntheta < 4 {
        return Err(NonlinearError::TooFewPoints {
            nz: opts.nz,
            ntheta: opts.ntheta,
        });
    }
    if opts.theta_max >= 0.5 {
        return Err(NonlinearError::PitchTooLarge {
            theta_max: opts.theta_max,
        });
    }
    let rg = hull.rho * hull.g;
    let (v0, mx0, _, _) = submerged(hull, 0.0, 0.0);
    if v0 <= 0.0 {
        return Err(NonlinearError::NoDisplacement);
    }
    let line = |n: usize, a: f64| -> Vec<f64> {
        (0..n)
            .map(|i| a * (2.0 * i as f64 / (n - 1) as f64 - 1.0))
            .collect()
    };
    let zs = line(opts.nz, opts.z_max);
    let ts = line(opts.ntheta, opts.theta_max);
    let mut force = vec![vec![0.0; ts.len()]; zs.len()];
    let mut moment = vec![vec![0.0; ts.len()]; zs.len()];
    let mut beyond: Vec<f64> = Vec::new();
    for (i, &z) in zs.iter().enumerate() {
        for (j, &t) in ts.iter().enumerate() {
            let (v, mx, mz, b) = submerged(hull, z, t);
            for x in b {
                if !beyond.contains(&x) {
                    beyond.push(x);
                }
            }
            force[i][j] = rg * (v - v0);
            moment[i][j] = rg * mx0
                - rg * match opts.lever {
                    Lever::Earth => mx * t.cos() + mz * t.sin(),
                    Lever::ShipLongitudinal => mx,
                };
        }
    }
    beyond.sort_by(f64::total_cmp);
    // (power of z, power of θ) of each basis function
    const FB: [(i32, i32); 6] = [(1, 0), (2, 0), (3, 0), (0, 1), (0, 2), (1, 1)];
    const MB: [(i32, i32); 6] = [(0, 1), (0, 2), (0, 3), (1, 0), (2, 0), (1, 1)];
    // the SVD of a matrix with NaN or infinite entries does not converge
    if !force.iter().chain(&moment).flatten().all(|v| v.is_finite()) {
        return Err(NonlinearError::NotFinite);
    }
    let solve = |basis: &[(i32, i32); 6], data: &[Vec<f64>]| -> ([f64; 6], f64) {
        let rows = zs.len() * ts.len();
        let a = nalgebra::DMatrix::from_fn(rows, 6, |r, c| {
            let (u, v) = (
                zs[r / ts.len()] / opts.z_max,
                ts[r % ts.len()] / opts.theta_max,
            );
            u.powi(basis[c].0) * v.powi(basis[c].1)
        });
        let b = nalgebra::DVector::from_fn(rows, |r, _| data[r / ts.len()][r % ts.len()]);
        let svd = a.clone().svd(true, true);
        let c = svd
            .solve(&b, 1e-12)
            .unwrap_or_else(|_| nalgebra::DVector::zeros(6));
        let resid = &a * &c - &b;
        let rms = (resid.norm_squared() / rows as f64).sqrt();
        let (lo, hi) = b
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(*v), h.max(*v))
            });
        let rel = if hi > lo { rms / (hi - lo) } else { 0.0 };
        let mut out = [0.0; 6];
        for k in 0..6 {
            out[k] = c[k] / (opts.z_max.powi(basis[k].0) * opts.theta_max.powi(basis[k].1));
        }
        (out, rel)
    };
    let (fc, frel) = solve(&FB, &force);
    let (mc, mrel) = solve(&MB, &moment);
    let mut values = [0.0; 12];
    values[..6].copy_from_slice(&fc);
    values[6..].copy_from_slice(&mc);
    if !(values.iter().all(|v| v.is_finite()) && frel.is_finite() && mrel.is_finite()) {
        return Err(NonlinearError::NotFinite);
    }
    Ok(NonlinearHydrostatics {
        values,
        force_rms_rel: frel,
        moment_rms_rel: mrel,
        z: zs,
        theta: ts,
        force,
        moment,
        options: opts.clone(),
        beyond_contour: beyond,
    })
}

//! Conformal mapping of a ship section onto the unit circle (REFERENCE §2;
//! Beukelman, ISP 17, Table 1): the half section, in the (y, z) plane with y
//! the half-breadth and z up from the waterline, is the image of the unit
//! circle under
//!
//! ```text
//! y + i z = M Σ_{n=0}^{N} a_{2n−1} σ^{−(2n−1)},   a_{−1} = 1,  σ = e^{−iθ},
//! ```
//! θ running from 0 at the waterline to π/2 at the keel (so that
//! y = M(cos θ + Σ a_{2n−1} cos (2n−1)θ), z = M(−sin θ + Σ a_{2n−1} sin (2n−1)θ),
//! as [`Mapping::point`] computes; the same σ as in [`super::multipole`]),
//! so that the half-breadth at the waterline is M(1 + a1 + a3 + …) and the
//! draught M(1 − a1 + a3 − a5 + …); the area of both sides below the
//! waterline is S = (π/2) M² (1 − Σ (2n−1) a²_{2n−1}). Lengths in m, angles
//! in rad.
//!
//! This module owns [`Mapping`] and its three constructions: from
//! Beukelman's multi-coefficient tables ([`Mapping::from_coefficients`],
//! Table 1: M from y_w), the Lewis form ([`Mapping::lewis`]: the two-term
//! case a1, a3 fitted to a section's beam B, draught T and area coefficient
//! σ = S/(BT) by the standard closed form, with the range of σ a Lewis form
//! without loops admits, [`lewis_sigma_range`]) and the close fit of
//! offsets ([`Mapping::close_fit`], any number of terms). It also owns the
//! section's geometry (points, tangents, regularity) and the Smith factor
//! e^{−kT*} of the wave pressure (Beukelman eq. 9, [`Mapping::smith_factor`],
//! [`SmithTable`]), and [`SectionError`], the errors of a section and of
//! its 2-D solution. The hydrodynamics of the mapped section are in
//! [`super::multipole`].

use std::f64::consts::PI;

/// A ship section as the image of the unit circle under the mapping of
/// the module documentation: scale factor M and coefficients a1, a3, ….
/// Not every set of coefficients gives a section without loops; see
/// [`Mapping::is_regular`].
#[derive(Debug, Clone, PartialEq)]
pub struct Mapping {
    /// Scale factor M (m).
    pub m: f64,
    /// a1, a3, a5, … (the coefficient a_{−1} = 1 is implied).
    pub a: Vec<f64>,
}

/// Why a section could not be mapped, or its 2-D added mass and damping
/// not computed. All are input errors ([`crate::error::ErrorKind::Input`])
/// except [`SectionError::NoSolution`], a run that failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SectionError {
    /// A Lewis form asked for with proportions no Lewis form without loops
    /// has: σ outside the range [`lewis_sigma_range`] gives for B/2T.
    #[error(
        "a Lewis form cannot represent this section: beam {beam} m, draught {draught} m, area coefficient {sigma} (for B/2T = {h:.3} a Lewis form needs σ in [{lo:.4}, {hi:.4}]); use a close-fit mapping of the offsets"
    )]
    LewisOutOfRange {
        /// Beam B (m).
        beam: f64,
        /// Draught T (m).
        draught: f64,
        /// Area coefficient σ = S/(BT) asked for.
        sigma: f64,
        /// Half-beam to draught ratio B/2T.
        h: f64,
        /// Smallest σ of a regular Lewis form at this B/2T.
        lo: f64,
        /// Largest σ of a regular Lewis form at this B/2T.
        hi: f64,
    },
    /// A Lewis form asked for with dimensions out of range.
    #[error(
        "beam {beam}, draught {draught}, area coefficient {sigma}: beam and draught must be positive and the area coefficient S/(B T) in (0, 1]"
    )]
    LewisInput {
        /// Beam B (m).
        beam: f64,
        /// Draught T (m).
        draught: f64,
        /// Area coefficient σ.
        sigma: f64,
    },
    /// Mapping coefficients that give no section.
    #[error(
        "invalid section: half-breadth {half_breadth} m with 1 + Σa = {sum}: the half-breadth must be a finite number > 0 and 1 + a1 + a3 + … > 0"
    )]
    NotASection {
        /// The half-breadth at the waterline (m).
        half_breadth: f64,
        /// 1 + a1 + a3 + ….
        sum: f64,
    },
    /// A mapping coefficient that is NaN or infinite.
    #[error("mapping coefficient a{index} is {value}, not a finite number")]
    CoefficientNotFinite {
        /// The odd index of the coefficient (1 for a1, 3 for a3, …).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// Too few offset points for the close fit asked for.
    #[error("invalid section: {points} offset points for {terms} mapping coefficients")]
    TooFewPoints {
        /// Offset points given.
        points: usize,
        /// Coefficients asked for.
        terms: usize,
    },
    /// Offsets off the half plane below the waterline, or not finite.
    #[error(
        "invalid section: offsets must be finite, have y ≥ 0 and lie at or below the waterline (z ≤ 0)"
    )]
    OffsetsOutOfRange,
    /// The least-squares problem of the close fit is singular.
    #[error("invalid section: the offsets do not determine a mapping")]
    Undetermined,
    /// The close fit's scale factor went to zero or below.
    #[error("invalid section: the close fit collapsed (M ≤ 0)")]
    Collapsed,
    /// The close fit converged to a mapping whose contour loops.
    #[error(
        "invalid section: the {terms}-term close fit has loops; use fewer terms (fit error {fit_error:.2e} m)"
    )]
    CloseFitLoops {
        /// Coefficients of the fit.
        terms: usize,
        /// RMS distance of the offsets from the looping contour (m).
        fit_error: f64,
    },
    /// A frequency, density or gravity that is not a finite number > 0.
    #[error("{name} is {value}; it must be a finite number > 0")]
    NotPositive {
        /// Which input (`ω`, `ρ`, `g`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The multipole solution is not finite (the wave source overflows at
    /// very high frequency, ξ = ω²(B/2)/g of the order of 1000).
    #[error(
        "the multipole solution at ω = {omega} rad/s (ξ = ω²(B/2)/g = {xi:.4}) is not finite: the frequency is beyond the solver's range (there the added mass is close to its infinite-frequency value and the damping close to 0)"
    )]
    NoSolution {
        /// Frequency (rad/s).
        omega: f64,
        /// Non-dimensional frequency ω²(B/2)/g.
        xi: f64,
    },
}

impl crate::error::Classify for SectionError {
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            SectionError::NoSolution { .. } => crate::error::ErrorKind::Failed,
            _ => crate::error::ErrorKind::Input,
        }
    }
}

impl Mapping {
    /// From Beukelman-style coefficients: the half-breadth at the waterline
    /// and a1, a3, … (M follows from y_w = M Σ a).
    pub fn from_coefficients(half_breadth: f64, a: &[f64]) -> Result<Mapping, SectionError> {
        if let Some((i, &value)) = a.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SectionError::CoefficientNotFinite {
                index: 2 * i + 1,
                value,
            });
        }
        let sum: f64 = 1.0 + a.iter().sum::<f64>();
        if !(half_breadth.is_finite() && half_breadth > 0.0 && sum.is_finite() && sum > 0.0) {
            return Err(SectionError::NotASection { half_breadth, sum });
        }
        Ok(Mapping {
            m: half_breadth / sum,
            a: a.to_vec(),
        })
    }

    /// The Lewis form of a section of beam B, draught T and area
    /// coefficient σ = S/(B T); an error (with the valid range of σ) when no
    /// Lewis form without loops has these proportions.
    pub fn lewis(beam: f64, draught: f64, sigma: f64) -> Result<Mapping, SectionError> {
        if !(beam.is_finite()
            && draught.is_finite()
            && beam > 0.0
            && draught > 0.0
            && sigma > 0.0
            && sigma <= 1.0)
        {
            return Err(SectionError::LewisInput {
                beam,
                draught,
                sigma,
            });
        }
        let h = beam / (2.0 * draught);
        let (lo, hi) = lewis_sigma_range(h);
        let err = SectionError::LewisOutOfRange {
            beam,
            draught,
            sigma,
            h,
            lo,
            hi,
        };
        let Some((a1, a3)) = lewis_coefficients(h, sigma) else {
            return Err(err);
        };
        let map = Mapping {
            m: beam / 2.0 / (1.0 + a1 + a3),
            a: vec![a1, a3],
        };
        if !map.is_regular() {
            return Err(err);
        }
        Ok(map)
    }

    /// Half-breadth at the waterline (m).
    pub fn half_breadth(&self) -> f64 {
        self.m * (1.0 + self.a.iter().sum::<f64>())
    }

    /// Draught (m).
    pub fn draught(&self) -> f64 {
        let alt: f64 = self
            .a
            .iter()
            .enumerate()
            .map(|(n, a)| if n % 2 == 0 { -a } else { *a })
            .sum();
        self.m * (1.0 + alt)
    }

    /// Sectional area below the waterline, both sides (m²):
    /// S = (π/2) M² (1 − Σ (2n−1) a²_{2n−1}).
    pub fn area(&self) -> f64 {
        let s: f64 = self
            .a
            .iter()
            .enumerate()
            .map(|(n, a)| (2 * n + 1) as f64 * a * a)
            .sum();
        0.5 * PI * self.m * self.m * (1.0 - s)
    }

    /// Area coefficient S / (B T).
    pub fn area_coefficient(&self) -> f64 {
        self.area() / (2.0 * self.half_breadth() * self.draught())
    }

    /// Point (y, z) of the half contour at θ (0 at the waterline, π/2 at
    /// the keel); z is negative below the waterline.
    pub fn point(&self, theta: f64) -> (f64, f64) {
        let mut y = theta.cos();
        let mut z = -theta.sin();
        for (n, a) in self.a.iter().enumerate() {
            let k = (2 * n + 1) as f64;
            y += a * (k * theta).cos();
            z += a * (k * theta).sin();
        }
        (self.m * y, self.m * z)
    }

    /// The Smith factor of the section's wave pressure (Beukelman eq. 9):
    /// e^{−kT*} = 1 − (k / y_w) ∫_{−T}^{0} y e^{kz} dz, the integral
    /// taken along the contour (so that a bulb, where y is not a function
    /// of z, still counts its area once). For a wall-sided section of
    /// draught T it is e^{−kT}; in long waves 1 − k S/B. A value ≤ 0 means
    /// the effective-depth idea fails for this section at this k.
    pub fn smith_factor(&self, k: f64) -> f64 {
        self.smith_table().factor(k)
    }

    /// The quadrature of [`Mapping::smith_factor`], prepared once for many
    /// wave numbers.
    pub fn smith_table(&self) -> SmithTable {
        // ∫_{keel}^{WL} y e^{kz} dz = −∫_0^{π/2} y e^{kz} z′(θ) dθ
        let (th, w) = super::multipole::gauss_legendre(48, 0.0, 0.5 * PI);
        let points = th
            .iter()
            .zip(&w)
            .map(|(t, wt)| {
                let (y, z) = self.point(*t);
                let (_, dz) = self.tangent(*t);
                (z, -wt * y * dz)
            })
            .collect();
        SmithTable {
            half_breadth: self.half_breadth(),
            points,
        }
    }

    /// Tangent (dy/dθ, dz/dθ) of the half contour at θ (m/rad), the
    /// derivative of [`Mapping::point`].
    pub fn tangent(&self, theta: f64) -> (f64, f64) {
        let mut dy = -theta.sin();
        let mut dz = -theta.cos();
        for (n, a) in self.a.iter().enumerate() {
            let k = (2 * n + 1) as f64;
            dy -= a * k * (k * theta).sin();
            dz += a * k * (k * theta).cos();
        }
        (self.m * dy, self.m * dz)
    }

    /// No loops: the mapping's derivative does not vanish on the unit
    /// circle, and the half contour stays on its side of the centre plane.
    pub fn is_regular(&self) -> bool {
        let n = 2000;
        let mut prev: Option<(f64, f64)> = None;
        for i in 0..=n {
            let th = 0.5 * PI * i as f64 / n as f64;
            let (y, z) = self.point(th);
            if y < -1e-9 * self.m || z > 1e-9 * self.m {
                return false;
            }
            // dz/dσ ∝ 1 − Σ (2n−1) a σ^{−2n}: check |…| > 0
            let mut re = 1.0;
            let mut im = 0.0;
            for (k, a) in self.a.iter().enumerate() {
                let p = (2 * k + 1) as f64;
                let ang = -2.0 * (k as f64 + 1.0) * th;
                re -= p * a * ang.cos();
                im -= p * a * ang.sin();
            }
            if (re * re + im * im).sqrt() < 1e-6 {
                return false;
            }
            prev = Some((y, z));
        }
        prev.is_some()
    }
}

/// Quadrature points (z, weight·y·dz/dθ) of the Smith integral.
#[derive(Debug, Clone, PartialEq)]
pub struct SmithTable {
    half_breadth: f64,
    points: Vec<(f64, f64)>,
}

impl SmithTable {
    /// e^{−kT*} at wave number k (rad/m).
    pub fn factor(&self, k: f64) -> f64 {
        let s: f64 = self.points.iter().map(|(z, w)| w * (k * z).exp()).sum();
        1.0 - k / self.half_breadth * s
    }
}

impl Mapping {
    /// Close-fit mapping of a section's offsets with `terms` coefficients
    /// a1 … a_{2·terms−1}: least squares over the points, alternating a
    /// linear solve for M and M·a with a projection of every point onto
    /// the current contour (its θ), until the fit stops improving.
    /// `points` are (half-breadth y ≥ 0, z ≤ 0 below the waterline), from
    /// the waterline to the keel. Returns the mapping and the RMS distance
    /// of the points from its contour (m): the fit error to report.
    pub fn close_fit(points: &[(f64, f64)], terms: usize) -> Result<(Mapping, f64), SectionError> {
        if points.len() < terms + 2 {
            return Err(SectionError::TooFewPoints {
                points: points.len(),
                terms,
            });
        }
        if points
            .iter()
            .any(|&(y, z)| !(y.is_finite() && z.is_finite()) || y < 0.0 || z > 1e-12)
        {
            return Err(SectionError::OffsetsOutOfRange);
        }
        // start: θ from the polar angle of each point (0 at the waterline,
        // π/2 at the keel)
        let mut theta: Vec<f64> = points
            .iter()
            .map(|&(y, z)| (-z).atan2(y).clamp(0.0, 0.5 * PI))
            .collect();
        let nb = terms + 1;
        let basis = |th: f64| -> (Vec<f64>, Vec<f64>) {
            // y = Σ c_k cos((2k−1)θ), z = −c_0 sin θ + Σ_{k≥1} c_k sin((2k−1)θ)
            let mut by = vec![th.cos()];
            let mut bz = vec![-th.sin()];
            for k in 1..nb {
                let m = (2 * k - 1) as f64;
                by.push((m * th).cos());
                bz.push((m * th).sin());
            }
            // a1's term is cos θ, sin θ (2k−1 = 1 for k = 1)
            (by, bz)
        };
        let mut best: Option<(Mapping, f64)> = None;
        for _ in 0..200 {
            let rows = 2 * points.len();
            let mut a = nalgebra::DMatrix::zeros(rows, nb);
            for (i, th) in theta.iter().enumerate() {
                let (by, bz) = basis(*th);
                for c in 0..nb {
                    a[(2 * i, c)] = by[c];
                    a[(2 * i + 1, c)] = bz[c];
                }
            }
            let rhs = nalgebra::DVector::from_fn(rows, |r, _| {
                if r % 2 == 0 {
                    points[r / 2].0
                } else {
                    points[r / 2].1
                }
            });
            let Some(c) = (a.transpose() * &a).lu().solve(&(a.transpose() * rhs)) else {
                return Err(SectionError::Undetermined);
            };
            if !c.iter().all(|v| v.is_finite()) {
                return Err(SectionError::Undetermined);
            }
            if c[0] <= 0.0 {
                return Err(SectionError::Collapsed);
            }
            let map = Mapping {
                m: c[0],
                a: (1..nb).map(|k| c[k] / c[0]).collect(),
            };
            // project every point onto the contour: its nearest θ
            let mut err2 = 0.0;
            for (i, &(py, pz)) in points.iter().enumerate() {
                let mut th = theta[i];
                for _ in 0..20 {
                    let h = 1e-6;
                    let d = |t: f64| {
                        let (y, z) = map.point(t);
                        (y - py).powi(2) + (z - pz).powi(2)
                    };
                    let (d0, dp, dm) = (d(th), d(th + h), d(th - h));
                    let g = (dp - dm) / (2.0 * h);
                    let curv = (dp - 2.0 * d0 + dm) / (h * h);
                    if curv <= 0.0 {
                        break;
                    }
                    let step = (g / curv).clamp(-0.1, 0.1);
                    th = (th - step).clamp(0.0, 0.5 * PI);
                    if step.abs() < 1e-12 {
                        break;
                    }
                }
                theta[i] = th;
                let (y, z) = map.point(th);
                err2 += (y - py).powi(2) + (z - pz).powi(2);
            }
            let rms = (err2 / points.len() as f64).sqrt();
            // stop when an iteration gains less than 1e-6 of the error
            let improved = best.as_ref().is_none_or(|b| rms < b.1 * (1.0 - 1e-6));
            if improved {
                best = Some((map, rms));
            } else {
                break;
            }
        }
        let Some((map, rms)) = best else {
            return Err(SectionError::Undetermined);
        };
        if !map.is_regular() {
            return Err(SectionError::CloseFitLoops {
                terms,
                fit_error: rms,
            });
        }
        Ok((map, rms))
    }
}

/// a1, a3 of the Lewis form with B/2T = h and area coefficient σ (the
/// standard closed form; `None` where the square root is imaginary). The
/// form may loop (see [`Mapping::is_regular`]); [`Mapping::lewis`] refuses
/// those, Ikeda's roll-damping formulas (`crate::roll`) use the
/// coefficients themselves.
pub fn lewis_coefficients(h: f64, sigma: f64) -> Option<(f64, f64)> {
    let r = (h - 1.0) / (h + 1.0);
    let c1 = (3.0 + 4.0 * sigma / PI) + (1.0 - 4.0 * sigma / PI) * r * r;
    let disc = 9.0 - 2.0 * c1;
    if disc < 0.0 {
        return None;
    }
    let a3 = (-c1 + 3.0 + disc.sqrt()) / c1;
    let a1 = (1.0 + a3) * r;
    Some((a1, a3))
}

/// The range of area coefficients a regular Lewis form can have at
/// B/2T = h, found by bisection on the regularity of the form: returns
/// (σ_min, σ_max) within [0.05, 1], or (π/4, π/4) when not even σ = π/4
/// gives a form without loops.
pub fn lewis_sigma_range(h: f64) -> (f64, f64) {
    let ok = |s: f64| {
        lewis_coefficients(h, s).is_some_and(|(a1, a3)| {
            Mapping {
                m: 1.0,
                a: vec![a1, a3],
            }
            .is_regular()
        })
    };
    // a regular form exists near the ellipse-like σ = π/4
    let mid = PI / 4.0;
    if !ok(mid) {
        return (mid, mid);
    }
    let edge = |mut good: f64, mut bad: f64| {
        for _ in 0..60 {
            let m = 0.5 * (good + bad);
            if ok(m) {
                good = m;
            } else {
                bad = m;
            }
        }
        good
    };
    let lo = if ok(0.05) { 0.05 } else { edge(mid, 0.05) };
    let hi = if ok(1.0) { 1.0 } else { edge(mid, 1.0) };
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lewis_forms_reproduce_beam_draught_and_area() {
        for (b, t, s) in [
            (0.54, 0.226, 0.95),
            (0.371, 0.127, 0.78),
            (1.0, 1.0, 0.7),
            (2.0, 0.5, 0.9),
        ] {
            let m = Mapping::lewis(b, t, s).unwrap();
            assert!((2.0 * m.half_breadth() - b).abs() < 1e-12, "beam");
            assert!(
                (m.draught() - t).abs() < 1e-12,
                "draught {} {t}",
                m.draught()
            );
            assert!(
                (m.area_coefficient() - s).abs() < 1e-10,
                "σ {} {s}",
                m.area_coefficient()
            );
        }
        // a semicircle: a1 = a3 = 0
        let c = Mapping::lewis(2.0, 1.0, PI / 4.0).unwrap();
        assert!(c.a.iter().all(|a| a.abs() < 1e-12));
    }

    #[test]
    fn sections_a_lewis_form_cannot_represent_are_refused() {
        // too fine for their proportions (below the lowest regular Lewis form)
        for (b, t, s) in [(1.0, 0.5, 0.25), (0.2, 1.0, 0.4), (4.0, 0.5, 0.45)] {
            match Mapping::lewis(b, t, s) {
                Err(SectionError::LewisOutOfRange { lo, hi, .. }) => {
                    assert!(s < lo || s > hi, "{lo} {hi}")
                }
                other => panic!("{b} {t} {s}: {other:?}"),
            }
        }
    }

    #[test]
    fn the_lewis_range_is_the_known_one() {
        // the lowest area coefficient of a regular Lewis form is
        // (3π/32)(2 − H) for H = B/2T ≤ 1 and (3π/32)(2 − 1/H) for H ≥ 1
        for h in [0.25, 0.5, 0.8, 1.0, 1.5, 2.0, 4.0] {
            let (lo, hi) = lewis_sigma_range(h);
            let want = 3.0 * PI / 32.0 * (2.0 - if h <= 1.0 { h } else { 1.0 / h });
            assert!((lo - want).abs() < 1e-4, "H {h}: {lo} against {want}");
            assert_eq!(hi, 1.0);
        }
    }

    #[test]
    fn close_fit_recovers_a_known_mapping_and_reports_its_error() {
        // offsets of Beukelman's section 15 (9 coefficients), refitted
        let truth = Mapping::from_coefficients(
            0.1120,
            &[
                0.044207, -0.092086, -0.053038, -0.029453, -0.017523, -0.011381, -0.011643,
                -0.008125, -0.006435,
            ],
        )
        .unwrap();
        let pts: Vec<(f64, f64)> = (0..=40)
            .map(|i| truth.point(0.5 * PI * i as f64 / 40.0))
            .collect();
        let (fit, err) = Mapping::close_fit(&pts, 9).unwrap();
        assert!(err < 1e-7, "fit error {err}");
        assert!((fit.draught() - truth.draught()).abs() < 1e-6);
        assert!((fit.area() / truth.area() - 1.0).abs() < 1e-5);
        // fewer terms: a larger, honest error
        let (_, err2) = Mapping::close_fit(&pts, 2).unwrap();
        assert!(
            err2 > 10.0 * err && err2 < 0.01 * truth.draught() * 10.0,
            "{err2}"
        );
    }

    #[test]
    fn a_rectangle_is_fitted_better_with_more_terms() {
        // B = 2 m, T = 1 m box: corners a mapping approaches only slowly
        let mut pts: Vec<(f64, f64)> = (0..=20).map(|i| (1.0, -(i as f64) / 20.0)).collect();
        pts.extend((1..=20).map(|i| (1.0 - i as f64 / 20.0, -1.0)));
        let errs: Vec<f64> = [2, 4, 6]
            .iter()
            .map(|&n| {
                Mapping::close_fit(&pts, n)
                    .map(|r| r.1)
                    .unwrap_or(f64::INFINITY)
            })
            .collect();
        assert!(errs[0] > errs[1] && errs[1] > errs[2], "{errs:?}");
        assert!(errs[2] < 0.03, "{errs:?}");
    }

    #[test]
    fn beukelman_section_10_has_the_printed_draught() {
        // Davidson-A, Table 1, section 10 (REFERENCE §2): draught 0.127 m
        // printed, 0.1258 m from the mapping; midship area coefficient 0.778.
        let m = Mapping::from_coefficients(0.1854, &[0.193795, 0.004721, -0.002115, -0.004379])
            .unwrap();
        assert!((m.half_breadth() - 0.1854).abs() < 1e-12);
        assert!((m.draught() - 0.1258).abs() < 5e-5, "{}", m.draught());
        assert!(
            (m.area_coefficient() - 0.778).abs() < 0.01,
            "{}",
            m.area_coefficient()
        );
        assert!(m.is_regular());
        // the contour meets the waterline at the half-breadth and the keel at the draught
        let (y0, z0) = m.point(0.0);
        let (y1, z1) = m.point(0.5 * PI);
        assert!((y0 - 0.1854).abs() < 1e-12 && z0.abs() < 1e-12);
        assert!(y1.abs() < 1e-12 && (z1 + m.draught()).abs() < 1e-12);
    }
}

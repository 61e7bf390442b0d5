//! Strip-theory results as WAMIT numeric output files (WAMIT User Manual
//! v7, §5.2), so that tools that read WAMIT — WEC-Sim's BEMIO, BEMRosetta,
//! OpenFAST's HydroDyn, OrcaFlex's import — can take seda's coefficients.
//!
//! Two files, whitespace-separated numbers, one record per line, no header:
//!
//! * `PREFIX.1`, added mass and damping: `PER I J Abar(I,J) Bbar(I,J)`.
//! * `PREFIX.3`, exciting force (diffraction, here the strip-theory wave
//!   force): `PER BETA I Mod(Xbar_I) Pha(Xbar_I) Re(Xbar_I) Im(Xbar_I)`.
//!
//! # Conventions
//! * Modes: WAMIT's numbering 1 surge, 2 sway, 3 heave, 4 roll, 5 pitch,
//!   6 yaw; seda's strip theory has heave (3) and pitch (5) only, so I, J ∈
//!   {3, 5}. WAMIT's axes are x forward, y to port, z up, pitch a rotation
//!   about +y: bow down positive, as seda's x₅; heave up, as seda's x₃. No
//!   sign changes. The origin is seda's: the centre of gravity.
//! * PER = 2π/ω (s), ω the wave frequency; the zero- and infinite-frequency
//!   limits (PER = −1 and PER = 0 in WAMIT) are not written (strip theory's
//!   2-D heave added mass diverges as ω → 0).
//! * BETA (deg): the direction the waves travel to, from +x: 180 for head
//!   waves (travelling aft), 0 for following waves.
//! * Non-dimensional with the length scale L = ULEN (m), ρ and g of the
//!   hull file: Abar = A/(ρ L^k), Bbar = B/(ρ ω L^k), k = 3 for (3,3), 4 for
//!   (3,5) and (5,3), 5 for (5,5); Xbar = X/(ρ g ζ_a L^m), m = 2 for the
//!   force (3), 3 for the moment (5), ζ_a = 1 m (seda's forces are per
//!   metre of wave amplitude).
//! * Phase: WAMIT's complex amplitudes mean Re[X e^{iωt}], phases (deg)
//!   relative to the incident wave crest at the origin. seda's are
//!   x(t) = Re[X e^{iω_e t}] relative to the crest at the CG: the same
//!   convention, so Re and Im are copied (no conjugation) and Pha = arg X.
//! * Forward speed: WAMIT's files are for zero speed. With V > 0 the
//!   coefficients are seda's at the encounter frequency ω_e while PER is
//!   still 2π/ω and Bbar uses ω, so B = Bbar ρ ω L^k with ω = 2π/PER gives
//!   seda's B back exactly.

use super::theory::{FrequencyResult, Heading, StripModel};

/// The two WAMIT files' text.
#[derive(Debug, Clone, PartialEq)]
pub struct WamitFiles {
    /// `PREFIX.1`: added mass and damping.
    pub added_mass_damping: String,
    /// `PREFIX.3`: exciting force.
    pub exciting: String,
}

/// Why the files cannot be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WamitError {
    /// The length scale is not a finite number > 0.
    #[error("ULEN {0}: the length scale must be a finite number of metres > 0")]
    BadLength(f64),
    /// No frequency to write.
    #[error("no frequency to write")]
    NoFrequency,
}

impl crate::error::Classify for WamitError {
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}

/// WAMIT's heading angle β (deg) of seda's heading.
pub fn beta(heading: Heading) -> f64 {
    match heading {
        Heading::Head => 180.0,
        Heading::Following => 0.0,
        Heading::Oblique(mu) => mu,
    }
}

/// The exponent k of L in Abar and Bbar for modes (i, j): 3 for two
/// translations, 5 for two rotations, 4 otherwise.
pub fn radiation_exponent(i: usize, j: usize) -> i32 {
    let rot = |m: usize| (4..=6).contains(&m);
    3 + rot(i) as i32 + rot(j) as i32
}

/// The exponent m of L in Xbar for mode i: 2 for a force, 3 for a moment.
pub fn exciting_exponent(i: usize) -> i32 {
    if (4..=6).contains(&i) { 3 } else { 2 }
}

/// A number as Fortran's `1PE16.9` writes it: `-1.234567890E+02`.
fn fortran(x: f64) -> String {
    let s = format!("{x:.9E}");
    match s.split_once('E') {
        Some((m, e)) => {
            let (sign, digits) = match e.strip_prefix('-') {
                Some(d) => ('-', d),
                None => ('+', e),
            };
            format!("{m:>12}E{sign}{digits:0>2}")
        }
        None => s,
    }
}

/// The WAMIT `.1` and `.3` text of a sweep (`results` in the order written)
/// in `heading`, with length scale `ulen` (m); ρ and g from `model`.
///
/// # Errors
/// [`WamitError::BadLength`] for a length that is not finite and > 0,
/// [`WamitError::NoFrequency`] for an empty sweep.
pub fn files(
    model: &StripModel,
    heading: Heading,
    results: &[FrequencyResult],
    ulen: f64,
) -> Result<WamitFiles, WamitError> {
    if !(ulen.is_finite() && ulen > 0.0) {
        return Err(WamitError::BadLength(ulen));
    }
    if results.is_empty() {
        return Err(WamitError::NoFrequency);
    }
    let (rho, g) = (model.rho, model.g);
    let mut one = String::new();
    let mut three = String::new();
    for r in results {
        let w = r.omega;
        let per = 2.0 * std::f64::consts::PI / w;
        let c = &r.coefficients;
        for (i, j, a, b) in [
            (3, 3, c.a33, c.b33),
            (3, 5, c.a35, c.b35),
            (5, 3, c.a53, c.b53),
            (5, 5, c.a55, c.b55),
        ] {
            let lk = ulen.powi(radiation_exponent(i, j));
            one.push_str(&format!(
                "{} {i:5} {j:5} {} {}\n",
                fortran(per),
                fortran(a / (rho * lk)),
                fortran(b / (rho * w * lk))
            ));
        }
        for (i, x) in [(3, r.f3), (5, r.f5)] {
            let x = x / (rho * g * ulen.powi(exciting_exponent(i)));
            three.push_str(&format!(
                "{} {} {i:5} {} {} {} {}\n",
                fortran(per),
                fortran(beta(heading)),
                fortran(x.norm()),
                fortran(x.arg().to_degrees()),
                fortran(x.re),
                fortran(x.im)
            ));
        }
    }
    Ok(WamitFiles {
        added_mass_damping: one,
        exciting: three,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fortran_numbers_and_exponents() {
        assert_eq!(fortran(123.456), " 1.234560000E+02");
        assert_eq!(fortran(-0.00123), "-1.230000000E-03");
        assert_eq!(fortran(0.0), " 0.000000000E+00");
        assert_eq!(radiation_exponent(3, 3), 3);
        assert_eq!(radiation_exponent(3, 5), 4);
        assert_eq!(radiation_exponent(5, 3), 4);
        assert_eq!(radiation_exponent(5, 5), 5);
        assert_eq!((exciting_exponent(3), exciting_exponent(5)), (2, 3));
    }
}

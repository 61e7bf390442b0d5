//! The wave component of the roll damping at zero speed (seed 001 §2.2.1,
//! eq. 2.7): the 2-D sway–roll solution of each section
//! ([`crate::strip::multipole::SwayRollSolver`], roll about the section's
//! waterline O) transferred to the roll axis G, integrated along the hull
//! by the caller. A thin layer over the section solver, so that it can
//! switch to a full lateral strip theory later.
//!
//! Transfer: a roll φ about G, OG below O (positive downward), is a roll φ
//! about O with a sway −OG φ of O; the moment about G is M_O − OG F_y. So
//! N′44(G) = N′44 − OG (N′24 + N′42) + OG² N′22, which for the rank-one
//! damping matrix of a 2-D section (N′24 N′42 = N′22 N′44, one radiated
//! wave) is eq. 2.7, B′44W0 = B′22 (l_w − OG)², l_w = N′24/N′22. The
//! symmetric combination of N′24 and N′42 is used, as the 2-D solution
//! gives them equal only to its accuracy. Units: N·m·s/(rad·m).

use crate::strip::multipole::{SwayRollCoefficients, SwayRollSolver};
use crate::strip::section::{Mapping, SectionError};

/// Added mass and damping of a section in roll about G at OG below the
/// waterline (m, positive downward), from the sway–roll solution about O:
/// (m′44(G) in kg·m²/m, N′44(G) in N·m·s/(rad·m)).
pub fn about_roll_axis(c: &SwayRollCoefficients, og: f64) -> (f64, f64) {
    let t = |m: &[[f64; 2]; 2]| m[1][1] - og * (m[0][1] + m[1][0]) + og * og * m[0][0];
    (t(&c.added_mass), t(&c.damping))
}

/// The section's roll added mass and wave damping about G at ω (rad/s),
/// fluid ρ (kg/m³), gravity g (m/s²): see [`about_roll_axis`].
pub fn section_roll(
    map: &Mapping,
    omega: f64,
    rho: f64,
    g: f64,
    og: f64,
) -> Result<(f64, f64), SectionError> {
    let c = SwayRollSolver::for_mapping(map).solve(omega, rho, g)?;
    Ok(about_roll_axis(&c, og))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transfer_is_the_ittc_lever_form_and_never_negative() {
        let map = Mapping::lewis(0.28, 0.112, 0.95).unwrap();
        let c = SwayRollSolver::for_mapping(&map)
            .solve(6.0, 1000.0, 9.81)
            .unwrap();
        let n = c.damping;
        let lw = 0.5 * (n[0][1] + n[1][0]) / n[0][0];
        for og in [-0.2, -0.05, 0.0, 0.05, 0.1] {
            let (_, b) = about_roll_axis(&c, og);
            let ittc = n[0][0] * (lw - og).powi(2);
            assert!(b >= -1e-9 * n[1][1].abs());
            // rank one to the solution's accuracy
            assert!(
                (b - ittc).abs() <= 0.03 * n[0][0] * (lw.powi(2) + og * og) + 1e-12,
                "OG {og}: {b} against eq. 2.7 {ittc}"
            );
        }
    }
}

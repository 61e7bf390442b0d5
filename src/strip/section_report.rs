//! The report of `seda section`: one section's heave (and optionally sway
//! and roll) added mass and damping over frequency (Ursell–Tasai
//! multipoles), as JSON (`Serialize`), as the printed table (`Display`) and
//! as the coefficient picture ([`SectionReport::svg`]).
//!
//! The numbers are those of [`super::multipole`] (Ursell 1949, Tasai
//! 1959: the 2-D radiation problem of a section mapped by
//! [`super::section`]), SI, per unit length of the section (both sides):
//! force F = −m′z̈ − N′ż on a heaving section, z up. The customary
//! non-dimensional forms are given beside them: the added-mass coefficient
//! C = m′/(ρπ(B/2)²/2) and N̄ = N′/(ρπ(B/2)²/2·ω), against
//! ξ = ω²(B/2)/g. Each row carries the solution's two checks (energy
//! balance of the damping, body-condition residual) and a warning where
//! either exceeds [`SECTION_CHECK_LIMIT`].

use super::multipole::{
    HeaveSolver, SectionCoefficients, SwayRollCoefficients, SwayRollSolver,
    added_mass_infinite_frequency,
};
use super::section::Mapping;
use super::theory::SECTION_CHECK_LIMIT;
use serde::Serialize;
use std::fmt;

const UNRELIABLE: &str =
    "the multipole solution does not satisfy its checks here: do not trust these values";

/// The mapping's scale factor and coefficients.
#[derive(Debug, Clone, Serialize)]
pub struct MappingJson {
    /// Scale factor M (m).
    #[serde(rename = "M")]
    pub m: f64,
    /// a1, a3, a5, …
    pub a: Vec<f64>,
}

/// Heave coefficients at one frequency.
#[derive(Debug, Clone, Serialize)]
pub struct HeaveRow {
    /// ω (rad/s).
    pub omega: f64,
    /// ξ = ω² (B/2) / g.
    pub xi: f64,
    /// m′ (kg/m).
    pub added_mass: f64,
    /// N′ (N s/m²).
    pub damping: f64,
    /// Added-mass coefficient C = m′ / (ρπ(B/2)²/2): 1 for a circle at
    /// infinite frequency.
    pub added_mass_coefficient: f64,
    /// Damping coefficient N̄ = N′ / (ρπ(B/2)²/2 · ω).
    pub damping_coefficient: f64,
    /// Ā: amplitude of the radiated waves (each side) per unit heave
    /// amplitude (m/m).
    pub wave_ratio: f64,
    /// Relative difference between the pressure-integral damping and the
    /// damping from the radiated wave energy, ρg²Ā²/ω³ (see
    /// [`SectionCoefficients::energy_error`]).
    pub energy_check: f64,
    /// RMS residual of the body condition ψ = −V y, relative to V·y_w.
    pub body_condition_residual: f64,
    /// "do not trust these values" when either check exceeds
    /// [`SECTION_CHECK_LIMIT`]; absent otherwise.
    pub warning: Option<&'static str>,
}

/// Sway and roll coefficients at one frequency.
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct SwayRollRow {
    /// ω (rad/s).
    pub omega: f64,
    /// Axes and signs.
    pub conventions: &'static str,
    /// Sway added mass m22 (kg/m): sway force per sway acceleration.
    pub m22: f64,
    /// Sway–roll added mass m24 (kg m/m = kg): sway force per roll
    /// acceleration, roll about the waterline at the centre plane.
    pub m24: f64,
    /// Roll–sway added mass m42 (kg): roll moment per sway acceleration.
    pub m42: f64,
    /// Roll added moment of inertia m44 (kg m²/m = kg m) about the
    /// waterline at the centre plane.
    pub m44: f64,
    /// Sway damping N22 (N s/m²).
    pub N22: f64,
    /// Sway–roll damping N24 (N s/m): sway force per roll velocity.
    pub N24: f64,
    /// Roll–sway damping N42 (N s/m): roll moment per sway velocity.
    pub N42: f64,
    /// Roll damping N44 (N m s/m), the wave part of roll damping only
    /// (no viscous terms).
    pub N44: f64,
    /// Radiated wave amplitude (each side) per unit sway amplitude (m/m).
    pub wave_ratio_sway: f64,
    /// Radiated wave amplitude per roll amplitude (m/rad).
    pub wave_ratio_roll_per_rad: f64,
    /// The energy check of N22 and N44, as for heave.
    pub energy_check: f64,
    /// RMS residual of the sway and roll body conditions, relative to the
    /// section's size.
    pub body_condition_residual: f64,
    /// "do not trust these values" when either check exceeds
    /// [`SECTION_CHECK_LIMIT`]; absent otherwise.
    pub warning: Option<&'static str>,
}

/// A section's coefficients over frequency.
#[derive(Debug, Clone, Serialize)]
pub struct SectionReport {
    /// Units and signs of the heave rows, as printed in the JSON.
    pub conventions: &'static str,
    /// Beam at the waterline B = 2y_w (m) of the mapped section.
    pub beam: f64,
    /// Draught T (m) of the mapped section.
    pub draught: f64,
    /// Area coefficient σ = S/(BT) of the mapped section.
    pub area_coefficient: f64,
    /// The conformal mapping solved for.
    pub mapping: MappingJson,
    /// m′ at infinite frequency (kg/m).
    pub added_mass_infinite_frequency: f64,
    /// Heave, per frequency.
    pub frequencies: Vec<HeaveRow>,
    /// Sway and roll, per frequency, when asked for.
    pub sway_roll: Option<Vec<SwayRollRow>>,
    #[serde(skip)]
    heave: Vec<SectionCoefficients>,
    #[serde(skip)]
    sr: Vec<SwayRollCoefficients>,
    #[serde(skip)]
    norm: f64,
    #[serde(skip)]
    half_breadth: f64,
}

impl SectionReport {
    /// Solve `map` at each frequency `omegas` (rad/s) in water of density
    /// `rho` under gravity `g`; sway and roll too with `sway_roll`.
    /// Fails when a section solution is not finite (e.g. far above the
    /// frequencies a multipole expansion can resolve).
    pub fn compute(
        map: &Mapping,
        omegas: &[f64],
        rho: f64,
        g: f64,
        sway_roll: bool,
    ) -> Result<Self, super::section::SectionError> {
        let solver = HeaveSolver::for_mapping(map);
        let b2 = map.half_breadth();
        let norm = rho * std::f64::consts::PI * b2 * b2 / 2.0;
        let inf = added_mass_infinite_frequency(map, rho);
        let heave: Vec<SectionCoefficients> = omegas
            .iter()
            .map(|&w| solver.solve(w, rho, g))
            .collect::<Result<_, _>>()?;
        let sr: Vec<SwayRollCoefficients> = if sway_roll {
            let s = SwayRollSolver::for_mapping(map);
            omegas
                .iter()
                .map(|&w| s.solve(w, rho, g))
                .collect::<Result<_, _>>()?
        } else {
            Vec::new()
        };
        let warn = |e: f64, r: f64| (e.max(r) > SECTION_CHECK_LIMIT).then_some(UNRELIABLE);
        Ok(SectionReport {
            conventions: "heave; m′ (kg/m), N′ (N s/m²) per unit length of both sides, F = −m′z̈ − N′ż; C = m′/(ρπ(B/2)²/2), N̄ = N′/(ρπ(B/2)²/2·ω); Ā = radiated wave amplitude per heave amplitude; xi = ω²(B/2)/g",
            beam: 2.0 * b2,
            draught: map.draught(),
            area_coefficient: map.area_coefficient(),
            mapping: MappingJson {
                m: map.m,
                a: map.a.clone(),
            },
            added_mass_infinite_frequency: inf,
            frequencies: heave
                .iter()
                .map(|r| HeaveRow {
                    omega: r.omega,
                    xi: r.omega * r.omega * b2 / g,
                    added_mass: r.added_mass,
                    damping: r.damping,
                    added_mass_coefficient: r.added_mass / norm,
                    damping_coefficient: r.damping / (norm * r.omega),
                    wave_ratio: r.wave_ratio,
                    energy_check: r.energy_error,
                    body_condition_residual: r.residual,
                    warning: warn(r.energy_error, r.residual),
                })
                .collect(),
            sway_roll: sway_roll.then(|| {
                sr.iter()
                    .map(|r| SwayRollRow {
                        omega: r.omega,
                        conventions: "sway y (m), roll about the waterline at the centre plane (rad, right-handed about x, x forward, z up); F_i = −m_ij ẍ_j − N_ij ẋ_j per unit length",
                        m22: r.added_mass[0][0],
                        m24: r.added_mass[0][1],
                        m42: r.added_mass[1][0],
                        m44: r.added_mass[1][1],
                        N22: r.damping[0][0],
                        N24: r.damping[0][1],
                        N42: r.damping[1][0],
                        N44: r.damping[1][1],
                        wave_ratio_sway: r.wave_ratio[0],
                        wave_ratio_roll_per_rad: r.wave_ratio[1],
                        energy_check: r.energy_error,
                        body_condition_residual: r.residual,
                        warning: warn(r.energy_error, r.residual),
                    })
                    .collect()
            }),
            heave,
            sr,
            norm,
            half_breadth: b2,
        })
    }

    /// Added mass and damping against ξ (and sway and roll when computed),
    /// non-dimensional, as SVG text.
    pub fn svg(&self) -> Result<String, crate::plot::PlotError> {
        let (norm, b2) = (self.norm, self.half_breadth);
        let xs: Vec<f64> = self.frequencies.iter().map(|r| r.xi).collect();
        let panel = |title: &str, y: &str, f: &dyn Fn(&SectionCoefficients) -> f64| {
            crate::plot::CoefficientPanel {
                title: title.into(),
                y_label: format!("{y} [-]"),
                points: xs
                    .iter()
                    .zip(&self.heave)
                    .map(|(x, r)| (*x, f(r)))
                    .collect(),
                marks: Vec::new(),
            }
        };
        let mut panels = vec![
            panel("heave added mass", "m′ / (ρπ(B/2)²/2)", &|r| {
                r.added_mass / norm
            }),
            panel("heave damping", "N′ / (ρπ(B/2)²/2 ω)", &|r| {
                r.damping / (norm * r.omega)
            }),
            panel("heave: radiated wave amplitude", "Ā", &|r| r.wave_ratio),
        ];
        let sr_panel = |title: &str, y: &str, f: &dyn Fn(&SwayRollCoefficients) -> f64| {
            crate::plot::CoefficientPanel {
                title: title.into(),
                y_label: format!("{y} [-]"),
                points: xs.iter().zip(&self.sr).map(|(x, r)| (*x, f(r))).collect(),
                marks: Vec::new(),
            }
        };
        if self.sway_roll.is_some() {
            let n4 = norm * b2 * b2;
            panels.push(sr_panel("sway added mass", "m22 / (ρπ(B/2)²/2)", &|r| {
                r.added_mass[0][0] / norm
            }));
            panels.push(sr_panel("sway damping", "N22 / (ρπ(B/2)²/2 ω)", &|r| {
                r.damping[0][0] / (norm * r.omega)
            }));
            panels.push(sr_panel(
                "sway–roll coupling",
                "m24 / (ρπ(B/2)³/2)",
                &|r| r.added_mass[0][1] / (norm * b2),
            ));
            panels.push(sr_panel(
                "roll added inertia",
                "m44 / (ρπ(B/2)⁴/2)",
                &|r| r.added_mass[1][1] / n4,
            ));
            panels.push(sr_panel(
                "roll damping (wave part)",
                "N44 / (ρπ(B/2)⁴/2 ω)",
                &|r| r.damping[1][1] / (n4 * r.omega),
            ));
            panels.push(sr_panel(
                "sway–roll damping",
                "N24 / (ρπ(B/2)³/2 ω)",
                &|r| r.damping[0][1] / (norm * b2 * r.omega),
            ));
        }
        crate::plot::coefficients_svg_string(
            "Section coefficients (Ursell–Tasai multipoles)",
            &format!(
                "B = {:.4} m, T = {:.4} m, σ = {:.4}; M = {:.5} m, a = {:?}; infinite-frequency m′ = {:.4} ρπ(B/2)²/2",
                self.beam,
                self.draught,
                self.area_coefficient,
                self.mapping.m,
                self.mapping.a,
                self.added_mass_infinite_frequency / norm
            ),
            "ξ = ω² (B/2) / g [-]",
            &panels,
            3,
        )
    }
}

impl fmt::Display for SectionReport {
    /// The table `seda section` prints.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let limit = SECTION_CHECK_LIMIT;
        writeln!(
            f,
            "section: B {:.4} m, T {:.4} m, σ {:.4}, M {:.5} m, a {:?}; m′∞ = {:.4} kg/m",
            self.beam,
            self.draught,
            self.area_coefficient,
            self.mapping.m,
            self.mapping.a,
            self.added_mass_infinite_frequency
        )?;
        write!(
            f,
            "{:>9} {:>8} {:>12} {:>12} {:>8} {:>8} {:>8} {:>9}",
            "ω rad/s", "ξ", "m′ kg/m", "N′ Ns/m²", "C", "N̄", "Ā", "check"
        )?;
        for r in &self.frequencies {
            let c = r.energy_check.max(r.body_condition_residual);
            write!(
                f,
                "\n{:>9.4} {:>8.4} {:>12.5e} {:>12.5e} {:>8.4} {:>8.4} {:>8.4} {:>9.1e}{}",
                r.omega,
                r.xi,
                r.added_mass,
                r.damping,
                r.added_mass_coefficient,
                r.damping_coefficient,
                r.wave_ratio,
                c,
                if c > limit { "  UNRELIABLE" } else { "" }
            )?;
        }
        if let Some(rows) = &self.sway_roll {
            write!(
                f,
                "\nsway and roll (roll about the waterline at the centre plane):\n{:>9} {:>11} {:>11} {:>11} {:>11} {:>11} {:>11} {:>9}",
                "ω rad/s", "m22 kg/m", "N22", "m24 kg", "N24", "m44 kg m", "N44", "check"
            )?;
            for r in rows {
                let c = r.energy_check.max(r.body_condition_residual);
                write!(
                    f,
                    "\n{:>9.4} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>9.1e}{}",
                    r.omega,
                    r.m22,
                    r.N22,
                    r.m24,
                    r.N24,
                    r.m44,
                    r.N44,
                    c,
                    if c > limit { "  UNRELIABLE" } else { "" }
                )?;
            }
        }
        Ok(())
    }
}

/// The frequencies FROM, FROM + STEP, … up to TO inclusive (to 1e-9 of a
/// step), as `--sweep FROM:TO:STEP` gives them; the caller checks
/// 0 < FROM ≤ TO, STEP > 0.
pub fn frequency_grid(from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = ((to - from) / step + 1e-9).floor() as usize;
    (0..=n).map(|i| from + step * i as f64).collect()
}

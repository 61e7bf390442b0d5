//! The formulas of Ikeda's component method, one function per equation of
//! the ITTC procedure 7.5-02-07-04.5 (seed 001, §2.2; equation numbers as
//! the OCR text shows them). Every function is pure, SI in and out:
//! lengths in m, ω in rad/s, φa in rad, V in m/s, ρ in kg/m³, ν in m²/s,
//! sectional damping B′ in N·m·s/(rad·m) (per metre of hull), 3-D damping
//! B in N·m·s/rad (the moment per unit roll velocity). OG is the distance
//! from the still-water level O down to the roll axis G (positive
//! downward, as in the seed).
//!
//! Where the OCR text is damaged the doc comment of the function says what
//! the OCR shows, how it was read and why (dimensions, limits, the
//! structure of neighbouring formulas).

use std::f64::consts::PI;

/// 8/(3π): the equivalent-linearisation factor of a quadratic damping
/// moment under harmonic roll (seed 001 eq. 2.3 and 3.6).
pub const EQUIV: f64 = 8.0 / (3.0 * PI);

/// One section as Ikeda's formulas see it: beam B and draught d of the
/// immersed section (m), its area coefficient σ = A/(B d), the Lewis
/// coefficients a1, a3 of that B, d, σ (seda's convention, the same as
/// Ikeda's: B/2 = M(1 + a1 + a3), d = M(1 − a1 + a3)), the bilge radius R
/// (m; 0 for a sharp corner) and OG (m, positive downward).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct IkedaSection {
    /// Beam at the waterline B (m).
    pub beam: f64,
    /// Draught d (m).
    pub draught: f64,
    /// Area coefficient σ = A/(B d).
    pub sigma: f64,
    /// Lewis coefficient a1.
    pub a1: f64,
    /// Lewis coefficient a3.
    pub a3: f64,
    /// Bilge radius R (m).
    pub bilge_radius: f64,
    /// OG: still-water level to roll axis, positive downward (m).
    pub og: f64,
}

impl IkedaSection {
    /// H0 = B/(2d), the half-beam–draught ratio.
    pub fn h0(&self) -> f64 {
        self.beam / (2.0 * self.draught)
    }
}

/// The pieces of the eddy pressure coefficient C_R of eq. 2.19–2.20 (for
/// checks and reports).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EddyCoefficient {
    /// C_R of eq. 2.18–2.19 (non-dimensional).
    pub c_r: f64,
    /// γ = V_max / V_mean of eq. 2.20.
    pub gamma: f64,
    /// The pressure coefficient C_p(γ).
    pub c_p: f64,
    /// r_max, the largest distance of the Lewis contour from O (m).
    pub r_max: f64,
    /// The Lewis argument ψ of r_max (rad, 0 at the keel).
    pub psi: f64,
    /// f1, f2, f3 of eq. 2.19–2.20.
    pub f: [f64; 3],
}

/// Ikeda's pressure-coefficient C_R for the eddy damping of a naked
/// section at zero speed (seed 001 eq. 2.19–2.20, Ikeda et al. 1977a,
/// 1978a).
///
/// ```text
/// C_R = [(1 − f1 R/d)(1 − OG/d) + f2 (H0 − f1 R/d)²] C_p (r_max/d)²
/// C_p = ½ (0.87 e^{−γ} − 4 e^{−0.187γ} + 3)
/// f1 = ½ [1 + tanh{20(σ − 0.7)}]
/// f2 = ½ (1 − cos πσ) − 1.5 {1 − e^{−5(1−σ)}} sin² πσ
/// f3 = 1 + 4 exp{−1.65·10⁵ (1 − σ)²}
/// γ  = √π f3 (r_max + (2M/H) √(A0² + B0²)) / (2d (1 − OG/d) √(H0′ σ′))
/// ```
/// with M = B/(2(1 + a1 + a3)), H0′ = H0/(1 − OG/d),
/// σ′ = (σ − OG/d)/(1 − OG/d), and at the Lewis argument ψ of r_max
/// (ψ measured from the keel):
/// `H = 1 + a1² + 9a3² + 2a1(1 − 3a3) cos 2ψ − 6a3 cos 4ψ`,
/// `A0 = −2a3 cos 5ψ + a1(1 − a3) cos 3ψ + {(6 − 3a1)a3² + (a1² − 3a1)a3 + a1²} cos ψ`,
/// `B0 = −2a3 sin 5ψ + a1(1 − a3) sin 3ψ + {(6 + 3a1)a3² + (3a1 + a1²)a3 + a1²} sin ψ`,
/// `r_max(ψ) = M √({(1 + a1) sin ψ − a3 sin 3ψ}² + {(1 − a1) cos ψ + a3 cos 3ψ}²)`,
/// ψ = 0 or ψ2 = ½ arccos(a1(1 + a3)/(4a3)), whichever gives the larger r_max.
///
/// OCR readings: (1) the OCR prints γ's numerator as `(r_max + 2M/H) √(A²+B²)`,
/// which adds metres (r_max) to metres/1 (2M/H) and then multiplies by a
/// pure number; the only dimensionally consistent reading is
/// `r_max + (2M/H) √(A0² + B0²)` (a length), which is Ikeda's. (2) H's last
/// term `− 6a3 cos 4ψ` is split in the OCR (`… − 4` and a stray
/// `6a_3 cos 4ψ` above it); H must be |dz/dζ|²/M² of the Lewis map with ψ
/// from the keel, whose expansion is exactly the expression above (this
/// also fixes the sign of the cos 2ψ term, checked in the unit tests
/// against a numerical derivative of the map). r_max at ψ = 0 is the
/// draught d and at ψ = π/2 the half-beam, which fixes ψ's origin.
pub fn eddy_coefficient(s: &IkedaSection) -> EddyCoefficient {
    let (a1, a3, d) = (s.a1, s.a3, s.draught);
    let m = s.beam / (2.0 * (1.0 + a1 + a3));
    let rmax = |p: f64| {
        let x = (1.0 + a1) * p.sin() - a3 * (3.0 * p).sin();
        let y = (1.0 - a1) * p.cos() + a3 * (3.0 * p).cos();
        m * (x * x + y * y).sqrt()
    };
    let mut psi = 0.0;
    if a3 != 0.0 {
        let c = a1 * (1.0 + a3) / (4.0 * a3);
        if c.abs() <= 1.0 {
            let p2 = 0.5 * c.acos();
            if rmax(p2) > rmax(0.0) {
                psi = p2;
            }
        }
    }
    let r = rmax(psi);
    let h = 1.0 + a1 * a1 + 9.0 * a3 * a3 + 2.0 * a1 * (1.0 - 3.0 * a3) * (2.0 * psi).cos()
        - 6.0 * a3 * (4.0 * psi).cos();
    let aa = -2.0 * a3 * (5.0 * psi).cos()
        + a1 * (1.0 - a3) * (3.0 * psi).cos()
        + ((6.0 - 3.0 * a1) * a3 * a3 + (a1 * a1 - 3.0 * a1) * a3 + a1 * a1) * psi.cos();
    let bb = -2.0 * a3 * (5.0 * psi).sin()
        + a1 * (1.0 - a3) * (3.0 * psi).sin()
        + ((6.0 + 3.0 * a1) * a3 * a3 + (3.0 * a1 + a1 * a1) * a3 + a1 * a1) * psi.sin();
    let sigma = s.sigma;
    let f1 = 0.5 * (1.0 + (20.0 * (sigma - 0.7)).tanh());
    let f2 = 0.5 * (1.0 - (PI * sigma).cos())
        - 1.5 * (1.0 - (-5.0 * (1.0 - sigma)).exp()) * (PI * sigma).sin().powi(2);
    let f3 = 1.0 + 4.0 * (-1.65e5 * (1.0 - sigma).powi(2)).exp();
    let ogd = s.og / d;
    let h0 = s.h0();
    let h0p = h0 / (1.0 - ogd);
    let sigp = (sigma - ogd) / (1.0 - ogd);
    let gamma = PI.sqrt() * f3 * (r + 2.0 * m / h * (aa * aa + bb * bb).sqrt())
        / (2.0 * d * (1.0 - ogd) * (h0p * sigp).sqrt());
    let c_p = 0.5 * (0.87 * (-gamma).exp() - 4.0 * (-0.187 * gamma).exp() + 3.0);
    let rd = s.bilge_radius / d;
    let c_r = ((1.0 - f1 * rd) * (1.0 - ogd) + f2 * (h0 - f1 * rd).powi(2)) * c_p * (r / d).powi(2);
    EddyCoefficient {
        c_r,
        gamma,
        c_p,
        r_max: r,
        psi,
        f: [f1, f2, f3],
    }
}

/// Sectional eddy damping at zero speed, equivalent linear (eq. 2.19):
/// B′44E0 = (4/(3π)) ρ d⁴ ω φa C_R, in N·m·s/(rad·m). (From eq. 2.18,
/// M′ = ½ ρ d⁴ C_R φ̇|φ̇| per metre, linearised by eq. 2.3.)
pub fn eddy_section_zero_speed(rho: f64, d: f64, omega: f64, phi_a: f64, c_r: f64) -> f64 {
    4.0 / (3.0 * PI) * rho * d.powi(4) * omega * phi_a * c_r
}

/// The barge formula of Ikeda et al. (1993) for the eddy damping of a very
/// flat, sharp-cornered section at zero speed (eq. 2.22), per metre:
/// B′44E0 = (2/π) ρ d⁴ (H0² + 1 − OG/d) {H0² + (1 − OG/d)²} φa ω.
///
/// OCR reading: the OCR formula carries a factor L although it is primed
/// (sectional); ρ L d⁴ ω is N·m·s, a 3-D coefficient. Per metre the L is
/// dropped (the 3-D form is its integral over the length).
pub fn eddy_barge_section(rho: f64, d: f64, h0: f64, og: f64, omega: f64, phi_a: f64) -> f64 {
    let q = 1.0 - og / d;
    2.0 / PI * rho * d.powi(4) * (h0 * h0 + 1.0 - og / d) * (h0 * h0 + q * q) * phi_a * omega
}

/// The speed reduction of the eddy damping (eq. 2.21):
/// B_E / B_E0 = (0.04K)² / (1 + (0.04K)²), K = ωL/V the reduced frequency;
/// 1 at V = 0.
pub fn eddy_speed_factor(omega: f64, length: f64, speed: f64) -> f64 {
    if speed <= 0.0 {
        return 1.0;
    }
    let k = 0.04 * omega * length / speed;
    k * k / (1.0 + k * k)
}

/// Kato's friction damping at zero speed (eq. 2.12–2.16): Kato's
/// effective Reynolds number Re = 0.512 r_f² φa² ω / ν (2.12), the laminar
/// (Blasius) coefficient C_f = 1.328 Re^{−1/2}, written by Hughes as
/// C_f = 1.328 (3.22 r_f² φa² / (T_R ν))^{−1/2} with T_R = 2π/ω (2.13;
/// 3.22/(2π) = 0.5125, the same number), and
/// B44F0 = (4/(3π)) ρ S_f r_f³ φa ω C_f (2.14) in N·m·s/rad, with Kato's
/// regressions r_f = [(0.887 + 0.145 C_B)(1.7 d + C_B B) − 2 OG]/π (2.15)
/// and S_f = L (1.7 d + C_B B) (2.16).
///
/// The OCR's eq. 2.14 is primed (sectional) but contains S_f, a whole
/// hull's wetted area (2.16 has L in it): it is the 3-D coefficient, as
/// eq. 2.17's text says ("B44F0 … obtained by integrating"); we use it as
/// such. The −2 OG of eq. 2.15 is right for OG positive downward: a roll
/// axis lower in the section is nearer the bottom (checked on a
/// semicircle in the tests: r_f ≈ radius at OG = 0).
pub fn friction_zero_speed(p: &FrictionInput) -> Friction {
    let girth = 1.7 * p.draught + p.cb * p.beam;
    let r_f = ((0.887 + 0.145 * p.cb) * girth - 2.0 * p.og) / PI;
    let s_f = p.length * girth;
    let re = 0.512 * r_f * r_f * p.phi_a * p.phi_a * p.omega / p.nu;
    let c_f = 1.328 / re.sqrt();
    let b = 4.0 / (3.0 * PI) * p.rho * s_f * r_f.powi(3) * p.phi_a * p.omega * c_f;
    Friction {
        r_f,
        s_f,
        reynolds: re,
        c_f,
        b44f0: b,
    }
}

/// Inputs of [`friction_zero_speed`] (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionInput {
    /// Water density ρ (kg/m³).
    pub rho: f64,
    /// Kinematic viscosity ν (m²/s).
    pub nu: f64,
    /// Length L (m).
    pub length: f64,
    /// Beam B (m).
    pub beam: f64,
    /// Draught d (m).
    pub draught: f64,
    /// Block coefficient C_B.
    pub cb: f64,
    /// OG, positive downward (m).
    pub og: f64,
    /// Roll amplitude (rad).
    pub phi_a: f64,
    /// Roll frequency (rad/s).
    pub omega: f64,
}

/// Kato's friction damping and its pieces.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Friction {
    /// Mean radius r_f from the roll axis to the hull (m), eq. 2.15.
    pub r_f: f64,
    /// Wetted surface S_f (m²), eq. 2.16.
    pub s_f: f64,
    /// Kato's effective Reynolds number, eq. 2.12.
    pub reynolds: f64,
    /// Friction coefficient C_f, eq. 2.13.
    pub c_f: f64,
    /// B44F0 (N·m·s/rad), eq. 2.14.
    pub b44f0: f64,
}

/// Tamiya's speed correction of the friction damping (eq. 2.17):
/// B44F / B44F0 = 1 + 4.1 V/(ω L).
pub fn friction_speed_factor(omega: f64, length: f64, speed: f64) -> f64 {
    1.0 + 4.1 * speed.max(0.0) / (omega * length)
}

/// κ of the lift slope (eq. 2.11) from the midship coefficient C_M:
/// 0 for C_M ≤ 0.92, 0.1 up to 0.97, 0.3 up to 0.99. Above 0.99 the seed
/// gives nothing; 0.3 is kept and [`kappa_in_range`] says so.
pub fn lift_kappa(cm: f64) -> f64 {
    if cm <= 0.92 {
        0.0
    } else if cm <= 0.97 {
        0.1
    } else {
        0.3
    }
}

/// Whether C_M lies in the range eq. 2.11 tabulates (≤ 0.99).
pub fn kappa_in_range(cm: f64) -> bool {
    cm <= 0.99
}

/// The hull-lift damping (eq. 2.10–2.11), N·m·s/rad:
/// B44L = (ρ/2) V L d k_N l0 l_R [1 − 1.4 OG/l_R + 0.7 OG²/(l0 l_R)],
/// l0 = 0.3 d, l_R = 0.5 d, k_N = 2π d/L + κ(4.1 B/L − 0.045).
/// Linear in V, so 0 at V = 0.
///
/// OCR reading: the OCR prints the last term as `0.7 OG/(l0 l_R)`, which
/// has the dimension 1/m inside a bracket of pure numbers; `OG²` (as the
/// multi-hull form of the same formula, eq. 2.47, prints it) is the only
/// consistent reading.
pub fn lift(rho: f64, speed: f64, length: f64, beam: f64, d: f64, cm: f64, og: f64) -> f64 {
    let l0 = 0.3 * d;
    let lr = 0.5 * d;
    let kn = 2.0 * PI * d / length + lift_kappa(cm) * (4.1 * beam / length - 0.045);
    0.5 * rho
        * speed
        * length
        * d
        * kn
        * l0
        * lr
        * (1.0 - 1.4 * og / lr + 0.7 * og * og / (l0 * lr))
}

/// The forward-speed factor of the wave damping (eq. 2.8–2.9):
/// B44W/B44W0 = ½[(A2 + 1) + (A2 − 1) tanh{20(Ω − 0.3)} +
/// (2A1 − A2 − 1) exp{−150(Ω − 0.25)²}], Ω = Vω/g, ξd = ω²d/g,
/// A1 = 1 + ξd^{−1.2} e^{−2ξd}, A2 = 0.5 + ξd^{−1} e^{−2ξd}.
///
/// OCR reading: the OCR prints `tanh(20Ω − 0.3)`, which gives a factor
/// ½[(A2 + 1) − 0.29(A2 − 1)] ≠ 1 at V = 0; Ikeda's `tanh{20(Ω − 0.3)}`
/// gives 1 at V = 0, as a speed correction must (to 10⁻³ for ξd ≥ 0.25;
/// the Gaussian bump's tail leaves 0.3 % at ξd = 0.04).
pub fn wave_speed_factor(omega: f64, draught: f64, speed: f64, g: f64) -> f64 {
    let big = speed.max(0.0) * omega / g;
    let xi = omega * omega * draught / g;
    let e = (-2.0 * xi).exp();
    let a1 = 1.0 + xi.powf(-1.2) * e;
    let a2 = 0.5 + e / xi;
    0.5 * ((a2 + 1.0)
        + (a2 - 1.0) * (20.0 * (big - 0.3)).tanh()
        + (2.0 * a1 - a2 - 1.0) * (-150.0 * (big - 0.25).powi(2)).exp())
}

/// The bilge radius of a section from its area coefficient (eq. 2.32),
/// for a section made of a vertical side, a flat bottom and a quarter
/// circle: R = 2d √(H0(σ − 1)/(π − 4)), limited to d (H0 ≥ 1) or B/2
/// (H0 < 1). 0 for σ ≥ 1.
pub fn bilge_radius_from_sigma(beam: f64, d: f64, sigma: f64) -> f64 {
    let h0 = beam / (2.0 * d);
    if sigma >= 1.0 {
        return 0.0;
    }
    let r = 2.0 * d * (h0 * (sigma - 1.0) / (PI - 4.0)).sqrt();
    r.min(d).min(0.5 * beam)
}

/// Bilge-keel damping of one section at zero speed, per metre of keel,
/// N·m·s/(rad·m): the normal force (eq. 2.24–2.26) and the hull pressure
/// (eq. 2.27–2.31) of a pair of keels of breadth b_BK, on a section of
/// vertical sides, flat bottom and bilge radius R, the keels at the middle
/// of the bilge arc.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BilgeKeelSection {
    /// l: roll axis to the bilge keel (m), eq. 2.31.
    pub l: f64,
    /// f: the flow-velocity factor at the bilge, eq. 2.26.
    pub f: f64,
    /// C_D of the normal force, eq. 2.24.
    pub c_d: f64,
    /// B′44BKN0 (N·m·s/(rad·m)), eq. 2.25.
    pub normal: f64,
    /// B′44BKH0 (N·m·s/(rad·m)), eq. 2.28.
    pub hull_pressure: f64,
}

/// [`BilgeKeelSection`] of a section (see there).
///
/// ```text
/// l   = d √({H0 − 0.293 R/d}² + {1 − OG/d − 0.293 R/d}²)        (2.31)
/// f   = 1 + 0.3 exp{−160(1 − σ)}                                   (2.26)
/// C_D = 22.5 b_BK/(π l φa f) + 2.4                                 (2.24)
/// B′N = (8/(3π)) ρ l³ ω φa b_BK f² C_D                             (2.25)
/// S0  = 0.3 π f l φa + 1.95 b_BK                                   (2.27)
/// C_p⁺ = 1.2, C_p⁻ = 1.2 − C_D                                     (2.29)
/// ∫ C_p l_p dG = d² (−A0 C_p⁻ + B0 C_p⁺)                           (2.30)
/// B′H = (4/(3π)) ρ l² f² ω φa ∫ C_p l_p dG                         (2.28)
/// ```
/// with m1 = R/d, m2 = OG/d, m3 = 1 − m1 − m2, m4 = H0 − m1,
/// m5 = (0.414 H0 + 0.0651 m1² − (0.382 H0 + 0.0106) m1)/((H0 − 0.215 m1)(1 − 0.215 m1)),
/// m6 = (0.414 + 0.0651 m1² − (0.382 + 0.0106 H0) m1)/((H0 − 0.215 m1)(1 − 0.215 m1)),
/// m7 = S0/d − 0.25π m1 (S0 > 0.25πR, else 0),
/// m8 = m7 + 0.414 m1 (S0 > 0.25πR) or m7 + 1.414 m1 (1 − cos(S0/R)),
/// A0 = (m3 + m4) m8 − m7²,
/// B0 = m4³/(3(H0 − 0.215 m1)) + (1 − m1)²(2m3 − m2)/(6(1 − 0.215 m1)) + m1(m3 m5 + m4 m6).
///
/// OCR readings: (1) eq. 2.25 prints `f C_D`: the normal force of a pair
/// is 2·½ρ C_D b_BK (f l φ̇)², quadratic in the local velocity f l φ̇, whose
/// moment l·… linearised by eq. 2.3 is (8/(3π)) ρ l³ ω φa b_BK f² C_D, so
/// f² (eq. 2.28 has f² too). (2) B0's first term prints `m2²/(3(H0 −
/// 0.215m1))`: B0 is the moment of the front-face pressure C_p⁺ falling
/// linearly to 0 at the waterline and at the centre line; the side wall
/// gives d²(1 − m1)²(2m3 − m2)/(6(1 − 0.215m1)) (the OCR's second term,
/// derived here exactly), and the bottom, by the same integral with the
/// lever y, d² m4³/(3(H0 − 0.215 m1)) — every term then has degree 2 in
/// the ratios, which the OCR's m2² (degree 1, and independent of the
/// bottom's width) has not. (3) m6's numerator prints `0.414 H0`: m5 and
/// m6 are the levers of the arc's pressure on the side and the bottom, the
/// same expression with H0 and 1 exchanged, as the m1-term
/// `(0.382 + 0.0106 H0)` against m5's `(0.382 H0 + 0.0106)` shows; so m6
/// starts with 0.414. (At H0 = 1 both readings agree.) The keels' wave
/// part (eq. 2.35) is a proportionality without its constant and is not
/// computed.
pub fn bilge_keel_section(
    s: &IkedaSection,
    rho: f64,
    b_bk: f64,
    omega: f64,
    phi_a: f64,
) -> BilgeKeelSection {
    let d = s.draught;
    let h0 = s.h0();
    let r = s.bilge_radius;
    let k = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
    let l = d * ((h0 - k * r / d).powi(2) + (1.0 - s.og / d - k * r / d).powi(2)).sqrt();
    let f = 1.0 + 0.3 * (-160.0 * (1.0 - s.sigma)).exp();
    let c_d = 22.5 * b_bk / (PI * l * phi_a * f) + 2.4;
    let normal = EQUIV * rho * l.powi(3) * omega * phi_a * b_bk * f * f * c_d;
    let s0 = 0.3 * PI * f * l * phi_a + 1.95 * b_bk;
    let cp_plus = 1.2;
    let cp_minus = 1.2 - c_d;
    let m1 = r / d;
    let m2 = s.og / d;
    let m3 = 1.0 - m1 - m2;
    let m4 = h0 - m1;
    let den = (h0 - 0.215 * m1) * (1.0 - 0.215 * m1);
    let m5 = (0.414 * h0 + 0.0651 * m1 * m1 - (0.382 * h0 + 0.0106) * m1) / den;
    let m6 = (0.414 + 0.0651 * m1 * m1 - (0.382 + 0.0106 * h0) * m1) / den;
    let arc = 0.25 * PI * r;
    let (m7, m8) = if s0 > arc {
        let m7 = s0 / d - 0.25 * PI * m1;
        (m7, m7 + 0.414 * m1)
    } else {
        let m7 = 0.0;
        let m8 = if r > 0.0 {
            m7 + 1.414 * m1 * (1.0 - (s0 / r).cos())
        } else {
            m7
        };
        (m7, m8)
    };
    let a0 = (m3 + m4) * m8 - m7 * m7;
    let b0 = m4.powi(3) / (3.0 * (h0 - 0.215 * m1))
        + (1.0 - m1).powi(2) * (2.0 * m3 - m2) / (6.0 * (1.0 - 0.215 * m1))
        + m1 * (m3 * m5 + m4 * m6);
    let integral = d * d * (-a0 * cp_minus + b0 * cp_plus);
    let hull_pressure = 4.0 / (3.0 * PI) * rho * l * l * f * f * omega * phi_a * integral;
    BilgeKeelSection {
        l,
        f,
        c_d,
        normal,
        hull_pressure,
    }
}

/// The lift of a pair of bilge keels at forward speed (eq. 2.33–2.34,
/// Jones's slender-wing theory), N·m·s/rad: u = l1 φa ω, α = atan(u/V),
/// V_R = √(V² + u²), L_BK = π ρ α V_R² b_BK²/2 (one keel),
/// B44BKL = 2 L_BK l1/(φa ω). 0 at V = 0 (the zero-speed flow round the
/// keels is the normal-force component). Returns (B44BKL, α).
pub fn bilge_keel_lift(
    rho: f64,
    speed: f64,
    l1: f64,
    b_bk: f64,
    omega: f64,
    phi_a: f64,
) -> (f64, f64) {
    if speed <= 0.0 {
        return (0.0, 0.0);
    }
    let u = l1 * phi_a * omega;
    let alpha = (u / speed).atan();
    let vr2 = speed * speed + u * u;
    let lift = PI * rho * alpha * vr2 * b_bk * b_bk / 2.0;
    (2.0 * lift * l1 / (phi_a * omega), alpha)
}

/// Non-dimensional damping (eq. 2.4): B̂44 = B44/(ρ∇B²) √(B/(2g)).
pub fn b_hat(b44: f64, rho: f64, volume: f64, beam: f64, g: f64) -> f64 {
    b44 / (rho * volume * beam * beam) * (beam / (2.0 * g)).sqrt()
}

/// The inverse of [`b_hat`]: B44 (N·m·s/rad) from B̂44.
pub fn b_from_hat(b_hat: f64, rho: f64, volume: f64, beam: f64, g: f64) -> f64 {
    b_hat * rho * volume * beam * beam / (beam / (2.0 * g)).sqrt()
}

/// Non-dimensional frequency (eq. 2.5): ω̂ = ω √(B/(2g)).
pub fn omega_hat(omega: f64, beam: f64, g: f64) -> f64 {
    omega * (beam / (2.0 * g)).sqrt()
}

/// Bertin's N from B̂44 (eq. 2.6), for the decrement Δφ = N φa² per single
/// swing with the angles in degrees (Bertin's definition), by equal energy
/// loss over a half cycle: B44 π ω φa²/2 = ρg∇GM φa Δφ, which gives
/// B̂44 = GM φa[deg] N / (π B ω̂), so N = π B ω̂ B̂44 / (GM φa[deg]).
///
/// OCR reading: the OCR prints B̂44 = GM φa N/(180 B ω̂). With φa in
/// radians the energy balance above gives 180 GM φa N/(π² B ω̂); the
/// printed form matches neither convention for φa, so the factor is taken
/// from the derivation (a test checks it on a simulated decrement).
pub fn bertin_n(b_hat: f64, gm: f64, phi_a: f64, beam: f64, omega_hat: f64) -> f64 {
    PI * beam * omega_hat * b_hat / (gm * phi_a.to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn box_section(r: f64, sigma: f64) -> IkedaSection {
        let (a1, a3) = crate::strip::section::lewis_coefficients(1.25, sigma).unwrap();
        IkedaSection {
            beam: 0.28,
            draught: 0.112,
            sigma,
            a1,
            a3,
            bilge_radius: r,
            og: 0.0,
        }
    }

    #[test]
    fn h_is_the_squared_map_derivative() {
        // z(ψ) = M[(1 + a1) sin ψ − a3 sin 3ψ] + i M[(1 − a1) cos ψ + a3 cos 3ψ]:
        // |dz/dψ|²/M² must equal H of eq. 2.20
        for (a1, a3) in [(0.1, -0.14), (-0.2, 0.05), (0.3, 0.1)] {
            for psi in [0.0, 0.3, 0.8, 1.2, 1.5] {
                let dx = (1.0 + a1) * f64::cos(psi) - 3.0 * a3 * f64::cos(3.0 * psi);
                let dy = -(1.0 - a1) * f64::sin(psi) - 3.0 * a3 * f64::sin(3.0 * psi);
                let h: f64 = 1.0
                    + a1 * a1
                    + 9.0 * a3 * a3
                    + 2.0 * a1 * (1.0 - 3.0 * a3) * f64::cos(2.0 * psi)
                    - 6.0 * a3 * f64::cos(4.0 * psi);
                assert!((dx * dx + dy * dy - h).abs() < 1e-12, "{a1} {a3} {psi}");
            }
        }
    }

    #[test]
    fn rmax_is_the_farthest_point_of_the_lewis_contour() {
        let s = box_section(0.0, 1.0);
        let e = eddy_coefficient(&s);
        let map = crate::strip::section::Mapping {
            m: s.beam / (2.0 * (1.0 + s.a1 + s.a3)),
            a: vec![s.a1, s.a3],
        };
        let far = (0..=2000)
            .map(|i| {
                let (y, z) = map.point(0.5 * PI * i as f64 / 2000.0);
                (y * y + z * z).sqrt()
            })
            .fold(0.0, f64::max);
        assert!((e.r_max - far).abs() < 1e-6 * far, "{} {far}", e.r_max);
    }

    #[test]
    fn speed_factors_are_one_at_zero_speed() {
        assert_eq!(eddy_speed_factor(5.0, 2.0, 0.0), 1.0);
        assert_eq!(friction_speed_factor(5.0, 2.0, 0.0), 1.0);
        // the tanh term is −1 to 10⁻⁵ at Ω = 0; the bump exp{−150·0.25²}
        // = 8.5·10⁻⁵ times (2A1 − A2 − 1) is what is left: small unless
        // ξd is small (A1 grows as ξd^−1.2)
        for (w, tol) in [(2.0, 4e-3), (5.0, 5e-4), (10.0, 1e-4)] {
            let f = wave_speed_factor(w, 0.1, 0.0, 9.81);
            assert!((f - 1.0).abs() < tol, "{w}: {f}");
        }
    }

    #[test]
    fn bilge_radius_round_trips_the_area() {
        let (b, d, r): (f64, f64, f64) = (0.28, 0.112, 0.02);
        let sigma = 1.0 - (4.0 - PI) * r * r / (2.0 * b * d);
        assert!((bilge_radius_from_sigma(b, d, sigma) - r).abs() < 1e-12);
    }
}

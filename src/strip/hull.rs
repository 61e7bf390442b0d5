//! A hull as a set of stations along x, and its hydrostatics by
//! integration over the stations (REFERENCE §2: A_wp = 2∫y_w dx,
//! ∇ = ∫S dx, centres and the waterplane's longitudinal inertia).
//!
//! Axes: x from the aft perpendicular, forward positive (m); z up from the
//! base line (m); sections symmetric about the centre plane; the design
//! waterline at z = T (the draught).
//!
//! Two levels live here: [`Station`] and [`hydrostatics`], the mapped
//! sections alone (the Davidson-A check of REFERENCE §2), and [`Hull`], a
//! hull as loaded from a hull file (`hullfile`), with its mass properties,
//! each station's contour and its mapping; [`Hull::hydrostatics`] gives the
//! particulars and the linear restoring coefficients about the CG
//! (C33, C35 = C53, C55 of Beukelman's equations, REFERENCE §2, whose
//! negatives are Hallberg's linear b_z, p_z, p_θ, b_θ of eq. 33; the
//! conventions are on [`HullHydrostatics`]).
//!
//! Also here: [`integrate`], the quadrature along x every strip integral
//! uses (Simpson's rule and its non-uniform form), and the exact polygon
//! cut of a station's contour at any waterline ([`immersion`],
//! [`half_breadth_at`]) that the exact and non-linear hydrostatics
//! ([`super::nonlinear`], Hallberg App. 6) are built on. Units SI (m, kg,
//! kg/m³, m/s²).

use super::section::Mapping;

/// A station given by its conformal mapping alone (no offsets): the
/// input of [`hydrostatics`], as for the Davidson-A sections of
/// Beukelman's Table 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Station {
    /// From the aft perpendicular (m).
    pub x: f64,
    /// The mapped section at the design waterline; its half-breadth and
    /// area give the waterplane and the displacement.
    pub section: Mapping,
}

/// Hydrostatics of the hull at its waterline.
#[derive(Debug, Clone, PartialEq)]
pub struct Hydrostatics {
    /// Displaced volume (m³).
    pub volume: f64,
    /// Centre of buoyancy from the aft perpendicular (m).
    pub lcb: f64,
    /// Waterplane area (m²).
    pub awp: f64,
    /// Centre of flotation from the aft perpendicular (m).
    pub lcf: f64,
    /// Longitudinal second moment of the waterplane about the centre of
    /// flotation (m⁴).
    pub il: f64,
}

/// ∫ f dx over the stations by piecewise quadratics: Simpson's rule over
/// each pair of intervals (its non-uniform form where the spacing varies,
/// so it is exact for quadratics), and, for an odd number of intervals, the
/// quadratic through the last three points over the last interval. With
/// equal intervals and an even count this is the classical Simpson's rule
/// (exact for cubics). A pair whose intervals differ by more than a factor
/// 3, and a grid of two points, use the trapezoidal rule (the quadratic
/// weights would turn negative). `x` must be increasing.
pub fn integrate(x: &[f64], f: &[f64]) -> f64 {
    let n = x.len().min(f.len());
    if n < 2 {
        return 0.0;
    }
    let trap = |i: usize| 0.5 * (f[i] + f[i + 1]) * (x[i + 1] - x[i]);
    if n == 2 {
        return trap(0);
    }
    let uneven = |h0: f64, h1: f64| h0 > 3.0 * h1 || h1 > 3.0 * h0;
    let mut s = 0.0;
    let mut i = 0;
    while i + 2 < n {
        let (h0, h1) = (x[i + 1] - x[i], x[i + 2] - x[i + 1]);
        if uneven(h0, h1) {
            s += trap(i) + trap(i + 1);
        } else {
            s += (h0 + h1) / 6.0
                * ((2.0 - h1 / h0) * f[i]
                    + (h0 + h1) * (h0 + h1) / (h0 * h1) * f[i + 1]
                    + (2.0 - h0 / h1) * f[i + 2]);
        }
        i += 2;
    }
    if i + 1 < n {
        // one interval left, [x[n−2], x[n−1]]: the quadratic through the
        // last three points
        let (h0, h1) = (x[n - 2] - x[n - 3], x[n - 1] - x[n - 2]);
        if uneven(h0, h1) {
            s += trap(n - 2);
        } else {
            s += -h1 * h1 * h1 / (6.0 * h0 * (h0 + h1)) * f[n - 3]
                + h1 * (h1 + 3.0 * h0) / (6.0 * h0) * f[n - 2]
                + h1 * (2.0 * h1 + 3.0 * h0) / (6.0 * (h0 + h1)) * f[n - 1];
        }
    }
    s
}

impl Station {
    /// The station at `x` (m from the aft perpendicular) with the mapped
    /// `section`.
    pub fn new(x: f64, section: Mapping) -> Self {
        Station { x, section }
    }
}

/// Hydrostatics of a hull given by its mapped stations (ordered aft to
/// forward): ∇ = ∫S dx with S the mapping's area, LCB, A_wp = ∫2y_w dx,
/// LCF and I_L about the LCF, by [`integrate`]. No mass properties, so no
/// restoring coefficients; for a loaded hull use [`Hull::hydrostatics`].
pub fn hydrostatics(stations: &[Station]) -> Hydrostatics {
    let x: Vec<f64> = stations.iter().map(|s| s.x).collect();
    let area: Vec<f64> = stations.iter().map(|s| s.section.area()).collect();
    let yw: Vec<f64> = stations.iter().map(|s| s.section.half_breadth()).collect();
    let volume = integrate(&x, &area);
    let mx: Vec<f64> = x.iter().zip(&area).map(|(x, a)| x * a).collect();
    let lcb = integrate(&x, &mx) / volume;
    let b: Vec<f64> = yw.iter().map(|y| 2.0 * y).collect();
    let awp = integrate(&x, &b);
    let bx: Vec<f64> = x.iter().zip(&b).map(|(x, b)| x * b).collect();
    let lcf = integrate(&x, &bx) / awp;
    let bxx: Vec<f64> = x
        .iter()
        .zip(&b)
        .map(|(x, b)| (x - lcf) * (x - lcf) * b)
        .collect();
    let il = integrate(&x, &bxx);
    Hydrostatics {
        volume,
        lcb,
        awp,
        lcf,
        il,
    }
}

/// A hull as loaded from a hull file (`diagrams/hulls/README.md`): its
/// particulars, mass properties and stations. Units SI throughout.
#[derive(Debug, Clone, PartialEq)]
pub struct Hull {
    /// The hull's name for reports and plot titles: the file's `name`, or
    /// the file's stem when it has none.
    pub name: String,
    /// Length between perpendiculars (m).
    pub lpp: f64,
    /// Design draught T (m): the waterline lies T above the base line.
    pub draught: f64,
    /// Water density ρ (kg/m³).
    pub rho: f64,
    /// Acceleration of gravity g (m/s²).
    pub g: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of gravity above the base line (m).
    pub kg: f64,
    /// Centre of gravity from the aft perpendicular, forward positive (m).
    pub lcg: f64,
    /// Pitch radius of gyration about the CG (m).
    pub kyy: f64,
    /// Forward speed (m/s).
    pub speed: f64,
    /// Stations, aft to forward (x increasing).
    pub stations: Vec<HullStation>,
    /// What roll needs beyond the rest (the hull file's optional `roll:`
    /// block and the stations' `bilge_radius`): empty by default.
    pub roll: RollProperties,
    /// Findings about the file that do not stop its use (poor close fits,
    /// a hull that would not float at its draught with its mass, …).
    pub warnings: Vec<crate::source::Diagnostic>,
}

/// The roll properties of a [`Hull`] (hull file `roll:`, all optional;
/// `diagrams/hulls/README.md`). SI: m, m².
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct RollProperties {
    /// Roll radius of gyration about the CG, k_xx (m): for the roll
    /// inertia and the natural roll frequency.
    pub kxx: Option<f64>,
    /// A pair of bilge keels (one each side), if fitted.
    pub bilge_keels: Option<BilgeKeels>,
    /// Bilge radius R per station (m), in the order of `stations`; `None`
    /// where the file gives none (Ikeda's R from the area coefficient,
    /// seed 001 eq. 2.32, is used there).
    pub bilge_radius: Vec<Option<f64>>,
    /// Lateral appendages (skeg, rudder), if given.
    pub appendages: Vec<Appendage>,
}

/// A pair of bilge keels (seed 001 §2.2.5.1), m.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BilgeKeels {
    /// Length along the hull (m).
    pub length: f64,
    /// Breadth (height normal to the hull) b_BK (m).
    pub breadth: f64,
    /// x of the keels' middle, from the AP (m).
    pub x_mid: f64,
    /// Girth position: distance along the section contour from the keel
    /// centre line to the bilge keel's root (m), if given. Ikeda's method
    /// places the keels at the middle of the bilge arc; a given girth is
    /// checked against that (see `crate::roll`).
    pub girth: Option<f64>,
}

/// A lateral appendage as its lateral (profile) area.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Appendage {
    /// `skeg` or `rudder`.
    pub kind: String,
    /// Lateral area (m²).
    pub area: f64,
    /// x of its centre from the AP (m).
    pub x: f64,
}

/// One station of a [`Hull`].
#[derive(Debug, Clone, PartialEq)]
pub struct HullStation {
    /// From the aft perpendicular, forward positive (m).
    pub x: f64,
    /// The section's conformal mapping at the design waterline; `None`
    /// where the section is degenerate (zero or tiny breadth or draught,
    /// e.g. at the ends), where it has no added mass or damping.
    pub mapping: Option<Mapping>,
    /// RMS distance (m) of the offsets from the mapped contour, for
    /// close-fit mappings of offsets; `None` for mappings given by their
    /// coefficients.
    pub fit_error: Option<f64>,
    /// Half-breadth y_w at the design waterline (m).
    pub half_breadth: f64,
    /// The half-section contour (y ≥ 0, z above the base line), from the
    /// keel up to above the design waterline, for exact hydrostatics at any
    /// waterline; taken as wall-sided (vertical) above its last point.
    pub contour: Vec<(f64, f64)>,
}

/// The part of a section below a waterline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Immersion {
    /// Sectional area, both sides (m²).
    pub area: f64,
    /// Height of its centroid above the base line (m); the level itself
    /// when the area is zero.
    pub zc: f64,
}

/// Area and centroid of a half-section contour below the level `z` (m
/// above base), both sides. The contour runs from the keel up; it is
/// closed along the centre plane (and, where its first point lies off the
/// centre plane, horizontally at that point's height: a flat bottom) and
/// continued vertically above its last point. Exact for the polygon through
/// the points, whatever the shape (bulbs, tumblehome).
pub fn immersion(contour: &[(f64, f64)], z: f64) -> Immersion {
    let empty = Immersion { area: 0.0, zc: z };
    let (Some(&first), Some(&last)) = (contour.first(), contour.last()) else {
        return empty;
    };
    let mut poly: Vec<(f64, f64)> = Vec::with_capacity(contour.len() + 4);
    if first.0 != 0.0 {
        poly.push((0.0, first.1));
    }
    poly.extend_from_slice(contour);
    let top = if z > last.1 {
        poly.push((last.0, z));
        z
    } else {
        last.1
    };
    poly.push((0.0, top));
    // clip to z' ≤ z (one half-plane of Sutherland–Hodgman: correct for any
    // simple polygon)
    let mut clipped: Vec<(f64, f64)> = Vec::with_capacity(poly.len() + 4);
    for i in 0..poly.len() {
        let p = poly[i];
        let q = poly[(i + 1) % poly.len()];
        let pin = p.1 <= z;
        let qin = q.1 <= z;
        if pin {
            clipped.push(p);
        }
        if pin != qin {
            let t = (z - p.1) / (q.1 - p.1);
            clipped.push((p.0 + t * (q.0 - p.0), z));
        }
    }
    if clipped.len() < 3 {
        return empty;
    }
    let (mut a2, mut mz) = (0.0, 0.0);
    for i in 0..clipped.len() {
        let (y0, z0) = clipped[i];
        let (y1, z1) = clipped[(i + 1) % clipped.len()];
        let c = y0 * z1 - y1 * z0;
        a2 += c;
        mz += (z0 + z1) * c;
    }
    // shoelace: a2 = 2 × signed half area, mz = 6 × first moment
    let half = 0.5 * a2;
    if half.abs() < 1e-300 {
        return empty;
    }
    Immersion {
        area: 2.0 * half.abs(),
        zc: mz / (3.0 * a2),
    }
}

/// Half-breadth of a contour at the level `z` (m above base): the largest
/// y where the polygon through the points crosses the level (the contour is
/// wall-sided above its last point); 0 below the keel.
pub fn half_breadth_at(contour: &[(f64, f64)], z: f64) -> f64 {
    let Some(&last) = contour.last() else {
        return 0.0;
    };
    if z >= last.1 {
        return last.0;
    }
    let mut y: f64 = 0.0;
    for w in contour.windows(2) {
        let ((y0, z0), (y1, z1)) = (w[0], w[1]);
        if (z0 <= z && z <= z1) || (z1 <= z && z <= z0) {
            let yy = if (z1 - z0).abs() < 1e-15 {
                y0.max(y1)
            } else {
                y0 + (z - z0) / (z1 - z0) * (y1 - y0)
            };
            y = y.max(yy);
        }
    }
    y
}

/// Hydrostatics of a [`Hull`] at its design waterline, and the linear
/// restoring coefficients about the CG.
///
/// Convention (as Beukelman's, REFERENCE §2, written with all terms of
/// the body on the left): Σ_j (M_ij + A_ij) x_j'' + B_ij x_j' + C_ij x_j
/// = F_i, with x3 the heave of the CG (m, up) and x5 the pitch about the CG
/// (rad, bow down positive), and x_cg = x − LCG measured forward from the
/// CG. Then
///
/// ```text
/// C33 = ρ g A_wp
/// C35 = C53 = −ρ g ∫ 2 y_w x_cg dx = −ρ g A_wp (LCF − LCG)
/// C55 = ρ g ∫ 2 y_w x_cg² dx + ρ g ∇ (KB − KG)
///     = ρ g ∇ GM_L + ρ g A_wp (LCF − LCG)²
/// ```
///
/// C55 is the pitch stiffness about the CG with the CG held at its height:
/// the waterplane's inertia about the CG plus the (KB − KG)∇ term from the
/// buoyancy's line of action moving as the hull pitches. ρ g ∇ GM_L
/// (GM_L = KB + BM_L − KG, BM_L = I_L/∇ with I_L about the centre of
/// flotation) is the stiffness with heave free: C55 − C35²/C33 = ρ g ∇ GM_L.
/// The two differ by ρ g A_wp (LCF − LCG)², which vanishes only when the
/// centre of flotation lies below the CG. Beukelman's C = 2ρg∫y_w x² dx
/// (REFERENCE §2) leaves the (KB − KG) term out, as if the CG lay at the
/// centre of buoyancy; it is given as `c55_waterplane`.
///
/// With Hallberg's right-hand-side coefficients (eq. 32–33): b_z1 = −C33,
/// p_z1 = p_θ1 = −C35, b_θ1 = −C55. A centre of flotation aft of the CG
/// (LCF < LCG) gives C35 > 0: pitching bow down lifts the waterplane's
/// centre, the buoyancy falls and the net force is downward.
#[derive(Debug, Clone, PartialEq)]
pub struct HullHydrostatics {
    /// Displaced volume ∇ (m³).
    pub volume: f64,
    /// ρ∇ (kg): the mass the hull floats at its draught.
    pub buoyant_mass: f64,
    /// Centre of buoyancy from the aft perpendicular (m).
    pub lcb: f64,
    /// Centre of buoyancy above the base line (m).
    pub kb: f64,
    /// Waterplane area (m²).
    pub awp: f64,
    /// Centre of flotation from the aft perpendicular (m).
    pub lcf: f64,
    /// Longitudinal second moment of the waterplane about the centre of
    /// flotation (m⁴).
    pub il: f64,
    /// The same about the CG, ∫ 2 y_w x_cg² dx (m⁴).
    pub il_cg: f64,
    /// BM_L = I_L / ∇ (m).
    pub bml: f64,
    /// GM_L = KB + BM_L − KG (m).
    pub gml: f64,
    /// Block coefficient ∇ / (L_pp B T), with B the largest breadth at the
    /// waterline.
    pub cb: f64,
    /// Waterplane coefficient A_wp / (L_pp B).
    pub cwp: f64,
    /// Largest breadth at the waterline (m).
    pub beam: f64,
    /// C33 (N/m).
    pub c33: f64,
    /// C35 = C53 (N/rad, N m/m).
    pub c35: f64,
    /// C55 about the CG (N m/rad), see the type's documentation.
    pub c55: f64,
    /// ρ g ∫ 2 y_w x_cg² dx (N m/rad): Beukelman's C, without the
    /// (KB − KG) term.
    pub c55_waterplane: f64,
    /// ρ g ∇ GM_L (N m/rad): the pitch stiffness with heave free.
    pub c55_heave_free: f64,
}

impl Hull {
    /// Station positions (m from the AP).
    pub fn xs(&self) -> Vec<f64> {
        self.stations.iter().map(|s| s.x).collect()
    }

    /// Hydrostatics at the design waterline from the station contours
    /// (polygon areas below z = T, the waterline half-breadths), integrated
    /// along x with [`integrate`]. See [`HullHydrostatics`] for the
    /// conventions.
    pub fn hydrostatics(&self) -> HullHydrostatics {
        let x = self.xs();
        let cut: Vec<Immersion> = self
            .stations
            .iter()
            .map(|s| immersion(&s.contour, self.draught))
            .collect();
        let area: Vec<f64> = cut.iter().map(|c| c.area).collect();
        let volume = integrate(&x, &area);
        let along = |f: &dyn Fn(usize) -> f64| -> f64 {
            let v: Vec<f64> = (0..x.len()).map(f).collect();
            integrate(&x, &v)
        };
        let safe = |num: f64, den: f64, fallback: f64| {
            if den.abs() > 0.0 { num / den } else { fallback }
        };
        let lcb = safe(along(&|i| x[i] * area[i]), volume, self.lcg);
        let kb = safe(along(&|i| cut[i].zc * area[i]), volume, self.draught);
        let b: Vec<f64> = self.stations.iter().map(|s| 2.0 * s.half_breadth).collect();
        let awp = integrate(&x, &b);
        let lcf = safe(along(&|i| x[i] * b[i]), awp, self.lcg);
        let il = along(&|i| (x[i] - lcf).powi(2) * b[i]);
        let il_cg = along(&|i| (x[i] - self.lcg).powi(2) * b[i]);
        let first_cg = along(&|i| (x[i] - self.lcg) * b[i]);
        let bml = safe(il, volume, 0.0);
        let gml = kb + bml - self.kg;
        let beam = b.iter().cloned().fold(0.0, f64::max);
        let rg = self.rho * self.g;
        HullHydrostatics {
            volume,
            buoyant_mass: self.rho * volume,
            lcb,
            kb,
            awp,
            lcf,
            il,
            il_cg,
            bml,
            gml,
            cb: safe(volume, self.lpp * beam * self.draught, 0.0),
            cwp: safe(awp, self.lpp * beam, 0.0),
            beam,
            c33: rg * awp,
            c35: -rg * first_cg,
            c55: rg * (il_cg + volume * (kb - self.kg)),
            c55_waterplane: rg * il_cg,
            c55_heave_free: rg * volume * gml,
        }
    }

    /// Froude number V / √(g L_pp).
    pub fn froude_number(&self) -> f64 {
        self.speed / (self.g * self.lpp).sqrt()
    }

    /// Pitch moment of inertia m k_yy² (kg m²).
    pub fn iyy(&self) -> f64 {
        self.mass * self.kyy * self.kyy
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uneven_stations_integrate_quadratics_exactly() {
        let x = [0.0, 0.1, 0.35, 0.5, 0.8, 1.0];
        let f: Vec<f64> = x.iter().map(|x| 2.0 - x + 3.0 * x * x).collect();
        let exact = 2.0 - 0.5 + 1.0;
        assert!((integrate(&x, &f) - exact).abs() < 1e-12);
        // an odd count of intervals, equal spacing
        let x: Vec<f64> = (0..=5).map(|i| i as f64 * 0.2).collect();
        let f: Vec<f64> = x.iter().map(|x| 2.0 - x + 3.0 * x * x).collect();
        assert!((integrate(&x, &f) - exact).abs() < 1e-12);
    }

    #[test]
    fn immersion_of_a_box_a_bulb_and_a_flat_bottom() {
        // a box half-section 0.5 wide, 2 high, cut at 1.2
        let c = [(0.0, 0.0), (0.5, 0.0), (0.5, 2.0)];
        let im = immersion(&c, 1.2);
        assert!((im.area - 1.2).abs() < 1e-12 && (im.zc - 0.6).abs() < 1e-12);
        // the same without the keel point (flat bottom closed at its height)
        let im2 = immersion(&c[1..], 1.2);
        assert_eq!(im, im2);
        // above the contour's top: wall-sided
        let im3 = immersion(&c, 3.0);
        assert!((im3.area - 3.0).abs() < 1e-12);
        assert_eq!(immersion(&c, -1.0).area, 0.0);
        // a bulb: wide low down, narrow neck, wide at the top
        let b = [(0.0, 0.0), (0.4, 0.1), (0.1, 0.5), (0.6, 1.0), (0.6, 2.0)];
        let full = immersion(&b, 1.0).area;
        let (lo, hi) = (immersion(&b, 0.5).area, immersion(&b, 0.5 + 1e-6).area);
        assert!(full > hi && hi > lo);
        // width at the neck: the area grows at 2 × 0.1
        assert!(
            ((hi - lo) / 1e-6 - 0.2).abs() < 1e-4,
            "{}",
            (hi - lo) / 1e-6
        );
        assert!((half_breadth_at(&b, 0.5) - 0.1).abs() < 1e-12);
        assert!((half_breadth_at(&b, 1.5) - 0.6).abs() < 1e-12);
    }

    #[test]
    fn simpson_is_exact_for_cubics() {
        let x: Vec<f64> = (0..=10).map(|i| i as f64 * 0.3).collect();
        let f: Vec<f64> = x
            .iter()
            .map(|x| 1.0 + x - 2.0 * x * x + 0.5 * x * x * x)
            .collect();
        let l: f64 = 3.0;
        let exact = l + l * l / 2.0 - 2.0 * l.powi(3) / 3.0 + 0.5 * l.powi(4) / 4.0;
        assert!((integrate(&x, &f) - exact).abs() < 1e-12);
    }
}

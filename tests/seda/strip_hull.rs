//! Hull files and hull hydrostatics for the strip-theory back end: closed
//! forms (box barge, Wigley), Davidson-A from Beukelman's Table 1 (REFERENCE
//! §2), the parametric M/S Canada hull against Hallberg's Table 3 and App. 6
//! (REFERENCE §1), Hallberg's non-linear hydrostatics (eq. 30–32), and the
//! validation of broken hull files.

use seda::source::Diagnostics;
use seda::strip::hull::{Station, hydrostatics};
use seda::strip::hullfile::{Hull, load_hull, parse_hull};
use seda::strip::nonlinear::{self, Lever, NonlinearOptions};
use seda::strip::section::Mapping;
use std::path::Path;

const RHO: f64 = 1000.0;
const G: f64 = 9.80665;

fn hull_file(name: &str) -> Hull {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("diagrams/hulls")
        .join(name);
    load_hull(&p).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn parse(text: &str) -> Result<Hull, Diagnostics> {
    parse_hull(text, Path::new("t.yaml"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// A wall-sided hull of length `l`, depth 3 T, with the half-breadth `b(x)`
/// at `n` + 1 equally spaced stations, as a hull file.
fn box_text(l: f64, t: f64, kg: f64, lcg: f64, n: usize, b: impl Fn(f64) -> f64) -> String {
    let mut s = format!(
        "name: box\nlpp: {l}\ndraught: {t}\ndisplacement: from_hull\nkg: {kg}\nlcg: {lcg}\nkyy_over_lpp: 0.25\noffsets:\n"
    );
    for i in 0..=n {
        let x = l * i as f64 / n as f64;
        let y = b(x);
        s.push_str(&format!(
            "  - {{x: {x}, points: [[0, 0], [{y}, 0], [{y}, {}]]}}\n",
            3.0 * t
        ));
    }
    s
}

#[test]
fn box_barge_hydrostatics_are_the_closed_forms() {
    let (l, b, t, kg) = (2.0, 0.4, 0.1, 0.15);
    let h = parse(&box_text(l, t, kg, 1.0, 10, |_| b / 2.0)).unwrap();
    let s = h.hydrostatics();
    let vol = l * b * t;
    let il = b * l.powi(3) / 12.0;
    let kb = t / 2.0;
    let bml = il / vol;
    let gml = kb + bml - kg;
    assert!(rel(s.volume, vol) < 1e-12, "∇ {}", s.volume);
    assert!(rel(h.mass, RHO * vol) < 1e-12);
    assert!((s.kb - kb).abs() < 1e-12, "KB {}", s.kb);
    assert!((s.lcb - 1.0).abs() < 1e-12 && (s.lcf - 1.0).abs() < 1e-12);
    assert!(rel(s.awp, l * b) < 1e-12);
    assert!(rel(s.il, il) < 1e-12, "I_L {}", s.il);
    assert!(rel(s.bml, bml) < 1e-12 && rel(s.gml, gml) < 1e-12);
    assert!(rel(s.c33, RHO * G * l * b) < 1e-12);
    assert!(s.c35.abs() < 1e-9);
    assert!(rel(s.c55, RHO * G * vol * gml) < 1e-12, "C55 {}", s.c55);
    assert!(rel(s.c55_waterplane, RHO * G * il) < 1e-12);
    assert!(rel(s.c55_heave_free, RHO * G * vol * gml) < 1e-12);
    assert!(rel(s.cb, 1.0) < 1e-12 && rel(s.cwp, 1.0) < 1e-12);
    // every section of a box has a (close-fit) mapping
    assert!(h.stations.iter().all(|s| s.mapping.is_some()));
}

#[test]
fn pitch_heave_coupling_has_the_physical_sign() {
    // A wall-sided hull tapering from 0.5 m beam aft to 0.1 m forward: its
    // centre of flotation lies aft of midships. With the CG amidships, a
    // bow-down pitch (θ > 0) lifts the waterplane's centre, buoyancy is
    // lost and the net force is downward: F = −C35 θ < 0, so C35 > 0.
    let (l, t) = (2.0, 0.1);
    let hb = |x: f64| 0.25 - 0.2 * x / l;
    let h = parse(&box_text(l, t, t, 1.0, 20, hb)).unwrap();
    let s = h.hydrostatics();
    assert!(s.lcf < h.lcg, "LCF {} LCG {}", s.lcf, h.lcg);
    assert!(s.c35 > 0.0, "C35 {}", s.c35);
    // the planform is linear, so these are exact
    let awp = 2.0 * (0.25 - 0.1) * l;
    assert!(rel(s.awp, awp) < 1e-12);
    let want = -RHO * G * awp * (s.lcf - h.lcg);
    assert!(rel(s.c35, want) < 1e-12);
    // against the exact hydrostatics of the inclined hull
    let th = 1e-4;
    let (f, _) = nonlinear::force_moment(&h, 0.0, th, Lever::Earth);
    assert!(f < 0.0, "force {f}");
    assert!(rel(f, -s.c35 * th) < 1e-3, "{f} against {}", -s.c35 * th);
    let z = 1e-4;
    let (fz, mz) = nonlinear::force_moment(&h, z, 0.0, Lever::Earth);
    assert!(rel(fz, -s.c33 * z) < 1e-9);
    assert!(rel(mz, -s.c35 * z) < 1e-6, "{mz} against {}", -s.c35 * z);
    let (_, mt) = nonlinear::force_moment(&h, 0.0, th, Lever::Earth);
    assert!(rel(mt, -s.c55 * th) < 1e-3, "{mt} against {}", -s.c55 * th);
    // C55 − C35²/C33 is the heave-free pitch stiffness ρg∇GM_L
    assert!(rel(s.c55 - s.c35 * s.c35 / s.c33, s.c55_heave_free) < 1e-9);
}

#[test]
fn a_wall_sided_box_has_the_exact_polynomial() {
    // Symmetric box with the CG in the waterplane (KG = T): the force is
    // linear in z, F = −ρ g A_wp z / cos θ, and the moment is the wall-sided
    // formula M = −ρ g ∇ sin θ (GM_L + ½ BM_L tan²θ), so
    // b_z1 = −ρgA_wp, b_t1 = −ρg∇GM_L, b_t3 = −ρg∇(BM_L/2 − GM_L/6) and the
    // other terms vanish (up to the O(θ²) parts the polynomial lacks).
    let (l, b, t) = (2.0, 0.4, 0.1);
    let h = parse(&box_text(l, t, t, 1.0, 20, |_| b / 2.0)).unwrap();
    let s = h.hydrostatics();
    let nl = nonlinear::fit(&h, &NonlinearOptions::for_hull(&h)).unwrap();
    let v = |n: &str| nl.get(n).unwrap();
    let (zm, tm) = (nl.options.z_max, nl.options.theta_max);
    let fscale = s.c33 * zm;
    let mscale = s.c55 * tm;
    assert!(rel(v("b_z1"), -s.c33) < 1e-3, "b_z1 {}", v("b_z1"));
    assert!((v("b_z2") * zm * zm).abs() < 1e-9 * fscale);
    assert!((v("b_z3") * zm.powi(3)).abs() < 1e-3 * fscale);
    assert!((v("p_z1") * tm).abs() < 1e-9 * fscale);
    assert!((v("p_z2") * tm * tm).abs() < 1e-9 * fscale);
    assert!((v("p_zt") * zm * tm).abs() < 1e-9 * fscale);
    assert!(
        rel(v("b_t1"), -s.c55) < 1e-3,
        "b_t1 {} C55 {}",
        v("b_t1"),
        s.c55
    );
    let b3 = -RHO * G * s.volume * (s.bml / 2.0 - s.gml / 6.0);
    assert!(rel(v("b_t3"), b3) < 0.02, "b_t3 {} against {b3}", v("b_t3"));
    assert!((v("b_t2") * tm * tm).abs() < 1e-9 * mscale);
    assert!((v("p_t1") * zm).abs() < 1e-9 * mscale);
    assert!((v("p_t2") * zm * zm).abs() < 1e-9 * mscale);
    assert!((v("p_tz") * zm * tm).abs() < 1e-3 * mscale);
    assert!(nl.force_rms_rel < 1e-4 && nl.moment_rms_rel < 1e-4);
    assert!(nl.beyond_contour.is_empty());
}

#[test]
fn wigley_hydrostatics_are_the_closed_forms() {
    // y = (B/2)(1 − (2ξ/L)²)(1 − (ζ/T)²): ∇ = 4LBT/9, A_wp = 2BL/3,
    // KB = 5T/8 (the centroid of (1 − s²) lies 3T/8 below the waterline),
    // I_L = BL³/30 about midships, LCB = LCF = midships. The offsets are 21
    // points a section (the polygon loses 0.06 % of the area) and Simpson
    // over 21 stations is exact for ∇ and A_wp, 1e-4 for I_L.
    let h = hull_file("wigley1.yaml");
    let (l, b, t) = (3.0, 0.3, 0.1875);
    let s = h.hydrostatics();
    let vol = 4.0 * l * b * t / 9.0;
    assert!(rel(s.volume, vol) < 1e-3, "∇ {} against {vol}", s.volume);
    assert!(rel(s.awp, 2.0 * b * l / 3.0) < 1e-9, "A_wp {}", s.awp);
    assert!(rel(s.kb, 5.0 * t / 8.0) < 1e-3, "KB {}", s.kb);
    assert!(rel(s.il, b * l.powi(3) / 30.0) < 2e-4, "I_L {}", s.il);
    assert!(
        (s.lcb - 1.5).abs() < 1e-5 && (s.lcf - 1.5).abs() < 1e-5,
        "LCB {} LCF {}",
        s.lcb,
        s.lcf
    );
    assert!(rel(s.bml, 3.0 * l * l / (40.0 * t)) < 2e-3);
    assert!(rel(h.mass, RHO * s.volume) < 1e-12 && h.lcg == 1.5 && h.kg == 0.17);
    assert!(rel(h.kyy, 0.75) < 1e-12);
    // the ends have no breadth: no mapping; every other station has one,
    // and fits its offsets to within 1 % of the draught
    let n = h.stations.len();
    assert!(h.stations[0].mapping.is_none() && h.stations[n - 1].mapping.is_none());
    for st in &h.stations[1..n - 1] {
        assert!(st.mapping.is_some(), "x {}", st.x);
        assert!(
            st.fit_error.unwrap() < 0.01 * t,
            "x {} {:?}",
            st.x,
            st.fit_error
        );
    }
}

#[test]
fn davidson_a_from_its_hull_file_matches_table_2() {
    // REFERENCE §2: A_wp 0.955 (printed 0.954), centre of the waterplane
    // 0.267 m aft of L/2 (0.266), ∇ 0.0857 m³ (0.08845: the mapped sections
    // are 3 % short). The centre of buoyancy lies forward of L/2, the side
    // REFERENCE §2 prints, at 0.028 m rather than 0.058 m.
    let h = hull_file("davidson_a.yaml");
    let lpp = 3.481;
    let s = h.hydrostatics();
    assert!((s.awp - 0.955).abs() < 0.002, "A_wp {}", s.awp);
    assert!((lpp / 2.0 - s.lcf - 0.267).abs() < 0.002, "LCF {}", s.lcf);
    assert!((s.volume - 0.0857).abs() < 0.001, "∇ {}", s.volume);
    assert!(
        s.lcb > lpp / 2.0 && s.lcb - lpp / 2.0 < 0.058,
        "LCB {}",
        s.lcb
    );
    assert!((h.lcg - s.lcb).abs() < 1e-12, "lcg: from_hull");
    assert!((h.mass - 88.45).abs() < 1e-12 && (h.kyy - 0.25 * lpp).abs() < 1e-12);
    // the mass of Table 2 does not float the mapped hull at its draught
    assert!(
        h.warnings
            .iter()
            .any(|w| w.message.contains("would not float")),
        "{:?}",
        h.warnings
    );
    // section 20 is an end without a mapping; the others keep Table 1's
    assert!(h.stations[20].mapping.is_none());
    let m10 = h.stations[10].mapping.as_ref().unwrap();
    assert!((m10.draught() - 0.1258).abs() < 5e-5);
    assert!(h.stations[..20].iter().all(|s| s.mapping.is_some()));
    // contour polygons reproduce the mapping areas
    for st in &h.stations[..20] {
        let a = seda::strip::hull::immersion(&st.contour, h.draught).area;
        let m = st.mapping.as_ref().unwrap().area();
        assert!(rel(a, m) < 1e-4, "x {}: {a} against {m}", st.x);
    }
}

/// Every particular of Hallberg's Table 3 (REFERENCE §1) that a hull file
/// carries or its hydrostatics give.
#[test]
fn canada_matches_table_3() {
    let h = hull_file("canada.yaml");
    let s = h.hydrostatics();
    let (l, b, t) = (3.936, 0.540, 0.226);
    let lcg = l / 2.0 - 0.044;
    let checks: [(&str, f64, f64, f64); 12] = [
        // (particular, achieved, Table 3, tolerance relative)
        ("L_pp (m)", h.lpp, l, 1e-12),
        ("B (m)", s.beam, b, 1e-3),
        ("T (m)", h.draught, t, 1e-12),
        ("weight (kp) = mass (kg)", h.mass, 313.0, 1e-12),
        ("ρ∇ (kg)", s.buoyant_mass, 313.0, 0.01),
        ("C_B", s.cb, 0.65, 0.01),
        ("A_wp (m²)", s.awp, 1.697, 0.01),
        ("C_wp", s.cwp, 0.8, 0.01),
        ("I_yy (kp m s²)", h.iyy() / G, 27.8, 0.01),
        ("LCG from L/2 (m, abaft)", l / 2.0 - h.lcg, 0.044, 1e-9),
        ("KG (m)", h.kg, 0.226, 1e-12),
        // the waterplane inertia of Hallberg's eq. 33, b_θ = −γ I
        ("γ I about the CG (kp m)", RHO * s.il_cg, 1524.0, 0.01),
    ];
    for (what, got, want, tol) in checks {
        assert!(rel(got, want) < tol, "{what}: {got} against {want}");
    }
    // floats level: LCB = LCG (within 0.1 % L); centre of flotation 0.089 m
    // aft of the CG (within 1 % of the distance… and 1 mm)
    assert!((s.lcb - lcg).abs() < 0.001 * l, "LCB {}", s.lcb);
    assert!(((h.lcg - s.lcf) - 0.089).abs() < 0.001, "LCF {}", s.lcf);
    // eq. 33's linear coupling p = −γ A_wp × 0.089 = −151 kp
    assert!((-s.c35 / G + 151.0).abs() < 1.5, "C35 {}", s.c35);
    // mass properties agree with the hull: no equilibrium warning
    assert!(
        !h.warnings.iter().any(|w| w.message.contains("would")),
        "{:?}",
        h.warnings
    );
}

#[test]
fn canada_non_linear_hydrostatics_against_hallberg_app_6() {
    // Hallberg's App. 6 (eq. 32) in kp, m, rad (REFERENCE §1).
    let hallberg = [
        ("b_z1", -1685.0),
        ("b_z2", 625.0),
        ("b_z3", -12500.0),
        ("p_z1", -151.0),
        ("p_z2", 2550.0),
        ("p_zt", 990.0),
        ("b_t1", -1554.0),
        ("b_t2", 2131.0),
        ("b_t3", -6667.0),
        ("p_t1", -139.0),
        ("p_t2", 681.0),
        ("p_tz", 4910.0),
    ];
    let h = hull_file("canada.yaml");
    let exact = nonlinear::fit(&h, &NonlinearOptions::for_hull(&h)).unwrap();
    let mut opts = NonlinearOptions::for_hull(&h);
    opts.lever = Lever::ShipLongitudinal;
    let ship = nonlinear::fit(&h, &opts).unwrap();
    println!("coefficient  Hallberg  seda (exact lever)  seda (hull-axis lever)   [kp, m, rad]");
    for (n, v) in hallberg {
        println!(
            "{n:>6} {v:>12.0} {:>16.1} {:>20.1}",
            exact.get(n).unwrap() / G,
            ship.get(n).unwrap() / G
        );
    }
    let kp = |n: &str| exact.get(n).unwrap() / G;
    // The linear terms follow from A_wp, the centre of flotation and the
    // waterplane inertia, which the hull was built to; the fit over
    // ±0.041 m, ±0.041 rad moves them by the flare of the ends (this hull's,
    // not the model's) and, for b_t1, by the ρg∇(KB − KG) term that the
    // exact lever has and Hallberg's hull-axis reading lacks.
    assert!(rel(kp("b_z1"), -1685.0) < 0.02, "b_z1 {}", kp("b_z1"));
    assert!(rel(kp("p_z1"), -151.0) < 0.2, "p_z1 {}", kp("p_z1"));
    assert!(rel(kp("b_t1"), -1554.0) < 0.07, "b_t1 {}", kp("b_t1"));
    assert!(rel(ship.get("b_t1").unwrap() / G, -1554.0) < 0.05);
    assert!(rel(kp("p_t1"), -139.0) < 0.15, "p_t1 {}", kp("p_t1"));
    // The higher-order terms depend on the body plan near the waterline,
    // which the report does not give: only their signs are checked, for
    // those this hull's flared ends reproduce (b_z3 and b_t3, tiny at
    // these amplitudes, come out with the opposite sign).
    for n in ["b_z2", "p_z2", "p_zt", "b_t2", "p_t2", "p_tz"] {
        assert!(kp(n) > 0.0, "{n} {}", kp(n));
    }
    // the polynomial fits the exact force and moment to within 1 %
    assert!(exact.force_rms_rel < 0.01 && exact.moment_rms_rel < 0.01);
    assert!(exact.beyond_contour.is_empty());
}

// ---- validation -------------------------------------------------------

const GOOD: &str = "name: box
lpp: 2.0
draught: 0.1
displacement: from_hull
kg: 0.1
lcg: 1.0
kyy_over_lpp: 0.25
speed: {v: 0.5}
offsets:
  - {x: 0.0, points: [[0, 0], [0.2, 0], [0.2, 0.3]]}
  - {x: 1.0, points: [[0, 0], [0.2, 0], [0.2, 0.3]]}
  - {x: 2.0, points: [[0, 0], [0.2, 0], [0.2, 0.3]]}
";

/// The errors of a broken file: each must be found at `line:column` with
/// `needle` in its message.
fn expect_errors(text: &str, want: &[(usize, usize, &str)]) {
    let e = match parse(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    };
    for &(line, col, needle) in want {
        let hit = e.errors().any(|d| {
            d.pos
                .as_ref()
                .is_some_and(|p| p.line == line && p.column == col)
                && d.message.contains(needle)
        });
        assert!(hit, "no error `{needle}` at {line}:{col} in\n{e}");
        assert!(e.errors().all(|d| d.help.is_some()), "{e}");
    }
}

#[test]
fn the_good_file_loads() {
    let h = parse(GOOD).unwrap();
    assert_eq!(h.speed, 0.5);
    let fr = parse(&GOOD.replace("{v: 0.5}", "{fn: 0.2}")).unwrap();
    assert!(rel(fr.froude_number(), 0.2) < 1e-12);
}

#[test]
fn broken_files_are_reported_with_positions() {
    // several errors in one file are all reported
    expect_errors(
        &GOOD
            .replace("draught: 0.1", "draught: -0.1")
            .replace("kyy_over_lpp", "kyy_over_lp")
            .replace("{v: 0.5}", "{v: -1}"),
        &[
            (3, 10, "must be > 0"),
            (7, 1, "unknown key `kyy_over_lp`"),
            (8, 12, "speed v is -1"),
        ],
    );
    // the suggestion for a misspelt key
    let e = parse(&GOOD.replace("kyy_over_lpp", "kyy_over_lp")).unwrap_err();
    assert!(e.to_string().contains("did you mean `kyy_over_lpp`"), "{e}");
    // stations out of order
    expect_errors(
        &GOOD.replace("{x: 2.0,", "{x: 0.5,"),
        &[(12, 5, "does not lie forward")],
    );
    // a negative half-breadth, a decreasing z, a contour below the waterline
    expect_errors(
        &GOOD
            .replace(
                "[[0, 0], [0.2, 0], [0.2, 0.3]]}\n  - {x: 1.0",
                "[[0, 0], [-0.2, 0], [0.2, 0.3]]}\n  - {x: 1.0",
            )
            .replace(
                "{x: 1.0, points: [[0, 0], [0.2, 0], [0.2, 0.3]]}",
                "{x: 1.0, points: [[0, 0], [0.2, 0.2], [0.2, 0.1]]}",
            )
            .replace(
                "{x: 2.0, points: [[0, 0], [0.2, 0], [0.2, 0.3]]}",
                "{x: 2.0, points: [[0, 0], [0.2, 0], [0.2, 0.05]]}",
            ),
        &[
            (10, 32, "negative half-breadth"),
            (11, 43, "lies below the point before"),
            (12, 41, "below the waterline"),
        ],
    );
    // NaN
    expect_errors(
        &GOOD.replace("lpp: 2.0", "lpp: .nan"),
        &[(2, 6, "non-finite")],
    );
    // a contour that does not start on the centre plane
    expect_errors(
        &GOOD.replace("{x: 1.0, points: [[0, 0], ", "{x: 1.0, points: ["),
        &[(11, 23, "off the centre plane")],
    );
    // fewer than three stations
    let two: String = GOOD.lines().take(11).map(|l| format!("{l}\n")).collect();
    expect_errors(&two, &[(10, 3, "at least 3")]);
    // the CG outside the hull
    expect_errors(
        &GOOD.replace("lcg: 1.0", "lcg: 5.0"),
        &[(6, 6, "outside the hull")],
    );
    // mass: missing, or given twice
    expect_errors(
        &GOOD.replace("displacement: from_hull\n", ""),
        &[(1, 1, "missing the mass")],
    );
    expect_errors(
        &GOOD.replace(
            "displacement: from_hull",
            "displacement: from_hull\nmass: 80",
        ),
        &[(4, 1, "both `mass` and `displacement`")],
    );
    expect_errors(
        &GOOD.replace("displacement: from_hull", "displacement: 80"),
        &[(4, 15, "the only value is `from_hull`")],
    );
    // both ways of giving the sections
    expect_errors(
        &format!("{GOOD}coefficients:\n  - {{x: 0, half_breadth: 0.1, a: [0.1]}}\n"),
        &[(13, 1, "both `offsets` and `coefficients`")],
    );
    // `station:` without `stations:`
    expect_errors(
        &GOOD.replace("{x: 0.0,", "{station: 0,"),
        &[(10, 5, "needs the number of station intervals")],
    );
}

#[test]
fn yaml_syntax_errors_have_positions() {
    let e = parse(&GOOD.replace(
        "[[0, 0], [0.2, 0], [0.2, 0.3]]}\n  - {x: 1.0",
        "[[0, 0], [0.2, 0], [0.2, 0.3]\n  - {x: 1.0",
    ))
    .unwrap_err();
    let d = e.errors().next().unwrap();
    assert!(d.pos.is_some(), "{e}");
    assert!(d.message.starts_with("YAML"), "{e}");
    let e = parse("lpp: [1, 2\n").unwrap_err();
    assert!(e.errors().next().unwrap().pos.is_some(), "{e}");
    // an empty file, a list instead of a mapping: errors, no panic
    assert!(parse("").is_err());
    assert!(parse("- 1\n- 2\n").is_err());
    assert!(load_hull(Path::new("/nonexistent/hull.yaml")).is_err());
}

#[test]
fn the_readme_example_loads() {
    let readme = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/hulls/README.md"),
    )
    .unwrap();
    let start = readme.find("```yaml\n").unwrap() + "```yaml\n".len();
    let end = start + readme[start..].find("```").unwrap();
    let h = parse(&readme[start..end]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(h.name, "Box barge");
    assert!(rel(h.mass, 80.0) < 1e-12 && rel(h.kyy, 0.5) < 1e-12);
    assert!(rel(h.froude_number(), 0.2) < 1e-12);
    assert!(h.warnings.is_empty(), "{:?}", h.warnings);
}

/// Davidson-A's hydrostatics from Beukelman's Table 1
/// (`tests/data/davidson_a_table1.csv`).
#[test]
fn davidson_a_hydrostatics_from_table_1() {
    // REFERENCE §2: with stations equally spaced from the AP (0) to the
    // FP (20) and Simpson's rule, A_wp 0.955 m² (printed 0.954), centre
    // of the waterplane 0.267 m aft of L/2 (0.266), ∇ 0.0857 m³ (0.08845
    // printed: 3 % low, the bulb sections 15–19 have area coefficients
    // above 1).
    let lpp = 3.481;
    let table = crate::common::table("davidson_a_table1.csv");
    assert_eq!(table.len(), 21);
    let stations: Vec<Station> = table
        .iter()
        .enumerate()
        .map(|(i, row)| {
            assert_eq!(row[0], i as f64, "stations in order");
            Station::new(
                i as f64 * lpp / 20.0,
                Mapping::from_coefficients(row[1], &row[2..]).unwrap(),
            )
        })
        .collect();
    let h = hydrostatics(&stations);
    assert!((h.awp - 0.955).abs() < 0.002, "A_wp {}", h.awp);
    assert!(
        (lpp / 2.0 - h.lcf - 0.267).abs() < 0.002,
        "LCF {} aft of L/2",
        lpp / 2.0 - h.lcf
    );
    assert!((h.volume - 0.0857).abs() < 0.001, "volume {}", h.volume);
    assert!((h.volume / 0.08845 - 1.0).abs() < 0.04);
    // The printed longitudinal moment of inertia of the waterplane,
    // 0.7519 m⁴, is matched neither about the centre of flotation
    // (0.652 m⁴ from Table 1) nor exactly about midships (0.720 m⁴,
    // 4 % low — like the volume, the mapped sections fall short of the
    // model): its reference is not stated. About midships:
    let il_mid = h.il + h.awp * (h.lcf - lpp / 2.0).powi(2);
    assert!((h.il - 0.652).abs() < 0.002, "I_L about the LCF {}", h.il);
    assert!(
        (il_mid / 0.7519 - 1.0).abs() < 0.05,
        "I_L about midships {il_mid}"
    );
    // sections 15–19 (the bulb) have area coefficients above 1
    for s in &stations[15..20] {
        assert!(
            s.section.area_coefficient() > 1.0,
            "{}",
            s.section.area_coefficient()
        );
    }
}

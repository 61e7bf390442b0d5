//! The pitch restoring with KG, and the lateral (sway–roll–yaw) strip
//! theory: closed forms on a wall-sided box barge (hull file written
//! here), reciprocity at zero speed, sums of section values.

use seda::strip::hullfile::{Hull, parse_hull};
use seda::strip::theory::{Heading, StripModel};
use std::path::Path;

const RHO: f64 = 1000.0;
const G: f64 = 9.80665;

/// A wall-sided box of length l, beam b, draught t, with `kg`, as a hull
/// file of 21 stations (hull files take offsets from the AP).
fn box_hull(l: f64, b: f64, t: f64, kg: f64) -> Hull {
    let mut s = format!(
        "name: box\nlpp: {l}\ndraught: {t}\ndisplacement: from_hull\nkg: {kg}\nlcg: {}\nkyy_over_lpp: 0.25\noffsets:\n",
        l / 2.0
    );
    for i in 0..=20 {
        let x = l * i as f64 / 20.0;
        let y = b / 2.0;
        s.push_str(&format!(
            "  - {{x: {x}, points: [[0, 0], [{y}, 0], [{y}, {}]]}}\n",
            3.0 * t
        ));
    }
    parse_hull(&s, Path::new("box.yaml")).unwrap()
}

/// C55 = ρg(I_L + ∇(KB − KG)) about the CG (pitch bow down positive, x
/// forward, z up; KB, KG above the base line): for a box with the CG
/// amidships I_L = b l³/12, KB = t/2, ∇ = l b t; heave-free C55 − C35²/C33
/// = ρg∇GM_L; the pitch response changes with KG.
#[test]
fn pitch_restoring_includes_kb_minus_kg() {
    let (l, b, t) = (2.0, 0.4, 0.1);
    let mut raos = Vec::new();
    for kg in [0.05, 0.15, 0.3] {
        let hull = box_hull(l, b, t, kg);
        let model = StripModel::from_hull(&hull);
        let r = model.at(5.0, Heading::Head).unwrap();
        let c = r.coefficients;
        let vol = l * b * t;
        let want = RHO * G * (b * l.powi(3) / 12.0 + vol * (t / 2.0 - kg));
        assert!(
            (c.c55 / want - 1.0).abs() < 1e-9,
            "KG {kg}: C55 {} vs {want}",
            c.c55
        );
        let h = hull.hydrostatics();
        assert!((c.c55 / h.c55 - 1.0).abs() < 1e-9);
        let free = c.c55 - c.c35 * c.c53 / c.c33;
        assert!((free / (RHO * G * vol * h.gml) - 1.0).abs() < 1e-9);
        raos.push(r.pitch.norm());
    }
    // a higher CG: less stiffness, more pitch (ω = 5 rad/s is below the
    // pitch resonance of this box)
    assert!(raos[0] < raos[1] && raos[1] < raos[2], "{raos:?}");
}

use seda::strip::hull::integrate;
use seda::strip::hullfile::load_hull;
use seda::strip::lateral::LateralModel;

fn wigley() -> Hull {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/hulls/wigley1.yaml");
    load_hull(&p).unwrap()
}

fn close(a: f64, b: f64, tol: f64, scale: f64) -> bool {
    (a - b).abs() <= tol * scale
}

/// At V = 0 the lateral added mass and damping are symmetric (A24 = A42,
/// A26 = A62, A46 = A64, and the B's), and A22, A44, A26, A66 are the
/// sums (integrals) of the section values about the CG.
#[test]
#[allow(clippy::needless_range_loop)]
fn lateral_coefficients_at_zero_speed_are_symmetric_sums_of_sections() {
    let mut hull = wigley();
    hull.speed = 0.0;
    let model = LateralModel::from_hull(&hull);
    for omega in [3.0, 6.0, 9.0] {
        let secs = model.sections(omega).unwrap();
        let c = model.coefficients(&secs, omega);
        for (m, what) in [(&c.a, "A"), (&c.b, "B")] {
            let scale = m[0][0].abs() * hull.lpp * hull.lpp;
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        close(m[i][j], m[j][i], 1e-12, scale),
                        "ω {omega}: {what}{i}{j} {} {what}{j}{i} {}",
                        m[i][j],
                        m[j][i]
                    );
                }
            }
        }
        let x: Vec<f64> = model.strips.iter().map(|s| s.x).collect();
        let zg = model.zg;
        let sec = |f: &dyn Fn(&seda::strip::multipole::SwayRollCoefficients, f64) -> f64| {
            let v: Vec<f64> = secs
                .iter()
                .zip(&x)
                .map(|(s, x)| s.as_ref().map_or(0.0, |s| f(s, *x)))
                .collect();
            integrate(&x, &v)
        };
        let a22 = sec(&|s, _| s.added_mass[0][0]);
        let a44 = sec(&|s, _| {
            let m = s.added_mass;
            m[1][1] + zg * (m[0][1] + m[1][0]) + zg * zg * m[0][0]
        });
        let a26 = sec(&|s, x| s.added_mass[0][0] * x);
        let a66 = sec(&|s, x| s.added_mass[0][0] * x * x);
        let b22 = sec(&|s, _| s.damping[0][0]);
        assert!(close(c.a[0][0], a22, 1e-12, a22), "A22");
        assert!(close(c.a[1][1], a44, 1e-12, a44), "A44");
        assert!(close(c.a[0][2], a26, 1e-12, a22 * hull.lpp), "A26");
        assert!(close(c.a[2][2], a66, 1e-12, a66), "A66");
        assert!(close(c.b[0][0], b22, 1e-12, b22), "B22");
        assert!(c.a[0][0] > 0.0 && c.b[0][0] > 0.0 && c.a[1][1] > 0.0 && c.b[1][1] >= 0.0);
    }
}

/// Forward speed makes A and B non-symmetric by the version I terms:
/// B62 − B26 = 2V∫a22 (closed hull, no transom: [·] = 0 for the Wigley
/// hull's pointed ends), A26 − A62 = V B22/ω_e².
#[test]
fn lateral_speed_terms_are_the_version_i_ones() {
    let mut hull = wigley();
    hull.speed = 1.0;
    let model = LateralModel::from_hull(&hull);
    let we = 6.0;
    let secs = model.sections(we).unwrap();
    let c = model.coefficients(&secs, we);
    let x: Vec<f64> = model.strips.iter().map(|s| s.x).collect();
    let m22: Vec<f64> = secs
        .iter()
        .map(|s| s.as_ref().map_or(0.0, |s| s.added_mass[0][0]))
        .collect();
    let a22 = integrate(&x, &m22);
    let v = hull.speed;
    assert!(
        close(c.b[2][0] - c.b[0][2], 2.0 * v * a22, 1e-9, a22),
        "{:?}",
        c.b
    );
    assert!(close(
        c.a[0][2] - c.a[2][0],
        v * c.b[0][0] / (we * we),
        1e-9,
        a22
    ));
}

/// The box barge: C44 = ρg∇GM_T with GM_T = T/2 + B²/(12T) − KG; in long
/// beam waves the Froude–Krylov sway force is ρ∇ times the water's lateral
/// acceleration (iω²ζ) and the roll moment C44 times the wave slope
/// (−ikζ), and the ship follows the water: sway → −iζ (the particle
/// displacement), roll → the wave slope; in head seas the lateral forces
/// vanish.
#[test]
fn box_barge_roll_restoring_and_long_beam_waves() {
    let (l, b, t, kg) = (4.0, 0.8, 0.2, 0.25);
    let hull = box_hull(l, b, t, kg);
    let model = LateralModel::from_hull(&hull);
    let vol = l * b * t;
    let gm = t / 2.0 + b * b / (12.0 * t) - kg;
    assert!(
        (model.c44 / (RHO * G * vol * gm) - 1.0).abs() < 1e-9,
        "{}",
        model.c44
    );
    let omega = (0.02 * G / l).sqrt(); // kL = 0.02
    let r = model.at(omega, 90.0).unwrap();
    assert!((r.omega_e - omega).abs() < 1e-12);
    let k = r.k;
    let fk2 = r.froude_krylov[0] / seda::strip::lateral::c(0.0, omega * omega * RHO * vol);
    let fk4 = r.froude_krylov[1] / seda::strip::lateral::c(0.0, -k * model.c44);
    assert!((fk2 - 1.0).norm() < 0.02, "F2_FK {fk2}");
    assert!((fk4 - 1.0).norm() < 0.02, "F4_FK {fk4}");
    assert!(r.froude_krylov[2].norm() < 1e-6 * r.froude_krylov[0].norm() * l);
    let sway = r.motion[0] / seda::strip::lateral::c(0.0, -1.0);
    let roll = r.motion[1] / seda::strip::lateral::c(0.0, -k);
    assert!((sway - 1.0).norm() < 0.03, "sway {sway}");
    assert!((roll - 1.0).norm() < 0.05, "roll {roll}");
    // head seas: no lateral force at all
    let h = model.at(3.0, 180.0).unwrap();
    assert!(h.force.iter().all(|f| f.norm() == 0.0), "{:?}", h.force);
}

/// Any heading: ω_e = ω − kV cos μ; `Heading::from_degrees(180)` is head
/// seas (today's numbers exactly), 0 following; beam seas have ω_e = ω at
/// any speed, and at V = 0 no heave–pitch speed terms (A35 = A53,
/// B35 = B53); a heading next to 180° gives the head-sea result.
#[test]
fn any_heading_vertical_plane() {
    assert_eq!(Heading::from_degrees(180.0), Heading::Head);
    assert_eq!(Heading::from_degrees(0.0), Heading::Following);
    let mut hull = wigley();
    hull.speed = 1.2;
    let model = StripModel::from_hull(&hull);
    let omega = 5.0;
    let k = omega * omega / G;
    for mu in [30.0, 60.0, 90.0, 120.0, 150.0] {
        let want = omega - k * 1.2 * f64::to_radians(mu).cos();
        let r = model.at(omega, Heading::Oblique(mu)).unwrap();
        assert!((r.omega_e - want).abs() < 1e-12, "μ {mu}");
    }
    let head = model.at(omega, Heading::Head).unwrap();
    let near = model.at(omega, Heading::Oblique(180.0 - 1e-7)).unwrap();
    assert!((near.heave - head.heave).norm() < 1e-6 * head.heave.norm());
    assert!((near.pitch - head.pitch).norm() < 1e-6 * head.pitch.norm());
    hull.speed = 0.0;
    let model = StripModel::from_hull(&hull);
    let beam = model.at(omega, Heading::Oblique(90.0)).unwrap();
    let c = beam.coefficients;
    assert_eq!(beam.omega_e, omega);
    assert!((c.a35 - c.a53).abs() < 1e-12 * c.a55.abs());
    assert!((c.b35 - c.b53).abs() < 1e-12 * c.b55.abs());
    // beam seas: the wave meets the whole length in phase, no pitch moment
    // for a fore-and-aft symmetric hull
    assert!(
        beam.f5.norm() < 1e-6 * beam.f3.norm() * hull.lpp,
        "{}",
        beam.f5
    );
}

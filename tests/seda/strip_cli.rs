//! The strip-theory back end end to end: `seda strip`, `seda section`,
//! pots emitted for a Hallberg diagram and run.

use crate::common::{seda, seda_json as json, tmp};
use crate::svg::Svg;

/// REFERENCE §1: the Canada model's natural heave period is 1.16 s. The
/// pots emitted at ω = 5.4 rad/s for the simplified diagram give, run in
/// that diagram from a heave release, a period near it; and they are the
/// ones Hallberg's equations need (signs: all terms on the right-hand
/// side; kp–m–s).
#[test]
fn canada_pots_at_5_4_give_hallberg_s_natural_period() {
    let pots = tmp("canada_5p4.yaml");
    let (code, _, err) = seda(&[
        "strip",
        "diagrams/hulls/canada.yaml",
        "--omega",
        "5.4",
        "--units",
        "kp",
        "--emit-pots",
        pots.to_str().unwrap(),
        "--for",
        "diagrams/hallberg_simplified.yaml",
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&pots).unwrap();
    let value = |name: &str| -> f64 {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{name}:")))
            .unwrap_or_else(|| panic!("{name} missing:\n{text}"));
        line.split(':').nth(1).unwrap().trim().parse().unwrap()
    };
    // virtual mass: m = 313 kp / g0 = 31.9 kp s²/m plus added mass; Hallberg
    // fitted 57, Motora's diagrams 55 (REFERENCE §1)
    let a_z = value("a_z");
    assert!(a_z > 31.9 && (a_z / 56.0 - 1.0).abs() < 0.08, "a_z {a_z}");
    // restoring and coupling of eq. 33: −γA_wp = −1697, p_z = −151
    assert!((value("b_z") + 1697.0).abs() < 10.0, "b_z {}", value("b_z"));
    assert!((value("p_z") + 151.0).abs() < 8.0, "p_z {}", value("p_z"));
    assert!((value("p_t") + 151.0).abs() < 8.0, "p_t {}", value("p_t"));
    // damping negative on the right-hand side, of Hallberg's size (−105,
    // Motora −91)
    let n_z = value("n_z");
    assert!(n_z < 0.0 && n_z > -140.0 && n_z < -60.0, "n_z {n_z}");
    assert!(value("n_t") < 0.0 && value("a_t") > 27.8);
    // every pot carries its origin
    assert!(text.contains("# (m + A33)/g0"), "{text}");
    // run it: released with z0 = 0.03 m, the heave period is near 1.16 s
    let run = json(&[
        "run",
        "diagrams/hallberg_simplified.yaml",
        "--pots",
        pots.to_str().unwrap(),
        "--set",
        "p_z=0",
        "--set",
        "p_t=0",
        "--json",
    ]);
    let z = run["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "z")
        .unwrap();
    let period = z["period"].as_f64().unwrap();
    assert!(
        (period / 1.16 - 1.0).abs() < 0.04,
        "heave period {period} s"
    );
}

/// Davidson-A at zero speed in long waves: heave RAO → 1, phase → 0,
/// pitch RAO |θ|/kζ → 1 with phase −90° (Beukelman); the JSON carries the
/// documented fields and conventions; at speed the encounter frequency is
/// ω + kV.
#[test]
fn davidson_a_json_long_wave_limits_and_encounter_frequency() {
    let j = json(&[
        "strip",
        "diagrams/hulls/davidson_a.yaml",
        "--omega",
        "0.8",
        "--omega",
        "6",
        "--fn",
        "0",
        "--json",
    ]);
    assert!(j["conventions"].as_str().unwrap().contains("bow down"));
    let h = &j["hydrostatics"];
    assert!((h["awp_m2"].as_f64().unwrap() - 0.955).abs() < 0.003);
    let f = &j["frequencies"][0];
    for key in [
        "A33", "B33", "A35", "B35", "A53", "B53", "A55", "B55", "C33", "C35", "C53", "C55",
    ] {
        assert!(f[key].as_f64().is_some(), "{key}");
    }
    let rh = f["rao_heave"]["amplitude"].as_f64().unwrap();
    let ph = f["rao_heave"]["phase_deg"].as_f64().unwrap();
    let rp = f["rao_pitch"]["amplitude"].as_f64().unwrap();
    let pp = f["rao_pitch"]["phase_deg"].as_f64().unwrap();
    assert!((rh - 1.0).abs() < 0.01 && ph.abs() < 1.0, "heave {rh} {ph}");
    assert!(
        (rp - 1.0).abs() < 0.02 && (pp + 90.0).abs() < 2.0,
        "pitch {rp} {pp}"
    );
    // the long-wave frequency carries the low-frequency validity warning
    assert!(
        f["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("low encounter frequency"))
    );
    // positive added mass and damping, C33 = ρ g A_wp
    let f6 = &j["frequencies"][1];
    assert!(f6["A33"].as_f64().unwrap() > 0.0 && f6["B33"].as_f64().unwrap() > 0.0);
    let c33 = f6["C33"].as_f64().unwrap();
    let awp = h["awp_m2"].as_f64().unwrap();
    assert!((c33 / (1000.0 * 9.80665 * awp) - 1.0).abs() < 1e-6, "{c33}");
    // at Fn 0.35 in head waves ω_e = ω + ω² V / g
    let s = json(&[
        "strip",
        "diagrams/hulls/davidson_a.yaml",
        "--omega",
        "4",
        "--fn",
        "0.35",
        "--json",
    ]);
    let v = s["speed_m_s"].as_f64().unwrap();
    let we = s["frequencies"][0]["omega_e"].as_f64().unwrap();
    assert!((we - (4.0 + 16.0 * v / 9.80665)).abs() < 1e-9, "{we}");
}

/// The Wigley hull is symmetric fore and aft about its CG: at rest the
/// coupling terms vanish; at speed (closed body: no end terms)
/// B35 = V A33 and B53 = −V A33.
#[test]
fn wigley_coupling_vanishes_at_rest_and_follows_the_speed_terms() {
    let j = json(&[
        "strip",
        "diagrams/hulls/wigley1.yaml",
        "--omega",
        "5",
        "--fn",
        "0",
        "--json",
    ]);
    let f = &j["frequencies"][0];
    let a33 = f["A33"].as_f64().unwrap();
    let a55 = f["A55"].as_f64().unwrap();
    for key in ["A35", "A53"] {
        assert!(
            f[key].as_f64().unwrap().abs() < 1e-3 * a33 * 3.0,
            "{key} {}",
            f[key]
        );
    }
    assert!(f["B35"].as_f64().unwrap().abs() < 1e-3 * f["B33"].as_f64().unwrap() * 3.0);
    assert!(a55 > 0.0);
    let j = json(&[
        "strip",
        "diagrams/hulls/wigley1.yaml",
        "--omega",
        "5",
        "--encounter",
        "--fn",
        "0.3",
        "--json",
    ]);
    let f = &j["frequencies"][0];
    assert!((f["omega_e"].as_f64().unwrap() - 5.0).abs() < 1e-9);
    let v = j["speed_m_s"].as_f64().unwrap();
    let a33 = f["A33"].as_f64().unwrap();
    let b35 = f["B35"].as_f64().unwrap();
    let b53 = f["B53"].as_f64().unwrap();
    let b33 = f["B33"].as_f64().unwrap();
    // the zero-speed ∫N′x is not exactly zero for the discretised hull:
    // allow a small part of B33 · L
    assert!(
        (b35 - v * a33).abs() < 0.01 * v * a33 + 1e-3 * b33 * 3.0,
        "B35 {b35} vs {}",
        v * a33
    );
    assert!(
        (b53 + v * a33).abs() < 0.01 * v * a33 + 1e-3 * b33 * 3.0,
        "B53 {b53} vs {}",
        -v * a33
    );
}

/// `seda section` for a Lewis form: positive coefficients, the closed-form
/// infinite-frequency added mass, and the Lewis-range refusal.
#[test]
fn section_command_lewis_form() {
    let svg = tmp("section.svg");
    let j = json(&[
        "section",
        "--lewis",
        "--beam",
        "0.54",
        "--draft",
        "0.226",
        "--area-coefficient",
        "0.95",
        "--sweep",
        "1:15:0.5",
        "--json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let rows = j["frequencies"].as_array().unwrap();
    assert_eq!(rows.len(), 29);
    // added mass, damping and radiated wave against ξ, a curve of the 29
    // frequencies in each panel
    let pic = Svg::read(&svg);
    assert_eq!(
        pic.y_labels(),
        ["m′ / (ρπ(B/2)²/2) [-]", "N′ / (ρπ(B/2)²/2 ω) [-]", "Ā [-]"]
    );
    pic.assert_texts(&[
        "Ursell–Tasai",
        "B = 0.5400 m, T = 0.2260 m, σ = 0.9500",
        "heave added mass",
        "heave damping",
        "ξ = ω² (B/2) / g",
    ]);
    assert_eq!(pic.plot_areas().len(), 3);
    assert_eq!(pic.assert_curves_inside(29, 0.9), 3);
    for r in rows {
        assert!(r["added_mass"].as_f64().unwrap() > 0.0 && r["damping"].as_f64().unwrap() > 0.0);
        assert!(r["energy_check"].as_f64().unwrap() < 0.01, "{r}");
    }
    // high frequency: m′ approaches the closed form from below
    let inf = j["added_mass_infinite_frequency"].as_f64().unwrap();
    let last = rows.last().unwrap()["added_mass"].as_f64().unwrap();
    assert!(last < inf && last > 0.85 * inf, "{last} vs {inf}");
    // sway and roll on request: symmetric coupling, checks met
    let j = json(&[
        "section",
        "--lewis",
        "--beam",
        "0.54",
        "--draft",
        "0.226",
        "--area-coefficient",
        "0.95",
        "--omega",
        "5",
        "--sway-roll",
        "--json",
    ]);
    let sr = &j["sway_roll"][0];
    let (m24, m42) = (sr["m24"].as_f64().unwrap(), sr["m42"].as_f64().unwrap());
    assert!((m24 / m42 - 1.0).abs() < 0.01, "{sr}");
    assert!(sr["m22"].as_f64().unwrap() > 0.0 && sr["N44"].as_f64().unwrap() > 0.0);
    assert!(sr["energy_check"].as_f64().unwrap() < 0.01);
    // a σ no Lewis form of these proportions can have: refused, exit 2
    let (code, _, err) = seda(&[
        "section",
        "--lewis",
        "--beam",
        "0.54",
        "--draft",
        "0.226",
        "--area-coefficient",
        "0.3",
        "--omega",
        "5",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("cannot represent") && err.contains("close-fit"),
        "{err}"
    );
}

#[test]
fn bad_strip_input_is_refused_with_exit_2() {
    // The flags are refused whatever the hull; the command reads the hull
    // before its flags, and Canada takes about 1 s to load (close-fit
    // sections), the Davidson-A 0.04 s.
    const HULL: &str = "diagrams/hulls/davidson_a.yaml";
    let pots = tmp("x.yaml");
    let pots = pots.to_str().unwrap();
    for (args, needle) in [
        (vec!["strip", HULL, "--sweep", "5:1:0.1"], "FROM"),
        (vec!["strip", HULL, "--sweep", "1-5"], "FROM:TO:STEP"),
        (vec!["strip", HULL], "give a frequency"),
        (
            vec!["strip", HULL, "--omega", "5", "--heading", "beam"],
            "head or following",
        ),
        (
            vec![
                "strip",
                HULL,
                "--omega",
                "5",
                "--omega",
                "6",
                "--emit-pots",
                pots,
                "--for",
                "diagrams/hallberg_simplified.yaml",
            ],
            "one frequency",
        ),
        (
            vec!["strip", "diagrams/hulls/nonexistent.yaml", "--omega", "5"],
            "cannot read",
        ),
        (vec!["section", "--omega", "5"], "give a section"),
    ] {
        let (code, _, err) = seda(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    // a broken hull file: located error, exit 2
    let bad = tmp("bad_hull.yaml");
    std::fs::write(
        &bad,
        "name: broken\nlpp: 3.0\ndraught: 0.2\nmass: 100\nkg: 0.2\nlcg: 1.5\nkyy: 0.75\noffsets:\n  - x: 0.0\n    points: [[0, 0], [0.1, 0.3]]\n  - x: 2.0\n    points: [[0, 0], [-0.1, 0.3]]\n  - x: 1.0\n    points: [[0, 0], [0.1, 0.3]]\n",
    )
    .unwrap();
    let (code, _, err) = seda(&["strip", bad.to_str().unwrap(), "--omega", "5"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("bad_hull.yaml:"), "{err}");
}

/// The coefficient picture is written (and only then), with the fitted
/// values of a `seda fit --json` marked.
#[test]
fn strip_plot_with_a_fit_marked() {
    let fitj = tmp("fit.json");
    std::fs::write(
        &fitj,
        r#"{"pots": {"a_z": 57.0, "n_z": -105.0, "b_z": -1697.0, "a_t": 46.0, "n_t": -75.0}}"#,
    )
    .unwrap();
    let svg = tmp("canada.svg");
    let (code, _, err) = seda(&[
        "strip",
        "diagrams/hulls/canada.yaml",
        "--sweep",
        "2:12:0.5",
        "--plot",
        svg.to_str().unwrap(),
        "--mark",
        fitj.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<svg") && text.contains("heave added mass") && text.contains("fit"));
    // twelve panels, Beukelman's non-dimensional axes, one curve each over
    // the 21 frequencies, the fit's four coefficients marked and labelled
    let pic = Svg::read(&svg);
    assert_eq!(
        pic.y_labels(),
        [
            "A33/ρ∇ [-]",
            "B33/ρ∇ √(L/g) [-]",
            "A35/ρ∇L [-]",
            "B35/ρ∇L √(L/g) [-]",
            "A53/ρ∇L [-]",
            "B53/ρ∇L √(L/g) [-]",
            "A55/ρ∇L² [-]",
            "B55/ρ∇L² √(L/g) [-]",
            "|F3| / ρgA_wζ [-]",
            "|F5| / ρgI_w kζ [-]",
            "|z| / ζ [-]",
            "|θ| / kζ [-]"
        ]
    );
    pic.assert_texts(&[
        "M/S Canada",
        "heave damping",
        "pitch added inertia",
        "pitch RAO",
        "ω_e √(L/g)",
    ]);
    assert_eq!(pic.plot_areas().len(), 12);
    assert_eq!(pic.assert_curves_inside(21, 0.9), 12);
    // four marks and the legend's entry, each named
    assert_eq!(pic.circles, 5);
    assert_eq!(pic.texts.iter().filter(|t| t.content == "fit").count(), 5);
}

//! The command line end to end: traces, pictures, JSON, overrides; with
//! `cli_fit`, `scale` and `strip_cli` one smoke test per command (check,
//! run, fit, decay, diagnose, scale, draw, strip, section, bench, demo) and
//! a content check of the picture each single command writes.

use crate::common::{seda, tmp};
use crate::svg::Svg;

#[test]
fn run_writes_a_trace_a_picture_and_a_json_summary() {
    let csv = tmp("trace.csv");
    let svg = tmp("trace.svg");
    let (code, out, err) = seda(&[
        "run",
        "diagrams/hallberg_simplified.yaml",
        "--set",
        "n_z=-120",
        "--set",
        "a_z=60",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["steps"], 6000);
    assert!(j["wall_time_s"].as_f64().unwrap() > 0.0);
    let ch = j["channels"].as_array().unwrap();
    assert_eq!(ch.len(), 2);
    assert_eq!(ch[0]["name"], "z");
    assert_eq!(ch[0]["max"], 0.03);
    assert!(ch[0]["period"].as_f64().unwrap() > 1.1);
    for key in ["min", "max", "final_value", "period", "unit"] {
        assert!(!ch[1][key].is_null(), "{key}");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let rec = seda::record::Record::parse(&csv, &text).unwrap();
    assert_eq!(rec.names, vec!["z", "theta"]);
    assert_eq!(rec.t.len(), 1201);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
    assert!(s.contains("z [m]") && s.contains("theta [rad]"));
    // one lane per recorded channel, labelled with its unit, a shared time
    // axis, the title and the legend; one curve per lane, inside its plot
    // area and across the whole run
    let pic = Svg::read(&svg);
    assert_eq!(pic.y_labels(), ["z [m]", "theta [rad]"]);
    pic.assert_texts(&[
        "t [s]",
        "Hallberg simplified equation",
        "solution of the equation of motion",
    ]);
    assert_eq!(pic.plot_areas().len(), 2, "{:?}", pic.plot_areas());
    assert_eq!(pic.assert_curves_inside(100, 0.95), 2);
}

#[test]
fn set_overrides_change_the_physics() {
    // a stiffer restoring shortens the period as 1/√b
    let period = |b: &str| {
        let (code, out, err) = seda(&[
            "run",
            "diagrams/damped_oscillator.yaml",
            "--set",
            b,
            "--json",
        ]);
        assert_eq!(code, 0, "{err}");
        let j: serde_json::Value = serde_json::from_str(&out).unwrap();
        j["channels"][0]["period"].as_f64().unwrap()
    };
    let (p1, p4) = (period("b=-25"), period("b=-100"));
    assert!((p1 / p4 - 2.0).abs() < 0.01, "{p1} {p4}");
}

#[test]
fn pot_files_load_and_overlay_draws_a_record() {
    // Test 2 as a pot file; its own trace then comes back as an overlay.
    let csv = tmp("t2.csv");
    let (code, _, err) = seda(&[
        "run",
        "diagrams/hallberg_complete.yaml",
        "--pots",
        "diagrams/pots/test2.yaml",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let rec = seda::record::Record::parse(&csv, &text).unwrap();
    assert_eq!(rec.column("theta").unwrap()[0], 0.03);
    assert_eq!(rec.column("z").unwrap()[0], 0.0);
    let svg = tmp("overlay.svg");
    let (code, _, err) = seda(&[
        "run",
        "diagrams/hallberg_complete.yaml",
        "--overlay",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("model test result"));
    assert!(s.contains("solution of the equation of motion"));
    // the solution as a curve in each lane, the record's samples as markers
    let pic = Svg::read(&svg);
    assert_eq!(pic.y_labels(), ["z [m]", "theta [rad]"]);
    assert_eq!(pic.assert_curves_inside(1000, 0.95), 2);
    let markers = pic
        .polylines
        .iter()
        .filter(|p| (3..100).contains(&p.len()))
        .count();
    assert!(markers > 100, "{markers} record markers");
}

#[test]
fn check_reports_the_algebraic_loop() {
    let (code, out, err) = seda(&["check", "diagrams/hallberg_complete.yaml"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1 algebraic loop"), "{out}");
    assert!(
        out.contains("Z_q2") && out.contains("T_q2") && out.contains("linear solve"),
        "{out}"
    );
}

#[test]
fn bench_reports_both_speeds_and_agreement() {
    let (code, out, err) = seda(&["bench", "--steps", "20000", "--repeats", "1", "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(j["engine_steps_per_s"].as_f64().unwrap() > 0.0);
    assert!(j["max_state_difference"].as_f64().unwrap() < 1e-9);
}

/// `demo` runs every command on the shipped data (minutes); it is being
/// turned into a library function, whose pictures the other modules check
/// command by command. Through the binary: it is there and documented.
#[test]
fn demo_is_a_command() {
    let (code, out, err) = seda(&["demo", "--help"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("--plots"), "{out}");
}

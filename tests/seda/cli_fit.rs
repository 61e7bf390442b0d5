//! `seda fit` and `seda decay` from the command line.

use crate::common::{seda, tmp};
use crate::svg::Svg;

fn synthetic(name: &str, extra: &[&str]) -> std::path::PathBuf {
    let p = tmp(name);
    let mut args = vec![
        "run",
        "diagrams/hallberg_simplified.yaml",
        "--t-end",
        "6",
        "--sample",
        "0.02",
        "--noise",
        "1e-4",
        "--out",
    ];
    let ps = p.to_str().unwrap().to_string();
    args.push(&ps);
    args.extend_from_slice(extra);
    let (code, _, err) = seda(&args);
    assert_eq!(code, 0, "{err}");
    p
}

#[test]
fn fit_writes_a_pot_file_that_run_loads_and_a_json_report() {
    let r1 = synthetic("t1.csv", &["--seed", "3"]);
    let r2 = synthetic(
        "t2.csv",
        &["--seed", "4", "--pots", "diagrams/pots/test2.yaml"],
    );
    let out = tmp("fitted.yaml");
    let svg = tmp("fit.svg");
    let (code, stdout, err) = seda(&[
        "fit",
        "diagrams/hallberg_simplified.yaml",
        "--record",
        r1.to_str().unwrap(),
        "--record",
        r2.to_str().unwrap(),
        "--tune",
        "a_z,n_z,a_t,n_t",
        "--set",
        "a_z=50",
        "--tune-initial",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "pots",
        "stderr",
        "rms",
        "noise",
        "iterations",
        "converged",
        "correlation",
        "evaluations",
    ] {
        assert!(!j[key].is_null(), "{key} missing");
    }
    assert_eq!(j["converged"], true);
    let a_z = j["pots"]["a_z"].as_f64().unwrap();
    let se = j["stderr"]["a_z"].as_f64().unwrap();
    assert!((a_z - 57.0).abs() < 4.0 * se + 0.05, "{a_z} ± {se}");
    let (code, stdout, err) = seda(&[
        "run",
        "diagrams/hallberg_simplified.yaml",
        "--pots",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("\"channels\""));
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("residual"));
    // a lane per record and channel, each with its residual lane below
    let pic = Svg::read(&svg);
    assert_eq!(
        pic.y_labels(),
        [
            "1: z [m]",
            "residual [m]",
            "1: theta [rad]",
            "residual [rad]",
            "2: z [m]",
            "residual [m]",
            "2: theta [rad]",
            "residual [rad]"
        ]
    );
    pic.assert_texts(&[
        "fitted",
        "tuned a_z, n_z, a_t, n_t",
        "solution of the fitted equation of motion",
        "model test result",
        "t [s]",
    ]);
    assert_eq!(pic.plot_areas().len(), 8);
    // the fitted solution and the residual, 301 samples each (6 s at 50 Hz)
    let n = pic.assert_curves_inside(301, 0.95);
    assert_eq!(n, 8);
}

#[test]
fn decay_reports_the_decay_coefficients() {
    let svg = tmp("decay.svg");
    let (code, stdout, err) = seda(&[
        "decay",
        "tests/data/kvlcc2/model_test_21337.csv",
        "--channel",
        "phi",
        "--from",
        "release",
        "--json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "a",
        "b",
        "points",
        "per_inertia",
        "equivalent",
        "period",
        "period_slope",
    ] {
        assert!(!j[key].is_null(), "{key} missing");
    }
    let period = j["period"].as_f64().unwrap();
    assert!((period - 2.54).abs() < 0.02, "{period}");
    // Bertin's N is given for angles
    assert!(j["equivalent"][0]["bertin_n"].as_f64().is_some());
    // the decay curve Δ/x_m over the measured points, and the half periods
    let pic = Svg::read(&svg);
    assert_eq!(pic.y_labels(), ["Δ / x_m [-]", "half period [s]"]);
    pic.assert_texts(&[
        "Decay of phi",
        "Δ = a x_m + b x_m²",
        "T = 2.54",
        "mean amplitude x_m [rad]",
    ]);
    assert_eq!(pic.plot_areas().len(), 2);
    assert_eq!(pic.assert_curves_inside(50, 0.5), 1);
    let points = j["points"].as_array().unwrap().len();
    assert!(
        pic.circles >= points,
        "{} dots for {points} points",
        pic.circles
    );
}

#[test]
fn bad_records_give_positioned_errors_and_exit_2() {
    let bad = tmp("bad.csv");
    std::fs::write(&bad, "t,z,theta\n0,0.03,0\n0.02,0.029,x\n").unwrap();
    let (code, _, err) = seda(&[
        "fit",
        "diagrams/hallberg_simplified.yaml",
        "--record",
        bad.to_str().unwrap(),
        "--tune",
        "a_z",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!(
            "{}:3:12: error: `x` in column `theta` is not a number",
            bad.display()
        )),
        "{err}"
    );
    let short = tmp("short.csv");
    std::fs::write(&short, "t,z\n0,0.03\n0.02,0.029\n").unwrap();
    let (code, _, err) = seda(&[
        "fit",
        "diagrams/hallberg_simplified.yaml",
        "--record",
        short.to_str().unwrap(),
        "--tune",
        "a_z,n_z,a_t",
        "--hold-initial",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("samples for 3 parameters"), "{err}");
    let (code, _, err) = seda(&[
        "fit",
        "diagrams/hallberg_simplified.yaml",
        "--record",
        short.to_str().unwrap(),
        "--map",
        "heave=z",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("the diagram records no channel `heave`"),
        "{err}"
    );
    let (code, _, err) = seda(&["decay", short.to_str().unwrap(), "--channel", "z"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("too few for a decay curve"), "{err}");
}

#[test]
fn diagnose_reports_in_json_and_writes_a_runnable_patched_diagram() {
    let out = tmp("diagnosed.yaml");
    let svg = tmp("diagnosed.svg");
    let (code, stdout, err) = seda(&[
        "diagnose",
        "diagrams/hallberg_simplified.yaml",
        "--record",
        "tests/data/concealed/test1.csv",
        "--record",
        "tests/data/concealed/test2.csv",
        "--dt",
        "0.005",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in ["noise", "baseline", "findings", "final"] {
        assert!(!j[key].is_null(), "{key} missing");
    }
    assert!(!j["baseline"]["rms"].is_null() && !j["baseline"]["bic"].is_null());
    let f = &j["findings"][0];
    for key in [
        "physics",
        "equation",
        "pots",
        "stderr",
        "rms_before",
        "rms_after",
        "delta_bic",
        "validation",
        "accepted",
        "explanation",
    ] {
        assert!(!f[key].is_null(), "finding key {key} missing");
    }
    assert_eq!(f["physics"], "coulomb_friction");
    assert_eq!(f["accepted"], true);
    // the patched diagram runs
    let (code, _, err) = seda(&["run", out.to_str().unwrap(), "--t-end", "2"]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("seda diagnose: coulomb_friction in the z equation"));
    // and with each record's fitted initial conditions, as the report says
    let reproduce = j["reproduce"].as_array().unwrap();
    assert_eq!(reproduce.len(), 2);
    let pots2 = out.with_file_name("diagnosed.test2.pots.yaml");
    assert_eq!(reproduce[1]["pots"], pots2.to_str().unwrap());
    let (code, stdout, err) = seda(&[
        "run",
        out.to_str().unwrap(),
        "--pots",
        pots2.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    // test 2 is released in pitch: its fitted start, not record 1's
    let run: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let theta = run["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "theta")
        .unwrap();
    assert!(
        (theta["max"].as_f64().unwrap() - 0.03).abs() < 1e-3,
        "{theta}"
    );
    for p in j["final_pots"].as_array().unwrap() {
        assert!(p["robust_stderr"].is_number(), "{p}");
    }
    // before and after, with residuals, for each channel: a page per record
    assert!(
        !svg.exists(),
        "two records give pages, not {}",
        svg.display()
    );
    for (k, record) in [(1, "test1.csv"), (2, "test2.csv")] {
        let pic = Svg::read(&svg.with_file_name(format!("diagnosed-{k}.svg")));
        let lanes = pic.y_labels();
        assert_eq!(lanes.len(), 8, "{lanes:?}");
        for want in [
            "z before [m]",
            "z after [m]",
            "theta before [rad]",
            "theta after [rad]",
            "residual [rad]",
        ] {
            assert!(lanes.contains(&want), "{want} not in {lanes:?}");
        }
        pic.assert_texts(&[
            &format!("diagnosis · record {k} of 2"),
            record,
            "found: coulomb_friction (z)",
            "model test result",
            "rms ",
        ]);
        assert_eq!(pic.plot_areas().len(), 8);
        assert_eq!(pic.assert_curves_inside(100, 0.95), 8);
    }
    // and the decay curves beside it: a panel per record and channel
    let decay = Svg::read(&svg.with_file_name("diagnosed_decay.svg"));
    assert_eq!(decay.y_labels(), ["Δ / x_m [-]"; 4]);
    decay.assert_texts(&[
        "record 1: z",
        "record 2: theta",
        "dashed: the diagram as given",
    ]);
    assert!(decay.circles > 0);
    // and the restoring-force surface of the force the final model misses
    let surface = Svg::read(&svg.with_file_name("diagnosed_surface.svg"));
    surface.assert_texts(&[
        "the force the final model misses",
        "the samples' trajectory",
    ]);
    assert!(surface.has_text("ΔF"), "{:?}", surface.texts);
}

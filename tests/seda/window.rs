//! Release and end of the usable decay (`record::window`), and fits that
//! are unbiased by default and reproducible by `seda run`.

use crate::common::*;
use seda::fit::summary::FitSummary;
use seda::fit::{FitOptions, fit, solution_at_records};
use seda::record::{Record, Selection};
use std::path::PathBuf;

/// A synthetic 50 Hz record of hallberg_simplified through `seda run`
/// (6 s, noise σ = 1e-4 m/rad).
fn synthetic(name: &str, extra: &[&str]) -> PathBuf {
    let p = tmp(name);
    let ps = p.to_str().unwrap().to_string();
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
        &ps,
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = seda(&args);
    assert_eq!(code, 0, "{err}");
    p
}

fn two_tests() -> (PathBuf, PathBuf) {
    (
        synthetic("t1.csv", &["--seed", "3"]),
        synthetic(
            "t2.csv",
            &["--seed", "4", "--pots", "diagrams/pots/test2.yaml"],
        ),
    )
}

#[test]
fn the_default_fit_of_two_clean_records_is_unbiased() {
    let (r1, r2) = two_tests();
    let fit_json = |extra: &[&str]| {
        let mut args = vec![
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
            "--json",
        ];
        args.extend_from_slice(extra);
        seda_json(&args)
    };
    // fitted initial conditions (the default): a_z within 2 σ of the truth 57
    let j = fit_json(&[]);
    let (a_z, se) = (
        j["pots"]["a_z"].as_f64().unwrap(),
        j["stderr"]["a_z"].as_f64().unwrap(),
    );
    assert!((a_z - 57.0).abs() < 2.0 * se, "{a_z} ± {se}");
    assert!(j["initial"].as_array().unwrap().len() == 8);
    // the old default, held at the records' first samples: biased, and said
    let j = fit_json(&["--hold-initial"]);
    let (a_z, se) = (
        j["pots"]["a_z"].as_f64().unwrap(),
        j["stderr"]["a_z"].as_f64().unwrap(),
    );
    assert!((a_z - 57.0).abs() > 3.0 * se, "{a_z} ± {se}");
    assert!(
        j["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("--hold-initial")),
        "{}",
        j["warnings"]
    );
    // --tune-initial is still accepted (a no-op) and gives the default fit
    let k = fit_json(&["--tune-initial"]);
    assert_eq!(k["pots"]["a_z"], fit_json(&[])["pots"]["a_z"]);
}

/// The trace CSV's columns by name (comment lines and the header skipped).
fn trace_columns(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut names = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if names.is_empty() {
            // the header is `t [s],z [m],…`: the names without their units
            names = cells
                .iter()
                .map(|c| c.split(" [").next().unwrap_or(c).to_string())
                .collect();
            cols = vec![Vec::new(); names.len()];
            continue;
        }
        for (c, x) in cols.iter_mut().zip(&cells) {
            c.push(x.parse().unwrap());
        }
    }
    (names, cols)
}

#[test]
fn run_with_the_fitted_pot_file_reproduces_the_fitted_curve_of_each_record() {
    let (r1, r2) = two_tests();
    let program = diagram("hallberg_simplified.yaml");
    let wanted: Vec<String> = program.channels.iter().map(|c| c.name.clone()).collect();
    let sel = Selection::default();
    let records: Vec<_> = [&r1, &r2]
        .iter()
        .map(|p| Record::load(p).unwrap().select(&wanted, &[], &sel).unwrap())
        .collect();
    let options = FitOptions {
        tune: ["a_z", "n_z", "a_t", "n_t"].map(String::from).to_vec(),
        ..FitOptions::default()
    };
    let report = fit(
        &program,
        pots(&program, &[("a_z", 50.0)]),
        &records,
        &options,
        &mut |_, _| {},
    )
    .unwrap();
    assert!(report.initial.iter().all(|ic| ic.fitted));
    let curves = solution_at_records(&program, &report, &records, program.run.dt).unwrap();
    let summary = FitSummary::new(&program, &report, &[r1.clone(), r2.clone()]);
    let pot_file = tmp("fitted.yaml");
    let t0: Vec<f64> = records.iter().map(|r| r.t0).collect();
    std::fs::write(
        &pot_file,
        summary
            .pot_file_from(&program, "diagrams/hallberg_simplified.yaml", &t0)
            .unwrap(),
    )
    .unwrap();
    for (k, rec) in [&r1, &r2].iter().enumerate() {
        let trace = tmp("trace.csv");
        let (code, _, err) = seda(&[
            "run",
            "diagrams/hallberg_simplified.yaml",
            "--pots",
            pot_file.to_str().unwrap(),
            "--overlay",
            rec.to_str().unwrap(),
            "--sample",
            "0.02",
            "--out",
            trace.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(err.contains("fitted initial conditions"), "{err}");
        let (names, cols) = trace_columns(&trace);
        let n = records[k].channels[0].t.len();
        assert_eq!(cols[0].len(), n);
        for (c, ch) in program.channels.iter().enumerate() {
            let col = names.iter().position(|x| *x == ch.name).unwrap();
            let worst = (0..n)
                .map(|i| (cols[col][i] - curves[k][c][i]).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-9, "record {k} {}: {worst:e}", ch.name);
        }
    }
    // without an overlay naming a record, the diagram's own start
    let trace = tmp("plain.csv");
    let (code, _, err) = seda(&[
        "run",
        "diagrams/hallberg_simplified.yaml",
        "--pots",
        pot_file.to_str().unwrap(),
        "--out",
        trace.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (_, cols) = trace_columns(&trace);
    assert_eq!(cols[1][0], 0.03);
}

/// hallberg_simplified's test 1 (heave released from 0.03 m) at 50 Hz,
/// held at its start for `hold` s, then free; noise σ = 1e-4; as CSV text.
fn held_record(hold: f64, seed: u64) -> String {
    let p = diagram("hallberg_simplified.yaml");
    let mut m = seda::engine::Machine::new(&p, p.pot_values(&[])).unwrap();
    let x0 = m.initial_state();
    let run = seda::engine::RunSettings {
        t_end: 8.0,
        dt: 0.001,
        sample: 0.02,
        limit: 1e9,
    };
    let tr = seda::engine::simulate(&mut m, &x0, &run).unwrap();
    let k = (hold / 0.02).round() as usize;
    let n = k + tr.t.len();
    let nz = seda::record::signal::gaussian_noise(n, 1e-4, seed);
    let nt = seda::record::signal::gaussian_noise(n, 1e-4, seed + 100);
    let (z, th) = (tr.channel("z").unwrap(), tr.channel("theta").unwrap());
    let mut s = String::from("t,z,theta\n");
    for i in 0..n {
        let j = i.saturating_sub(k);
        s.push_str(&format!(
            "{},{:e},{:e}\n",
            i as f64 * 0.02,
            z[j] + nz[i],
            th[j] + nt[i]
        ));
    }
    s
}

#[test]
fn a_held_release_is_found_at_the_end_of_the_hold_and_the_fit_is_unbiased() {
    let p = diagram("hallberg_simplified.yaml");
    let wanted: Vec<String> = p.channels.iter().map(|c| c.name.clone()).collect();
    let rec = Record::parse(std::path::Path::new("held.csv"), &held_record(1.5, 5)).unwrap();
    // the old rule (largest excursion from the first samples' level) took the first trough
    let old = seda::record::signal::release_index(rec.column("z").unwrap()).unwrap();
    assert!(rec.t[old] > 1.9, "{}", rec.t[old]);
    let w = rec
        .window(&wanted, &Selection::default())
        .expect("a window");
    // released at 1.50 s (the last held sample is 1.48 s): within two samples
    assert!((w.t_release - 1.5).abs() <= 0.041, "{w}");
    assert!(
        matches!(w.release_reason, seda::record::window::ReleaseReason::HoldEnd { level } if (level - 0.03).abs() < 2e-4),
        "{w}"
    );
    assert_eq!(w.release_channel, "z");
    // the heave decays into the noise long before the record ends (9.5 s)
    assert_eq!(
        w.end_reason,
        seda::record::window::EndReason::NoiseFloor,
        "{w}"
    );
    assert!(w.t_end > 4.5 && w.t_end < 8.0, "{w}");
    let sel = Selection {
        from: Some(seda::record::Start::Release),
        auto_end: true,
        ..Selection::default()
    };
    let t = rec.select(&wanted, &[], &sel).unwrap();
    assert_eq!(t.t0, w.t_release);
    let options = FitOptions {
        tune: ["a_z", "n_z"].map(String::from).to_vec(),
        ..FitOptions::default()
    };
    let r = fit(
        &p,
        pots(&p, &[("a_z", 50.0)]),
        &[t],
        &options,
        &mut |_, _| {},
    )
    .unwrap();
    let a_z = r.pot("a_z").unwrap();
    let se = a_z.uncertainty().unwrap();
    assert!((a_z.value - 57.0).abs() < 2.0 * se, "{} ± {se}", a_z.value);
}

#[test]
fn a_record_that_starts_free_starts_at_its_first_sample() {
    let p = diagram("hallberg_simplified.yaml");
    let wanted: Vec<String> = p.channels.iter().map(|c| c.name.clone()).collect();
    let rec = Record::parse(std::path::Path::new("free.csv"), &held_record(0.0, 6)).unwrap();
    let w = rec.window(&wanted, &Selection::default()).unwrap();
    assert!(w.release <= 2, "{w}");
}

#[test]
fn kvlcc2_release_and_end_are_plausible_and_said() {
    let rec = Record::load(&root().join("tests/data/kvlcc2/model_test_21337.csv")).unwrap();
    let w = rec
        .window(&["phi".to_string()], &Selection::default())
        .unwrap();
    // upright until 22.4 s, pushed by hand to −9.6° at 24.9 s: the free
    // motion begins on the way there, after the push (−0.35° at 24.0 s)
    assert!(w.t_release > 24.5 && w.t_release < 24.95, "{w}");
    assert_eq!(
        w.release_reason,
        seda::record::window::ReleaseReason::HeelUp,
        "{w}"
    );
    // at 0 knots nothing stops: the decay is above the noise to the end
    assert!(w.t_end > 91.0, "{w}");
    let (code, _, err) = seda(&[
        "decay",
        "tests/data/kvlcc2/model_test_21337.csv",
        "--channel",
        "phi",
        "--from",
        "release",
        "--to",
        "end",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("release at 24.") && err.contains("heel-up"),
        "{err}"
    );
}

/// A roll decay with its end spoiled two ways, as a test engineer meets
/// them: the carriage stopping (a step of the mean and a new slow motion
/// at 30 s) and the gauge clipping (flat from 20 s). `--to end` trims at
/// the sample where the free decay stops, and says why.
#[test]
fn a_carriage_stop_and_a_flat_channel_end_the_usable_decay() {
    let clean = tmp("roll_clean.csv");
    let (code, _, err) = seda(&[
        "run",
        "diagrams/roll_decay.yaml",
        "--t-end",
        "40",
        "--sample",
        "0.01",
        "--noise",
        "5e-4",
        "--seed",
        "3",
        "--out",
        clean.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&clean).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let mut c = l.split(',');
            let t: f64 = c.next().unwrap().parse().unwrap();
            let phi: f64 = c.next().unwrap().parse().unwrap();
            (t, phi)
        })
        .collect();
    let write = |name: &str, f: &dyn Fn(f64, f64) -> f64| {
        let p = tmp(name);
        let mut s = header.clone() + "\n";
        for &(t, phi) in &rows {
            s.push_str(&format!("{t},{}\n", f(t, phi)));
        }
        std::fs::write(&p, s).unwrap();
        p
    };
    let stop = write("roll_stop.csv", &|t, phi| {
        if t > 30.0 {
            phi + 0.02 + 0.015 * (1.3 * (t - 30.0)).sin() * (-0.05 * (t - 30.0)).exp()
        } else {
            phi
        }
    });
    let flat = write("roll_flat.csv", &|t, phi| {
        if t > 20.0 { 0.0123 } else { phi }
    });
    for (p, t_end, why) in [(&stop, 30.0, "sudden change"), (&flat, 20.0, "flat")] {
        let (code, _, err) = seda(&[
            "decay",
            p.to_str().unwrap(),
            "--channel",
            "phi",
            "--from",
            "release",
            "--to",
            "end",
        ]);
        assert_eq!(code, 0, "{err}");
        let note = err
            .lines()
            .find(|l| l.contains("end at"))
            .unwrap_or_else(|| panic!("no end reported: {err}"));
        let at: f64 = note
            .split("end at ")
            .nth(1)
            .and_then(|s| s.split(' ').next())
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("{note}"));
        assert!(
            (at - t_end).abs() <= 0.1,
            "end at {at} s, want {t_end}: {note}"
        );
        assert!(note.contains(why), "{note}");
    }
}

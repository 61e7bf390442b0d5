//! Honest uncertainties (issue 11 item 6) and reproducible diagnoses
//! (item 7): robust standard errors against the scatter of estimates, and
//! `seda run` of a patched diagram against the diagnosed traces.

use crate::common::{root, tmp};
use seda::diagnose::library;
use seda::fit::{FitOptions, FitReport, fit};
use seda::record::Trimmed;
use std::path::Path;

/// Gaussian noise, deterministic (xorshift + Box–Muller).
fn gauss(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407)
        | 1;
    let mut u = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        ((s >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let (a, b) = (u(), u());
            (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
        })
        .collect()
}

/// Tests 1 and 2 (heave released from 0.03 m; pitch from 0.03 rad) of
/// `file`, 6 s at 50 Hz, with white noise σ = 1e-4 and `theta_error(t)`
/// added to the recorded pitch (a transducer's zero error).
fn records(
    file: &seda::model::Diagram,
    seed: u64,
    theta_error: &dyn Fn(f64) -> f64,
) -> Vec<Trimmed> {
    records_ar(file, seed, theta_error, 0.0)
}

/// As [`records`], the noise an AR(1) process of lag-1 correlation `phi`
/// (stationary standard deviation 1e-4).
fn records_ar(
    file: &seda::model::Diagram,
    seed: u64,
    theta_error: &dyn Fn(f64) -> f64,
    phi: f64,
) -> Vec<Trimmed> {
    let p = seda::diagram::compile_parsed(Path::new("truth"), "", file)
        .unwrap()
        .program;
    let mut recs = Vec::new();
    for (k, set) in [vec![], vec![("z0", 0.0), ("theta0", 0.03)]]
        .iter()
        .enumerate()
    {
        let ov: Vec<(usize, f64)> = set
            .iter()
            .map(|(n, v)| (p.pot_index(n).unwrap(), *v))
            .collect();
        let mut m = seda::Machine::new(&p, p.pot_values(&ov)).unwrap();
        let x0 = m.initial_state();
        let run = seda::engine::RunSettings {
            t_end: 6.0,
            dt: 0.005,
            sample: 0.02,
            limit: 1e9,
        };
        let tr = seda::simulate(&mut m, &x0, &run).unwrap();
        let n = tr.t.len();
        let ar = |w: Vec<f64>| {
            let mut x = vec![0.0; w.len()];
            let mut prev = w[0];
            for i in 0..w.len() {
                prev = if i == 0 {
                    w[0]
                } else {
                    phi * prev + (1.0 - phi * phi).sqrt() * w[i]
                };
                x[i] = prev;
            }
            x
        };
        let (gz, gt) = (
            ar(gauss(n, 100 * seed + 2 * k as u64)),
            ar(gauss(n, 100 * seed + 2 * k as u64 + 1)),
        );
        let iz = p.channels.iter().position(|c| c.name == "z").unwrap();
        let it = p.channels.iter().position(|c| c.name == "theta").unwrap();
        let mut csv = String::from("t,z,theta\n");
        for i in 0..n {
            let t = tr.t[i];
            csv.push_str(&format!(
                "{t},{:e},{:e}\n",
                tr.values[iz][i] + 1e-4 * gz[i],
                tr.values[it][i] + 1e-4 * gt[i] + theta_error(t)
            ));
        }
        let rec =
            seda::record::Record::parse(Path::new(&format!("test{}.csv", k + 1)), &csv).unwrap();
        recs.push(
            rec.select(&["z".into(), "theta".into()], &[], &Default::default())
                .unwrap(),
        );
    }
    recs
}

fn simplified() -> seda::model::Diagram {
    seda::diagram::load_flat(&root().join("diagrams/hallberg_simplified.yaml")).unwrap()
}

/// `file` with the library's candidate `physics` in `equation`, its pots at `values`.
fn with(
    file: &seda::model::Diagram,
    physics: &str,
    equation: &str,
    values: &[f64],
) -> seda::model::Diagram {
    let prog = seda::diagram::compile_parsed(Path::new("d"), "", file)
        .unwrap()
        .program;
    let pv = prog.pot_values(&[]);
    let dofs = library::dofs(file, &|n| prog.pot_index(n).map(|i| pv[i]));
    let cands = library::candidates(file, &dofs);
    let c = cands
        .iter()
        .find(|c| c.physics == physics && c.equation == equation)
        .unwrap();
    let pots = c.pots();
    library::apply(file, &[&c.patch], &|n| {
        pots.iter().position(|p| p == n).map(|i| values[i])
    })
}

fn fit_to(file: &seda::model::Diagram, tune: &[&str], recs: &[Trimmed]) -> FitReport {
    fit_with(file, tune, recs, true)
}

fn fit_with(
    file: &seda::model::Diagram,
    tune: &[&str],
    recs: &[Trimmed],
    secant_errors: bool,
) -> FitReport {
    let p = seda::diagram::compile_parsed(Path::new("model"), "", file)
        .unwrap()
        .program;
    let options = FitOptions {
        tune: tune.iter().map(|s| s.to_string()).collect(),
        tune_initial: true,
        dt: Some(0.005),
        secant_errors,
        ..FitOptions::default()
    };
    fit(&p, p.pot_values(&[]), recs, &options, &mut |_, _| {}).unwrap()
}

const TUNE: [&str; 4] = ["a_z", "n_z", "a_t", "n_t"];

/// The true values of [`TUNE`] in `hallberg_simplified.yaml` (Hallberg's eq. 11).
const TRUE: [f64; 4] = [57.0, -105.0, 50.0, -75.0];

/// The standard deviation of `x` (n − 1 in the denominator).
fn sd(x: &[f64]) -> f64 {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// The true model and white noise: the residual is white, the robust
/// errors of the pots are the nominal ones within 30 % (of the fitted
/// starts within 50 %), and the truth lies within 3 σ.
#[test]
fn white_noise_and_the_true_model_keep_the_nominal_errors() {
    let truth = simplified();
    for seed in 1..=8 {
        let recs = records(&truth, seed, &|_| 0.0);
        let r = fit_to(&truth, &TUNE, &recs);
        assert!(r.whiteness.white, "seed {seed}: {:?}", r.whiteness);
        assert!(
            r.whiteness.bandwidth.iter().all(|&l| l <= 4),
            "{:?}",
            r.whiteness
        );
        for (p, t) in r.pots.iter().zip(TRUE) {
            let (e, rb) = (p.stderr.unwrap(), p.robust_stderr.unwrap());
            assert!(
                (rb / e - 1.0).abs() < 0.3,
                "seed {seed} {}: {e} against {rb}",
                p.name
            );
            assert_eq!(p.uncertainty(), Some(e), "white: the nominal error is used");
            assert!(
                (p.value - t).abs() < 3.0 * e,
                "seed {seed} {}: {} ± {e}",
                p.name,
                p.value
            );
        }
        // a start is set by the first samples mostly: the sandwich, a sum
        // of squares over them, is noisier there
        for ic in r.initial.iter() {
            let (e, rb) = (ic.stderr.unwrap(), ic.robust_stderr.unwrap());
            assert!(
                (rb / e - 1.0).abs() < 0.5,
                "seed {seed} {}: {e} against {rb}",
                ic.state
            );
        }
    }
}

/// The true model and coloured sensor noise (AR(1), lag-1 correlation
/// 0.85, as behind an anti-aliasing filter): over 16 noise seeds the
/// estimates scatter 2–3× more than the nominal errors say; the robust
/// errors come within 40 % of the scatter (measured 0.70–1.04 of it: the
/// Bartlett estimate on a 301-sample record is biased low by about a
/// quarter), and the truth lies within 3 robust σ where the nominal 3 σ
/// misses it.
#[test]
fn coloured_noise_scatter_is_what_the_robust_errors_say() {
    let truth = simplified();
    let seeds = 16;
    let mut est = vec![Vec::new(); 4];
    let (mut nominal, mut robust) = (vec![0.0; 4], vec![0.0; 4]);
    let (mut miss_nominal, mut miss_used) = (0, 0);
    for seed in 1..=seeds {
        let recs = records_ar(&truth, seed, &|_| 0.0, 0.85);
        let r = fit_to(&truth, &TUNE, &recs);
        assert!(
            !r.whiteness.white,
            "seed {seed}: coloured noise taken for white"
        );
        for (j, p) in r.pots.iter().enumerate() {
            est[j].push(p.value);
            nominal[j] += p.stderr.unwrap() / seeds as f64;
            robust[j] += p.robust_stderr.unwrap() / seeds as f64;
            let err = (p.value - TRUE[j]).abs();
            miss_nominal += usize::from(err > 3.0 * p.stderr.unwrap());
            miss_used += usize::from(err > 3.0 * p.uncertainty().unwrap());
        }
    }
    for j in 0..4 {
        let scatter = sd(&est[j]);
        assert!(
            nominal[j] < 0.5 * scatter,
            "{}: nominal {} scatter {scatter}",
            TUNE[j],
            nominal[j]
        );
        assert!(
            (0.6..1.3).contains(&(robust[j] / scatter)),
            "{}: robust {} scatter {scatter}",
            TUNE[j],
            robust[j]
        );
    }
    // 64 estimates: the nominal 3 σ misses the truth often (21 times), the robust 3 σ once
    assert!(miss_nominal >= 8, "nominal 3 σ missed {miss_nominal} of 64");
    assert!(miss_used <= 1, "robust 3 σ missed {miss_used} of 64");
}

/// Issue 11's example: a zero error fitted where the zero drifts (1.2e-3
/// rad at the release, 2e-4 rad/s): the fitted zero error is the mean
/// zero over the record, 1.82e-3 ± 1.1e-5 (nominal) against the 1.2e-3 at
/// the release — 58 nominal σ off. The residual is a ramp and not white;
/// the robust error is 10× the nominal and the truth 6 robust σ off. No
/// error from the residual can cover such a bias in full (the offset and
/// the mean drift are one parameter to these records; the Bartlett
/// sandwich of a ramp is at most ≈ 0.3 of it): the robust error says the
/// estimate is uncertain at the size of the misfit, and the residual
/// analysis says why.
#[test]
fn a_wrong_model_has_robust_errors_of_the_size_of_its_misfit() {
    let truth = simplified();
    let model = with(&truth, "sensor_offset", "theta", &[0.0]);
    let mut tune = TUNE.to_vec();
    tune.push("off_theta");
    for seed in 1..=3 {
        let recs = records(&truth, seed, &|t| 1.2e-3 + 2e-4 * t);
        let r = fit_to(&model, &tune, &recs);
        assert!(!r.whiteness.white);
        let p = r.pot("off_theta").unwrap();
        let (e, rb) = (p.stderr.unwrap(), p.robust_stderr.unwrap());
        let err = (p.value - 1.2e-3).abs();
        assert!((p.value - 1.815e-3).abs() < 1e-5, "{}", p.value);
        assert!(err > 40.0 * e, "nominal {e} against the error {err}");
        assert!(rb > 8.0 * e, "robust {rb} against nominal {e}");
        assert!(err < 8.0 * rb, "robust {rb} against the error {err}");
        assert_eq!(p.uncertainty(), Some(rb), "not white: the larger is used");
    }
}

/// Linear damping fitted to quadratic heave damping (n_z2 = −300 kp s²/m²):
/// the heave test (released from 0.03 m) and the pitch test (heave only by
/// coupling, a tenth of the amplitude) give equivalent linear dampings
/// 16 kp s/m apart — 20 nominal σ. Where the model misses (the heave
/// test) the residual is not white and the robust error is over 4× the
/// nominal; where the amplitude is small and the model fits (the pitch
/// test) the residual is white and the two agree. The difference between
/// the records is then 6 σ: the robust error is of the size of the
/// misfit, the difference of amplitudes the rest (issue 11 item 2 tells
/// the two apart by fitting records alone).
#[test]
fn linear_damping_on_a_quadratic_record_widens_its_error() {
    let truth = simplified();
    let quad = with(&truth, "quadratic_damping", "z", &[-300.0]);
    for seed in 1..=3 {
        let recs = records(&quad, seed, &|_| 0.0);
        let heave = fit_to(&truth, &TUNE, &recs[..1]);
        let pitch = fit_to(&truth, &TUNE, &recs[1..]);
        assert!(!heave.whiteness.white && pitch.whiteness.white);
        let (h, p) = (heave.pot("n_z").unwrap(), pitch.pot("n_z").unwrap());
        assert!(h.robust_stderr.unwrap() > 4.0 * h.stderr.unwrap());
        assert!((p.robust_stderr.unwrap() / p.stderr.unwrap() - 1.0).abs() < 0.3);
        let d = (h.value - p.value).abs();
        let nominal = h.stderr.unwrap().hypot(p.stderr.unwrap());
        let used = h.uncertainty().unwrap().hypot(p.uncertainty().unwrap());
        assert!(d > 15.0 * nominal, "{d} against nominal {nominal}");
        assert!(d < 8.0 * used, "{d} against {used}");
    }
}

/// Issue 11 item 7: the patched diagram of a diagnosis of two concealed
/// records (tests/data/concealed: dry friction in the heave rig), written
/// with its pot file per record and run as `seda run` runs it, reproduces
/// the diagnosed trace of each record to 1e-9 — and the residual RMS the
/// diagnosis reported; without record 2's pot file, record 2 is not
/// reproduced (its fitted initial conditions are what it needs). The JSON
/// lists every final pot with its standard errors.
#[test]
fn seda_run_of_the_patched_diagram_reproduces_every_record() {
    let dir = root().join("tests/data/concealed");
    let flat = simplified();
    let wanted = vec!["z".to_string(), "theta".to_string()];
    let recs: Vec<Trimmed> = ["test1.csv", "test2.csv"]
        .iter()
        .map(|f| {
            seda::record::Record::load(&dir.join(f))
                .unwrap()
                .select(&wanted, &[], &Default::default())
                .unwrap()
        })
        .collect();
    let opts = seda::diagnose::DiagnoseOptions {
        max_findings: 1,
        ..Default::default()
    };
    let r = seda::diagnose::diagnose(&flat, &recs, &opts, &|_| {}).unwrap();
    let accepted: Vec<&str> = r
        .findings
        .iter()
        .filter(|f| f.accepted)
        .map(|f| f.physics.as_str())
        .collect();
    assert_eq!(accepted, ["coulomb_friction"]);
    // the JSON: every final pot with value, start and both errors; the starts per record
    let names: Vec<String> = ["test1.csv", "test2.csv"].map(String::from).to_vec();
    let summary = seda::diagnose::summary::DiagnoseSummary::new("t", &r, &names);
    let json: serde_json::Value = serde_json::to_value(&summary).unwrap();
    let pots = json["final_pots"].as_array().unwrap();
    assert_eq!(pots.len(), 5, "{pots:?}"); // a_z, n_z, a_t, n_t, fc_z
    for p in pots {
        for key in [
            "name",
            "value",
            "start",
            "stderr",
            "robust_stderr",
            "uncertainty",
        ] {
            assert!(!p[key].is_null(), "{key} of {p}");
        }
    }
    assert_eq!(json["final_initial"].as_array().unwrap().len(), 2);
    assert!(json["findings"][0]["robust_stderr"].is_array());
    // write the patched diagram and the pot files, as `seda diagnose --out` does
    let out = tmp("patched.yaml");
    std::fs::write(&out, seda::model::yaml::write(&r.patched, &[], &r.notes)).unwrap();
    let carried = seda::fit::initial::Carried {
        diagram: r.patched.clone(),
        records: r.final_initial.clone(),
    };
    let patched = seda::diagram::load(&out).unwrap().program;
    let fr = r.final_report.as_ref().unwrap();
    let dt = patched.run.dt;
    let diagnosed = seda::fit::solution_at_records(&patched, fr, &recs, dt).unwrap();
    // `seda run FILE --pots POTS`: the run settings and pots of the files
    let run_with = |pots: Option<&Path>| {
        let files = pots.map(|p| vec![p.to_path_buf()]).unwrap_or_default();
        let values =
            seda::pots::values(&patched, &seda::pots::PotSources::files(files), &[]).unwrap();
        let mut m = seda::Machine::new(&patched, values).unwrap();
        let x0 = m.initial_state();
        seda::simulate(&mut m, &x0, &patched.run).unwrap()
    };
    for (k, rec) in recs.iter().enumerate() {
        let pot_path = out.with_file_name(format!("patched.test{}.pots.yaml", k + 1));
        let text = carried.pot_file(k, &[], "test").unwrap().unwrap();
        std::fs::write(&pot_path, text).unwrap();
        let trace = run_with(Some(&pot_path));
        let mut worst: f64 = 0.0;
        for ch in &rec.channels {
            let tc = patched
                .channels
                .iter()
                .position(|c| c.name == ch.name)
                .unwrap();
            let mut ss = 0.0;
            for (i, (&t, &d)) in ch.t.iter().zip(&ch.v).enumerate() {
                let j = trace
                    .t
                    .iter()
                    .position(|&s| (s - t).abs() < 1e-9)
                    .unwrap_or_else(|| panic!("record time {t} is not a sample of the run"));
                let v = trace.values[tc][j];
                worst = worst.max((v - diagnosed[k][tc][i]).abs());
                ss += (v - d).powi(2);
            }
            let rms = (ss / ch.v.len() as f64).sqrt();
            let reported = r
                .final_fit
                .rms
                .iter()
                .find(|c| c.record == k && c.channel == ch.name)
                .unwrap()
                .rms;
            assert!(
                (rms / reported - 1.0).abs() < 1e-9,
                "record {k} {}: {rms} against {reported}",
                ch.name
            );
        }
        assert!(
            worst < 1e-9,
            "record {k}: seda run differs from the diagnosis by {worst:e}"
        );
    }
    // record 2 with the diagram's own (record 1's) starts: not its trace
    let plain = run_with(None);
    let tc = patched
        .channels
        .iter()
        .position(|c| c.name == "theta")
        .unwrap();
    let j = plain
        .t
        .iter()
        .position(|&s| (s - recs[1].channels[1].t[0]).abs() < 1e-9)
        .unwrap();
    assert!((plain.values[tc][j] - diagnosed[1][tc][0]).abs() > 0.02);
}

/// Dry friction (0.4 kp in the heave guides, the concealed case) fitted
/// with the true model: sign(z′) switches inside RK4 steps, so that the
/// residual is not smooth in the pots. A tangent Jacobian (steps of 1e-6)
/// straddles those jumps and gave the friction errors 5× too small on a
/// quarter of the seeds (1e-3 against a scatter of 5.7e-3); the secant
/// over ± σ/2 that the fit uses gives every seed's error within a factor
/// 2 of the scatter over 12 noise seeds, and their mean within 30 %.
#[test]
fn dry_friction_errors_match_the_scatter_over_seeds() {
    let truth = with(&simplified(), "coulomb_friction", "z", &[-0.4]);
    let mut tune = TUNE.to_vec();
    tune.push("fc_z");
    let (mut est, mut errors, mut tangent) = (Vec::new(), Vec::new(), Vec::new());
    for seed in 1..=12 {
        let recs = records(&truth, seed, &|_| 0.0);
        let r = fit_to(&truth, &tune, &recs);
        let p = r.pot("fc_z").unwrap();
        est.push(p.value);
        errors.push(p.uncertainty().unwrap());
        let t = fit_with(&truth, &tune, &recs, false);
        tangent.push(t.pot("fc_z").unwrap().stderr.unwrap());
    }
    let scatter = sd(&est);
    // the tangent Jacobian's errors: a quarter of them 5× too small
    let small = tangent.iter().filter(|&&e| e < 0.3 * scatter).count();
    assert!(small >= 2, "{tangent:?} against the scatter {scatter}");
    for e in &errors {
        assert!(
            (0.5..2.0).contains(&(e / scatter)),
            "{e} against the scatter {scatter}: {errors:?}"
        );
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    assert!(
        (mean / scatter - 1.0).abs() < 0.3,
        "{mean} against {scatter}"
    );
}

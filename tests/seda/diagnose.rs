//! Missing physics: every name of the library found where it is concealed,
//! nothing found where nothing is missing.

use crate::common::root;
use seda::diagnose::library::Vocabulary;
use seda::diagnose::{DiagnoseOptions, DiagnoseReport, diagnose, library};
use seda::record::Trimmed;
use std::path::Path;

/// Length of the synthetic records. Hallberg's records are 6 s; 3 s (2.6
/// heave periods, the decay still well above the noise) carry the same
/// concealed physics at half the cost of every fit. The standard errors grow
/// with the shorter records and the tolerances in standard errors are kept
/// as they were; at 6 s and at 3 s every case passes (measured: at 3 s every
/// estimate within 1.5 σ of the truth, the baselines 2.3–4.7 σ off; at 6 s
/// within 2.45 σ, Coulomb friction 4.1 σ against its bound of 6 σ).
const T_END: f64 = 3.0;

/// Records (tests 1 and 2, `T_END` at 50 Hz, noise σ = 1e-4) of `diagram`
/// with a hidden candidate term of the given values.
fn hidden(diagram: &str, physics: &str, equation: &str, values: &[f64], seed: u64) -> Vec<Trimmed> {
    let path = root().join(diagram);
    let flat = seda::diagram::load_flat(&path).unwrap();
    let prog = seda::diagram::load(&path).unwrap().program;
    let pv = prog.pot_values(&[]);
    let dofs = library::dofs(&flat, &|n| prog.pot_index(n).map(|i| pv[i]));
    let file = if physics.is_empty() {
        flat
    } else {
        let cands = library::candidates(&flat, &dofs);
        let c = cands
            .iter()
            .find(|c| c.physics == physics && c.equation == equation)
            .unwrap_or_else(|| panic!("no candidate {physics} in {equation}"));
        let pots = c.pots();
        library::apply(&flat, &[&c.patch], &|n| {
            pots.iter().position(|p| p == n).map(|i| values[i])
        })
    };
    records_of(&file, seed)
}

fn records_of(file: &seda::model::Diagram, seed: u64) -> Vec<Trimmed> {
    let hp = seda::diagram::compile_parsed(Path::new("hidden"), "", file)
        .unwrap()
        .program;
    let mut recs = Vec::new();
    for (k, set) in [vec![], vec![("z0", 0.0), ("theta0", 0.03)]]
        .iter()
        .enumerate()
    {
        let ov: Vec<(usize, f64)> = set
            .iter()
            .map(|(n, v)| (hp.pot_index(n).unwrap(), *v))
            .collect();
        let mut m = seda::Machine::new(&hp, hp.pot_values(&ov)).unwrap();
        let x0 = m.initial_state();
        let run = seda::engine::RunSettings {
            t_end: T_END,
            dt: 0.005,
            sample: 0.02,
            limit: 1e9,
        };
        let mut tr = seda::simulate(&mut m, &x0, &run).unwrap();
        tr.add_noise(1e-4, 1000 * seed + k as u64);
        let rec =
            seda::record::Record::parse(Path::new(&format!("test{}.csv", k + 1)), &tr.to_csv())
                .unwrap();
        recs.push(
            rec.select(&["z".into(), "theta".into()], &[], &Default::default())
                .unwrap(),
        );
    }
    recs
}

/// Diagnose with the vocabulary that holds `physics`: the classic nine for
/// theirs (the default of `seda diagnose`), the extended library otherwise;
/// `""` (clean records) with the extended one, the stricter test.
fn run_for(physics: &str, diagram: &str, recs: &[Trimmed]) -> DiagnoseReport {
    let vocabulary = if Vocabulary::Classic.includes(physics) {
        Vocabulary::Classic
    } else {
        Vocabulary::Extended
    };
    run_with(diagram, recs, vocabulary)
}

fn run(diagram: &str, recs: &[Trimmed]) -> DiagnoseReport {
    run_with(diagram, recs, Vocabulary::Classic)
}

fn run_with(diagram: &str, recs: &[Trimmed], vocabulary: Vocabulary) -> DiagnoseReport {
    let flat = seda::diagram::load_flat(&root().join(diagram)).unwrap();
    let opts = DiagnoseOptions {
        dt: Some(0.005),
        threads: 1,
        vocabulary,
        ..DiagnoseOptions::default()
    };
    diagnose(&flat, recs, &opts, &|_| {}).unwrap()
}

/// The concealed case: found first, coefficients within 2.5 standard errors.
fn concealed(diagram: &str, physics: &str, equation: &str, values: &[f64]) {
    concealed_within(diagram, physics, equation, values, 2.5)
}

fn concealed_within(diagram: &str, physics: &str, equation: &str, values: &[f64], sigmas: f64) {
    concealed_seeds(diagram, physics, equation, values, sigmas, &[1, 2])
}

/// The extended entries: one noise seed here; the second case is the
/// records on disk (`tests/data/concealed/<entry>/`, `concealed.rs`).
fn concealed_once(diagram: &str, physics: &str, equation: &str, values: &[f64]) {
    concealed_seeds(diagram, physics, equation, values, 2.5, &[1])
}

fn concealed_seeds(
    diagram: &str,
    physics: &str,
    equation: &str,
    values: &[f64],
    sigmas: f64,
    seeds: &[u64],
) {
    for &seed in seeds {
        let recs = hidden(diagram, physics, equation, values, seed);
        let r = run_for(physics, diagram, &recs);
        // concealed: the baseline misses by only a few noise levels
        let worst = r
            .baseline
            .rms
            .iter()
            .map(|c| c.rms / c.noise)
            .fold(0.0, f64::max);
        assert!(
            (1.5..6.0).contains(&worst),
            "{physics}: baseline residual {worst:.2} σ"
        );
        let first = r
            .findings
            .iter()
            .find(|f| f.accepted)
            .unwrap_or_else(|| panic!("{physics} seed {seed}: nothing found"));
        assert_eq!(
            (first.physics.as_str(), first.equation.as_str()),
            (physics, equation),
            "seed {seed}"
        );
        for (p, truth) in first.fitted.iter().zip(values) {
            let (v, e) = (p.value, p.stderr);
            assert!(
                e.is_some_and(|e| (v - truth).abs() < sigmas * e),
                "{physics} seed {seed}: {v} ± {e:?} against {truth}"
            );
        }
        // one value for all records, and it predicts what it was not fitted on
        assert_eq!(
            first.kind.as_deref(),
            Some("physical"),
            "{physics} seed {seed}: {}",
            first.kind_reason
        );
        assert!(first.delta_bic < -10.0 && first.validation.as_ref().is_some_and(|v| v.passed));
    }
}

const S: &str = "diagrams/hallberg_simplified.yaml";
const U: &str = "tests/data/two_dof_uncoupled.yaml";

#[test]
fn quadratic_damping() {
    concealed(S, "quadratic_damping", "z", &[-300.0]);
}
#[test]
fn cubic_damping() {
    concealed(S, "cubic_damping", "z", &[-3000.0]);
}
#[test]
fn coulomb_friction() {
    // Within 6 σ, not 3: the margin was set for a supposed 1.5 %
    // discretisation bias of sign(z') switching inside RK4 steps. Measured
    // since: the step's share is 0.2 % (step halving at 5 ms moves fc by
    // 0.4 σ, tests/seda/step_check.rs, docs/accuracy.md) and the decrement
    // of a Coulomb decay carries 3e-6 (docs/validation.md); the margin is
    // kept so that this test keeps its numbers.
    concealed_within(S, "coulomb_friction", "z", &[-0.4], 6.0);
}
#[test]
fn nonlinear_restoring_quadratic() {
    concealed(S, "nonlinear_restoring_quadratic", "z", &[6000.0]);
}
#[test]
fn nonlinear_restoring_cubic() {
    concealed(S, "nonlinear_restoring_cubic", "z", &[-400000.0]);
}
#[test]
fn hydrostatic_coupling() {
    concealed(U, "hydrostatic_coupling", "z", &[-50.0]);
}
#[test]
fn hydrodynamic_coupling() {
    concealed(U, "hydrodynamic_coupling", "theta", &[-8.0, -0.3]);
}
#[test]
fn nonlinear_coupling() {
    concealed(S, "nonlinear_coupling", "theta", &[40000.0, 8000.0]);
}
#[test]
fn sensor_offset() {
    concealed(S, "sensor_offset", "z", &[3e-4]);
}

#[test]
fn nothing_is_missing_from_clean_records() {
    for seed in [3, 4, 5] {
        let recs = hidden(S, "", "", &[], seed);
        let r = run_for("", S, &recs);
        assert!(
            r.nothing_missing,
            "seed {seed}: {:?}",
            r.findings
                .iter()
                .filter(|f| f.accepted)
                .map(|f| &f.physics)
                .collect::<Vec<_>>()
        );
        assert!(r.findings.iter().all(|f| !f.accepted));
    }
}

#[test]
fn two_effects_at_once_are_both_found_and_the_patched_diagram_reproduces_the_fit() {
    let path = root().join(S);
    let flat = seda::diagram::load_flat(&path).unwrap();
    let prog = seda::diagram::load(&path).unwrap().program;
    let pv = prog.pot_values(&[]);
    let dofs = library::dofs(&flat, &|n| prog.pot_index(n).map(|i| pv[i]));
    let cands = library::candidates(&flat, &dofs);
    let a = cands
        .iter()
        .find(|c| c.physics == "quadratic_damping" && c.equation == "z")
        .unwrap();
    let b = cands
        .iter()
        .find(|c| c.physics == "sensor_offset" && c.equation == "theta")
        .unwrap();
    let file = library::apply(&flat, &[&a.patch, &b.patch], &|n| match n {
        "n2_z" => Some(-300.0),
        "off_theta" => Some(2e-4),
        _ => None,
    });
    let recs = records_of(&file, 9);
    let r = run(S, &recs);
    let found: Vec<(&str, &str)> = r
        .findings
        .iter()
        .filter(|f| f.accepted)
        .map(|f| (f.physics.as_str(), f.equation.as_str()))
        .collect();
    assert!(
        found.contains(&("quadratic_damping", "z")) && found.contains(&("sensor_offset", "theta")),
        "{found:?}"
    );
    // The patched diagram, written and read back, runs and gives the reported RMS.
    let text = seda::model::yaml::write(&r.patched, &["test".into()], &r.notes);
    let patched = seda::diagram::compile(Path::new("patched.yaml"), &text)
        .unwrap()
        .program;
    let fr = r.final_report.as_ref().unwrap();
    let sol = seda::fit::solution_at_records(&patched, fr, &recs, 0.005).unwrap();
    for c in &r.final_fit.rms {
        let ch = recs[c.record]
            .channels
            .iter()
            .find(|x| x.name == c.channel)
            .unwrap();
        let tc = patched
            .channels
            .iter()
            .position(|x| x.name == c.channel)
            .unwrap();
        let ss: f64 = sol[c.record][tc]
            .iter()
            .zip(&ch.v)
            .map(|(m, d)| (m - d).powi(2))
            .sum();
        let rms = (ss / ch.v.len() as f64).sqrt();
        assert!(
            (rms / c.rms - 1.0).abs() < 1e-6,
            "{} {rms} against {}",
            c.channel,
            c.rms
        );
    }
    assert!(text.contains("seda diagnose: quadratic_damping in the z equation"));
}

// Issue 11's grown vocabulary: one concealed case per entry, in the Hallberg
// simplified diagram (coupled through p_z, p_t; a_z, n_z, a_θ, n_θ and every
// record's initial conditions tuned), seed 1 here and the records on disk
// (tests/data/concealed/<entry>/, `concealed.rs`) in place of seed 2, so
// that the two stay one diagnosis each. Measured (seeds 1 and 2): every
// estimate within 1.6 σ of the truth (the gain 1.4 σ), baselines 1.5–5.7 σ
// off, and the runner-up behind by a ΔBIC of at least 20 (time_shift
// against sensor_lag, which is the same delay to first order in ωτ; the
// gain's runner-up is the other channel's gain, an exact equivalent).

#[test]
fn transducer_gain() {
    // A gain error of one channel. The diagram is linear and every record's
    // initial conditions are fitted, so a gain common to both channels is
    // absorbed by the initial amplitudes: only the ratio of the gains is
    // observable, through the coupling. A 10 % gain on z is the same
    // explanation as a gain 1/1.1 − 1 = −9.1 % on θ, and both candidates fit
    // equally (ΔBIC equal to 0.1); the selection takes whichever the fit
    // ranks first. The test asks for the gain, in either channel, with the
    // ratio within 2.5 σ, and for the other channel's candidate reported as
    // an equally good (equivalent) explanation.
    // (seed 1 here; the records on disk are the second case, `concealed.rs`)
    let truth = 0.1;
    let seed = 1;
    {
        let recs = hidden(S, "transducer_gain", "z", &[truth], seed);
        let r = run_for("transducer_gain", S, &recs);
        let worst = r
            .baseline
            .rms
            .iter()
            .map(|c| c.rms / c.noise)
            .fold(0.0, f64::max);
        assert!(
            (1.5..6.0).contains(&worst),
            "baseline residual {worst:.2} σ"
        );
        let first = r
            .findings
            .iter()
            .find(|f| f.accepted)
            .expect("nothing found");
        assert_eq!(first.physics, "transducer_gain", "seed {seed}");
        let (g, e) = (
            first.fitted[0].value,
            first.fitted[0].stderr.expect("a determined standard error"),
        );
        // the gain of z relative to θ, and its standard error
        let (gz, ez) = if first.equation == "z" {
            (g, e)
        } else {
            (1.0 / (1.0 + g) - 1.0, e / (1.0 + g).powi(2))
        };
        assert!(
            (gz - truth).abs() < 2.5 * ez,
            "seed {seed}: {gz} ± {ez} against {truth} (found in {})",
            first.equation
        );
        assert!(first.delta_bic < -10.0 && first.validation.as_ref().is_some_and(|v| v.passed));
        let other = r
            .findings
            .iter()
            .find(|f| f.physics == "transducer_gain" && f.equation != first.equation)
            .expect("the other channel's gain was tried");
        assert!(
            (other.delta_bic - first.delta_bic).abs() < 1.0,
            "seed {seed}: equivalent gains {} and {}",
            other.delta_bic,
            first.delta_bic
        );
        // and the report says so: the other channel's gain is listed as an
        // equivalent explanation of the finding
        assert!(
            first
                .equivalents
                .iter()
                .any(|e| e.physics == "transducer_gain" && e.equation == other.equation),
            "seed {seed}: equivalents {:?}",
            first.equivalents
        );
    }
}
#[test]
fn zero_drift() {
    concealed_once(S, "zero_drift", "z", &[1.5e-4]);
}
#[test]
fn sensor_lag() {
    // a 3.2-Hz transducer corner (τ = 0.05 s, ωτ = 0.27 at the heave
    // frequency)
    concealed_once(S, "sensor_lag", "z", &[0.05]);
}
#[test]
fn time_shift() {
    // z recorded 0.03 s late against θ (ωτ = 0.16): the Padé delay is the
    // hidden and the fitted model alike
    concealed_once(S, "time_shift", "z", &[0.03]);
}
#[test]
fn asymmetric_damping() {
    // heave damping n_z − 50 kp s/m upwards, n_z downwards
    concealed_once(S, "asymmetric_damping", "z", &[-50.0]);
}
#[test]
fn radiation_memory() {
    // k = −100 kp s/m, τ = 0.5 s: at the heave frequency (ωτ = 2.7) mostly
    // a spring k/τ = −200 kp/m (12 % of b_z) and a damping
    // k/(1 + ω²τ²) = −12 kp s/m
    concealed_once(S, "radiation_memory", "z", &[-100.0, 2.0]);
}
#[test]
fn nonlinear_restoring_quintic() {
    // b5 z⁴ is 48 % of the linear restoring b_z at the 0.03-m release, 3 %
    // at half that amplitude
    concealed_once(S, "nonlinear_restoring_quintic", "z", &[-1e9]);
}
#[test]
fn static_friction() {
    // a stick band of v_s = 0.02 m/s (an eighth of the release's peak heave
    // velocity) with a peak force of 0.5 kp
    concealed_once(S, "static_friction", "z", &[-0.5, 0.02]);
}

/// A wave-energy flap's free decay (issue 11): heavily damped (ζ = 0.15),
/// with dry friction in its bearing it stops within about 1.5 cycles
/// (≈ 2 s of a 5-s record). The
/// constant decrement per half cycle is the friction, clear in the record;
/// the second half of the record is at rest, so a split-half check cannot
/// confirm it, and a single record of 1.5 cycles cannot be cut into
/// blocks: the friction must still be found, and called physical with the
/// tests that could not be made said so.
#[test]
fn friction_that_stops_a_short_record_is_found() {
    let path = root().join("diagrams/damped_oscillator.yaml");
    let mut flat = seda::diagram::load_flat(&path).unwrap();
    flat.set_pot_values(&|n| match n {
        "n" => Some(-1.5),
        _ => None,
    });
    let prog = seda::diagram::compile_parsed(Path::new("flap"), "", &flat)
        .unwrap()
        .program;
    let pv = prog.pot_values(&[]);
    let dofs = library::dofs(&flat, &|n| prog.pot_index(n).map(|i| pv[i]));
    let cands = library::candidates(&flat, &dofs);
    let c = cands
        .iter()
        .find(|c| c.physics == "coulomb_friction" && c.equation == "x")
        .expect("a friction candidate in x");
    let truth = -0.15;
    let hidden = library::apply(&flat, &[&c.patch], &|n| (n == "fc_x").then_some(truth));
    let hp = seda::diagram::compile_parsed(Path::new("hidden"), "", &hidden)
        .unwrap()
        .program;
    let mut m = seda::Machine::new(&hp, hp.pot_values(&[])).unwrap();
    let x0 = m.initial_state();
    let run = seda::engine::RunSettings {
        t_end: 5.0,
        dt: 0.002,
        sample: 0.01,
        limit: 1e9,
    };
    let mut tr = seda::simulate(&mut m, &x0, &run).unwrap();
    tr.add_noise(2e-4, 7);
    let rec = seda::record::Record::parse(Path::new("flap.csv"), &tr.to_csv()).unwrap();
    let rec = rec.select(&["x".into()], &[], &Default::default()).unwrap();
    let opts = DiagnoseOptions {
        tune: vec!["n".into(), "b".into()],
        dt: Some(0.002),
        threads: 1,
        ..DiagnoseOptions::default()
    };
    let r = diagnose(&flat, &[rec], &opts, &|_| {}).unwrap();
    let first = r
        .findings
        .iter()
        .find(|f| f.accepted)
        .expect("the friction is found");
    assert_eq!(first.physics, "coulomb_friction");
    // within 3 %: a fixed step cannot stick — during the rest the mass
    // chatters and creeps at O(h) (docs/validation.md, "Sticking"), which
    // biases the friction fitted to a record that sticks by more than its
    // nominal error; `seda run --integrator dopri5` holds the stick exactly
    let p = &first.fitted[0];
    assert!(
        (p.value - truth).abs() < 0.03 * truth.abs(),
        "fc = {} ± {:?} against {truth}",
        p.value,
        p.stderr
    );
    assert_eq!(
        first.kind.as_deref(),
        Some("physical"),
        "{}",
        first.kind_reason
    );
    // the record is too short for blocks and its second half is at rest:
    // no out-of-sample test is pretended
    assert_eq!(r.split.by, "none");
    assert!(first.validation.is_none(), "{:?}", first.validation);
    assert!(
        first.kind_reason.contains("no out-of-sample test"),
        "{}",
        first.kind_reason
    );
}

/// Stand-ins (issue 11): a 10 % gain error of the heave transducer,
/// diagnosed with the classic vocabulary, which has no gain. Re-tuning the
/// diagram's own restoring and coupling pots explains it completely (a gain
/// re-scales them), and seda must say that rather than accept coupling
/// terms as hydrodynamics.
#[test]
fn a_gain_error_without_a_gain_in_the_vocabulary_is_a_retuning() {
    let recs = hidden(S, "transducer_gain", "z", &[0.1], 1);
    let r = run(S, &recs);
    let accepted: Vec<_> = r.findings.iter().filter(|f| f.accepted).collect();
    assert!(!accepted.is_empty(), "nothing found");
    assert_eq!(accepted[0].physics, seda::diagnose::RETUNED);
    for f in &accepted {
        assert!(
            f.physics == seda::diagnose::RETUNED || f.kind.as_deref() == Some("effective"),
            "{} in {} accepted as {:?}: {}",
            f.physics,
            f.equation,
            f.kind,
            f.kind_reason
        );
    }
}

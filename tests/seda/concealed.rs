//! The concealed-effect records on disk (`tests/data/concealed/*/`, each
//! made by `seda run` from the `truth.yaml` beside it; the commands are in
//! `tests/data/concealed/README.md`), diagnosed as a user would: with the
//! extended vocabulary, from the files.
//!
//! - One case per entry of the grown vocabulary: found first, its values
//!   within 2.5 standard errors of the truth (3-s records, σ = 1e-4, as the
//!   in-code cases of `diagnose.rs`, where these records take the place of
//!   a second noise seed).
//! - Out-of-vocabulary cases (6-s records; the backlash 4 s, its fits being
//!   the slowest), physics no entry represents:
//!   the right answer is "unexplained structure remains", with the right
//!   record, channel and time span (`where`) and the right signature
//!   (`what`).

use crate::common::root;
use seda::diagnose::library::Vocabulary;
use seda::diagnose::residual::ChannelAnalysis;
use seda::diagnose::{DiagnoseOptions, DiagnoseReport, diagnose};
use seda::record::{Record, Trimmed};

const S: &str = "diagrams/hallberg_simplified.yaml";

/// The two records of a case folder.
fn records(case: &str) -> Vec<Trimmed> {
    ["test1.csv", "test2.csv"]
        .iter()
        .map(|f| {
            let path = root().join("tests/data/concealed").join(case).join(f);
            Record::load(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                .select(&["z".into(), "theta".into()], &[], &Default::default())
                .unwrap()
        })
        .collect()
}

/// `seda diagnose` of the simplified diagram against a case's records
/// (extended vocabulary, dt 5 ms, one thread: the tests run in parallel).
fn diagnosed(case: &str) -> DiagnoseReport {
    let flat = seda::diagram::load_flat(&root().join(S)).unwrap();
    let opts = DiagnoseOptions {
        dt: Some(0.005),
        threads: 1,
        vocabulary: Vocabulary::Extended,
        ..DiagnoseOptions::default()
    };
    diagnose(&flat, &records(case), &opts, &|_| {}).unwrap()
}

/// The first accepted finding is `physics` in the z equation, its values
/// within `sigmas` standard errors of `truth`.
fn found(case: &str, physics: &str, truth: &[f64], sigmas: f64) {
    let r = diagnosed(case);
    let worst = r
        .baseline
        .rms
        .iter()
        .map(|c| c.rms / c.noise)
        .fold(0.0, f64::max);
    assert!(
        (1.5..6.0).contains(&worst),
        "{case}: baseline residual {worst:.2} σ"
    );
    let first = r
        .findings
        .iter()
        .find(|f| f.accepted)
        .unwrap_or_else(|| panic!("{case}: nothing found"));
    assert_eq!(
        (first.physics.as_str(), first.equation.as_str()),
        (physics, "z"),
        "{case}"
    );
    for (p, t) in first.fitted.iter().zip(truth) {
        assert!(
            p.stderr.is_some_and(|e| (p.value - t).abs() < sigmas * e),
            "{case}: {} = {} ± {:?} against {t}",
            p.name,
            p.value,
            p.stderr
        );
    }
    assert!(first.delta_bic < -10.0 && first.validation.as_ref().is_some_and(|v| v.passed));
}

#[test]
fn zero_drift_on_disk() {
    found("zero_drift", "zero_drift", &[1.5e-4], 2.5);
}
#[test]
fn sensor_lag_on_disk() {
    found("sensor_lag", "sensor_lag", &[0.05], 2.5);
}
#[test]
fn time_shift_on_disk() {
    found("time_shift", "time_shift", &[0.03], 2.5);
}
#[test]
fn asymmetric_damping_on_disk() {
    found("asymmetric_damping", "asymmetric_damping", &[-50.0], 2.5);
}
#[test]
fn radiation_memory_on_disk() {
    found("radiation_memory", "radiation_memory", &[-100.0, 2.0], 2.5);
}
#[test]
fn nonlinear_restoring_quintic_on_disk() {
    found(
        "nonlinear_restoring_quintic",
        "nonlinear_restoring_quintic",
        &[-1e9],
        2.5,
    );
}
#[test]
fn static_friction_on_disk() {
    found("static_friction", "static_friction", &[-0.5, 0.02], 2.5);
}

#[test]
fn transducer_gain_on_disk() {
    // only the ratio of the two channels' gains is observable (the
    // initial conditions are fitted): a 10 % gain on z is a gain
    // 1/1.1 − 1 on θ, and either channel's candidate may come first
    let truth = 0.1;
    let r = diagnosed("transducer_gain");
    let first = r
        .findings
        .iter()
        .find(|f| f.accepted)
        .expect("nothing found");
    assert_eq!(first.physics, "transducer_gain");
    let (g, e) = (first.fitted[0].value, first.fitted[0].stderr.unwrap());
    let (gz, ez) = if first.equation == "z" {
        (g, e)
    } else {
        (1.0 / (1.0 + g) - 1.0, e / (1.0 + g).powi(2))
    };
    assert!(
        (gz - truth).abs() < 2.5 * ez,
        "{gz} ± {ez} against {truth} (found in {})",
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
        "equivalent gains {} and {}",
        other.delta_bic,
        first.delta_bic
    );
}

// Out of vocabulary. The right answer: `unexplained.present`,
// `nothing_missing` false, the signature in the right record, channel and
// time span; and no accepted finding presented as physics: each carries
// `kind` "physical" or "effective" from the per-record consistency and
// leave-one-record-out tests (issue 11 item 2), and a stand-in must be
// "effective".

/// Every accepted finding is marked `kind: "effective"` (a stand-in), or
/// is the re-tuning of the diagram's own pots.
fn no_physics_claimed(r: &DiagnoseReport, case: &str) {
    for f in r.findings.iter().filter(|f| f.accepted) {
        assert!(
            f.kind.as_deref() == Some("effective") || f.physics == seda::diagnose::RETUNED,
            "{case}: {} in {} is no physics of these records, but is called {:?}: {}",
            f.physics,
            f.equation,
            f.kind,
            f.kind_reason
        );
    }
}

/// The analysis of `record`'s channel `channel` in the final residual.
fn channel<'a>(r: &'a DiagnoseReport, record: &str, channel: &str) -> &'a ChannelAnalysis {
    r.unexplained
        .as_ref()
        .expect("the final residual was analysed")
        .channels
        .iter()
        .find(|c| c.record == record && c.channel == channel)
        .unwrap_or_else(|| panic!("no analysis of {record} {channel}"))
}

/// The time spans `where` names for `record`'s channel `channel`.
fn spans(r: &DiagnoseReport, record: &str, channel: &str) -> Vec<(f64, f64)> {
    r.unexplained
        .as_ref()
        .unwrap()
        .where_
        .iter()
        .filter(|s| s.record == record && s.channel == channel)
        .map(|s| (s.from, s.to))
        .collect()
}

fn something_remains(r: &DiagnoseReport, case: &str) {
    let u = r.unexplained.as_ref().expect("analysed");
    assert!(u.present, "{case}: {:?}", u.what);
    assert!(!r.nothing_missing, "{case}");
    assert!(!u.what.is_empty() && !u.suggestion.is_empty(), "{case}");
    no_physics_claimed(r, case);
}

#[test]
fn a_seiche_of_the_tank_is_reported_as_a_line_at_its_frequency() {
    // 0.42 kp at 2.6 rad/s in heave, through both 6-s records
    let r = diagnosed("seiche");
    something_remains(&r, "seiche");
    for record in ["test1.csv", "test2.csv"] {
        let c = channel(&r, record, "z");
        assert_eq!(c.kind, "narrow_band", "{record}: {}", c.what);
        let w = c.peak.as_ref().unwrap().omega;
        assert!((w - 2.6).abs() < 0.15, "{record}: {w} rad/s");
        assert!(
            c.what.contains("beyond what seda can name")
                && c.what.contains("period 2.")
                && c.what.contains("steady"),
            "{record}: {}",
            c.what
        );
        // it goes on through the record: one span over most of it
        let s = spans(&r, record, "z");
        assert!(
            s.iter().any(|&(a, b)| a < 1.5 && b > 5.0),
            "{record}: {s:?}"
        );
    }
}

#[test]
fn a_ringing_carriage_is_reported_as_a_line_that_dies_out_at_the_start() {
    // 0.4 mm at 25 rad/s in the heave record, dying out with T = 1.5 s
    let r = diagnosed("carriage_vibration");
    something_remains(&r, "carriage_vibration");
    assert!(
        r.findings.iter().all(|f| !f.accepted),
        "no entry stands in for a vibration: {:?}",
        r.findings
            .iter()
            .filter(|f| f.accepted)
            .map(|f| &f.physics)
            .collect::<Vec<_>>()
    );
    for record in ["test1.csv", "test2.csv"] {
        let c = channel(&r, record, "z");
        assert_eq!(c.kind, "narrow_band", "{record}: {}", c.what);
        let w = c.peak.as_ref().unwrap().omega;
        assert!((w - 25.0).abs() < 0.3, "{record}: {w} rad/s");
        assert!(c.what.contains("dies out"), "{record}: {}", c.what);
        // where: the first seconds only
        let s = spans(&r, record, "z");
        assert!(
            !s.is_empty() && s.iter().all(|&(a, b)| a < 0.5 && b < 3.0),
            "{record}: {s:?}"
        );
        // the pitch record holds no vibration
        assert_eq!(channel(&r, record, "theta").kind, "noise");
    }
}

#[test]
fn play_in_the_heave_transducer_is_reported_as_structure_no_term_explains() {
    // the recorded heave stands still over ±0.5 mm at every reversal; the
    // greedy selection stacks stand-ins (a time shift, friction, …), each
    // marked effective, and the heave residual of test 1 stays structured
    // (4-s records)
    let r = diagnosed("backlash");
    something_remains(&r, "backlash");
    let c = channel(&r, "test1.csv", "z");
    assert!(c.structured, "{}", c.what);
    // no term of the motion explains it: a harmonic of the heave mode (the
    // steps' overtones, once a stand-in took their fundamental) or
    // structure without a line
    assert!(
        (c.kind == "harmonic" && c.what.contains("odd harmonic")) || c.kind == "unnamed",
        "{}",
        c.what
    );
    assert!(
        c.what.contains("no single term explains") || c.what.contains("beyond what seda can name"),
        "{}",
        c.what
    );
    // where: the heave of test 1, from the release on
    let s = spans(&r, "test1.csv", "z");
    assert!(s.iter().any(|&(a, b)| a < 0.5 && b > 2.0), "{s:?}");
    // the stand-ins are effective, so the residual analysed is that of the
    // physical findings (here the diagram as given): its heave misfit leaks
    // into pitch through the shared pots, but the heave is where it is
    assert!(r.physical_fit.is_some());
    assert!(
        c.rms_ratio > channel(&r, "test1.csv", "theta").rms_ratio,
        "heave {} against pitch {}",
        c.rms_ratio,
        channel(&r, "test1.csv", "theta").rms_ratio
    );
}

#[test]
#[ignore = "not resolved: with robust errors the two records cannot tell the buffer's stand-ins from flare (b2_z 16196 ± 1600 in test 1, 48039 ± 16337 in test 2: 1.9 σ apart); run with --ignored"]
fn an_end_stop_touched_in_one_record_is_no_physics() {
    // a one-sided spring below z = −10 mm, touched in test 1 only: the
    // restoring series stands in for it down to the noise, so nothing is
    // left in the residual; what must tell is that the stand-ins differ
    // between the records (in test 2 the buffer never acts)
    let r = diagnosed("end_stop");
    assert!(!r.nothing_missing);
    assert!(r.findings.iter().any(|f| f.accepted));
    no_physics_claimed(&r, "end_stop");
}

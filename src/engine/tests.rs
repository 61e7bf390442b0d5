//! Hostile input at the engine's boundary: loops with no real solution,
//! non-finite recorder signals, run settings that would exhaust memory or
//! record a single row.

use super::*;
use std::path::Path;

fn compile(src: &str) -> Program {
    crate::diagram::compile(Path::new("test.yaml"), src)
        .unwrap_or_else(|d| panic!("{d}"))
        .program
}

fn run(p: &Program) -> Result<Trace, EngineError> {
    let mut m = Machine::new(p, p.pot_values(&[]))?;
    let x0 = m.initial_state();
    simulate(&mut m, &x0, &p.run)
}

fn settings(t_end: f64, dt: f64, sample: f64) -> RunSettings {
    RunSettings {
        t_end,
        dt,
        sample,
        limit: 1e9,
    }
}

#[test]
fn a_nonlinear_loop_with_no_real_solution_does_not_converge() {
    // y = sqrt(−1 − y): no real y satisfies it; NaN must not pass for a
    // converged Newton iteration (f64::max drops NaN).
    let p = compile(
        r#"
run: {t_end: 1.0, dt: 0.01, sample: 0.1}
pots: {x0: 1}
blocks:
  - {id: x, kind: integrator, input: -x, initial: x0}
  - {id: u, kind: summer, inputs: [-x, -y]}
  - {id: y, kind: function, fn: sqrt, input: u}
recorder: [{signal: y}, {signal: x}]
"#,
    );
    assert_eq!(p.loops.len(), 1);
    assert!(!p.loops[0].linear);
    match run(&p) {
        Err(EngineError::LoopNotConverged { time, blocks }) => {
            assert_eq!(time, 0.0);
            assert!(blocks.contains(&"y".to_string()), "{blocks:?}");
        }
        other => panic!("expected LoopNotConverged, got {other:?}"),
    }
}

#[test]
fn a_nan_on_the_recorder_fails_the_run_naming_channel_and_time() {
    // x stays negative and finite; sqrt(x) on the recorder is NaN.
    let p = compile(
        r#"
run: {t_end: 1.0, dt: 0.01, sample: 0.1}
pots: {x0: -1}
blocks:
  - {id: x, kind: integrator, input: -x, initial: x0}
  - {id: y, kind: function, fn: sqrt, input: x}
recorder: [{signal: x}, {signal: y, name: root}]
"#,
    );
    let e = run(&p).unwrap_err();
    match &e {
        EngineError::NonFiniteSignal {
            channel,
            time,
            value,
        } => {
            assert_eq!(channel, "root");
            assert_eq!(*time, 0.0);
            assert!(value.is_nan());
        }
        other => panic!("expected NonFiniteSignal, got {other:?}"),
    }
    assert!(e.to_string().contains("`root`"), "{e}");
    assert_eq!(
        crate::error::Classify::kind(&e),
        crate::error::ErrorKind::Failed
    );
}

#[test]
fn a_tiny_sample_interval_is_refused_before_allocating() {
    // `run --sample 1e-9` on an 10-s run: 1e10 samples (80 GB per channel).
    let e = settings(10.0, 0.001, 1e-9).validate().unwrap_err();
    let s = e.to_string();
    assert!(s.contains("1.000e10 samples"), "{s}");
    assert!(s.contains("GB") && s.contains("--sample"), "{s}");
    // `--t-end 1e7` at the default sample 0.01: 1e9 samples.
    let e = settings(1e7, 0.1, 0.01).validate().unwrap_err();
    assert!(e.to_string().contains("samples per channel"), "{e}");
    // and too many steps
    let e = settings(1e7, 1e-4, 1e6).validate().unwrap_err();
    assert!(e.to_string().contains("steps"), "{e}");
    assert_eq!(
        crate::error::Classify::kind(&e),
        crate::error::ErrorKind::Input
    );
    // the limits themselves are allowed
    settings(1.9e5, 0.01, 0.01).validate().unwrap();
}

#[test]
fn a_step_as_long_as_the_run_or_a_single_sample_is_refused() {
    // `run --dt 10` on an 8-s run (the CLI raises sample to dt)
    let e = settings(8.0, 10.0, 10.0).validate().unwrap_err();
    assert!(e.to_string().contains("dt = 10 s"), "{e}");
    let e = settings(8.0, 8.0, 0.1).validate().unwrap_err();
    assert!(e.to_string().contains("not smaller than t_end"), "{e}");
    let e = settings(8.0, 0.01, 9.0).validate().unwrap_err();
    assert!(e.to_string().contains("single row"), "{e}");
    settings(8.0, 0.01, 8.0).validate().unwrap();
}

#[test]
fn given_sample_times_are_checked() {
    let p = compile(
        r#"
run: {t_end: 1.0, dt: 0.01, sample: 0.1}
pots: {x0: 1}
blocks:
  - {id: x, kind: integrator, input: -x, initial: x0}
recorder: [{signal: x}]
"#,
    );
    let mut m = Machine::new(&p, p.pot_values(&[])).unwrap();
    let x0 = m.initial_state();
    for bad in [vec![0.0, f64::NAN], vec![0.5, 0.2], vec![-1.0, 0.0]] {
        assert!(matches!(
            simulate_at(&mut m, &x0, &p.run, &bad),
            Err(EngineError::Settings(_))
        ));
    }
    let tr = simulate_at(&mut m, &x0, &p.run, &[0.0, 0.5, 1.0]).unwrap();
    assert_eq!(tr.t.len(), 3);
}

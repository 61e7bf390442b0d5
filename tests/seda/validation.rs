//! Every class of bad input: a clear message at file:line:column, exit
//! code 2, no panic, no output file.

use crate::common::seda;
use std::path::PathBuf;

fn write(name: &str, text: &str) -> PathBuf {
    let p = crate::common::tmp(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `seda check FILE` must fail with exit code 2 and print `want` at
/// `FILE:line:col`.
fn rejects(name: &str, text: &str, line: usize, col: usize, want: &str) -> String {
    let p = write(name, text);
    let ps = p.to_str().unwrap();
    let (code, _out, err) = seda(&["check", ps]);
    assert_eq!(code, 2, "{name}: exit code {code}\n{err}");
    let at = format!("{ps}:{line}:{col}: error:");
    let found = err.lines().any(|l| l.starts_with(&at) && l.contains(want));
    assert!(found, "{name}: expected `{at} …{want}…` in\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

const OK_HEAD: &str = "run: {t_end: 1, dt: 0.01}\n";

#[test]
fn yaml_syntax_error() {
    rejects(
        "syntax.yaml",
        "run: {t_end: 1, dt: 0.01\nblocks: []\n",
        1,
        21,
        "YAML",
    );
    let e = rejects(
        "flow.yaml",
        "run: {t_end: 1, dt: 0.01}\nblocks:\n  - {id: x, kind: time\nrecorder: []\n",
        3,
        5,
        "unclosed bracket",
    );
    assert!(!e.contains("panicked"));
}

#[test]
fn unknown_block_kind_suggests_the_nearest() {
    let err = rejects(
        "kind.yaml",
        &format!(
            "{OK_HEAD}blocks:\n  - {{id: x, kind: integrater, input: x}}\nrecorder: [{{signal: x}}]\n"
        ),
        3,
        19,
        "unknown kind `integrater`",
    );
    assert!(err.contains("did you mean `integrator`?"));
}

#[test]
fn unknown_field_and_misplaced_field() {
    rejects(
        "field.yaml",
        &format!(
            "{OK_HEAD}blocks:\n  - {{id: x, kind: integrator, input: x, bias: 3}}\nrecorder: [{{signal: x}}]\n"
        ),
        3,
        41,
        "unknown field `bias`",
    );
    let err = rejects(
        "misplaced.yaml",
        &format!(
            "{OK_HEAD}blocks:\n  - {{id: x, kind: integrator, input: x, pot: k}}\nrecorder: [{{signal: x}}]\n"
        ),
        3,
        46,
        "field `pot` does not apply to a integrator",
    );
    assert!(err.contains("a integrator takes: id, kind, input, inputs, initial"));
}

#[test]
fn undefined_signal_suggests_the_nearest_name() {
    let err = rejects(
        "signal.yaml",
        &format!(
            "{OK_HEAD}blocks:\n  - {{id: thetad, kind: integrator, input: acc}}\n  - {{id: acc, kind: summer, inputs: [-theta_d]}}\nrecorder: [{{signal: thetad}}]\n"
        ),
        4,
        38,
        "names the signal `theta_d`, which no block defines",
    );
    assert!(err.contains("did you mean `thetad`?"), "{err}");
}

#[test]
fn duplicate_ids() {
    let err = rejects(
        "dup.yaml",
        &format!(
            "{OK_HEAD}blocks:\n  - {{id: x, kind: integrator, input: x}}\n  - {{id: x, kind: time}}\nrecorder: [{{signal: x}}]\n"
        ),
        4,
        10,
        "duplicate block id `x`",
    );
    assert!(err.contains(":3:10)"), "names the first definition: {err}");
}

#[test]
fn integrator_without_input() {
    rejects(
        "noinput.yaml",
        &format!(
            "{OK_HEAD}blocks:\n  - {{id: x, kind: integrator, initial: 1}}\nrecorder: [{{signal: x}}]\n"
        ),
        3,
        19,
        "has no input",
    );
}

#[test]
fn unknown_pot_in_a_coefficient_and_unused_pot_warning() {
    let err = rejects(
        "pot.yaml",
        &format!(
            "{OK_HEAD}pots: {{a_z: 57, spare: 1}}\nblocks:\n  - {{id: x, kind: integrator, input: p}}\n  - {{id: p, kind: pot, input: x, pot: 1/az}}\nrecorder: [{{signal: x}}]\n"
        ),
        5,
        39,
        "refers to `az`, which is not a pot",
    );
    assert!(err.contains("did you mean `a_z`?"));
    // an unused pot is a warning: the diagram still checks (exit 0)
    let p = write(
        "unused.yaml",
        &format!(
            "{OK_HEAD}pots: {{k: -1, spare: 1}}\nblocks:\n  - {{id: x, kind: integrator, input: p, initial: 1}}\n  - {{id: p, kind: pot, input: x, pot: k}}\nrecorder: [{{signal: x}}]\n"
        ),
    );
    let (code, out, err) = seda(&["check", p.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("ok"));
    assert!(
        err.contains(":2:15: warning: pot `spare` is not used"),
        "{err}"
    );
}

#[test]
fn expression_errors_point_into_the_string() {
    rejects(
        "expr.yaml",
        &format!(
            "{OK_HEAD}pots:\n  a: 2\n  b: \"1/(a\"\nblocks:\n  - {{id: x, kind: integrator, input: p}}\n  - {{id: p, kind: pot, input: x, pot: b}}\nrecorder: [{{signal: x}}]\n"
        ),
        4,
        11,
        "missing `)`",
    );
}

#[test]
fn non_finite_values() {
    rejects(
        "nan.yaml",
        &format!(
            "{OK_HEAD}pots: {{a: .nan}}\nblocks:\n  - {{id: x, kind: integrator, input: x}}\nrecorder: [{{signal: x}}]\n"
        ),
        2,
        11,
        "non-finite",
    );
    rejects(
        "inf.yaml",
        &format!(
            "{OK_HEAD}pots:\n  zero: 0\n  c: 1/zero\nblocks:\n  - {{id: x, kind: integrator, input: x, initial: c}}\nrecorder: [{{signal: x}}]\n"
        ),
        4,
        3,
        "pot `c` evaluates to inf",
    );
}

#[test]
fn run_settings_must_be_positive() {
    let body = "blocks:\n  - {id: x, kind: integrator, input: x}\nrecorder: [{signal: x}]\n";
    rejects(
        "dt.yaml",
        &format!("run: {{t_end: 1, dt: 0}}\n{body}"),
        1,
        21,
        "run.dt must be a finite number > 0",
    );
    rejects(
        "tend.yaml",
        &format!("run: {{t_end: -2, dt: 0.1}}\n{body}"),
        1,
        14,
        "run.t_end must be a finite number > 0",
    );
    // and on the command line
    let p = crate::common::root().join("diagrams/damped_oscillator.yaml");
    let (code, _, err) = seda(&["run", p.to_str().unwrap(), "--dt=0"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("dt must be a finite number > 0"), "{err}");
}

#[test]
fn recorder_channel_that_names_nothing() {
    rejects(
        "rec.yaml",
        &format!(
            "{OK_HEAD}blocks:\n  - {{id: x, kind: integrator, input: x}}\nrecorder: [{{signal: x}}, {{signal: y, name: yy}}]\n"
        ),
        4,
        34,
        "recorder channel `yy` names the signal `y`",
    );
}

#[test]
fn set_and_pot_files_name_real_pots() {
    let d = crate::common::root().join("diagrams/damped_oscillator.yaml");
    let d = d.to_str().unwrap();
    let (code, _, err) = seda(&["run", d, "--set", "nn=3"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("`nn` (in --set) is not a pot") && err.contains("did you mean `n`?"),
        "{err}"
    );
    let (code, _, err) = seda(&["run", d, "--set", "n=abc"]);
    assert_eq!(code, 2);
    assert!(err.contains("not a number"), "{err}");
    let f = write("pots.yaml", "pots:\n  n: -0.3\n  bb: 2\n");
    let (code, _, err) = seda(&["run", d, "--pots", f.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains(&format!("{}:3:3: error: `bb` is not a pot", f.display())),
        "{err}"
    );
}

#[test]
fn bad_overlay_record_is_located_and_nothing_is_written() {
    let d = crate::common::root().join("diagrams/damped_oscillator.yaml");
    let rec = write("rec.csv", "t,x\n0,0.1\n0.1,abc\n");
    let out = crate::common::tmp("no-output.svg");
    let (code, _, err) = seda(&[
        "run",
        d.to_str().unwrap(),
        "--overlay",
        rec.to_str().unwrap(),
        "--plot",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!(
            "{}:3:5: error: `abc` in column `x` is not a number",
            rec.display()
        )),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn algebraic_loop_without_solution_names_its_blocks() {
    let p = write(
        "noloop.yaml",
        &format!(
            "{OK_HEAD}blocks:\n  - {{id: x, kind: integrator, input: y, initial: 1}}\n  - {{id: s, kind: function, fn: exp, input: y}}\n  - {{id: y, kind: summer, inputs: [x, s]}}\nrecorder: [{{signal: x}}]\n"
        ),
    );
    let (code, _, err) = seda(&["run", p.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("algebraic loop through blocks [s, y] did not converge at t = 0 s"),
        "{err}"
    );
    let p = write(
        "singular.yaml",
        &format!(
            "{OK_HEAD}blocks:\n  - {{id: x, kind: integrator, input: y, initial: 1}}\n  - {{id: y, kind: summer, inputs: [x, y]}}\nrecorder: [{{signal: x}}]\n"
        ),
    );
    let (code, _, err) = seda(&["check", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("loop through blocks [y] has no unique solution"),
        "{err}"
    );
}

//! Exit codes and data safety through the command line: flags that are not
//! numbers or name a pot twice exit 2; no output may overwrite an input,
//! create folders through `..`, or be left half-written or alone when a
//! later output of the same command fails.

use crate::common::{root, seda};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seda-safety-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A copy of a shipped file in `dir`, so that a failing test cannot damage
/// the repository.
fn copy(dir: &Path, rel: &str) -> PathBuf {
    let to = dir.join(Path::new(rel).file_name().unwrap());
    std::fs::copy(root().join(rel), &to).unwrap();
    to
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn assert_exit_2(args: &[&str], says: &str) {
    let (code, out, err) = seda(args);
    assert_eq!(code, 2, "{args:?}\nstdout: {out}\nstderr: {err}");
    assert!(
        err.contains(says),
        "{args:?}: stderr does not say `{says}`:\n{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect()
}

#[test]
fn bad_numeric_flags_exit_2_with_a_message() {
    let rec = "tests/data/concealed/test1.csv";
    let d = "diagrams/hallberg_simplified.yaml";
    assert_exit_2(&["fit", d, "--record", rec, "--dt", "0"], "--dt 0");
    assert_exit_2(&["fit", d, "--record", rec, "--dt", "nan"], "--dt NaN");
    assert_exit_2(&["fit", d, "--record", rec, "--from", "nan"], "--from nan");
    assert_exit_2(
        &["fit", d, "--record", rec, "--tune", "a_z,a_z"],
        "names `a_z` twice",
    );
    assert_exit_2(
        &["fit", d, "--record", rec, "--bound", "a_z=nan:100"],
        "NaN",
    );
    assert_exit_2(
        &["fit", d, "--record", rec, "--bound", "a_z=100:1"],
        "LO must not exceed HI",
    );
    assert_exit_2(
        &["diagnose", d, "--record", rec, "--threads", "100000"],
        "--threads 100000",
    );
    assert_exit_2(&["diagnose", d, "--record", rec, "--dt", "0"], "--dt 0");
    assert_exit_2(
        &["decay", rec, "--channel", "z", "--from", "inf"],
        "--from inf",
    );
}

#[test]
fn no_command_overwrites_its_input() {
    let dir = scratch("inputs");
    let diagram = copy(&dir, "diagrams/hallberg_simplified.yaml");
    let pots = copy(&dir, "diagrams/pots/test2.yaml");
    let complete = copy(&dir, "diagrams/hallberg_complete.yaml");
    let record = copy(&dir, "tests/data/concealed/test1.csv");
    let hull = copy(&dir, "diagrams/hulls/canada.yaml");
    // extends hallberg_complete.yaml, next to it
    let waves = copy(&dir, "diagrams/hallberg_waves.yaml");
    let before: Vec<(PathBuf, Vec<u8>)> = [&diagram, &pots, &complete, &record, &hull]
        .iter()
        .map(|p| (p.to_path_buf(), std::fs::read(p).unwrap()))
        .collect();
    // the same file by another name
    let other = dir.join(".").join(diagram.file_name().unwrap());
    let cases: Vec<Vec<&str>> = vec![
        vec!["run", s(&diagram), "--out", s(&diagram)],
        vec!["run", s(&waves), "--out", s(&complete)],
        vec!["run", s(&diagram), "--plot", s(&other)],
        vec!["run", s(&complete), "--pots", s(&pots), "--out", s(&pots)],
        vec![
            "run",
            s(&diagram),
            "--overlay",
            s(&record),
            "--plot",
            s(&record),
        ],
        vec![
            "fit",
            s(&diagram),
            "--record",
            s(&record),
            "--out",
            s(&record),
        ],
        vec![
            "fit",
            s(&diagram),
            "--record",
            s(&record),
            "--plot",
            s(&diagram),
        ],
        vec![
            "diagnose",
            s(&diagram),
            "--record",
            s(&record),
            "--out",
            s(&diagram),
        ],
        vec![
            "diagnose",
            s(&diagram),
            "--record",
            s(&record),
            "--plot",
            s(&record),
        ],
        vec!["decay", s(&record), "--channel", "z", "--plot", s(&record)],
        vec!["scale", s(&diagram), "--sheet", s(&diagram)],
        vec!["scale", s(&diagram), "--out", s(&other)],
        vec!["draw", s(&diagram), "--out", s(&diagram)],
        vec!["strip", s(&hull), "--omega", "5", "--plot", s(&hull)],
        vec![
            "strip",
            s(&hull),
            "--omega",
            "5",
            "--for",
            s(&complete),
            "--emit-pots",
            s(&complete),
        ],
    ];
    for c in &cases {
        assert_exit_2(c, "would overwrite its input");
    }
    for (p, bytes) in &before {
        assert_eq!(&std::fs::read(p).unwrap(), bytes, "{} changed", p.display());
    }
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[test]
fn two_outputs_of_one_command_may_not_be_one_file() {
    let dir = scratch("twice");
    let out = dir.join("a.svg");
    assert_exit_2(
        &[
            "run",
            "diagrams/damped_oscillator.yaml",
            "--out",
            s(&out),
            "--plot",
            s(&out),
        ],
        "named as two outputs",
    );
    assert!(!out.exists());
}

#[test]
fn outputs_do_not_create_folders_through_dot_dot() {
    let dir = scratch("dotdot");
    let out = dir.join("x").join("..").join("y.csv");
    assert_exit_2(
        &["run", "diagrams/damped_oscillator.yaml", "--out", s(&out)],
        "through `..`",
    );
    assert!(!dir.join("x").exists());
    assert!(!dir.join("y.csv").exists());
    // a new folder without `..` is made
    let ok = dir.join("new").join("y.csv");
    let (code, _, err) = seda(&["run", "diagrams/damped_oscillator.yaml", "--out", s(&ok)]);
    assert_eq!(code, 0, "{err}");
    assert!(ok.exists());
}

#[test]
fn a_failing_later_output_leaves_no_earlier_one_and_no_temporary_file() {
    let dir = scratch("later");
    let csv = dir.join("trace.csv");
    // a file where the picture's folder would be: the picture cannot be written
    let blocker = dir.join("file");
    std::fs::write(&blocker, "x").unwrap();
    let svg = blocker.join("trace.svg");
    let (code, _, err) = seda(&[
        "run",
        "diagrams/damped_oscillator.yaml",
        "--out",
        s(&csv),
        "--plot",
        s(&svg),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot write"), "{err}");
    assert!(!csv.exists(), "the earlier output was written");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    // a folder where the picture would go: refused before anything is renamed
    let folder = dir.join("pic.svg");
    std::fs::create_dir(&folder).unwrap();
    let (code, _, err) = seda(&[
        "run",
        "diagrams/damped_oscillator.yaml",
        "--out",
        s(&csv),
        "--plot",
        s(&folder),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(!csv.exists(), "the earlier output was written");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[test]
fn a_failed_run_writes_nothing() {
    let dir = scratch("failed");
    let csv = dir.join("trace.csv");
    let svg = dir.join("trace.svg");
    // negative damping and a long run: the solution diverges (exit 1)
    let (code, _, err) = seda(&[
        "run",
        "diagrams/damped_oscillator.yaml",
        "--set",
        "n=50",
        "--t-end",
        "100",
        "--out",
        s(&csv),
        "--plot",
        s(&svg),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("diverged"), "{err}");
    assert!(!csv.exists() && !svg.exists());
    assert!(leftovers(&dir).is_empty());
}

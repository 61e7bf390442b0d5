//! Helpers shared by every module of the test binary: paths, the seda
//! binary, temporary files, reference tables from `tests/data/`, and an SVG
//! reader lives in `svg.rs`.
#![allow(dead_code)]

use seda::engine::{Machine, Program, RunSettings, Trace, simulate};
use std::path::{Path, PathBuf};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn diagram(name: &str) -> Program {
    let path = root().join("diagrams").join(name);
    match seda::diagram::load(&path) {
        Ok(c) => c.program,
        Err(e) => panic!("{}: {e}", path.display()),
    }
}

pub fn compile_str(src: &str) -> Result<Program, seda::source::Diagnostics> {
    seda::diagram::compile(Path::new("test.yaml"), src).map(|c| c.program)
}

/// Pot values with some overridden by name.
pub fn pots(p: &Program, set: &[(&str, f64)]) -> Vec<f64> {
    let ov: Vec<(usize, f64)> = set
        .iter()
        .map(|(n, v)| (p.pot_index(n).unwrap_or_else(|| panic!("no pot {n}")), *v))
        .collect();
    p.pot_values(&ov)
}

pub fn run(p: &Program, set: &[(&str, f64)], settings: Option<RunSettings>) -> Trace {
    let mut m = Machine::new(p, pots(p, set)).expect("bind");
    let x0 = m.initial_state();
    simulate(&mut m, &x0, &settings.unwrap_or(p.run)).expect("run")
}

/// Amplitude of the steady oscillation: half the peak-to-peak over the
/// samples with t ≥ t_from.
pub fn steady_amplitude(tr: &Trace, channel: &str, t_from: f64) -> f64 {
    let v = tr.channel(channel).unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (t, x) in tr.t.iter().zip(v) {
        if *t >= t_from {
            lo = lo.min(*x);
            hi = hi.max(*x);
        }
    }
    0.5 * (hi - lo)
}

/// Run the seda binary; returns (exit code, stdout, stderr).
pub fn seda(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_seda"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run seda");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A fresh path for an output file: every call gets its own directory
/// (`$TMPDIR/seda-tests-PID/N/`), so tests running in parallel in this one
/// binary never share a file.
pub fn tmp(name: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir()
        .join(format!("seda-tests-{}", std::process::id()))
        .join(n.to_string());
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Run the seda binary, require exit 0, and parse its stdout as JSON.
pub fn seda_json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = seda(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

/// A reference table from `tests/data/NAME`: comma-separated numbers, one
/// row a line; lines starting with `#` (the source) and the header line
/// (the first line that does not parse as numbers) are skipped. Empty
/// cells are dropped, so rows may have different lengths.
pub fn table(name: &str) -> Vec<Vec<f64>> {
    let path = root().join("tests/data").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut rows = Vec::new();
    let mut header = false;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if !header {
            header = true;
            if line.split(',').any(|c| c.trim().parse::<f64>().is_err()) {
                continue;
            }
        }
        let row: Vec<f64> = line
            .split(',')
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .map(|c| {
                c.parse()
                    .unwrap_or_else(|e| panic!("{}:{}: {c}: {e}", path.display(), i + 1))
            })
            .collect();
        rows.push(row);
    }
    assert!(!rows.is_empty(), "{}: no rows", path.display());
    rows
}

//! Hostile input, tested by machine (issue 10, item 4): property-based
//! mutations of the shipped diagrams, hull files, pot files and records, and
//! hostile values of the numeric flags, run through the `seda` binary.
//!
//! Every run must keep the invariants of [`check`]: it ends within
//! [`DEADLINE`]; no panic (no "panicked", no exit 101, no signal); exit 0, 1
//! or 2; a file at fault is named with its `file:line:column` (exit 2); a
//! failed run leaves its fresh output directory empty (no partial output,
//! no temporary files); no input is changed; a run that succeeds writes no
//! NaN or inf to stdout or to any output.
//!
//! The seed is fixed and the case counts bounded, so that the file runs the
//! same cases every time, in well under 30 s in release. Every numeric
//! flag of every command is also tried with each hostile value once
//! (`every_numeric_flag_*`).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// No run may take longer.
const DEADLINE: Duration = Duration::from_secs(20);

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5eda_0010),
        failure_persistence: None,
        max_shrink_iters: 64,
        ..Config::default()
    }
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh, empty directory under the system temp dir.
fn fresh_dir(tag: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "seda-hostile-{}-{tag}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// A copy of the shipped inputs (diagrams/ and tests/data/), so that
/// mutated files keep their relative references (`extends:`) and the
/// repository is never written.
fn inputs() -> PathBuf {
    let d = fresh_dir("inputs");
    copy_tree(&repo().join("diagrams"), &d.join("diagrams"));
    copy_tree(&repo().join("tests/data"), &d.join("data"));
    d
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read_dir") {
        let e = e.expect("entry");
        let p = e.path();
        if p.is_dir() {
            copy_tree(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).expect("copy");
        }
    }
}

fn hash_file(p: &Path) -> u64 {
    let mut h = DefaultHasher::new();
    std::fs::read(p).unwrap_or_default().hash(&mut h);
    h.finish()
}

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    elapsed: Duration,
}

/// Run seda with `args` in `cwd`, killed at the deadline.
fn seda(args: &[String], cwd: &Path) -> Outcome {
    let logs = fresh_dir("logs");
    let out = std::fs::File::create(logs.join("stdout")).expect("stdout");
    let err = std::fs::File::create(logs.join("stderr")).expect("stderr");
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_seda"))
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .expect("spawn seda");
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break Some(s);
        }
        if start.elapsed() > DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let elapsed = start.elapsed();
    let read = |n: &str| {
        String::from_utf8_lossy(&std::fs::read(logs.join(n)).unwrap_or_default()).into_owned()
    };
    let o = Outcome {
        code: status.and_then(|s| s.code()),
        stdout: read("stdout"),
        stderr: read("stderr"),
        elapsed,
    };
    assert!(
        status.is_some(),
        "seda {args:?} did not end within {DEADLINE:?}"
    );
    let _ = std::fs::remove_dir_all(&logs);
    o
}

/// Whether `text` holds a NaN or an infinity as a word.
fn has_non_finite(text: &str) -> bool {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '.'))
        .any(|w| {
            let w = w.trim_matches('.');
            w.eq_ignore_ascii_case("nan") || w.eq_ignore_ascii_case("inf") || w == "Infinity"
        })
}

/// What a case is about.
struct Case<'a> {
    args: Vec<String>,
    cwd: &'a Path,
    /// Files read by the run (hashed before and after).
    inputs: Vec<PathBuf>,
    /// The fresh directory the run's outputs go to.
    out_dir: PathBuf,
    /// The mutated file, whose name an exit-2 error must carry with a
    /// line:column, if the mutation is to a file.
    at_fault: Option<String>,
}

/// Whether a line of `stderr` holds `name:line:column`.
fn positioned_in(stderr: &str, name: &str) -> bool {
    stderr.lines().any(|l| {
        l.match_indices(name).any(|(i, _)| {
            let rest = &l[i + name.len()..];
            let mut parts = rest.splitn(3, ':');
            parts.next() == Some("")
                && parts
                    .next()
                    .is_some_and(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()))
                && parts
                    .next()
                    .is_some_and(|n| n.chars().next().is_some_and(|c| c.is_ascii_digit()))
        })
    })
}

fn check(c: &Case) -> Result<Outcome, TestCaseError> {
    let before: Vec<u64> = c.inputs.iter().map(|p| hash_file(p)).collect();
    let o = seda(&c.args, c.cwd);
    let what = || format!("seda {}\n--- stderr:\n{}", c.args.join(" "), o.stderr);
    prop_assert!(!o.stderr.contains("panicked"), "panic: {}", what());
    prop_assert!(o.code.is_some(), "killed by a signal: {}", what());
    let code = o.code.unwrap_or(-1);
    prop_assert!(matches!(code, 0..=2), "exit {code}: {}", what());
    prop_assert!(o.elapsed < DEADLINE, "slow: {}", what());
    let after: Vec<u64> = c.inputs.iter().map(|p| hash_file(p)).collect();
    prop_assert_eq!(&before, &after, "an input changed: {}", what());
    let outputs: Vec<PathBuf> = std::fs::read_dir(&c.out_dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    if code == 0 {
        prop_assert!(
            !has_non_finite(&o.stdout),
            "exit 0 with NaN/inf on stdout: {}\n{}",
            what(),
            o.stdout
        );
        for p in &outputs {
            let text = String::from_utf8_lossy(&std::fs::read(p).unwrap_or_default()).into_owned();
            prop_assert!(
                !has_non_finite(&text),
                "exit 0 with NaN/inf in {}: {}",
                p.display(),
                what()
            );
        }
    } else {
        prop_assert!(
            outputs.is_empty(),
            "exit {code} left outputs {outputs:?}: {}",
            what()
        );
        prop_assert!(
            o.stderr.contains("error"),
            "exit {code} without an error message: {}",
            what()
        );
    }
    if code == 2
        && let Some(name) = &c.at_fault
    {
        // A singular algebraic loop is a property of pot values (in any of
        // the files) and wiring together: it is positioned at its blocks,
        // which may be in the base diagram the mutated file extends.
        let positioned = positioned_in(&o.stderr, name)
            || (o.stderr.contains("algebraic loop")
                && DIAGRAMS
                    .iter()
                    .any(|d| positioned_in(&o.stderr, &file_name(d))));
        prop_assert!(positioned, "exit 2 without {name}:line:column: {}", what());
    }
    Ok(o)
}

// ---------------------------------------------------------------------------
// Mutations of a text file
// ---------------------------------------------------------------------------

/// Values that stand in for a number.
const HOSTILE_NUMBERS: &[&str] = &[
    ".nan", "nan", "NaN", ".inf", "-.inf", "inf", "1e308", "-1e308", "1e-308", "0", "-0", "-1",
    "1e9", "-1e9", "abc", "\"\"", "[]", "{}", "~", "true", "1e999",
];

#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    /// Replace the k-th number in the text.
    Number(usize, &'static str),
    /// Rename the k-th identifier-like word (an undefined reference).
    Rename(usize),
    Truncate(usize),
    Empty,
    Binary(Vec<u8>),
    /// CSV: the k-th data cell made NaN / empty / text.
    Cell(usize, &'static str),
    /// CSV: a data row repeated (repeated time) or swapped with the next
    /// (decreasing time).
    RepeatRow(usize),
    SwapRows(usize),
    /// Diagram: the first input of the k-th block becomes the j-th block
    /// (itself, or another one: algebraic loops, linear or not, singular
    /// or not, and loops through integrators).
    Rewire(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => any::<usize>().prop_map(Mutation::DeleteLine),
        2 => any::<usize>().prop_map(Mutation::DuplicateLine),
        6 => (any::<usize>(), proptest::sample::select(HOSTILE_NUMBERS)).prop_map(|(k, v)| Mutation::Number(k, v)),
        2 => any::<usize>().prop_map(Mutation::Rename),
        1 => any::<usize>().prop_map(Mutation::Truncate),
        1 => Just(Mutation::Empty),
        1 => proptest::collection::vec(any::<u8>(), 1..64).prop_map(Mutation::Binary),
        3 => (any::<usize>(), any::<usize>()).prop_map(|(k, j)| Mutation::Rewire(k, j)),
    ]
}

fn csv_mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        2 => any::<usize>().prop_map(Mutation::DeleteLine),
        2 => any::<usize>().prop_map(Mutation::DuplicateLine),
        4 => (any::<usize>(), proptest::sample::select(&["NaN", "nan", "inf", "-inf", "", "x", "1e308"][..]))
            .prop_map(|(k, v)| Mutation::Cell(k, v)),
        2 => any::<usize>().prop_map(Mutation::RepeatRow),
        2 => any::<usize>().prop_map(Mutation::SwapRows),
        1 => any::<usize>().prop_map(Mutation::Truncate),
        1 => Just(Mutation::Empty),
        1 => proptest::collection::vec(any::<u8>(), 1..64).prop_map(Mutation::Binary),
    ]
}

/// Byte ranges of the numbers in `s` (digits with . e E + -, not inside a
/// word).
fn number_spans(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0
                || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.'));
        if starts {
            let j0 = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut j = i;
            while j < b.len()
                && (b[j].is_ascii_digit() || matches!(b[j], b'.' | b'e' | b'E' | b'+' | b'-'))
            {
                j += 1;
            }
            out.push((j0, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn word_spans(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_alphabetic()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'))
        {
            let mut j = i;
            while j < b.len() && (b[j].is_ascii_alphanumeric() || b[j] == b'_') {
                j += 1;
            }
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn apply(text: &str, m: &Mutation) -> Vec<u8> {
    let lines: Vec<&str> = text.lines().collect();
    let n = lines.len().max(1);
    let join = |l: Vec<&str>| {
        let mut s = l.join("\n");
        s.push('\n');
        s.into_bytes()
    };
    // data rows of a CSV: after the comment lines and the header
    let first_data = lines
        .iter()
        .position(|l| !l.starts_with('#'))
        .map(|h| h + 1)
        .unwrap_or(0)
        .min(lines.len());
    let rows = lines.len().saturating_sub(first_data).max(1);
    match m {
        Mutation::DeleteLine(k) => {
            let mut l = lines.clone();
            if !l.is_empty() {
                l.remove(k % n);
            }
            join(l)
        }
        Mutation::DuplicateLine(k) => {
            let mut l = lines.clone();
            if !l.is_empty() {
                let i = k % n;
                l.insert(i, lines[i]);
            }
            join(l)
        }
        Mutation::Number(k, v) => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.as_bytes().to_vec();
            }
            let (a, b) = spans[k % spans.len()];
            format!("{}{}{}", &text[..a], v, &text[b..]).into_bytes()
        }
        Mutation::Rename(k) => {
            let spans = word_spans(text);
            if spans.is_empty() {
                return text.as_bytes().to_vec();
            }
            let (a, b) = spans[k % spans.len()];
            format!("{}{}_undefined{}", &text[..a], &text[a..b], &text[b..]).into_bytes()
        }
        Mutation::Truncate(k) => {
            let mut cut = k % text.len().max(1);
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text.as_bytes()[..cut].to_vec()
        }
        Mutation::Empty => Vec::new(),
        Mutation::Binary(b) => {
            let mut v = b.clone();
            v.extend_from_slice(&[0xff, 0xfe, 0x00]);
            v
        }
        Mutation::Cell(k, v) => {
            let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            if lines.len() > first_data {
                let r = first_data + k % rows;
                let mut cells: Vec<String> = l[r].split(',').map(String::from).collect();
                let c = (k / rows) % cells.len().max(1);
                if let Some(x) = cells.get_mut(c) {
                    *x = v.to_string();
                }
                l[r] = cells.join(",");
            }
            join(l.iter().map(String::as_str).collect())
        }
        Mutation::RepeatRow(k) => {
            let mut l = lines.clone();
            if lines.len() > first_data {
                let r = first_data + k % rows;
                l.insert(r, lines[r]);
            }
            join(l)
        }
        Mutation::Rewire(k, j) => {
            // block lines: `- {id: X, …, input: Y…` or `inputs: [Y, …`
            let blocks: Vec<(usize, &str)> = lines
                .iter()
                .enumerate()
                .filter_map(|(i, l)| {
                    let rest = l.trim_start().strip_prefix("- {id:")?;
                    let id = rest.trim_start().split([',', '}', ' ']).next()?;
                    Some((i, id))
                })
                .collect();
            let wired: Vec<usize> = blocks
                .iter()
                .filter(|(i, _)| lines[*i].contains("input"))
                .map(|(i, _)| *i)
                .collect();
            if wired.is_empty() {
                return text.as_bytes().to_vec();
            }
            let line = wired[k % wired.len()];
            let to = blocks[j % blocks.len()].1;
            let l = lines[line];
            let rewired = ["inputs: [", "input: "].iter().find_map(|key| {
                let at = l.find(key)? + key.len();
                let end = l[at..].find([',', '}', ']']).map_or(l.len(), |e| at + e);
                Some(format!("{}{to}{}", &l[..at], &l[end..]))
            });
            let mut out: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            if let Some(r) = rewired {
                out[line] = r;
            }
            join(out.iter().map(String::as_str).collect())
        }
        Mutation::SwapRows(k) => {
            let mut l = lines.clone();
            if lines.len() > first_data + 1 {
                let r = first_data + k % (rows - 1).max(1);
                l.swap(r, (r + 1).min(lines.len() - 1));
            }
            join(l)
        }
    }
}

/// Mutate `rel` (under the inputs copy) and return the restore closure's
/// original content.
fn mutate(root: &Path, rel: &str, m: &Mutation) -> Vec<u8> {
    let p = root.join(rel);
    let original = std::fs::read(&p).expect("read input");
    let text = String::from_utf8_lossy(&original).into_owned();
    std::fs::write(&p, apply(&text, m)).expect("write mutated input");
    original
}

fn args(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

fn file_name(rel: &str) -> String {
    Path::new(rel)
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

const DIAGRAMS: &[&str] = &[
    "diagrams/damped_oscillator.yaml",
    "diagrams/hallberg_simplified.yaml",
    "diagrams/hallberg_complete.yaml",
    "diagrams/hallberg_waves.yaml",
    "diagrams/roll_decay.yaml",
];
const HULLS: &[&str] = &[
    "diagrams/hulls/wigley1.yaml",
    "diagrams/hulls/davidson_a.yaml",
];
const POTS: &[&str] = &[
    "diagrams/pots/test2.yaml",
    "diagrams/table2/b.yaml",
    "diagrams/table2/d.yaml",
    "diagrams/kvlcc2/linear.yaml",
];

/// Whether the file's mutation leaves it what it was (then it is not at
/// fault whatever the run says).
fn unchanged(root: &Path, rel: &str, original: &[u8]) -> bool {
    std::fs::read(root.join(rel)).unwrap_or_default() == original
}

// ---------------------------------------------------------------------------
// Hull files: `seda strip` (library: hullfile, strip theory, pot writer)
// ---------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(48))]

    #[test]
    fn mutated_hull_files(h in proptest::sample::select(HULLS), m in mutation(), nonlinear in any::<bool>()) {
        let root = inputs();
        let original = mutate(&root, h, &m);
        let out = fresh_dir("out");
        let pots = out.join("pots.yaml");
        let mut a = args(&["strip", h, "--omega", "5", "--json"]);
        if nonlinear {
            a.extend(args(&["--nonlinear"]));
        }
        let at_fault = (!unchanged(&root, h, &original)).then(|| file_name(h));
        let mut case = Case { args: a, cwd: &root, inputs: vec![root.join(h)], out_dir: out.clone(), at_fault };
        check(&case)?;
        // and with a pot file written for a diagram
        case.args = args(&["strip", h, "--omega", "5", "--emit-pots"]);
        case.args.push(pots.display().to_string());
        case.args.extend(args(&["--for", "diagrams/hallberg_simplified.yaml", "--wave-amplitude", "0.05"]));
        case.inputs.push(root.join("diagrams/hallberg_simplified.yaml"));
        check(&case)?;
        let _ = std::fs::remove_dir_all(&root);
        let _ = std::fs::remove_dir_all(&out);
    }
}

// ---------------------------------------------------------------------------
// Records: `seda decay` and `seda fit` (library: decay analysis, fit)
// ---------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(40))]

    #[test]
    fn mutated_records(m in csv_mutation(), which in 0..3usize) {
        let root = inputs();
        let (rec, cmd): (&str, Vec<&str>) = match which {
            0 => ("data/kvlcc2/model_test_21337.csv", vec!["decay", "data/kvlcc2/model_test_21337.csv", "--channel", "phi", "--from", "release", "--json"]),
            1 => ("data/kvlcc2/model_test_21337.csv", vec!["fit", "diagrams/roll_decay.yaml", "--record", "data/kvlcc2/model_test_21337.csv", "--from", "release", "--tune", "alpha,beta,omega0", "--json"]),
            _ => ("data/concealed/test1.csv", vec!["fit", "diagrams/hallberg_simplified.yaml", "--record", "data/concealed/test1.csv", "--tune", "a_z,n_z", "--json"]),
        };
        let original = mutate(&root, rec, &m);
        let out = fresh_dir("out");
        let at_fault = (!unchanged(&root, rec, &original)).then(|| file_name(rec));
        // a mutated record is at fault only when the error is about it;
        // whole-record findings (too short, constant) carry no line
        let case = Case { args: args(&cmd), cwd: &root, inputs: vec![root.join(rec)], out_dir: out.clone(), at_fault: None };
        let o = check(&case)?;
        if o.code == Some(2) && at_fault.is_some() {
            prop_assert!(o.stderr.contains(&file_name(rec)), "exit 2 without naming {rec}: {}", o.stderr);
        }
        let _ = std::fs::remove_dir_all(&root);
        let _ = std::fs::remove_dir_all(&out);
    }
}

// ---------------------------------------------------------------------------
// Numeric flags of the library's commands: NaN, inf, 0, negative, huge
// ---------------------------------------------------------------------------

const HOSTILE_VALUES: &[&str] = &[
    "nan", "NaN", "inf", "-inf", "0", "-0", "-1", "1e-300", "1e300", "1e200", "1e9", "-1e9", "5",
];

proptest! {
    #![proptest_config(config(90))]

    #[test]
    fn hostile_numeric_flags(which in 0..17usize, v in proptest::sample::select(HOSTILE_VALUES)) {
        let root = inputs();
        let out = fresh_dir("out");
        let pots = out.join("pots.yaml").display().to_string();
        let hull = "diagrams/hulls/wigley1.yaml";
        let fit = ["fit", "diagrams/hallberg_simplified.yaml", "--record", "data/concealed/test1.csv"];
        let a: Vec<String> = match which {
            0 => args(&["section", "--half-breadth", v, "--coefficients", "0.1,0.05", "--omega", "5"]),
            1 => args(&["section", "--half-breadth", "1", &format!("--coefficients={v}"), "--omega", "5"]),
            2 => args(&["section", "--half-breadth", "1", "--coefficients", "0.1", "--omega", v]),
            3 => args(&["section", "--half-breadth", "1", "--coefficients", "0.1", "--omega", "5", "--rho", v, "--sway-roll"]),
            4 => args(&["section", "--half-breadth", "1", "--coefficients", "0.1", "--omega", "5", "--g", v]),
            5 => args(&["section", "--lewis", "--beam", v, "--draft", "1", "--area-coefficient", "0.8", "--omega", "5"]),
            6 => args(&["section", "--lewis", "--beam", "2", "--draft", "1", "--area-coefficient", v, "--omega", "5"]),
            7 => args(&["strip", hull, "--omega", v]),
            8 => args(&["strip", hull, "--omega", "5", "--speed", v]),
            9 => args(&["strip", hull, "--omega", "5", "--fn", v, "--heading", "following"]),
            10 => {
                let mut a = args(&["strip", hull, "--omega", "5", "--wave-amplitude", v, "--for", "diagrams/hallberg_simplified.yaml", "--emit-pots"]);
                a.push(pots.clone());
                a
            }
            11 => args(&["strip", hull, "--sweep", &format!("1:{v}:0.5")]),
            12 => args(&[fit[0], fit[1], fit[2], fit[3], "--tune", "a_z,n_z", "--dt", v]),
            13 => args(&[fit[0], fit[1], fit[2], fit[3], "--tune", "a_z,n_z", &format!("--bound=a_z={v}:1e9")]),
            14 => args(&[fit[0], fit[1], fit[2], fit[3], "--tune", "a_z,n_z", &format!("--bound=n_z=-1e9:{v}")]),
            15 => args(&["decay", "data/kvlcc2/model_test_21337.csv", "--channel", "phi", "--from", "release", "--restoring", v]),
            _ => args(&["strip", hull, "--omega", "5", "--encounter", "--speed", v, "--heading", "following"]),
        };
        let inputs = vec![root.join(hull), root.join("data/concealed/test1.csv"), root.join("diagrams/hallberg_simplified.yaml")];
        let case = Case { args: a, cwd: &root, inputs, out_dir: out.clone(), at_fault: None };
        check(&case)?;
        let _ = std::fs::remove_dir_all(&root);
        let _ = std::fs::remove_dir_all(&out);
    }
}

/// The defects of issue 10 that the library fixes, each once.
#[test]
fn known_library_defects_stay_fixed() {
    let root = inputs();
    let out = fresh_dir("out");
    let run = |a: &[&str]| {
        let case = Case {
            args: args(a),
            cwd: &root,
            inputs: vec![],
            out_dir: out.clone(),
            at_fault: None,
        };
        check(&case).unwrap_or_else(|e| panic!("{e}"))
    };
    // NaN reaching the SVD: an error, not a hang
    let o = run(&[
        "section",
        "--half-breadth",
        "1",
        "--coefficients",
        "nan",
        "--omega",
        "5",
    ]);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    let o = run(&[
        "strip",
        "diagrams/hulls/wigley1.yaml",
        "--speed",
        "1e200",
        "--omega",
        "5",
    ]);
    assert_ne!(o.code, Some(0), "{}", o.stderr);
    // sections at high frequency: no NaN with exit 0
    let o = run(&[
        "section",
        "--half-breadth",
        "1",
        "--coefficients",
        "0.1",
        "--omega",
        "500",
    ]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    // duplicate tuned pot, NaN bound, dt 0: bad input
    for extra in [
        &["--tune", "a_z,a_z"][..],
        &["--tune", "a_z", "--bound", "a_z=nan:100"],
        &["--tune", "a_z", "--dt", "0"],
    ] {
        let mut a = vec![
            "fit",
            "diagrams/hallberg_simplified.yaml",
            "--record",
            "data/concealed/test1.csv",
        ];
        a.extend_from_slice(extra);
        let o = run(&a);
        assert_eq!(o.code, Some(2), "{a:?}: {}", o.stderr);
    }
    // deep and long pot expressions: a positioned error, not a stack overflow
    for expr in [
        format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000)),
        format!("{}1{}", "(".repeat(500), ")".repeat(500)),
        vec!["1"; 100_000].join("+"),
        vec!["1"; 2_000].join("+"),
    ] {
        let p = root.join("diagrams/deep.yaml");
        let text = std::fs::read_to_string(root.join("diagrams/damped_oscillator.yaml"))
            .unwrap()
            .replace("pot: 1/a}", &format!("pot: \"{expr}\"}}"));
        std::fs::write(&p, text).unwrap();
        let case = Case {
            args: args(&["check", "diagrams/deep.yaml"]),
            cwd: &root,
            inputs: vec![p.clone()],
            out_dir: out.clone(),
            at_fault: Some("deep.yaml".into()),
        };
        let o = check(&case).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(o.code, Some(2), "{}", o.stderr);
    }
    // a constant channel: an error, not a weight of 1/5e307
    let rec = root.join("data/constant.csv");
    let mut text = String::from("t,z,theta\n");
    for i in 0..200 {
        text.push_str(&format!(
            "{},0.01,{}\n",
            i as f64 * 0.05,
            0.01 * (i as f64 * 0.3).sin()
        ));
    }
    std::fs::write(&rec, text).unwrap();
    let o = run(&[
        "fit",
        "diagrams/hallberg_simplified.yaml",
        "--record",
        "data/constant.csv",
        "--tune",
        "a_z,n_z",
    ]);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert!(o.stderr.contains("constant"), "{}", o.stderr);
    // diagnose on a 5-sample record: an error, not a panic
    let short = root.join("data/short.csv");
    let t1 = std::fs::read_to_string(root.join("data/concealed/test1.csv")).unwrap();
    std::fs::write(&short, t1.lines().take(7).collect::<Vec<_>>().join("\n")).unwrap();
    let o = run(&[
        "diagnose",
        "diagrams/hallberg_simplified.yaml",
        "--record",
        "data/short.csv",
    ]);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    // an offset of 1e308: a positioned error, not an infinite mass
    let hull = root.join("diagrams/hulls/wigley1.yaml");
    let text = std::fs::read_to_string(&hull).unwrap().replacen(
        "[0.02850, 0.18750]",
        "[1e308, 0.18750]",
        1,
    );
    std::fs::write(&hull, text).unwrap();
    let case = Case {
        args: args(&["strip", "diagrams/hulls/wigley1.yaml", "--omega", "5"]),
        cwd: &root,
        inputs: vec![hull],
        out_dir: out.clone(),
        at_fault: Some("wigley1.yaml".into()),
    };
    let o = check(&case).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    // --emit-pots with a NaN wave amplitude: nothing written
    let o = run(&[
        "strip",
        "diagrams/hulls/davidson_a.yaml",
        "--omega",
        "5",
        "--for",
        "diagrams/hallberg_simplified.yaml",
        "--wave-amplitude",
        "nan",
        "--emit-pots",
        &out.join("p.yaml").display().to_string(),
    ]);
    assert_ne!(o.code, Some(0), "{}", o.stderr);
    let _ = std::fs::remove_dir_all(&root);
    let _ = std::fs::remove_dir_all(&out);
}

// ---------------------------------------------------------------------------
// After the merge: cases whose fixes are on other branches
// ---------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(48))]

    /// Diagrams and pot files through check, run, draw and scale: needs the
    /// engine branch (allocation bounds for t_end/sample/dt from the file),
    /// the cli branch (output transactions, non-UTF-8 and whole-file
    /// positions) and the lead's compile.rs (NaN bounds `min: .nan`).
    #[test]
    fn mutated_diagrams_and_pot_files(d in proptest::sample::select(DIAGRAMS), p in proptest::sample::select(POTS), m in mutation(), on_pots in any::<bool>(), cmd in 0..4usize) {
        let root = inputs();
        let target = if on_pots { p } else { d };
        let original = mutate(&root, target, &m);
        let out = fresh_dir("out");
        let o = |n: &str| out.join(n).display().to_string();
        let mut a = match cmd {
            0 => args(&["check", d]),
            1 => { let mut a = args(&["run", d, "--json", "--out"]); a.push(o("trace.csv")); a.push("--plot".into()); a.push(o("trace.svg")); a }
            2 => { let mut a = args(&["draw", d, "--out"]); a.push(o("wiring.svg")); a }
            _ => { let mut a = args(&["scale", d, "--json", "--out"]); a.push(o("scaled.yaml")); a.push("--sheet".into()); a.push(o("sheet.md")); a }
        };
        if on_pots && cmd != 2 {
            a.extend(args(&["--pots", p]));
        }
        let at_fault = (!unchanged(&root, target, &original)).then(|| file_name(target));
        let case = Case { args: a, cwd: &root, inputs: vec![root.join(d), root.join(p)], out_dir: out.clone(), at_fault };
        check(&case)?;
        let _ = std::fs::remove_dir_all(&root);
        let _ = std::fs::remove_dir_all(&out);
    }

    /// Numeric flags of run, scale and diagnose: needs the engine branch
    /// (`--t-end 1e7`, `--sample 1e-9` allocation bounds, `--dt 10`) and the
    /// cli branch (`--threads 100000`, `--from nan`).
    #[test]
    fn hostile_numeric_flags_after_merge(which in 0..8usize, v in proptest::sample::select(HOSTILE_VALUES)) {
        let root = inputs();
        let out = fresh_dir("out");
        let d = "diagrams/hallberg_simplified.yaml";
        let trace = out.join("trace.csv").display().to_string();
        let a: Vec<String> = match which {
            0 => args(&["run", d, "--t-end", v, "--out", &trace]),
            1 => args(&["run", d, "--dt", v, "--out", &trace]),
            2 => args(&["run", d, "--sample", v, "--out", &trace]),
            3 => args(&["run", d, "--noise", v, "--out", &trace]),
            4 => args(&["scale", d, "--time-scale", v]),
            5 => args(&["fit", d, "--record", "data/concealed/test1.csv", "--tune", "a_z", "--from", v]),
            6 => args(&["run", d, &format!("--set=n_z={v}"), "--out", &trace]),
            _ => args(&["diagnose", d, "--record", "data/concealed/test1.csv", "--threads", v, "--dt", "nan"]),
        };
        let case = Case { args: a, cwd: &root, inputs: vec![root.join(d)], out_dir: out.clone(), at_fault: None };
        check(&case)?;
        let _ = std::fs::remove_dir_all(&root);
        let _ = std::fs::remove_dir_all(&out);
    }
}

/// Every command refuses an output that names one of its inputs (issue 10:
/// 16 of 16 cases overwrote their input): the cli branch's path check.
#[test]
fn outputs_never_overwrite_inputs() {
    let root = inputs();
    let out = fresh_dir("out");
    let d = "diagrams/hallberg_simplified.yaml";
    let rec = "data/concealed/test1.csv";
    let hull = "diagrams/hulls/wigley1.yaml";
    let cases: Vec<Vec<&str>> = vec![
        vec!["run", d, "--out", d],
        vec!["run", d, "--plot", d],
        vec!["run", d, "--overlay", rec, "--out", rec],
        vec!["fit", d, "--record", rec, "--tune", "a_z", "--out", d],
        vec!["fit", d, "--record", rec, "--tune", "a_z", "--plot", rec],
        vec!["decay", rec, "--channel", "z", "--plot", rec],
        vec!["scale", d, "--out", d],
        vec!["scale", d, "--sheet", d],
        vec!["draw", d, "--out", d],
        vec!["strip", hull, "--omega", "5", "--plot", hull],
        vec!["strip", hull, "--omega", "5", "--emit-pots", d, "--for", d],
        vec![
            "strip",
            hull,
            "--omega",
            "5",
            "--emit-pots",
            hull,
            "--for",
            d,
        ],
    ];
    for a in cases {
        let inputs = vec![root.join(d), root.join(rec), root.join(hull)];
        let case = Case {
            args: args(&a),
            cwd: &root,
            inputs,
            out_dir: out.clone(),
            at_fault: None,
        };
        if let Err(e) = check(&case) {
            panic!("{e}");
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    let _ = std::fs::remove_dir_all(&out);
}

// ---------------------------------------------------------------------------
// Every numeric flag of every command, each hostile value once
// ---------------------------------------------------------------------------

/// Values for a floating-point flag: NaN, ±inf, 0, negative, huge.
const FLAG_FLOATS: &[&str] = &["nan", "inf", "-inf", "0", "-1", "1e300"];
/// Values for an integer flag: not a number, 0, negative, beyond u64 and
/// huge but representable.
const FLAG_INTEGERS: &[&str] = &["nan", "0", "-1", "18446744073709551616", "4294967296000"];

/// `{V}` in a template replaced by the value.
fn fill(template: &[&str], v: &str) -> Vec<String> {
    template.iter().map(|a| a.replace("{V}", v)).collect()
}

/// Run every template with every value; NaN must be refused as a flag
/// (exit 2, naming the flag), and every case keep the invariants of
/// [`check`].
fn every_value(root: &Path, templates: &[(&str, &[&str])], values: &[&str], inputs: &[PathBuf]) {
    for (flag, template) in templates {
        for v in values {
            let out = fresh_dir("out");
            let o = out.display().to_string();
            let a: Vec<String> = fill(template, v)
                .into_iter()
                .map(|a| a.replace("{OUT}", &o))
                .collect();
            let case = Case {
                args: a.clone(),
                cwd: root,
                inputs: inputs.to_vec(),
                out_dir: out.clone(),
                at_fault: None,
            };
            let r = check(&case).unwrap_or_else(|e| panic!("{e}"));
            if *v == "nan" {
                assert_eq!(
                    r.code,
                    Some(2),
                    "{flag} nan not refused: {a:?}\n{}",
                    r.stderr
                );
                assert!(
                    r.stderr.contains(flag.trim_start_matches('-')),
                    "{flag} nan refused without naming the flag: {a:?}\n{}",
                    r.stderr
                );
            }
            let _ = std::fs::remove_dir_all(&out);
        }
    }
}

/// The first `seconds` of a record, as a new file next to it.
fn shortened(root: &Path, rel: &str, seconds: f64, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(root.join(rel)).expect("record");
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| {
            l.split(',')
                .next()
                .and_then(|t| t.trim().parse::<f64>().ok())
                .is_none_or(|t| t <= seconds)
        })
        .collect();
    let p = root.join(to);
    std::fs::write(&p, kept.join("\n") + "\n").expect("write record");
    p
}

#[test]
fn every_numeric_flag_of_run_fit_decay_scale() {
    let root = inputs();
    let d = "diagrams/hallberg_simplified.yaml";
    let t = "data/concealed/test1.csv";
    let fit: &[&str] = &[
        "fit",
        d,
        "--record",
        t,
        "--tune",
        "a_z",
        "--json",
        "--out",
        "{OUT}/pots.yaml",
    ];
    let with = |extra: &[&'static str], base: &[&'static str]| -> Vec<&'static str> {
        base.iter().chain(extra).copied().collect()
    };
    let run: &[&str] = &["run", d, "--json", "--out", "{OUT}/trace.csv"];
    let decay: &[&str] = &["decay", t, "--channel", "z", "--json"];
    let scale: &[&str] = &["scale", d, "--json", "--out", "{OUT}/scaled.yaml"];
    let run = run.to_vec();
    let fit = fit.to_vec();
    let decay = decay.to_vec();
    let scale = scale.to_vec();
    let floats: Vec<(&str, Vec<&str>)> = vec![
        ("--t-end", with(&["--t-end={V}"], &run)),
        ("--dt", with(&["--dt={V}"], &run)),
        ("--sample", with(&["--sample={V}"], &run)),
        ("--noise", with(&["--noise={V}"], &run)),
        (
            "--time-scale",
            with(&["--machine-units", "--time-scale={V}"], &run),
        ),
        ("--set", with(&["--set=n_z={V}"], &run)),
        ("--dt", with(&["--dt={V}"], &fit)),
        ("--bound", with(&["--bound=a_z={V}:1e9"], &fit)),
        ("--bound", with(&["--bound=a_z=-1e9:{V}"], &fit)),
        ("--from", with(&["--from={V}"], &fit)),
        ("--to", with(&["--to={V}"], &fit)),
        ("--set", with(&["--set=n_z={V}"], &fit)),
        ("--restoring", with(&["--restoring={V}"], &decay)),
        ("--from", with(&["--from={V}"], &decay)),
        ("--to", with(&["--to={V}"], &decay)),
        ("--time-scale", with(&["--time-scale={V}"], &scale)),
        ("--set", with(&["--set=n_z={V}"], &scale)),
    ];
    let floats: Vec<(&str, &[&str])> = floats.iter().map(|(f, a)| (*f, a.as_slice())).collect();
    let inputs = vec![root.join(d), root.join(t)];
    every_value(&root, &floats, FLAG_FLOATS, &inputs);
    let ints: Vec<(&str, Vec<&str>)> =
        vec![("--seed", with(&["--seed={V}", "--noise=0.001"], &run))];
    let ints: Vec<(&str, &[&str])> = ints.iter().map(|(f, a)| (*f, a.as_slice())).collect();
    every_value(&root, &ints, FLAG_INTEGERS, &inputs);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn every_numeric_flag_of_strip_section_bench_diagnose() {
    let root = inputs();
    let d = "diagrams/hallberg_simplified.yaml";
    let h = "diagrams/hulls/wigley1.yaml";
    // diagnosis on the first 2 s of test 1, so that the values it
    // accepts cost under a second each (its --set is the code of run's,
    // fit's and scale's, tried there)
    let short = shortened(&root, "data/concealed/test1.csv", 2.0, "data/short2.csv");
    let strip = |extra: &[&'static str]| -> Vec<&'static str> {
        ["strip", h, "--json"]
            .iter()
            .chain(extra)
            .copied()
            .collect()
    };
    let section = |extra: &[&'static str]| -> Vec<&'static str> {
        ["section", "--json"].iter().chain(extra).copied().collect()
    };
    let lewis = ["--lewis", "--area-coefficient=0.8", "--omega=5"];
    let diagnose = |extra: &[&'static str]| -> Vec<&'static str> {
        [
            "diagnose",
            d,
            "--record",
            "data/short2.csv",
            "--json",
            "--out",
            "{OUT}/patched.yaml",
        ]
        .iter()
        .chain(extra)
        .copied()
        .collect()
    };
    let floats: Vec<(&str, Vec<&str>)> = vec![
        ("--omega", strip(&["--omega={V}"])),
        ("--sweep", strip(&["--sweep={V}:2:0.5"])),
        ("--sweep", strip(&["--sweep=1:{V}:0.5"])),
        ("--sweep", strip(&["--sweep=1:2:{V}"])),
        ("--speed", strip(&["--omega=5", "--speed={V}"])),
        ("--fn", strip(&["--omega=5", "--fn={V}"])),
        (
            "--omega",
            strip(&["--omega={V}", "--encounter", "--heading=following"]),
        ),
        (
            "--mark-omega",
            strip(&["--omega=5", "--mark-omega={V}", "--plot", "{OUT}/c.svg"]),
        ),
        (
            "--wave-amplitude",
            strip(&[
                "--omega=5",
                "--wave-amplitude={V}",
                "--for",
                d,
                "--emit-pots",
                "{OUT}/p.yaml",
            ]),
        ),
        (
            "--half-breadth",
            section(&["--half-breadth={V}", "--coefficients=0.1,0.05", "--omega=5"]),
        ),
        (
            "--coefficients",
            section(&["--half-breadth=1", "--coefficients={V}", "--omega=5"]),
        ),
        (
            "--coefficients",
            section(&["--half-breadth=1", "--coefficients=0.1,{V}", "--omega=5"]),
        ),
        (
            "--omega",
            section(&["--half-breadth=1", "--coefficients=0.1", "--omega={V}"]),
        ),
        (
            "--sweep",
            section(&[
                "--half-breadth=1",
                "--coefficients=0.1",
                "--sweep={V}:2:0.5",
            ]),
        ),
        (
            "--sweep",
            section(&[
                "--half-breadth=1",
                "--coefficients=0.1",
                "--sweep=1:{V}:0.5",
            ]),
        ),
        (
            "--sweep",
            section(&["--half-breadth=1", "--coefficients=0.1", "--sweep=1:2:{V}"]),
        ),
        (
            "--rho",
            section(&[
                "--half-breadth=1",
                "--coefficients=0.1",
                "--omega=5",
                "--rho={V}",
            ]),
        ),
        (
            "--g",
            section(&[
                "--half-breadth=1",
                "--coefficients=0.1",
                "--omega=5",
                "--g={V}",
            ]),
        ),
        (
            "--beam",
            section(&[lewis[0], lewis[1], lewis[2], "--beam={V}", "--draft=1"]),
        ),
        (
            "--draft",
            section(&[lewis[0], lewis[1], lewis[2], "--beam=2", "--draft={V}"]),
        ),
        (
            "--area-coefficient",
            section(&[
                "--lewis",
                "--omega=5",
                "--beam=2",
                "--draft=1",
                "--area-coefficient={V}",
            ]),
        ),
        ("--dt", diagnose(&["--dt={V}"])),
        ("--from", diagnose(&["--from={V}"])),
        ("--to", diagnose(&["--to={V}"])),
    ];
    let floats: Vec<(&str, &[&str])> = floats.iter().map(|(f, a)| (*f, a.as_slice())).collect();
    let inputs = vec![root.join(d), root.join(h), short];
    every_value(&root, &floats, FLAG_FLOATS, &inputs);
    let ints: Vec<(&str, Vec<&str>)> = vec![
        ("--threads", diagnose(&["--threads={V}"])),
        (
            "--steps",
            vec!["bench", "--steps={V}", "--repeats=1", "--json"],
        ),
        (
            "--repeats",
            vec!["bench", "--strip", h, "--repeats={V}", "--json"],
        ),
    ];
    let ints: Vec<(&str, &[&str])> = ints.iter().map(|(f, a)| (*f, a.as_slice())).collect();
    every_value(&root, &ints, FLAG_INTEGERS, &inputs);
    let _ = std::fs::remove_dir_all(&root);
}

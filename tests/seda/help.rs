//! `--help` of every subcommand: an example section whose commands run from
//! the repository root, a description for every argument; the completion
//! scripts and man pages (`seda completions`, `seda man`).

use crate::common::{root, seda, tmp};
use std::path::Path;

/// The subcommands, from `seda --help`'s command list (without `help`).
fn subcommands() -> Vec<String> {
    let (code, out, _) = seda(&["--help"]);
    assert_eq!(code, 0);
    let list = out
        .split("Commands:")
        .nth(1)
        .expect("a command list")
        .split("\n\n")
        .next()
        .unwrap();
    let names: Vec<String> = list
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n != "help")
        .map(str::to_string)
        .collect();
    assert!(names.len() >= 13, "{names:?}");
    names
}

/// The example commands of a subcommand's `--help` (lines `  seda …`).
fn examples(help: &str) -> Vec<String> {
    help.split("Examples")
        .nth(1)
        .unwrap_or("")
        .lines()
        .map(str::trim_start)
        .filter(|l| l.starts_with("seda "))
        .map(str::to_string)
        .collect()
}

#[test]
fn every_subcommand_has_examples_and_every_argument_a_description() {
    for cmd in subcommands() {
        let (code, help, err) = seda(&[&cmd, "--help"]);
        assert_eq!(code, 0, "{cmd}: {err}");
        let ex = examples(&help);
        assert!(
            (2..=4).contains(&ex.len()),
            "{cmd}: {} examples in\n{help}",
            ex.len()
        );
        for e in &ex {
            assert!(
                e.starts_with(&format!("seda {cmd}")),
                "{cmd}: example `{e}` is of another command"
            );
        }
        // every argument line (in either layout clap chooses) has its text
        let body = help.split("Examples").next().unwrap();
        let lines: Vec<&str> = body.lines().collect();
        let mut args = 0;
        for (k, l) in lines.iter().enumerate() {
            let t = l.trim_start();
            let is_arg = l.starts_with("  ")
                && (t.starts_with('-') || t.starts_with('<') || t.starts_with('['))
                && !t.starts_with("[default")
                && !t.starts_with("[possible")
                && !t.starts_with("[aliases");
            if !is_arg {
                continue;
            }
            args += 1;
            // the spec ends at the first run of two spaces
            let text = t.split_once("  ").map(|(_, d)| d.trim()).unwrap_or("");
            let next = lines.get(k + 1).map(|n| n.trim()).unwrap_or("");
            let described = !text.is_empty()
                || (!next.is_empty() && !next.starts_with('-') && !next.starts_with('<'));
            assert!(described, "{cmd}: `{}` has no description", t.trim());
        }
        assert!(args >= 2, "{cmd}: no arguments found in\n{help}");
    }
}

/// Examples too slow for the test suite (a minute of diagnosis, the demo,
/// the benchmarks): checked for their flags (clap parses every argument
/// before it acts on `--help`) and their files, not run.
const SLOW: [&str; 4] = [
    "seda demo",
    "seda bench",
    "seda diagnose diagrams/hallberg_simplified.yaml",
    "--vocabulary extended",
];

#[test]
fn every_example_runs_from_the_repository_root() {
    let dir = tmp("examples").parent().unwrap().to_path_buf();
    for link in ["diagrams", "tests"] {
        std::os::unix::fs::symlink(root().join(link), dir.join(link)).unwrap();
    }
    let bin = env!("CARGO_BIN_EXE_seda");
    let mut ran = 0;
    for cmd in subcommands() {
        let (_, help, _) = seda(&[&cmd, "--help"]);
        for e in examples(&help) {
            for word in e.split_whitespace() {
                if word.starts_with("diagrams/") || word.starts_with("tests/") {
                    assert!(root().join(word).exists(), "`{e}`: no file {word}");
                }
            }
            let slow = SLOW.iter().any(|s| e.contains(s));
            let line = format!(
                "{bin} {}{}",
                &e["seda ".len()..],
                if slow { " --help" } else { "" }
            );
            let out = std::process::Command::new("sh")
                .arg("-c")
                .arg(&line)
                .current_dir(&dir)
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "`{e}` exits {:?}: {}",
                out.status.code(),
                String::from_utf8_lossy(&out.stderr)
            );
            ran += usize::from(!slow);
        }
    }
    assert!(ran >= 25, "only {ran} examples ran");
    // the outputs they name are there
    for f in [
        "roll.svg",
        "test2.csv",
        "fitted.yaml",
        "decay.svg",
        "patched.yaml",
        "pots.md",
        "machine.yaml",
        "wiring.svg",
        "canada.svg",
        "canada_pots.yaml",
        "section.svg",
        "seda.bash",
        "man/seda-fit.1",
    ] {
        assert!(dir.join(f).is_file(), "no {f} after the examples");
    }
}

#[test]
fn the_bash_completion_names_every_subcommand_and_its_flags() {
    let (code, script, err) = seda(&["completions", "bash"]);
    assert_eq!(code, 0, "{err}");
    for cmd in subcommands() {
        assert!(
            script.contains(&format!("seda__subcmd__{cmd})")),
            "bash completion lacks {cmd}"
        );
    }
    for flag in [
        "--record",
        "--unit-system",
        "--plot",
        "--json",
        "--vocabulary",
    ] {
        assert!(script.contains(flag), "bash completion lacks {flag}");
    }
    for shell in ["zsh", "fish", "elvish", "powershell"] {
        let (code, s, _) = seda(&["completions", shell]);
        assert_eq!(code, 0, "{shell}");
        assert!(s.contains("diagnose") && s.contains("strip"), "{shell}");
    }
    let (code, _, err) = seda(&["completions", "tcsh"]);
    assert_eq!(code, 2, "{err}");
}

/// The first flag (`--name`) of a subcommand's `--help` other than
/// `--help` (which commands with only a positional argument name).
fn a_flag(cmd: &str) -> String {
    let (_, help, _) = seda(&[cmd, "--help"]);
    let options = help.split("Options:").nth(1).unwrap_or("");
    options
        .split_whitespace()
        .map(|w| w.trim_end_matches(','))
        .find(|w| w.starts_with("--") && *w != "--help" && w.len() > 2)
        .unwrap_or("--help")
        .to_string()
}

#[test]
fn man_pages_name_every_subcommand_and_its_flags_and_never_overwrite_other_files() {
    let dir = tmp("man").with_file_name("pages");
    let d = dir.to_str().unwrap();
    let (code, out, err) = seda(&["man", d]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("15 man pages") || out.contains("man pages"),
        "{out}"
    );
    let main = std::fs::read_to_string(dir.join("seda.1")).unwrap();
    assert!(main.contains(".TH seda 1"), "{}", &main[..200]);
    for cmd in subcommands() {
        let page = std::fs::read_to_string(dir.join(format!("seda-{cmd}.1")))
            .unwrap_or_else(|e| panic!("seda-{cmd}.1: {e}"));
        assert!(page.contains(&format!(".TH seda-{cmd} 1")), "seda-{cmd}.1");
        // roff writes a `-` as `\-`
        let flag = a_flag(&cmd).replace('-', "\\-");
        assert!(page.contains(&flag), "seda-{cmd}.1 lacks {flag}");
        assert!(main.contains(&cmd), "seda.1 lacks {cmd}");
    }
    // again over its own pages: fine
    assert_eq!(seda(&["man", d]).0, 0);
    // a file that is not a seda man page is kept, and nothing is written
    let other = tmp("keep").parent().unwrap().to_path_buf();
    let keep = other.join("seda-run.1");
    std::fs::write(&keep, "my notes\n").unwrap();
    let (code, _, err) = seda(&["man", other.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a seda man page"), "{err}");
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "my notes\n");
    assert!(!Path::new(&other.join("seda.1")).exists());
}

#[test]
fn the_renamed_flags_keep_their_old_names() {
    let svg = tmp("wiring.svg");
    let s = svg.to_str().unwrap();
    for flag in ["--plot", "--out"] {
        let (code, _, err) = seda(&["draw", "diagrams/roll_decay.yaml", flag, s]);
        assert_eq!(code, 0, "draw {flag}: {err}");
    }
    for flag in ["--unit-system", "--units"] {
        let (code, out, err) = seda(&[
            "strip",
            "diagrams/hulls/wigley1.yaml",
            "--omega",
            "5",
            flag,
            "kp",
        ]);
        assert_eq!(code, 0, "strip {flag}: {err}");
        assert!(out.contains("kp"), "strip {flag} kp: {out}");
    }
    let (code, _, err) = seda(&[
        "strip",
        "diagrams/hulls/wigley1.yaml",
        "--omega",
        "5",
        "--unit-system",
        "cgs",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--unit-system `cgs`"), "{err}");
}

//! Wiring diagrams: the YAML schema, validation with positions, and
//! compilation to a flat [`Program`](crate::engine::Program).
//!
//! Entry points: [`load`] (file) and [`compile`] (text), then
//! [`load_pot_file`] / [`resolve_overrides`] for `--pots` and `--set`.
//! The format is documented in `diagrams/README.md`.

pub mod compile;
pub mod emit;
pub mod expr;
pub mod schema;

pub use compile::{BlockKind, Compiled, compile, compile_parsed, compile_parsed_with};

use crate::engine::Program;
use crate::source::{Diagnostic, Diagnostics, Pos, nearest};
use compile::{Ctx, parse_pot_value, yaml_error};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a diagram or pot file could not be used.
#[derive(Debug, Error)]
pub enum DiagramError {
    #[error("cannot read {}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// One or more positioned errors (and any warnings found alongside).
    #[error("{diagnostics}")]
    Invalid {
        diagnostics: Diagnostics,
        /// The file text, so a caller can show the offending lines.
        text: String,
    },
}

impl crate::error::Classify for DiagramError {
    /// Every diagram or pot-file error is bad input.
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}

fn read(path: &Path) -> Result<String, DiagramError> {
    std::fs::read_to_string(path).map_err(|source| DiagramError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Read, validate and compile a diagram file.
pub fn load(path: &Path) -> Result<Compiled, DiagramError> {
    let text = read(path)?;
    compile(path, &text).map_err(|diagnostics| DiagramError::Invalid { diagnostics, text })
}

/// Read a diagram file as parsed YAML, with `extends` resolved: the base's
/// blocks and recorder, its pots overlaid by this file's, this file's run
/// settings and name. Validate it with [`load`] first: this only parses.
pub fn load_flat(path: &Path) -> Result<schema::DiagramFile, DiagramError> {
    let text = read(path)?;
    let invalid = |d: Diagnostic, text: &str| DiagramError::Invalid {
        diagnostics: Diagnostics(vec![d]),
        text: text.to_string(),
    };
    let mut file: schema::DiagramFile =
        serde_saphyr::from_str(&text).map_err(|e| invalid(compile::yaml_error(path, &e), &text))?;
    if let Some(base) = file.extends.take() {
        let base_path = path
            .parent()
            .unwrap_or(Path::new("."))
            .join(base.value.trim());
        let mut b = load_flat(&base_path)?;
        for (k, v) in file.pots.0.drain(..) {
            match b.pots.0.iter_mut().find(|(bk, _)| bk.value == k.value) {
                Some(slot) => slot.1 = v,
                None => b.pots.0.push((k, v)),
            }
        }
        if file.run.is_some() {
            b.run = file.run;
        }
        if file.name.is_some() {
            b.name = file.name;
        }
        return Ok(b);
    }
    Ok(file)
}

/// A pot value given from outside the diagram (`--set`, `--pots`).
#[derive(Debug, Clone, PartialEq)]
pub struct PotAssignment {
    pub name: String,
    pub value: f64,
    /// Where it was written; `None` for the command line.
    pub pos: Option<Pos>,
}

/// Read a pot file: `pots:` mapping names to numbers (or to
/// `{value, unit, description}`), as `seda fit --out` writes.
pub fn load_pot_file(path: &Path) -> Result<Vec<PotAssignment>, DiagramError> {
    let text = read(path)?;
    let invalid = |d: Vec<Diagnostic>, text: &str| DiagramError::Invalid {
        diagnostics: Diagnostics(d),
        text: text.to_string(),
    };
    let spec: schema::PotFileSpec = match serde_saphyr::from_str(&text) {
        Ok(s) => s,
        Err(e) => return Err(invalid(vec![yaml_error(path, &e)], &text)),
    };
    let mut ctx = Ctx {
        path,
        src: &text,
        diags: Diagnostics::default(),
    };
    let mut out = Vec::new();
    for (key, v) in &spec.pots.0 {
        let name = key.value.trim().to_string();
        match parse_pot_value(&mut ctx, &name, v, &key.referenced) {
            Some(expr::Expr::Num(x)) => out.push(PotAssignment {
                name,
                value: x,
                pos: ctx.pos(&key.referenced),
            }),
            Some(_) => ctx.error(
                &key.referenced,
                format!("pot `{name}`: a pot file holds numbers, not expressions"),
                Some("write the value as a number; expressions belong in the diagram".into()),
            ),
            None => {}
        }
    }
    if ctx.diags.has_errors() {
        return Err(invalid(ctx.diags.0, &text));
    }
    Ok(out)
}

/// Parse a `name=value` command-line assignment.
pub fn parse_assignment(s: &str) -> Result<PotAssignment, String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}` is not name=value (e.g. --set n_z=-120)"))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("`{value}` in `{s}` is not a number"))?;
    if !value.is_finite() {
        return Err(format!("`{s}`: the value must be finite"));
    }
    Ok(PotAssignment {
        name: name.trim().to_string(),
        value,
        pos: None,
    })
}

/// Match assignments to the program's pots: `(pot index, value)` pairs, or
/// an error for each name the diagram does not have.
pub fn resolve_overrides(
    program: &Program,
    assignments: &[PotAssignment],
) -> Result<Vec<(usize, f64)>, Diagnostics> {
    let mut out = Vec::new();
    let mut errs = Diagnostics::default();
    for a in assignments {
        match program.pot_index(&a.name) {
            Some(i) => out.push((i, a.value)),
            None => {
                let help = nearest(&a.name, program.pots.iter().map(|p| p.name.as_str()))
                    .map(|n| format!("did you mean `{n}`?"))
                    .unwrap_or_else(|| {
                        format!(
                            "the diagram's pots are: {}",
                            program
                                .pots
                                .iter()
                                .map(|p| p.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    });
                let where_ = if a.pos.is_some() { "" } else { " (in --set)" };
                errs.push(
                    Diagnostic::error(
                        a.pos.clone(),
                        format!(
                            "`{}`{where_} is not a pot of diagram `{}`",
                            a.name, program.name
                        ),
                    )
                    .with_help(help),
                );
            }
        }
    }
    if errs.has_errors() {
        Err(errs)
    } else {
        Ok(out)
    }
}

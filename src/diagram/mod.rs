//! Wiring diagrams: validation of the typed model ([`crate::model`]) with
//! positions, and compilation to a flat [`Program`].
//!
//! Entry points: [`load`] (file), [`compile()`] (text) and [`compile_model`]
//! (a diagram built or patched in code), then [`load_pot_file`] /
//! [`resolve_overrides`] for `--pots` and `--set`. The format is documented
//! in `diagrams/README.md`.
//!
//! Owns reading diagram and pot files from disk (with `extends` resolved),
//! [`DiagramError`], and the pot assignments from outside the diagram;
//! [`compile`](mod@compile) owns validation and the flat program. The
//! equations a diagram wires (Hallberg eq. 8–11, 16–18) are the diagram's,
//! not coded here.

pub mod compile;
mod data;

/// Pot expressions live in the model; kept here under their old path.
pub use crate::model::expr;

pub use compile::{Compiled, compile, compile_model, compile_parsed, compile_parsed_with};

use crate::engine::Program;
use crate::model::{Diagram, yaml};
use crate::source::{Diagnostic, Diagnostics, Pos, nearest};
use compile::{Ctx, parse_pot_value};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a diagram or pot file could not be used.
#[derive(Debug, Error)]
pub enum DiagramError {
    /// The file cannot be read (missing, unreadable).
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file's path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// One or more positioned errors (and any warnings found alongside).
    #[error("{diagnostics}")]
    Invalid {
        /// The findings, each with its file:line:column and hint.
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

/// Read a diagram or pot file as text; bytes that are not UTF-8 are a
/// positioned error at the first of them.
fn read(path: &Path) -> Result<String, DiagramError> {
    let bytes = std::fs::read(path).map_err(|source| DiagramError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = crate::source::valid_prefix(&bytes).to_string();
    crate::source::decode_utf8(path, bytes).map_err(|pos| DiagramError::Invalid {
        diagnostics: Diagnostics(vec![
            Diagnostic::error(Some(pos), "the file is not UTF-8 text")
                .with_help("save it as UTF-8 text (YAML files are UTF-8)"),
        ]),
        text,
    })
}

/// Read, validate and compile a diagram file.
pub fn load(path: &Path) -> Result<Compiled, DiagramError> {
    let text = read(path)?;
    compile(path, &text).map_err(|diagnostics| DiagramError::Invalid { diagnostics, text })
}

/// Read a diagram file into the typed model, with `extends` resolved: the
/// base's blocks and recorder, its pots overlaid by this file's, this
/// file's run settings and name. Positions refer to the file each part came
/// from. Validate it with [`load`] first: this only reads.
pub fn load_flat(path: &Path) -> Result<Diagram, DiagramError> {
    load_flat_nested(path, 0)
}

fn load_flat_nested(path: &Path, depth: usize) -> Result<Diagram, DiagramError> {
    let text = read(path)?;
    let invalid = |diagnostics: Diagnostics, text: &str| DiagramError::Invalid {
        diagnostics,
        text: text.to_string(),
    };
    let mut file = yaml::read(path, &text).map_err(|d| invalid(d, &text))?;
    let mut diags = Diagnostics::default();
    data::load(&mut file, path, &mut diags);
    if diags.has_errors() {
        return Err(invalid(diags, &text));
    }
    if let Some(base) = file.extends.take() {
        if depth > 8 {
            let d = Diagnostic::error(
                Some(Pos::new(
                    path,
                    base.at.line as usize,
                    base.at.column as usize,
                )),
                "diagrams extend each other more than 8 deep (a circle?)",
            );
            return Err(invalid(Diagnostics(vec![d]), &text));
        }
        let base_path = path.parent().unwrap_or(Path::new(".")).join(&base.path);
        let mut b = load_flat_nested(&base_path, depth + 1)?;
        for p in file.pots.drain(..) {
            match b.pot_mut(&p.name) {
                Some(slot) => *slot = p,
                None => b.pots.push(p),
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
    /// The pot's name as the diagram declares it.
    pub name: String,
    /// The value, in the diagram's units (a finite number).
    pub value: f64,
    /// Where it was written; `None` for the command line.
    pub pos: Option<Pos>,
}

/// Read the `initial:` list of a pot file (each record's fitted start
/// states, as `seda fit --out` writes them); empty when it has none.
pub fn load_pot_file_initial(
    path: &Path,
) -> Result<Vec<crate::model::yaml::PotFileInitial>, DiagramError> {
    let text = read(path)?;
    yaml::parse_pot_file_initial(path, &text).map_err(|d| DiagramError::Invalid {
        diagnostics: d,
        text: text.clone(),
    })
}

/// Read a pot file: `pots:` mapping names to numbers (or to
/// `{value, unit, description}`), as `seda fit --out` writes.
pub fn load_pot_file(path: &Path) -> Result<Vec<PotAssignment>, DiagramError> {
    let text = read(path)?;
    let invalid = |d: Vec<Diagnostic>, text: &str| DiagramError::Invalid {
        diagnostics: Diagnostics(d),
        text: text.to_string(),
    };
    let pots = yaml::parse_pot_file(path, &text).map_err(|d| invalid(d.0, &text))?;
    let mut ctx = Ctx {
        path,
        src: &text,
        diags: Diagnostics::default(),
    };
    let mut out = Vec::new();
    for pot in &pots {
        match parse_pot_value(&mut ctx, pot) {
            Some(expr::Expr::Num(x)) => out.push(PotAssignment {
                name: pot.name.clone(),
                value: x,
                pos: ctx.pos(&pot.at),
            }),
            Some(_) => ctx.error(
                &pot.at,
                format!(
                    "pot `{}`: a pot file holds numbers, not expressions",
                    pot.name
                ),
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

/// Why a `name=value` command-line assignment (`--set`) is refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AssignmentError {
    /// No `=` in it.
    #[error("`{text}` is not name=value (e.g. --set n_z=-120)")]
    NotAnAssignment {
        /// The assignment as given.
        text: String,
    },
    /// Nothing before the `=`.
    #[error("`{text}` names no pot (e.g. --set n_z=-120)")]
    NoName {
        /// The assignment as given.
        text: String,
    },
    /// The value is not a number.
    #[error("`{value}` in `{text}` is not a number")]
    NotANumber {
        /// The assignment as given.
        text: String,
        /// The part after the `=`.
        value: String,
    },
    /// The value is NaN or infinite.
    #[error("`{text}`: the value must be finite")]
    NotFinite {
        /// The assignment as given.
        text: String,
    },
}

impl crate::error::Classify for AssignmentError {
    /// A bad assignment is bad input.
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}

/// Parse a `name=value` command-line assignment.
///
/// # Errors
/// [`AssignmentError`]: no `=`, no name, a value that is not a finite
/// number.
pub fn parse_assignment(s: &str) -> Result<PotAssignment, AssignmentError> {
    let text = || s.to_string();
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| AssignmentError::NotAnAssignment { text: text() })?;
    if name.trim().is_empty() {
        return Err(AssignmentError::NoName { text: text() });
    }
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| AssignmentError::NotANumber {
            text: text(),
            value: value.to_string(),
        })?;
    if !value.is_finite() {
        return Err(AssignmentError::NotFinite { text: text() });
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

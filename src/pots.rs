//! Pot values from outside a diagram: `--pots` files and `--set`
//! assignments, applied in one place ([`values`]) to a compiled program and,
//! for commands that edit the diagram itself (diagnose, scale), written
//! into it as its start values ([`apply_to_file`]).

use crate::diagram::{self, AssignmentError, DiagramError, PotAssignment};
use crate::engine::Program;
use crate::error::{Classify, ErrorKind};
use crate::model::Diagram;
use crate::source::Diagnostics;
use std::path::PathBuf;
use thiserror::Error;

/// Where pot values come from: pot files in order, then `name=value`
/// assignments (the later wins).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PotSources {
    /// Pot files (`--pots`), applied in order.
    pub files: Vec<PathBuf>,
    /// `name=value` assignments (`--set`), applied after the files.
    pub set: Vec<String>,
}

impl PotSources {
    /// Pot files only.
    pub fn files(files: Vec<PathBuf>) -> Self {
        PotSources {
            files,
            set: Vec::new(),
        }
    }

    /// ` · pots FILE, name=value` for a picture's subtitle; empty without
    /// overrides.
    pub fn describe(&self) -> String {
        let mut parts: Vec<String> = self
            .files
            .iter()
            .map(|f| format!("pots {}", f.display()))
            .collect();
        parts.extend(self.set.iter().cloned());
        if parts.is_empty() {
            String::new()
        } else {
            format!(" · {}", parts.join(", "))
        }
    }
}

/// Why pot values could not be applied.
#[derive(Debug, Error)]
pub enum PotError {
    /// A pot file could not be read or is invalid.
    #[error("{0}")]
    File(#[from] DiagramError),
    /// A `--set` assignment is not `name=value` with a finite number.
    #[error("--set {0}")]
    Assignment(#[from] AssignmentError),
    /// Names the diagram does not have (with positions and suggestions).
    #[error("{0}")]
    Unknown(Diagnostics),
    /// A pot evaluates to a non-finite value with these settings.
    #[error("pot `{name}` evaluates to {value} with these settings")]
    NotFinite {
        /// The pot.
        name: String,
        /// Its value.
        value: f64,
    },
}

impl Classify for PotError {
    fn kind(&self) -> ErrorKind {
        ErrorKind::Input
    }
}

/// Every pot's value after the diagram's own, then `extra`, then the pot
/// files, then the assignments; each must be finite.
pub fn values(
    program: &Program,
    sources: &PotSources,
    extra: &[PotAssignment],
) -> Result<Vec<f64>, PotError> {
    let mut assignments: Vec<PotAssignment> = extra.to_vec();
    for f in &sources.files {
        assignments.extend(diagram::load_pot_file(f)?);
    }
    for s in &sources.set {
        assignments.push(diagram::parse_assignment(s)?);
    }
    let overrides = diagram::resolve_overrides(program, &assignments).map_err(PotError::Unknown)?;
    let values = program.pot_values(&overrides);
    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(PotError::NotFinite {
            name: program.pots[i].name.clone(),
            value: *v,
        });
    }
    Ok(values)
}

/// Write `values` (by pot index of `program`, compiled from `file`) into
/// the diagram as the start values of its plain (not derived) pots.
pub fn apply_to_file(file: &mut Diagram, program: &Program, values: &[f64]) {
    file.set_pot_values(&|name| {
        let i = program.pot_index(name)?;
        if program.pots[i].derived {
            return None;
        }
        values.get(i).copied()
    });
}

/// A record's fitted start, as a pot file gives it: the record time (s)
/// its run starts at and the start of each state.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordStart {
    /// The pot file it came from.
    pub file: PathBuf,
    /// The record as the pot file names it.
    pub record: String,
    /// Record time (s) the fitted run starts at (the run's t = 0).
    pub from: f64,
    /// (state index in the program, start value in the integrator's unit).
    pub states: Vec<(usize, f64)>,
}

/// Whether the pot file's `named` record (a path as the fit was given it)
/// is `record`: the same file (both exist), else the same path, else the
/// same file name.
fn same_record(named: &str, record: &std::path::Path) -> bool {
    let n = std::path::Path::new(named);
    if let (Ok(a), Ok(b)) = (n.canonicalize(), record.canonicalize()) {
        return a == b;
    }
    n == record || (n.file_name().is_some() && n.file_name() == record.file_name())
}

/// The fitted start of `record` from the pot files of `sources` (the last
/// file that has one wins); `None` when no file names the record. Every
/// state must be an integrator of `program`.
///
/// # Errors
/// [`PotError::File`] when a file cannot be read; [`PotError::Unknown`]
/// (with the position) for a state the diagram does not have.
pub fn record_start(
    program: &Program,
    sources: &PotSources,
    record: &std::path::Path,
) -> Result<Option<RecordStart>, PotError> {
    let mut found = None;
    for f in &sources.files {
        for entry in diagram::load_pot_file_initial(f)? {
            if !same_record(&entry.record, record) {
                continue;
            }
            let mut states = Vec::new();
            for (name, v, at) in &entry.states {
                let Some(i) = program
                    .states
                    .iter()
                    .position(|s| program.blocks[s.slot as usize].id == *name)
                else {
                    let pos = at
                        .is_known()
                        .then(|| crate::source::Pos::new(f, at.line as usize, at.column as usize));
                    return Err(PotError::Unknown(Diagnostics(vec![
                        crate::source::Diagnostic::error(
                            pos,
                            format!(
                                "the start of `{name}` for record {}: the diagram has no integrator `{name}`",
                                entry.record
                            ),
                        )
                        .with_help(
                            "run the pot file with the diagram it was fitted with",
                        ),
                    ])));
                };
                states.push((i, *v));
            }
            found = Some(RecordStart {
                file: f.clone(),
                record: entry.record.clone(),
                from: entry.from,
                states,
            });
        }
    }
    Ok(found)
}

/// The records a pot file set has fitted starts for (for a hint).
pub fn records_with_starts(sources: &PotSources) -> Vec<String> {
    sources
        .files
        .iter()
        .filter_map(|f| diagram::load_pot_file_initial(f).ok())
        .flatten()
        .map(|e| e.record)
        .collect()
}

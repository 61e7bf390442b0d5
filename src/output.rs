//! One output transaction per command: every file a command writes is
//! checked against its inputs first, staged as a temporary file next to its
//! target, and renamed into place only when the whole command has
//! succeeded ([`OutputSet::commit`]). Dropping an uncommitted set removes
//! every temporary file (and any folder it created), so a failure leaves no
//! half-written output, no leftover temporary file and no earlier output of
//! the same command.
//!
//! The path check refuses an output that names one of the command's inputs
//! (compared as canonical paths, so `./a.yaml`, `dir/../a.yaml` and a
//! symbolic link all count), an output named twice, and an output whose
//! missing folders would be created through `..` (`x/../y.csv` with no `x`).

use crate::error::{Classify, ErrorKind};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use thiserror::Error;

/// Why an output cannot be written.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The output names one of the command's inputs.
    #[error("{}: would overwrite its input {}", output.display(), input.display())]
    OverwritesInput {
        /// The output as given.
        output: PathBuf,
        /// The input it names, as given.
        input: PathBuf,
    },
    /// Two outputs of one command name the same file.
    #[error("{}: named as two outputs of one command", path.display())]
    Duplicate {
        /// The output as given.
        path: PathBuf,
    },
    /// The output's missing folders would be created through `..`.
    #[error(
        "{}: will not create folders through `..` ({} does not exist); name an existing folder",
        path.display(), missing.display()
    )]
    ThroughParent {
        /// The output as given.
        path: PathBuf,
        /// The first folder of the path that does not exist.
        missing: PathBuf,
    },
    /// The output has no file name (`dir/..`, `/`) or is a folder.
    #[error("{}: not a file name (or a folder of that name exists)", path.display())]
    NotAFile {
        /// The output as given.
        path: PathBuf,
    },
    /// Writing or renaming failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The output as given.
        path: PathBuf,
        /// The system's reason.
        source: std::io::Error,
    },
}

impl Classify for OutputError {
    fn kind(&self) -> ErrorKind {
        ErrorKind::Input
    }
}

struct Staged {
    target: PathBuf,
    canonical: PathBuf,
    tmp: Option<PathBuf>,
}

/// The outputs of one command, written all or none (see the module docs).
#[derive(Default)]
pub struct OutputSet {
    inputs: Vec<(PathBuf, PathBuf)>,
    outputs: Vec<Staged>,
    created: Vec<PathBuf>,
}

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// The canonical form of a path that may not exist yet: its nearest
/// existing ancestor canonicalized, then the missing components. Errors
/// when a missing component is `..`.
fn canonical_target(path: &Path) -> Result<PathBuf, OutputError> {
    if let Ok(c) = std::fs::canonicalize(path) {
        return Ok(c);
    }
    // components from the end that do not exist yet, innermost last
    let comps: Vec<Component> = path.components().collect();
    for k in (0..comps.len()).rev() {
        let base: PathBuf = comps[..k].iter().collect();
        let base = if base.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            base
        };
        let Ok(mut out) = std::fs::canonicalize(&base) else {
            continue;
        };
        for (j, comp) in comps[k..].iter().enumerate() {
            match comp {
                Component::CurDir => {}
                Component::Normal(n) => out.push(n),
                _ => {
                    let missing: PathBuf = comps[..k + j.max(1)].iter().collect();
                    return Err(OutputError::ThroughParent {
                        path: path.to_path_buf(),
                        missing,
                    });
                }
            }
        }
        return Ok(out);
    }
    Err(OutputError::NotAFile {
        path: path.to_path_buf(),
    })
}

impl OutputSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Register an input of the command: no output may name it. Inputs that
    /// do not exist are ignored (reading them fails on its own).
    pub fn input(&mut self, path: &Path) -> &mut Self {
        if let Ok(c) = std::fs::canonicalize(path) {
            self.inputs.push((path.to_path_buf(), c));
        }
        self
    }

    /// Register several inputs.
    pub fn inputs<'a>(&mut self, paths: impl IntoIterator<Item = &'a PathBuf>) -> &mut Self {
        for p in paths {
            self.input(p);
        }
        self
    }

    /// Check an output before any work is done: not an input, not named
    /// twice, no folder created through `..`. [`OutputSet::stage`] checks
    /// undeclared outputs itself; declaring early refuses a bad command
    /// line before a long computation.
    pub fn declare(&mut self, path: &Path) -> Result<(), OutputError> {
        if path.file_name().is_none() || path.is_dir() {
            return Err(OutputError::NotAFile {
                path: path.to_path_buf(),
            });
        }
        let canonical = canonical_target(path)?;
        if let Some((input, _)) = self.inputs.iter().find(|(_, c)| *c == canonical) {
            return Err(OutputError::OverwritesInput {
                output: path.to_path_buf(),
                input: input.clone(),
            });
        }
        if self.outputs.iter().any(|o| o.canonical == canonical) {
            return Err(OutputError::Duplicate {
                path: path.to_path_buf(),
            });
        }
        self.outputs.push(Staged {
            target: path.to_path_buf(),
            canonical,
            tmp: None,
        });
        Ok(())
    }

    /// Declare every output in `paths` (see [`OutputSet::declare`]).
    pub fn declare_all<'a>(
        &mut self,
        paths: impl IntoIterator<Item = &'a PathBuf>,
    ) -> Result<(), OutputError> {
        for p in paths {
            self.declare(p)?;
        }
        Ok(())
    }

    /// Write `bytes` as the staged content of output `path`: a temporary
    /// file next to it, renamed into place by [`OutputSet::commit`].
    pub fn stage(&mut self, path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
        let canonical = canonical_target(path)?;
        let i = match self.outputs.iter().position(|o| o.canonical == canonical) {
            Some(i) => i,
            None => {
                self.declare(path)?;
                self.outputs.len() - 1
            }
        };
        let io = |source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        };
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        self.create_dirs(&dir).map_err(io)?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let tmp = dir.join(format!(
            ".{name}.seda-{}-{}.tmp",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        if let Some(old) = self.outputs[i].tmp.take() {
            let _ = std::fs::remove_file(old);
        }
        // record the temporary file before writing, so a failed write is
        // removed too
        self.outputs[i].tmp = Some(tmp.clone());
        std::fs::write(&tmp, bytes).map_err(io)?;
        Ok(())
    }

    fn create_dirs(&mut self, dir: &Path) -> std::io::Result<()> {
        let mut missing = Vec::new();
        let mut d = dir.to_path_buf();
        while !d.as_os_str().is_empty() && !d.exists() {
            missing.push(d.clone());
            match d.parent() {
                Some(p) => d = p.to_path_buf(),
                None => break,
            }
        }
        for m in missing.into_iter().rev() {
            std::fs::create_dir(&m)?;
            self.created.push(m);
        }
        Ok(())
    }

    /// The outputs declared or staged, as given.
    pub fn targets(&self) -> Vec<&Path> {
        self.outputs.iter().map(|o| o.target.as_path()).collect()
    }

    /// Rename every staged output into place. Declared outputs that were
    /// never staged are skipped. On a failed rename the remaining temporary
    /// files are removed.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, OutputError> {
        // refuse before renaming anything what a rename cannot replace
        if let Some(o) = self
            .outputs
            .iter()
            .find(|o| o.tmp.is_some() && o.target.is_dir())
        {
            return Err(OutputError::Io {
                path: o.target.clone(),
                source: std::io::Error::new(
                    std::io::ErrorKind::IsADirectory,
                    "a folder of that name exists",
                ),
            });
        }
        let mut done = Vec::new();
        let outputs = std::mem::take(&mut self.outputs);
        let mut failure = None;
        for o in outputs {
            let Some(tmp) = o.tmp else { continue };
            if failure.is_some() {
                let _ = std::fs::remove_file(&tmp);
                continue;
            }
            match std::fs::rename(&tmp, &o.target) {
                Ok(()) => done.push(o.target),
                Err(source) => {
                    let _ = std::fs::remove_file(&tmp);
                    failure = Some(OutputError::Io {
                        path: o.target,
                        source,
                    });
                }
            }
        }
        self.created.clear();
        match failure {
            Some(e) => Err(e),
            None => Ok(done),
        }
    }
}

impl Drop for OutputSet {
    /// Roll back: remove every temporary file and the folders staging created.
    fn drop(&mut self) {
        for o in &self.outputs {
            if let Some(t) = &o.tmp {
                let _ = std::fs::remove_file(t);
            }
        }
        for d in self.created.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("seda-output-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_output_may_not_name_an_input() {
        let d = scratch("input");
        let input = d.join("a.yaml");
        std::fs::write(&input, "x").unwrap();
        let mut set = OutputSet::new();
        set.input(&input);
        let again = d.join("sub").join("..").join("a.yaml");
        std::fs::create_dir_all(d.join("sub")).unwrap();
        assert!(matches!(
            set.declare(&again),
            Err(OutputError::OverwritesInput { .. })
        ));
        assert!(set.declare(&d.join("b.yaml")).is_ok());
        assert!(matches!(
            set.declare(&d.join("./b.yaml")),
            Err(OutputError::Duplicate { .. })
        ));
    }

    #[test]
    fn no_folder_is_created_through_dot_dot() {
        let d = scratch("dotdot");
        let mut set = OutputSet::new();
        assert!(matches!(
            set.declare(&d.join("x").join("..").join("y.csv")),
            Err(OutputError::ThroughParent { .. })
        ));
        assert!(!d.join("x").exists());
        assert!(set.declare(&d.join("new").join("y.csv")).is_ok());
    }

    #[test]
    fn nothing_is_written_unless_committed() {
        let d = scratch("commit");
        {
            let mut set = OutputSet::new();
            set.stage(&d.join("deep").join("a.txt"), b"a").unwrap();
            set.stage(&d.join("b.txt"), b"b").unwrap();
        }
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "rolled back");
        let mut set = OutputSet::new();
        set.stage(&d.join("deep").join("a.txt"), b"a").unwrap();
        set.stage(&d.join("b.txt"), b"b").unwrap();
        let done = set.commit().unwrap();
        assert_eq!(done.len(), 2);
        assert_eq!(std::fs::read(d.join("deep").join("a.txt")).unwrap(), b"a");
        let names: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
        assert_eq!(names.len(), 2, "no temporary file is left");
    }
}

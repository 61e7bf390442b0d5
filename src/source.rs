//! Source positions and diagnostics shared by every input format (YAML
//! diagrams, CSV records, pot files).
//!
//! A [`Diagnostic`] says *where* (file:line:column), *what* is wrong and *how*
//! to fix it. Library code collects them into errors; only the CLI prints.
//!
//! Owns [`Pos`], [`Severity`], [`Diagnostic`] and [`Diagnostics`] and their
//! rendering (the offending line with a caret under the column), the
//! "did you mean" helpers ([`edit_distance`], [`nearest`]) and the atomic
//! file write every output goes through ([`write_atomic`]). No paper
//! equations here.

use std::fmt;
use std::path::{Path, PathBuf};

/// A 1-based line/column position in a named source file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pos {
    /// The file, as the user named it.
    pub file: PathBuf,
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, as the YAML or CSV reader counts it.
    pub column: usize,
}

impl Pos {
    /// A position at `line`:`column` (both 1-based) in `file`.
    pub fn new(file: &Path, line: usize, column: usize) -> Self {
        Pos {
            file: file.to_path_buf(),
            line,
            column,
        }
    }
}

impl fmt::Display for Pos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)
    }
}

/// How bad a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// The input cannot be used; the command exits 2.
    Error,
    /// The input is used, but something in it is doubtful.
    Warning,
}

/// One finding about an input file.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// Where; `None` only for findings about the file as a whole.
    pub pos: Option<Pos>,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub help: Option<String>,
}

impl Diagnostic {
    /// An error at `pos` (or about the whole file), without help.
    pub fn error(pos: Option<Pos>, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            pos,
            message: message.into(),
            help: None,
        }
    }
    /// A warning at `pos` (or about the whole file), without help.
    pub fn warning(pos: Option<Pos>, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            pos,
            message: message.into(),
            help: None,
        }
    }
    /// The same finding with a hint on how to fix it.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
    /// Whether the finding is an [`Severity::Error`].
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// Render with the offending source line and a caret under the column.
    pub fn render(&self, source: Option<&str>) -> String {
        let mut s = self.to_string();
        if let (Some(src), Some(pos)) = (source, &self.pos)
            && let Some(line) = src.lines().nth(pos.line.saturating_sub(1))
        {
            let num = pos.line.to_string();
            let pad = " ".repeat(num.len());
            let caret = " ".repeat(pos.column.saturating_sub(1));
            s = format!(
                "{}\n{pad} |\n{num} | {line}\n{pad} | {caret}^",
                self.headline()
            );
            if let Some(h) = &self.help {
                s.push_str(&format!("\n{pad} = help: {h}"));
            }
        }
        s
    }

    fn headline(&self) -> String {
        let sev = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        match &self.pos {
            Some(p) => format!("{p}: {sev}: {}", self.message),
            None => format!("{sev}: {}", self.message),
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.headline())?;
        if let Some(h) = &self.help {
            write!(f, "\n  help: {h}")?;
        }
        Ok(())
    }
}

/// A list of diagnostics, displayed one per paragraph.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    /// Whether any finding is an error (the input is then refused).
    pub fn has_errors(&self) -> bool {
        self.0.iter().any(Diagnostic::is_error)
    }
    /// The errors, in the order found.
    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter().filter(|d| d.is_error())
    }
    /// The warnings, in the order found.
    pub fn warnings(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter().filter(|d| !d.is_error())
    }
    /// Add a finding.
    pub fn push(&mut self, d: Diagnostic) {
        self.0.push(d);
    }
}

/// Findings about an input file (a hull file, a diagram, a pot file) are
/// always bad input.
impl crate::error::Classify for Diagnostics {
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

/// Levenshtein distance, for "did you mean" suggestions.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The candidate nearest to `name`, if it is near enough to be a likely typo.
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(2);
    candidates
        .into_iter()
        .map(|c| (edit_distance(&name.to_lowercase(), &c.to_lowercase()), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Decode the bytes of a file read from `path` as UTF-8 text; if they are
/// not UTF-8, the error is the position (line and column, 1-based, columns
/// counted in characters) of the first byte that is not, so that every
/// reader can say where the file goes wrong.
pub fn decode_utf8(path: &Path, bytes: Vec<u8>) -> Result<String, Pos> {
    String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        // `valid_up_to` marks the end of the longest valid prefix, so the
        // prefix always decodes; `unwrap_or_default` only keeps the type.
        let valid = std::str::from_utf8(valid).unwrap_or_default();
        let line = valid.matches('\n').count() + 1;
        let column = valid.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Pos::new(path, line, column)
    })
}

/// The longest valid UTF-8 prefix of `bytes`, for showing the lines before
/// a byte that is not UTF-8.
pub fn valid_prefix(bytes: &[u8]) -> &str {
    match std::str::from_utf8(bytes) {
        Ok(s) => s,
        // as in `decode_utf8`: the prefix up to `valid_up_to` is valid
        Err(e) => std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or_default(),
    }
}

/// Write `bytes` to `path` atomically: a temporary file in the same folder,
/// then a rename, so that a failure never leaves a half-written output.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    // Every failure after the temporary file may exist (a short write, a
    // full disk, a failed rename) removes it, so that no `.tmp` is left.
    std::fs::write(&tmp, bytes)
        .and_then(|()| std::fs::rename(&tmp, path))
        .inspect_err(|_| {
            let _ = std::fs::remove_file(&tmp);
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_atomic_leaves_no_temporary_file_when_it_fails() {
        let dir = std::env::temp_dir().join(format!("seda-write-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // the rename fails: the target is a non-empty directory
        let target = dir.join("out");
        std::fs::create_dir_all(target.join("inside")).unwrap();
        assert!(write_atomic(&target, b"data").is_err());
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(left, vec!["out".to_string()], "left behind: {left:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn decode_utf8_says_where_the_first_bad_byte_is() {
        let p = Path::new("f.yaml");
        assert_eq!(decode_utf8(p, b"ab\n".to_vec()).unwrap(), "ab\n");
        let e = decode_utf8(p, b"ab\nc\xc3\xa9d\xff".to_vec()).unwrap_err();
        assert_eq!((e.line, e.column), (2, 4));
        let e = decode_utf8(p, b"\xfe".to_vec()).unwrap_err();
        assert_eq!((e.line, e.column), (1, 1));
        assert_eq!(valid_prefix(b"ab\xffc"), "ab");
    }

    #[test]
    fn suggestions_find_typos() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(nearest("thetad", ["theta_d", "z", "zd"]), Some("theta_d"));
        assert_eq!(nearest("qqqqq", ["z", "zd"]), None);
    }
}

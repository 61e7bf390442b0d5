//! The one place where a failure's kind decides seda's exit code.
//!
//! Every library error type implements [`Classify`]; the CLI maps the
//! [`ErrorKind`] to the process exit code with [`ErrorKind::exit_code`] and
//! nowhere else. Positions and hints travel as data
//! ([`crate::source::Diagnostic`]), not inside formatted strings.

/// What kind of failure an error is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// The input (a file, a flag, a value) is wrong: the user must change it.
    /// Exit code 2.
    Input,
    /// The input was valid but the computation failed (a run diverged, a
    /// non-linear loop found no solution, a fit did not converge). Exit code 1.
    Failed,
}

impl ErrorKind {
    /// The process exit code for this kind: 2 for bad input, 1 for a
    /// computation that failed.
    pub fn exit_code(self) -> u8 {
        match self {
            ErrorKind::Input => 2,
            ErrorKind::Failed => 1,
        }
    }
}

/// Implemented by every library error type: says which [`ErrorKind`] it is.
pub trait Classify {
    /// The kind of this error, which decides the exit code.
    fn kind(&self) -> ErrorKind;
}

//! MATLAB v5 `.mat` records (saved with `-v6` or `-v7`, compressed or
//! not), read with the `matfile` crate: one numeric vector per channel,
//! top-level or as a field of a top-level struct (`data.z`), the time a
//! vector named `t` or `time` (or `--map t=VAR`). Vectors of another length
//! than the time's and matrices are left out. v7.3 files (HDF5) and v4
//! files are refused with the fix: save with `-v7` or `-v6`.

use super::{Format, RecordError, Source, csv::Table};
use crate::source::Diagnostic;
use std::path::Path;

fn invalid(path: &Path, msg: String, help: &str) -> RecordError {
    RecordError::Invalid(Box::new(
        Diagnostic::error(None, format!("{}: {msg}", path.display())).with_help(help),
    ))
}

const RESAVE: &str =
    "save it in MATLAB with `save(file, '-v7')` (or '-v6'); seda reads MATLAB v5 .mat files";

/// A numeric vector's values as f64; `None` for complex data.
fn values(d: &matfile::NumericData) -> Option<Vec<f64>> {
    use matfile::NumericData as N;
    macro_rules! conv {
        ($r:expr, $i:expr) => {
            if $i.is_some() {
                None
            } else {
                Some($r.iter().map(|&x| x as f64).collect())
            }
        };
    }
    match d {
        N::Double { real, imag } => conv!(real, imag),
        N::Single { real, imag } => conv!(real, imag),
        N::Int8 { real, imag } => conv!(real, imag),
        N::UInt8 { real, imag } => conv!(real, imag),
        N::Int16 { real, imag } => conv!(real, imag),
        N::UInt16 { real, imag } => conv!(real, imag),
        N::Int32 { real, imag } => conv!(real, imag),
        N::UInt32 { real, imag } => conv!(real, imag),
        N::Int64 { real, imag } => conv!(real, imag),
        N::UInt64 { real, imag } => conv!(real, imag),
    }
}

/// Read a `.mat` file into a [`Table`] whose columns are the vectors of the
/// time's length (`time`: the `--map t=` variable, else `t` or `time`).
pub(crate) fn parse(path: &Path, bytes: &[u8], time: Option<&str>) -> Result<Table, RecordError> {
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(116)]);
    if head.contains("MATLAB 7.3") || bytes.get(512..520) == Some(b"\x89HDF\r\n\x1a\n") {
        return Err(invalid(
            path,
            "a MATLAB v7.3 (HDF5) .mat file, which seda cannot read".into(),
            RESAVE,
        ));
    }
    if !head.starts_with("MATLAB 5.0 MAT-file") || bytes.len() < 128 {
        return Err(invalid(
            path,
            "not a MATLAB v5 .mat file (no `MATLAB 5.0 MAT-file` header: a v4 file, or not MATLAB's)".into(),
            RESAVE,
        ));
    }
    let file = matfile::MatFile::parse(bytes)
        .map_err(|e| invalid(path, format!("cannot read the .mat file: {e}"), RESAVE))?;
    let mut vars: Vec<(String, String, Vec<f64>)> = Vec::new();
    for a in file.arrays() {
        let size = a.size();
        let is_vector = size.iter().filter(|&&d| d != 1).count() <= 1;
        if !is_vector {
            continue;
        }
        if let Some(v) = values(a.data()) {
            vars.push((a.name().to_string(), a.name().to_string(), v));
        }
    }
    for (name, header, v) in super::matstruct::fields(bytes) {
        let name = if vars.iter().any(|(n, _, _)| *n == name) {
            header.clone()
        } else {
            name
        };
        if !vars.iter().any(|(n, _, _)| *n == name) {
            vars.push((name, header, v));
        }
    }
    let names: Vec<&str> = vars.iter().map(|(_, h, _)| h.as_str()).collect();
    let it = match time {
        Some(t) => vars
            .iter()
            .position(|(n, h, _)| n == t || h == t)
            .ok_or_else(|| {
                invalid(
                    path,
                    format!(
                        "--map t={t}: the file has no numeric vector `{t}` (its vectors: {})",
                        names.join(", ")
                    ),
                    "map the time to one of the file's variables",
                )
            })?,
        None => vars
            .iter()
            .position(|(n, _, _)| n == "t" || n.eq_ignore_ascii_case("time"))
            .ok_or_else(|| {
                invalid(
                    path,
                    format!(
                        "no time variable: no vector is named `t` or `time` (its vectors: {})",
                        names.join(", ")
                    ),
                    "name the time vector `t` or `time`, or choose it: --map t=<variable>",
                )
            })?,
    };
    let n = vars[it].2.len();
    let kept: Vec<(String, String, Vec<f64>)> =
        vars.into_iter().filter(|(_, _, v)| v.len() == n).collect();
    if let Some((_, name, v)) = kept
        .iter()
        .find(|(_, _, v)| v.iter().any(|x| !x.is_finite()))
    {
        let i = v.iter().position(|x| !x.is_finite()).unwrap_or(0);
        return Err(invalid(
            path,
            format!("non-finite value {} at {name}({})", v[i], i + 1),
            "remove or repair the sample",
        ));
    }
    let k = kept.len();
    Ok(Table {
        names: kept.iter().map(|(n, _, _)| n.clone()).collect(),
        headers: kept.iter().map(|(_, h, _)| h.clone()).collect(),
        units: vec![None; k],
        unit_at: vec![None; k],
        name_at: vec![(0, 0); k],
        rows: (1..=n).collect(),
        cells: vec![0; n * k],
        columns: kept.into_iter().map(|(_, _, v)| v).collect(),
        format: Format {
            source: Source::Mat,
            delimiter: None,
            decimal_comma: false,
            header_line: 0,
            preamble: 0,
            units_row: None,
            notes: Vec::new(),
        },
    })
}

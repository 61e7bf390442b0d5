//! Recordings (model-test records and traces) as CSV.
//!
//! Format: `#` comment lines and blank lines anywhere; a header row whose
//! first column is `t` or `time` (s); then one row per sample. Other columns are named
//! like the diagram's recorder channels (`z` in m, `theta` in rad). Time
//! must increase strictly; sampling may be irregular. Entry point:
//! [`Record::load`].
//!
//! Owns reading a record ([`Record`]), choosing and trimming the channels a
//! fit or a decay analysis uses ([`Selection`] → [`Trimmed`], with unit
//! conversion deg/mm/cm → rad/m and the release of a free decay), and, in
//! [`signal`], the noise and quantisation estimates of a channel. No paper
//! equations; the records are Hallberg's free-decay tests and the like.

pub mod signal;
pub mod window;

use crate::source::{Diagnostic, Pos};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a record cannot be used (always bad input, exit 2).
#[derive(Debug, Error)]
pub enum RecordError {
    /// The file cannot be read (missing, unreadable).
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The record's path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The content is wrong (bad header, a cell that is not a finite
    /// number, time not increasing, a missing channel…), with its position
    /// and a hint.
    #[error("{0}")]
    Invalid(Box<Diagnostic>),
}

impl crate::error::Classify for RecordError {
    /// Every record error is bad input.
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}

/// A recording: sample times and named columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// The file it was read from (for positions in errors).
    pub path: PathBuf,
    /// Sample times (s), strictly increasing.
    pub t: Vec<f64>,
    /// Column names from the header row, the time column excluded.
    pub names: Vec<String>,
    /// `columns[c][i]`: column c at sample i.
    pub columns: Vec<Vec<f64>>,
}

impl Record {
    /// Read and parse a CSV record (format in the module header).
    ///
    /// # Errors
    /// [`RecordError::Io`] if the file cannot be read, otherwise as
    /// [`Record::parse`].
    pub fn load(path: &Path) -> Result<Record, RecordError> {
        let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let text = crate::source::decode_utf8(path, bytes).map_err(|pos| {
            RecordError::Invalid(Box::new(
                Diagnostic::error(Some(pos), "the record is not UTF-8 text")
                    .with_help("save the record as UTF-8 (or ASCII) CSV"),
            ))
        })?;
        Record::parse(path, &text)
    }

    /// Parse the text of a CSV record; `path` is only used in positions.
    ///
    /// # Errors
    /// [`RecordError::Invalid`] at the offending line and column: no header
    /// or a first column not `t`/`time`, a nameless or repeated column, a
    /// row with the wrong number of
    /// cells, a cell that is not a finite number, time not strictly
    /// increasing, no data rows.
    pub fn parse(path: &Path, text: &str) -> Result<Record, RecordError> {
        let err = |line: usize, col: usize, msg: String, help: &str| {
            RecordError::Invalid(Box::new(
                Diagnostic::error(Some(Pos::new(path, line, col)), msg).with_help(help),
            ))
        };
        let mut names: Option<Vec<String>> = None;
        let mut t = Vec::new();
        let mut columns: Vec<Vec<f64>> = Vec::new();
        for (ln, raw) in text.lines().enumerate() {
            let line_no = ln + 1;
            let line = raw.trim_end_matches('\r');
            if line.trim().is_empty() || line.trim_start().starts_with('#') {
                continue;
            }
            // Cells with their 1-based starting columns.
            let mut cells: Vec<(usize, &str)> = Vec::new();
            let mut start = 0;
            for (i, ch) in line
                .char_indices()
                .chain(std::iter::once((line.len(), ',')))
            {
                if ch == ',' {
                    let cell = &line[start..i];
                    let lead = cell.len() - cell.trim_start().len();
                    cells.push((line[..start + lead].chars().count() + 1, cell.trim()));
                    start = i + 1;
                }
            }
            match &names {
                None => {
                    let hdr: Vec<String> = cells
                        .iter()
                        .map(|(_, c)| c.trim_matches('"').to_string())
                        .collect();
                    if !hdr[0].eq_ignore_ascii_case("t") && !hdr[0].eq_ignore_ascii_case("time") {
                        return Err(err(
                            line_no,
                            cells[0].0,
                            format!(
                                "the first column must be `t` or `time` (time in s), found `{}`",
                                hdr[0]
                            ),
                            "put a header row `t,z,theta` (names as the diagram's recorder channels) before the data",
                        ));
                    }
                    for (j, h) in hdr.iter().enumerate() {
                        if h.is_empty() {
                            return Err(err(
                                line_no,
                                cells[j].0,
                                format!("column {} has no name", j + 1),
                                "name every column in the header row",
                            ));
                        }
                        if hdr[..j].contains(h) {
                            return Err(err(
                                line_no,
                                cells[j].0,
                                format!("column `{h}` appears twice"),
                                "give every column its own name",
                            ));
                        }
                    }
                    columns = vec![Vec::new(); hdr.len() - 1];
                    names = Some(hdr);
                }
                Some(hdr) => {
                    if cells.len() != hdr.len() {
                        let col = cells.last().map(|c| c.0).unwrap_or(1);
                        return Err(err(
                            line_no,
                            col,
                            format!(
                                "{} cells where the header has {} columns",
                                cells.len(),
                                hdr.len()
                            ),
                            "every row needs one value per header column",
                        ));
                    }
                    let mut row = Vec::with_capacity(cells.len());
                    for (j, (col, cell)) in cells.iter().enumerate() {
                        if cell.is_empty() {
                            return Err(err(
                                line_no,
                                *col,
                                format!("empty cell in column `{}`", hdr[j]),
                                "fill in the value, or remove the row",
                            ));
                        }
                        let v: f64 = cell.parse().map_err(|_| {
                            err(
                                line_no,
                                *col,
                                format!("`{cell}` in column `{}` is not a number", hdr[j]),
                                "use plain decimal numbers with `.` as the decimal point",
                            )
                        })?;
                        if !v.is_finite() {
                            return Err(err(
                                line_no,
                                *col,
                                format!("non-finite value `{cell}` in column `{}`", hdr[j]),
                                "remove or repair the sample",
                            ));
                        }
                        row.push(v);
                    }
                    if let Some(&last) = t.last()
                        && row[0] <= last
                    {
                        return Err(err(
                            line_no,
                            cells[0].0,
                            format!(
                                "time {} s does not increase (previous sample at {last} s)",
                                row[0]
                            ),
                            "sort the rows by time and remove repeated samples",
                        ));
                    }
                    t.push(row[0]);
                    for (c, v) in columns.iter_mut().zip(&row[1..]) {
                        c.push(*v);
                    }
                }
            }
        }
        let Some(mut names) = names else {
            return Err(err(
                1,
                1,
                "the file has no header row".into(),
                "start with a header row such as `t,z,theta`",
            ));
        };
        if t.is_empty() {
            return Err(err(
                text.lines().count().max(1),
                1,
                "the file has a header but no samples".into(),
                "add data rows",
            ));
        }
        names.remove(0);
        Ok(Record {
            path: path.to_path_buf(),
            t,
            names,
            columns,
        })
    }

    /// The values of the column named `name` (record units, untrimmed);
    /// `None` if the record has no such column.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }
}

/// Where a fitted part of a record starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// At this time (s).
    Time(f64),
    /// At the release of the decay, found by [`window::find`]: the end of a
    /// hold plateau or of a heel-up by hand, or the record's start when it
    /// starts free.
    Release,
}

/// How to read channels out of a record.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Selection {
    /// (diagram channel, record column) pairs for columns named otherwise.
    pub map: Vec<(String, String)>,
    /// (diagram channel, unit of the column): `deg`, `rad`, `mm`, `cm`, `m`.
    pub units: Vec<(String, String)>,
    /// Trim before this point; `None` keeps the record from its first sample.
    pub from: Option<Start>,
    /// Trim after this time (s).
    pub to: Option<f64>,
    /// Trim after the end of the usable decay found by [`window::find`]
    /// (`--to end`); with `to` too, the earlier of the two.
    pub auto_end: bool,
}

/// One channel of a (trimmed) record, in the diagram's units.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// The diagram's channel name.
    pub name: String,
    /// The record column it came from.
    pub column: String,
    /// Sample times from the start of the trimmed part (s).
    pub t: Vec<f64>,
    /// Values in the diagram's unit (m, rad) after conversion.
    pub v: Vec<f64>,
    /// Noise standard deviation estimated from the record.
    pub noise: f64,
    /// Quantisation step (0 if none found).
    pub quantum: f64,
}

/// The part of a record a fit or a decay analysis uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Trimmed {
    /// The record's path.
    pub path: PathBuf,
    /// Record time of the first sample kept (s).
    pub t0: f64,
    /// The selected channels, in the order asked for.
    pub channels: Vec<Channel>,
}

fn unit_factor(u: &str) -> Option<f64> {
    Some(match u {
        "deg" | "degree" | "degrees" => std::f64::consts::PI / 180.0,
        "rad" | "m" => 1.0,
        "mm" => 1e-3,
        "cm" => 1e-2,
        _ => return None,
    })
}

impl Record {
    /// Pick the columns for `wanted` diagram channels (all that the record
    /// has, when `required` is false), convert units, trim.
    pub fn select(
        &self,
        wanted: &[String],
        required: &[String],
        sel: &Selection,
    ) -> Result<Trimmed, RecordError> {
        let whole = |msg: String, help: &str| {
            RecordError::Invalid(Box::new(
                Diagnostic::error(Some(Pos::new(&self.path, 1, 1)), msg).with_help(help),
            ))
        };
        let column_of = |ch: &str| {
            sel.map
                .iter()
                .find(|(c, _)| c == ch)
                .map(|(_, col)| col.clone())
                .unwrap_or_else(|| ch.to_string())
        };
        for (ch, col) in &sel.map {
            if !wanted.contains(ch) {
                return Err(whole(
                    format!("--map {ch}={col}: the diagram records no channel `{ch}`"),
                    &format!("map one of the diagram's channels: {}", wanted.join(", ")),
                ));
            }
        }
        let mut picked: Vec<(String, String, usize)> = Vec::new();
        for ch in wanted {
            let col = column_of(ch);
            match self.names.iter().position(|n| *n == col) {
                Some(i) => picked.push((ch.clone(), col, i)),
                None if required.contains(ch) => {
                    return Err(whole(
                        format!(
                            "the record has no column `{col}` for channel `{ch}` (its columns: {})",
                            self.names.join(", ")
                        ),
                        &format!("name the column `{ch}` or map it: --map {ch}=<column>"),
                    ));
                }
                None => {}
            }
        }
        if picked.is_empty() {
            return Err(whole(
                format!(
                    "no column of the record is named like a recorder channel of the diagram ({}); its columns are {}",
                    wanted.join(", "),
                    self.names.join(", ")
                ),
                "rename the header or map the columns: --map phi=roll_angle",
            ));
        }
        // Trim.
        let mut i0 = 0;
        let found = if sel.from == Some(Start::Release) || sel.auto_end {
            let cols: Vec<(&str, &[f64])> = picked
                .iter()
                .map(|(_, col, i)| (col.as_str(), self.columns[*i].as_slice()))
                .collect();
            Some(window::find(&self.t, &cols).map_err(|e| {
                whole(
                    format!("cannot find the release and end of the decay: {e}"),
                    "give the times: --from <s> --to <s>",
                )
            })?)
        } else {
            None
        };
        match (sel.from, &found) {
            (Some(Start::Time(t)), _) => i0 = self.t.partition_point(|&x| x < t),
            (Some(Start::Release), Some(w)) => i0 = w.release,
            _ => {}
        }
        let mut i1 = match sel.to {
            Some(t) => self.t.partition_point(|&x| x <= t),
            None => self.t.len(),
        };
        if sel.auto_end
            && let Some(w) = &found
        {
            i1 = i1.min(w.end + 1);
        }
        if i1 <= i0 + 1 {
            return Err(whole(
                format!(
                    "trimming to [{}, {}] s leaves {} samples",
                    self.t.get(i0).copied().unwrap_or(f64::NAN),
                    sel.to.unwrap_or(f64::INFINITY),
                    i1.saturating_sub(i0)
                ),
                "check --from and --to against the record's time span",
            ));
        }
        let t0 = self.t[i0];
        let t: Vec<f64> = self.t[i0..i1].iter().map(|x| x - t0).collect();
        let mut channels = Vec::new();
        for (ch, col, i) in picked {
            let factor = match sel.units.iter().find(|(c, _)| *c == ch) {
                Some((_, u)) => unit_factor(u).ok_or_else(|| {
                    whole(
                        format!("unknown unit `{u}` for channel `{ch}`"),
                        "units: deg, rad, mm, cm, m",
                    )
                })?,
                None => 1.0,
            };
            let v: Vec<f64> = self.columns[i][i0..i1].iter().map(|x| x * factor).collect();
            let q = signal::quantum(&v);
            channels.push(Channel {
                name: ch,
                column: col,
                t: t.clone(),
                noise: signal::noise_sigma(&v),
                quantum: if q.is_finite() { q } else { 0.0 },
                v,
            });
        }
        Ok(Trimmed {
            path: self.path.clone(),
            t0,
            channels,
        })
    }

    /// The usable window ([`window::find`]) of the record's columns for
    /// the `wanted` diagram channels (mapped by `sel`), for reporting what
    /// `--from release` / `--to end` chose; `None` when no column is
    /// picked or no decay is found.
    pub fn window(&self, wanted: &[String], sel: &Selection) -> Option<window::Window> {
        let cols: Vec<(&str, &[f64])> = wanted
            .iter()
            .filter_map(|ch| {
                let col = sel
                    .map
                    .iter()
                    .find(|(c, _)| c == ch)
                    .map(|(_, col)| col.as_str())
                    .unwrap_or(ch.as_str());
                Some((col, self.column(col)?))
            })
            .collect();
        if cols.is_empty() {
            return None;
        }
        window::find(&self.t, &cols).ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_comments_blank_lines_and_irregular_time() {
        let r = Record::parse(
            Path::new("r.csv"),
            "# a comment\n\nt, z ,theta\n0,0.03,0\n0.01,0.029,1e-4\n# mid\n0.025,0.028,2e-4\n",
        )
        .unwrap();
        assert_eq!(r.names, vec!["z", "theta"]);
        assert_eq!(r.t, vec![0.0, 0.01, 0.025]);
        assert_eq!(r.column("theta").unwrap()[2], 2e-4);
    }

    #[test]
    fn bad_cells_are_located() {
        let e = Record::parse(Path::new("r.csv"), "t,z\n0,1\n0.1,abc\n").unwrap_err();
        assert!(e.to_string().starts_with("r.csv:3:5: error:"), "{e}");
        let e = Record::parse(Path::new("r.csv"), "t,z\n0,1\n0,2\n").unwrap_err();
        assert!(e.to_string().contains("r.csv:3:1") && e.to_string().contains("does not increase"));
        let e = Record::parse(Path::new("r.csv"), "t,z\n0,NaN\n").unwrap_err();
        assert!(e.to_string().contains("r.csv:2:3") && e.to_string().contains("non-finite"));
        let e = Record::parse(Path::new("r.csv"), "tt,z\n0,1\n").unwrap_err();
        assert!(e.to_string().contains("r.csv:1:1"));
    }
}

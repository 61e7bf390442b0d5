//! Recordings (model-test records and traces): CSV as laboratories write
//! it, and MATLAB v5 `.mat` files.
//!
//! CSV ([`csv`](self) dialects, detected): comma, semicolon, tab or
//! whitespace delimiters; a decimal comma with `;`, tab or whitespace
//! delimiters; `#` comment lines and blank lines anywhere; free-text lines
//! before the header row; a units row right under the header (`s;mm;deg`);
//! units in column names (`Heave (mm)`, `Time [s]`, `pitch/deg`, `z [m]`,
//! and seda's old `# units:` line). The time column is `t` or `time` (or
//! `--map t=COLUMN`), in s or ms (its unit, or `--unit t=ms`), converted to
//! s. Time must increase strictly; jitter up to 1.5× the median step is
//! kept, gaps up to 4 missing samples are filled by resampling the record
//! linearly onto a uniform grid (noted in [`Format::notes`]), longer gaps
//! are refused. `.mat` files: one variable (or struct field) per channel,
//! time from `t`/`time`. Entry points: [`Record::load`],
//! [`Record::load_with`].
//!
//! Owns reading a record ([`Record`], with what was detected in
//! [`Format`]), choosing and trimming the channels a fit or a decay
//! analysis uses ([`Selection`] → [`Trimmed`], with unit conversion
//! ([`units`]: mm, cm, m, deg, rad, ms, s) into the diagram's channel units,
//! `--scale` gains and the release of a free decay), per-record options
//! ([`spec`]: `flap.csv:from=0.4,unit=theta=deg`), the 10× range check
//! ([`range_warnings`]) and, in [`signal`], the noise and quantisation
//! estimates of a channel. No paper equations; the records are
//! Hallberg's free-decay tests and the like.

mod csv;
mod mat;
mod matstruct;
pub mod signal;
pub mod spec;
pub mod units;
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
    /// Column names from the header row with any unit stripped (`Heave
    /// (mm)` → `Heave`), the time column excluded.
    pub names: Vec<String>,
    /// `columns[c][i]`: column c at sample i, in the unit it was written in.
    pub columns: Vec<Vec<f64>>,
    /// What the file says about each column (parallel to `names`).
    pub info: Vec<ColumnInfo>,
    /// What was detected: dialect, header, units row, time column.
    pub format: Format,
}

/// What a record file says about one of its columns.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnInfo {
    /// The header cell as written (`Heave (mm)`); `--map` accepts it too.
    pub header: String,
    /// The unit written for the column (header cell or units row), if any.
    pub unit: Option<String>,
    /// Where that unit is written.
    pub unit_at: Option<Pos>,
}

/// The delimiter of a CSV record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delimiter {
    /// `,`
    Comma,
    /// `;`
    Semicolon,
    /// a tab
    Tab,
    /// runs of blanks or tabs
    Whitespace,
}

impl Delimiter {
    /// The delimiter character (a blank for [`Delimiter::Whitespace`]).
    pub fn char(self) -> char {
        match self {
            Delimiter::Comma => ',',
            Delimiter::Semicolon => ';',
            Delimiter::Tab => '\t',
            Delimiter::Whitespace => ' ',
        }
    }

    /// How a message names it: `','`, `';'`, `tab`, `whitespace`.
    pub fn describe(self) -> &'static str {
        match self {
            Delimiter::Comma => "','",
            Delimiter::Semicolon => "';'",
            Delimiter::Tab => "tab",
            Delimiter::Whitespace => "whitespace",
        }
    }
}

/// The kind of file a record was read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Delimited text.
    Csv,
    /// A MATLAB v5 (`-v6`/`-v7`) `.mat` file.
    Mat,
}

/// What was detected in a record file, for the one line the CLI prints
/// ([`Record::describe`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Format {
    /// CSV or MAT.
    pub source: Source,
    /// The CSV delimiter (`None` for a `.mat` file).
    pub delimiter: Option<Delimiter>,
    /// Decimal comma (`0,25`) instead of a point.
    pub decimal_comma: bool,
    /// The line of the header row (0 for a `.mat` file).
    pub header_line: usize,
    /// Free-text lines before the header row that were skipped (`#`
    /// comments not counted).
    pub preamble: usize,
    /// The line of the units row, if there is one.
    pub units_row: Option<usize>,
    /// What was done on reading: the time column and its unit
    /// (`t in ms → s`), resampling onto a uniform grid.
    pub notes: Vec<String>,
}

impl Record {
    /// Read a record (CSV, or `.mat` by its extension or content) with the
    /// time column `t` or `time` in s (format in the module header).
    ///
    /// # Errors
    /// [`RecordError::Io`] if the file cannot be read, otherwise as
    /// [`Record::parse`].
    pub fn load(path: &Path) -> Result<Record, RecordError> {
        Record::load_with(path, &Selection::default())
    }

    /// Read a record with the time column and unit `sel` names (`--map
    /// t=COLUMN`, `--unit t=ms`); `sel.from`/`sel.to` (times) limit where a
    /// gap in the sampling refuses the record.
    ///
    /// # Errors
    /// [`RecordError::Io`] if the file cannot be read; [`RecordError::Invalid`]
    /// with the position for everything [`Record::parse`] refuses, an
    /// unreadable or v7.3 `.mat` file, a missing time column.
    pub fn load_with(path: &Path, sel: &Selection) -> Result<Record, RecordError> {
        let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let is_mat = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mat"))
            || bytes.starts_with(b"MATLAB");
        if is_mat {
            let time = sel
                .map
                .iter()
                .rev()
                .find(|(c, _)| c == "t")
                .map(|(_, v)| v.as_str());
            let table = mat::parse(path, &bytes, time)?;
            return Record::from_table(path, table, sel);
        }
        let text = match String::from_utf8(bytes) {
            Ok(s) => s,
            // DAQ exports in Latin-1 / Windows-1252 (`°`, `µ`): read byte by byte
            Err(e) if e.as_bytes().iter().all(|&b| b != 0) => {
                e.as_bytes().iter().map(|&b| b as char).collect()
            }
            Err(e) => {
                let pos = crate::source::decode_utf8(path, e.into_bytes())
                    .err()
                    .unwrap_or_else(|| Pos::new(path, 1, 1));
                return Err(RecordError::Invalid(Box::new(
                    Diagnostic::error(Some(pos), "the record is not text (nor a .mat file)")
                        .with_help(
                            "save the record as CSV text, or as a MATLAB .mat file with -v7 or -v6",
                        ),
                )));
            }
        };
        Record::parse_with(path, &text, sel)
    }

    /// Parse the text of a CSV record with the time column `t` or `time`;
    /// `path` is only used in positions.
    ///
    /// # Errors
    /// [`RecordError::Invalid`] at the offending line and column: no header,
    /// no time column, a nameless or repeated column, a row with the wrong
    /// number of cells, a cell that is not a finite number, time not
    /// strictly increasing, a gap in the sampling, no data rows. Messages on
    /// cells name the delimiter and decimal mark seen.
    pub fn parse(path: &Path, text: &str) -> Result<Record, RecordError> {
        Record::parse_with(path, text, &Selection::default())
    }

    /// [`Record::parse`] with the time column and unit from `sel` (as
    /// [`Record::load_with`]).
    ///
    /// # Errors
    /// As [`Record::parse`], and an unknown or non-time unit for `t`.
    pub fn parse_with(path: &Path, text: &str, sel: &Selection) -> Result<Record, RecordError> {
        let table = csv::parse(path, text)?;
        Record::from_table(path, table, sel)
    }

    /// Choose the time column, convert it to s, check the sampling.
    fn from_table(
        path: &Path,
        mut table: csv::Table,
        sel: &Selection,
    ) -> Result<Record, RecordError> {
        let at = |(l, c): (usize, usize)| Some(Pos::new(path, l, c));
        let invalid = |pos: Option<Pos>, msg: String, help: String| {
            RecordError::Invalid(Box::new(Diagnostic::error(pos, msg).with_help(help)))
        };
        let header_pos = || {
            if table.format.header_line > 0 {
                Some(Pos::new(path, table.format.header_line, 1))
            } else {
                None
            }
        };
        let find = |name: &str| {
            table
                .names
                .iter()
                .position(|n| n == name)
                .or_else(|| table.headers.iter().position(|h| h == name))
        };
        let mapped = sel.map.iter().rev().find(|(c, _)| c == "t");
        let it = match mapped {
            Some((_, col)) => find(col).ok_or_else(|| {
                invalid(
                    header_pos(),
                    format!(
                        "{}: --map t={col}: the record has no column `{col}` (its columns: {})",
                        path.display(),
                        table.headers.join(", ")
                    ),
                    "map the time to one of the record's columns, by its name with or without its unit".into(),
                )
            })?,
            None => table
                .names
                .iter()
                .position(|n| n.eq_ignore_ascii_case("t") || n.eq_ignore_ascii_case("time"))
                .ok_or_else(|| {
                    invalid(
                        header_pos().or_else(|| Some(Pos::new(path, 1, 1))),
                        format!(
                            "no time column: no column is named `t` or `time` (the columns: {})",
                            table.headers.join(", ")
                        ),
                        "name the time column `t` or `time`, or choose it: --map t=<column>".into(),
                    )
                })?,
        };
        // the time unit: --unit t=…, else the file's, else s
        let given = sel.units.iter().rev().find(|(c, _)| c == "t");
        let (unit, unit_pos, written) = match given {
            Some((_, u)) => (units::parse(u), None, u.clone()),
            None => match &table.units[it] {
                Some(u) => (units::parse(u), table.unit_at[it], u.clone()),
                None => (units::parse("s"), None, "s".into()),
            },
        };
        let where_ = |msg: &str| match given {
            Some((_, u)) => format!("{}: --unit t={u}: {msg}", path.display()),
            None => msg.to_string(),
        };
        let unit = match unit {
            Some(u) if u.dimension == units::Dimension::Time => u,
            Some(u) => {
                return Err(invalid(
                    unit_pos.and_then(at),
                    where_(&format!(
                        "the time column `{}` is in {} ({}), not a time",
                        table.names[it],
                        u.name,
                        u.dimension.words()
                    )),
                    "give the time in s or ms: --unit t=ms, or choose the time column: --map t=<column>".into(),
                ));
            }
            None => {
                return Err(invalid(
                    unit_pos.and_then(at),
                    where_(&format!(
                        "unknown unit `{written}` for the time column `{}`",
                        table.names[it]
                    )),
                    format!("known units: {}", units::KNOWN),
                ));
            }
        };
        let mut notes = Vec::new();
        if !table.names[it].eq_ignore_ascii_case("t")
            && !table.names[it].eq_ignore_ascii_case("time")
        {
            notes.push(format!("time from column `{}`", table.headers[it]));
        }
        let mut t = std::mem::take(&mut table.columns[it]);
        if unit.to_si != 1.0 {
            for x in &mut t {
                *x *= unit.to_si;
            }
            notes.push(format!("t in {} → s", unit.name));
        }
        let mut columns = std::mem::take(&mut table.columns);
        columns.remove(it);
        // sampling: increasing; small jitter kept; gaps filled or refused
        let window = (
            match sel.from {
                Some(Start::Time(a)) => a,
                _ => f64::NEG_INFINITY,
            },
            sel.to.unwrap_or(f64::INFINITY),
        );
        if t.is_empty() {
            return Err(invalid(
                header_pos(),
                "the file has a header but no samples".into(),
                "add data rows".into(),
            ));
        }
        let is_mat = table.format.source == Source::Mat;
        // where sample i of the time is: line:column, or `t(i)` in a .mat
        let sample = |i: usize| -> (Option<Pos>, String) {
            if is_mat {
                (
                    None,
                    format!("{}: {}({}): ", path.display(), table.headers[it], i + 1),
                )
            } else {
                (at(table.at(i, it)), String::new())
            }
        };
        for i in 1..t.len() {
            if t[i] <= t[i - 1] {
                let (pos, prefix) = sample(i);
                return Err(invalid(
                    pos,
                    format!(
                        "{prefix}time {} s does not increase (previous sample at {} s)",
                        t[i],
                        t[i - 1]
                    ),
                    "sort the rows by time and remove repeated samples".into(),
                ));
            }
        }
        let dts: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        if dts.len() >= 2 {
            let h = signal::median(&dts);
            let mut filled = Vec::new();
            for (i, &dt) in dts.iter().enumerate() {
                if dt <= MAX_JITTER * h {
                    continue;
                }
                // a sample is missing inside the part used
                let inside = t[i] + h <= window.1 && t[i + 1] - h >= window.0;
                if dt > MAX_GAP * h && inside {
                    let (pos, prefix) = sample(i + 1);
                    return Err(invalid(
                        pos,
                        format!(
                            "{prefix}a gap in the sampling: {dt:.6} s from t = {} s to {} s, where the record's step is {h:.6} s ({} samples missing)",
                            t[i],
                            t[i + 1],
                            (dt / h).round() as i64 - 1
                        ),
                        format!(
                            "seda fills gaps of up to {} missing samples by linear interpolation; cut the record at the gap (--from/--to, or split the file)",
                            MAX_GAP as usize - 1
                        ),
                    ));
                }
                filled.push((i, dt));
            }
            if !filled.is_empty() {
                let (iw, dw) = filled
                    .iter()
                    .copied()
                    .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
                let steps = ((t[t.len() - 1] - t[0]) / h + 1e-9).floor() as usize;
                let grid: Vec<f64> = (0..=steps).map(|k| t[0] + k as f64 * h).collect();
                for c in &mut columns {
                    *c = linear(&t, c, &grid);
                }
                notes.push(format!(
                    "resampled linearly onto a uniform {} s grid: {} gap{} filled, the longest {dw:.6} s after t = {} s ({} {})",
                    sig(h, 6),
                    filled.len(),
                    if filled.len() == 1 { "" } else { "s" },
                    t[iw],
                    if is_mat { "sample" } else { "line" },
                    table.rows[iw]
                ));
                t = grid;
            }
        }
        let mut names = table.names.clone();
        names.remove(it);
        let mut info: Vec<ColumnInfo> = (0..table.names.len())
            .map(|j| ColumnInfo {
                header: table.headers[j].clone(),
                unit: table.units[j].clone(),
                unit_at: table.unit_at[j].and_then(at),
            })
            .collect();
        info.remove(it);
        table.format.notes = notes;
        Ok(Record {
            path: path.to_path_buf(),
            t,
            names,
            columns,
            info,
            format: table.format,
        })
    }
    /// The unit written for each column (parallel to `names`; `None` where
    /// the file names none).
    pub fn units(&self) -> Vec<Option<String>> {
        self.info.iter().map(|c| c.unit.clone()).collect()
    }

    /// The values of the column named `name` (record units, untrimmed);
    /// `None` if the record has no such column.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.index_of(name).map(|i| self.columns[i].as_slice())
    }

    /// The index of the column `name`: by its name, or by its header cell
    /// as written (`Heave (mm)`).
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names
            .iter()
            .position(|n| n == name)
            .or_else(|| self.info.iter().position(|c| c.header == name))
    }

    /// One line on what was detected and converted, e.g. `test1.csv: ';'
    /// delimited, decimal comma, units row; t in ms → s; theta in deg →
    /// rad` (the channel conversions `sel` makes for `wanted`); `None` for
    /// a plain comma-delimited CSV read as it is.
    pub fn describe(&self, wanted: &[String], sel: &Selection) -> Option<String> {
        let f = &self.format;
        let mut parts = Vec::new();
        match f.source {
            Source::Mat => parts.push("MATLAB v5 .mat".to_string()),
            Source::Csv => {
                if let Some(d) = f.delimiter
                    && d != Delimiter::Comma
                {
                    parts.push(format!("{} delimited", d.describe()));
                }
            }
        }
        if f.decimal_comma {
            parts.push("decimal comma".into());
        }
        if f.preamble > 0 {
            parts.push(format!(
                "{} preamble line{} skipped, header on line {}",
                f.preamble,
                if f.preamble == 1 { "" } else { "s" },
                f.header_line
            ));
        }
        if f.units_row.is_some() {
            parts.push("units row".into());
        }
        let mut conv = f.notes.clone();
        for ch in wanted {
            let col = sel.column_of(ch);
            if let Some(i) = self.index_of(&col)
                && let Ok(c) = self.conversion(ch, i, sel)
            {
                if col != *ch {
                    conv.push(format!("{ch} from `{col}`"));
                }
                if let (Some(from), to) = (c.from, c.to)
                    && from != to
                {
                    conv.push(format!("{ch} in {from} → {to}"));
                }
                if c.gain != 1.0 {
                    conv.push(format!("{ch} × {}", c.gain));
                }
            }
        }
        if parts.is_empty() && conv.is_empty() {
            return None;
        }
        let mut s = format!("{}: ", self.path.display());
        if parts.is_empty() {
            s.push_str("comma delimited");
        } else {
            s.push_str(&parts.join(", "));
        }
        if !conv.is_empty() {
            s.push_str("; ");
            s.push_str(&conv.join("; "));
        }
        Some(s)
    }
}

/// Steps up to this many times the median are sampling jitter, kept as
/// they are.
const MAX_JITTER: f64 = 1.5;
/// Gaps up to this many times the median step (4 samples missing) are
/// filled by linear resampling; longer ones refuse the record.
const MAX_GAP: f64 = 5.5;

/// `v(t)` at `at` by linear interpolation (`t` increasing, `at` within it).
fn linear(t: &[f64], v: &[f64], at: &[f64]) -> Vec<f64> {
    let mut j = 0;
    at.iter()
        .map(|&x| {
            while j + 2 < t.len() && t[j + 1] < x {
                j += 1;
            }
            let (t0, t1) = (t[j], t[j + 1]);
            let w = ((x - t0) / (t1 - t0)).clamp(0.0, 1.0);
            v[j] + w * (v[j + 1] - v[j])
        })
        .collect()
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

impl Start {
    /// `release` or a finite time in s; `None` otherwise.
    pub fn parse(s: &str) -> Option<Start> {
        match s.trim() {
            "release" => Some(Start::Release),
            x => x
                .parse::<f64>()
                .ok()
                .filter(|t| t.is_finite())
                .map(Start::Time),
        }
    }
}

/// How to read channels out of a record.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Selection {
    /// (diagram channel, record column) pairs for columns named otherwise;
    /// `t` chooses the time column.
    pub map: Vec<(String, String)>,
    /// (diagram channel, unit of the column), overriding the unit the file
    /// writes: `deg`, `rad`, `mm`, `cm`, `m` (and `s`, `ms` for `t`).
    pub units: Vec<(String, String)>,
    /// Trim before this point; `None` keeps the record from its first sample.
    pub from: Option<Start>,
    /// Trim after this time (s).
    pub to: Option<f64>,
    /// (diagram channel, factor): a gain and sign the column's values are
    /// multiplied by, on top of the unit conversion (`z=-1` flips heave).
    pub scale: Vec<(String, f64)>,
    /// (diagram channel, its unit in the diagram): what values are
    /// converted to; a channel not listed, or with a unit seda does not
    /// know, gets the SI unit (m, rad).
    pub channel_units: Vec<(String, String)>,
    /// Trim after the end of the usable decay found by [`window::find`]
    /// (`--to end`); with `to` too, the earlier of the two.
    pub auto_end: bool,
}

impl Selection {
    /// The record column a diagram channel is read from (`--map`, else its
    /// own name).
    pub fn column_of(&self, ch: &str) -> String {
        self.map
            .iter()
            .rev()
            .find(|(c, _)| c == ch)
            .map(|(_, col)| col.clone())
            .unwrap_or_else(|| ch.to_string())
    }

    /// These settings with `o`'s on top: a channel's map, unit or scale in
    /// `o` replaces this one's, `o.from`/`o.to` replace `from`/`to`.
    pub fn with(&self, o: &spec::Overrides) -> Selection {
        fn merge<T: Clone>(base: &[(String, T)], over: &[(String, T)]) -> Vec<(String, T)> {
            let mut out: Vec<(String, T)> = base
                .iter()
                .filter(|(c, _)| !over.iter().any(|(d, _)| d == c))
                .cloned()
                .collect();
            out.extend(over.iter().cloned());
            out
        }
        Selection {
            map: merge(&self.map, &o.map),
            units: merge(&self.units, &o.units),
            from: o.from.or(self.from),
            to: o.to.or(self.to),
            scale: merge(&self.scale, &o.scale),
            channel_units: self.channel_units.clone(),
            auto_end: self.auto_end,
        }
    }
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

/// How a column's values become a channel's: `value · factor`.
#[derive(Debug, Clone, PartialEq)]
pub struct Conversion {
    /// The column's unit (`--unit`, else the file's), canonical spelling.
    pub from: Option<&'static str>,
    /// The unit converted to (the diagram channel's, else SI).
    pub to: &'static str,
    /// The dimension of both, when a unit is known.
    pub dimension: Option<units::Dimension>,
    /// `--scale`'s gain (1 when none).
    pub gain: f64,
    /// Unit factor × gain.
    pub factor: f64,
}

impl Record {
    /// How column `i` becomes diagram channel `ch` under `sel`: the unit
    /// given by `--unit` (or the file), into the channel's unit, times the
    /// `--scale` gain.
    ///
    /// # Errors
    /// An unknown unit (at the header cell, or naming the `--unit` flag),
    /// a unit of another dimension than the channel's.
    pub fn conversion(
        &self,
        ch: &str,
        i: usize,
        sel: &Selection,
    ) -> Result<Conversion, RecordError> {
        let invalid = |pos: Option<Pos>, msg: String, help: String| {
            RecordError::Invalid(Box::new(Diagnostic::error(pos, msg).with_help(help)))
        };
        let given = sel.units.iter().rev().find(|(c, _)| c == ch);
        let (written, pos) = match given {
            Some((_, u)) => (Some(u.clone()), None),
            None => (self.info[i].unit.clone(), self.info[i].unit_at.clone()),
        };
        let place = |msg: String| match given {
            Some((_, u)) => format!("{}: --unit {ch}={u}: {msg}", self.path.display()),
            None => msg,
        };
        let gain = sel
            .scale
            .iter()
            .rev()
            .find(|(c, _)| c == ch)
            .map(|(_, g)| *g)
            .unwrap_or(1.0);
        let declared = sel
            .channel_units
            .iter()
            .find(|(c, _)| c == ch)
            .map(|(_, u)| u.as_str());
        // A unit seda has no table for (m/s, kp, kp m, …) is accepted when
        // it is the diagram channel's own (no conversion), or a rate of a
        // known unit over the channel's denominator (mm/s into m/s).
        if let Some(w) = &written
            && units::parse(w).is_none()
            && !(given.is_none() && units::is_none(w))
            && let Some(d) = declared
            && let Some(factor) = units::same_or_rate(w, d)
        {
            return Ok(Conversion {
                from: None,
                to: "",
                dimension: None,
                gain,
                factor: factor * gain,
            });
        }
        let from = match &written {
            None => None,
            Some(w) if given.is_none() && units::is_none(w) => None,
            Some(w) => Some(units::parse(w).ok_or_else(|| {
                invalid(
                    pos.clone(),
                    place(format!(
                        "unknown unit `{w}` for column `{}` (channel `{ch}`)",
                        self.names[i]
                    )),
                    format!(
                        "known units: {}; give the right one with --unit {ch}=<unit>",
                        units::KNOWN
                    ),
                )
            })?),
        };
        let target = sel
            .channel_units
            .iter()
            .find(|(c, _)| c == ch)
            .and_then(|(_, u)| units::parse(u));
        let (to, unit_factor, dimension) = match (from, target) {
            (None, Some(t)) => (t.name, 1.0, Some(t.dimension)),
            (None, None) => ("", 1.0, None),
            (Some(f), Some(t)) if f.dimension == t.dimension => {
                (t.name, f.to_si / t.to_si, Some(t.dimension))
            }
            (Some(f), Some(t)) => {
                return Err(invalid(
                    pos,
                    place(format!(
                        "column `{}` is in {} ({}) but the diagram's channel `{ch}` is in {} ({})",
                        self.names[i],
                        f.name,
                        f.dimension.words(),
                        t.name,
                        t.dimension.words()
                    )),
                    format!(
                        "give the column's unit: --unit {ch}=<unit>, or map {ch} to another column"
                    ),
                ));
            }
            (Some(f), None) => (f.dimension.si(), f.to_si, Some(f.dimension)),
        };
        Ok(Conversion {
            from: from.map(|f| f.name),
            to,
            dimension,
            gain,
            factor: unit_factor * gain,
        })
    }

    /// Pick the columns for `wanted` diagram channels (all that the record
    /// has, when `required` is false), convert units, trim.
    ///
    /// # Errors
    /// A `--map` to a channel the diagram does not record, a required
    /// column missing, no column at all, a unit as [`Record::conversion`]
    /// refuses it, a trim that leaves fewer than 2 samples, no release.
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
        for (ch, col) in &sel.map {
            if ch != "t" && !wanted.contains(ch) {
                return Err(whole(
                    format!("--map {ch}={col}: the diagram records no channel `{ch}`"),
                    &format!("map one of the diagram's channels: {}", wanted.join(", ")),
                ));
            }
        }
        let mut picked: Vec<(String, String, usize)> = Vec::new();
        for ch in wanted {
            let col = sel.column_of(ch);
            match self.index_of(&col) {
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
        let conversions = picked
            .iter()
            .map(|(ch, _, i)| self.conversion(ch, *i, sel))
            .collect::<Result<Vec<_>, _>>()?;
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
        for ((ch, col, i), conv) in picked.into_iter().zip(conversions) {
            let factor = conv.factor;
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

/// Warnings for channels whose values exceed their diagram channel's
/// declared range `max` (the block's `max:`) ten times, with the likely
/// fix: `flap.csv: theta reaches 16.2 but the diagram declares max 0.2: is
/// it in degrees? --unit theta=deg`. `sel` is what the record was read
/// with (an angle already converted from degrees gets no degree hint).
pub fn range_warnings(
    rec: &Record,
    trimmed: &Trimmed,
    max: &[(String, f64)],
    sel: &Selection,
) -> Vec<String> {
    let mut out = Vec::new();
    for ch in &trimmed.channels {
        let Some(&(_, m)) = max.iter().find(|(c, _)| *c == ch.name) else {
            continue;
        };
        if !(m.is_finite() && m > 0.0) {
            continue;
        }
        let peak = ch.v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        if peak <= 10.0 * m {
            continue;
        }
        let conv = rec
            .index_of(&ch.column)
            .and_then(|i| rec.conversion(&ch.name, i, sel).ok());
        let (from, dim) = conv
            .as_ref()
            .map(|c| (c.from, c.dimension))
            .unwrap_or((None, None));
        let fits = |f: f64| peak * f <= 10.0 * m;
        let hint = match (dim, from) {
            (Some(units::Dimension::Angle) | None, None | Some("rad"))
                if fits(std::f64::consts::PI / 180.0) && is_angle_name(&ch.name, dim) =>
            {
                format!("is it in degrees? --unit {}=deg", ch.name)
            }
            (Some(units::Dimension::Length) | None, None | Some("m")) if fits(1e-3) => {
                format!("is it in millimetres? --unit {}=mm", ch.name)
            }
            (Some(units::Dimension::Length) | None, None | Some("m")) if fits(1e-2) => {
                format!("is it in centimetres? --unit {}=cm", ch.name)
            }
            _ => format!(
                "check its unit (--unit {0}=<unit>) and its gain (--scale {0}=<factor>)",
                ch.name
            ),
        };
        out.push(format!(
            "{}: {} reaches {} but the diagram declares max {}: {hint}",
            rec.path.display(),
            ch.name,
            sig3(peak),
            m
        ));
    }
    out
}

/// An angle channel: its unit says so, or (no unit) its name is an angle's.
fn is_angle_name(name: &str, dim: Option<units::Dimension>) -> bool {
    dim == Some(units::Dimension::Angle)
        || (dim.is_none()
            && [
                "phi", "theta", "psi", "roll", "pitch", "yaw", "heel", "trim",
            ]
            .iter()
            .any(|a| name.to_ascii_lowercase().contains(a)))
}

/// `x` with 3 significant digits, without trailing zeros.
fn sig3(x: f64) -> String {
    sig(x, 3)
}

/// `x` with `n` significant digits, without trailing zeros.
fn sig(x: f64, n: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (n - 1 - x.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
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

//! CSV dialects as laboratories write them: the delimiter (comma,
//! semicolon, tab or whitespace) and the decimal mark (point, or comma with
//! a `;`, tab or whitespace delimiter) detected from the last lines of the
//! file; `#` comment lines and blank lines anywhere; free-text preamble
//! lines before the header row (a DAQ's test name, date, rate); a units row
//! right under the header (`s;mm;deg`); units in the column names
//! (`Heave (mm)`, `Time [s]`, `pitch/deg`, `z [m]`); seda's old trace
//! header line `# units: t [s], z [m]` too. The result is a [`Table`]: the
//! time column is chosen later ([`super::Record::load_with`]).

use super::units;
use super::{Delimiter, Format, RecordError, Source};
use crate::source::{Diagnostic, Pos};
use std::path::Path;

/// A table of numbers read from a record file, before the time column is
/// chosen: one entry per column in every vector.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Table {
    /// Column names with any unit stripped (`Heave (mm)` → `Heave`).
    pub names: Vec<String>,
    /// The header cells as written.
    pub headers: Vec<String>,
    /// The unit of each column as written (header cell or units row).
    pub units: Vec<Option<String>>,
    /// Where each unit is written (line, column).
    pub unit_at: Vec<Option<(usize, usize)>>,
    /// Where each name is written (line, column).
    pub name_at: Vec<(usize, usize)>,
    /// `columns[c][i]`: column c at row i.
    pub columns: Vec<Vec<f64>>,
    /// The line of each row.
    pub rows: Vec<usize>,
    /// The column (1-based, characters) of cell c of row i: `cells[i * n + c]`.
    pub cells: Vec<u32>,
    /// What was detected.
    pub format: Format,
}

impl Table {
    /// Where cell `c` of row `i` is written (line, column).
    pub fn at(&self, i: usize, c: usize) -> (usize, usize) {
        let n = self.names.len();
        (self.rows[i], self.cells[i * n + c] as usize)
    }
}

/// Cells of `line` with their 1-based starting columns (characters),
/// trimmed and unquoted. A trailing empty cell (a delimiter at the end of
/// the line, as spreadsheets write) is dropped.
fn split(line: &str, d: Delimiter) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    if d == Delimiter::Whitespace {
        let mut start: Option<usize> = None;
        for (ci, ch) in line.chars().chain(std::iter::once(' ')).enumerate() {
            if ch.is_whitespace() {
                if let Some(s) = start.take() {
                    let cell: String = line.chars().skip(s).take(ci - s).collect();
                    out.push((s + 1, unquote(&cell)));
                }
            } else if start.is_none() {
                start = Some(ci);
            }
        }
        return out;
    }
    let sep = d.char();
    let mut in_quotes = false;
    let mut cell = String::new();
    let mut cell_start = 0usize; // char index
    let end = line.chars().count();
    for (ci, ch) in line.chars().chain(std::iter::once(sep)).enumerate() {
        if ch == '"' {
            in_quotes = !in_quotes;
            cell.push(ch);
        } else if ch == sep && (!in_quotes || ci == end) {
            let lead = cell.chars().take_while(|c| c.is_whitespace()).count();
            out.push((cell_start + lead + 1, unquote(&cell)));
            cell.clear();
            cell_start = ci + 1;
            in_quotes = false;
        } else {
            cell.push(ch);
        }
    }
    if out.len() > 1 && out.last().is_some_and(|(_, c)| c.is_empty()) {
        out.pop();
    }
    out
}

fn unquote(s: &str) -> String {
    let t = s.trim();
    t.strip_prefix('"')
        .and_then(|x| x.strip_suffix('"'))
        .map(|x| x.trim().to_string())
        .unwrap_or_else(|| t.to_string())
}

/// A number with the given decimal mark; `None` if the cell is not one
/// (a cell with the other mark included). NaN and infinities parse (and
/// are refused later as non-finite).
pub(crate) fn number(cell: &str, decimal_comma: bool) -> Option<f64> {
    if decimal_comma {
        if cell.contains('.') {
            return None;
        }
        cell.replace(',', ".").parse().ok()
    } else {
        cell.parse().ok()
    }
}

fn numeric_either(cell: &str) -> bool {
    number(cell, false).is_some() || number(cell, true).is_some()
}

/// The delimiter, cell count and decimal mark of the data: the delimiter
/// (tab, then `;`, `,`, whitespace on ties) under which most of the last 30
/// content lines have the same number (≥ 2) of numeric cells; the decimal
/// comma when those cells hold more commas than points.
fn detect(content: &[(usize, &str)]) -> Option<(Delimiter, usize, bool)> {
    let tail = &content[content.len().saturating_sub(30)..];
    let mut best: Option<(Delimiter, usize, usize)> = None;
    for d in [
        Delimiter::Tab,
        Delimiter::Semicolon,
        Delimiter::Comma,
        Delimiter::Whitespace,
    ] {
        let rows: Vec<Vec<(usize, String)>> = tail.iter().map(|(_, l)| split(l, d)).collect();
        let mut counts: Vec<usize> = rows.iter().map(|r| r.len()).collect();
        counts.sort_unstable();
        let mut mode = (0, 0);
        let mut k = 0;
        while k < counts.len() {
            let j = counts[k..].iter().take_while(|&&c| c == counts[k]).count();
            if j > mode.1 {
                mode = (counts[k], j);
            }
            k += j;
        }
        let n = mode.0;
        if n < 2 {
            continue;
        }
        let score = rows
            .iter()
            .filter(|r| {
                r.len() == n
                    && r.iter().all(|(_, c)| {
                        if d == Delimiter::Comma {
                            number(c, false).is_some()
                        } else {
                            numeric_either(c)
                        }
                    })
            })
            .count();
        if score > 0 && best.is_none_or(|b| score > b.2) {
            best = Some((d, n, score));
        }
    }
    let (d, n, _) = best?;
    let (mut commas, mut points) = (0usize, 0usize);
    if d != Delimiter::Comma {
        for (_, l) in tail {
            for (_, c) in split(l, d) {
                commas += c.matches(',').count();
                points += c.matches('.').count();
            }
        }
    }
    Some((d, n, commas > points))
}

/// Parse the text of a record file into a [`Table`] (format in the module
/// header); `path` is only used in positions.
pub(crate) fn parse(path: &Path, text: &str) -> Result<Table, RecordError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let err = |line: usize, col: usize, msg: String, help: &str| {
        RecordError::Invalid(Box::new(
            Diagnostic::error(Some(Pos::new(path, line, col)), msg).with_help(help),
        ))
    };
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .collect();
    let content: Vec<(usize, &str)> = lines
        .iter()
        .copied()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .collect();
    if content.is_empty() {
        return Err(err(
            1,
            1,
            "the file has no header row and no samples".into(),
            "start with a header row such as `t,z,theta`, then one row of numbers per sample",
        ));
    }
    let Some((delim, n, comma)) = detect(&content) else {
        let (ln, _) = content[content.len() - 1];
        return Err(err(
            ln,
            1,
            "cannot find the columns: no delimiter gives two or more numbers on the last lines"
                .into(),
            "seda reads columns separated by commas, semicolons, tabs or blanks, one row of numbers per sample",
        ));
    };
    let dialect = format!(
        "read as {} delimited with a decimal {}",
        delim.describe(),
        if comma { "comma" } else { "point" }
    );
    // the first row of n numbers starts the data
    let is_data = |cells: &[(usize, String)]| {
        cells.len() == n && cells.iter().all(|(_, c)| number(c, comma).is_some())
    };
    let Some(first) = content.iter().position(|(_, l)| is_data(&split(l, delim))) else {
        let (ln, _) = content[content.len() - 1];
        return Err(err(
            ln,
            1,
            format!("no row of {n} numbers found ({dialect})"),
            "check the delimiter and the decimal mark of the data rows",
        ));
    };
    if first == 0 {
        return Err(err(
            content[0].0,
            1,
            format!("the file has no header row: it starts with numbers ({dialect})"),
            "put a header row naming the columns (e.g. `t,z,theta`) before the data",
        ));
    }
    // the header, and a units row between it and the data
    let (l1, s1) = content[first - 1];
    let cells1 = split(s1, delim);
    let unit_like = |cells: &[(usize, String)]| {
        cells.len() == n
            && cells.iter().all(|(_, c)| {
                units::is_none(c)
                    || units::parse(c).is_some()
                    || (c.starts_with('[') && c.ends_with(']'))
                    || (c.starts_with('(') && c.ends_with(')'))
            })
            && cells.iter().any(|(_, c)| !units::is_none(c))
    };
    let (header_idx, units_row) = if first >= 2 && unit_like(&cells1) {
        (first - 2, Some((l1, cells1)))
    } else {
        if cells1.len() == n
            && cells1.iter().any(|(_, c)| number(c, comma).is_some())
            && let Some((col, c)) = cells1.iter().find(|(_, c)| number(c, comma).is_none())
        {
            return Err(err(
                l1,
                *col,
                format!("`{c}` is not a number ({dialect})"),
                "use plain numbers with the file's decimal mark, or remove the row",
            ));
        }
        (first - 1, None)
    };
    let (hl, hs) = content[header_idx];
    let mut hcells = split(hs, delim);
    if delim == Delimiter::Whitespace && hcells.len() > n {
        // `Heave (mm)` split at its blank: a unit joins its name
        let mut merged: Vec<(usize, String)> = Vec::new();
        for (col, c) in hcells {
            let is_unit = (c.starts_with('[') && c.ends_with(']'))
                || (c.starts_with('(') && c.ends_with(')'));
            match merged.last_mut() {
                Some(last) if is_unit => {
                    last.1 = format!("{} {c}", last.1);
                }
                _ => merged.push((col, c)),
            }
        }
        hcells = merged;
    }
    if hcells.len() != n {
        return Err(err(
            hl,
            hcells.last().map(|c| c.0).unwrap_or(1),
            format!(
                "the header row has {} names where the data rows have {n} cells ({dialect})",
                hcells.len()
            ),
            "name every column once in the header row, with the data's delimiter",
        ));
    }
    let mut names = Vec::with_capacity(n);
    let mut units_v = Vec::with_capacity(n);
    let mut unit_at = Vec::with_capacity(n);
    let mut name_at = Vec::with_capacity(n);
    let mut headers = Vec::with_capacity(n);
    for (j, (col, cell)) in hcells.iter().enumerate() {
        let (name, unit) = units::split_name(cell);
        if name.is_empty() {
            return Err(err(
                hl,
                *col,
                format!("column {} has no name", j + 1),
                "name every column in the header row",
            ));
        }
        if names.contains(&name) {
            return Err(err(
                hl,
                *col,
                format!("column `{name}` appears twice"),
                "give every column its own name",
            ));
        }
        let mut u = unit.map(|u| (u, (hl, *col + cell.rfind(['[', '(', '/']).unwrap_or(0) + 1)));
        if let Some((ul, cells)) = &units_row {
            let (ucol, ucell) = &cells[j];
            if !units::is_none(ucell) {
                u = Some((units::strip(ucell).to_string(), (*ul, *ucol)));
            }
        }
        names.push(name);
        headers.push(cell.clone());
        name_at.push((hl, *col));
        unit_at.push(u.as_ref().map(|x| x.1));
        units_v.push(u.map(|x| x.0));
    }
    // seda's old trace header: `# units: t [s], z [m], theta [rad]`
    if units_v.iter().all(Option::is_none) {
        for (ln, l) in &lines {
            let Some(rest) = l.trim_start().strip_prefix("# units:") else {
                continue;
            };
            let base = l.len() - rest.len();
            for part in rest.split(',') {
                let (name, unit) = units::split_name(part);
                if let (Some(j), Some(u)) = (names.iter().position(|x| *x == name), unit) {
                    let off = part.find('[').unwrap_or(0);
                    let col = base + (rest.find(part).unwrap_or(0)) + off + 1;
                    units_v[j] = Some(u);
                    unit_at[j] = Some((*ln, col));
                }
            }
            break;
        }
    }
    // the data
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); n];
    let mut rows = Vec::new();
    let mut cells_at = Vec::new();
    for &(ln, l) in &content[first..] {
        let cells = split(l, delim);
        if cells.len() != n {
            let col = cells.last().map(|c| c.0).unwrap_or(1);
            return Err(err(
                ln,
                col,
                format!(
                    "{} cells where the header has {n} columns ({dialect})",
                    cells.len()
                ),
                "every row needs one value per header column",
            ));
        }
        for (j, (col, cell)) in cells.iter().enumerate() {
            if cell.is_empty() {
                return Err(err(
                    ln,
                    *col,
                    format!("empty cell in column `{}`", names[j]),
                    "fill in the value, or remove the row",
                ));
            }
            let v = number(cell, comma).ok_or_else(|| {
                err(
                    ln,
                    *col,
                    format!(
                        "`{cell}` in column `{}` is not a number ({dialect})",
                        names[j]
                    ),
                    if comma {
                        "use plain numbers with `,` as the decimal mark, as in the rest of the file"
                    } else {
                        "use plain decimal numbers with `.` as the decimal point"
                    },
                )
            })?;
            if !v.is_finite() {
                return Err(err(
                    ln,
                    *col,
                    format!("non-finite value `{cell}` in column `{}`", names[j]),
                    "remove or repair the sample",
                ));
            }
            columns[j].push(v);
            cells_at.push(*col as u32);
        }
        rows.push(ln);
    }
    let preamble = content[..header_idx].len();
    Ok(Table {
        names,
        headers,
        units: units_v,
        unit_at,
        name_at,
        columns,
        rows,
        cells: cells_at,
        format: Format {
            source: Source::Csv,
            delimiter: Some(delim),
            decimal_comma: comma,
            header_line: hl,
            preamble,
            units_row: units_row.map(|u| u.0),
            notes: Vec::new(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_quoted_and_trailing() {
        let c = split("\"Time [s]\"; \"a;b\" ;3;", Delimiter::Semicolon);
        assert_eq!(
            c,
            vec![(1, "Time [s]".into()), (13, "a;b".into()), (20, "3".into())]
        );
        let c = split("  1.5\t 2  3", Delimiter::Whitespace);
        assert_eq!(
            c,
            vec![(3, "1.5".into()), (8, "2".into()), (11, "3".into())]
        );
    }
}

//! Units of record columns: what a header, a units row or `--unit` may
//! name, and the factor into the diagram's channel units.
//!
//! Known units: lengths `m`, `cm`, `mm`; angles `rad`, `deg` (also
//! `degree`, `degrees`, `°`); times `s`, `ms` (also `sec`). A value in
//! unit `u` becomes `value · factor(u) / factor(target)` in the target
//! unit, both of the same dimension. No paper equations.

/// What a unit measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// m, cm, mm.
    Length,
    /// rad, deg.
    Angle,
    /// s, ms.
    Time,
}

impl Dimension {
    /// The SI unit of the dimension (`m`, `rad`, `s`): what a value is
    /// converted to when the diagram names no known unit.
    pub fn si(self) -> &'static str {
        match self {
            Dimension::Length => "m",
            Dimension::Angle => "rad",
            Dimension::Time => "s",
        }
    }

    /// The dimension in words (`a length`, `an angle`, `a time`).
    pub fn words(self) -> &'static str {
        match self {
            Dimension::Length => "a length",
            Dimension::Angle => "an angle",
            Dimension::Time => "a time",
        }
    }
}

/// A known unit: its canonical name, dimension and factor to SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Canonical spelling (`mm`, `deg`, `ms`, …).
    pub name: &'static str,
    /// What it measures.
    pub dimension: Dimension,
    /// One of it in the SI unit of its dimension (1 mm = 0.001 m).
    pub to_si: f64,
}

/// The list the help texts and errors quote.
pub const KNOWN: &str = "m, cm, mm, rad, deg, s, ms";

/// The unit named `s` (case-sensitive except for the spelled-out names;
/// surrounding blanks, brackets and parentheses ignored); `None` if unknown.
pub fn parse(s: &str) -> Option<Unit> {
    let s = strip(s);
    use Dimension::*;
    let (name, dimension, to_si) = match s {
        "m" => ("m", Length, 1.0),
        "cm" => ("cm", Length, 1e-2),
        "mm" => ("mm", Length, 1e-3),
        "rad" => ("rad", Angle, 1.0),
        "deg" | "°" => ("deg", Angle, std::f64::consts::PI / 180.0),
        "s" | "sec" => ("s", Time, 1.0),
        "ms" => ("ms", Time, 1e-3),
        _ => match s.to_ascii_lowercase().as_str() {
            "degree" | "degrees" => ("deg", Angle, std::f64::consts::PI / 180.0),
            "radian" | "radians" => ("rad", Angle, 1.0),
            "second" | "seconds" => ("s", Time, 1.0),
            "metre" | "meter" | "metres" | "meters" => ("m", Length, 1.0),
            _ => return None,
        },
    };
    Some(Unit {
        name,
        dimension,
        to_si,
    })
}

/// The factor that takes a value in unit `written` into unit `declared`
/// when seda has no table entry for them: 1 when both are spelled alike
/// (blanks, brackets and `*`/`·` ignored: `kp m` = `kp·m`), or, for
/// `A/D` into `B/D` with the same denominator D, A's factor into B
/// (`mm/s` into `m/s`: 1e-3); `None` otherwise.
pub fn same_or_rate(written: &str, declared: &str) -> Option<f64> {
    let norm = |u: &str| -> String {
        strip(u)
            .chars()
            .filter(|c| !c.is_whitespace() && !matches!(c, '*' | '·' | '⋅'))
            .collect()
    };
    let (w, d) = (norm(written), norm(declared));
    if w.is_empty() || d.is_empty() {
        return None;
    }
    if w == d {
        return Some(1.0);
    }
    let (wn, wd) = w.split_once('/')?;
    let (dn, dd) = d.split_once('/')?;
    if wd != dd {
        return None;
    }
    let (a, b) = (parse(wn)?, parse(dn)?);
    (a.dimension == b.dimension).then(|| a.to_si / b.to_si)
}

/// `s` without blanks and one pair of enclosing `[]` or `()`.
pub fn strip(s: &str) -> &str {
    let s = s.trim();
    let inner = s
        .strip_prefix('[')
        .and_then(|x| x.strip_suffix(']'))
        .or_else(|| s.strip_prefix('(').and_then(|x| x.strip_suffix(')')));
    inner.map(str::trim).unwrap_or(s)
}

/// True for a cell that says "no unit" in a units row (`-`, `1`, empty).
pub fn is_none(s: &str) -> bool {
    matches!(strip(s), "" | "-" | "1" | "—")
}

/// A header cell split into its name and the unit written in it:
/// `Heave (mm)`, `Time [s]`, `z [m]` (units in brackets, any text) and
/// `pitch/deg` (after the last `/`, only a known unit). `None` when the
/// cell names no unit.
pub fn split_name(cell: &str) -> (String, Option<String>) {
    let c = cell.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let Some(stripped) = c.strip_suffix(close)
            && let Some(i) = stripped.rfind(open)
        {
            let name = stripped[..i].trim();
            if !name.is_empty() {
                return (name.to_string(), Some(stripped[i + 1..].trim().to_string()));
            }
        }
    }
    if let Some(i) = c.rfind('/') {
        let (name, unit) = (c[..i].trim(), &c[i + 1..]);
        if !name.is_empty() && parse(unit).is_some() {
            return (name.to_string(), Some(unit.trim().to_string()));
        }
    }
    (c.to_string(), None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_without_a_table_entry() {
        assert_eq!(same_or_rate("m/s", "m/s"), Some(1.0));
        assert_eq!(same_or_rate("[kp m]", "kp·m"), Some(1.0));
        assert_eq!(same_or_rate("mm/s", "m/s"), Some(1e-3));
        assert_eq!(
            same_or_rate("deg/s", "rad/s"),
            Some(std::f64::consts::PI / 180.0)
        );
        assert_eq!(same_or_rate("mm/s", "m/s²"), None);
        assert_eq!(same_or_rate("kp", "N"), None);
    }

    #[test]
    fn names_and_units() {
        assert_eq!(
            split_name("Heave (mm)"),
            ("Heave".into(), Some("mm".into()))
        );
        assert_eq!(split_name("Time [s]"), ("Time".into(), Some("s".into())));
        assert_eq!(
            split_name("pitch/deg"),
            ("pitch".into(), Some("deg".into()))
        );
        assert_eq!(split_name("z [m]"), ("z".into(), Some("m".into())));
        assert_eq!(split_name("force/moment"), ("force/moment".into(), None));
        assert_eq!(split_name("theta"), ("theta".into(), None));
        assert_eq!(parse("[mm]").unwrap().to_si, 1e-3);
        assert_eq!(parse("Degrees").unwrap().name, "deg");
        assert!(parse("kp").is_none());
        assert!(is_none("-") && is_none("") && !is_none("s"));
    }
}

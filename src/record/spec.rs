//! Per-record options: `--record flap.csv:from=0.4,to=12,unit=theta=deg,
//! map=theta=pitch_angle,scale=z=-1`. The file name is split at its last
//! `:` only when what follows parses as `key=value` options (so `C:\rec.csv`
//! and `a:b.csv` stay file names); keys `from` (s or `release`), `to` (s),
//! `map` (CHANNEL=COLUMN), `unit` (CHANNEL=UNIT), `scale` (CHANNEL=FACTOR),
//! each repeatable. They override the command's `--map`, `--unit`,
//! `--scale`, `--from`, `--to` for that record ([`super::Selection::with`]).

use super::Start;
use std::path::PathBuf;
use thiserror::Error;

/// A per-record option that cannot be used (bad input, exit 2).
#[derive(Debug, Error, PartialEq)]
#[error("--record {spec}: {reason}\n  help: {help}")]
pub struct SpecError {
    /// The `--record` value as given.
    pub spec: String,
    /// What is wrong (naming the key).
    pub reason: String,
    /// How to write it.
    pub help: String,
}

impl crate::error::Classify for SpecError {
    /// Always bad input.
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}

/// The options given with one record.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// `map=CHANNEL=COLUMN`.
    pub map: Vec<(String, String)>,
    /// `unit=CHANNEL=UNIT`.
    pub units: Vec<(String, String)>,
    /// `scale=CHANNEL=FACTOR`.
    pub scale: Vec<(String, f64)>,
    /// `from=TIME|release`.
    pub from: Option<Start>,
    /// `to=TIME` (s).
    pub to: Option<f64>,
}

/// A `--record` value: the file and its options.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSpec {
    /// The record file.
    pub path: PathBuf,
    /// Its own options (empty when none were given).
    pub options: Overrides,
}

/// The keys a per-record option may have.
pub const KEYS: &str = "from, to, map, unit, scale";

const HELP: &str = "write FILE:key=value,key=value with keys from, to, map, unit, scale, \
e.g. flap.csv:from=0.4,to=12,unit=theta=deg,map=theta=pitch_angle,scale=z=-1";

/// `CHANNEL=VALUE` of an option.
fn pair(v: &str) -> Option<(String, String)> {
    let (a, b) = v.split_once('=')?;
    let (a, b) = (a.trim(), b.trim());
    (!a.is_empty() && !b.is_empty()).then(|| (a.to_string(), b.to_string()))
}

/// A scale factor: finite and not zero.
pub fn factor(s: &str) -> Option<f64> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|g| g.is_finite() && *g != 0.0)
}

/// Split `s` into the file and its options (module header).
///
/// # Errors
/// A [`SpecError`] naming an unknown key or a bad value when the part
/// after the last `:` is `key=value` options.
pub fn parse(s: &str) -> Result<RecordSpec, SpecError> {
    let plain = || RecordSpec {
        path: PathBuf::from(s),
        options: Overrides::default(),
    };
    let Some((file, opts)) = s.rsplit_once(':') else {
        return Ok(plain());
    };
    // options only if every comma-separated item is key=value with a word key
    let items: Vec<&str> = opts.split(',').collect();
    let looks = !file.is_empty()
        && items.iter().all(|it| {
            it.split_once('=').is_some_and(|(k, v)| {
                let k = k.trim();
                !k.is_empty()
                    && !v.trim().is_empty()
                    && k.chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            })
        });
    if !looks {
        return Ok(plain());
    }
    let bad = |reason: String| SpecError {
        spec: s.to_string(),
        reason,
        help: HELP.to_string(),
    };
    let mut o = Overrides::default();
    for it in items {
        let (k, v) = it
            .split_once('=')
            .map(|(k, v)| (k.trim(), v.trim()))
            .unwrap_or((it, ""));
        match k {
            "from" => {
                o.from = Some(Start::parse(v).ok_or_else(|| {
                    bad(format!("from={v}: give a finite time in s or `release`"))
                })?)
            }
            "to" => {
                o.to = Some(
                    v.parse::<f64>()
                        .ok()
                        .filter(|t| t.is_finite())
                        .ok_or_else(|| bad(format!("to={v}: give a finite time in s")))?,
                )
            }
            "map" => o
                .map
                .push(pair(v).ok_or_else(|| bad(format!("map={v}: give CHANNEL=COLUMN")))?),
            "unit" => o
                .units
                .push(pair(v).ok_or_else(|| bad(format!("unit={v}: give CHANNEL=UNIT")))?),
            "scale" => {
                let (c, g) =
                    pair(v).ok_or_else(|| bad(format!("scale={v}: give CHANNEL=FACTOR")))?;
                let g = factor(&g).ok_or_else(|| {
                    bad(format!(
                        "scale={v}: the factor must be a finite number, not 0"
                    ))
                })?;
                o.scale.push((c, g));
            }
            other => {
                return Err(bad(format!(
                    "unknown per-record option `{other}` (the keys are {KEYS})"
                )));
            }
        }
    }
    Ok(RecordSpec {
        path: PathBuf::from(file),
        options: o,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_at_the_last_colon_only_for_options() {
        let r = parse("flap.csv:from=0.4,to=12,unit=theta=deg,map=theta=pitch_angle,scale=z=-1")
            .unwrap();
        assert_eq!(r.path, PathBuf::from("flap.csv"));
        assert_eq!(r.options.from, Some(Start::Time(0.4)));
        assert_eq!(r.options.to, Some(12.0));
        assert_eq!(r.options.units, vec![("theta".into(), "deg".into())]);
        assert_eq!(r.options.map, vec![("theta".into(), "pitch_angle".into())]);
        assert_eq!(r.options.scale, vec![("z".into(), -1.0)]);
        assert_eq!(parse("a:b.csv").unwrap().path, PathBuf::from("a:b.csv"));
        assert_eq!(
            parse("C:\\x\\r.csv").unwrap().path,
            PathBuf::from("C:\\x\\r.csv")
        );
        assert_eq!(parse("plain.csv").unwrap().options, Overrides::default());
        let e = parse("r.csv:frm=1").unwrap_err();
        assert!(e.reason.contains("`frm`"), "{e}");
        assert!(parse("r.csv:scale=z=0").is_err());
        assert!(parse("r.csv:from=later").is_err());
        assert_eq!(
            parse("r.csv:from=release").unwrap().options.from,
            Some(Start::Release)
        );
    }
}

//! Display units: outputs shown in units the user chooses
//! (`--display-unit theta=deg`), converted from the diagram's and labelled
//! with the chosen unit. Length (m, cm, mm) and angle (rad, deg) convert,
//! alone or over the same denominator (`m/s` → `mm/s`, `rad/s` →
//! `deg/s`); anything else must stay the diagram's unit.

use crate::engine::Trace;
use thiserror::Error;

/// Why a display unit cannot be applied (bad input, exit 2).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DisplayError {
    /// Not `CHANNEL=UNIT`.
    #[error("--display-unit `{0}`: expected CHANNEL=UNIT, e.g. --display-unit theta=deg")]
    Syntax(String),
    /// The channel is not a recorder channel.
    #[error("--display-unit {channel}=…: no recorder channel `{channel}` (channels: {known})")]
    Channel {
        /// The channel asked for.
        channel: String,
        /// The recorder's channels, comma-separated.
        known: String,
    },
    /// The units do not convert.
    #[error(
        "--display-unit {channel}={to}: `{channel}` is in {from}, which does not convert to {to} (length m, cm, mm; angle rad, deg; or either over the same denominator, e.g. rad/s → deg/s)"
    )]
    Units {
        /// The channel.
        channel: String,
        /// Its unit in the diagram.
        from: String,
        /// The unit asked for.
        to: String,
    },
}

impl crate::error::Classify for DisplayError {
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}

/// One `--display-unit CHANNEL=UNIT`.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    /// The recorder channel.
    pub channel: String,
    /// The unit to show it in.
    pub unit: String,
}

impl DisplayUnit {
    /// Parse `CHANNEL=UNIT`.
    ///
    /// # Errors
    /// [`DisplayError::Syntax`] without `=` or with an empty side.
    pub fn parse(spec: &str) -> Result<DisplayUnit, DisplayError> {
        match spec.split_once('=') {
            Some((c, u)) if !c.trim().is_empty() && !u.trim().is_empty() => Ok(DisplayUnit {
                channel: c.trim().to_string(),
                unit: u.trim().to_string(),
            }),
            _ => Err(DisplayError::Syntax(spec.to_string())),
        }
    }
}

/// Size of one `u` in SI (m or rad) and which quantity it measures.
fn base(u: &str) -> Option<(f64, &'static str)> {
    Some(match u.trim() {
        "m" => (1.0, "length"),
        "cm" => (1e-2, "length"),
        "mm" => (1e-3, "length"),
        "rad" => (1.0, "angle"),
        "deg" | "°" => (std::f64::consts::PI / 180.0, "angle"),
        _ => return None,
    })
}

/// The factor f with value_in_`to` = f · value_in_`from`, or `None` when
/// the units do not convert.
pub fn factor(from: &str, to: &str) -> Option<f64> {
    if from.trim() == to.trim() {
        return Some(1.0);
    }
    let split = |u: &str| -> (String, String) {
        match u.split_once('/') {
            Some((n, d)) => (n.trim().to_string(), d.trim().to_string()),
            None => (u.trim().to_string(), String::new()),
        }
    };
    let ((fnum, fden), (tnum, tden)) = (split(from), split(to));
    if fden != tden {
        return None;
    }
    let ((a, qa), (b, qb)) = (base(&fnum)?, base(&tnum)?);
    (qa == qb).then_some(a / b)
}

/// The display units `d` resolved against a diagram's recorder channels,
/// given as (name, unit): (channel, factor, display unit) for each, the
/// factor taking the channel's unit into the display unit.
///
/// # Errors
/// [`DisplayError::Channel`] for a channel the diagram does not record,
/// [`DisplayError::Units`] for units that do not convert.
pub fn resolve(
    channels: &[(String, String)],
    d: &[DisplayUnit],
) -> Result<Vec<(String, f64, String)>, DisplayError> {
    d.iter()
        .map(|du| {
            let Some((_, unit)) = channels.iter().find(|(n, _)| *n == du.channel) else {
                return Err(DisplayError::Channel {
                    channel: du.channel.clone(),
                    known: channels
                        .iter()
                        .map(|(n, _)| n.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            };
            let f = factor(unit, &du.unit).ok_or_else(|| DisplayError::Units {
                channel: du.channel.clone(),
                from: unit.clone(),
                to: du.unit.clone(),
            })?;
            Ok((du.channel.clone(), f, du.unit.clone()))
        })
        .collect()
}

/// Convert `trace`'s channels to the display units `d` (values and unit
/// labels). Returns `(channel index, factor)` for each converted channel,
/// so that records drawn beside it can be converted alike.
///
/// # Errors
/// [`DisplayError::Channel`] for a channel the trace does not have,
/// [`DisplayError::Units`] for units that do not convert.
pub fn convert_trace(
    trace: &mut Trace,
    d: &[DisplayUnit],
) -> Result<Vec<(usize, f64)>, DisplayError> {
    let mut done = Vec::new();
    for du in d {
        let Some(c) = trace.names.iter().position(|n| *n == du.channel) else {
            return Err(DisplayError::Channel {
                channel: du.channel.clone(),
                known: trace.names.join(", "),
            });
        };
        let f = factor(&trace.units[c], &du.unit).ok_or_else(|| DisplayError::Units {
            channel: du.channel.clone(),
            from: trace.units[c].clone(),
            to: du.unit.clone(),
        })?;
        for v in &mut trace.values[c] {
            *v *= f;
        }
        trace.units[c] = du.unit.clone();
        done.push((c, f));
    }
    Ok(done)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors() {
        assert!((factor("rad", "deg").unwrap() - 180.0 / std::f64::consts::PI).abs() < 1e-12);
        assert!((factor("m/s", "mm/s").unwrap() - 1000.0).abs() < 1e-9);
        assert_eq!(factor("rad", "mm"), None);
        assert_eq!(factor("m/s", "mm"), None);
        assert_eq!(factor("kp", "kp"), Some(1.0));
        assert!(DisplayUnit::parse("theta").is_err());
    }
}

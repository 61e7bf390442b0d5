//! Decay curves (Δ/x_m against x_m, [`crate::fit::decay`]) of each record
//! channel and of the models' solutions at the same samples, before and
//! after a diagnosis: what `seda diagnose --plot` draws beside the records.
//! The curves are Hallberg's Fig. 10 (ITTC §3.3, eq. 3.12): a diagnosis
//! that found the right damping brings the model's points onto the
//! record's.

use crate::fit::decay::{DecayOptions, DecayReport, analyse};
use crate::record::Trimmed;

/// The decay curves of one record channel.
#[derive(Debug, Clone)]
pub struct DecayCurves {
    /// `channel`, or `record N: channel` for several records.
    pub title: String,
    /// The record channel's name.
    pub channel: String,
    /// The record's decay analysis.
    pub record: DecayReport,
    /// The diagram as given, at the record's samples (if it decays).
    pub before: Option<DecayReport>,
    /// The patched diagram, at the record's samples (if it decays).
    pub after: Option<DecayReport>,
}

/// Decay curves of every record channel that has one. `before[r][c]` and
/// `after[r][c]` are the models' solutions at record `r`'s samples, by
/// channel index of each model; `index(name)` gives a record channel's
/// (before, after) channel indices, or `None` to skip it.
pub fn decay_curves(
    records: &[Trimmed],
    before: &[Vec<Vec<f64>>],
    after: &[Vec<Vec<f64>>],
    index: &dyn Fn(&str) -> Option<(usize, usize)>,
) -> Vec<DecayCurves> {
    let o = DecayOptions {
        cubic: false,
        restoring: None,
        angle: false,
    };
    let mut out = Vec::new();
    for (ri, rec) in records.iter().enumerate() {
        for ch in &rec.channels {
            let Some((tc, pc)) = index(&ch.name) else {
                continue;
            };
            let Ok(record) = analyse(&ch.name, "", &ch.t, &ch.v, ch.noise, &o) else {
                continue;
            };
            let model = |s: &[Vec<Vec<f64>>], c: usize| {
                s.get(ri)
                    .and_then(|r| r.get(c))
                    .and_then(|v| analyse(&ch.name, "", &ch.t, v, ch.noise, &o).ok())
            };
            out.push(DecayCurves {
                title: if records.len() == 1 {
                    ch.name.clone()
                } else {
                    format!("record {}: {}", ri + 1, ch.name)
                },
                channel: ch.name.clone(),
                record,
                before: model(before, tc),
                after: model(after, pc),
            });
        }
    }
    out
}

//! The recorded solution: sample times and one column per recorder
//! channel. This module owns the [`Trace`] (recording it, noise for
//! synthetic records, CSV), its per-channel figures ([`ChannelSummary`])
//! and the period from crossings ([`crossing_period`]).

use super::{EngineError, Machine, Program};
use serde::Serialize;

/// The recorder's pen traces of one run: a table with one column per
/// recorder channel, in [`Program::channels`] order (`names[c]`,
/// `units[c]` and `values[c]` are channel c).
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Channel names, in recorder order.
    pub names: Vec<String>,
    /// Channel units, in recorder order.
    pub units: Vec<String>,
    /// `values[c][i]`: channel c at sample i.
    pub values: Vec<Vec<f64>>,
    /// RK4 steps taken.
    pub steps: usize,
    /// State vector at t_end.
    pub final_state: Vec<f64>,
    slots: Vec<u32>,
}

/// Per-channel figures of a run (`seda run --json`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ChannelSummary {
    /// The channel.
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// Smallest sample, in the channel's unit.
    pub min: f64,
    /// Largest sample.
    pub max: f64,
    /// Last sample (at t_end).
    pub final_value: f64,
    /// Period (s) from crossings of the reference level; see [`crossing_period`].
    pub period: Option<f64>,
    /// Number of half cycles the period is based on.
    pub half_cycles: usize,
}

impl Trace {
    pub(crate) fn new(p: &Program, capacity: usize) -> Self {
        Trace {
            t: Vec::with_capacity(capacity),
            names: p.channels.iter().map(|c| c.name.clone()).collect(),
            units: p.channels.iter().map(|c| c.unit.clone()).collect(),
            values: p
                .channels
                .iter()
                .map(|_| Vec::with_capacity(capacity))
                .collect(),
            steps: 0,
            final_state: Vec::new(),
            slots: p.channels.iter().map(|c| c.slot).collect(),
        }
    }

    /// Record the machine's channels at time `t`; a non-finite value is
    /// an error naming the channel (never a silent NaN in a trace).
    pub(crate) fn push(&mut self, t: f64, m: &Machine) -> Result<(), EngineError> {
        self.push_values(t, |s| m.sig[s as usize])
    }

    /// Record one sample, reading each channel's slot through `value`.
    pub(crate) fn push_values(
        &mut self,
        t: f64,
        value: impl Fn(u32) -> f64,
    ) -> Result<(), EngineError> {
        self.t.push(t);
        for (c, (col, &s)) in self.values.iter_mut().zip(&self.slots).enumerate() {
            let v = value(s);
            if !v.is_finite() {
                return Err(EngineError::NonFiniteSignal {
                    channel: self.names[c].clone(),
                    time: t,
                    value: v,
                });
            }
            col.push(v);
        }
        Ok(())
    }

    /// The samples of channel `name`.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.values[i].as_slice())
    }

    /// Min, max, final value and period of every channel.
    pub fn summary(&self) -> Vec<ChannelSummary> {
        self.names
            .iter()
            .zip(&self.units)
            .zip(&self.values)
            .map(|((name, unit), v)| {
                let (period, half_cycles) = crossing_period(&self.t, v);
                ChannelSummary {
                    name: name.clone(),
                    unit: unit.clone(),
                    min: v.iter().copied().fold(f64::INFINITY, f64::min),
                    max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                    final_value: v.last().copied().unwrap_or(f64::NAN),
                    period,
                    half_cycles,
                }
            })
            .collect()
    }

    /// Add Gaussian noise of standard deviation `sigma` (in each channel's
    /// unit) to every channel: a synthetic model-test record.
    pub fn add_noise(&mut self, sigma: f64, seed: u64) {
        for (c, col) in self.values.iter_mut().enumerate() {
            let e = crate::record::signal::gaussian_noise(
                col.len(),
                sigma,
                seed.wrapping_add(c as u64 * 7919),
            );
            for (v, n) in col.iter_mut().zip(e) {
                *v += n;
            }
        }
    }

    /// CSV text that Python's `csv`, `pandas.read_csv` and
    /// `numpy.genfromtxt(names=True)` read with no options: the first line
    /// is the header, `t [s]` then one `name [unit]` cell per channel (just
    /// `name` when the channel has no unit), then one row of numbers per
    /// sample; nothing else.
    pub fn to_csv(&self) -> String {
        let mut s = String::with_capacity(self.t.len() * (12 + 20 * self.names.len()));
        s.push_str("t [s]");
        for (n, u) in self.names.iter().zip(&self.units) {
            s.push(',');
            s.push_str(&header_cell(n, u));
        }
        s.push('\n');
        for (i, t) in self.t.iter().enumerate() {
            s.push_str(&format!("{t}"));
            for col in &self.values {
                s.push_str(&format!(",{:e}", col[i]));
            }
            s.push('\n');
        }
        s
    }
}

/// One header cell of a trace CSV: `name [unit]`, or `name` without a unit.
pub fn header_cell(name: &str, unit: &str) -> String {
    if unit.trim().is_empty() {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    }
}

/// Period from crossings of a reference level, as a test engineer reads it
/// off a decay record: the level is the mean of the last quarter of the trace
/// (the equilibrium of a decay, the mean of a steady oscillation); crossings
/// in either direction are interpolated linearly between samples; half
/// cycles count from the first crossing for as long as their peak stays
/// above 5 % of the largest excursion (later ones are lost in beating and
/// round-off); the period is twice the mean half-cycle. Returns the period
/// and the number of half cycles used; `None` with fewer than two.
pub fn crossing_period(t: &[f64], v: &[f64]) -> (Option<f64>, usize) {
    if v.len() < 4 {
        return (None, 0);
    }
    let tail = &v[v.len() * 3 / 4..];
    let level = tail.iter().sum::<f64>() / tail.len() as f64;
    let amp = v.iter().map(|x| (x - level).abs()).fold(0.0, f64::max);
    if amp.is_nan() || amp <= 0.0 {
        return (None, 0);
    }
    // (time of crossing, index of the sample after it)
    let mut crossings: Vec<(f64, usize)> = Vec::new();
    for i in 1..v.len() {
        let (a, b) = (v[i - 1] - level, v[i] - level);
        if (a < 0.0 && b >= 0.0) || (a >= 0.0 && b < 0.0) {
            crossings.push((t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a), i));
        }
    }
    let mut halves = 0;
    for w in crossings.windows(2) {
        let peak = v[w[0].1..w[1].1]
            .iter()
            .map(|x| (x - level).abs())
            .fold(0.0, f64::max);
        if peak < 0.05 * amp {
            break;
        }
        halves += 1;
    }
    if halves < 2 {
        return (None, halves);
    }
    let period = 2.0 * (crossings[halves].0 - crossings[0].0) / halves as f64;
    (Some(period), halves)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn period_of_a_decaying_cosine() {
        let t: Vec<f64> = (0..4000).map(|i| i as f64 * 0.005).collect();
        let w = 2.0 * std::f64::consts::PI / 1.16;
        let v: Vec<f64> = t.iter().map(|x| (-0.3 * x).exp() * (w * x).cos()).collect();
        let (p, n) = crossing_period(&t, &v);
        assert!((p.unwrap() - 1.16).abs() < 5e-4, "{p:?}");
        assert!(n >= 10);
        let flat = vec![1.0; 100];
        assert_eq!(crossing_period(&t[..100], &flat).0, None);
    }
}

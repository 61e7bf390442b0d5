//! Speed where the dynamics allow it: the fits of a diagnosis run on a
//! decimated copy of each record, with an RK4 step longer than the
//! diagram's when the diagram's own solution shows it makes no difference.
//!
//! This module owns that choice ([`decimate`], its account [`Decimation`],
//! [`RecordDecimation`] and [`FitStep`]); the search itself is
//! [`super::diagnose`]'s.
//!
//! **Records.** A record sampled far above its dynamics carries the same
//! information on the coefficients in every m-th sample as in all of them,
//! at a fraction of the cost of each fit. The factor m of each record is
//! read off the record itself: the largest m that keeps
//! - at least [`SAMPLES_PER_PERIOD`] samples per shortest response period
//!   (from the mean-level crossings of each channel,
//!   [`crate::engine::crossing_period`]), and
//! - at least [`SAMPLES_PER_BAND`] samples per period of the highest
//!   frequency that stands out of the noise in any channel (a Welch
//!   periodogram, Hann window; a bin stands out where, in some segment, its
//!   power is more than [`BAND_THRESHOLD`] times the power white noise of
//!   the channel's σ puts there: the decimated Nyquist frequency is then at
//!   least four times the record's bandwidth, so nothing of the signal
//!   aliases), and
//! - at least [`MIN_KEPT`] samples in the record.
//!
//! A record without at least two half-periods of motion, or whose dynamics
//! are already at fewer than 2 × [`SAMPLES_PER_PERIOD`] samples per period,
//! is left as it is. Samples are *picked*, not averaged, so the noise of
//! each sample, σ (estimated on the full-rate record, where the fourth
//! differences see only the noise), is unchanged.
//!
//! **Step.** When no step is given, the fits integrate with the diagram's
//! `run.dt`. A step that resolves the dynamics far better than the noise
//! needs costs time for nothing: the longest "round" step (1, 2, 2.5, 5 × 10ᵏ s)
//! up to the decimated sample interval (and [`SAMPLES_PER_PERIOD`] steps
//! per shortest period) is taken instead, provided the diagram as given,
//! started at every record's first samples, runs the same at that step and
//! at half of it to within [`STEP_TOLERANCE`] × σ at every (decimated)
//! sample: RK4's global error, ∝ dt⁴, is then below 1/15 of that.
//! A step given by the caller is kept.

use crate::engine::{Machine, Program, RunSettings, crossing_period, simulate_at};
use crate::record::Trimmed;
use serde::Serialize;

/// Samples kept at least per shortest response period of a record.
pub const SAMPLES_PER_PERIOD: f64 = 50.0;
/// Samples kept at least per period of the highest frequency that stands
/// out of the noise.
pub const SAMPLES_PER_BAND: f64 = 8.0;
/// A periodogram bin stands out of the noise where its power is this many
/// times white noise's (exponentially distributed: e⁻²⁵ ≈ 1e-11 the
/// chance that noise alone does it in one bin of one segment).
pub const BAND_THRESHOLD: f64 = 25.0;
/// Samples kept at least in each decimated record.
pub const MIN_KEPT: usize = 400;
/// Largest difference (× the channel's σ) allowed between the diagram's
/// solutions at the chosen step and at half of it.
pub const STEP_TOLERANCE: f64 = 0.02;
/// Segment length of the periodogram (samples): [`SEGMENT`], or
/// [`SHORT_SEGMENT`] for records of fewer than four segments.
const SEGMENT: usize = 1024;
/// See [`SEGMENT`].
const SHORT_SEGMENT: usize = 256;

/// How one record was decimated for the fits.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RecordDecimation {
    /// The record, by position in the records given (from 0).
    #[serde(serialize_with = "crate::json::record_index")]
    pub record: usize,
    /// Every `factor`-th sample is kept (1: the record as it is).
    pub factor: usize,
    /// The record's mean sample rate (Hz).
    pub from_hz: f64,
    /// The rate the fits see (Hz).
    pub to_hz: f64,
    /// Samples of the full record (per channel).
    pub samples_from: usize,
    /// Samples the fits see (per channel).
    pub samples_to: usize,
    /// The shortest response period of the record's channels (s), from
    /// their crossings; `None` when no channel shows two half-periods.
    pub shortest_period_s: Option<f64>,
    /// The highest frequency standing out of the noise in any channel (Hz).
    pub bandwidth_hz: Option<f64>,
    /// Why this factor, in words.
    pub reason: String,
}

/// The RK4 step of the fits.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FitStep {
    /// The step the fits use (s).
    pub dt: f64,
    /// The diagram's `run.dt` (s).
    pub diagram_dt: f64,
    /// Whether seda chose `dt` (longer than the diagram's), rather than
    /// keeping the diagram's or the caller's step.
    pub chosen: bool,
    /// For a chosen step: the largest difference between the diagram's
    /// solutions at `dt` and at `dt`/2, in units of the channel's σ.
    pub check: Option<f64>,
    /// Why this step, in words.
    pub reason: String,
}

/// What [`decimate`] did, for the report.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Decimation {
    /// Per record, in the order given.
    pub records: Vec<RecordDecimation>,
    /// The fits' RK4 step.
    pub step: FitStep,
}

impl Decimation {
    /// Whether any record was decimated or the step changed.
    pub fn applied(&self) -> bool {
        self.step.chosen || self.records.iter().any(|r| r.factor > 1)
    }

    /// The account in words: one line per decimated record and one for a
    /// chosen step, e.g. "decimated 100 Hz → 20 Hz for the fits (the
    /// shortest period is 254 samples)".
    pub fn lines(&self, names: &[String]) -> Vec<String> {
        let mut out = Vec::new();
        for r in self.records.iter().filter(|r| r.factor > 1) {
            let name = names.get(r.record).map(String::as_str).unwrap_or("?");
            out.push(format!(
                "{name}: decimated {} Hz → {} Hz for the fits ({})",
                round_hz(r.from_hz),
                round_hz(r.to_hz),
                r.reason
            ));
        }
        if self.step.chosen {
            out.push(self.step.reason.clone());
        }
        out
    }
}

/// A rate for the text: whole hertz from 10 Hz up, else three decimals
/// without trailing zeros.
fn round_hz(f: f64) -> String {
    if f >= 10.0 {
        format!("{f:.0}")
    } else {
        let s = format!("{f:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The records the fits use and their step.
#[derive(Debug, Clone)]
pub struct Decimated {
    /// The records, decimated where [`Decimation::records`] says so (the
    /// others as given); each channel keeps the σ of the full record.
    pub records: Vec<Trimmed>,
    /// The step for the fits: `Some` chosen step, else the step given.
    pub dt: Option<f64>,
    /// What was done, for the report.
    pub report: Decimation,
}

/// Decimate `records` for the fits of a diagnosis of `program` (the
/// diagram as given) and choose the fits' RK4 step when `dt` is `None`
/// (module header). Records with too few samples per period, and a step
/// given by the caller, are left as they are.
pub fn decimate(program: &Program, records: &[Trimmed], dt: Option<f64>) -> Decimated {
    let mut out = Vec::with_capacity(records.len());
    let mut reports = Vec::with_capacity(records.len());
    for (i, rec) in records.iter().enumerate() {
        let d = factor_of(i, rec);
        out.push(if d.factor > 1 {
            pick(rec, d.factor)
        } else {
            rec.clone()
        });
        reports.push(d);
    }
    let step = choose_step(program, &out, &reports, dt);
    let dt = if step.chosen { Some(step.dt) } else { dt };
    Decimated {
        records: out,
        dt,
        report: Decimation {
            records: reports,
            step,
        },
    }
}

/// The records as given and the step given (or the diagram's): what the
/// fits use when decimation is off.
pub fn as_given(program: &Program, records: &[Trimmed], dt: Option<f64>) -> Decimated {
    let reports = records
        .iter()
        .enumerate()
        .map(|(i, rec)| {
            let n = rec.channels.first().map_or(0, |c| c.t.len());
            let mut d = factor_of(i, rec);
            d.factor = 1;
            d.to_hz = d.from_hz;
            d.samples_to = n;
            d.reason = "kept as it is: decimation is off".into();
            d
        })
        .collect();
    let diagram_dt = program.run.dt;
    let step = FitStep {
        dt: dt.unwrap_or(diagram_dt),
        diagram_dt,
        chosen: false,
        check: None,
        reason: match dt {
            Some(dt) => format!("RK4 step {dt} s, as given"),
            None => format!("RK4 step {diagram_dt} s, the diagram's"),
        },
    };
    Decimated {
        records: records.to_vec(),
        dt,
        report: Decimation {
            records: reports,
            step,
        },
    }
}

/// Every `m`-th sample of every channel, from the first.
fn pick(rec: &Trimmed, m: usize) -> Trimmed {
    let mut r = rec.clone();
    for ch in &mut r.channels {
        ch.t = ch.t.iter().step_by(m).copied().collect();
        ch.v = ch.v.iter().step_by(m).copied().collect();
    }
    r
}

/// The decimation factor of one record, from its own content.
fn factor_of(index: usize, rec: &Trimmed) -> RecordDecimation {
    let n = rec
        .channels
        .iter()
        .map(|c| c.t.len().min(c.v.len()))
        .min()
        .unwrap_or(0);
    let t = rec.channels.first().map(|c| &c.t[..]).unwrap_or(&[]);
    let span = if n > 1 { t[n - 1] - t[0] } else { 0.0 };
    let fs = if span > 0.0 {
        (n - 1) as f64 / span
    } else {
        0.0
    };
    let mut d = RecordDecimation {
        record: index,
        factor: 1,
        from_hz: fs,
        to_hz: fs,
        samples_from: n,
        samples_to: n,
        shortest_period_s: None,
        bandwidth_hz: None,
        reason: String::new(),
    };
    if !(fs.is_finite() && fs > 0.0) || n < 2 * MIN_KEPT {
        d.reason = format!("{n} samples: kept as they are");
        return d;
    }
    // a sample that is not a number stays, for the fit to report it
    let finite = rec
        .channels
        .iter()
        .all(|c| c.t.iter().chain(&c.v).all(|x| x.is_finite()) && c.t.len() == c.v.len());
    if !finite {
        d.reason =
            "samples that are not finite numbers (or ragged channels): kept as they are".into();
        return d;
    }
    let period = rec
        .channels
        .iter()
        .filter_map(|c| crossing_period(&c.t[..n], &c.v[..n]).0)
        .filter(|p| p.is_finite() && *p > 0.0)
        .fold(None, |a: Option<f64>, p| Some(a.map_or(p, |a| a.min(p))));
    let band = rec
        .channels
        .iter()
        .map(|c| bandwidth(&c.v[..n], c.noise, fs))
        .fold(None, |a: Option<f64>, b| match (a, b) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        });
    d.shortest_period_s = period;
    d.bandwidth_hz = band;
    let Some(period) = period else {
        d.reason = "no channel shows two half-periods of motion: kept as it is".into();
        return d;
    };
    let per_period = period * fs;
    let by_period = (per_period / SAMPLES_PER_PERIOD).floor();
    let by_band = match band {
        Some(b) if b > 0.0 => (fs / (SAMPLES_PER_BAND * b)).floor(),
        // nothing stands out of the noise but the motion itself
        _ => f64::INFINITY,
    };
    let by_length = (n / MIN_KEPT) as f64;
    let m = by_period.min(by_band).min(by_length).max(1.0) as usize;
    d.factor = m;
    d.to_hz = fs / m as f64;
    d.samples_to = n.div_ceil(m);
    let band_text = band
        .map(|b| {
            format!(
                ", the highest frequency above the noise {b:.2} Hz is {:.0} samples",
                d.to_hz / b
            )
        })
        .unwrap_or_default();
    d.reason = if m > 1 {
        format!(
            "the shortest period, {period:.2} s, is {per_period:.0} samples; {:.0} after{band_text}",
            per_period / m as f64
        )
    } else {
        format!(
            "kept as it is: the shortest period, {period:.2} s, is {per_period:.0} samples{}",
            if by_period >= 2.0 && by_band < 2.0 {
                band_text
            } else {
                String::new()
            }
        )
    };
    d
}

/// The highest frequency (Hz) at which `v` (sampled at `fs`) has a
/// periodogram bin above [`BAND_THRESHOLD`] × the noise level, in any
/// segment of [`SEGMENT`] samples (a 4-term Blackman–Harris window, whose
/// side lobes, −92 dB, keep a line's leakage under the noise beyond its
/// main lobe of ±4 bins; half overlap; the segment's mean removed). The noise level is the larger of white noise of σ =
/// `noise` and the floor the periodogram shows itself (the median over the
/// upper half of the band and every segment, ÷ ln 2: the mean of an
/// exponential), so that a σ estimated below the broadband noise (a
/// quantised record) does not make noise stand out. `None` when the record
/// is shorter than a segment.
fn bandwidth(v: &[f64], noise: f64, fs: f64) -> Option<f64> {
    let l = if v.len() >= 4 * SEGMENT {
        SEGMENT
    } else {
        SHORT_SEGMENT
    };
    if v.len() < l {
        return None;
    }
    let w: Vec<f64> = (0..l)
        .map(|j| {
            let x = 2.0 * std::f64::consts::PI * j as f64 / l as f64;
            0.35875 - 0.48829 * x.cos() + 0.14128 * (2.0 * x).cos() - 0.01168 * (3.0 * x).cos()
        })
        .collect();
    let w2: f64 = w.iter().map(|x| x * x).sum();
    let (cos, sin): (Vec<f64>, Vec<f64>) = (0..l)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / l as f64;
            (a.cos(), a.sin())
        })
        .unzip();
    // power[segment][bin], bins 1..=l/2
    let mut power: Vec<Vec<f64>> = Vec::new();
    let mut seg = vec![0.0; l];
    let mut start = 0;
    while start + l <= v.len() {
        let s = &v[start..start + l];
        let mean = s.iter().sum::<f64>() / l as f64;
        for j in 0..l {
            seg[j] = (s[j] - mean) * w[j];
        }
        let row: Vec<f64> = (1..=l / 2)
            .map(|k| {
                let (mut re, mut im) = (0.0, 0.0);
                let mut idx = 0usize;
                for &x in &seg {
                    re += x * cos[idx];
                    im -= x * sin[idx];
                    idx += k;
                    if idx >= l {
                        idx -= l;
                    }
                }
                re * re + im * im
            })
            .collect();
        power.push(row);
        start += l / 2;
    }
    let mut upper: Vec<f64> = power
        .iter()
        .flat_map(|row| row[l / 4..].iter().copied())
        .filter(|p| p.is_finite())
        .collect();
    upper.sort_by(f64::total_cmp);
    let floor = upper.get(upper.len() / 2).copied().unwrap_or(0.0) / std::f64::consts::LN_2;
    let white = if noise.is_finite() {
        noise * noise * w2
    } else {
        0.0
    };
    let level = BAND_THRESHOLD * floor.max(white);
    if level.is_nan() || level <= 0.0 {
        return None;
    }
    let highest = power
        .iter()
        .filter_map(|row| row.iter().rposition(|&p| p > level))
        .max()
        .map_or(0, |k| k + 1);
    Some(highest as f64 * fs / l as f64)
}

/// Round steps (1, 2, 2.5, 5 × 10ᵏ s) in (lo, hi], longest first.
fn round_steps(lo: f64, hi: f64) -> Vec<f64> {
    let mut out = Vec::new();
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return out;
    }
    let mut e = hi.log10().floor() as i32 + 1;
    while out.len() < 32 {
        for m in [5.0, 2.5, 2.0, 1.0] {
            // division by an exact power of ten: the nearest double
            let s = if e >= 0 {
                m * 10f64.powi(e)
            } else {
                m / 10f64.powi(-e)
            };
            if s <= hi * (1.0 + 1e-12) && s > lo * (1.0 + 1e-9) {
                out.push(s);
            }
        }
        if 10f64.powi(e) <= lo {
            break;
        }
        e -= 1;
    }
    out
}

/// The fits' step: the caller's, else the longest round step the diagram's
/// solution allows (module header), else the diagram's.
fn choose_step(
    program: &Program,
    records: &[Trimmed],
    dec: &[RecordDecimation],
    dt: Option<f64>,
) -> FitStep {
    let diagram_dt = program.run.dt;
    let keep = |dt: f64, reason: String| FitStep {
        dt,
        diagram_dt,
        chosen: false,
        check: None,
        reason,
    };
    if let Some(dt) = dt {
        return keep(dt, format!("RK4 step {dt} s, as given"));
    }
    // at most the (decimated) sample interval and a fiftieth of the
    // shortest period of every record, and a tenth of the shortest record
    let mut hi = f64::INFINITY;
    for (rec, d) in records.iter().zip(dec) {
        if d.to_hz > 0.0 {
            hi = hi.min(1.0 / d.to_hz);
        }
        if let Some(p) = d.shortest_period_s {
            hi = hi.min(p / SAMPLES_PER_PERIOD);
        } else {
            hi = hi.min(diagram_dt);
        }
        if let Some(c) = rec.channels.first()
            && let (Some(a), Some(b)) = (c.t.first(), c.t.last())
        {
            hi = hi.min(0.1 * (b - a));
        }
    }
    // sample intervals of a jittered clock are a little off the nominal
    for step in round_steps(diagram_dt, hi * (1.0 + 1e-3)) {
        if let Some(worst) = step_difference(program, records, step)
            && worst <= STEP_TOLERANCE
        {
            return FitStep {
                dt: step,
                diagram_dt,
                chosen: true,
                check: Some(worst),
                reason: format!(
                    "RK4 step {step} s for the fits (the diagram's is {diagram_dt} s): the diagram as given runs the same at {step} s and {} s to {worst:.3} σ",
                    step / 2.0
                ),
            };
        }
    }
    keep(
        diagram_dt,
        format!("RK4 step {diagram_dt} s, the diagram's"),
    )
}

/// The largest difference, over every record's (decimated) samples and
/// channels in units of the channel's σ, between the diagram's solutions at
/// `step` and `step`/2, started at each record's first samples; `None` when
/// a run fails.
fn step_difference(program: &Program, records: &[Trimmed], step: f64) -> Option<f64> {
    let mut m = Machine::new(program, program.pot_values(&[])).ok()?;
    let mut worst = 0.0f64;
    for rec in records {
        let times = &rec.channels.first()?.t;
        let x0 = start_state(program, m.initial_state(), rec);
        let mut runs = Vec::with_capacity(2);
        for h in [step, step / 2.0] {
            let run = RunSettings {
                t_end: times.last().copied()?.max(h),
                dt: h,
                sample: h,
                limit: program.run.limit,
            };
            runs.push(simulate_at(&mut m, &x0, &run, times).ok()?.values);
        }
        for ch in &rec.channels {
            let tc = program.channels.iter().position(|c| c.name == ch.name)?;
            let sigma = ch.noise;
            if !(sigma.is_finite() && sigma > 0.0) {
                return None;
            }
            for (a, b) in runs[0].get(tc)?.iter().zip(runs[1].get(tc)?) {
                let d = (a - b).abs() / sigma;
                if !d.is_finite() {
                    return None;
                }
                worst = worst.max(d);
            }
        }
    }
    Some(worst)
}

/// The diagram's initial state with each recorded state (and its velocity
/// integrator) started at the record's first samples.
fn start_state(program: &Program, mut x0: Vec<f64>, rec: &Trimmed) -> Vec<f64> {
    for ch in &rec.channels {
        let Some(c) = program.channels.iter().find(|c| c.name == ch.name) else {
            continue;
        };
        let Some(pos) = program.states.iter().position(|s| s.slot == c.slot) else {
            continue;
        };
        let (period, _) = crossing_period(&ch.t, &ch.v);
        let dt = if ch.t.len() > 1 {
            (ch.t[ch.t.len() - 1] - ch.t[0]) / (ch.t.len() - 1) as f64
        } else {
            1.0
        };
        let k = period
            .map(|p| (p / 8.0 / dt).round() as usize)
            .unwrap_or(8)
            .clamp(5, 200)
            .min(ch.t.len());
        let (x, v) = crate::record::signal::start_value_and_slope(&ch.t, &ch.v, k);
        x0[pos] = x;
        let deriv = program.states[pos].deriv_slot;
        if let Some(vi) = program.states.iter().position(|s| s.slot == deriv) {
            x0[vi] = v;
        }
    }
    x0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::Channel;

    fn record(fs: f64, t_end: f64, f: &dyn Fn(f64) -> f64, noise: f64) -> Trimmed {
        let n = (t_end * fs) as usize + 1;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
        // deterministic noise: a fixed-seed LCG, uniform scaled to σ
        let mut s = 12345u64;
        let v: Vec<f64> = t
            .iter()
            .map(|&t| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                f(t) + u * noise * 12f64.sqrt()
            })
            .collect();
        Trimmed {
            path: "r.csv".into(),
            t0: 0.0,
            channels: vec![Channel {
                name: "x".into(),
                column: "x".into(),
                t,
                v,
                noise,
                quantum: 0.0,
            }],
        }
    }

    #[test]
    fn a_slow_decay_sampled_fast_keeps_fifty_samples_per_period() {
        // a 2.54-s decay at 100 Hz (KVLCC2 roll): 254 samples per period, factor 5
        let w = 2.0 * std::f64::consts::PI / 2.54;
        let r = record(
            100.0,
            60.0,
            &|t| 0.1 * (-0.02 * t).exp() * (w * t).cos(),
            1e-4,
        );
        let d = factor_of(0, &r);
        assert_eq!(d.factor, 5, "{d:?}");
        assert!((d.to_hz - 20.0).abs() < 1e-9);
        let p = pick(&r, d.factor);
        assert_eq!(p.channels[0].t.len(), d.samples_to);
        assert_eq!(p.channels[0].t[1], r.channels[0].t[5]);
        assert_eq!(p.channels[0].noise, r.channels[0].noise);
    }

    #[test]
    fn a_harmonic_above_the_noise_limits_the_factor() {
        // the same decay with a 3 Hz component well above the noise: 20 Hz
        // would put it at 6.7 samples per period, under 8
        let w = 2.0 * std::f64::consts::PI / 2.5;
        let h = 2.0 * std::f64::consts::PI * 3.0;
        let r = record(
            100.0,
            60.0,
            &|t| 0.1 * (-0.02 * t).exp() * (w * t).cos() + 0.01 * (h * t).sin(),
            1e-4,
        );
        let d = factor_of(0, &r);
        // the line, within the window's main lobe (±4 bins of 0.1 Hz)
        let b = d.bandwidth_hz.unwrap();
        assert!((3.0..=3.45).contains(&b), "{d:?}");
        assert!(d.to_hz >= SAMPLES_PER_BAND * b, "{d:?}");
        assert_eq!(d.factor, (100.0 / (SAMPLES_PER_BAND * b)).floor() as usize);
        assert!(d.factor < 5, "{d:?}");
    }

    #[test]
    fn fifty_samples_per_period_is_left_alone() {
        // Hallberg-like: a 1.15-s period at 50 Hz (57 samples per period)
        let w = 2.0 * std::f64::consts::PI / 1.15;
        let r = record(
            50.0,
            30.0,
            &|t| 0.02 * (-0.1 * t).exp() * (w * t).cos(),
            1e-4,
        );
        let d = factor_of(0, &r);
        assert_eq!(d.factor, 1, "{d:?}");
    }

    fn roll() -> (Program, crate::model::Diagram) {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/roll_decay.yaml");
        (
            crate::diagram::load(&path).unwrap().program,
            crate::diagram::load_flat(&path).unwrap(),
        )
    }

    #[test]
    fn the_chosen_step_runs_the_diagram_as_its_own_step_does() {
        // RK4's global error ∝ dt⁴: at the chosen step the diagram's
        // solution is within the tolerance of the solution at its own
        // (12.5× shorter) step, not only of the one at half the step
        let (program, _) = roll();
        let rec = crate::bench::synthetic_roll_decay(&program).unwrap();
        let d = decimate(&program, std::slice::from_ref(&rec), None);
        let step = &d.report.step;
        assert!(step.chosen && step.dt > program.run.dt, "{step:?}");
        assert!(step.check.unwrap() <= STEP_TOLERANCE);
        let fine = step_difference(&program, &d.records, program.run.dt).unwrap();
        assert!(fine < 1e-3 * STEP_TOLERANCE, "{fine}");
        let mut m = Machine::new(&program, program.pot_values(&[])).unwrap();
        let r = &d.records[0];
        let x0 = start_state(&program, m.initial_state(), r);
        let times = &r.channels[0].t;
        let mut at = |h: f64| {
            let run = RunSettings {
                t_end: times[times.len() - 1],
                dt: h,
                sample: h,
                limit: 1e9,
            };
            simulate_at(&mut m, &x0, &run, times).unwrap().values[0].clone()
        };
        let (coarse, own) = (at(step.dt), at(program.run.dt));
        let worst = coarse
            .iter()
            .zip(&own)
            .map(|(a, b)| (a - b).abs() / r.channels[0].noise)
            .fold(0.0, f64::max);
        assert!(worst <= 16.0 / 15.0 * STEP_TOLERANCE, "{worst}");
    }

    #[test]
    fn a_decimated_195_s_decay_still_gives_its_concealed_restoring() {
        let (program, file) = roll();
        let rec = crate::bench::synthetic_roll_decay(&program).unwrap();
        let r = super::super::diagnose(
            &file,
            std::slice::from_ref(&rec),
            &super::super::DiagnoseOptions::default(),
            &|_| {},
        )
        .unwrap();
        let d = &r.decimation.records[0];
        assert_eq!((d.factor, d.samples_from), (5, 19_501), "{d:?}");
        assert_eq!(r.samples, d.samples_to);
        let first = &r.findings[0];
        assert!(first.accepted, "{first:?}");
        assert_eq!(first.physics, "nonlinear_restoring_cubic");
        let c3 = &first.fitted[0];
        let se = c3.stderr.unwrap();
        assert!((c3.value - 0.86).abs() < 2.5 * se, "{c3:?}");
        // the noise is the full record's
        assert_eq!(r.noise[0].noise, rec.channels[0].noise);
    }

    #[test]
    fn round_steps_are_longest_first_within_the_bounds() {
        let s = round_steps(0.002, 0.05);
        assert_eq!(s, vec![0.05, 0.025, 0.02, 0.01, 0.005, 0.0025]);
        assert!(round_steps(0.01, 0.01).is_empty());
    }
}

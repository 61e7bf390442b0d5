//! The usable window of a decay record: where the free motion begins (the
//! release) and where it stops being usable (the end), per channel and for
//! the record, with the reason for each choice and warnings where the
//! choice is ambiguous. Entry point: [`find`].
//!
//! Method (no paper equation; the criteria are stated here). A free,
//! weakly damped oscillation sampled at interval h obeys, over a stretch of
//! a period or two, the linear recursion of a second-order system,
//! x[n+s] = a₁ x[n] + a₂ x[n−s] + c (stride s ≈ T/20, T the period from
//! the crossings). The recursion is fitted by least squares on the first
//! period and a half of certain free motion (after the first crossing of
//! the equilibrium — the median of the record's middle half — that follows
//! the largest excursion); its residual,
//! against its own robust scale (1.4826 × median absolute residual), tells
//! free motion (residual at noise level) from anything else:
//! - **release**, walking back from there: the last centre whose
//!   residual breaks the recursion (|z| > 4 on two neighbours, or > 8)
//!   marks the last sample that is not free. A hold (the signal constant
//!   within noise) has no restoring acceleration, a heel-up by hand has the
//!   hand's; both break it. The break is refined to the sample by
//!   intersecting a straight line through the samples before it with a
//!   quadratic through the free motion after it. No break: the record
//!   starts free.
//! - **end**, walking forward with the recursion re-fitted every quarter
//!   period on the period and a half behind: a sudden, lasting break (a
//!   step of the mean, a new motion: the carriage stopping) or a spike
//!   after which the motion does not continue; a channel going flat (a run
//!   of T/8 or longer of one value while the motion was ≥ 10 σ); or the
//!   decay's amplitude at its own frequency (over a sliding period) falling
//!   below 3 σ of the noise ([`super::signal::noise_sigma`]).
//!
//! Units: times in s (record time), values in the record's own unit (the
//! criteria are relative to each channel's noise and amplitude).

use super::signal::{median, noise_sigma, quantum};
use std::fmt;

/// Why the release was put where it is.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReleaseReason {
    /// The end of a hold plateau: the signal was constant within noise at
    /// `level` (record unit), then the free motion began.
    HoldEnd {
        /// The held level.
        level: f64,
    },
    /// The end of a dynamic heel-up: the model was moved by hand (pushed or
    /// rolled up) and let go; the free motion begins here.
    HeelUp,
    /// The record starts with the free motion (a hand release before the
    /// recording started).
    RecordStart,
    /// The record starts free after a short transient (under a quarter
    /// period) that is not.
    AfterTransient,
}

impl fmt::Display for ReleaseReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReleaseReason::HoldEnd { level } => {
                write!(f, "the end of the hold plateau at {level:.4e}")
            }
            ReleaseReason::HeelUp => write!(
                f,
                "the end of a heel-up by hand: the free motion begins here"
            ),
            ReleaseReason::RecordStart => write!(f, "the record starts free (no hold)"),
            ReleaseReason::AfterTransient => {
                write!(f, "the first sample after a start transient")
            }
        }
    }
}

/// Why the usable decay ends where it does.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// The record ends with the decay still above the noise.
    RecordEnd,
    /// A sudden change of the mean level (a step): the carriage stopping,
    /// the model touched.
    Step,
    /// A spike after which the motion does not continue as before.
    Spike,
    /// A sudden change of the motion itself (period, a new low-frequency
    /// motion).
    NewMotion,
    /// The channel goes flat (clipped, or the gauge stopped).
    Flat,
    /// The decay sinks into the noise: its amplitude falls below 3 σ.
    NoiseFloor,
}

impl fmt::Display for EndReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            EndReason::RecordEnd => "the record ends",
            EndReason::Step => "a step of the mean level (the carriage stopping?)",
            EndReason::Spike => "a spike, after which the motion changes",
            EndReason::NewMotion => "a sudden change of the motion (period or a new slow motion)",
            EndReason::Flat => "the channel goes flat (clipped, or the gauge stopped)",
            EndReason::NoiseFloor => "the decay sinks into the noise (amplitude < 3 σ)",
        })
    }
}

/// The window found in one channel.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ChannelWindow {
    /// The channel (record column).
    pub channel: String,
    /// Sample index of the release.
    pub release: usize,
    /// Its record time (s).
    pub t_release: f64,
    /// Why there.
    pub release_reason: ReleaseReason,
    /// How sharply the motion before the release breaks the free motion's
    /// recursion (largest |z| at the break; 0 when the record starts free).
    pub release_strength: f64,
    /// Sample index of the last usable sample.
    pub end: usize,
    /// Its record time (s).
    pub t_end: f64,
    /// Why there.
    pub end_reason: EndReason,
    /// Largest excursion from equilibrium over the noise σ.
    pub snr: f64,
    /// Apparent period (s).
    pub period: f64,
}

/// The usable window of a record: release and end, the channel that
/// decided each, every channel's own, and warnings.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Window {
    /// Sample index of the release.
    pub release: usize,
    /// Its record time (s).
    pub t_release: f64,
    /// Why there.
    pub release_reason: ReleaseReason,
    /// The channel that decided the release (the largest excursion over
    /// its noise).
    pub release_channel: String,
    /// Sample index of the last usable sample.
    pub end: usize,
    /// Its record time (s).
    pub t_end: f64,
    /// Why there.
    pub end_reason: EndReason,
    /// The channel that decided the end.
    pub end_channel: String,
    /// Every channel's own window.
    pub channels: Vec<ChannelWindow>,
    /// Ambiguous choices, said.
    pub warnings: Vec<String>,
}

impl fmt::Display for Window {
    /// `release at 1.500 s (z: …); end at 9.98 s (z: …)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "release at {:.3} s ({}: {}); end at {:.3} s ({}: {})",
            self.t_release,
            self.release_channel,
            self.release_reason,
            self.t_end,
            self.end_channel,
            self.end_reason
        )
    }
}

/// Why no window can be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WindowError {
    /// Fewer samples than a decay needs (at least 32).
    #[error("{0} samples are too few to find a release and an end (at least 32)")]
    TooShort(usize),
    /// No channel moves more than 10 σ of its noise.
    #[error("no channel moves more than 10× its noise: there is no decay to find")]
    NotMoving,
}

/// Least-squares fit of x[n+s] = a₁ x[n] + a₂ x[n−s] + c over centres
/// `lo..hi`; `None` if singular or empty.
fn ar_fit(v: &[f64], s: usize, lo: usize, hi: usize) -> Option<[f64; 3]> {
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut aty = nalgebra::Vector3::<f64>::zeros();
    let mut k = 0;
    for n in lo.max(s)..hi.min(v.len().saturating_sub(s)) {
        let row = nalgebra::Vector3::new(v[n], v[n - s], 1.0);
        ata += row * row.transpose();
        aty += row * v[n + s];
        k += 1;
    }
    if k < 8 {
        return None;
    }
    let c = ata.lu().solve(&aty)?;
    Some([c[0], c[1], c[2]])
}

/// The recursion's residual at centre `n` (0 where a sample is missing).
fn ar_res(v: &[f64], s: usize, a: &[f64; 3], n: usize) -> f64 {
    if n < s || n + s >= v.len() {
        return 0.0;
    }
    v[n + s] - a[0] * v[n] - a[1] * v[n - s] - a[2]
}

/// Robust scale of the recursion's residual over centres `lo..hi`.
fn ar_scale(v: &[f64], s: usize, a: &[f64; 3], lo: usize, hi: usize, floor: f64) -> f64 {
    let r: Vec<f64> = (lo.max(s)..hi.min(v.len().saturating_sub(s)))
        .map(|n| ar_res(v, s, a, n).abs())
        .collect();
    (1.4826 * median(&r)).max(floor)
}

/// Amplitude at angular frequency `w` of `v[i..j]` about its mean.
fn amplitude(t: &[f64], v: &[f64], i: usize, j: usize, w: f64) -> f64 {
    let n = (j - i) as f64;
    let m = v[i..j].iter().sum::<f64>() / n;
    let (mut c, mut s) = (0.0, 0.0);
    for k in i..j {
        c += (v[k] - m) * (w * t[k]).cos();
        s += (v[k] - m) * (w * t[k]).sin();
    }
    2.0 * (c * c + s * s).sqrt() / n
}

/// Least-squares polynomial (degree 1 or 2) through (t, v) over `i..j`,
/// in t − t_ref; `None` if singular.
fn poly(t: &[f64], v: &[f64], i: usize, j: usize, deg: usize, tr: f64) -> Option<Vec<f64>> {
    let k = j.saturating_sub(i);
    if k <= deg {
        return None;
    }
    let a = nalgebra::DMatrix::from_fn(k, deg + 1, |r, c| (t[i + r] - tr).powi(c as i32));
    let y = nalgebra::DVector::from_column_slice(&v[i..j]);
    let c = (a.transpose() * &a).lu().solve(&(a.transpose() * y))?;
    Some(c.iter().copied().collect())
}

/// One channel's window; `None` when it does not move above its noise.
fn channel(name: &str, t: &[f64], v: &[f64]) -> Option<ChannelWindow> {
    let n = v.len();
    let h = (t[n - 1] - t[0]) / (n - 1) as f64;
    let q = {
        let q = quantum(v);
        if q.is_finite() && q < f64::MAX {
            q
        } else {
            0.0
        }
    };
    let sigma = noise_sigma(v).max(q / 2.0).max(1e-300);
    // the equilibrium: the median of the middle half (robust to a hold at
    // the start and a carriage stop at the end)
    let eq = median(&v[n / 4..n * 3 / 4]);
    let (imax, dmax) = v
        .iter()
        .enumerate()
        .map(|(i, x)| (i, (x - eq).abs()))
        .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
    if dmax < 10.0 * sigma {
        return None;
    }
    let side = (v[imax] - eq).signum();
    // the first crossing of the equilibrium after the largest excursion
    let cross = (imax..n).find(|&i| (v[i] - eq) * side < 0.0)?;
    // the period from the crossings of the equilibrium after the largest
    // excursion (with a 3 σ hysteresis against noise chatter), up to 8
    let mut crossings: Vec<f64> = Vec::new();
    let mut state = side;
    for i in imax + 1..n {
        let d = v[i] - eq;
        if d * state < 0.0 && d.abs() > 3.0 * sigma {
            // interpolate the crossing between the last sample on the other side
            let j = (imax..i)
                .rev()
                .find(|&j| (v[j] - eq) * state > 0.0)
                .unwrap_or(i - 1);
            let (a0, a1) = (v[j] - eq, v[j + 1] - eq);
            let f = if a1 != a0 { a0 / (a0 - a1) } else { 0.0 };
            crossings.push(t[j] + f.clamp(0.0, 1.0) * (t[j + 1] - t[j]));
            state = -state;
            if crossings.len() >= 8 {
                break;
            }
        }
    }
    let period = if crossings.len() >= 2 {
        2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
    } else {
        ((t[n - 1] - t[imax]) / 2.0).max(20.0 * h)
    };
    let per = ((period / h).round() as usize).max(8);
    let s = ((per as f64 / 20.0).round() as usize).max(1);
    let anchor = (cross + s).min(n.saturating_sub(2 * s + 1));
    let fit_hi = (anchor + per * 3 / 2).min(n - s);
    let a = ar_fit(v, s, anchor, fit_hi)?;
    let floor = 0.5 * sigma;
    let sr = ar_scale(v, s, &a, anchor, fit_hi, floor);
    let z = |a: &[f64; 3], sr: f64, c: usize| ar_res(v, s, a, c) / sr;

    // ---- release: walk back from the anchor
    let mut bad = None;
    let mut c = anchor;
    while c > s {
        c -= 1;
        let zc = z(&a, sr, c).abs();
        let zp = z(&a, sr, c - 1).abs();
        if zc > 8.0 || (zc > 4.0 && zp > 4.0) {
            bad = Some(c);
            break;
        }
    }
    let (release, reason, strength) = match bad {
        None => (0, ReleaseReason::RecordStart, 0.0),
        Some(c) => {
            let strength = (c.saturating_sub(s).max(s)..=c)
                .map(|k| z(&a, sr, k).abs())
                .fold(0.0, f64::max);
            // the last sample not free (coarse): v[c − s] enters the break first
            let b = c - s;
            // refine: a line through the samples before, a quadratic after
            let w = s.max(3);
            let pre_hi = b;
            let pre_lo = pre_hi.saturating_sub(w);
            let post_lo = (b + s + 1).min(n - 1);
            let post_hi = (post_lo + (per / 8).max(4)).min(n);
            let tr = t[b];
            let mut r = (b + 1).min(n - 1);
            if let (Some(l), Some(p)) = (
                poly(t, v, pre_lo, pre_hi + 1, 1, tr),
                poly(t, v, post_lo, post_hi, 2, tr),
            ) {
                // p(x) − l(x) = 0 nearest to the coarse break, x = t − t[b]
                let (qa, qb, qc) = (p[2], p[1] - l[1], p[0] - l[0]);
                let span = t[(b + 2 * s + 1).min(n - 1)] - tr;
                let roots: Vec<f64> = if qa.abs() > 1e-300 {
                    let d = qb * qb - 4.0 * qa * qc;
                    if d >= 0.0 {
                        vec![(-qb + d.sqrt()) / (2.0 * qa), (-qb - d.sqrt()) / (2.0 * qa)]
                    } else {
                        vec![-qb / (2.0 * qa)]
                    }
                } else if qb.abs() > 1e-300 {
                    vec![-qc / qb]
                } else {
                    Vec::new()
                };
                if let Some(x) = roots
                    .into_iter()
                    .filter(|x| x.is_finite() && *x >= -h && *x <= span)
                    .min_by(|x, y| x.abs().total_cmp(&y.abs()))
                {
                    let tx = tr + x;
                    r = (pre_hi..n).find(|&i| t[i] >= tx - 0.5 * h).unwrap_or(b + 1);
                }
            }
            let mut r = r.min(anchor);
            // a hold: the last sample of the plateau (level from the samples
            // before the coarse break), where the next two leave it by 3 σ
            let plo = b.saturating_sub(s + (per / 8).max(5));
            let phi = b.saturating_sub(s).max(plo + 1);
            let plateau = &v[plo..phi];
            let plevel = median(plateau);
            let pspread = plateau
                .iter()
                .map(|x| (x - plevel).abs())
                .fold(0.0, f64::max);
            if phi - plo >= 5 && pspread <= 5.0 * sigma + q && (plevel - eq).abs() > 0.3 * dmax {
                let tol = 3.0 * sigma + q;
                if let Some(i) = (phi..anchor.min(n - 1))
                    .find(|&i| (v[i] - plevel).abs() > tol && (v[i + 1] - plevel).abs() > tol)
                {
                    r = i.saturating_sub(1).max(phi);
                }
            }
            // what came before: a plateau, a short transient or a heel-up
            let hold_lo = r.saturating_sub((per / 8).max(5));
            let before = &v[hold_lo..r];
            let level = median(before);
            let spread = before.iter().map(|x| (x - level).abs()).fold(0.0, f64::max);
            let reason = if r >= 5 && spread <= 5.0 * sigma + q && (level - eq).abs() > 0.3 * dmax {
                ReleaseReason::HoldEnd { level }
            } else if r < per / 4 {
                ReleaseReason::AfterTransient
            } else {
                ReleaseReason::HeelUp
            };
            (r, reason, strength)
        }
    };

    // ---- end: walk forward, the recursion re-fitted behind
    let mut end = n - 1;
    let mut why = EndReason::RecordEnd;
    let mut a_loc = a;
    let mut sr_loc = sr;
    let mut refit_at = anchor + per / 4;
    let last = n - s;
    let flat_len = (per / 8).max(5);
    let mut run_start = release;
    let mut amp_next = release;
    let omega = 2.0 * std::f64::consts::PI / period;
    let mut i = release + 1;
    while i < n {
        // flat: a run of one value while the motion was well above noise
        if (v[i] - v[run_start]).abs() > q.max(1e-12 * v[i].abs()) {
            run_start = i;
        } else if i - run_start + 1 >= flat_len {
            let lo = run_start.saturating_sub(per);
            let moving = lo < run_start && {
                let (mn, mx) = v[lo..run_start]
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                        (a.min(*x), b.max(*x))
                    });
                0.5 * (mx - mn) >= 10.0 * sigma
            };
            if moving {
                end = run_start.saturating_sub(1).max(release + 1);
                why = EndReason::Flat;
                break;
            }
        }
        // noise floor: the amplitude over the period starting here
        if i >= amp_next && i + per <= n {
            amp_next = i + (per / 4).max(1);
            if amplitude(t, v, i, i + per, omega) < 3.0 * sigma {
                end = (i + per / 2).min(n - 1);
                why = EndReason::NoiseFloor;
                break;
            }
        }
        // a sudden break of the recursion (centre c = i − s: v[i] newest)
        if i >= anchor + s && i - s < last {
            let c = i - s;
            if c >= refit_at && c > anchor + per {
                if let Some(a2) = ar_fit(v, s, c - per * 3 / 2, c) {
                    a_loc = a2;
                    sr_loc = ar_scale(v, s, &a_loc, c - per * 3 / 2, c, floor);
                }
                refit_at = c + (per / 4).max(1);
            }
            let zc = z(&a_loc, sr_loc, c).abs();
            let zn = if c + 1 < last {
                z(&a_loc, sr_loc, c + 1).abs()
            } else {
                0.0
            };
            if zc > 10.0 || (zc > 5.0 && zn > 5.0) {
                // does the motion go on as before after it (an outlier)?
                let lo = c + 2 * s + 2;
                let hi = (lo + per).min(last);
                let after: Vec<f64> = (lo..hi).map(|k| z(&a_loc, sr_loc, k).abs()).collect();
                let mean = |lo: usize, hi: usize| {
                    let hi = hi.min(n);
                    v[lo.min(hi)..hi].iter().sum::<f64>() / (hi - lo.min(hi)).max(1) as f64
                };
                let shift = (mean(i + 2 * s, i + 2 * s + per)
                    - mean(i.saturating_sub(per).max(release), i))
                .abs();
                let amp_here = amplitude(t, v, i.saturating_sub(per).max(release), i, omega);
                let outlier = after.len() >= 8
                    && after.iter().filter(|x| **x > 4.0).count() * 20 < after.len()
                    && shift < (10.0 * sigma).max(0.2 * amp_here);
                if !outlier {
                    end = (i - 1).max(release + 1);
                    // a step: the mean after differs from the equilibrium
                    let tail = &v[i.min(n - 1)..(i + per).min(n)];
                    let mean_after = tail.iter().sum::<f64>() / tail.len().max(1) as f64;
                    let amp_before = amplitude(t, v, i.saturating_sub(per).max(release), i, omega);
                    why = if (mean_after - eq).abs() > (0.5 * amp_before).max(10.0 * sigma) {
                        EndReason::Step
                    } else if after.len() >= 8 && median(&after) < 2.0 {
                        EndReason::Spike
                    } else {
                        EndReason::NewMotion
                    };
                    break;
                }
                // skip past the outlier
                i = c + 2 * s + 2;
                continue;
            }
        }
        i += 1;
    }
    Some(ChannelWindow {
        channel: name.to_string(),
        release,
        t_release: t[release],
        release_reason: reason,
        release_strength: strength,
        end,
        t_end: t[end],
        end_reason: why,
        snr: dmax / sigma,
        period,
    })
}

/// The usable window of a record with sample times `t` (s) and the
/// channels `(name, values)` to judge: each channel's release and end, and
/// the record's — the release of the channel with the largest excursion
/// over its noise; the earliest sudden end (step, spike, new motion, flat)
/// of any channel that moves at least a fifth as much, else the latest
/// noise floor or the record's end. Warns when the release is not sharp,
/// and when channels disagree.
///
/// # Errors
/// [`WindowError::TooShort`] under 32 samples; [`WindowError::NotMoving`]
/// when no channel moves above 10 σ of its noise.
pub fn find(t: &[f64], channels: &[(&str, &[f64])]) -> Result<Window, WindowError> {
    if t.len() < 32 {
        return Err(WindowError::TooShort(t.len()));
    }
    let found: Vec<ChannelWindow> = channels
        .iter()
        .filter(|(_, v)| v.len() == t.len())
        .filter_map(|(name, v)| channel(name, t, v))
        .collect();
    let Some(main) = found.iter().max_by(|a, b| a.snr.total_cmp(&b.snr)).cloned() else {
        return Err(WindowError::NotMoving);
    };
    let h = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let mut warnings = Vec::new();
    if main.release_reason != ReleaseReason::RecordStart && main.release_strength < 8.0 {
        warnings.push(format!(
            "{}: the release at {:.3} s is not sharp (the motion before it is nearly free, break {:.1}σ): check it, or give --from",
            main.channel, main.t_release, main.release_strength
        ));
    }
    let tol = (3.0 * h).max(0.05 * main.period);
    for c in found.iter().filter(|c| c.channel != main.channel) {
        if c.snr >= 0.2 * main.snr
            && c.release_strength >= 8.0
            && (c.t_release - main.t_release).abs() > tol
        {
            warnings.push(format!(
                "channels disagree on the release: {} at {:.3} s ({}), {} at {:.3} s ({}); {} is used",
                main.channel,
                main.t_release,
                main.release_reason,
                c.channel,
                c.t_release,
                c.release_reason,
                main.channel
            ));
        }
    }
    let strong: Vec<&ChannelWindow> = found.iter().filter(|c| c.snr >= 0.2 * main.snr).collect();
    let sudden = strong
        .iter()
        .filter(|c| {
            !matches!(c.end_reason, EndReason::RecordEnd | EndReason::NoiseFloor)
                && c.end > main.release
        })
        .min_by_key(|c| c.end);
    let chosen = match sudden {
        Some(c) => (*c).clone(),
        None => strong
            .iter()
            .max_by_key(|c| c.end)
            .map(|c| (*c).clone())
            .unwrap_or_else(|| main.clone()),
    };
    for c in &strong {
        if c.channel != chosen.channel
            && !matches!(c.end_reason, EndReason::RecordEnd | EndReason::NoiseFloor)
            && (c.t_end - chosen.t_end).abs() > main.period
        {
            warnings.push(format!(
                "channels disagree on the end: {} at {:.3} s ({}), {} at {:.3} s ({}); the earlier is used",
                chosen.channel, chosen.t_end, chosen.end_reason, c.channel, c.t_end, c.end_reason
            ));
        }
    }
    let end = chosen.end.max(main.release + 1).min(t.len() - 1);
    Ok(Window {
        release: main.release,
        t_release: t[main.release],
        release_reason: main.release_reason,
        release_channel: main.channel.clone(),
        end,
        t_end: t[end],
        end_reason: chosen.end_reason,
        end_channel: chosen.channel.clone(),
        channels: found,
        warnings,
    })
}

//! Honest uncertainties where the residual is not white (issue 11 item 6):
//! a heteroscedasticity-and-autocorrelation-consistent (HAC) sandwich
//! covariance of the fitted parameters, from the Jacobian and residuals
//! the fit already has — no refits.
//!
//! The nominal covariance (JᵀJ)⁻¹ χ²_red of [`super::fit`] assumes that the
//! weighted residuals r = (model − record)/σ are independent with one
//! variance. Where the model is wrong, r is a smooth, correlated signal and
//! the nominal errors are far too small (a fitted zero error of 1.815e-3 ±
//! 1.2e-5 against a true 1.2e-3). With the score of sample t, g_t =
//! Σ_channels J_tᵀ r_t (the channels of one record at one sample summed, so
//! that their cross-correlation counts), the sandwich is
//!
//! ```text
//! V = m/(m − p) · (JᵀJ)⁻¹ S (JᵀJ)⁻¹,
//! S = Σ_records Σ_{|k| ≤ L} w_k Σ_t g_t g_{t+k}ᵀ,   w_k = 1 − |k|/(L + 1)
//! ```
//!
//! (Newey & West 1987, Bartlett weights, which keep S positive
//! semi-definite; records are independent, so cross-record terms are
//! zero; m residuals, p parameters). S is computed exactly as
//! Σ_windows G Gᵀ/(L + 1) with G the sum of the scores over each window of
//! L + 1 consecutive samples (partial windows at both ends included): a
//! Bartlett triangle is the self-convolution of a box, so the cost is
//! (n + L)·p² per record, not n·L·p².
//!
//! The bandwidth L of a record is the largest of its channels' ([`bandwidth`]):
//! from the residual's autocorrelation ρ_k, 0 when |ρ₁| < 2/√n, else the
//! larger of Andrews' (1991) AR(1) plug-in for the Bartlett kernel,
//! 1.1447 (α n)^(1/3) with α = 4ρ₁²/((1 − ρ₁)²(1 + ρ₁)²), and the lag
//! before the first where |ρ_k| falls below 2/√n, extended while |ρ| comes back above 3/√n within one
//! oscillation period of ρ (four times the lag of its first zero
//! crossing), so that a residual oscillating at a modal frequency with a
//! slowly varying envelope is counted over its envelope's correlation
//! length, not over a quarter period; at most n/4 lags. On white residuals
//! L = 0 and S = Σ g_t g_tᵀ, the White (1980) estimator, which equals the
//! nominal covariance up to the noise of the estimate.
//!
//! Whiteness ([`Whiteness`]): a channel's residual is white when its lag-1
//! autocorrelation |ρ₁| ≤ 3/√n (within 3 standard errors of zero, white
//! noise giving ρ₁ ~ N(0, 1/n)); the fit's residual is white when every
//! channel of every record is. Where it is not, the standard error to use
//! is the larger of nominal and robust ([`super::FittedPot::uncertainty`]).

use nalgebra::DMatrix;
use serde::Serialize;

/// Lag-1 autocorrelation beyond which a channel's residual is not white,
/// in standard errors (1/√n) of white noise's lag-1 autocorrelation.
pub const WHITE_Z: f64 = 3.0;

/// Autocorrelation of `r` (mean removed) at lags 1..=`max_lag`: ρ_k =
/// Σ (r_i − r̄)(r_{i+k} − r̄) / Σ (r_i − r̄)² (the biased estimator).
/// Empty for fewer than 3 samples; zeros for a constant series.
pub fn autocorrelation(r: &[f64], max_lag: usize) -> Vec<f64> {
    let n = r.len();
    if n < 3 {
        return Vec::new();
    }
    let mean = r.iter().sum::<f64>() / n as f64;
    let d: Vec<f64> = r.iter().map(|x| x - mean).collect();
    let c0: f64 = d.iter().map(|x| x * x).sum();
    (1..=max_lag.min(n - 1))
        .map(|k| {
            if c0 <= 0.0 {
                return 0.0;
            }
            d.iter().zip(&d[k..]).map(|(a, b)| a * b).sum::<f64>() / c0
        })
        .collect()
}

/// In-place radix-2 FFT of (`re`, `im`), length a power of two; `inverse`
/// for the inverse transform without the 1/N.
fn fft(re: &mut [f64], im: &mut [f64], inverse: bool) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    // twiddles e^(∓2πik/n), k < n/2, computed once
    let twiddle: Vec<(f64, f64)> = (0..n / 2)
        .map(|k| (sign * std::f64::consts::TAU * k as f64 / n as f64).sin_cos())
        .collect();
    let mut len = 2;
    while len <= n {
        let stride = n / len;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (ws, wc) = twiddle[k * stride];
                let (a, b) = (start + k, start + k + len / 2);
                let (xr, xi) = (re[b] * wc - im[b] * ws, re[b] * ws + im[b] * wc);
                re[b] = re[a] - xr;
                im[b] = im[a] - xi;
                re[a] += xr;
                im[a] += xi;
            }
        }
        len <<= 1;
    }
}

/// [`autocorrelation`] by FFT (zero-padded to at least 2n, so that the
/// circular correlation is the linear one): O(n log n) instead of
/// O(n · max_lag), for long records; equal to rounding.
fn autocorrelation_fft(r: &[f64], max_lag: usize) -> Vec<f64> {
    let n = r.len();
    if n < 3 {
        return Vec::new();
    }
    let mean = r.iter().sum::<f64>() / n as f64;
    let size = (2 * n).next_power_of_two();
    let mut re = vec![0.0; size];
    let mut im = vec![0.0; size];
    for (a, x) in re.iter_mut().zip(r) {
        *a = x - mean;
    }
    fft(&mut re, &mut im, false);
    for (a, b) in re.iter_mut().zip(im.iter_mut()) {
        *a = *a * *a + *b * *b;
        *b = 0.0;
    }
    fft(&mut re, &mut im, true);
    let c0 = re[0];
    (1..=max_lag.min(n - 1))
        .map(|k| if c0 > 0.0 { re[k] / c0 } else { 0.0 })
        .collect()
}

/// The Bartlett bandwidth L (lags) for a residual series `r` (module docs):
/// 0 for a white series, at most n/4.
pub fn bandwidth(r: &[f64]) -> usize {
    let n = r.len();
    let max_lag = n / 4;
    if max_lag == 0 {
        return 0;
    }
    // white at lag 1: no need for the rest
    let rho1 = autocorrelation(r, 1).first().copied().unwrap_or(0.0);
    if rho1.abs() < 2.0 / (n as f64).sqrt() {
        return 0;
    }
    let rho = if max_lag > 64 {
        autocorrelation_fft(r, max_lag)
    } else {
        autocorrelation(r, max_lag)
    };
    let lag = |k: usize| rho[k - 1]; // ρ_k, k ≥ 1
    let (b2, b3) = (2.0 / (n as f64).sqrt(), WHITE_Z / (n as f64).sqrt());
    // first lag inside the 2/√n band
    let Some(first) = (1..=rho.len()).find(|&k| lag(k).abs() < b2) else {
        return max_lag;
    };
    if first == 1 {
        return 0; // uncorrelated at lag 1: white, as far as the band tells
    }
    // one oscillation period of ρ: four times its first zero crossing
    let zero = (1..=rho.len()).find(|&k| lag(k) <= 0.0).unwrap_or(first);
    let period = (4 * zero).max(4);
    // Andrews' (1991) plug-in for the Bartlett kernel, from an AR(1) fit
    // to the residual (φ = ρ₁): L = 1.1447 (α n)^(1/3), α = 4φ²/((1 − φ)²(1 + φ)²)
    let phi = lag(1).clamp(-0.97, 0.97);
    let alpha = 4.0 * phi * phi / ((1.0 - phi).powi(2) * (1.0 + phi).powi(2));
    let andrews = (1.1447 * (alpha * n as f64).cbrt()).floor() as usize;
    let mut l = (first - 1).max(andrews);
    let mut k = first;
    while k <= rho.len() {
        let end = (k + period).min(rho.len());
        match (k..=end).rev().find(|&j| lag(j).abs() >= b3) {
            Some(j) => {
                l = j;
                k = j + 1;
            }
            None => break,
        }
    }
    l.min(max_lag)
}

/// Whether a fit's residual is white, channel by channel.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Whiteness {
    /// Lag-1 autocorrelation of each channel's residual, in the order of
    /// [`super::FitReport::channels`].
    pub lag1: Vec<f64>,
    /// The Bartlett bandwidth (lags) of each channel's residual, same order.
    pub bandwidth: Vec<usize>,
    /// True when every channel's |ρ₁| ≤ [`WHITE_Z`]/√n.
    pub white: bool,
}

/// The layout of a fit's residual vector: record by record, each record's
/// channels one after another, `samples[r]` samples each.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Channels per record.
    pub channels: Vec<usize>,
    /// Samples per channel, per record.
    pub samples: Vec<usize>,
}

impl Layout {
    /// Residual rows of channel `c` of record `r`.
    fn rows(&self, r: usize, c: usize) -> std::ops::Range<usize> {
        let start: usize = (0..r)
            .map(|q| self.channels[q] * self.samples[q])
            .sum::<usize>()
            + c * self.samples[r];
        start..start + self.samples[r]
    }
}

/// The whiteness of `residuals` laid out as `layout`.
pub fn whiteness(residuals: &[f64], layout: &Layout) -> Whiteness {
    let mut lag1 = Vec::new();
    let mut bw = Vec::new();
    let mut white = true;
    for r in 0..layout.channels.len() {
        for c in 0..layout.channels[r] {
            let s = &residuals[layout.rows(r, c)];
            let rho1 = autocorrelation(s, 1).first().copied().unwrap_or(0.0);
            if rho1.abs() > WHITE_Z / (s.len().max(1) as f64).sqrt() {
                white = false;
            }
            lag1.push(rho1);
            bw.push(bandwidth(s));
        }
    }
    Whiteness {
        lag1,
        bandwidth: bw,
        white,
    }
}

/// The HAC sandwich covariance of the parameters (module docs), in the
/// parameters of `jacobian`'s columns; `inverse` is (JᵀJ)⁻¹ and
/// `bandwidths` the Bartlett bandwidth of every record (the largest of its
/// channels'). `None` when a figure is not finite.
pub fn sandwich(
    jacobian: &DMatrix<f64>,
    residuals: &[f64],
    layout: &Layout,
    bandwidths: &[usize],
    inverse: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let p = jacobian.ncols();
    let m = residuals.len();
    let mut s = DMatrix::<f64>::zeros(p, p);
    for r in 0..layout.channels.len() {
        let n = layout.samples[r];
        // scores g_t, channels summed
        let mut g = vec![vec![0.0; p]; n];
        for c in 0..layout.channels[r] {
            for (t, row) in layout.rows(r, c).enumerate() {
                let e = residuals[row];
                for (j, gj) in g[t].iter_mut().enumerate() {
                    *gj += jacobian[(row, j)] * e;
                }
            }
        }
        let l = bandwidths.get(r).copied().unwrap_or(0);
        let w = l + 1;
        // moving window sums over windows [t − l, t], t = 0 .. n + l − 1
        let mut sum = vec![0.0; p];
        for t in 0..n + l {
            if t < n {
                for (a, b) in sum.iter_mut().zip(&g[t]) {
                    *a += b;
                }
            }
            if t >= w {
                for (a, b) in sum.iter_mut().zip(&g[t - w]) {
                    *a -= b;
                }
            }
            for i in 0..p {
                for j in 0..=i {
                    s[(i, j)] += sum[i] * sum[j] / w as f64;
                }
            }
        }
    }
    for i in 0..p {
        for j in 0..i {
            s[(j, i)] = s[(i, j)];
        }
    }
    let dof = m as f64 / (m.saturating_sub(p)).max(1) as f64;
    let v = inverse * s * inverse * dof;
    v.iter().all(|x| x.is_finite()).then_some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::diagnose::evidence::tests::gauss;

    /// The mean of a series as a one-parameter least-squares fit: J = −1.
    fn mean_fit(r: &[f64]) -> (f64, f64) {
        let n = r.len();
        let j = DMatrix::from_element(n, 1, -1.0);
        let mean = r.iter().sum::<f64>() / n as f64;
        let res: Vec<f64> = r.iter().map(|x| mean - x).collect();
        let layout = Layout {
            channels: vec![1],
            samples: vec![n],
        };
        let inv = (j.transpose() * &j).try_inverse().unwrap();
        let chi2: f64 = res.iter().map(|x| x * x).sum::<f64>() / (n - 1) as f64;
        let nominal = (inv[(0, 0)] * chi2).sqrt();
        let l = bandwidth(&res);
        let v = sandwich(&j, &res, &layout, &[l], &inv).unwrap();
        (nominal, v[(0, 0)].sqrt())
    }

    #[test]
    fn the_fft_autocorrelation_is_the_direct_one() {
        let g = gauss(1000, 9);
        let r: Vec<f64> = (0..1000)
            .map(|i| (i as f64 * 0.05).sin() + 0.3 * g[i])
            .collect();
        let (a, b) = (autocorrelation(&r, 250), autocorrelation_fft(&r, 250));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-12, "{x} {y}");
        }
    }

    #[test]
    fn white_noise_gives_the_nominal_error() {
        for seed in 1..6 {
            let r = gauss(4000, seed);
            assert_eq!(bandwidth(&r), 0, "seed {seed}");
            let (nominal, robust) = mean_fit(&r);
            assert!((robust / nominal - 1.0).abs() < 0.1, "{nominal} {robust}");
        }
    }

    #[test]
    fn ar1_mean_error_matches_its_closed_form() {
        // the mean of an AR(1) series, φ = 0.9: its variance is
        // σ_x² (1 + φ)/(1 − φ)/n = 19 σ_x²/n; the nominal error says σ_x²/n
        let (n, phi) = (40000, 0.9);
        let mut ratios = Vec::new();
        for seed in 1..5 {
            let w = gauss(n, seed);
            let mut x = vec![0.0; n];
            for i in 1..n {
                x[i] = phi * x[i - 1] + w[i];
            }
            let (nominal, robust) = mean_fit(&x);
            ratios.push(robust / nominal);
        }
        let want = ((1.0 + phi) / (1.0 - phi)).sqrt(); // 4.36
        for r in ratios {
            // Bartlett truncation at a finite L biases it low a little
            assert!(
                r > 0.75 * want && r < 1.15 * want,
                "ratio {r} against {want}"
            );
        }
    }

    #[test]
    fn an_oscillating_misfit_is_counted_over_its_envelope() {
        // 250 samples a period, an envelope that decays over the record
        let n = 8000;
        let g = gauss(n, 3);
        let r: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / 250.0;
                5.0 * (-0.1 * t).exp() * (std::f64::consts::TAU * t).sin() + g[i]
            })
            .collect();
        let l = bandwidth(&r);
        assert!(l > 250, "bandwidth {l} is less than a period");
        assert!(l <= n / 4);
        let layout = Layout {
            channels: vec![1],
            samples: vec![n],
        };
        assert!(!whiteness(&r, &layout).white);
        assert!(whiteness(&g, &layout).white);
    }
}

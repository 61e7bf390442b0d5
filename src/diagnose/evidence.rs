//! Evidence that holds under misfit: a likelihood that counts a correlated
//! residual's samples for what they are worth.
//!
//! BIC with white measurement noise, `n ln(χ²/n) + k ln n`, treats every
//! sample as independent. Where the model error dominates, the residual is
//! a smooth, strongly correlated signal: thousands of samples carry the
//! information of a few dozen, and a term that lowers the RMS by 0.2 %
//! earns a ΔBIC of −n·0.004 — "very strong" evidence on a long record. This
//! module replaces n by an **effective sample size** from the residual's
//! own autocorrelation (Bayley & Hammersley 1946; Bartlett 1946):
//!
//! ```text
//! n_eff = n / (1 + 2 Σ_{k=1}^{K} ρ_k),
//! ```
//!
//! ρ_k the lag-k autocorrelation of the (mean-removed) residual, the sum
//! truncated at K, the lag before the first ρ_k inside its Bartlett band
//! ±[`Z_BAND`]·√((1 + 2 Σ_{j<k} ρ_j²)/n) (Bartlett's large-lag variance);
//! n_eff is clamped to [1, n] (an alternating residual earns no bonus).
//! The Gaussian profile log-likelihood with the variance estimated from the
//! residual is then
//!
//! ```text
//! ln L = −(n_eff / 2) (ln(2π χ²/n) + 1),   BIC = n_eff ln(χ²/n) + k ln n_eff,
//! ```
//!
//! χ² = Σ (r/σ)² with σ each channel's measured noise. On white residuals
//! n_eff ≈ n and this is the BIC `seda diagnose` uses; where the misfit
//! dominates, ΔBIC ≈ n_eff ln(χ²₁/χ²₀) + Δk ln n_eff, so only improvements
//! that are large against the misfit's few independent pieces count.
//!
//! Entry points: [`evidence`] (one model's residual), [`delta_bic`]
//! (candidate against the current model).

use serde::Serialize;

/// Width of the Bartlett band, in standard errors, inside which a lag's
/// autocorrelation counts as not significant (the truncation rule): 2 ≈
/// the 95 % band, the usual choice for truncating the sum.
pub const Z_BAND: f64 = 2.0;

/// The largest lag summed, as a share of the samples: beyond n/4 the
/// autocorrelation estimate is too noisy to trust.
pub const MAX_LAG_SHARE: f64 = 0.25;

/// The effective sample size of one residual series.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EffectiveSize {
    /// Samples.
    pub n: usize,
    /// n / (1 + 2 Σ ρ_k), in [1, n].
    pub n_eff: f64,
    /// Lags summed (K): the sum stops before the first lag inside the band.
    pub lags: usize,
    /// Σ_{k=1}^{K} ρ_k.
    pub rho_sum: f64,
}

/// Autocorrelation of `r` (mean removed) at lags 1..=`max_lag`, the
/// biased estimator (one implementation for the fit's robust errors and
/// the diagnosis' evidence: [`crate::fit::robust::autocorrelation`]).
pub use crate::fit::robust::autocorrelation;

/// The effective sample size of `r` (Bayley & Hammersley 1946): n / (1 +
/// 2 Σ ρ_k) with the sum truncated at the first lag inside its Bartlett
/// band (module docs). A constant or empty series gives n_eff = n.
pub fn effective_size(r: &[f64]) -> EffectiveSize {
    let n = r.len();
    let max_lag = ((n as f64 * MAX_LAG_SHARE) as usize).max(1);
    let rho = autocorrelation(r, max_lag);
    let (mut sum, mut sum_sq, mut lags) = (0.0, 0.0, 0);
    for (i, &p) in rho.iter().enumerate() {
        let band = Z_BAND * ((1.0 + 2.0 * sum_sq) / n as f64).sqrt();
        if p.abs() < band {
            break;
        }
        sum += p;
        sum_sq += p * p;
        lags = i + 1;
    }
    let n_eff = if n == 0 {
        0.0
    } else {
        (n as f64 / (1.0 + 2.0 * sum).max(1.0)).clamp(1.0, n as f64)
    };
    EffectiveSize {
        n,
        n_eff,
        lags,
        rho_sum: sum,
    }
}

/// One model's evidence on all its residual channels.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Evidence {
    /// Samples over all channels.
    pub n: usize,
    /// Σ of the channels' effective sample sizes.
    pub n_eff: f64,
    /// χ² = Σ (r/σ)² over all channels.
    pub chi2: f64,
    /// Fitted parameters k.
    pub parameters: usize,
    /// −(n_eff/2)(ln(2π χ²/n) + 1).
    pub log_likelihood: f64,
    /// n_eff ln(χ²/n) + k ln n_eff.
    pub bic: f64,
    /// Per channel, in the order given.
    pub channels: Vec<EffectiveSize>,
}

/// The evidence of a model from its residuals: `channels` holds each
/// channel's residual (record − model, in the channel's unit) with its
/// noise σ (same unit, > 0); `parameters` the fitted parameters (pots and
/// initial conditions).
pub fn evidence(channels: &[(&[f64], f64)], parameters: usize) -> Evidence {
    let mut n = 0;
    let mut n_eff = 0.0;
    let mut chi2 = 0.0;
    let mut per = Vec::new();
    for &(r, sigma) in channels {
        let s = sigma.max(1e-300);
        chi2 += r.iter().map(|x| (x / s).powi(2)).sum::<f64>();
        let e = effective_size(r);
        n += e.n;
        n_eff += e.n_eff;
        per.push(e);
    }
    let ne = n_eff.max(1.0);
    let var = (chi2 / n.max(1) as f64).max(1e-300);
    Evidence {
        n,
        n_eff,
        chi2,
        parameters,
        log_likelihood: -0.5 * ne * ((2.0 * std::f64::consts::PI * var).ln() + 1.0),
        bic: ne * var.ln() + parameters as f64 * ne.ln(),
        channels: per,
    }
}

/// ΔBIC of `candidate` against `current`, both counted with the current
/// model's n_eff (the information in the misfit the candidate must
/// explain; one n for both, so that the ln n_eff terms compare):
/// n_eff ln(χ²_cand/χ²_cur) + (k_cand − k_cur) ln n_eff. Negative favours
/// the candidate; `seda diagnose` accepts below −10.
pub fn delta_bic(current: &Evidence, candidate: &Evidence) -> f64 {
    let ne = current.n_eff.max(1.0);
    ne * (candidate.chi2.max(1e-300) / current.chi2.max(1e-300)).ln()
        + (candidate.parameters as f64 - current.parameters as f64) * ne.ln()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A deterministic standard-normal sequence (xorshift + Box–Muller).
    pub(crate) fn gauss(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407)
            | 1;
        let mut u = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            ((s >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let (a, b) = (u(), u());
                (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
            })
            .collect()
    }

    #[test]
    fn white_noise_counts_every_sample() {
        for seed in 1..4 {
            let r = gauss(5000, seed);
            let e = effective_size(&r);
            assert!(
                (e.n_eff / 5000.0 - 1.0).abs() < 0.1,
                "n_eff {} lags {}",
                e.n_eff,
                e.lags
            );
        }
    }

    #[test]
    fn ar1_matches_its_closed_form() {
        // AR(1) φ = 0.9: n_eff/n = (1 − φ)/(1 + φ) = 0.0526
        let w = gauss(20000, 7);
        let mut r = vec![0.0; w.len()];
        for i in 1..w.len() {
            r[i] = 0.9 * r[i - 1] + w[i];
        }
        let e = effective_size(&r);
        let ratio = e.n_eff / 20000.0;
        assert!((ratio - 0.0526).abs() < 0.02, "ratio {ratio}");
    }

    /// A misfit that dominates: a decaying oscillation beating at the roll
    /// period (250 samples a period, 18,700 samples) plus a little noise.
    fn misfit() -> Vec<f64> {
        let g = gauss(18700, 3);
        (0..18700)
            .map(|i| {
                let t = i as f64 * 0.01;
                50.0 * (-0.01 * t).exp() * (2.47 * t).sin() * (0.05 * t).cos() + g[i]
            })
            .collect()
    }

    #[test]
    fn correlated_misfit_counts_few_samples() {
        let r = misfit();
        let e = effective_size(&r);
        assert!(e.n_eff < 18700.0 / 50.0, "n_eff {}", e.n_eff);
    }

    #[test]
    fn only_large_improvements_count_under_misfit() {
        let r = misfit();
        let cur = evidence(&[(&r, 1.0)], 5);
        let small: Vec<f64> = r.iter().map(|x| 0.998 * x).collect();
        let large: Vec<f64> = r.iter().map(|x| 0.7 * x).collect();
        let d_small = delta_bic(&cur, &evidence(&[(&small, 1.0)], 6));
        let d_large = delta_bic(&cur, &evidence(&[(&large, 1.0)], 6));
        assert!(d_small > -10.0, "0.2 % accepted: ΔBIC {d_small}");
        assert!(d_large < -10.0, "30 % rejected: ΔBIC {d_large}");
        // the white-noise BIC would have accepted the 0.2 %: n ln(0.998²) = −75
        let n = r.len() as f64;
        assert!(n * (0.998f64 * 0.998).ln() + n.ln() < -10.0);
    }

    #[test]
    fn white_evidence_is_the_classic_bic() {
        let r = gauss(4000, 11);
        let e = evidence(&[(&r, 1.0)], 3);
        let n = 4000.0;
        let classic = n * (e.chi2 / n).ln() + 3.0 * n.ln();
        let rel = (e.n_eff / n - 1.0).abs();
        assert!(rel < 0.1, "n_eff {}", e.n_eff);
        // differs only by n − n_eff in both terms
        let bound = rel * n * (e.chi2 / n).ln().abs() + 3.0 * (1.0 - rel).ln().abs() + 1e-9;
        assert!((e.bic - classic).abs() <= bound, "{} {}", e.bic, classic);
    }
}

//! Signal processing on recordings: noise level, quantisation, release
//! point, initial slope.
//!
//! Owns the statistics the fit, the decay analysis and the diagnosis take
//! from a record itself: its noise σ (what a residual is measured
//! against), its quantisation step, the release of a free decay (where
//! Hallberg's tests 1 and 2 start), and the start value and slope that
//! seed the position and velocity integrators. No paper equations; the
//! estimators are stated on each function.

/// Median of a slice (NaN-free); 0 for an empty slice.
pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// The recording's quantisation step: the smallest non-zero difference
/// between successive samples (for a continuous, noisy signal this is tiny
/// and does not matter).
pub fn quantum(v: &[f64]) -> f64 {
    v.windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min)
        .min(f64::MAX)
}

/// Standard deviation of the noise on a record, estimated from the record
/// itself: the fourth differences of white noise have variance 70 σ², those
/// of a smooth motion sampled well above its frequency are negligible, and a
/// median absolute deviation makes the estimate robust to the odd spike.
/// Quantisation sets a floor: a step q contributes q/√12.
pub fn noise_sigma(v: &[f64]) -> f64 {
    if v.len() < 8 {
        return 0.0;
    }
    let d4: Vec<f64> = v
        .windows(5)
        .map(|w| w[0] - 4.0 * w[1] + 6.0 * w[2] - 4.0 * w[3] + w[4])
        .collect();
    let med = median(&d4);
    let dev: Vec<f64> = d4.iter().map(|x| (x - med).abs()).collect();
    let sigma = 1.4826 * median(&dev) / 70f64.sqrt();
    let q = quantum(v);
    // a constant record has no step: quantum() gives f64::MAX, no floor
    let q_floor = if q.is_finite() && q < f64::MAX {
        q / 12f64.sqrt()
    } else {
        0.0
    };
    sigma.max(q_floor)
}

/// The release of a decay test: the extremum at the largest excursion from
/// the level the record starts at (median of its first 5 %). Returns the
/// sample index. On a plateau of equal samples (quantisation), the middle of
/// the plateau.
pub fn release_index(v: &[f64]) -> Option<usize> {
    if v.len() < 3 {
        return None;
    }
    let head = &v[..(v.len() / 20).max(1)];
    let base = median(head);
    let (imax, dmax) = v
        .iter()
        .enumerate()
        .map(|(i, x)| (i, (x - base).abs()))
        .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
    if dmax <= 0.0 {
        return None;
    }
    let mut end = imax;
    while end + 1 < v.len() && v[end + 1] == v[imax] {
        end += 1;
    }
    Some((imax + end) / 2)
}

/// Value and slope at the first sample from a least-squares cubic over the
/// first `k` samples (a quadratic for k < 8): a noise-robust start for the
/// position and velocity integrators.
pub fn start_value_and_slope(t: &[f64], v: &[f64], k: usize) -> (f64, f64) {
    let k = k.min(t.len()).max(1);
    if k < 3 {
        let slope = if t.len() >= 2 {
            (v[1] - v[0]) / (t[1] - t[0])
        } else {
            0.0
        };
        return (v[0], slope);
    }
    let deg = if k >= 8 { 3 } else { 2 };
    let span = (t[k - 1] - t[0]).max(1e-300);
    let a = nalgebra::DMatrix::from_fn(k, deg + 1, |i, j| ((t[i] - t[0]) / span).powi(j as i32));
    let y = nalgebra::DVector::from_column_slice(&v[..k]);
    match (a.transpose() * &a).lu().solve(&(a.transpose() * y)) {
        Some(c) => (c[0], c[1] / span),
        None => (v[0], 0.0),
    }
}

/// `n` samples of Gaussian noise of standard deviation `sigma`, repeatable
/// by `seed` (xorshift64 and Box–Muller), for synthetic records.
pub fn gaussian_noise(n: usize, sigma: f64, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).max(1);
    let mut u = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let (a, b) = (u().max(1e-300), u());
            sigma * (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(n: usize, sigma: f64, seed: u64) -> Vec<f64> {
        gaussian_noise(n, sigma, seed)
    }

    #[test]
    fn noise_estimate_sees_through_the_motion() {
        let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.02).collect();
        let clean: Vec<f64> = t
            .iter()
            .map(|x| 0.03 * (-0.5 * x).exp() * (5.4 * x).cos())
            .collect();
        let e = noise(2000, 2e-4, 7);
        let v: Vec<f64> = clean.iter().zip(&e).map(|(a, b)| a + b).collect();
        let s = noise_sigma(&v);
        assert!((s / 2e-4 - 1.0).abs() < 0.1, "{s}");
        assert!(noise_sigma(&clean) < 2e-5);
    }

    #[test]
    fn quantised_records_have_a_noise_floor() {
        let q = 8.73e-5;
        let v: Vec<f64> = (0..1000)
            .map(|i| ((0.1 * (i as f64 * 0.01).sin()) / q).round() * q)
            .collect();
        assert!((quantum(&v) - q).abs() < 1e-12);
        assert!(noise_sigma(&v) >= q / 12f64.sqrt() * 0.999);
    }

    #[test]
    fn release_and_slope() {
        let mut v = vec![0.0; 50];
        v.extend((0..200).map(|i| -0.17 * (i as f64 * 0.05).cos()));
        let i = release_index(&v).unwrap();
        assert_eq!(i, 50);
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.01).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.2 + 0.5 * t - 3.0 * t * t).collect();
        let (c0, c1) = start_value_and_slope(&t, &x, 10);
        assert!((c0 - 0.2).abs() < 1e-12 && (c1 - 0.5).abs() < 1e-10);
    }
}

//! The complex exponential integral E1(z) = ∫_z^∞ e^{−t}/t dt (principal
//! branch, cut along the negative real axis), which the free-surface terms
//! of the Ursell–Tasai multipole method need and no Rust crate provides.
//!
//! Power series E1(z) = −γ − ln z − Σ_{k≥1} (−z)^k / (k·k!) near the origin
//! and in the left half-plane (where E1 is large and the series' terms do not
//! cancel catastrophically); elsewhere the continued fraction
//! E1(z) = e^{−z} / (z + 1/(1 + 1/(z + 2/(1 + 2/(z + …))))) evaluated by the
//! modified Lentz method. Tested against mpmath (30 digits) on a grid of
//! moduli 1e-3 … 60 and arguments 0 … ±3.1 rad (`tests/data/e1_mpmath.csv`,
//! checked by `tests/seda/e1.rs`).
//!
//! Used by [`super::multipole`] for the Ursell–Tasai wave source
//! F_S = e^{−iKw} [E1(−iKw) − iπ]; no paper equation of the project's
//! seeds is implemented here.

use nalgebra::Complex;

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// E1(z) for complex z ≠ 0, principal branch (cut along the negative
/// real axis), to a relative error below 1e-12 on the tested grid (series
/// for |z| ≤ 2 and in the left half-plane near the real axis, continued
/// fraction elsewhere). E1(0) is returned as +∞.
pub fn e1(z: Complex<f64>) -> Complex<f64> {
    let r = z.norm();
    if r == 0.0 {
        return Complex::new(f64::INFINITY, 0.0);
    }
    if r <= 2.0 || (z.re < 0.0 && r <= 40.0 && z.im.abs() < 2.0 * z.re.abs()) {
        series(z)
    } else {
        continued_fraction(z)
    }
}

fn series(z: Complex<f64>) -> Complex<f64> {
    let mut sum = Complex::new(0.0, 0.0);
    let mut term = Complex::new(1.0, 0.0);
    let mz = -z;
    for k in 1..400 {
        let inv = 1.0 / k as f64;
        term *= mz * inv;
        let add = term * inv;
        sum += add;
        if add.norm_sqr() <= 1e-34 * sum.norm_sqr() {
            break;
        }
    }
    -EULER_GAMMA - z.ln() - sum
}

fn continued_fraction(z: Complex<f64>) -> Complex<f64> {
    // E1(z) = e^{-z} · 1/(z+1− 1²/(z+3− 2²/(z+5− …))), Lentz's method.
    let tiny = 1e-300;
    let mut b = z + 1.0;
    let mut c = Complex::new(1.0 / tiny, 0.0);
    let mut d = Complex::new(1.0, 0.0) / b;
    let mut h = d;
    for i in 1..10_000 {
        let a = -((i * i) as f64);
        b += 2.0;
        d = Complex::new(1.0, 0.0) / (b + a * d);
        c = b + Complex::new(a, 0.0) / c;
        let del = c * d;
        h *= del;
        if (del - 1.0).norm_sqr() < 1e-32 {
            break;
        }
    }
    h * (-z).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    // The comparison with mpmath on a grid is the integration test
    // `e1` (tests/seda/e1.rs), reading tests/data/e1_mpmath.csv.

    #[test]
    fn real_axis_values() {
        // E1(1) = 0.219383934395520…; E1 on the cut: Im = −π from above
        assert!((e1(Complex::new(1.0, 0.0)).re - 0.219_383_934_395_520_3).abs() < 1e-15);
        let above = e1(Complex::new(-2.0, 1e-300));
        assert!((above.im + std::f64::consts::PI).abs() < 1e-12, "{above}");
    }
}

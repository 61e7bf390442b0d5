//! Levenberg–Marquardt for bounded non-linear least squares, in scaled
//! parameters, with a forward-difference Jacobian. This module owns the
//! minimiser only ([`minimise`], its [`Options`] and [`Outcome`]); what is
//! minimised (the weighted residuals of a diagram's solution against the
//! records) and the uncertainties derived from the Jacobian at the optimum
//! are [`crate::fit`]'s.
//!
//! Written here rather than taken from the `levenberg-marquardt` crate
//! because the fit needs box bounds (a damping pot that would feed energy
//! in is out of bounds), a residual function that may fail (a trial
//! parameter set whose solution diverges is a rejected step, not an error),
//! and a count of model evaluations for the benchmark.
//!
//! Marquardt's damping of the normal equations, (JᵀJ + λ diag JᵀJ) δ = −Jᵀr,
//! with λ adapted by the ratio of actual to predicted decrease (Nielsen's
//! rule); steps are projected onto the bounds.

use nalgebra::{DMatrix, DVector};

/// A least-squares problem in (scaled) parameters u.
pub trait Problem {
    /// Residuals at u into `r` (resized by the callee); `false` if the model
    /// cannot be evaluated there (e.g. the solution diverges).
    fn residuals(&mut self, u: &[f64], r: &mut Vec<f64>) -> bool;

    /// Residuals at several points at once (`r[i]` for `us[i]`), e.g. the
    /// columns of a finite-difference Jacobian run as one batch; returns
    /// which could be evaluated. By default one point at a time.
    fn residuals_many(&mut self, us: &[Vec<f64>], r: &mut [Vec<f64>]) -> Vec<bool> {
        us.iter()
            .zip(r.iter_mut())
            .map(|(u, r)| self.residuals(u, r))
            .collect()
    }
}

/// How [`minimise`] works and when it stops.
#[derive(Debug, Clone)]
pub struct Options {
    /// Iterations (accepted or rejected steps) before it gives up.
    pub max_iterations: usize,
    /// Stop when the relative decrease of the cost is below this.
    pub ftol: f64,
    /// Stop when the step is below this relative to the parameters.
    pub xtol: f64,
    /// Lower bound of each (scaled) parameter; `-inf` for none.
    pub lower: Vec<f64>,
    /// Upper bound of each (scaled) parameter; `+inf` for none.
    pub upper: Vec<f64>,
}

/// Where [`minimise`] stopped.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The (scaled) parameters at the optimum.
    pub u: Vec<f64>,
    /// ½ Σ r² at u.
    pub cost: f64,
    /// The residuals r at u.
    pub residuals: Vec<f64>,
    /// Jacobian ∂r/∂u at u (rows: residuals, columns: parameters); the
    /// caller's covariance is (JᵀJ)⁻¹ scaled by χ²_red.
    pub jacobian: DMatrix<f64>,
    /// Iterations made.
    pub iterations: usize,
    /// Residual evaluations (each is a run of the model).
    pub evaluations: usize,
    /// Whether a tolerance (`ftol`, `xtol`) was met, rather than the
    /// iteration limit or a step that could not be taken.
    pub converged: bool,
    /// Why it stopped, in words.
    pub reason: String,
}

/// Why the minimiser could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LmError {
    /// The bounds are not one lower ≤ upper pair per parameter, or NaN.
    #[error(
        "parameter {index}: bounds [{lower}, {upper}] are not an interval (lower ≤ upper, not NaN)"
    )]
    BadBounds {
        /// The parameter.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// As many bounds as parameters are needed.
    #[error("{parameters} parameters but {lower} lower and {upper} upper bounds")]
    BoundCount {
        /// Parameters.
        parameters: usize,
        /// Lower bounds given.
        lower: usize,
        /// Upper bounds given.
        upper: usize,
    },
    /// A start value is NaN or infinite.
    #[error("parameter {index}: start value {value} is not finite")]
    BadStart {
        /// The parameter.
        index: usize,
        /// Its start value.
        value: f64,
    },
    /// The residuals cannot be evaluated at the start.
    #[error("the model cannot be evaluated at the start values (the solution diverges)")]
    StartNotEvaluable,
    /// The Jacobian cannot be evaluated at the start.
    #[error("the Jacobian cannot be evaluated at the start")]
    JacobianNotEvaluable,
    /// The Jacobian cannot be evaluated at the optimum found.
    #[error("the Jacobian cannot be evaluated at the optimum")]
    JacobianAtOptimum,
}

impl crate::error::Classify for LmError {
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            LmError::StartNotEvaluable
            | LmError::JacobianNotEvaluable
            | LmError::JacobianAtOptimum => crate::error::ErrorKind::Failed,
            _ => crate::error::ErrorKind::Input,
        }
    }
}

/// Bounds checked by [`minimise`]: lower ≤ upper, neither NaN, so that
/// `f64::clamp` cannot panic.
fn clamp(u: &mut [f64], lo: &[f64], hi: &[f64]) {
    for ((x, l), h) in u.iter_mut().zip(lo).zip(hi) {
        *x = x.max(*l).min(*h);
    }
}

fn jacobian<P: Problem>(
    p: &mut P,
    u: &[f64],
    r0: &[f64],
    o: &Options,
    evals: &mut usize,
) -> Option<DMatrix<f64>> {
    let (m, n) = (r0.len(), u.len());
    let mut j = DMatrix::<f64>::zeros(m, n);
    // Every column's forward step, evaluated together.
    let mut hs = Vec::with_capacity(n);
    let mut ups = Vec::with_capacity(n);
    for c in 0..n {
        let mut h = 1e-6 * u[c].abs().max(1.0);
        if u[c] + h > o.upper[c] {
            h = -h;
        }
        let mut up = u.to_vec();
        up[c] = u[c] + h;
        hs.push(h);
        ups.push(up);
    }
    let mut rs = vec![Vec::with_capacity(m); n];
    *evals += n;
    let ok = p.residuals_many(&ups, &mut rs);
    for c in 0..n {
        let mut h = hs[c];
        if !ok.get(c).copied().unwrap_or(false) || rs[c].len() != m {
            // try the other side
            h = -h;
            ups[c][c] = u[c] + h;
            *evals += 1;
            if !p.residuals(&ups[c], &mut rs[c]) || rs[c].len() != m {
                return None;
            }
        }
        for i in 0..m {
            j[(i, c)] = (rs[c][i] - r0[i]) / h;
        }
    }
    Some(j)
}

/// Minimise ½‖r(u)‖² from `u0` within the bounds.
pub fn minimise<P: Problem>(p: &mut P, u0: &[f64], o: &Options) -> Result<Outcome, LmError> {
    let n = u0.len();
    if o.lower.len() != n || o.upper.len() != n {
        return Err(LmError::BoundCount {
            parameters: n,
            lower: o.lower.len(),
            upper: o.upper.len(),
        });
    }
    for (index, (&lower, &upper)) in o.lower.iter().zip(&o.upper).enumerate() {
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(LmError::BadBounds {
                index,
                lower,
                upper,
            });
        }
    }
    if let Some((index, &value)) = u0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(LmError::BadStart { index, value });
    }
    let mut u = u0.to_vec();
    clamp(&mut u, &o.lower, &o.upper);
    let mut evals = 1;
    let mut r = Vec::new();
    if !p.residuals(&u, &mut r) {
        return Err(LmError::StartNotEvaluable);
    }
    let mut cost = 0.5 * r.iter().map(|x| x * x).sum::<f64>();
    let mut lambda = -1.0;
    let mut nu = 2.0;
    let mut iterations = 0;
    let mut converged = false;
    let mut reason = String::from("iteration limit reached");
    let mut jac = jacobian(p, &u, &r, o, &mut evals).ok_or(LmError::JacobianNotEvaluable)?;
    let mut r_new = Vec::new();
    while iterations < o.max_iterations {
        iterations += 1;
        let jt = jac.transpose();
        let a = &jt * &jac;
        let g = &jt * DVector::from_column_slice(&r);
        let diag: Vec<f64> = (0..n).map(|i| a[(i, i)].max(1e-12)).collect();
        // Active set: a parameter on a bound that the gradient pushes
        // further out is held there for this step.
        let held: Vec<bool> = (0..n)
            .map(|i| (u[i] <= o.lower[i] && g[i] > 0.0) || (u[i] >= o.upper[i] && g[i] < 0.0))
            .collect();
        if lambda < 0.0 {
            // Marquardt's scaling: λ multiplies diag(JᵀJ), so it is a pure number.
            lambda = 1e-3;
        }
        let mut accepted = false;
        for _ in 0..30 {
            let mut m = a.clone();
            for i in 0..n {
                m[(i, i)] += lambda * diag[i];
            }
            let mut g_free = g.clone();
            for i in 0..n {
                if held[i] {
                    for j in 0..n {
                        m[(i, j)] = 0.0;
                        m[(j, i)] = 0.0;
                    }
                    m[(i, i)] = 1.0;
                    g_free[i] = 0.0;
                }
            }
            let Some(chol) = m.cholesky() else {
                lambda *= nu;
                nu *= 2.0;
                continue;
            };
            let delta = chol.solve(&(-&g_free));
            let mut u_new: Vec<f64> = u.iter().zip(delta.iter()).map(|(x, d)| x + d).collect();
            clamp(&mut u_new, &o.lower, &o.upper);
            let step: Vec<f64> = u_new.iter().zip(&u).map(|(a, b)| a - b).collect();
            let step_norm = step.iter().map(|x| x * x).sum::<f64>().sqrt();
            let u_norm = u.iter().map(|x| x * x).sum::<f64>().sqrt();
            evals += 1;
            let ok = p.residuals(&u_new, &mut r_new) && r_new.len() == r.len();
            let cost_new = if ok {
                0.5 * r_new.iter().map(|x| x * x).sum::<f64>()
            } else {
                f64::INFINITY
            };
            // predicted decrease of the linear model for the projected step
            let s = DVector::from_column_slice(&step);
            let js = &jac * &s;
            let predicted = -(g.dot(&s)) - 0.5 * js.dot(&js);
            if cost_new.is_finite() && cost_new < cost {
                let rho = if predicted > 0.0 {
                    (cost - cost_new) / predicted
                } else {
                    1.0
                };
                lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                nu = 2.0;
                let rel = (cost - cost_new) / cost.max(1e-300);
                u = u_new;
                std::mem::swap(&mut r, &mut r_new);
                cost = cost_new;
                accepted = true;
                if rel < o.ftol || step_norm < o.xtol * (o.xtol + u_norm) {
                    converged = true;
                    reason = if rel < o.ftol {
                        format!("relative cost decrease {rel:.1e} < {:.0e}", o.ftol)
                    } else {
                        format!(
                            "relative step {:.1e} < {:.0e}",
                            step_norm / u_norm.max(1e-300),
                            o.xtol
                        )
                    };
                }
                break;
            }
            if step_norm < o.xtol * (o.xtol + u_norm) {
                converged = true;
                reason = "no smaller cost along a vanishing step (at a minimum)".into();
                break;
            }
            lambda *= nu;
            nu *= 2.0;
        }
        if !accepted && !converged {
            reason = "no step reduced the cost".into();
            break;
        }
        jac = jacobian(p, &u, &r, o, &mut evals).ok_or(LmError::JacobianAtOptimum)?;
        if converged {
            break;
        }
    }
    Ok(Outcome {
        u,
        cost,
        residuals: r,
        jacobian: jac,
        iterations,
        evaluations: evals,
        converged,
        reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as least squares: r = (10 (y − x²), 1 − x).
    struct Rosen;
    impl Problem for Rosen {
        fn residuals(&mut self, u: &[f64], r: &mut Vec<f64>) -> bool {
            r.clear();
            r.push(10.0 * (u[1] - u[0] * u[0]));
            r.push(1.0 - u[0]);
            true
        }
    }

    fn opts(lo: f64, hi: f64) -> Options {
        Options {
            max_iterations: 200,
            ftol: 1e-15,
            xtol: 1e-12,
            lower: vec![lo; 2],
            upper: vec![hi; 2],
        }
    }

    #[test]
    fn finds_the_rosenbrock_minimum() {
        let o = minimise(&mut Rosen, &[-1.2, 1.0], &opts(-10.0, 10.0)).unwrap();
        assert!(
            (o.u[0] - 1.0).abs() < 1e-6 && (o.u[1] - 1.0).abs() < 1e-6,
            "{:?}",
            o.u
        );
        assert!(o.converged);
    }

    #[test]
    fn respects_bounds() {
        // the unconstrained minimum (1, 1) is outside x ≤ 0.5
        let mut op = opts(-10.0, 10.0);
        op.upper[0] = 0.5;
        let o = minimise(&mut Rosen, &[-1.2, 1.0], &op).unwrap();
        assert!(o.u[0] <= 0.5 + 1e-15);
        assert!(
            (o.u[0] - 0.5).abs() < 1e-6 && (o.u[1] - 0.25).abs() < 1e-5,
            "{:?}",
            o.u
        );
    }
}

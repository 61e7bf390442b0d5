//! Lookup tables: the characteristic of a `table` block (a function
//! generator set up from points) and the playback curve of a `record`
//! block (a recorded signal against time).
//!
//! A [`Table`] is built once — when the diagram is compiled — from points
//! (x, y) with strictly increasing x, and evaluated allocation-free in the
//! RK4 loop: a binary search for the interval, then the interpolant.
//! - `linear`: the straight line between the two neighbouring points
//!   (exact on a piecewise-linear law).
//! - `cubic`: the **natural cubic spline** through every point (C², second
//!   derivative zero at both ends); its second derivatives are solved for
//!   once, at build time (a tridiagonal system).
//!
//! Outside [x₀, xₙ] a table **holds its end values** (y₀ below the first
//! point, yₙ above the last), as a diode function generator saturates.
//! A `record` block refuses runs that leave its time span instead (the
//! compiler and [`crate::engine::Program::check_playback`] say so).

/// How a table or record is interpolated between its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Straight lines between neighbouring points.
    #[default]
    Linear,
    /// A natural cubic spline through every point.
    Cubic,
}

impl Interpolation {
    /// Every interpolation with its YAML name.
    pub const ALL: [(&'static str, Interpolation); 2] = [
        ("linear", Interpolation::Linear),
        ("cubic", Interpolation::Cubic),
    ];
    /// The interpolation a YAML name denotes.
    pub fn from_name(s: &str) -> Option<Interpolation> {
        Self::ALL.iter().find(|(n, _)| *n == s).map(|(_, i)| *i)
    }
    /// The YAML name.
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Cubic => "cubic",
        }
    }
}

/// Why points do not make a table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// Fewer than two points.
    #[error("a table needs at least two points, got {0}")]
    TooFew(usize),
    /// A coordinate is NaN or infinite.
    #[error("point {index} ({x}, {y}) is not finite")]
    NotFinite {
        /// 0-based index of the point.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// x does not increase strictly from point `index - 1` to `index`.
    #[error("x must increase from point to point: point {index} has x = {x} after x = {previous}")]
    NotIncreasing {
        /// 0-based index of the offending point.
        index: usize,
        /// Its x.
        x: f64,
        /// The previous point's x.
        previous: f64,
    },
}

/// An interpolation table ready to evaluate (see the module header).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Abscissae, strictly increasing.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// For `cubic`: the spline's second derivatives at the points (zero at
    /// both ends); empty for `linear`.
    pub m: Vec<f64>,
    /// The interpolation.
    pub interpolation: Interpolation,
}

impl Table {
    /// Build a table from points (x, y) with strictly increasing x.
    ///
    /// # Errors
    /// [`TableError`]: fewer than two points, a non-finite coordinate, x
    /// not increasing (the index says which point).
    pub fn new(points: &[[f64; 2]], interpolation: Interpolation) -> Result<Table, TableError> {
        if points.len() < 2 {
            return Err(TableError::TooFew(points.len()));
        }
        for (index, &[x, y]) in points.iter().enumerate() {
            if !(x.is_finite() && y.is_finite()) {
                return Err(TableError::NotFinite { index, x, y });
            }
            if index > 0 && x <= points[index - 1][0] {
                return Err(TableError::NotIncreasing {
                    index,
                    x,
                    previous: points[index - 1][0],
                });
            }
        }
        let x: Vec<f64> = points.iter().map(|p| p[0]).collect();
        let y: Vec<f64> = points.iter().map(|p| p[1]).collect();
        let m = match interpolation {
            Interpolation::Linear => Vec::new(),
            Interpolation::Cubic => natural_spline(&x, &y),
        };
        Ok(Table {
            x,
            y,
            m,
            interpolation,
        })
    }

    /// The first and last abscissa.
    pub fn span(&self) -> (f64, f64) {
        (self.x[0], self.x[self.x.len() - 1])
    }

    /// The interpolated value at `v`; the end values outside the points.
    /// NaN in, NaN out.
    #[inline]
    pub fn eval(&self, v: f64) -> f64 {
        let (x, y) = (&self.x[..], &self.y[..]);
        let n = x.len();
        if v.is_nan() {
            return v;
        }
        if v <= x[0] {
            return y[0];
        }
        if v >= x[n - 1] {
            return y[n - 1];
        }
        // x[i] <= v < x[i + 1]
        let i = x.partition_point(|&xi| xi <= v) - 1;
        let h = x[i + 1] - x[i];
        let a = (x[i + 1] - v) / h;
        let b = (v - x[i]) / h;
        match self.interpolation {
            Interpolation::Linear => a * y[i] + b * y[i + 1],
            Interpolation::Cubic => {
                let m = &self.m[..];
                a * y[i]
                    + b * y[i + 1]
                    + ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * (h * h) / 6.0
            }
        }
    }
}

/// Second derivatives of the natural cubic spline through (x, y): the
/// tridiagonal system h₍ᵢ₋₁₎mᵢ₋₁ + 2(hᵢ₋₁+hᵢ)mᵢ + hᵢmᵢ₊₁ = 6(Δᵢ − Δᵢ₋₁),
/// m₀ = mₙ = 0, by the Thomas algorithm (diagonally dominant: stable).
fn natural_spline(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    for i in 1..n - 1 {
        let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
        let rhs = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
        let diag = 2.0 * (h0 + h1) - h0 * c[i - 1];
        c[i] = h1 / diag;
        d[i] = (rhs - h0 * d[i - 1]) / diag;
    }
    for i in (1..n - 1).rev() {
        m[i] = d[i] - c[i] * m[i + 1];
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_is_exact_on_lines_and_holds_the_ends() {
        let t = Table::new(
            &[[0.0, 1.0], [1.0, 3.0], [3.0, -1.0]],
            Interpolation::Linear,
        )
        .unwrap();
        assert_eq!(t.eval(0.5), 2.0);
        assert_eq!(t.eval(2.0), 1.0);
        assert_eq!(t.eval(-5.0), 1.0);
        assert_eq!(t.eval(7.0), -1.0);
        assert_eq!(t.eval(1.0), 3.0);
    }

    #[test]
    fn the_natural_spline_reproduces_a_cubic_inside_and_passes_the_points() {
        // A natural spline is exact for a straight line; through points of
        // x² it is within h²/… of it away from the ends.
        let pts: Vec<[f64; 2]> = (0..=10).map(|i| [i as f64, 2.0 * i as f64 - 1.0]).collect();
        let t = Table::new(&pts, Interpolation::Cubic).unwrap();
        for k in 0..100 {
            let v = k as f64 * 0.1;
            assert!((t.eval(v) - (2.0 * v - 1.0)).abs() < 1e-12);
        }
        let sq: Vec<[f64; 2]> = (0..=40)
            .map(|i| [i as f64 * 0.1 - 2.0, (i as f64 * 0.1 - 2.0).powi(2)])
            .collect();
        let t = Table::new(&sq, Interpolation::Cubic).unwrap();
        for p in &sq {
            assert!((t.eval(p[0]) - p[1]).abs() < 1e-12);
        }
        assert!((t.eval(0.05) - 0.0025).abs() < 1e-5);
    }

    #[test]
    fn bad_points_are_refused_with_their_index() {
        assert_eq!(
            Table::new(&[[0.0, 1.0]], Interpolation::Linear),
            Err(TableError::TooFew(1))
        );
        assert!(matches!(
            Table::new(&[[0.0, 1.0], [2.0, 1.0], [1.0, 0.0]], Interpolation::Cubic),
            Err(TableError::NotIncreasing { index: 2, .. })
        ));
        assert!(matches!(
            Table::new(&[[0.0, 1.0], [f64::NAN, 1.0]], Interpolation::Linear),
            Err(TableError::NotFinite { index: 1, .. })
        ));
    }
}

//! Function generators: the non-linear characteristics a `function` block
//! applies to its input (Hallberg's quadratic damping `x|x|` among them).
//!
//! Owns the list of characteristics, their YAML names (`function: xabs`,
//! also written `x|x|`) and their evaluation, which the engine inlines.
//! Hallberg's non-linear terms — n_z2 z'|z'| of eq. 8–9, the z², z³, θ², θ³
//! of the non-linear restoring (coefficients from eq. 32) — are built from these.

/// A function generator's characteristic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    /// |x|.
    Abs,
    /// sign(x): +1, −1, or 0 at x = 0.
    Sign,
    /// x².
    Square,
    /// x³ (cubic damping or restoring).
    Cube,
    /// x·|x| (quadratic damping).
    XAbs,
    /// sin x (x in rad).
    Sin,
    /// cos x (x in rad).
    Cos,
    /// tanh x.
    Tanh,
    /// eˣ.
    Exp,
    /// atan x, in rad.
    Atan,
    /// √x (NaN for x < 0).
    Sqrt,
}

impl Function {
    /// Every characteristic with its YAML name (the list an unknown name is told).
    pub const ALL: [(&'static str, Function); 11] = [
        ("abs", Function::Abs),
        ("sign", Function::Sign),
        ("square", Function::Square),
        ("cube", Function::Cube),
        ("xabs", Function::XAbs),
        ("sin", Function::Sin),
        ("cos", Function::Cos),
        ("tanh", Function::Tanh),
        ("exp", Function::Exp),
        ("atan", Function::Atan),
        ("sqrt", Function::Sqrt),
    ];
    /// The characteristic a YAML name denotes (`x|x|` is accepted for
    /// `xabs`); `None` for an unknown name.
    pub fn from_name(s: &str) -> Option<Function> {
        let s = if s == "x|x|" { "xabs" } else { s };
        Self::ALL.iter().find(|(n, _)| *n == s).map(|(_, f)| *f)
    }
    /// The YAML name of the characteristic (as [`Function::ALL`] spells it).
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, f)| *f == self)
            .map(|(n, _)| *n)
            .unwrap_or("?")
    }
    /// The characteristic's output for input `x` (machine units in, machine
    /// units out).
    #[inline(always)]
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Function::Abs => x.abs(),
            Function::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Function::Square => x * x,
            Function::Cube => x * x * x,
            Function::XAbs => x * x.abs(),
            Function::Sin => x.sin(),
            Function::Cos => x.cos(),
            Function::Tanh => x.tanh(),
            Function::Exp => x.exp(),
            Function::Atan => x.atan(),
            Function::Sqrt => x.sqrt(),
        }
    }
}

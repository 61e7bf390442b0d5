//! Function generators: the non-linear characteristics a `function` block
//! applies to its input (Hallberg's quadratic damping `x|x|` among them).

/// A function generator's characteristic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    Abs,
    Sign,
    Square,
    Cube,
    /// x·|x| (quadratic damping).
    XAbs,
    Sin,
    Cos,
    Tanh,
    Exp,
    Atan,
    Sqrt,
}

impl Function {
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
    pub fn from_name(s: &str) -> Option<Function> {
        let s = if s == "x|x|" { "xabs" } else { s };
        Self::ALL.iter().find(|(n, _)| *n == s).map(|(_, f)| *f)
    }
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, f)| *f == self)
            .map(|(n, _)| *n)
            .unwrap_or("?")
    }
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

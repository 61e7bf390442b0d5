//! Arithmetic expressions over named pots, e.g. `1/a_z` or `-gamma*A_wp*0.089`.
//!
//! Grammar (usual precedence, `^` right-associative and above unary minus,
//! so `-x^2` is `-(x^2)`):
//!
//! ```text
//! expr  := term (('+' | '-') term)*
//! term  := unary (('*' | '/') unary)*
//! unary := ('-' | '+') unary | power
//! power := atom ('^' unary)?
//! atom  := number | name | name '(' expr ')' | '(' expr ')'
//! ```
//! Functions: `sqrt abs exp ln log10 sin cos tan atan tanh`; constant `pi`.
//!
//! Owns the parser ([`Expr::parse`], bounded in length, depth and size so
//! hostile input cannot overflow the stack), name resolution against a pot
//! table ([`Expr::resolve`]) and evaluation ([`Expr::eval`]). A pot given as
//! an expression is how Hallberg's derived coefficients are written in a
//! diagram (App. 5: every coefficient a potentiometer, its setting computed
//! from the ship's data); no paper equation is implemented here.

use std::fmt;

/// A parsed pot expression: a tree of numbers, pot references, operators
/// and function calls. Values are in whatever units the pots carry; the
/// expression does no unit checking.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A numeric literal (`pi` parses to π).
    Num(f64),
    /// A pot, by name until [`Expr::resolve`] turns it into an index.
    Name(String),
    /// A resolved pot: index into the value slice given to [`Expr::eval`].
    Var(usize),
    /// Unary minus.
    Neg(Box<Expr>),
    /// A binary operation: operator, left operand, right operand.
    Bin(BinOp, Box<Expr>, Box<Expr>),
    /// A built-in function applied to its argument.
    Call(Func, Box<Expr>),
}

/// A binary operator of the expression grammar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/` (IEEE division: by zero gives ±inf or NaN, not an error).
    Div,
    /// `^`, right-associative, `x.powf(y)`.
    Pow,
}

/// A built-in function of the expression grammar (one f64 argument,
/// angles in radians; outside the domain the result is NaN, as in `f64`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    /// `sqrt`: square root.
    Sqrt,
    /// `abs`: absolute value.
    Abs,
    /// `exp`: eˣ.
    Exp,
    /// `ln`: natural logarithm.
    Ln,
    /// `log10`: base-10 logarithm.
    Log10,
    /// `sin` (rad).
    Sin,
    /// `cos` (rad).
    Cos,
    /// `tan` (rad).
    Tan,
    /// `atan`: arc tangent, in rad.
    Atan,
    /// `tanh`: hyperbolic tangent.
    Tanh,
}

impl Func {
    const ALL: [(&'static str, Func); 10] = [
        ("sqrt", Func::Sqrt),
        ("abs", Func::Abs),
        ("exp", Func::Exp),
        ("ln", Func::Ln),
        ("log10", Func::Log10),
        ("sin", Func::Sin),
        ("cos", Func::Cos),
        ("tan", Func::Tan),
        ("atan", Func::Atan),
        ("tanh", Func::Tanh),
    ];
    fn from_name(s: &str) -> Option<Func> {
        Self::ALL.iter().find(|(n, _)| *n == s).map(|(_, f)| *f)
    }
    fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, f)| *f == self)
            .map(|(n, _)| *n)
            .unwrap_or("?")
    }
    fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sqrt => x.sqrt(),
            Func::Abs => x.abs(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Log10 => x.log10(),
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Atan => x.atan(),
            Func::Tanh => x.tanh(),
        }
    }
}

/// Longest expression text the parser reads, in characters.
pub const MAX_LENGTH: usize = 10_000;
/// Deepest nesting (parentheses, signs, powers, function calls) the parser
/// accepts: recursion in the parser stays bounded.
pub const MAX_DEPTH: usize = 200;
/// Most nodes (numbers, names, operators, calls) an expression may have: the
/// depth of the tree, and so of every recursive walk over it (resolve, eval,
/// display, drop), stays bounded even for a long sum.
pub const MAX_NODES: usize = 1_000;

/// A parse error at a character offset (0-based) in the expression text.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message} (at character {})", offset + 1)]
pub struct ExprError {
    /// 0-based character offset of the fault.
    pub offset: usize,
    /// What is wrong.
    pub message: ExprProblem,
}

/// What is wrong with an expression, with the data that says so.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExprProblem {
    /// Nothing but white space.
    #[error("empty expression")]
    Empty,
    /// A character left over after a complete expression.
    #[error("unexpected `{0}`")]
    Unexpected(char),
    /// The text ends where a number, a name or `(` should come.
    #[error("expression ends where a value was expected")]
    EndsEarly,
    /// A character that cannot start a value.
    #[error("unexpected `{0}` where a value was expected")]
    NotAValue(char),
    /// `(` without its `)`.
    #[error("missing `)`")]
    MissingParen,
    /// `f(x` without its `)`.
    #[error("missing `)` after function argument")]
    MissingArgParen,
    /// Digits that do not make a number.
    #[error("`{0}` is not a number")]
    NotANumber(String),
    /// A number too large for a 64-bit float, e.g. `1e999`.
    #[error("`{0}` is not a finite number")]
    NotFinite(String),
    /// `name(` with a name that is not a function.
    #[error("unknown function `{0}` (known: sqrt, abs, exp, ln, log10, sin, cos, tan, atan, tanh)")]
    UnknownFunction(String),
    /// Longer than [`MAX_LENGTH`] characters.
    #[error("the expression is {length} characters long; at most {limit} are read")]
    TooLong {
        /// Characters in the text.
        length: usize,
        /// [`MAX_LENGTH`].
        limit: usize,
    },
    /// Nested deeper than [`MAX_DEPTH`].
    #[error("the expression nests deeper than {limit} levels")]
    TooDeep {
        /// [`MAX_DEPTH`].
        limit: usize,
    },
    /// More than [`MAX_NODES`] numbers, names and operators.
    #[error("the expression has more than {limit} terms and operators")]
    TooManyTerms {
        /// [`MAX_NODES`].
        limit: usize,
    },
}

impl crate::error::Classify for ExprError {
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}

/// A name in an expression that is not a pot (from [`Expr::resolve`]).
/// Dereferences to the name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct UnknownName(pub String);

impl crate::error::Classify for UnknownName {
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}

impl std::ops::Deref for UnknownName {
    type Target = str;
    fn deref(&self) -> &str {
        &self.0
    }
}

struct Parser {
    chars: Vec<char>,
    i: usize,
    /// Current nesting depth.
    depth: usize,
    /// Nodes made so far.
    nodes: usize,
}

impl Expr {
    /// Parse a pot expression (grammar in the module header); names stay
    /// unresolved ([`Expr::Name`]).
    ///
    /// # Errors
    /// [`ExprError`] with the character offset of the problem: a syntax
    /// error, an unknown function, or input past [`MAX_LENGTH`],
    /// [`MAX_DEPTH`] or [`MAX_NODES`].
    pub fn parse(src: &str) -> Result<Expr, ExprError> {
        let length = src.chars().count();
        if length > MAX_LENGTH {
            return Err(ExprError {
                offset: MAX_LENGTH,
                message: ExprProblem::TooLong {
                    length,
                    limit: MAX_LENGTH,
                },
            });
        }
        let mut p = Parser {
            chars: src.chars().collect(),
            i: 0,
            depth: 0,
            nodes: 0,
        };
        p.skip_ws();
        if p.i >= p.chars.len() {
            return Err(ExprError {
                offset: 0,
                message: ExprProblem::Empty,
            });
        }
        let e = p.expr()?;
        p.skip_ws();
        if let Some(&c) = p.chars.get(p.i) {
            return Err(p.err(ExprProblem::Unexpected(c)));
        }
        Ok(e)
    }

    /// Every pot name the expression refers to, with its offset.
    pub fn names(&self) -> Vec<&str> {
        let mut out = Vec::new();
        self.walk(&mut |e| {
            if let Expr::Name(n) = e {
                out.push(n.as_str());
            }
        });
        out
    }

    /// Every resolved pot index the expression refers to, in order.
    pub fn vars(&self) -> Vec<usize> {
        let mut out = Vec::new();
        self.walk(&mut |e| {
            if let Expr::Var(i) = e {
                out.push(*i);
            }
        });
        out
    }

    fn walk<'s>(&'s self, f: &mut impl FnMut(&'s Expr)) {
        f(self);
        match self {
            Expr::Neg(a) | Expr::Call(_, a) => a.walk(f),
            Expr::Bin(_, a, b) => {
                a.walk(f);
                b.walk(f);
            }
            _ => {}
        }
    }

    /// Replace names by indices; `lookup` returns `None` for unknown names.
    pub fn resolve(&self, lookup: &impl Fn(&str) -> Option<usize>) -> Result<Expr, UnknownName> {
        Ok(match self {
            Expr::Num(v) => Expr::Num(*v),
            Expr::Var(i) => Expr::Var(*i),
            Expr::Name(n) => Expr::Var(lookup(n).ok_or_else(|| UnknownName(n.clone()))?),
            Expr::Neg(a) => Expr::Neg(Box::new(a.resolve(lookup)?)),
            Expr::Call(f, a) => Expr::Call(*f, Box::new(a.resolve(lookup)?)),
            Expr::Bin(op, a, b) => Expr::Bin(
                *op,
                Box::new(a.resolve(lookup)?),
                Box::new(b.resolve(lookup)?),
            ),
        })
    }

    /// Evaluate a resolved expression with pot values `vars` (NaN for a
    /// name not resolved or an index past `vars`).
    pub fn eval(&self, vars: &[f64]) -> f64 {
        match self {
            Expr::Num(v) => *v,
            Expr::Var(i) => vars.get(*i).copied().unwrap_or(f64::NAN),
            Expr::Name(_) => f64::NAN,
            Expr::Neg(a) => -a.eval(vars),
            Expr::Call(f, a) => f.apply(a.eval(vars)),
            Expr::Bin(op, a, b) => {
                let (x, y) = (a.eval(vars), b.eval(vars));
                match op {
                    BinOp::Add => x + y,
                    BinOp::Sub => x - y,
                    BinOp::Mul => x * y,
                    BinOp::Div => x / y,
                    BinOp::Pow => x.powf(y),
                }
            }
        }
    }

    /// The single pot this expression is, if it is just a name.
    pub fn as_name(&self) -> Option<&str> {
        match self {
            Expr::Name(n) => Some(n),
            _ => None,
        }
    }

    /// Display with pot names substituted for indices.
    pub fn display_with<'n>(&'n self, names: &'n [String]) -> impl fmt::Display + 'n {
        ExprDisplay { e: self, names }
    }
}

struct ExprDisplay<'a> {
    e: &'a Expr,
    names: &'a [String],
}

impl fmt::Display for ExprDisplay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fn go(e: &Expr, names: &[String], f: &mut fmt::Formatter<'_>) -> fmt::Result {
            match e {
                Expr::Num(v) => write!(f, "{v}"),
                Expr::Name(n) => write!(f, "{n}"),
                Expr::Var(i) => write!(f, "{}", names.get(*i).map(String::as_str).unwrap_or("?")),
                Expr::Neg(a) => {
                    write!(f, "-(")?;
                    go(a, names, f)?;
                    write!(f, ")")
                }
                Expr::Call(func, a) => {
                    write!(f, "{}(", func.name())?;
                    go(a, names, f)?;
                    write!(f, ")")
                }
                Expr::Bin(op, a, b) => {
                    let s = match op {
                        BinOp::Add => "+",
                        BinOp::Sub => "-",
                        BinOp::Mul => "*",
                        BinOp::Div => "/",
                        BinOp::Pow => "^",
                    };
                    write!(f, "(")?;
                    go(a, names, f)?;
                    write!(f, "{s}")?;
                    go(b, names, f)?;
                    write!(f, ")")
                }
            }
        }
        go(self.e, self.names, f)
    }
}

impl Parser {
    fn err(&self, message: ExprProblem) -> ExprError {
        ExprError {
            offset: self.i,
            message,
        }
    }
    /// Count a node made at `offset`; an error past [`MAX_NODES`].
    fn node(&mut self, offset: usize) -> Result<(), ExprError> {
        self.nodes += 1;
        if self.nodes > MAX_NODES {
            return Err(ExprError {
                offset,
                message: ExprProblem::TooManyTerms { limit: MAX_NODES },
            });
        }
        Ok(())
    }
    fn skip_ws(&mut self) {
        while self.i < self.chars.len() && self.chars[self.i].is_whitespace() {
            self.i += 1;
        }
    }
    fn peek(&mut self) -> Option<char> {
        self.skip_ws();
        self.chars.get(self.i).copied()
    }
    fn expr(&mut self) -> Result<Expr, ExprError> {
        let mut lhs = self.term()?;
        while let Some(c @ ('+' | '-')) = self.peek() {
            self.node(self.i)?;
            self.i += 1;
            let rhs = self.term()?;
            let op = if c == '+' { BinOp::Add } else { BinOp::Sub };
            lhs = Expr::Bin(op, Box::new(lhs), Box::new(rhs));
        }
        Ok(lhs)
    }
    fn term(&mut self) -> Result<Expr, ExprError> {
        let mut lhs = self.unary()?;
        while let Some(c @ ('*' | '/')) = self.peek() {
            self.node(self.i)?;
            self.i += 1;
            let rhs = self.unary()?;
            let op = if c == '*' { BinOp::Mul } else { BinOp::Div };
            lhs = Expr::Bin(op, Box::new(lhs), Box::new(rhs));
        }
        Ok(lhs)
    }
    /// Every recursion of the parser passes through here: the depth is
    /// counted and bounded by [`MAX_DEPTH`].
    fn unary(&mut self) -> Result<Expr, ExprError> {
        self.peek();
        if self.depth >= MAX_DEPTH {
            return Err(self.err(ExprProblem::TooDeep { limit: MAX_DEPTH }));
        }
        self.depth += 1;
        let r = self.unary_inner();
        self.depth -= 1;
        r
    }
    fn unary_inner(&mut self) -> Result<Expr, ExprError> {
        match self.peek() {
            Some('-') => {
                self.node(self.i)?;
                self.i += 1;
                Ok(Expr::Neg(Box::new(self.unary()?)))
            }
            Some('+') => {
                self.i += 1;
                self.unary()
            }
            _ => self.power(),
        }
    }
    fn power(&mut self) -> Result<Expr, ExprError> {
        let base = self.atom()?;
        if self.peek() == Some('^') {
            self.node(self.i)?;
            self.i += 1;
            let exp = self.unary()?;
            return Ok(Expr::Bin(BinOp::Pow, Box::new(base), Box::new(exp)));
        }
        Ok(base)
    }
    fn atom(&mut self) -> Result<Expr, ExprError> {
        let Some(c) = self.peek() else {
            return Err(self.err(ExprProblem::EndsEarly));
        };
        if c == '(' {
            self.i += 1;
            let e = self.expr()?;
            if self.peek() != Some(')') {
                return Err(self.err(ExprProblem::MissingParen));
            }
            self.i += 1;
            return Ok(e);
        }
        if c.is_ascii_digit() || c == '.' {
            let start = self.i;
            while self.i < self.chars.len()
                && (self.chars[self.i].is_ascii_digit() || self.chars[self.i] == '.')
            {
                self.i += 1;
            }
            if self.i < self.chars.len() && matches!(self.chars[self.i], 'e' | 'E') {
                let save = self.i;
                self.i += 1;
                if self.i < self.chars.len() && matches!(self.chars[self.i], '+' | '-') {
                    self.i += 1;
                }
                let digits = self.i;
                while self.i < self.chars.len() && self.chars[self.i].is_ascii_digit() {
                    self.i += 1;
                }
                if self.i == digits {
                    self.i = save;
                }
            }
            self.node(start)?;
            let text: String = self.chars[start..self.i].iter().collect();
            return match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Expr::Num(v)),
                Ok(_) => Err(ExprError {
                    offset: start,
                    message: ExprProblem::NotFinite(text),
                }),
                Err(_) => Err(ExprError {
                    offset: start,
                    message: ExprProblem::NotANumber(text),
                }),
            };
        }
        if c.is_alphabetic() || c == '_' {
            let start = self.i;
            while self.i < self.chars.len()
                && (self.chars[self.i].is_alphanumeric() || self.chars[self.i] == '_')
            {
                self.i += 1;
            }
            self.node(start)?;
            let name: String = self.chars[start..self.i].iter().collect();
            if self.peek() == Some('(') {
                let Some(func) = Func::from_name(&name) else {
                    return Err(ExprError {
                        offset: start,
                        message: ExprProblem::UnknownFunction(name),
                    });
                };
                self.i += 1;
                let arg = self.expr()?;
                if self.peek() != Some(')') {
                    return Err(self.err(ExprProblem::MissingArgParen));
                }
                self.i += 1;
                return Ok(Expr::Call(func, Box::new(arg)));
            }
            if name == "pi" {
                return Ok(Expr::Num(std::f64::consts::PI));
            }
            return Ok(Expr::Name(name));
        }
        Err(self.err(ExprProblem::NotAValue(c)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(s: &str, names: &[(&str, f64)]) -> f64 {
        let e = Expr::parse(s).unwrap();
        let r = e
            .resolve(&|n| names.iter().position(|(k, _)| *k == n))
            .unwrap();
        let vals: Vec<f64> = names.iter().map(|(_, v)| *v).collect();
        r.eval(&vals)
    }

    #[test]
    fn precedence_and_functions() {
        assert_eq!(ev("1 + 2*3", &[]), 7.0);
        assert_eq!(ev("-2^2", &[]), -4.0);
        assert_eq!(ev("2^3^2", &[]), 512.0);
        assert_eq!(ev("1/a_z", &[("a_z", 4.0)]), 0.25);
        assert_eq!(ev("(1 - x) * -3", &[("x", 2.0)]), 3.0);
        assert!((ev("sqrt(b/a)", &[("a", 57.0), ("b", 1697.0)]) - 5.4564).abs() < 1e-4);
        assert_eq!(ev("1.5e-3*2", &[]), 0.003);
        assert!((ev("2*pi", &[]) - std::f64::consts::TAU).abs() < 1e-15);
    }

    #[test]
    fn errors_point_at_the_character() {
        let e = Expr::parse("1/(a_z").unwrap_err();
        assert_eq!(e.offset, 6);
        let e = Expr::parse("foo(2)").unwrap_err();
        assert!(matches!(e.message, ExprProblem::UnknownFunction(ref n) if n == "foo"));
        let e = Expr::parse("2 $ 3").unwrap_err();
        assert_eq!(e.offset, 2);
        assert!(Expr::parse("  ").is_err());
    }

    #[test]
    fn hostile_expressions_are_refused_with_a_position() {
        let deep = format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000));
        let e = Expr::parse(&deep).unwrap_err();
        assert!(matches!(e.message, ExprProblem::TooLong { .. }));
        let deep = format!("{}1{}", "(".repeat(4_000), ")".repeat(4_000));
        let e = Expr::parse(&deep).unwrap_err();
        assert_eq!(e.message, ExprProblem::TooDeep { limit: MAX_DEPTH });
        assert_eq!(e.offset, MAX_DEPTH);
        let e = Expr::parse(&"-".repeat(5_000)).unwrap_err();
        assert!(matches!(e.message, ExprProblem::TooDeep { .. }));
        let sum = vec!["x"; 4_000].join("+");
        let e = Expr::parse(&sum).unwrap_err();
        assert!(matches!(e.message, ExprProblem::TooManyTerms { .. }));
        let e = Expr::parse("2*1e999").unwrap_err();
        assert_eq!(
            (e.offset, e.message),
            (2, ExprProblem::NotFinite("1e999".into()))
        );
        // within the limits, long sums still parse and evaluate
        let sum = vec!["1"; 400].join("+");
        assert_eq!(ev(&sum, &[]), 400.0);
        let e = Expr::parse("a+b").unwrap();
        assert_eq!(e.resolve(&|_| None).unwrap_err().0, "a");
    }
}

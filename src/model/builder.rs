//! Build a [`Diagram`] in code, as a programmer would patch the machine:
//!
//! ```
//! use seda::model::DiagramBuilder;
//! // x'' = k x + c x', released from x = 1: a damped oscillator
//! let diagram = DiagramBuilder::new("oscillator")
//!     .run(10.0, 0.001, Some(0.01))
//!     .pot("k", -4.0)
//!     .pot("c", -0.4)
//!     .integrator("x", &["v"], Some(1.0))
//!     .integrator("v", &["kx", "cv"], None)
//!     .pot_block("kx", "x", "k")
//!     .pot_block("cv", "v", "c")
//!     .record("x", "m")
//!     .build();
//! // validated and compiled in one place, as a file is
//! let program = seda::diagram::compile_model(&diagram).unwrap().program;
//! assert_eq!(program.states.len(), 2);
//! ```
//!
//! A built diagram is validated where a read one is: by the compiler
//! ([`crate::diagram::compile_model`]), so the model itself depends on
//! nothing downstream.

use super::{Block, Channel, Coef, Diagram, Function, Kind, Pot, Run, Sections, Signal, Value};
/// A diagram under construction.
#[derive(Debug, Clone)]
pub struct DiagramBuilder {
    d: Diagram,
}

impl DiagramBuilder {
    /// Start a diagram with this name.
    pub fn new(name: &str) -> DiagramBuilder {
        DiagramBuilder {
            d: Diagram {
                name: Some(name.to_string()),
                sections: Sections {
                    blocks: Some(super::Loc::NONE),
                    recorder: Some(super::Loc::NONE),
                },
                ..Diagram::default()
            },
        }
    }
    /// Its unit system (free text, e.g. "kp, m, s, rad").
    pub fn units(mut self, units: &str) -> Self {
        self.d.units = Some(units.to_string());
        self
    }
    /// Run settings: end time, RK4 step and recorder interval (s).
    pub fn run(mut self, t_end: f64, dt: f64, sample: Option<f64>) -> Self {
        self.d.run = Some(Run::new(t_end, dt, sample));
        self
    }
    /// A numeric pot.
    pub fn pot(mut self, name: &str, value: f64) -> Self {
        self.d.pots.push(Pot::number(name, value));
        self
    }
    /// A pot that is an expression of other pots (e.g. `"1/a_z"`).
    pub fn derived_pot(mut self, name: &str, expr: &str) -> Self {
        let mut p = Pot::number(name, 0.0);
        p.value = Value::Expr(expr.to_string());
        self.d.pots.push(p);
        self
    }
    /// Any block.
    pub fn block(mut self, block: Block) -> Self {
        self.d.blocks.push(block);
        self
    }
    /// An integrator of the sum of `inputs` (each `x` or `-x`), starting at
    /// `initial`.
    pub fn integrator(self, id: &str, inputs: &[&str], initial: Option<f64>) -> Self {
        let kind = Kind::Integrator {
            inputs: inputs.iter().map(|s| Signal::of(s)).collect(),
            initial: initial.map(Coef::number),
        };
        self.block(Block::new(id, kind))
    }
    /// A summer of `inputs` (each `x` or `-x`).
    pub fn summer(self, id: &str, inputs: &[&str]) -> Self {
        let kind = Kind::Summer {
            inputs: inputs.iter().map(|s| Signal::of(s)).collect(),
        };
        self.block(Block::new(id, kind))
    }
    /// A potentiometer: `coefficient` (a pot name or expression) times `input`.
    pub fn pot_block(self, id: &str, input: &str, coefficient: &str) -> Self {
        let kind = Kind::Pot {
            input: Signal::of(input),
            coefficient: Coef::expr(coefficient),
        };
        self.block(Block::new(id, kind))
    }
    /// A multiplier of two signals.
    pub fn multiplier(self, id: &str, a: &str, b: &str) -> Self {
        let kind = Kind::Multiplier {
            inputs: [Signal::of(a), Signal::of(b)],
        };
        self.block(Block::new(id, kind))
    }
    /// A function generator.
    pub fn function(self, id: &str, input: &str, function: Function) -> Self {
        let kind = Kind::Function {
            input: Signal::of(input),
            function,
            function_at: super::Loc::NONE,
        };
        self.block(Block::new(id, kind))
    }
    /// A constant: a number, pot name or expression.
    pub fn constant(self, id: &str, value: Value) -> Self {
        self.block(Block::new(
            id,
            Kind::Constant {
                value: Coef::new(value),
            },
        ))
    }
    /// The time t.
    pub fn time(self, id: &str) -> Self {
        self.block(Block::new(id, Kind::Time))
    }
    /// Record a block's output under its id, with a unit.
    pub fn record(mut self, signal: &str, unit: &str) -> Self {
        self.d.recorder.push(Channel::new(signal, Some(unit)));
        self
    }
    /// The diagram (validate it by compiling it).
    pub fn build(self) -> Diagram {
        self.d
    }
}

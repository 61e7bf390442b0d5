//! seda — a digital SEDA analog computer for ship motions.
//!
//! Data flow: [`diagram`] (YAML → validated, compiled [`engine::Program`]) →
//! [`engine`] (pots bound → RK4 → [`engine::Trace`]) → [`record`] (CSV in
//! and out) → [`plot`] (pen-recorder SVG).
//!
//! Equation numbers in the docs refer to B. Hallberg, *The equations of
//! motion for the pitching and heaving of a ship*, Chalmers Report 29.

pub mod bench;
pub mod demo;
pub mod diagnose;
pub mod diagram;
pub mod engine;
pub mod error;
pub mod fit;
pub mod output;
pub mod plot;
pub mod pots;
pub mod record;
pub mod run;
pub mod scale;
pub mod source;
pub mod strip;

pub use diagram::{DiagramError, load};
pub use engine::{EngineError, Machine, Program, Trace, simulate};

//! The report of `seda run`: what a run of a diagram did, per channel, as
//! JSON (`Serialize`, the fields `seda run --json` prints) and as the
//! printed table (`Display`).

use crate::engine::{ChannelSummary, RunSettings, Trace};
use serde::Serialize;
use std::fmt;
use std::path::Path;

/// A run's summary.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Per-channel figures, in recorder order.
    pub channels: Vec<ChannelSummary>,
    /// The diagram file.
    pub diagram: String,
    /// RK4 step (s).
    pub dt: f64,
    /// The diagram's name.
    pub name: String,
    /// Recorder sample interval (s).
    pub sample: f64,
    /// Recorded samples.
    pub samples: usize,
    /// RK4 steps taken.
    pub steps: usize,
    /// Steps per second of wall time.
    pub steps_per_s: f64,
    /// End time (s).
    pub t_end: f64,
    /// Wall time of the run (s).
    pub wall_time_s: f64,
}

impl RunSummary {
    /// The summary of `trace`, a run of diagram `name` (file `diagram`) with
    /// `run` settings that took `wall` seconds.
    pub fn new(diagram: &Path, name: &str, run: &RunSettings, trace: &Trace, wall: f64) -> Self {
        RunSummary {
            channels: trace.summary(),
            diagram: diagram.display().to_string(),
            dt: run.dt,
            name: name.to_string(),
            sample: run.sample,
            samples: trace.t.len(),
            steps: trace.steps,
            steps_per_s: trace.steps as f64 / wall.max(1e-12),
            t_end: run.t_end,
            wall_time_s: wall,
        }
    }
}

impl fmt::Display for RunSummary {
    /// The table `seda run` prints.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} RK4 steps of {} s in {:.3} s",
            self.name, self.steps, self.dt, self.wall_time_s
        )?;
        for c in &self.channels {
            let period = c
                .period
                .map(|p| format!("{p:.4} s"))
                .unwrap_or_else(|| "—".into());
            write!(
                f,
                "\n  {:<10} min {:>12.5e}  max {:>12.5e}  final {:>12.5e} {:<4} period {period}",
                c.name, c.min, c.max, c.final_value, c.unit
            )?;
        }
        Ok(())
    }
}

/// What a diagram compiles to (`seda check`, `Display`): blocks, states,
/// pots, operations, algebraic loops and how each is solved, recorder.
#[derive(Debug, Clone, Copy)]
pub struct ProgramSummary<'a> {
    /// The diagram file.
    pub path: &'a Path,
    /// Its program.
    pub program: &'a crate::engine::Program,
}

impl fmt::Display for ProgramSummary<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let program = self.program;
        let n_loops = program.loops.len();
        write!(
            f,
            "{}: ok — {} blocks, {} states, {} pots, {} operations, {} algebraic loop{}",
            self.path.display(),
            program.blocks.len(),
            program.states.len(),
            program.pots.len(),
            program.ops.len(),
            n_loops,
            if n_loops == 1 { "" } else { "s" }
        )?;
        for lp in &program.loops {
            let names: Vec<String> = lp.members.iter().map(|&s| program.slot_name(s)).collect();
            let tears: Vec<String> = lp.tears.iter().map(|&s| program.slot_name(s)).collect();
            write!(
                f,
                "\n  loop [{}] torn at [{}], solved {}",
                names.join(", "),
                tears.join(", "),
                if lp.linear {
                    "by a linear solve"
                } else {
                    "by Newton iteration"
                }
            )?;
        }
        let channels: Vec<String> = program
            .channels
            .iter()
            .map(|c| format!("{} [{}]", c.name, c.unit))
            .collect();
        write!(f, "\n  recorder: {}", channels.join(", "))
    }
}

/// A machine-unit run (`seda run --machine-units`, `Display`): steps, time
/// scale, pots, and each amplifier's range in volts.
#[derive(Debug, Clone)]
pub struct MachineRunSummary {
    /// The machine program's name.
    pub name: String,
    /// RK4 steps in computer time.
    pub steps: usize,
    /// Computer time per real time.
    pub time_scale: f64,
    /// Pots of the machine.
    pub pots: usize,
    /// Per-channel figures (V).
    pub channels: Vec<ChannelSummary>,
}

impl fmt::Display for MachineRunSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} in machine units: {} RK4 steps in computer time (×{}), {} pots",
            self.name, self.steps, self.time_scale, self.pots
        )?;
        for c in &self.channels {
            write!(
                f,
                "\n  {:<10} min {:>9.3} V  max {:>9.3} V",
                c.name, c.min, c.max
            )?;
        }
        Ok(())
    }
}

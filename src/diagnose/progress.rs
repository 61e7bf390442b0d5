//! What a diagnosis tells its caller as it works: events with counts
//! ([`Event`]), heard by a [`Progress`] (the CLI draws a progress bar per
//! round from them; [`Messages`] turns them into the one-line messages a
//! plain `Fn(&str)` hears).

use std::fmt;

/// One step of a diagnosis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event<'a> {
    /// The diagram as given is being fitted.
    Baseline,
    /// A round of the search starts: `candidates` are fitted in it.
    Round {
        /// The round (1 = against the diagram as given).
        round: usize,
        /// Candidates the round fits.
        candidates: usize,
    },
    /// One candidate of the round has been fitted (whole records and
    /// halves); sent from the worker thread that fitted it.
    Candidate {
        /// The round.
        round: usize,
        /// The candidate's physics.
        physics: &'a str,
        /// The equation it enters.
        equation: &'a str,
    },
    /// A candidate that passed the evidence is put to the physics tests
    /// (fitted to each record or block alone, [`super::physics`]).
    Testing {
        /// The candidate's physics.
        physics: &'a str,
        /// The equation it enters.
        equation: &'a str,
        /// What the records are split into: `records`, `blocks` or `none`.
        units: &'a str,
    },
    /// The accepted findings are judged again, each against the final
    /// model of the others.
    Rejudging {
        /// Findings accepted.
        findings: usize,
    },
    /// A candidate is accepted.
    Accepted {
        /// The physics accepted.
        physics: &'a str,
        /// The equation it enters.
        equation: &'a str,
    },
}

impl fmt::Display for Event<'_> {
    /// The messages `seda diagnose` has always printed.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Event::Baseline => write!(f, "fitting the diagram as given"),
            Event::Round { round, candidates } => {
                write!(f, "round {round}: trying {candidates} candidates")
            }
            Event::Candidate {
                round,
                physics,
                equation,
            } => write!(
                f,
                "round {round}: fitted {physics} in the {equation} equation"
            ),
            Event::Testing {
                physics,
                equation,
                units,
            } => write!(
                f,
                "testing {physics} in the {equation} equation on each of the {units}"
            ),
            Event::Rejudging { findings } => write!(
                f,
                "judging the {findings} findings again, each against the others"
            ),
            Event::Accepted { physics, equation } => {
                write!(f, "accepted {physics} in the {equation} equation")
            }
        }
    }
}

/// Hears a diagnosis' [`Event`]s, from several worker threads.
pub trait Progress: Sync {
    /// One event.
    fn event(&self, event: &Event<'_>);
}

/// A [`Progress`] that passes every event but [`Event::Candidate`] as its
/// message to a plain callback.
pub struct Messages<'a>(pub &'a (dyn Fn(&str) + Sync));

impl Progress for Messages<'_> {
    fn event(&self, event: &Event<'_>) {
        if !matches!(event, Event::Candidate { .. }) {
            (self.0)(&event.to_string());
        }
    }
}

/// A [`Progress`] that hears nothing.
pub struct Silent;

impl Progress for Silent {
    fn event(&self, _: &Event<'_>) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn messages_are_the_old_lines_without_the_candidates() {
        let heard = Mutex::new(Vec::new());
        let f = |m: &str| heard.lock().unwrap().push(m.to_string());
        let p = Messages(&f);
        p.event(&Event::Baseline);
        p.event(&Event::Round {
            round: 2,
            candidates: 14,
        });
        p.event(&Event::Candidate {
            round: 2,
            physics: "cubic_damping",
            equation: "phi",
        });
        p.event(&Event::Accepted {
            physics: "cubic_damping",
            equation: "phi",
        });
        assert_eq!(
            *heard.lock().unwrap(),
            [
                "fitting the diagram as given",
                "round 2: trying 14 candidates",
                "accepted cubic_damping in the phi equation"
            ]
        );
    }
}

//! The library of candidate physics: each candidate is a typed patch to the
//! diagram ([`crate::model::Patch`]) — new blocks and pots feeding a named
//! equation — with the physical explanation a test engineer expects.
//!
//! Owns finding the degrees of freedom of a diagram ([`dofs`]), the
//! candidate list ([`candidates`], names in [`NAMES`]) and applying chosen
//! candidates ([`apply`]). Each candidate is a term of Hallberg's complete
//! equations (eq. 8–9, all terms on the right-hand side) or of the ITTC
//! damping series (7.5-02-07-04.5 eq. 3.2), added at zero and tuned by the
//! fit:
//!
//! ```text
//! quadratic_damping              n2 x'|x'|        Hallberg eq. 8–9 (n_z2, n_θ2); ITTC 3.2
//! cubic_damping                  n3 x'³           ITTC eq. 3.2
//! coulomb_friction               fc sign(x')      rig friction; no paper term
//! nonlinear_restoring_quadratic  b2 x²            eq. 8–9 (b_z2, b_θ2; values eq. 32)
//! nonlinear_restoring_cubic      b3 x³            eq. 8–9 (b_z3, b_θ3; values eq. 32)
//! hydrostatic_coupling           p y              eq. 8–11 (p_z1, p_θ1; eq. 32–33)
//! hydrodynamic_coupling          q1 y' + q2 y''   eq. 8–9 (q_z1, q_z2, q_θ1, q_θ2)
//! nonlinear_coupling             p2 x y + p3 y²   eq. 8–9 (p_zθ, p_z2; App. 6)
//! sensor_offset                  recorded x + c   a zero error of the transducer
//! ```
//! (x the equation's own motion, y the other degree of freedom's.)

use crate::model::{Block, Coef, Diagram, Edit, Function, Kind, Patch, Pot, Signal, Value};

/// One degree of freedom of the diagram, found from a recorded channel:
/// position integrator ← velocity integrator ← acceleration ← equation summer.
#[derive(Debug, Clone)]
pub struct Dof {
    /// The recorder channel (e.g. `z`).
    pub channel: String,
    /// The recorded signal (the position integrator).
    pub pos: String,
    /// The velocity signal (output of the velocity integrator, input of
    /// the position integrator).
    pub vel: String,
    /// The acceleration signal (input of the velocity integrator).
    pub acc: String,
    /// The summer where the equation's terms are added.
    pub summer: String,
    /// Sign of the gain from the summer to the acceleration (1/a > 0 for
    /// Hallberg's diagrams): a term c·g(x') dissipates when c·gain·g(v)·v < 0.
    pub gain: f64,
}

/// A candidate: named physics in a named equation.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Name of the physics, one of [`NAMES`].
    pub physics: &'static str,
    /// The equation (degree of freedom) it enters, by channel name.
    pub equation: String,
    /// What the term stands for physically, in a sentence for the report.
    pub explanation: String,
    /// The typed edit that adds the term: new pots at zero, the blocks
    /// that form the term, and the term added to the equation's summer.
    pub patch: Patch,
    /// Pots of the diagram (at zero) that the candidate tunes instead of
    /// adding blocks.
    pub tune_existing: Vec<String>,
    /// Pots that must stay on the dissipative side (the fit is rejected if
    /// one ends on its bound).
    pub dissipative: Vec<String>,
}

impl Candidate {
    /// The pots the candidate tunes: those it adds, then the existing ones.
    pub fn pots(&self) -> Vec<String> {
        self.patch
            .new_pots()
            .map(|p| p.name.clone())
            .chain(self.tune_existing.iter().cloned())
            .collect()
    }
}

/// The names of the library, as used in the output.
pub const NAMES: [&str; 9] = [
    "quadratic_damping",
    "cubic_damping",
    "coulomb_friction",
    "nonlinear_restoring_quadratic",
    "nonlinear_restoring_cubic",
    "hydrostatic_coupling",
    "hydrodynamic_coupling",
    "nonlinear_coupling",
    "sensor_offset",
];

/// A new pot at zero with its bounds and description.
fn new_pot(name: &str, lo: Option<f64>, hi: Option<f64>, description: String) -> Edit {
    Edit::AddPot(
        Pot::number(name, 0.0)
            .bounded(lo, hi)
            .described(&description),
    )
}

/// A pot block `coefficient · input`, labelled as seda's.
fn pot_block(id: &str, input: &str, coefficient: &str, label: &str) -> Edit {
    Edit::AddBlock(
        Block::new(
            id,
            Kind::Pot {
                input: Signal::of(input),
                coefficient: Coef::expr(coefficient),
            },
        )
        .labelled(&format!("seda diagnose: {label}")),
    )
}

/// A function block `f(input)`, labelled as seda's.
fn function_block(id: &str, input: &str, function: Function, label: &str) -> Edit {
    Edit::AddBlock(
        Block::new(
            id,
            Kind::Function {
                input: Signal::of(input),
                function,
                function_at: crate::model::Loc::NONE,
            },
        )
        .labelled(&format!("seda diagnose: {label}")),
    )
}

/// A new term in a summer.
fn add_term(summer: &str, signal: &str) -> Edit {
    Edit::AddInput {
        block: summer.to_string(),
        input: Signal::of(signal),
    }
}

/// The one unsigned input of a block (its signal), if it has exactly one.
fn single(b: &Block) -> Option<String> {
    match b.kind.inputs().as_slice() {
        [one] if !one.negated => Some(one.block.clone()),
        _ => None,
    }
}

/// Find the degrees of freedom: each recorded channel whose signal is an
/// integrator fed by an integrator fed by an acceleration (a summer, or a
/// pot of a summer).
pub fn dofs(file: &Diagram, pot_value: &dyn Fn(&str) -> Option<f64>) -> Vec<Dof> {
    let find = |id: &str| file.block(id);
    let mut out = Vec::new();
    for c in &file.recorder {
        let sig = c.signal.trim();
        let name = c.name().to_string();
        let Some(pos) = find(sig).filter(|b| b.is_integrator()) else {
            continue;
        };
        let Some(vel_id) = single(pos) else { continue };
        let Some(vel) = find(&vel_id).filter(|b| b.is_integrator()) else {
            continue;
        };
        let Some(acc_id) = single(vel) else { continue };
        let Some(acc) = find(&acc_id) else { continue };
        let (summer, gain) = match &acc.kind {
            Kind::Summer { .. } => (acc_id.clone(), 1.0),
            Kind::Pot { coefficient, .. } => {
                let Some(s_id) = single(acc) else { continue };
                if find(&s_id).is_none_or(|b| !matches!(b.kind, Kind::Summer { .. })) {
                    continue;
                }
                let g = coefficient_value(&coefficient.value, pot_value).unwrap_or(1.0);
                (s_id, g.signum())
            }
            _ => continue,
        };
        out.push(Dof {
            channel: name,
            pos: sig.to_string(),
            vel: vel_id,
            acc: acc_id,
            summer,
            gain,
        });
    }
    out
}

/// The value of a coefficient, with the pots' values from `pot_value`.
fn coefficient_value(v: &Value, pot_value: &dyn Fn(&str) -> Option<f64>) -> Option<f64> {
    match v {
        Value::Number(x) => Some(*x),
        Value::Expr(s) => {
            let e = crate::model::expr::Expr::parse(s).ok()?;
            let names: Vec<String> = e.names().iter().map(|s| s.to_string()).collect();
            let vals: Vec<f64> = names.iter().map(|n| pot_value(n)).collect::<Option<_>>()?;
            let r = e.resolve(&|n| names.iter().position(|x| x == n)).ok()?;
            Some(r.eval(&vals))
        }
    }
}

/// The pots of the equation's existing term g(signal), if it has one.
fn term_pots(
    file: &Diagram,
    summer: &str,
    f: Option<Function>,
    signal: &str,
) -> Option<Vec<String>> {
    let s = file.block(summer)?;
    let inputs: Vec<String> = s.kind.inputs().iter().map(|x| x.block.clone()).collect();
    for i in inputs {
        let Some(b) = file.block(&i) else { continue };
        if !has_term_block(file, b, f, signal) {
            continue;
        }
        let Kind::Pot { coefficient, .. } = &b.kind else {
            continue;
        };
        return match &coefficient.value {
            Value::Number(_) => Some(Vec::new()),
            Value::Expr(e) => {
                let e = crate::model::expr::Expr::parse(e).ok()?;
                Some(e.names().iter().map(|n| n.to_string()).collect())
            }
        };
    }
    None
}

fn has_term_block(file: &Diagram, b: &Block, f: Option<Function>, signal: &str) -> bool {
    let Kind::Pot { input, .. } = &b.kind else {
        return false;
    };
    let inner = input.block.as_str();
    match f {
        None => inner == signal,
        Some(fname) => file.block(inner).is_some_and(|g| {
            matches!(&g.kind, Kind::Function { function, input, .. }
                if *function == fname && !input.negated && input.block == signal)
        }),
    }
}

/// Every candidate of the library that the diagram does not already hold.
/// A term the diagram holds with a pot set to zero is a candidate too: its
/// pot is then tuned instead of new blocks added.
pub fn candidates(file: &Diagram, dofs: &[Dof]) -> Vec<Candidate> {
    let zero = |name: &str| {
        file.pot(name)
            .is_some_and(|p| matches!(p.value, Value::Number(x) if x == 0.0))
    };
    // (exists?, a zero pot of the existing term to tune)
    let existing = |summer: &str, f: Option<Function>, signal: &str| -> (bool, Option<String>) {
        match term_pots(file, summer, f, signal) {
            None => (false, None),
            Some(names) => (true, names.into_iter().find(|n| zero(n))),
        }
    };
    let mut out = Vec::new();
    for d in dofs {
        let ch = &d.channel;
        // dissipation: c·gain < 0
        let (dmin, dmax) = if d.gain > 0.0 {
            (None, Some(0.0))
        } else {
            (Some(0.0), None)
        };
        let single = |physics: &'static str,
                      f: Function,
                      of: &str,
                      pot: String,
                      expl: String,
                      diss: bool| {
            let gid = format!("dg_{pot}");
            let pid = format!("dp_{pot}");
            let (lo, hi) = if diss { (dmin, dmax) } else { (None, None) };
            Candidate {
                physics,
                equation: ch.clone(),
                explanation: expl,
                patch: Patch {
                    edits: vec![
                        new_pot(
                            &pot,
                            lo,
                            hi,
                            format!("{physics} in the {ch} equation (seda diagnose)"),
                        ),
                        function_block(&gid, of, f, &format!("{physics}: {}({of})", f.name())),
                        pot_block(&pid, &gid, &pot, &format!("{physics} term")),
                        add_term(&d.summer, &pid),
                    ],
                },
                dissipative: if diss { vec![pot] } else { vec![] },
                tune_existing: vec![],
            }
        };
        // A term the diagram has with its pot at zero: tune that pot instead.
        let offer = |out: &mut Vec<Candidate>,
                     physics: &'static str,
                     f: Function,
                     of: &str,
                     pot: String,
                     expl: String,
                     diss: bool| {
            match existing(&d.summer, Some(f), of) {
                (false, _) => out.push(single(physics, f, of, pot, expl, diss)),
                (true, Some(zero)) => {
                    let mut c = single(physics, f, of, pot, expl, diss);
                    c.patch = Patch::default();
                    c.dissipative = if diss { vec![zero.clone()] } else { vec![] };
                    c.tune_existing = vec![zero];
                    c.explanation = format!(
                        "{} (the diagram has the term, with its pot at zero)",
                        c.explanation
                    );
                    out.push(c);
                }
                (true, None) => {}
            }
        };
        offer(
            &mut out,
            "quadratic_damping",
            Function::XAbs,
            &d.vel,
            format!("n2_{ch}"),
            format!(
                "damping proportional to {v}|{v}|: viscous, eddy-making damping and flow separation at the bilges (Ikeda's eddy and bilge-keel components) grow with the square of the velocity",
                v = d.vel
            ),
            true,
        );
        offer(
            &mut out,
            "cubic_damping",
            Function::Cube,
            &d.vel,
            format!("n3_{ch}"),
            format!(
                "damping proportional to {v}³, the next odd term of the damping series (ITTC eq. 3.2)",
                v = d.vel
            ),
            true,
        );
        offer(
            &mut out,
            "coulomb_friction",
            Function::Sign,
            &d.vel,
            format!("fc_{ch}"),
            "a force of constant size against the velocity: dry friction in the rig — guides, heave rod, bearings — which takes the same amount from every half cycle, so small amplitudes die linearly rather than exponentially".into(),
            true,
        );
        offer(
            &mut out,
            "nonlinear_restoring_quadratic",
            Function::Square,
            &d.pos,
            format!("b2_{ch}"),
            format!(
                "a restoring term in {x}²: asymmetric restoring, as flare or non-vertical sides give a waterplane that changes between up and down",
                x = d.pos
            ),
            false,
        );
        offer(
            &mut out,
            "nonlinear_restoring_cubic",
            Function::Cube,
            &d.pos,
            format!("b3_{ch}"),
            format!(
                "a restoring term in {x}³: a hardening or softening restoring, which makes the period drift with amplitude",
                x = d.pos
            ),
            false,
        );
        // sensor offset: the recorded channel is the state plus a constant
        let oid = format!("off_{ch}");
        out.push(Candidate {
            physics: "sensor_offset",
            equation: ch.clone(),
            explanation: format!("a constant zero error in the recorded {ch}: the transducer was not zeroed at the equilibrium"),
            patch: Patch {
                edits: vec![
                    new_pot(&oid, None, None, format!("zero error of the recorded {ch} (seda diagnose)")),
                    Edit::AddBlock(
                        Block::new(&format!("dc_{oid}"), Kind::Constant { value: Coef::expr(&oid) })
                            .labelled("seda diagnose: sensor_offset"),
                    ),
                    Edit::AddBlock(
                        Block::new(
                            &format!("dm_{ch}"),
                            Kind::Summer {
                                inputs: vec![Signal::of(&d.pos), Signal::of(&format!("dc_{oid}"))],
                            },
                        )
                        .labelled(&format!("seda diagnose: the recorded {ch} with its zero error")),
                    ),
                    Edit::Record { channel: ch.clone(), signal: format!("dm_{ch}") },
                ],
            },
            dissipative: vec![],
            tune_existing: vec![],
        });
        // couplings with every other degree of freedom
        for o in dofs.iter().filter(|o| o.channel != d.channel) {
            let oc = &o.channel;
            if term_pots(file, &d.summer, None, &o.pos).is_none() {
                let pot = format!("p_{ch}_{oc}");
                out.push(Candidate {
                    physics: "hydrostatic_coupling",
                    equation: ch.clone(),
                    explanation: format!("a force in the {ch} equation proportional to {}: the centre of flotation is not above the centre of gravity, so a displacement in {oc} changes the {ch} restoring", o.pos),
                    patch: Patch {
                        edits: vec![
                            new_pot(&pot, None, None, format!("hydrostatic coupling: {} in the {ch} equation (seda diagnose)", o.pos)),
                            pot_block(&format!("dp_{pot}"), &o.pos, &pot, "hydrostatic_coupling term"),
                            add_term(&d.summer, &format!("dp_{pot}")),
                        ],
                    },
                    dissipative: vec![],
                    tune_existing: vec![],
                });
            }
            if term_pots(file, &d.summer, None, &o.vel).is_none()
                && term_pots(file, &d.summer, None, &o.acc).is_none()
            {
                let (pv, pa) = (format!("q1_{ch}_{oc}"), format!("q2_{ch}_{oc}"));
                out.push(Candidate {
                    physics: "hydrodynamic_coupling",
                    equation: ch.clone(),
                    explanation: format!("forces in the {ch} equation proportional to the {oc} velocity {} and acceleration {}: cross damping and cross added mass, as the flow set up by one motion acts on the other", o.vel, o.acc),
                    patch: Patch {
                        edits: vec![
                            new_pot(&pv, None, None, format!("hydrodynamic coupling: {} in the {ch} equation (seda diagnose)", o.vel)),
                            new_pot(&pa, None, None, format!("hydrodynamic coupling: {} in the {ch} equation (seda diagnose)", o.acc)),
                            pot_block(&format!("dp_{pv}"), &o.vel, &pv, "hydrodynamic_coupling velocity term"),
                            pot_block(&format!("dp_{pa}"), &o.acc, &pa, "hydrodynamic_coupling acceleration term (an algebraic loop)"),
                            add_term(&d.summer, &format!("dp_{pv}")),
                            add_term(&d.summer, &format!("dp_{pa}")),
                        ],
                    },
                    dissipative: vec![],
                    tune_existing: vec![],
                });
            }
            {
                let (pm, ps) = (format!("p2_{ch}_{oc}"), format!("p3_{ch}_{oc}"));
                let mid = format!("dm_{ch}_{oc}");
                let sqid = format!("dsq_{oc}_{ch}");
                out.push(Candidate {
                    physics: "nonlinear_coupling",
                    equation: ch.clone(),
                    explanation: format!("terms in {}·{} and {}² in the {ch} equation: the exact hydrostatics of the inclined, heaved hull (Hallberg's p_z2, p_zθ, App. 6)", d.pos, o.pos, o.pos),
                    patch: Patch {
                        edits: vec![
                            new_pot(&pm, None, None, format!("non-linear coupling: {}·{} in the {ch} equation (seda diagnose)", d.pos, o.pos)),
                            new_pot(&ps, None, None, format!("non-linear coupling: {}² in the {ch} equation (seda diagnose)", o.pos)),
                            Edit::AddBlock(
                                Block::new(&mid, Kind::Multiplier { inputs: [Signal::of(&d.pos), Signal::of(&o.pos)] })
                                    .labelled("seda diagnose: nonlinear_coupling product"),
                            ),
                            function_block(&sqid, &o.pos, Function::Square, "nonlinear_coupling square"),
                            pot_block(&format!("dp_{pm}"), &mid, &pm, "nonlinear_coupling product term"),
                            pot_block(&format!("dp_{ps}"), &sqid, &ps, "nonlinear_coupling square term"),
                            add_term(&d.summer, &format!("dp_{pm}")),
                            add_term(&d.summer, &format!("dp_{ps}")),
                        ],
                    },
                    dissipative: vec![],
                    tune_existing: vec![],
                });
            }
        }
    }
    out
}

/// Apply patches to a diagram, with pot values from `values` (name → value)
/// where given: new pots start there (or at their patch's start value), and
/// the base's numeric pots take them too. A patch that does not fit the
/// diagram (it was made for another one) is left out.
pub fn apply(base: &Diagram, patches: &[&Patch], values: &dyn Fn(&str) -> Option<f64>) -> Diagram {
    let mut f = base.clone();
    for p in patches {
        let mut p = (*p).clone();
        for e in &mut p.edits {
            if let Edit::AddPot(pot) = e
                && let Some(v) = values(&pot.name)
            {
                pot.value = Value::Number(v);
            }
        }
        // candidates are made from this diagram, so they fit it
        let _ = f.apply_patch(&p);
    }
    f.set_pot_values(values);
    f
}

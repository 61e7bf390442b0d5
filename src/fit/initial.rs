//! Fitted initial conditions carried into a diagram (issue 11 item 7):
//! each record of a fit is its own run with its own start states
//! ([`super::FitReport::initial`]), so that a diagram with fitted pots
//! alone does not reproduce the fitted traces. [`carry`] gives every
//! start state a pot — the integrator's own `initial:` pot where it has
//! one used nowhere else (e.g. `z0`, `theta0`), else a new pot
//! `ic_<integrator id>` wired in by a typed [`Patch`] — sets those pots to
//! the first record's starts, and lists each record's start pots
//! ([`Carried::pot_file`] writes them as a pot file for `seda run --pots`).

use super::FitReport;
use crate::model::expr::Expr;
use crate::model::patch::{Edit, Patch, PatchError};
use crate::model::yaml::{PotFileEntry, WriteError, write_pot_file};
use crate::model::{Coef, Diagram, Kind, Pot, Value};
use serde::Serialize;

/// One record's start of one state, as a pot.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StartPot {
    /// The pot that holds the start.
    pub name: String,
    /// The integrator (block id) it starts.
    pub state: String,
    /// The start, in the integrator's unit.
    pub value: f64,
    /// Its nominal standard error, when fitted and determined.
    pub stderr: Option<f64>,
    /// Its robust standard error ([`super::robust`]), when fitted.
    pub robust_stderr: Option<f64>,
    /// Whether it was fitted (else read off the record's first samples).
    pub fitted: bool,
}

/// The start pots of one record.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RecordStarts {
    /// The record, by position in the records fitted (from 0).
    #[serde(serialize_with = "crate::json::record_index")]
    pub record: usize,
    /// Its start pots, in [`super::FitReport::initial`] order.
    pub pots: Vec<StartPot>,
}

/// A diagram whose start states are pots, and every record's values of them.
#[derive(Debug, Clone, PartialEq)]
pub struct Carried {
    /// The diagram: every start pot at the first record's value.
    pub diagram: Diagram,
    /// Each record's start pots, record by record.
    pub records: Vec<RecordStarts>,
}

impl Carried {
    /// The pot file of record `record`'s starts (loadable with `seda run
    /// --pots` on [`Carried::diagram`]); `header` lines as comments.
    /// `None` for a record the fit did not have.
    pub fn pot_file(
        &self,
        record: usize,
        header: &[String],
        source: &str,
    ) -> Option<Result<String, WriteError>> {
        let r = self.records.iter().find(|r| r.record == record)?;
        let pots: Vec<PotFileEntry> = r
            .pots
            .iter()
            .map(|p| {
                let how = match (p.fitted, p.stderr) {
                    (true, Some(e)) => format!(
                        "fitted start of `{}` ± {e:.3e}{}",
                        p.state,
                        p.robust_stderr
                            .map(|r| format!(" (robust ± {r:.3e})"))
                            .unwrap_or_default()
                    ),
                    (true, None) => format!(
                        "fitted start of `{}`, standard error {}",
                        p.state,
                        super::summary::UNDETERMINED
                    ),
                    (false, _) => format!("start of `{}` read off the record", p.state),
                };
                PotFileEntry::described(&p.name, p.value, how)
            })
            .collect();
        Some(write_pot_file(header, source, &pots, &[]))
    }
}

/// Every pot name any coefficient, initial condition or derived pot of `d`
/// refers to, with repeats (one entry per reference).
fn references(d: &Diagram) -> Vec<String> {
    let mut exprs: Vec<&str> = Vec::new();
    for p in &d.pots {
        if let Value::Expr(s) = &p.value {
            exprs.push(s);
        }
    }
    for b in &d.blocks {
        let c = match &b.kind {
            Kind::Integrator { initial, .. } => initial.as_ref(),
            Kind::Pot { coefficient, .. } => Some(coefficient),
            Kind::Constant { value } => Some(value),
            _ => None,
        };
        if let Some(Coef {
            value: Value::Expr(s),
            ..
        }) = c
        {
            exprs.push(s);
        }
    }
    exprs
        .iter()
        .filter_map(|s| Expr::parse(s).ok())
        .flat_map(|e| e.names().into_iter().map(String::from).collect::<Vec<_>>())
        .collect()
}

/// `file` (the diagram `report` was fitted with, or one with the same
/// integrators) with a pot for every start state of `report`, at the first
/// record's values; and every record's start pots. An integrator whose
/// `initial:` is a plain numeric pot that nothing else refers to keeps it
/// (its value is set); any other gets a new pot `ic_<id>` (`ic_<id>_2`, …
/// if taken). Fails only when the report names an integrator `file` does
/// not have.
pub fn carry(file: &Diagram, report: &FitReport) -> Result<Carried, PatchError> {
    let refs = references(file);
    let mut names: Vec<(String, String)> = Vec::new(); // (state, pot)
    let mut edits = Vec::new();
    let mut taken: Vec<String> = file.pots.iter().map(|p| p.name.clone()).collect();
    let first = report.initial.iter().map(|i| i.record).min().unwrap_or(0);
    for ic in &report.initial {
        if names.iter().any(|(s, _)| *s == ic.state) {
            continue;
        }
        let block = file
            .block(&ic.state)
            .ok_or_else(|| PatchError::NoBlock(ic.state.clone()))?;
        let Kind::Integrator { initial, .. } = &block.kind else {
            return Err(PatchError::NotAnIntegrator {
                block: ic.state.clone(),
                kind: block.kind.name(),
            });
        };
        let own = initial
            .as_ref()
            .and_then(|c| match &c.value {
                Value::Expr(s) => Expr::parse(s).ok(),
                Value::Number(_) => None,
            })
            .and_then(|e| e.as_name().map(String::from))
            .filter(|n| {
                file.pot(n)
                    .is_some_and(|p| matches!(p.value, Value::Number(_)))
                    && refs.iter().filter(|r| *r == n).count() == 1
            });
        let v1 = report
            .initial
            .iter()
            .find(|i| i.state == ic.state && i.record == first)
            .map(|i| i.value)
            .unwrap_or(ic.value);
        let pot = match own {
            Some(n) => {
                edits.push(Edit::SetPot {
                    name: n.clone(),
                    value: v1,
                });
                n
            }
            None => {
                let base = format!("ic_{}", ic.state);
                let mut n = base.clone();
                let mut k = 2;
                while taken.contains(&n) {
                    n = format!("{base}_{k}");
                    k += 1;
                }
                edits.push(Edit::AddPot(Pot::number(&n, v1).described(&format!(
                    "start of `{}` (seda: fitted per record)",
                    ic.state
                ))));
                edits.push(Edit::SetInitial {
                    block: ic.state.clone(),
                    initial: Coef::expr(&n),
                });
                n
            }
        };
        taken.push(pot.clone());
        names.push((ic.state.clone(), pot));
    }
    let mut diagram = file.clone();
    diagram.apply_patch(&Patch { edits })?;
    let mut records: Vec<RecordStarts> = Vec::new();
    for ic in &report.initial {
        let name = names
            .iter()
            .find(|(s, _)| *s == ic.state)
            .map(|(_, p)| p.clone())
            .unwrap_or_default();
        let p = StartPot {
            name,
            state: ic.state.clone(),
            value: ic.value,
            stderr: ic.stderr,
            robust_stderr: ic.robust_stderr,
            fitted: ic.fitted,
        };
        match records.iter_mut().find(|r| r.record == ic.record) {
            Some(r) => r.pots.push(p),
            None => records.push(RecordStarts {
                record: ic.record,
                pots: vec![p],
            }),
        }
    }
    Ok(Carried { diagram, records })
}

//! Missing physics: fit the diagram as given, locate where and how the
//! solution misses the record, try each candidate of the library as a patch
//! to the diagram, and accept only what the evidence demands.
//!
//! Entry point: [`diagnose`]. Evidence for a candidate with k new pots:
//! - ΔBIC of BIC = n ln(χ²/n) + k ln n, with χ² = Σ((model − record)/σ)²
//!   over all records and channels, σ the noise measured on each channel
//!   (≈ Δχ² + Δk ln n where the model fits to the noise): accepted only
//!   below −[`DiagnoseOptions::bic_threshold`] (10: "very strong" on the
//!   Kass–Raftery scale);
//! - validation: baseline and candidate are fitted again to the first half
//!   of every record and must predict the second halves: the candidate's
//!   χ² there must be lower;
//! - physics: a damping or friction term that ends on its dissipative
//!   bound (it wanted to feed energy in) is rejected.
//!
//! Greedy forward selection: each round tries every candidate on the
//! current model and accepts the best that passes; after each acceptance
//! the earlier findings are re-tested (dropped if the model without them
//! is not worse by the threshold). It stops when no candidate passes; on a
//! record that holds nothing beyond the diagram the report says that
//! nothing is missing.
//!
//! This module owns the search and its report ([`diagnose`],
//! [`DiagnoseOptions`], [`DiagnoseReport`], [`Finding`]); the candidates
//! are [`library`]'s, the residual signatures [`signature`]'s, the decay
//! curves [`curves`]', the printed account [`summary`]'s. Each fit is
//! [`crate::fit::fit`] (Levenberg–Marquardt, uncertainties from the
//! Jacobian scaled by χ²_red).

pub mod curves;
pub mod evidence;
pub mod library;
pub mod residual;
pub mod signature;
pub mod summary;
pub mod surface;

use crate::error::{Classify, ErrorKind};
use crate::fit::{FitError, FitOptions, FitReport, FittedPot, fit, solution_at_records};
use crate::model::Diagram;
use crate::record::Trimmed;
use library::{Candidate, Dof};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// How [`diagnose`] searches.
#[derive(Debug, Clone)]
pub struct DiagnoseOptions {
    /// Pots of the diagram as given that the fits tune.
    pub tune: Vec<String>,
    /// ΔBIC a candidate must beat (accepted when ΔBIC < −threshold);
    /// 10 is "very strong" evidence on the Kass–Raftery scale.
    pub bic_threshold: f64,
    /// Findings accepted at most (rounds of the greedy search).
    pub max_findings: usize,
    /// Worker threads for trying candidates.
    pub threads: usize,
    /// RK4 step of the fits (s); the diagram's by default.
    pub dt: Option<f64>,
    /// Which entries of the candidate library are tried.
    pub vocabulary: library::Vocabulary,
}

impl Default for DiagnoseOptions {
    fn default() -> Self {
        DiagnoseOptions {
            tune: Vec::new(),
            bic_threshold: 10.0,
            max_findings: 6,
            threads: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
                .min(4),
            dt: None,
            vocabulary: library::Vocabulary::Classic,
        }
    }
}

/// RMS of one channel of one record.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelRms {
    /// The record, by position in the records given (from 0).
    pub record: usize,
    /// The recorder channel.
    pub channel: String,
    /// RMS of model − record, in the channel's unit.
    pub rms: f64,
    /// Noise standard deviation estimated from the record (same unit).
    pub noise: f64,
}

/// The hold-out test of a candidate: baseline and candidate fitted to the
/// first half of every record predict the second halves.
#[derive(Debug, Clone, Serialize)]
pub struct Validation {
    /// χ² of the second halves predicted from fits to the first halves,
    /// without the candidate.
    pub chi2_without: f64,
    /// The same with the candidate.
    pub chi2_with: f64,
    /// Whether the candidate predicts better (`chi2_with < chi2_without`).
    pub passed: bool,
}

/// A candidate's new pots as fitted. Serialised as columns in the order of
/// the list: `values` (the fitted values) and `stderr` (their nominal
/// standard errors, `null` where undetermined), as `seda diagnose --json`
/// has always printed them, and `robust_stderr` (their robust, HAC
/// sandwich standard errors, [`crate::fit::robust`]; `null` where
/// undetermined).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FittedPots(pub Vec<FittedPot>);

impl std::ops::Deref for FittedPots {
    type Target = [FittedPot];
    fn deref(&self) -> &[FittedPot] {
        &self.0
    }
}

impl Serialize for FittedPots {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let values: Vec<f64> = self.0.iter().map(|p| p.value).collect();
        let stderr: Vec<Option<f64>> = self.0.iter().map(|p| p.stderr).collect();
        let robust: Vec<Option<f64>> = self.0.iter().map(|p| p.robust_stderr).collect();
        let mut m = s.serialize_map(Some(3))?;
        m.serialize_entry("values", &values)?;
        m.serialize_entry("stderr", &stderr)?;
        m.serialize_entry("robust_stderr", &robust)?;
        m.end()
    }
}

/// One candidate tried.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    /// The physics tried, one of [`library::NAMES`] (e.g. `coulomb_friction`).
    pub physics: String,
    /// The equation (degree of freedom) it enters, by channel name.
    pub equation: String,
    /// The pots the candidate adds, by name.
    pub pots: Vec<String>,
    /// Those pots as fitted, in `pots` order (empty when the candidate
    /// could not be fitted); in the JSON the columns `values` and `stderr`.
    #[serde(flatten)]
    pub fitted: FittedPots,
    /// RMS per channel of the model the candidate was tried on.
    pub rms_before: Vec<ChannelRms>,
    /// RMS per channel with the candidate, in `rms_before` order (empty
    /// when it could not be fitted).
    pub rms_after: Vec<ChannelRms>,
    /// BIC with the candidate minus BIC without (negative: better; NaN
    /// when it could not be fitted).
    pub delta_bic: f64,
    /// The hold-out test, when both halves could be fitted.
    pub validation: Option<Validation>,
    /// Whether the evidence demands it.
    pub accepted: bool,
    /// Why it was not accepted (empty when accepted).
    pub verdict: String,
    /// What the term stands for physically, in a sentence.
    pub explanation: String,
    /// The round it was tried in (1 = against the diagram as given).
    pub round: usize,
}

/// One model (the diagram as given, or patched) fitted to the records.
#[derive(Debug, Clone, Serialize)]
pub struct ModelFit {
    /// RMS per record channel.
    pub rms: Vec<ChannelRms>,
    /// χ² = Σ((model − record)/σ)² over all records and channels.
    pub chi2: f64,
    /// BIC = n ln(χ²/n) + k ln n.
    pub bic: f64,
    /// k: tuned pots and fitted initial conditions.
    pub parameters: usize,
}

/// Everything a diagnosis found.
#[derive(Debug, Clone, Serialize)]
pub struct DiagnoseReport {
    /// The noise of every record channel (its `rms` is the noise too).
    pub noise: Vec<ChannelRms>,
    /// The diagram as given, fitted.
    pub baseline: ModelFit,
    /// Where and how the baseline misses the records, in words.
    pub signatures: Vec<String>,
    /// Accepted findings first (in the order accepted), then the rest.
    pub findings: Vec<Finding>,
    /// The final model (baseline with the accepted findings), fitted.
    #[serde(rename = "final")]
    pub final_fit: ModelFit,
    /// True only when no candidate was accepted *and* the final model's
    /// residual is at the noise and unstructured ([`Self::unexplained`]).
    pub nothing_missing: bool,
    /// What the final model leaves unexplained: its residual tested for
    /// size, whiteness, trends, spectral lines and correlation with the
    /// states ([`residual::unexplained`]); `None` when the final model could
    /// not be run on the records.
    pub unexplained: Option<residual::Unexplained>,
    /// The restoring-force surface of the final model's missing force, per
    /// record and recorded degree of freedom (Masri & Caughey; per unit
    /// inertia; see [`surface`]); for pictures, not in the JSON.
    #[serde(skip)]
    pub surfaces: Vec<residual::NamedSurface>,
    /// n: samples over all records and channels.
    pub samples: usize,
    /// Fits made (each candidate is fitted twice: whole and halves).
    pub fits: usize,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// The diagram with the accepted findings and the fitted pot values.
    #[serde(skip)]
    pub patched: Diagram,
    /// Notes for the patched diagram's new blocks (id, comment).
    #[serde(skip)]
    pub notes: Vec<(String, String)>,
    /// The final model's tuned pots: name, fitted value, start, nominal
    /// and robust standard errors (same unit as the pot).
    pub final_pots: Vec<FittedPot>,
    /// The final model's fitted initial conditions, record by record, each
    /// with the pot of [`Self::patched`] that holds it (set it per record
    /// with a pot file to reproduce that record with `seda run`).
    pub final_initial: Vec<crate::fit::initial::RecordStarts>,
    /// The tuned pots of the final model and the initial conditions; its
    /// `pot_values` are by pot index of the compiled [`Self::patched`].
    #[serde(skip)]
    pub final_report: Option<FitReport>,
    /// The fit of the diagram as given.
    #[serde(skip)]
    pub baseline_report: Option<FitReport>,
}

/// Samples per channel below which diagnosis is not attempted: the
/// signatures need a moving window of at least 5 samples over a period.
pub const MIN_SAMPLES: usize = 16;

/// Why a diagnosis could not be made.
#[derive(Debug, thiserror::Error)]
pub enum DiagnoseError {
    /// The diagram as given could not be compiled or fitted.
    #[error("the diagram as given cannot be fitted: {0}")]
    Baseline(#[source] ModelError),
    #[error(
        "no recorded channel of the diagram is a position integrator fed by a velocity integrator; seda cannot tell which equation to patch"
    )]
    /// No degree of freedom the library can patch.
    NoDof,
    /// A record without channels.
    #[error("{record}: the record has no channel the diagram records")]
    EmptyRecord {
        /// The record file.
        record: String,
    },
    /// A record too short to diagnose.
    #[error(
        "{record}: {samples} samples; diagnosis needs at least {min} per channel (trim less, or record longer)"
    )]
    TooFewSamples {
        /// The record file.
        record: String,
        /// Samples in the record.
        samples: usize,
        /// [`MIN_SAMPLES`].
        min: usize,
    },
    /// The RK4 step is not a finite number > 0.
    #[error("the time step dt = {0} s must be a finite number > 0")]
    BadStep(f64),
}

/// Why one model (the diagram as given, or a candidate) could not be fitted.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The (patched) diagram does not compile.
    #[error("{0}")]
    Compile(crate::source::Diagnostics),
    /// The fit failed or its input is wrong.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// The fitted model cannot be run on the records.
    #[error("{0}")]
    Engine(#[from] crate::engine::EngineError),
    /// A record channel that the fitted program does not record.
    #[error("channel `{0}` of the records is not one of the diagram's")]
    UnknownChannel(String),
    /// The worker thread fitting a candidate panicked.
    #[error("the worker fitting the candidate failed")]
    WorkerFailed,
}

impl Classify for ModelError {
    fn kind(&self) -> ErrorKind {
        match self {
            ModelError::Compile(_) | ModelError::UnknownChannel(_) => ErrorKind::Input,
            ModelError::Fit(e) => e.kind(),
            ModelError::Engine(e) => e.kind(),
            ModelError::WorkerFailed => ErrorKind::Failed,
        }
    }
}

impl Classify for DiagnoseError {
    fn kind(&self) -> ErrorKind {
        match self {
            DiagnoseError::Baseline(e) => e.kind(),
            _ => ErrorKind::Input,
        }
    }
}

/// A model: the diagram with some patches, fitted.
struct Fitted {
    report: FitReport,
    chi2: f64,
    rms: Vec<ChannelRms>,
    params: usize,
    program: crate::engine::Program,
}

fn fit_model(
    file: &Diagram,
    tune: &[String],
    records: &[Trimmed],
    dt: Option<f64>,
    stages: Vec<f64>,
) -> Result<Fitted, ModelError> {
    let c = crate::diagram::compile_parsed(Path::new("<patched diagram>"), "", file)
        .map_err(ModelError::Compile)?;
    let program = c.program;
    let options = FitOptions {
        tune: tune.to_vec(),
        tune_initial: true,
        dt,
        stages,
        max_iterations: 60,
        ..FitOptions::default()
    };
    let start = program.pot_values(&[]);
    let report = fit(&program, start, records, &options, &mut |_, _| {})?;
    let (chi2, rms) = chi2_of(&program, &report, records, dt, 0.0)?;
    let params = report.pots.len() + report.initial.len();
    Ok(Fitted {
        report,
        chi2,
        rms,
        params,
        program,
    })
}

/// χ² (and RMS per channel) of a fitted model on `full` records, counting
/// only samples at t ≥ `from_fraction` of each record's duration (the
/// report's initial conditions are those of the same records' starts).
fn chi2_of(
    program: &crate::engine::Program,
    report: &FitReport,
    full: &[Trimmed],
    dt: Option<f64>,
    from_fraction: f64,
) -> Result<(f64, Vec<ChannelRms>), ModelError> {
    let dt = dt.unwrap_or(program.run.dt);
    let sol = solution_at_records(program, report, full, dt)?;
    let mut chi2 = 0.0;
    let mut rms = Vec::new();
    for (r, rec) in full.iter().enumerate() {
        for ch in &rec.channels {
            let tc = program
                .channels
                .iter()
                .position(|c| c.name == ch.name)
                .ok_or_else(|| ModelError::UnknownChannel(ch.name.clone()))?;
            let t_end = ch.t.last().copied().unwrap_or(0.0);
            let sigma = ch.noise.max(1e-300);
            let mut ss = 0.0;
            let mut n = 0;
            for (i, (&t, &d)) in ch.t.iter().zip(&ch.v).enumerate() {
                if t >= from_fraction * t_end {
                    let Some(&s) = sol.get(r).and_then(|x| x.get(tc)).and_then(|x| x.get(i)) else {
                        continue;
                    };
                    let e = s - d;
                    chi2 += (e / sigma).powi(2);
                    ss += e * e;
                    n += 1;
                }
            }
            rms.push(ChannelRms {
                record: r,
                channel: ch.name.clone(),
                rms: (ss / n.max(1) as f64).sqrt(),
                noise: ch.noise,
            });
        }
    }
    Ok((chi2, rms))
}

fn first_half(records: &[Trimmed]) -> Vec<Trimmed> {
    records
        .iter()
        .map(|r| {
            let mut h = r.clone();
            for ch in &mut h.channels {
                let n = ch.t.len() / 2;
                ch.t.truncate(n.max(8));
                ch.v.truncate(n.max(8));
            }
            h
        })
        .collect()
}

/// Validation: fit to the first halves, χ² on the second halves.
fn validate(
    file: &Diagram,
    tune: &[String],
    records: &[Trimmed],
    dt: Option<f64>,
) -> Result<f64, ModelError> {
    let half = first_half(records);
    let f = fit_model(file, tune, &half, dt, vec![1.0])?;
    // The report's initial conditions are those of the halves: same starts.
    let (chi2, _) = chi2_of(&f.program, &f.report, records, dt, 0.5)?;
    Ok(chi2)
}

/// BIC with the measured noise: n ln(χ²/n) + k ln n. Where the model fits
/// to the noise (χ²/n ≈ 1) a change is Δχ² + Δk ln n, the textbook form
/// with known σ; where it misses by far more than the noise, the log form
/// judges a term by the share of the misfit it explains, not by a χ² that
/// any extra parameter lowers by thousands.
fn bic(chi2: f64, params: usize, n: usize) -> f64 {
    let n = n as f64;
    n * (chi2 / n).ln() + params as f64 * n.ln()
}

/// Diagnose `file` (parsed, `extends` resolved) against `records`.
pub fn diagnose(
    file: &Diagram,
    records: &[Trimmed],
    options: &DiagnoseOptions,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<DiagnoseReport, DiagnoseError> {
    let clock = Instant::now();
    let base = crate::diagram::compile_parsed(Path::new("<diagram>"), "", file)
        .map_err(|d| DiagnoseError::Baseline(ModelError::Compile(d)))?
        .program;
    let base_values = base.pot_values(&[]);
    let value_of = |n: &str| base.pot_index(n).map(|i| base_values[i]);
    let dofs: Vec<Dof> = library::dofs(file, &value_of)
        .into_iter()
        .filter(|d| {
            records
                .iter()
                .any(|r| r.channels.iter().any(|c| c.name == d.channel))
        })
        .collect();
    if dofs.is_empty() {
        return Err(DiagnoseError::NoDof);
    }
    let tune: Vec<String> = if options.tune.is_empty() {
        default_tunables(&base)
    } else {
        options.tune.clone()
    };
    if let Some(dt) = options.dt
        && !(dt.is_finite() && dt > 0.0)
    {
        return Err(DiagnoseError::BadStep(dt));
    }
    for r in records {
        let record = || r.path.display().to_string();
        let Some(first) = r.channels.first() else {
            return Err(DiagnoseError::EmptyRecord { record: record() });
        };
        let samples = r.channels.iter().map(|c| c.t.len().min(c.v.len())).min();
        let samples = samples.unwrap_or(first.t.len());
        if samples < MIN_SAMPLES {
            return Err(DiagnoseError::TooFewSamples {
                record: record(),
                samples,
                min: MIN_SAMPLES,
            });
        }
    }
    let n: usize = records
        .iter()
        .map(|r| r.channels.len() * r.channels[0].t.len())
        .sum();
    progress("fitting the diagram as given");
    let mut fits = 0;
    let baseline = fit_model(file, &tune, records, options.dt, vec![0.3, 0.6, 1.0])
        .map_err(DiagnoseError::Baseline)?;
    fits += 1;
    let baseline_fit = ModelFit {
        rms: baseline.rms.clone(),
        chi2: baseline.chi2,
        bic: bic(baseline.chi2, baseline.params, n),
        parameters: baseline.params,
    };
    let signatures = signature::signatures(
        &baseline.program,
        &baseline.report,
        records,
        &dofs,
        options.dt,
    );
    let mut all = library::candidates(file, &dofs);
    all.retain(|c| options.vocabulary.includes(c.physics));
    let mut accepted: Vec<usize> = Vec::new();
    let mut findings: Vec<Finding> = Vec::new();
    let mut current = baseline;
    let mut current_tune = tune.clone();
    let mut current_val: Option<f64> = None;
    let mut round = 0;
    loop {
        round += 1;
        if accepted.len() >= options.max_findings {
            break;
        }
        let patched_now: Vec<&crate::model::Patch> =
            accepted.iter().map(|&i| &all[i].patch).collect();
        let fitted_values = fitted_lookup(&current);
        let current_file = library::apply(file, &patched_now, &fitted_values);
        if current_val.is_none() {
            current_val = validate(&current_file, &current_tune, records, options.dt).ok();
            fits += 1;
        }
        let tried: Vec<usize> = (0..all.len()).filter(|i| !accepted.contains(i)).collect();
        progress(&format!("round {round}: trying {} candidates", tried.len()));
        let results = try_all(&all, &tried, &current_file, &current_tune, records, options);
        fits += 2 * tried.len();
        let mut best: Option<(usize, f64, Fitted, Finding)> = None;
        for (ci, res) in tried.iter().zip(results) {
            let cand = &all[*ci];
            let mut f = Finding {
                physics: cand.physics.to_string(),
                equation: cand.equation.clone(),
                pots: cand.pots(),
                fitted: FittedPots::default(),
                rms_before: current.rms.clone(),
                rms_after: vec![],
                delta_bic: f64::NAN,
                validation: None,
                accepted: false,
                verdict: String::new(),
                explanation: cand.explanation.clone(),
                round,
            };
            match res {
                Err(e) => {
                    f.verdict = format!("could not be fitted: {e}");
                }
                Ok((fitted, val)) => {
                    f.fitted = FittedPots(
                        f.pots
                            .iter()
                            .filter_map(|p| fitted.report.pot(p).cloned())
                            .collect(),
                    );
                    f.rms_after = fitted.rms.clone();
                    f.delta_bic =
                        bic(fitted.chi2, fitted.params, n) - bic(current.chi2, current.params, n);
                    let on_bound = cand
                        .dissipative
                        .iter()
                        .any(|p| fitted.report.pot(p).is_some_and(|p| p.value == 0.0));
                    f.validation = match (current_val, val) {
                        (Some(w), Some(v)) => Some(Validation {
                            chi2_without: w,
                            chi2_with: v,
                            passed: v < w,
                        }),
                        _ => None,
                    };
                    let val_ok = f.validation.as_ref().is_some_and(|v| v.passed);
                    f.verdict = if on_bound {
                        "rejected: the fit wants it to feed energy in (it ends on its dissipative bound)".into()
                    } else if f.delta_bic > -options.bic_threshold {
                        format!(
                            "not needed: ΔBIC = {:+.1} (accepting needs < −{})",
                            f.delta_bic, options.bic_threshold
                        )
                    } else if !val_ok {
                        "rejected: it does not predict the second halves of the records better"
                            .into()
                    } else {
                        String::new()
                    };
                    if f.verdict.is_empty() && best.as_ref().is_none_or(|b| f.delta_bic < b.1) {
                        let d = f.delta_bic;
                        if let Some((_, _, _, mut prev)) = best.take() {
                            prev.verdict = format!(
                                "passed (ΔBIC {:+.1}) but another candidate explained more",
                                prev.delta_bic
                            );
                            findings.push(prev);
                        }
                        best = Some((*ci, d, fitted, f));
                        continue;
                    } else if f.verdict.is_empty() {
                        f.verdict = format!(
                            "passed (ΔBIC {:+.1}) but another candidate explained more",
                            f.delta_bic
                        );
                    }
                }
            }
            findings.push(f);
        }
        let Some((ci, _, fitted, mut f)) = best else {
            break;
        };
        f.accepted = true;
        progress(&format!(
            "accepted {} in the {} equation",
            f.physics, f.equation
        ));
        accepted.push(ci);
        current_tune.extend(all[ci].pots());
        current_val = f.validation.as_ref().map(|v| v.chi2_with);
        current = fitted;
        findings.push(f);
        // Re-test the earlier choices: drop one if the model is as good without it.
        if accepted.len() > 1 {
            for k in 0..accepted.len() - 1 {
                let without: Vec<usize> = accepted
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != k)
                    .map(|(_, &i)| i)
                    .collect();
                let patches: Vec<&crate::model::Patch> =
                    without.iter().map(|&i| &all[i].patch).collect();
                let fv = fitted_lookup(&current);
                // the candidate's own pots go back to the diagram's values
                let gone = all[accepted[k]].pots();
                let fv_without = |n: &str| {
                    if gone.iter().any(|g| g == n) {
                        None
                    } else {
                        fv(n)
                    }
                };
                let f_without = library::apply(file, &patches, &fv_without);
                let tune_without: Vec<String> = current_tune
                    .iter()
                    .filter(|p| !all[accepted[k]].pots().contains(p))
                    .cloned()
                    .collect();
                fits += 1;
                if let Ok(m) = fit_model(&f_without, &tune_without, records, options.dt, vec![1.0])
                    && bic(m.chi2, m.params, n)
                        < bic(current.chi2, current.params, n) + options.bic_threshold
                {
                    let dropped = accepted.remove(k);
                    if let Some(f) = findings.iter_mut().find(|f| {
                        f.accepted
                            && f.physics == all[dropped].physics
                            && f.equation == all[dropped].equation
                    }) {
                        f.accepted = false;
                        f.verdict =
                            "withdrawn: after later findings the model is as good without it"
                                .into();
                    }
                    current_tune = tune_without;
                    current = m;
                    current_val = None;
                    break;
                }
            }
        }
    }
    // Accepted first, in the order accepted; then the rest by ΔBIC.
    let mut acc: Vec<Finding> = Vec::new();
    for &i in &accepted {
        if let Some(pos) = findings.iter().position(|f| {
            f.accepted && f.physics == all[i].physics && f.equation == all[i].equation
        }) {
            acc.push(findings.remove(pos));
        }
    }
    // a total order (a candidate whose fit failed has ΔBIC NaN: it sorts last)
    let key = |f: &Finding| {
        if f.delta_bic.is_nan() {
            f64::INFINITY
        } else {
            f.delta_bic
        }
    };
    findings.sort_by(|a, b| key(a).total_cmp(&key(b)));
    acc.extend(findings);
    let patches: Vec<&crate::model::Patch> = accepted.iter().map(|&i| &all[i].patch).collect();
    let fv = fitted_lookup(&current);
    let (patched, final_initial, patched_values) = reproducible(
        library::apply(file, &patches, &fv),
        &current.report,
        records,
        options.dt,
    );
    let mut notes = Vec::new();
    for &i in &accepted {
        let c = &all[i];
        for b in c.patch.new_blocks() {
            notes.push((
                b.id.clone(),
                format!(
                    "seda diagnose: {} in the {} equation — {}",
                    c.physics, c.equation, c.explanation
                ),
            ));
        }
        for p in c.pots() {
            notes.push((
                p,
                format!(
                    "seda diagnose: {} in the {} equation",
                    c.physics, c.equation
                ),
            ));
        }
    }
    let final_fit = ModelFit {
        rms: current.rms.clone(),
        chi2: current.chi2,
        bic: bic(current.chi2, current.params, n),
        parameters: current.params,
    };
    let noise = baseline_fit
        .rms
        .iter()
        .map(|r| ChannelRms {
            record: r.record,
            channel: r.channel.clone(),
            rms: r.noise,
            noise: r.noise,
        })
        .collect();
    let baseline_report = fit_model(file, &tune, records, options.dt, vec![1.0])
        .ok()
        .map(|f| f.report);
    // The final residual, analysed (issue 11 item 1): modal frequencies
    // and damping estimated from the model's own traces.
    let dt = options.dt.unwrap_or(current.program.run.dt);
    let analysis = solution_at_records(&current.program, &current.report, records, dt)
        .ok()
        .map(|sol| {
            let ch: Vec<(&str, &str)> = current
                .program
                .channels
                .iter()
                .map(|c| (c.name.as_str(), c.unit.as_str()))
                .collect();
            let dof_ch: Vec<&str> = dofs.iter().map(|d| d.channel.as_str()).collect();
            residual::from_traces_with_surfaces(records, &ch, &sol, &dof_ch, &[])
        });
    let (unexplained, surfaces) = match analysis {
        Some((u, s)) => (Some(u), s),
        None => (None, Vec::new()),
    };
    let remains = unexplained.as_ref().is_some_and(|u| u.present);
    Ok(DiagnoseReport {
        noise,
        baseline: baseline_fit,
        signatures,
        nothing_missing: accepted.is_empty() && !remains,
        unexplained,
        surfaces,
        findings: acc,
        final_fit,
        samples: n,
        fits,
        wall_time_s: clock.elapsed().as_secs_f64(),
        patched,
        notes,
        final_pots: current.report.pots.clone(),
        final_initial,
        final_report: Some(FitReport {
            pot_values: patched_values.unwrap_or(current.report.pot_values.clone()),
            ..current.report
        }),
        baseline_report,
    })
}

/// The patched diagram made reproducible (issue 11 item 7): every fitted
/// start state held by a pot at record 1's value ([`crate::fit::initial`]),
/// the RK4 step of the fits (`dt`, when given), an end time that covers
/// the longest record and the records' sample interval (when they share
/// one that is whole RK4 steps); each record's start pots; and every pot's value by
/// pot index of the compiled patched diagram (for [`DiagnoseReport::final_report`],
/// whose pot values must index the patched diagram's pots). A diagram the
/// starts cannot be carried into is returned as it is, with no start pots.
fn reproducible(
    patched: Diagram,
    report: &FitReport,
    records: &[Trimmed],
    dt: Option<f64>,
) -> (
    Diagram,
    Vec<crate::fit::initial::RecordStarts>,
    Option<Vec<f64>>,
) {
    let Ok(c) = crate::fit::initial::carry(&patched, report) else {
        return (patched, Vec::new(), None);
    };
    let Ok(compiled) = crate::diagram::compile_parsed(Path::new("<patched>"), "", &c.diagram)
    else {
        return (patched, Vec::new(), None);
    };
    let mut d = c.diagram;
    let longest = records
        .iter()
        .filter_map(|r| r.channels.first().and_then(|c| c.t.last()))
        .fold(0.0f64, |a, &b| a.max(b));
    if let Some(run) = d.run.as_mut() {
        if let Some(dt) = dt {
            run.dt = dt;
            if run.sample.is_some_and(|s| s < dt) {
                run.sample = Some(dt);
            }
        }
        if run.t_end < longest {
            run.t_end = longest;
        }
        if let Some(h) = common_interval(records, run.dt) {
            run.sample = Some(h);
        }
    }
    (d, c.records, Some(compiled.program.pot_values(&[])))
}

/// The sample interval every record shares, when each is sampled
/// uniformly (to 1e-6 of the interval) and it is a whole number of RK4
/// steps `dt`: then `seda run` records at the records' own times.
fn common_interval(records: &[Trimmed], dt: f64) -> Option<f64> {
    let mut h: Option<f64> = None;
    for r in records {
        let t = &r.channels.first()?.t;
        let step = (t.last()? - t.first()?) / (t.len().checked_sub(1)?.max(1)) as f64;
        let uniform = t
            .windows(2)
            .all(|w| ((w[1] - w[0]) - step).abs() < 1e-6 * step);
        if !uniform || h.is_some_and(|h| (h - step).abs() > 1e-6 * step) {
            return None;
        }
        h = Some(step);
    }
    let k = (h? / dt).round();
    (k >= 1.0 && (h? / dt - k).abs() < 1e-6).then_some(k * dt)
}

/// The fitted pot values of a model, for writing them into a diagram.
fn fitted_lookup(f: &Fitted) -> impl Fn(&str) -> Option<f64> + use<> {
    let vals: Vec<(String, f64)> = f
        .report
        .pots
        .iter()
        .map(|p| (p.name.clone(), p.value))
        .collect();
    move |n: &str| vals.iter().find(|(k, _)| k == n).map(|(_, v)| *v)
}

type Tried = Result<(Fitted, Option<f64>), ModelError>;

/// Fit every candidate (and its half-record validation), on several threads.
fn try_all(
    all: &[Candidate],
    tried: &[usize],
    current: &Diagram,
    tune: &[String],
    records: &[Trimmed],
    options: &DiagnoseOptions,
) -> Vec<Tried> {
    let one = |ci: usize| -> Tried {
        let cand = &all[ci];
        let file = library::apply(current, &[&cand.patch], &|_| None);
        let mut t = tune.to_vec();
        t.extend(cand.pots());
        let f = fit_model(&file, &t, records, options.dt, vec![1.0])?;
        let val = validate(&file, &t, records, options.dt).ok();
        Ok((f, val))
    };
    let threads = options.threads.max(1);
    let mut out: Vec<Option<Tried>> = (0..tried.len()).map(|_| None).collect();
    std::thread::scope(|s| {
        let chunks: Vec<Vec<(usize, usize)>> = (0..threads)
            .map(|k| {
                tried
                    .iter()
                    .copied()
                    .enumerate()
                    .filter(|(i, _)| i % threads == k)
                    .collect()
            })
            .collect();
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|chunk| {
                let one = &one;
                s.spawn(move || {
                    chunk
                        .into_iter()
                        .map(|(i, ci)| (i, one(ci)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for h in handles {
            for (i, r) in h.join().unwrap_or_default() {
                out[i] = Some(r);
            }
        }
    });
    out.into_iter()
        .map(|r| r.unwrap_or(Err(ModelError::WorkerFailed)))
        .collect()
}

/// Default tunables: Hallberg's inertia, damping and coupling pots if the
/// diagram has them; else every plain pot with a declared bound (the
/// diagrams bound their inertia and damping pots) and a non-zero value.
pub fn default_tunables(p: &crate::engine::Program) -> Vec<String> {
    let h = crate::fit::default_tune(p);
    if !h.is_empty() {
        return h;
    }
    let values = p.pot_values(&[]);
    p.pots
        .iter()
        .enumerate()
        .filter(|(i, d)| !d.derived && (d.min.is_some() || d.max.is_some()) && values[*i] != 0.0)
        .map(|(_, d)| d.name.clone())
        .collect()
}

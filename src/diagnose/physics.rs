//! Physics or stand-in: the tests a candidate term must pass before
//! `seda diagnose` calls it physics (issue 11 item 2).
//!
//! A physical term has **one value for all records**. A stand-in — a
//! library term fitting a mismatch it does not explain (a pair of velocity
//! couplings standing in for a time shift between channels; acceleration
//! couplings for a transducer gain error) — takes whatever value makes each
//! record fit, and helps only the records it was fitted on. Two tests:
//!
//! - **Consistency.** The candidate's pots are fitted to each *unit* alone
//!   — each record, or for a single record its blocks of whole cycles —
//!   with the initial conditions free and the diagram's pots held at the
//!   values all units share (the question is whether, with one hull, every
//!   record wants the same term; freeing the diagram's pots too lets a
//!   record that does not excite a mode drag the term along its poorly
//!   determined pots). For each new
//!   pot, Q = Σ_u (v_u − v̄)²/e_u² about the inverse-variance weighted mean
//!   v̄ is χ² with U − 1 degrees of freedom where the term is physical;
//!   the values differ beyond their uncertainty when Q exceeds the
//!   χ²_{U−1} quantile at 1 − [`CONSISTENCY_ALPHA`] (Wilson–Hilferty).
//!   e_u is the pot's standard error from the unit's fit
//!   ([`crate::fit::FittedPot::uncertainty`]: the larger of the nominal
//!   and the robust error where the residual is not white), floored at its error from all
//!   units together: information adds over units, so no unit alone knows
//!   a pot better than all of them (and a unit's error conditional on the
//!   shared pots would otherwise ignore their uncertainty).
//! - **Transfer (leave one unit out).** The value fitted on the other units
//!   (their inverse-variance weighted mean; exact for two units) is fixed,
//!   the diagram's pots and initial conditions are fitted to the held-out
//!   unit, and the χ² there is compared with the same fit without the
//!   term: d_out = n_eff ln(χ²_transfer/χ²_without) (the evidence measure
//!   of [`super::evidence`]). Only *informative* units count: those where
//!   the term matters on the unit fitted alone (ΔBIC below −threshold with
//!   the diagram's pots free on the unit too — a term that only reconciles
//!   the pots the records share tells nothing by transfer) and that the
//!   other units determine (every pot's error from them at most
//!   [`DETERMINED_RATIO`] × its error from all units: a pair of pots one
//!   record pins down and the other does not transfers as noise). The term generalises when
//!   Σ d_out < 0; it "only helps in-sample" otherwise.
//!
//! (A term that improves no record fitted alone, but reconciles the pots
//! the records share, is *not* called a stand-in: that is how an
//! amplitude-dependent term shows between records of different amplitude —
//! Hallberg's heave damping does exactly that.)
//!
//! Where no unit is informative (a term that only one record excites), the
//! records' second halves are predicted from fits to their first halves —
//! but only where every second half still moves (its RMS above
//! [`MOVING`] × the noise): a stopped record cannot confirm a friction
//! that stopped it. Where neither test can be made the term is physical by
//! default and its `kind_reason` says it was not tested.
//!
//! Entry points: [`units`] (how the records are split), [`Consistency`],
//! [`Transfer`].

use crate::record::Trimmed;
use serde::Serialize;

/// Significance of the consistency test: values differ beyond their
/// uncertainty when Q exceeds the χ² quantile at 1 − α (0.001: Q > 10.8
/// for two units, a 3.3-σ difference, with errors that are robust where
/// the residual is not white; at 0.01 a true sensor offset of Hallberg's
/// two records already fails one seed in four).
pub const CONSISTENCY_ALPHA: f64 = 0.001;

/// A pot the other units "determine" when its error from them is at most
/// this many times its error from all units together.
pub const DETERMINED_RATIO: f64 = 3.0;

/// Without a joint error, a pot the other units determine: |value| at
/// least this many standard errors.
pub const DETERMINED: f64 = 2.0;

/// A second half that still moves: RMS of the record about its final mean
/// above this many times the noise.
pub const MOVING: f64 = 3.0;

/// Whole cycles a block of a single record must hold at least.
pub const BLOCK_CYCLES: usize = 3;

/// One unit of the consistency and transfer tests: a record, or a block of
/// whole cycles of a single record.
#[derive(Debug, Clone)]
pub struct Unit {
    /// Position of the record in the records given.
    pub record: usize,
    /// Sample range of the record (indices into each channel).
    pub range: std::ops::Range<usize>,
    /// The unit as a record of its own (times from its start).
    pub data: Trimmed,
    /// Name for the report (`test1.csv`, `test1.csv 12.0–24.5 s`).
    pub label: String,
}

/// How the records were split into units.
#[derive(Debug, Clone, Serialize)]
pub struct Split {
    /// `records` (two or more records) or `blocks` (one record split into
    /// blocks of whole cycles) or `none`.
    pub by: String,
    /// The units' labels.
    pub units: Vec<String>,
    /// Why the records could not be split, when `by` is `none`.
    pub why_not: String,
}

/// Split the records into units: the records themselves when there are
/// two or more; a single record into 2 or 3 blocks of at least
/// [`BLOCK_CYCLES`] whole cycles (zero crossings about its final mean, of
/// its liveliest channel) when the diagram has no time-dependent forcing
/// (`time_dependent`: a block starts its own clock at 0).
pub fn units(records: &[Trimmed], time_dependent: bool) -> (Vec<Unit>, Split) {
    let name = |r: &Trimmed| {
        r.path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| r.path.display().to_string())
    };
    if records.len() >= 2 {
        let units: Vec<Unit> = records
            .iter()
            .enumerate()
            .map(|(i, r)| Unit {
                record: i,
                range: 0..r.channels.first().map_or(0, |c| c.t.len()),
                data: r.clone(),
                label: name(r),
            })
            .collect();
        let labels = units.iter().map(|u| u.label.clone()).collect();
        return (
            units,
            Split {
                by: "records".into(),
                units: labels,
                why_not: String::new(),
            },
        );
    }
    let none = |why: String| {
        (
            Vec::new(),
            Split {
                by: "none".into(),
                units: Vec::new(),
                why_not: why,
            },
        )
    };
    let Some(rec) = records.first() else {
        return none("no record".into());
    };
    if time_dependent {
        return none(
            "one record, and the diagram is forced in time: blocks of it cannot start their own clocks"
                .into(),
        );
    }
    // the liveliest channel: largest RMS about its final mean, per noise
    let live = rec
        .channels
        .iter()
        .max_by(|a, b| liveliness(&a.v, a.noise).total_cmp(&liveliness(&b.v, b.noise)));
    let Some(ch) = live else {
        return none("the record has no channel".into());
    };
    let crossings = zero_crossings(&ch.v);
    let cycles = crossings.len().saturating_sub(1) / 2;
    let blocks = if cycles >= 3 * BLOCK_CYCLES {
        3
    } else if cycles >= 2 * BLOCK_CYCLES {
        2
    } else {
        return none(format!(
            "one record of {cycles} whole cycle(s) in `{}`: too short to split into blocks of {BLOCK_CYCLES} cycles",
            ch.name
        ));
    };
    // boundaries at every (2·cycles/blocks)-th crossing, so each block
    // holds whole cycles
    let per = 2 * (cycles / blocks);
    let n = ch.t.len();
    let mut bounds = vec![0];
    for b in 1..blocks {
        bounds.push(crossings[b * per]);
    }
    bounds.push(n);
    let mut units = Vec::new();
    for w in bounds.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a + 1 {
            continue;
        }
        let mut data = rec.clone();
        let t_a = ch.t[a];
        data.t0 += t_a;
        for c in &mut data.channels {
            let hi = b.min(c.t.len()).min(c.v.len());
            let lo = a.min(hi);
            c.t = c.t[lo..hi].iter().map(|t| t - t_a).collect();
            c.v = c.v[lo..hi].to_vec();
        }
        let t_b = ch.t[b - 1];
        units.push(Unit {
            record: 0,
            range: a..b,
            data,
            label: format!("{} {:.1}–{:.1} s", name(rec), t_a, t_b),
        });
    }
    let labels = units.iter().map(|u| u.label.clone()).collect();
    (
        units,
        Split {
            by: "blocks".into(),
            units: labels,
            why_not: String::new(),
        },
    )
}

/// RMS about the final mean (the last tenth), per noise.
fn liveliness(v: &[f64], noise: f64) -> f64 {
    let m = final_mean(v);
    let n = v.len().max(1) as f64;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt() / noise.max(1e-300)
}

/// Mean of the last tenth of `v` (the equilibrium of a decay).
pub fn final_mean(v: &[f64]) -> f64 {
    let k = (v.len() / 10).max(1).min(v.len());
    if k == 0 {
        return 0.0;
    }
    v[v.len() - k..].iter().sum::<f64>() / k as f64
}

/// Indices where `v` crosses its final mean (the sample after the sign
/// change), ignoring crossings within a hysteresis of a tenth of the
/// record's peak excursion (noise about the equilibrium).
fn zero_crossings(v: &[f64]) -> Vec<usize> {
    let m = final_mean(v);
    let peak = v.iter().map(|x| (x - m).abs()).fold(0.0, f64::max);
    let band = 0.1 * peak;
    let mut out = Vec::new();
    let mut side = 0i8;
    for (i, x) in v.iter().enumerate() {
        let d = x - m;
        let s = if d > band {
            1
        } else if d < -band {
            -1
        } else {
            0
        };
        if s != 0 {
            if side != 0 && s != side {
                out.push(i);
            }
            side = s;
        }
    }
    out
}

/// The quantile of χ² with `dof` degrees of freedom at 1 − `alpha`
/// (Wilson–Hilferty: accurate to a few per cent at these tails).
pub fn chi2_quantile(dof: usize, alpha: f64) -> f64 {
    let k = dof.max(1) as f64;
    let z = normal_quantile(1.0 - alpha);
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// The standard normal quantile (Acklam's rational approximation, relative
/// error below 1.2e-9).
pub fn normal_quantile(p: f64) -> f64 {
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let lo = 0.02425;
    if p < lo {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - lo {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -normal_quantile(1.0 - p)
    }
}

/// One pot of a candidate fitted to each unit alone.
#[derive(Debug, Clone, Serialize)]
pub struct PotConsistency {
    /// The pot.
    pub pot: String,
    /// Its value fitted to each unit (in the units' order; `null` where
    /// the unit's fit failed).
    pub values: Vec<Option<f64>>,
    /// Their standard errors (`null` where undetermined).
    pub stderr: Vec<Option<f64>>,
    /// Q = Σ (v − v̄)²/e² over the units with a determined error.
    pub q: f64,
    /// Degrees of freedom of Q (units counted − 1).
    pub dof: usize,
    /// The χ² quantile Q is compared with.
    pub limit: f64,
}

/// A pot fitted to one unit: (value, standard error), `None` where the
/// unit's fit failed.
pub type UnitValue = Option<(f64, Option<f64>)>;

/// The consistency test of a candidate: its pots fitted to each unit alone.
#[derive(Debug, Clone, Serialize)]
pub struct Consistency {
    /// Per pot of the candidate.
    pub pots: Vec<PotConsistency>,
    /// Whether every pot has one value within its uncertainty.
    pub consistent: bool,
}

impl Consistency {
    /// The test from the pots' per-unit (value, stderr), `None` where a
    /// unit's fit failed.
    pub fn of(pots: &[String], per_unit: &[Vec<UnitValue>]) -> Consistency {
        let mut out = Vec::new();
        let mut consistent = true;
        for (k, name) in pots.iter().enumerate() {
            let vals: Vec<UnitValue> = per_unit
                .iter()
                .map(|u| u.get(k).copied().flatten())
                .collect();
            let good: Vec<(f64, f64)> = vals
                .iter()
                .filter_map(|x| x.and_then(|(v, e)| e.filter(|e| *e > 0.0).map(|e| (v, e))))
                .collect();
            let (q, dof) = if good.len() >= 2 {
                let w: f64 = good.iter().map(|(_, e)| e.powi(-2)).sum();
                let mean = good.iter().map(|(v, e)| v / (e * e)).sum::<f64>() / w;
                (
                    good.iter()
                        .map(|(v, e)| ((v - mean) / e).powi(2))
                        .sum::<f64>(),
                    good.len() - 1,
                )
            } else {
                (0.0, 0)
            };
            let limit = if dof > 0 {
                chi2_quantile(dof, CONSISTENCY_ALPHA)
            } else {
                f64::INFINITY
            };
            if dof > 0 && q > limit {
                consistent = false;
            }
            out.push(PotConsistency {
                pot: name.clone(),
                values: vals.iter().map(|x| x.map(|(v, _)| v)).collect(),
                stderr: vals.iter().map(|x| x.and_then(|(_, e)| e)).collect(),
                q,
                dof,
                limit: if limit.is_finite() { limit } else { 0.0 },
            });
        }
        Consistency {
            pots: out,
            consistent,
        }
    }

    /// Whether any pot could be tested (two units with determined errors).
    pub fn tested(&self) -> bool {
        self.pots.iter().any(|p| p.dof > 0)
    }

    /// The inverse-variance weighted mean of pot `k` over the units other
    /// than `skip`, with its standard error: the value the other units give.
    pub fn others(&self, k: usize, skip: usize) -> Option<(f64, f64)> {
        let p = self.pots.get(k)?;
        let mut w = 0.0;
        let mut s = 0.0;
        for (u, (v, e)) in p.values.iter().zip(&p.stderr).enumerate() {
            if u == skip {
                continue;
            }
            if let (Some(v), Some(e)) = (v, e)
                && *e > 0.0
            {
                w += e.powi(-2);
                s += v / (e * e);
            }
        }
        (w > 0.0).then(|| (s / w, w.powf(-0.5)))
    }

    /// The worst pot in words, for a verdict.
    pub fn describe(&self, labels: &[String]) -> String {
        let worst = self
            .pots
            .iter()
            .filter(|p| p.dof > 0)
            .max_by(|a, b| (a.q / a.limit).total_cmp(&(b.q / b.limit)));
        let Some(p) = worst else {
            return "no two units determine its value".into();
        };
        let vals: Vec<String> = p
            .values
            .iter()
            .zip(&p.stderr)
            .zip(labels)
            .map(|((v, e), l)| match (v, e) {
                (Some(v), Some(e)) => format!("{v:.4e} ± {e:.2e} ({l})"),
                (Some(v), None) => format!("{v:.4e} (undetermined, {l})"),
                _ => format!("no fit ({l})"),
            })
            .collect();
        format!(
            "{} = {}: Q = {:.1} for {} degree(s) of freedom (limit {:.1})",
            p.pot,
            vals.join(", "),
            p.q,
            p.dof,
            p.limit
        )
    }
}

/// The transfer test on one unit.
#[derive(Debug, Clone, Serialize)]
pub struct UnitTransfer {
    /// The unit's label.
    pub unit: String,
    /// The candidate's in-sample ΔBIC on this unit (from the fits to all
    /// units; negative: it helps).
    pub delta_bic_in: f64,
    /// Its ΔBIC on this unit with both models fitted to the unit alone
    /// (NaN where a fit failed): the unit is informative only where this
    /// is below −threshold.
    pub delta_bic_alone: f64,
    /// Out of sample: n_eff ln(χ²_transfer / χ²_without) on this unit,
    /// with the candidate's value from the other units (`null` when the
    /// unit is not informative or a fit failed).
    pub delta_bic_out: Option<f64>,
    /// Whether the unit counts (the term matters on it in-sample and the
    /// other units determine its value).
    pub informative: bool,
}

/// The transfer (leave-one-unit-out) test of a candidate.
#[derive(Debug, Clone, Serialize)]
pub struct Transfer {
    /// Per unit.
    pub units: Vec<UnitTransfer>,
    /// Σ d_out over the informative units.
    pub delta_bic_out: f64,
    /// Whether any unit was informative.
    pub tested: bool,
    /// Whether the term helps out of sample (Σ d_out < 0), when tested.
    pub generalises: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi2_quantiles_match_tables() {
        // χ² table, 1 − α = 0.999: 10.83 (1), 13.82 (2), 16.27 (3), 29.59 (10)
        for (k, want) in [(1, 10.83), (2, 13.82), (3, 16.27), (10, 29.59)] {
            let q = chi2_quantile(k, 0.001);
            assert!((q / want - 1.0).abs() < 0.04, "dof {k}: {q} against {want}");
        }
        assert!((normal_quantile(0.975) - 1.959_964).abs() < 1e-6);
        assert!((normal_quantile(0.001) + 3.090_232).abs() < 1e-6);
    }

    #[test]
    fn consistent_values_pass_and_differing_ones_fail() {
        let pots = vec!["n2".to_string()];
        let same = vec![vec![Some((1.0, Some(0.1)))], vec![Some((1.1, Some(0.1)))]];
        assert!(Consistency::of(&pots, &same).consistent);
        // 4.2 σ apart: Q = 17.6 > 10.8
        let apart = vec![vec![Some((1.0, Some(0.1)))], vec![Some((1.6, Some(0.1)))]];
        let c = Consistency::of(&pots, &apart);
        assert!(!c.consistent && c.tested());
        // a unit that does not determine the value cannot contradict
        let loose = vec![vec![Some((1.0, Some(0.1)))], vec![Some((5.0, Some(10.0)))]];
        assert!(Consistency::of(&pots, &loose).consistent);
        // the other unit's value, for the transfer
        let (v, e) = c.others(0, 0).unwrap();
        assert!((v - 1.6).abs() < 1e-12 && (e - 0.1).abs() < 1e-12);
    }

    #[test]
    fn a_decay_splits_into_blocks_of_whole_cycles() {
        // 20 cycles of a slowly decaying oscillation at 1 Hz, 50 Hz
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.02).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|t| (-0.05 * t).exp() * (2.0 * std::f64::consts::PI * t).cos())
            .collect();
        let rec = Trimmed {
            path: "r.csv".into(),
            t0: 0.0,
            channels: vec![crate::record::Channel {
                name: "x".into(),
                column: "x".into(),
                t: t.clone(),
                v,
                noise: 1e-3,
                quantum: 0.0,
            }],
        };
        let (u, s) = units(std::slice::from_ref(&rec), false);
        assert_eq!(s.by, "blocks");
        assert_eq!(u.len(), 3);
        // every block starts its clock at 0 and holds ≥ 3 whole cycles
        for b in &u {
            assert_eq!(b.data.channels[0].t[0], 0.0);
            let dur = b.data.channels[0].t.last().unwrap();
            assert!(*dur > 2.9, "block of {dur} s");
        }
        assert_eq!(u.last().unwrap().range.end, 1000);
        // a forced diagram or a short record is not split
        assert_eq!(units(std::slice::from_ref(&rec), true).1.by, "none");
        let mut short = rec.clone();
        short.channels[0].t.truncate(200);
        short.channels[0].v.truncate(200);
        assert_eq!(units(&[short], false).1.by, "none");
    }
}

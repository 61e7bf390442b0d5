//! The recorder pictures of the commands, built from library results: a
//! run with overlays ([`run_svg`]), a fit against its records
//! ([`fit_svg`]), a diagnosis before and after with its decay curves
//! ([`diagnosis_svgs`]) and a machine-unit run ([`machine_svg`]). Each
//! returns SVG text; the caller decides where it goes. The run and fit
//! charts are Hallberg's Figs. 2–9 ("model test result" against "solution
//! of the equation of motion"); the decay panels his Fig. 10 (ITTC §3.3).

use super::{DecayPanel, Lane, PlotError, RecorderChart, decay_compare_svg_string};
use crate::diagnose::DiagnoseReport;
use crate::engine::{EngineError, Program, Trace};
use crate::error::{Classify, ErrorKind};
use crate::fit::{FitReport, solution_at_records};
use crate::record::window::Window;
use crate::record::{Record, Trimmed};
use std::path::Path;
use thiserror::Error;

/// Why a picture could not be made.
#[derive(Debug, Error)]
pub enum ChartError {
    /// Running the diagram for the picture failed.
    #[error("{0}")]
    Engine(#[from] EngineError),
    /// Drawing failed.
    #[error("{0}")]
    Plot(#[from] PlotError),
    /// A diagram to draw does not compile.
    #[error("{0}")]
    Diagram(String),
    /// A channel of a record is not a channel of the diagram.
    #[error("record channel `{0}` is not a recorder channel of the diagram")]
    Channel(String),
    /// There is no fit to draw.
    #[error("no fit to draw")]
    NoFit,
}

impl Classify for ChartError {
    fn kind(&self) -> ErrorKind {
        match self {
            ChartError::Engine(e) => e.kind(),
            _ => ErrorKind::Input,
        }
    }
}

/// Labels of a run picture.
#[derive(Debug, Clone)]
pub struct RunLabels<'a> {
    /// Title.
    pub title: String,
    /// Subtitle.
    pub subtitle: String,
    /// Legend of the solution's ink.
    pub solution: &'a str,
    /// Legend of the overlay's ink.
    pub overlay: &'a str,
}

/// A run on the pen recorder, with recordings (columns named like the
/// channels) drawn in the same lanes.
pub fn run_svg(
    trace: &Trace,
    overlays: &[Record],
    labels: &RunLabels,
) -> Result<String, PlotError> {
    let lanes: Vec<Lane> = trace
        .names
        .iter()
        .enumerate()
        .map(|(i, name)| Lane {
            name,
            unit: &trace.units[i],
            solution: Some((&trace.t, &trace.values[i])),
            record: overlays
                .iter()
                .find_map(|r| r.column(name).map(|c| (r.t.as_slice(), c))),
            residual: false,
            markers: Vec::new(),
        })
        .collect();
    super::recorder_svg_string(&RecorderChart {
        title: labels.title.clone(),
        subtitle: labels.subtitle.clone(),
        lanes,
        solution_label: labels.solution,
        record_label: labels.overlay,
    })
}

/// A machine-unit run (±100 V lanes, computer time).
pub fn machine_svg(
    trace: &Trace,
    title: &str,
    time_scale: f64,
    report: &crate::scale::ScaleReport,
) -> Result<String, PlotError> {
    let units: Vec<String> = trace.names.iter().map(|_| "V".to_string()).collect();
    let lanes: Vec<Lane> = trace
        .names
        .iter()
        .enumerate()
        .map(|(i, name)| Lane {
            name,
            unit: &units[i],
            solution: Some((&trace.t, &trace.values[i])),
            record: None,
            residual: false,
            markers: Vec::new(),
        })
        .collect();
    super::recorder_svg_string(&RecorderChart {
        title: format!("{title}: machine units"),
        subtitle: format!(
            "±100 V · computer time τ = {} t (the time axis is τ) · {} pots, {} sign reversers",
            time_scale,
            report.pots.len(),
            report.inverters
        ),
        lanes,
        solution_label: "amplifier output",
        record_label: "",
    })
}

fn channel_index(p: &Program, name: &str) -> Result<usize, ChartError> {
    p.channels
        .iter()
        .position(|c| c.name == name)
        .ok_or_else(|| ChartError::Channel(name.to_string()))
}

/// Every record against the fitted solution, with residual lanes.
/// `diagram` names the diagram in the subtitle.
pub fn fit_svg(
    program: &Program,
    report: &FitReport,
    records: &[Trimmed],
    dt: f64,
    diagram: &Path,
) -> Result<String, ChartError> {
    fit_svg_marked(program, report, records, dt, diagram, &[])
}

/// The release and end of record `rec`'s usable window as lane markers,
/// on the trimmed record's time axis (s from its first sample kept).
pub fn window_markers(rec: &Trimmed, w: Option<&Window>) -> Vec<(f64, String)> {
    let Some(w) = w else { return Vec::new() };
    vec![
        (
            w.t_release - rec.t0,
            format!("release {:.2} s", w.t_release),
        ),
        (w.t_end - rec.t0, format!("end {:.2} s", w.t_end)),
    ]
}

/// [`fit_svg`] with each record's release and end ([`Window`], by record;
/// `None` or missing: no markers) marked on its lanes.
pub fn fit_svg_marked(
    program: &Program,
    report: &FitReport,
    records: &[Trimmed],
    dt: f64,
    diagram: &Path,
    windows: &[Option<Window>],
) -> Result<String, ChartError> {
    let sol = solution_at_records(program, report, records, dt)?;
    let mut names = Vec::new();
    for (ri, rec) in records.iter().enumerate() {
        for ch in &rec.channels {
            let label = if records.len() == 1 {
                ch.name.clone()
            } else {
                format!("{}: {}", ri + 1, ch.name)
            };
            names.push((ri, ch, label, channel_index(program, &ch.name)?));
        }
    }
    let listing: Vec<String> = records
        .iter()
        .enumerate()
        .map(|(i, r)| format!("{} = {} from {:.3} s", i + 1, r.path.display(), r.t0))
        .collect();
    let lanes: Vec<Lane> = names
        .iter()
        .map(|(ri, ch, label, tc)| Lane {
            name: label,
            unit: &program.channels[*tc].unit,
            solution: Some((&ch.t, &sol[*ri][*tc])),
            record: Some((&ch.t, &ch.v)),
            residual: true,
            markers: window_markers(&records[*ri], windows.get(*ri).and_then(|w| w.as_ref())),
        })
        .collect();
    let chart = RecorderChart {
        title: format!("{}: fitted", program.name),
        subtitle: format!(
            "{} · tuned {} · χ²_red {:.3} · records {} (time from each record's start)",
            diagram.display(),
            report.names().collect::<Vec<_>>().join(", "),
            report.chi2_reduced,
            listing.join("; ")
        ),
        lanes,
        solution_label: "solution of the fitted equation of motion",
        record_label: "model test result",
    };
    Ok(super::recorder_svg_string(&chart)?)
}

/// The pictures of a diagnosis: the records against the diagram as given
/// and as patched, with residual lanes; and the decay curves of records and
/// models side by side ([`crate::diagnose::curves::decay_curves`]), when a
/// channel has one.
pub struct DiagnosisPictures {
    /// The recorder picture.
    pub chart: String,
    /// The decay-curve picture.
    pub decay: Option<String>,
}

/// See [`DiagnosisPictures`]. `program` is the diagram as given,
/// `record_names` name the records in the subtitle.
pub fn diagnosis_svgs(
    program: &Program,
    report: &DiagnoseReport,
    records: &[Trimmed],
    dt: f64,
    record_names: &[String],
) -> Result<DiagnosisPictures, ChartError> {
    diagnosis_svgs_marked(program, report, records, dt, record_names, &[])
}

/// [`diagnosis_svgs`] with each record's release and end ([`Window`], by
/// record) marked on its lanes.
pub fn diagnosis_svgs_marked(
    program: &Program,
    report: &DiagnoseReport,
    records: &[Trimmed],
    dt: f64,
    record_names: &[String],
    windows: &[Option<Window>],
) -> Result<DiagnosisPictures, ChartError> {
    let patched = crate::diagram::compile_parsed(Path::new("<patched>"), "", &report.patched)
        .map_err(|d| ChartError::Diagram(d.to_string()))?
        .program;
    let (Some(br), Some(fr)) = (&report.baseline_report, &report.final_report) else {
        return Err(ChartError::NoFit);
    };
    let before = solution_at_records(program, br, records, dt)?;
    let after = solution_at_records(&patched, fr, records, dt)?;
    let channel_pair = |name: &str| -> Result<(usize, usize), ChartError> {
        Ok((
            channel_index(program, name)?,
            channel_index(&patched, name)?,
        ))
    };
    let mut labels = Vec::new();
    for (ri, rec) in records.iter().enumerate() {
        for ch in &rec.channels {
            let (tc, pc) = channel_pair(&ch.name)?;
            for stage in ["before", "after"] {
                let l = if records.len() == 1 {
                    format!("{} {stage}", ch.name)
                } else {
                    format!("{}: {} {stage}", ri + 1, ch.name)
                };
                labels.push((ri, ch, stage, l, tc, pc));
            }
        }
    }
    let lanes: Vec<Lane> = labels
        .iter()
        .map(|(ri, ch, stage, l, tc, pc)| {
            let sol = if *stage == "before" {
                &before[*ri][*tc]
            } else {
                &after[*ri][*pc]
            };
            Lane {
                name: l,
                unit: &program.channels[*tc].unit,
                solution: Some((&ch.t, sol)),
                record: Some((&ch.t, &ch.v)),
                residual: true,
                markers: window_markers(&records[*ri], windows.get(*ri).and_then(|w| w.as_ref())),
            }
        })
        .collect();
    let found: Vec<String> = report
        .findings
        .iter()
        .filter(|f| f.accepted)
        .map(|f| format!("{} ({})", f.physics, f.equation))
        .collect();
    let chart = RecorderChart {
        title: format!("{}: diagnosis", program.name),
        subtitle: format!(
            "found: {} · χ² {:.0} → {:.0} over {} samples · records {}",
            if found.is_empty() {
                "nothing missing".to_string()
            } else {
                found.join(", ")
            },
            report.baseline.chi2,
            report.final_fit.chi2,
            report.samples,
            record_names.join(", ")
        ),
        lanes,
        solution_label: "solution of the equation of motion",
        record_label: "model test result",
    };
    let chart = super::recorder_svg_string(&chart)?;
    let curves = crate::diagnose::curves::decay_curves(records, &before, &after, &|name| {
        channel_pair(name).ok()
    });
    let panels: Vec<DecayPanel> = curves
        .iter()
        .map(|c| DecayPanel {
            title: c.title.clone(),
            record: &c.record,
            before: c.before.as_ref(),
            after: c.after.as_ref(),
        })
        .collect();
    let decay = if panels.is_empty() {
        None
    } else {
        Some(decay_compare_svg_string(
            &format!("{}: decay curves", program.name),
            &panels,
        )?)
    };
    Ok(DiagnosisPictures { chart, decay })
}

/// The wiring diagram of `file` (compiled as `program`) with the analog
/// symbols, pot settings at the diagram's own values.
pub fn wiring(program: &Program, file: &crate::model::Diagram) -> String {
    let values = program.pot_values(&[]);
    let pot_value = |expr: &str| {
        let e = crate::model::expr::Expr::parse(expr).ok()?;
        let r = e.resolve(&|n| program.pot_index(n)).ok()?;
        Some(r.eval(&values))
    };
    super::wiring_svg(file, &pot_value)
}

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
            range: None,
            residual_range: None,
            markers: Vec::new(),
        })
        .collect();
    super::recorder_svg_string(&RecorderChart {
        title: labels.title.clone(),
        subtitle: labels.subtitle.clone(),
        lanes,
        solution_label: labels.solution,
        record_label: labels.overlay,
        time_axis: super::TIME_AXIS,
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
            range: None,
            residual_range: None,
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
        time_axis: super::MACHINE_TIME_AXIS,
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

/// A channel's display: the factor into the unit shown, and that unit
/// (`display` from [`crate::display::resolve`]; the diagram's own unit
/// and 1 when the channel is not listed).
fn shown<'a>(
    program: &'a Program,
    display: &'a [(String, f64, String)],
    name: &str,
) -> (f64, &'a str) {
    display
        .iter()
        .rev()
        .find(|(c, _, _)| c == name)
        .map(|(_, f, u)| (*f, u.as_str()))
        .unwrap_or_else(|| {
            (
                1.0,
                program
                    .channels
                    .iter()
                    .find(|c| c.name == name)
                    .map(|c| c.unit.as_str())
                    .unwrap_or(""),
            )
        })
}

/// `records` with every channel in its display unit.
fn shown_records(
    program: &Program,
    display: &[(String, f64, String)],
    records: &[Trimmed],
) -> Vec<Trimmed> {
    let mut out = records.to_vec();
    for r in &mut out {
        for ch in &mut r.channels {
            let (f, _) = shown(program, display, &ch.name);
            ch.v.iter_mut().for_each(|v| *v *= f);
            ch.noise *= f.abs();
        }
    }
    out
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
    fit_svg_shown(program, report, records, dt, diagram, windows, &[])
}

/// [`fit_svg_marked`] with channels shown in display units (`display` from
/// [`crate::display::resolve`], `seda fit --display-unit`).
pub fn fit_svg_shown(
    program: &Program,
    report: &FitReport,
    records: &[Trimmed],
    dt: f64,
    diagram: &Path,
    windows: &[Option<Window>],
    display: &[(String, f64, String)],
) -> Result<String, ChartError> {
    let mut sol = solution_at_records(program, report, records, dt)?;
    for (ri, rec) in sol.iter_mut().enumerate() {
        for (tc, v) in rec.iter_mut().enumerate() {
            let _ = ri;
            let (f, _) = shown(program, display, &program.channels[tc].name);
            v.iter_mut().for_each(|x| *x *= f);
        }
    }
    let shown_recs = shown_records(program, display, records);
    let records = &shown_recs[..];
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
            unit: shown(program, display, &program.channels[*tc].name).1,
            solution: Some((&ch.t, &sol[*ri][*tc])),
            record: Some((&ch.t, &ch.v)),
            residual: true,
            range: None,
            residual_range: None,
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
        time_axis: super::TIME_AXIS,
    };
    Ok(super::recorder_svg_string(&chart)?)
}

/// The pictures of a diagnosis: the records against the diagram as given
/// and as patched, with residual lanes, a page per record; and the decay
/// curves of records and models side by side
/// ([`crate::diagnose::curves::decay_curves`]), when a channel has one.
///
/// On a page, each channel has a lane "before" (the diagram as given) and
/// "after" (as patched), each with its residual lane; the two lanes of a
/// channel share one y-range, and so do its two residual lanes, so that a
/// smaller residual after the patch looks smaller. The residual lanes give
/// their RMS in the channel's unit.
pub struct DiagnosisPictures {
    /// The recorder pictures, one page per record, in the records' order
    /// (written as `FILE.svg` for one record, `FILE-1.svg` … `FILE-N.svg`
    /// for N > 1: see [`page_paths`]).
    pub pages: Vec<String>,
    /// The decay-curve picture.
    pub decay: Option<String>,
}

/// Where the pages of a picture of `n` pages go, for `--plot FILE.svg`:
/// `FILE.svg` itself for one page, `FILE-1.svg` … `FILE-n.svg` beside it
/// for more.
pub fn page_paths(plot: &Path, n: usize) -> Vec<std::path::PathBuf> {
    if n <= 1 {
        return vec![plot.to_path_buf()];
    }
    let stem = plot
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = plot
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_else(|| "svg".into());
    (1..=n)
        .map(|k| plot.with_file_name(format!("{stem}-{k}.{ext}")))
        .collect()
}

/// The largest |value| of the slices.
fn peak<'a>(vs: impl IntoIterator<Item = &'a [f64]>) -> f64 {
    vs.into_iter().flat_map(|v| v.iter()).fold(0.0f64, |m, x| {
        if x.is_finite() { m.max(x.abs()) } else { m }
    })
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

/// [`diagnosis_svgs_marked`] with channels shown in display units
/// (`display` from [`crate::display::resolve`], `seda diagnose
/// --display-unit`), the decay curves' x_m too.
pub fn diagnosis_svgs_shown(
    program: &Program,
    report: &DiagnoseReport,
    records: &[Trimmed],
    dt: f64,
    record_names: &[String],
    windows: &[Option<Window>],
    display: &[(String, f64, String)],
) -> Result<DiagnosisPictures, ChartError> {
    diagnosis_svgs_impl(program, report, records, dt, record_names, windows, display)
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
    diagnosis_svgs_impl(program, report, records, dt, record_names, windows, &[])
}

fn diagnosis_svgs_impl(
    program: &Program,
    report: &DiagnoseReport,
    records: &[Trimmed],
    dt: f64,
    record_names: &[String],
    windows: &[Option<Window>],
    display: &[(String, f64, String)],
) -> Result<DiagnosisPictures, ChartError> {
    let patched = crate::diagram::compile_parsed(Path::new("<patched>"), "", &report.patched)
        .map_err(|d| ChartError::Diagram(d.to_string()))?
        .program;
    let (Some(br), Some(fr)) = (&report.baseline_report, &report.final_report) else {
        return Err(ChartError::NoFit);
    };
    let mut before = solution_at_records(program, br, records, dt)?;
    let mut after = solution_at_records(&patched, fr, records, dt)?;
    for (sols, p) in [(&mut before, program), (&mut after, &patched)] {
        for rec in sols.iter_mut() {
            for (c, v) in rec.iter_mut().enumerate() {
                let (f, _) = shown(program, display, &p.channels[c].name);
                v.iter_mut().for_each(|x| *x *= f);
            }
        }
    }
    let channel_pair = |name: &str| -> Result<(usize, usize), ChartError> {
        Ok((
            channel_index(program, name)?,
            channel_index(&patched, name)?,
        ))
    };
    let found: Vec<String> = report
        .findings
        .iter()
        .filter(|f| f.accepted)
        .map(|f| format!("{} ({})", f.physics, f.equation))
        .collect();
    let found = if found.is_empty() {
        "nothing missing".to_string()
    } else {
        found.join(", ")
    };
    let shown_recs = shown_records(program, display, records);
    let mut pages = Vec::new();
    for (ri, rec) in shown_recs.iter().enumerate() {
        let mut labels = Vec::new();
        for ch in &rec.channels {
            let (tc, pc) = channel_pair(&ch.name)?;
            let (b, a) = (&before[ri][tc], &after[ri][pc]);
            let residual =
                |s: &[f64]| -> Vec<f64> { ch.v.iter().zip(s).map(|(v, x)| v - x).collect() };
            let range = peak([ch.v.as_slice(), b.as_slice(), a.as_slice()]);
            let residual_range = peak([residual(b).as_slice(), residual(a).as_slice()]);
            for (stage, sol) in [("before", b), ("after", a)] {
                labels.push((
                    ch,
                    format!("{} {stage}", ch.name),
                    tc,
                    sol,
                    range,
                    residual_range,
                ));
            }
        }
        let lanes: Vec<Lane> = labels
            .iter()
            .map(|(ch, l, tc, sol, range, residual_range)| Lane {
                name: l,
                unit: shown(program, display, &program.channels[*tc].name).1,
                solution: Some((&ch.t, sol)),
                record: Some((&ch.t, &ch.v)),
                residual: true,
                range: Some(*range),
                residual_range: Some(*residual_range),
                markers: window_markers(&records[ri], windows.get(ri).and_then(|w| w.as_ref())),
            })
            .collect();
        let name = record_names
            .get(ri)
            .cloned()
            .unwrap_or_else(|| rec.path.display().to_string());
        let title = if records.len() == 1 {
            format!("{}: diagnosis", program.name)
        } else {
            format!(
                "{}: diagnosis · record {} of {}",
                program.name,
                ri + 1,
                records.len()
            )
        };
        let chart = RecorderChart {
            title,
            subtitle: format!(
                "{name} from {:.3} s · found: {found} · χ² {:.0} → {:.0} over {} samples · before: as given, after: as patched, on one scale",
                rec.t0, report.baseline.chi2, report.final_fit.chi2, report.samples,
            ),
            lanes,
            solution_label: "solution of the equation of motion",
            record_label: "model test result",
            time_axis: super::TIME_AXIS,
        };
        pages.push(super::recorder_svg_string(&chart)?);
    }
    let mut curves = crate::diagnose::curves::decay_curves(&shown_recs, &before, &after, &|name| {
        channel_pair(name).ok()
    });
    // x_m in the channel's unit (the diagram's, or the display unit)
    for c in &mut curves {
        if channel_index(program, &c.channel).is_ok() {
            let unit = shown(program, display, &c.channel).1.to_string();
            for r in [Some(&mut c.record), c.before.as_mut(), c.after.as_mut()]
                .into_iter()
                .flatten()
            {
                r.unit = unit.clone();
            }
        }
    }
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
    Ok(DiagnosisPictures { pages, decay })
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

//! The end-to-end demonstration on the shipped diagrams (`seda demo`):
//! Hallberg's runs and Table 2 variants, potentiometer fitting, the decay
//! analysis, four diagnoses (one of physics out of the vocabulary,
//! honestly reported, with its restoring-force surface), the analog
//! machine's scaling and wiring, and strip theory. It calls the library as any program would; every picture
//! is written in one [`OutputSet`] transaction, so a failure leaves the
//! pictures folder as it was.
//!
//! What it reproduces: Hallberg's complete and simplified equations
//! (eq. 8–11) against his free-decay tests 1 and 2 (Figs. 2–9), the
//! regular-wave runs of Table 2 (eq. 16–18; Figs. 15–19), the decay curve
//! (Fig. 10; ITTC 7.5-02-07-04.5 §3.3, eq. 3.12–3.17, on the KVLCC2 roll
//! record with Bertin's N), the analog scaling and pot sheet (App. 5) and
//! the wiring (Figs. 30–31), and the strip-theory coefficients against
//! frequency (Beukelman eq. 4–12; Hallberg Figs. 11–14). The physics is
//! the library's; this module only sequences it and names the outputs.

use crate::diagnose::library::Vocabulary;
use crate::diagnose::{DiagnoseError, DiagnoseOptions};
use crate::diagram::{self, DiagramError};
use crate::engine::{self, EngineError, Machine, Program};
use crate::error::{Classify, ErrorKind};
use crate::fit::decay::{DecayOptions, analyse};
use crate::fit::{FitError, FitOptions};
use crate::output::{OutputError, OutputSet};
use crate::plot::PlotError;
use crate::plot::charts::{self, ChartError, RunLabels};
use crate::pots::{PotError, PotSources};
use crate::record::{Record, RecordError, Selection, Start, Trimmed};
use crate::scale::ScaleError;
use crate::source::Diagnostics;
use crate::strip::report::FitMark;
use crate::strip::section::Mapping;
use crate::strip::section_report::{SectionReport, frequency_grid};
use crate::strip::theory::{Heading, StripModel};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why the demonstration stopped.
#[derive(Debug, Error)]
pub enum DemoError {
    /// A shipped diagram or pot file.
    #[error("{0}")]
    Diagram(#[from] DiagramError),
    /// Pot values.
    #[error("{0}")]
    Pots(#[from] PotError),
    /// A record.
    #[error("{0}")]
    Record(#[from] RecordError),
    /// A run.
    #[error("{0}")]
    Engine(#[from] EngineError),
    /// A fit.
    #[error("{0}")]
    Fit(#[from] FitError),
    /// A decay analysis of a shipped record.
    #[error("{path}: {source}")]
    Decay {
        /// The record.
        path: PathBuf,
        /// What went wrong.
        source: crate::fit::decay::DecayError,
    },
    /// A diagnosis.
    #[error("{0}")]
    Diagnose(#[from] DiagnoseError),
    /// Scaling for the analog machine.
    #[error("{0}")]
    Scale(#[from] ScaleError),
    /// A picture.
    #[error("{0}")]
    Chart(#[from] ChartError),
    /// A picture.
    #[error("{0}")]
    Plot(#[from] PlotError),
    /// A shipped hull file.
    #[error("{0}")]
    Hull(Diagnostics),
    /// Strip theory of a shipped hull.
    #[error("{0}")]
    Strip(#[from] crate::strip::theory::StripError),
    /// A section of a shipped hull.
    #[error("{0}")]
    Section(#[from] crate::strip::section::SectionError),
    /// A strip-theory report or its fit marks.
    #[error("{0}")]
    Report(#[from] crate::strip::report::ReportError),
    /// Writing a picture.
    #[error("{0}")]
    Output(#[from] OutputError),
    /// Writing a scratch record.
    #[error("cannot write {}: {source}", path.display())]
    Scratch {
        /// The scratch file.
        path: PathBuf,
        /// The system's reason.
        source: std::io::Error,
    },
}

impl Classify for DemoError {
    fn kind(&self) -> ErrorKind {
        match self {
            DemoError::Diagram(e) => e.kind(),
            DemoError::Pots(e) => e.kind(),
            DemoError::Record(e) => e.kind(),
            DemoError::Engine(e) => e.kind(),
            DemoError::Chart(e) => e.kind(),
            DemoError::Scale(e) => e.kind(),
            DemoError::Output(e) => e.kind(),
            DemoError::Fit(e) => e.kind(),
            DemoError::Decay { source, .. } => source.kind(),
            DemoError::Diagnose(e) => e.kind(),
            DemoError::Hull(e) => e.kind(),
            DemoError::Strip(e) => e.kind(),
            DemoError::Section(e) => e.kind(),
            DemoError::Report(e) => e.kind(),
            _ => ErrorKind::Input,
        }
    }
}

/// What the demonstration wrote.
#[derive(Debug, Clone, Default)]
pub struct DemoSummary {
    /// Every picture and sheet, in the order made.
    pub written: Vec<PathBuf>,
    /// One line per step (`  → file`), for the console.
    pub lines: Vec<String>,
}

/// Where the demonstration reads and writes.
#[derive(Debug, Clone)]
pub struct DemoPaths {
    /// Folder of the shipped diagrams.
    pub diagrams: PathBuf,
    /// Where the pictures go.
    pub plots: PathBuf,
    /// Folder of the shipped model-test data.
    pub data: PathBuf,
    /// Folder for the synthetic records (named in the pictures; removed at
    /// the end).
    pub scratch: PathBuf,
}

impl DemoPaths {
    /// The shipped layout: `diagrams`, `plots`, `tests/data`, scratch
    /// records under `target/seda-demo`.
    pub fn new(diagrams: &Path, plots: &Path, data: &Path) -> Self {
        DemoPaths {
            diagrams: diagrams.to_path_buf(),
            plots: plots.to_path_buf(),
            data: data.to_path_buf(),
            scratch: PathBuf::from("target").join("seda-demo"),
        }
    }
}

/// One run of a diagram for the demonstration.
struct RunJob {
    diagram: PathBuf,
    pots: PotSources,
    plot: Option<PathBuf>,
    csv: Option<PathBuf>,
    overlay: Vec<PathBuf>,
    t_end: Option<f64>,
    sample: Option<f64>,
    noise: Option<(f64, u64)>,
    title: Option<String>,
    label: String,
    overlay_label: String,
}

impl RunJob {
    fn new(diagram: PathBuf, pots: Vec<PathBuf>, plot: PathBuf) -> Self {
        RunJob {
            diagram,
            pots: PotSources::files(pots),
            plot: Some(plot),
            csv: None,
            overlay: Vec::new(),
            t_end: None,
            sample: None,
            noise: None,
            title: None,
            label: "solution of the equation of motion".into(),
            overlay_label: "model test result".into(),
        }
    }
}

struct Demo<'a> {
    out: OutputSet,
    summary: DemoSummary,
    progress: &'a (dyn Fn(&str) + Sync),
}

impl Demo<'_> {
    fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<(), DemoError> {
        self.out.stage(path, bytes)?;
        self.summary.written.push(path.to_path_buf());
        Ok(())
    }

    fn run(&mut self, job: &RunJob) -> Result<(), DemoError> {
        let program = diagram::load(&job.diagram)?.program;
        let values = crate::pots::values(&program, &job.pots, &[])?;
        let mut run = program.run;
        if let Some(t) = job.t_end {
            run.t_end = t;
        }
        if let Some(s) = job.sample {
            run.sample = s;
        }
        run.validate()?;
        let overlays: Vec<Record> = job
            .overlay
            .iter()
            .map(|p| Record::load(p))
            .collect::<Result<_, _>>()?;
        let mut machine = Machine::new(&program, values)?;
        let x0 = machine.initial_state();
        let mut trace = engine::simulate(&mut machine, &x0, &run)?;
        if let Some((sigma, seed)) = job.noise {
            trace.add_noise(sigma, seed);
        }
        if let Some(csv) = &job.csv {
            // a scratch record, read back by later steps
            crate::source::write_atomic(csv, trace.to_csv().as_bytes()).map_err(|source| {
                DemoError::Scratch {
                    path: csv.clone(),
                    source,
                }
            })?;
        }
        if let Some(plot) = &job.plot {
            let labels = RunLabels {
                title: job.title.clone().unwrap_or_else(|| program.name.clone()),
                subtitle: format!(
                    "{} · RK4, dt = {} s, {} steps{}",
                    job.diagram.display(),
                    run.dt,
                    trace.steps,
                    job.pots.describe()
                ),
                solution: &job.label,
                overlay: &job.overlay_label,
            };
            let svg = charts::run_svg(&trace, &overlays, &labels)?;
            self.write(plot, svg.as_bytes())?;
            self.summary.lines.push(format!("  → {}", plot.display()));
        }
        Ok(())
    }

    fn records(
        &self,
        program: &Program,
        paths: &[PathBuf],
        sel: &Selection,
    ) -> Result<Vec<Trimmed>, DemoError> {
        let wanted: Vec<String> = program.channels.iter().map(|c| c.name.clone()).collect();
        let required: Vec<String> = sel.map.iter().map(|(c, _)| c.clone()).collect();
        let mut out = Vec::new();
        for p in paths {
            out.push(Record::load(p)?.select(&wanted, &required, sel)?);
        }
        Ok(out)
    }

    fn fit(
        &mut self,
        diagram: &Path,
        records: &[PathBuf],
        tune: &[&str],
        set: &[&str],
        sel: &Selection,
        plot: &Path,
    ) -> Result<(), DemoError> {
        let program = diagram::load(diagram)?.program;
        let sources = PotSources {
            files: Vec::new(),
            set: set.iter().map(|s| s.to_string()).collect(),
        };
        let start = crate::pots::values(&program, &sources, &[])?;
        let trimmed = self.records(&program, records, sel)?;
        let options = FitOptions {
            tune: tune.iter().map(|s| s.to_string()).collect(),
            tune_initial: true,
            ..FitOptions::default()
        };
        let report = crate::fit::fit(&program, start, &trimmed, &options, &mut |_, _| {})?;
        let svg = charts::fit_svg(&program, &report, &trimmed, program.run.dt, diagram)?;
        self.write(plot, svg.as_bytes())?;
        self.summary.lines.push(format!(
            "{}: χ²_red {:.4} → {}",
            program.name,
            report.chi2_reduced,
            plot.display()
        ));
        Ok(())
    }

    fn diagnose(
        &mut self,
        diagram: &Path,
        records: &[PathBuf],
        sel: &Selection,
        dt: f64,
        plot: &Path,
    ) -> Result<(), DemoError> {
        self.diagnose_with(diagram, records, sel, dt, plot, Vocabulary::Classic, false)
    }

    /// [`Self::diagnose`] with a vocabulary, and with `surface` also the
    /// restoring-force surface beside the plot (`<name>_surface.svg`, as
    /// `seda diagnose --plot` writes it).
    #[allow(clippy::too_many_arguments)]
    fn diagnose_with(
        &mut self,
        diagram: &Path,
        records: &[PathBuf],
        sel: &Selection,
        dt: f64,
        plot: &Path,
        vocabulary: Vocabulary,
        surface: bool,
    ) -> Result<(), DemoError> {
        let program = diagram::load(diagram)?.program;
        let mut file = diagram::load_flat(diagram)?;
        let values = crate::pots::values(&program, &PotSources::default(), &[])?;
        crate::pots::apply_to_file(&mut file, &program, &values);
        let trimmed = self.records(&program, records, sel)?;
        let options = DiagnoseOptions {
            dt: Some(dt),
            vocabulary,
            ..DiagnoseOptions::default()
        };
        let r = crate::diagnose::diagnose(&file, &trimmed, &options, self.progress)?;
        let names: Vec<String> = records.iter().map(|p| p.display().to_string()).collect();
        let pictures = charts::diagnosis_svgs(&program, &r, &trimmed, dt, &names)?;
        let pages = charts::page_paths(plot, pictures.pages.len());
        for (path, page) in pages.iter().zip(&pictures.pages) {
            self.write(path, page.as_bytes())?;
        }
        if let Some(d) = &pictures.decay {
            let stem = plot
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            self.write(
                &plot.with_file_name(format!("{stem}_decay.svg")),
                d.as_bytes(),
            )?;
        }
        // the surface of the degree of freedom the final model misses most
        if surface
            && let Some(s) = r
                .surfaces
                .iter()
                .max_by(|x, y| x.rms_ratio.total_cmp(&y.rms_ratio))
        {
            let stem = plot
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let title = format!(
                "{}: the force the final model misses, {} in {} (residual {:.2}× the noise)",
                program.name, s.channel, s.record, s.rms_ratio
            );
            self.write(
                &plot.with_file_name(format!("{stem}_surface.svg")),
                crate::plot::surface_svg(&s.surface, &title).as_bytes(),
            )?;
        }
        let pages: Vec<String> = pages.iter().map(|p| p.display().to_string()).collect();
        self.summary.lines.push(format!("  → {}", pages.join(", ")));
        Ok(())
    }
}

/// Hallberg's and Motora's coefficients of the Canada model (REFERENCE §1),
/// marked on its strip-theory picture at the natural frequency.
type Marks = [(&'static str, &'static [(&'static str, f64)]); 3];
const HALLBERG_MARKS: Marks = [
    (
        "Hallberg eq. 9",
        &[
            ("a_z", 57.0),
            ("n_z1", -135.0),
            ("a_t", 46.0),
            ("n_t1", -210.0),
            ("q_z1", 10.0),
            ("q_z2", -1.6),
            ("q_t1", -13.5),
            ("q_t2", -0.5),
        ],
    ),
    (
        "Hallberg eq. 11",
        &[
            ("a_z", 57.0),
            ("n_z", -105.0),
            ("a_t", 50.0),
            ("n_t", -75.0),
        ],
    ),
    (
        "Motora",
        &[("a_z", 55.0), ("n_z", -91.0), ("a_t", 40.0), ("n_t", -72.0)],
    ),
];

/// Run the demonstration: read `paths.diagrams` and `paths.data`, write the
/// pictures into `paths.plots` (all or none). `progress` hears the
/// diagnoses' progress.
pub fn run(paths: &DemoPaths, progress: &(dyn Fn(&str) + Sync)) -> Result<DemoSummary, DemoError> {
    let mut out = OutputSet::new();
    // no picture may overwrite a shipped diagram, hull or record
    for dir in [&paths.diagrams, &paths.data] {
        for f in files_under(dir, 4) {
            out.input(&f);
        }
    }
    let mut demo = Demo {
        out,
        summary: DemoSummary::default(),
        progress,
    };
    let result = steps(&mut demo, paths);
    let _ = std::fs::remove_dir_all(&paths.scratch);
    result?;
    let Demo { out, summary, .. } = demo;
    out.commit()?;
    Ok(summary)
}

/// The files under `dir`, `depth` folders deep at most.
fn files_under(dir: &Path, depth: usize) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            if depth > 0 {
                out.extend(files_under(&p, depth - 1));
            }
        } else {
            out.push(p);
        }
    }
    out
}

fn steps(demo: &mut Demo, paths: &DemoPaths) -> Result<(), DemoError> {
    let d = |f: &str| paths.diagrams.join(f);
    let p = |f: &str| paths.plots.join(f);
    let scratch = &paths.scratch;

    // Hallberg's Figs. 15–19: each variant of Table 2 against line a.
    let line_a = scratch.join("hallberg_waves_a.csv");
    let mut runs = Vec::new();
    let mut a = RunJob::new(d("hallberg_waves.yaml"), vec![], p("hallberg_waves_a.svg"));
    a.csv = Some(line_a.clone());
    a.label = "Table 2 line a".into();
    runs.push(a);
    runs.push(RunJob::new(
        d("hallberg_complete.yaml"),
        vec![],
        p("hallberg_complete_test1.svg"),
    ));
    runs.push(RunJob::new(
        d("hallberg_complete.yaml"),
        vec![d("pots/test2.yaml")],
        p("hallberg_complete_test2.svg"),
    ));
    runs.push(RunJob::new(
        d("hallberg_simplified.yaml"),
        vec![],
        p("hallberg_simplified_test1.svg"),
    ));
    runs.push(RunJob::new(
        d("damped_oscillator.yaml"),
        vec![],
        p("damped_oscillator.svg"),
    ));
    runs.push(RunJob::new(
        d("roll_decay.yaml"),
        vec![],
        p("roll_decay.svg"),
    ));
    for (line, label) in [
        ("b", "line b: linear hydrostatics (Fig. 15)"),
        ("c", "line c: no hydrostatic coupling (Fig. 16)"),
        ("d", "line d: hydrodynamic coupling (Fig. 17)"),
        ("e", "line e: non-linear damping (Fig. 18)"),
        ("f", "line f: surge phase (Fig. 19)"),
    ] {
        let mut r = RunJob::new(
            d("hallberg_waves.yaml"),
            vec![d(&format!("table2/{line}.yaml"))],
            p(&format!("hallberg_waves_{line}.svg")),
        );
        r.overlay = vec![line_a.clone()];
        r.title = Some(format!("Hallberg in regular waves, Table 2 {label}"));
        r.label = label.into();
        r.overlay_label = "line a (solid line in Hallberg's figures)".into();
        runs.push(r);
    }
    for r in &runs {
        demo.run(r)?;
    }

    // Potentiometer fitting, as Hallberg did with tests 1 and 2: records of
    // the complete equation (with noise), fitted with the simplified one.
    let mut test_records = Vec::new();
    for (k, pots) in [vec![], vec![d("pots/test2.yaml")]].into_iter().enumerate() {
        let csv = scratch.join(format!("test{}.csv", k + 1));
        let mut r = RunJob::new(d("hallberg_complete.yaml"), pots, PathBuf::new());
        r.plot = None;
        r.csv = Some(csv.clone());
        r.t_end = Some(8.0);
        r.sample = Some(0.02);
        r.noise = Some((1e-4, 11 + k as u64));
        demo.run(&r)?;
        test_records.push(csv);
    }
    let kvlcc2 = paths.data.join("kvlcc2/model_test_21337.csv");
    let release = Selection {
        from: Some(Start::Release),
        ..Selection::default()
    };
    demo.fit(
        &d("hallberg_simplified.yaml"),
        &test_records,
        &["a_z", "n_z", "a_t", "n_t"],
        &[],
        &Selection::default(),
        &p("fit_hallberg_simplified.svg"),
    )?;
    demo.fit(
        &d("roll_decay.yaml"),
        std::slice::from_ref(&kvlcc2),
        &["alpha", "omega0"],
        &["beta=0"],
        &release,
        &p("fit_kvlcc2_linear.svg"),
    )?;
    demo.fit(
        &d("roll_decay.yaml"),
        std::slice::from_ref(&kvlcc2),
        &["alpha", "beta", "omega0"],
        &[],
        &release,
        &p("fit_kvlcc2_quadratic.svg"),
    )?;

    // The decay curve of the KVLCC2 roll record (an angle: Bertin's N).
    let trimmed = Record::load(&kvlcc2)?.select(&["phi".into()], &["phi".into()], &release)?;
    let ch = &trimmed.channels[0];
    let options = DecayOptions {
        cubic: false,
        restoring: None,
        angle: true,
    };
    let r = analyse("phi", "rad", &ch.t, &ch.v, ch.noise, &options).map_err(|source| {
        DemoError::Decay {
            path: kvlcc2.clone(),
            source,
        }
    })?;
    let title = format!(
        "Decay of phi in {} (from t = {:.3} s)",
        kvlcc2.display(),
        trimmed.t0
    );
    let decay_plot = p("decay_kvlcc2.svg");
    demo.write(
        &decay_plot,
        crate::plot::decay_svg_string(&r, &title)?.as_bytes(),
    )?;
    demo.summary
        .lines
        .push(format!("  → {}", decay_plot.display()));

    // Missing physics: a concealed effect, Hallberg's own story, and KVLCC2.
    let concealed = paths.data.join("concealed");
    demo.diagnose(
        &d("hallberg_simplified.yaml"),
        &[concealed.join("test1.csv"), concealed.join("test2.csv")],
        &Selection::default(),
        0.005,
        &p("diagnose_concealed.svg"),
    )?;
    // Out of the vocabulary: the carriage rings in the heave record; no
    // entry can represent it, and the report says so.
    let ringing = concealed.join("carriage_vibration");
    demo.diagnose_with(
        &d("hallberg_simplified.yaml"),
        &[ringing.join("test1.csv"), ringing.join("test2.csv")],
        &Selection::default(),
        0.005,
        &p("diagnose_out_of_vocabulary.svg"),
        Vocabulary::Extended,
        true,
    )?;
    demo.diagnose(
        &d("hallberg_simplified.yaml"),
        &test_records,
        &Selection::default(),
        0.005,
        &p("diagnose_hallberg.svg"),
    )?;
    demo.diagnose(
        &d("roll_decay.yaml"),
        std::slice::from_ref(&kvlcc2),
        &release,
        0.01,
        &p("diagnose_kvlcc2.svg"),
    )?;

    // The analog machine: scaling, the pot-setting sheet, the wiring diagram.
    let complete = d("hallberg_complete.yaml");
    let program = diagram::load(&complete)?.program;
    let mut file = diagram::load_flat(&complete)?;
    let values = crate::pots::values(&program, &PotSources::default(), &[])?;
    crate::pots::apply_to_file(&mut file, &program, &values);
    let (machine, report, _) = crate::scale::machine_program(&file, 5.0)?;
    let mut m = Machine::new(&machine, machine.pot_values(&[]))?;
    let x0 = m.initial_state();
    let trace = engine::simulate(&mut m, &x0, &machine.run)?;
    let svg = charts::machine_svg(&trace, &program.name, 5.0, &report)?;
    demo.write(&p("hallberg_scaled.svg"), svg.as_bytes())?;
    demo.write(
        &p("hallberg_pots.md"),
        crate::scale::sheet_markdown(&program.name, &report).as_bytes(),
    )?;
    demo.summary.lines.push(format!(
        "  → {} and {}",
        p("hallberg_scaled.svg").display(),
        p("hallberg_pots.md").display()
    ));
    for f in ["hallberg_complete", "hallberg_simplified", "roll_decay"] {
        let path = d(&format!("{f}.yaml"));
        let program = diagram::load(&path)?.program;
        let file = diagram::load_flat(&path)?;
        let out = p(&format!("wiring_{f}.svg"));
        demo.write(&out, charts::wiring(&program, &file).as_bytes())?;
        demo.summary
            .lines
            .push(format!("{} → {}", path.display(), out.display()));
    }

    // Strip theory: the Davidson-A at Beukelman's speeds, the Canada model
    // with Hallberg's and Motora's coefficients marked at the natural
    // frequency, as in Hallberg's Figs. 11–14.
    for (hull_file, froude, marks, out_file) in [
        ("canada.yaml", 0.0, true, "canada_coefficients.svg"),
        (
            "davidson_a.yaml",
            0.0,
            false,
            "davidson_coefficients_fn0.svg",
        ),
        (
            "davidson_a.yaml",
            0.35,
            false,
            "davidson_coefficients_fn035.svg",
        ),
        ("wigley1.yaml", 0.3, false, "wigley_coefficients_fn03.svg"),
    ] {
        let path = d(&format!("hulls/{hull_file}"));
        let mut hull = crate::strip::hullfile::load_hull(&path).map_err(DemoError::Hull)?;
        hull.speed = froude * (hull.g * hull.lpp).sqrt();
        let model = StripModel::from_hull(&hull);
        let hydro = hull.hydrostatics();
        let t = (hull.lpp / hull.g).sqrt();
        let omegas: Vec<f64> = (0..=80)
            .filter_map(|i| model.wave_frequency((0.6 + 0.1 * i as f64) / t, Heading::Head))
            .collect();
        let results = model.sweep(&omegas, Heading::Head)?;
        let fit_marks: Vec<FitMark> = if marks {
            HALLBERG_MARKS
                .iter()
                .map(|(label, pots)| {
                    let pots: Vec<(String, f64)> =
                        pots.iter().map(|(n, v)| (n.to_string(), *v)).collect();
                    FitMark::from_pots(label, &pots, Some(5.4), &model).map_err(DemoError::Report)
                })
                .collect::<Result<_, _>>()?
        } else {
            Vec::new()
        };
        let svg = crate::strip::report::coefficient_plot_svg(
            &hull,
            &model,
            hydro.volume,
            Heading::Head,
            &results,
            &fit_marks,
        )?;
        demo.write(&p(out_file), svg.as_bytes())?;
        demo.summary.lines.push(format!(
            "strip theory, {} at Fn {froude}: → {}",
            hull.name,
            p(out_file).display()
        ));
    }
    // One section of the Canada model: heave, sway and roll coefficients.
    let map = Mapping::lewis(0.54, 0.226, 0.95)?;
    let section = SectionReport::compute(
        &map,
        &frequency_grid(0.5, 15.0, 0.25),
        1000.0,
        9.80665,
        true,
    )?;
    let out = p("section_lewis_canada_midship.svg");
    demo.write(&out, section.svg()?.as_bytes())?;
    demo.summary
        .lines
        .push(format!("section coefficients → {}", out.display()));
    Ok(())
}

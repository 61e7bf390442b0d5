//! `seda` command line: parse, call the library, print. Exit codes: 0 ok,
//! 1 the run failed (divergence, an algebraic loop that did not converge),
//! 2 bad input (diagram, pot file, record, option).

use clap::{Args, Parser, Subcommand};

/// `println!` that ends the program quietly when stdout is closed (e.g.
/// `seda check … | head -1`) instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout().lock(), $($arg)*).is_err() {
            std::process::exit(0);
        }
    }};
}
use seda::diagram::{self, DiagramError, PotAssignment};
use seda::engine::{self, EngineError, Machine, Program, RunSettings};
use seda::plot::{Lane, RecorderChart};
use seda::record::{Record, RecordError};
use seda::source::{Diagnostics, write_atomic};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "seda",
    version,
    about = "A digital SEDA analog computer: wiring diagrams of ship motions, RK4, pen-recorder traces",
    long_about = "seda runs wiring diagrams (YAML) of integrators, summers, pots, multipliers and \
function generators — e.g. Hallberg's coupled non-linear heave–pitch equations (kp, m, s, rad; \
z heave up, theta pitch bow down) — with fixed-step RK4, and draws the traces as a pen recorder would.\n\n\
Exit codes: 0 success; 1 the run failed (divergence, algebraic loop not converged); 2 bad input."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a diagram and describe what it compiles to.
    Check {
        diagram: PathBuf,
        #[command(flatten)]
        pots: PotArgs,
    },
    /// Run a diagram: CSV trace, pen-recorder SVG, JSON summary.
    Run(RunArgs),
    /// Fit pots to free-decay records (Levenberg–Marquardt), with uncertainties.
    Fit(FitArgs),
    /// Decay-curve analysis of a record: extremes, Δ against x_m, damping.
    Decay(DecayArgs),
    /// Find the physics a diagram leaves out: fit, locate the mismatch, try candidates, select by evidence.
    Diagnose(DiagnoseArgs),
    /// Scale a diagram for the analog machine: ±100 V, time scale, pot-setting sheet.
    Scale(ScaleArgs),
    /// Draw the wiring diagram with the analog symbols (SVG).
    Draw {
        diagram: PathBuf,
        #[arg(long, value_name = "FILE.svg")]
        out: PathBuf,
    },
    /// Strip theory: hull → added mass, damping, restoring, wave forces, RAOs; pots for a diagram.
    #[command(long_about = STRIP_HELP)]
    Strip(StripArgs),
    /// 2-D heave added mass and damping of one section (Ursell–Tasai multipoles).
    Section(SectionArgs),
    /// Time the compiled engine against hand-written Rust of the same equations.
    Bench(BenchArgs),
    /// End-to-end demonstration on the shipped diagrams; writes plots/ .
    Demo {
        /// Folder of the shipped diagrams.
        #[arg(long, default_value = "diagrams")]
        diagrams: PathBuf,
        /// Where the pictures go.
        #[arg(long, default_value = "plots")]
        plots: PathBuf,
        /// Folder of the shipped model-test data.
        #[arg(long, default_value = "tests/data")]
        data: PathBuf,
    },
}

#[derive(Args, Clone, Default)]
struct PotArgs {
    /// Override a pot: --set n_z=-120 (repeatable; applied after --pots).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Load pot values from a YAML pot file (repeatable, in order).
    #[arg(long = "pots", value_name = "FILE.yaml")]
    pots: Vec<PathBuf>,
}

#[derive(Args)]
struct RunArgs {
    diagram: PathBuf,
    #[command(flatten)]
    pots: PotArgs,
    /// End time (s), overriding run.t_end.
    #[arg(long)]
    t_end: Option<f64>,
    /// RK4 step (s), overriding run.dt.
    #[arg(long)]
    dt: Option<f64>,
    /// Recorder sample interval (s), overriding run.sample.
    #[arg(long)]
    sample: Option<f64>,
    /// Write the trace as CSV (t, then one column per recorder channel).
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Write the pen-recorder picture (SVG).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Draw a recording (CSV with columns named like the channels) in the same lanes.
    #[arg(long, value_name = "RECORD.csv")]
    overlay: Vec<PathBuf>,
    /// Run the machine-unit program instead (±100 V, computer time; see `seda scale`).
    #[arg(long)]
    machine_units: bool,
    /// Time scale for --machine-units.
    #[arg(long, default_value_t = 5.0)]
    time_scale: f64,
    /// Report every amplifier that leaves ±100 V (block, first time, peak) and those under 5 V.
    #[arg(long)]
    overload_check: bool,
    /// Add Gaussian noise of this standard deviation to the trace (a synthetic record).
    #[arg(long, value_name = "SIGMA")]
    noise: Option<f64>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Title of the picture (default: the diagram's name).
    #[arg(long)]
    title: Option<String>,
    /// Legend of the solution's ink.
    #[arg(long, default_value = "solution of the equation of motion")]
    label: String,
    /// Legend of the overlay's ink.
    #[arg(long, default_value = "model test result")]
    overlay_label: String,
    /// Print a machine-readable summary on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Clone, Default)]
struct RecordArgs {
    /// Read a channel from a column named otherwise: --map phi=roll_angle (repeatable).
    #[arg(long = "map", value_name = "CHANNEL=COLUMN")]
    map: Vec<String>,
    /// Unit of a column when not the diagram's: --unit phi=deg (deg, rad, mm, cm, m).
    #[arg(long = "unit", value_name = "CHANNEL=UNIT")]
    unit: Vec<String>,
    /// Start of the part used: a time (s) or `release` (the extremum at the largest excursion).
    #[arg(long)]
    from: Option<String>,
    /// End of the part used (s).
    #[arg(long)]
    to: Option<f64>,
}

#[derive(Args)]
struct FitArgs {
    diagram: PathBuf,
    /// A free-decay record (CSV; repeatable: each is its own run of the diagram).
    #[arg(long = "record", required = true)]
    records: Vec<PathBuf>,
    /// Pots to tune, comma-separated (default: the a_*, n_*, q_* pots).
    #[arg(long, value_delimiter = ',')]
    tune: Vec<String>,
    /// Fit each record's initial position and velocity too.
    #[arg(long)]
    tune_initial: bool,
    /// Bounds for a tuned pot: --bound n_z=-1000:0 (repeatable; over the diagram's min/max).
    #[arg(long = "bound", value_name = "POT=LO:HI")]
    bounds: Vec<String>,
    #[command(flatten)]
    pots: PotArgs,
    #[command(flatten)]
    rec: RecordArgs,
    /// RK4 step for the fit (s); the diagram's by default.
    #[arg(long)]
    dt: Option<f64>,
    /// Fit the whole records at once (no continuation in record length).
    #[arg(long)]
    no_continuation: bool,
    /// Write the fitted pots as a pot file (for `seda run --pots`).
    #[arg(long, value_name = "FILE.yaml")]
    out: Option<PathBuf>,
    /// Write every record against the fitted solution, with residual lanes (SVG).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct ScaleArgs {
    diagram: PathBuf,
    #[command(flatten)]
    pots: PotArgs,
    /// Computer time per real time (Hallberg's SEDA ran 5 × slower).
    #[arg(long, default_value_t = 5.0)]
    time_scale: f64,
    /// The machine-unit run as a recorder picture (±100 V lanes, computer time).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// The pot-setting sheet (Markdown).
    #[arg(long, value_name = "FILE.md")]
    sheet: Option<PathBuf>,
    /// The machine-unit diagram (runs with `seda run`).
    #[arg(long, value_name = "FILE.yaml")]
    out: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct DiagnoseArgs {
    diagram: PathBuf,
    /// A free-decay record (CSV; repeatable).
    #[arg(long = "record", required = true)]
    records: Vec<PathBuf>,
    /// Pots of the diagram as given to tune (default: its inertia, damping and coupling pots).
    #[arg(long, value_delimiter = ',')]
    tune: Vec<String>,
    #[command(flatten)]
    pots: PotArgs,
    #[command(flatten)]
    rec: RecordArgs,
    /// RK4 step for the fits (s); the diagram's by default.
    #[arg(long)]
    dt: Option<f64>,
    /// Worker threads for trying candidates (default: the machine's cores, at most 4).
    #[arg(long)]
    threads: Option<usize>,
    /// Write the patched diagram (runs with `seda run`, fitted pots included).
    #[arg(long, value_name = "FILE.yaml")]
    out: Option<PathBuf>,
    /// Write the records against the diagram as given and as patched, with residual lanes (SVG).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct DecayArgs {
    record: PathBuf,
    /// The column to analyse (after --map).
    #[arg(long)]
    channel: String,
    #[command(flatten)]
    rec: RecordArgs,
    /// Fit the cubic decay coefficient c too.
    #[arg(long)]
    cubic: bool,
    /// Restoring coefficient C > 0 (e.g. 1697 kp/m for Hallberg's heave): gives B1, B2, B3.
    #[arg(long)]
    restoring: Option<f64>,
    /// The channel is an angle in rad (Bertin's N); automatic for phi, theta, psi and --unit deg/rad.
    #[arg(long)]
    angle: bool,
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

const STRIP_HELP: &str = "Frequency-domain strip theory (Gerritsma–Beukelman version I, with transom terms; \
Ursell–Tasai multipoles for the sections) for heave and pitch in regular head or following waves.\n\n\
Conventions: SI units. Equations Σ_j (M_ij + A_ij) x_j'' + B_ij x_j' + C_ij x_j = F_i about the CG, \
x_3 = heave (m, up), x_5 = pitch (rad, bow down positive), x forward. A in kg, kg m, kg m²; B in N s/m, N s, \
N m s; C in N/m, N/rad, N m/rad. The θ-proportional speed terms are carried in A35, A55 as −V B/ω_e²; \
C55 is the waterplane term ρg∫2y_w x² dx. Waves ζ = ζ_a cos(ω_e t + s k x), s = +1 head, −1 following; \
ω_e = ω + s k V. F3 (N), F5 (N m, bow down) per metre of wave amplitude with phases (deg) relative to the \
wave crest at the CG. rao_heave = |z|/ζ_a, rao_pitch = |θ|/(k ζ_a).\n\n\
--emit-pots writes the pots of a Hallberg diagram in kp–m–s with every term on the right-hand side \
(a_z = (m + A33)/g0, n_z = −B33/g0, b_z = −C33/g0, p_z = −C35/g0, …; g0 = 9.80665 N/kp).";

#[derive(Args)]
struct StripArgs {
    /// Hull file (YAML; see diagrams/hulls/README.md).
    hull: PathBuf,
    /// Wave frequency ω (rad/s); repeatable.
    #[arg(long)]
    omega: Vec<f64>,
    /// Sweep FROM:TO:STEP of ω (rad/s), inclusive.
    #[arg(long, value_name = "FROM:TO:STEP")]
    sweep: Option<String>,
    /// Read --omega/--sweep as encounter frequencies ω_e.
    #[arg(long)]
    encounter: bool,
    /// Wave direction: head or following.
    #[arg(long, default_value = "head")]
    heading: String,
    /// Forward speed (m/s), overriding the hull file's.
    #[arg(long)]
    speed: Option<f64>,
    /// Froude number, overriding the hull file's speed.
    #[arg(long = "fn", value_name = "FN")]
    froude: Option<f64>,
    /// Print JSON (per frequency, plus hydrostatics).
    #[arg(long)]
    json: bool,
    /// Units of the printed table and the emitted pots: si or kp (default: si; kp for --emit-pots into a kp diagram).
    #[arg(long)]
    units: Option<String>,
    /// Coefficients against frequency, non-dimensional (Beukelman eq. 13), SVG.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Mark the coefficients of a fit (`seda fit --json` output of a Hallberg diagram) on the plot.
    #[arg(long, value_name = "FIT.json")]
    mark: Vec<PathBuf>,
    /// Frequency (rad/s) at which the marked fit applies (default: its natural heave frequency √(−b_z/a_z)).
    #[arg(long)]
    mark_omega: Option<f64>,
    /// Write pot settings for the diagram given by --for (at the single frequency given).
    #[arg(long, value_name = "FILE.yaml", requires = "for_diagram")]
    emit_pots: Option<PathBuf>,
    /// The diagram the pots are for.
    #[arg(long = "for", value_name = "DIAGRAM.yaml")]
    for_diagram: Option<PathBuf>,
    /// Wave amplitude (m) for the exciting-force pots F_z, F_t (omitted otherwise).
    #[arg(long)]
    wave_amplitude: Option<f64>,
    /// Include Hallberg's non-linear hydrostatics (App. 6, eq. 32) in the output.
    #[arg(long)]
    nonlinear: bool,
}

#[derive(Args)]
struct SectionArgs {
    /// A Lewis form from --beam, --draft, --area-coefficient.
    #[arg(long)]
    lewis: bool,
    /// Beam B (m).
    #[arg(long)]
    beam: Option<f64>,
    /// Draught T (m).
    #[arg(long, alias = "draught")]
    draft: Option<f64>,
    /// Area coefficient σ = S/(B T).
    #[arg(long)]
    area_coefficient: Option<f64>,
    /// Or a mapping: half-breadth at the waterline (m) …
    #[arg(long)]
    half_breadth: Option<f64>,
    /// … and its coefficients a1,a3,a5,… (Beukelman Table 1).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    coefficients: Vec<f64>,
    /// Frequency ω (rad/s); repeatable.
    #[arg(long)]
    omega: Vec<f64>,
    /// Sweep FROM:TO:STEP of ω (rad/s), inclusive.
    #[arg(long, value_name = "FROM:TO:STEP")]
    sweep: Option<String>,
    /// Water density (kg/m³).
    #[arg(long, default_value_t = 1000.0)]
    rho: f64,
    /// Gravity (m/s²).
    #[arg(long, default_value_t = 9.80665)]
    g: f64,
    #[arg(long)]
    json: bool,
    /// Added mass and damping against frequency, SVG.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Also sway and roll (about the waterline at the centre plane): m22 m24 m42 m44, N22 … N44.
    #[arg(long)]
    sway_roll: bool,
    /// (demo: picture only)
    #[arg(skip)]
    quiet: bool,
}

#[derive(Args)]
struct BenchArgs {
    /// A diagram wired like hallberg_complete.yaml (integrators z, zd, theta, thetad).
    #[arg(default_value = "diagrams/hallberg_complete.yaml")]
    diagram: PathBuf,
    #[command(flatten)]
    pots: PotArgs,
    /// RK4 steps per timed run.
    #[arg(long, default_value_t = 2_000_000)]
    steps: usize,
    /// Timed runs; the best is reported.
    #[arg(long, default_value_t = 5)]
    repeats: usize,
    /// Do not add the default excitation (F_z = -10, F_t = -15 at omega = 5.4, eq. 17).
    #[arg(long)]
    free: bool,
    /// Time a fit instead: the diagram's ten a, n, q pots to two 8-s records at 50 Hz, dt = 0.005 s.
    #[arg(long)]
    fit: bool,
    /// Time the strip-theory back end instead: this hull at 100 frequencies (coefficients, forces, RAOs).
    #[arg(long, value_name = "HULL.yaml")]
    strip: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

/// A failure, with the exit code it maps to.
struct Failure {
    code: u8,
    text: String,
}

impl From<DiagramError> for Failure {
    fn from(e: DiagramError) -> Self {
        let text = match &e {
            DiagramError::Invalid { diagnostics, .. } => render(diagnostics),
            other => format!("error: {other}"),
        };
        Failure { code: 2, text }
    }
}

impl From<RecordError> for Failure {
    fn from(e: RecordError) -> Self {
        let text = match &e {
            RecordError::Invalid(d) => render(&Diagnostics(vec![(**d).clone()])),
            other => format!("error: {other}"),
        };
        Failure { code: 2, text }
    }
}

impl From<EngineError> for Failure {
    fn from(e: EngineError) -> Self {
        let code = seda::error::Classify::kind(&e).exit_code();
        let help = match &e {
            EngineError::Diverged { .. } => {
                "\n  help: check the signs of damping and restoring pots (negative on the right-hand side), or reduce dt"
            }
            EngineError::SingularLoop { .. } => {
                "\n  help: the loop's pots make it degenerate (e.g. a_z·a_t = q_z2·q_t2); change them"
            }
            EngineError::LoopNotConverged { .. } => {
                "\n  help: a non-linear algebraic loop has no nearby solution; break it with an integrator or change its pots"
            }
            _ => "",
        };
        Failure {
            code,
            text: format!("error: {e}{help}"),
        }
    }
}

/// Render diagnostics with the source line of each (read from its file).
fn render(d: &Diagnostics) -> String {
    let mut cache: Vec<(PathBuf, Option<String>)> = Vec::new();
    let mut out = Vec::new();
    for x in &d.0 {
        let src = x.pos.as_ref().and_then(|p| {
            if !cache.iter().any(|(f, _)| f == &p.file) {
                cache.push((p.file.clone(), std::fs::read_to_string(&p.file).ok()));
            }
            cache
                .iter()
                .find(|(f, _)| f == &p.file)
                .and_then(|(_, s)| s.clone())
        });
        out.push(x.render(src.as_deref()));
    }
    out.join("\n")
}

fn usage(msg: String) -> Failure {
    Failure {
        code: 2,
        text: format!("error: {msg}"),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check { diagram, pots } => check(&diagram, &pots),
        Command::Run(a) => run(&a),
        Command::Fit(a) => fit(&a),
        Command::Decay(a) => decay(&a),
        Command::Diagnose(a) => diagnose(&a),
        Command::Scale(a) => scale_cmd(&a),
        Command::Draw { diagram, out } => draw(&diagram, &out),
        Command::Strip(a) => strip(&a),
        Command::Section(a) => section(&a),
        Command::Bench(a) => bench(&a),
        Command::Demo {
            diagrams,
            plots,
            data,
        } => demo(&diagrams, &plots, &data),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("{}", f.text);
            ExitCode::from(f.code)
        }
    }
}

/// Load and compile; print warnings to stderr.
fn load(path: &Path) -> Result<Program, Failure> {
    let compiled = diagram::load(path)?;
    if !compiled.warnings.0.is_empty() {
        eprintln!("{}", render(&compiled.warnings));
    }
    Ok(compiled.program)
}

/// Pot values after `--pots` files and `--set` overrides.
fn pot_values(
    program: &Program,
    args: &PotArgs,
    extra: &[PotAssignment],
) -> Result<Vec<f64>, Failure> {
    let mut assignments: Vec<PotAssignment> = extra.to_vec();
    for f in &args.pots {
        assignments.extend(diagram::load_pot_file(f)?);
    }
    for s in &args.set {
        assignments.push(diagram::parse_assignment(s).map_err(usage)?);
    }
    let overrides = diagram::resolve_overrides(program, &assignments).map_err(|d| Failure {
        code: 2,
        text: render(&d),
    })?;
    let values = program.pot_values(&overrides);
    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(usage(format!(
            "pot `{}` evaluates to {v} with these settings",
            program.pots[i].name
        )));
    }
    Ok(values)
}

fn check(path: &Path, pots: &PotArgs) -> Result<(), Failure> {
    let program = load(path)?;
    let values = pot_values(&program, pots, &[])?;
    Machine::new(&program, values)?;
    let n_loops = program.loops.len();
    out!(
        "{}: ok — {} blocks, {} states, {} pots, {} operations, {} algebraic loop{}",
        path.display(),
        program.blocks.len(),
        program.states.len(),
        program.pots.len(),
        program.ops.len(),
        n_loops,
        if n_loops == 1 { "" } else { "s" }
    );
    for lp in &program.loops {
        let names: Vec<String> = lp.members.iter().map(|&s| program.slot_name(s)).collect();
        let tears: Vec<String> = lp.tears.iter().map(|&s| program.slot_name(s)).collect();
        out!(
            "  loop [{}] torn at [{}], solved {}",
            names.join(", "),
            tears.join(", "),
            if lp.linear {
                "by a linear solve"
            } else {
                "by Newton iteration"
            }
        );
    }
    let channels: Vec<String> = program
        .channels
        .iter()
        .map(|c| format!("{} [{}]", c.name, c.unit))
        .collect();
    out!("  recorder: {}", channels.join(", "));
    Ok(())
}

fn settings(program: &Program, a: &RunArgs) -> Result<RunSettings, Failure> {
    let mut s = program.run;
    if let Some(v) = a.t_end {
        s.t_end = v;
    }
    if let Some(v) = a.dt {
        s.dt = v;
        if a.sample.is_none() && program.run.sample < v {
            s.sample = v;
        }
    }
    if let Some(v) = a.sample {
        s.sample = v;
    }
    s.validate()?;
    Ok(s)
}

fn machine_program(
    diagram: &Path,
    pots: &PotArgs,
    time_scale: f64,
) -> Result<
    (
        Program,
        seda::scale::ScaleReport,
        diagram::schema::DiagramFile,
    ),
    Failure,
> {
    let program = load(diagram)?;
    let values = pot_values(&program, pots, &[])?;
    let mut file = diagram::load_flat(diagram)?;
    for (k, spec) in file.pots.0.iter_mut() {
        if let Some(i) = program.pot_index(&k.value)
            && !program.pots[i].derived
        {
            spec.value.value.value = diagram::schema::Value::Number(values[i]);
        }
    }
    let (report, machine) =
        seda::scale::scale(&file, time_scale).map_err(|e| usage(e.to_string()))?;
    let compiled = diagram::compile_parsed(Path::new("<machine program>"), "", &machine)
        .map_err(|d| usage(d.to_string()))?;
    Ok((compiled.program, report, machine))
}

fn report_overloads(
    machine: &diagram::schema::DiagramFile,
    time_scale: f64,
) -> Result<(), Failure> {
    let (over, low) =
        seda::scale::overload_check(machine, time_scale, 5.0).map_err(|e| usage(e.to_string()))?;
    if over.is_empty() {
        out!("overload check: every amplifier stays within ±100 V");
    }
    for o in &over {
        out!(
            "OVERLOAD: amplifier `{}` leaves ±100 V at t = {:.4} s (real time), peak {:.1} V",
            o.block,
            o.first_time.unwrap_or(0.0),
            o.peak_volts
        );
    }
    for o in &low {
        eprintln!(
            "warning: amplifier `{}` never exceeds {:.2} V: it uses little of its range, which costs accuracy on a real machine",
            o.block, o.peak_volts
        );
    }
    Ok(())
}

fn draw(diagram: &Path, out: &Path) -> Result<(), Failure> {
    let program = load(diagram)?;
    let file = diagram::load_flat(diagram)?;
    let values = program.pot_values(&[]);
    let pot_value = |expr: &str| {
        let e = diagram::expr::Expr::parse(expr).ok()?;
        let r = e.resolve(&|n| program.pot_index(n)).ok()?;
        Some(r.eval(&values))
    };
    let svg = seda::plot::wiring_svg(&file, &pot_value);
    write_atomic(out, svg.as_bytes())
        .map_err(|e| usage(format!("cannot write {}: {e}", out.display())))?;
    out!("{} → {}", diagram.display(), out.display());
    Ok(())
}

fn scale_cmd(a: &ScaleArgs) -> Result<(), Failure> {
    let (program, report, machine) = machine_program(&a.diagram, &a.pots, a.time_scale)?;
    let title = diagram::load(&a.diagram)?.program.name;
    if let Some(out) = &a.out {
        let y = diagram::emit::to_yaml(
            &machine,
            &[format!(
                "Machine-unit program of {} (±100 V, computer time {} × real time), written by seda scale.",
                a.diagram.display(),
                a.time_scale
            )],
            &[],
        );
        write_atomic(out, y.as_bytes())
            .map_err(|e| usage(format!("cannot write {}: {e}", out.display())))?;
    }
    if let Some(sheet) = &a.sheet {
        write_atomic(
            sheet,
            seda::scale::sheet_markdown(&title, &report).as_bytes(),
        )
        .map_err(|e| usage(format!("cannot write {}: {e}", sheet.display())))?;
    }
    if let Some(plot) = &a.plot {
        let mut m = Machine::new(&program, program.pot_values(&[]))?;
        let x0 = m.initial_state();
        let trace = engine::simulate(&mut m, &x0, &program.run)?;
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
            })
            .collect();
        let chart = RecorderChart {
            title: format!("{title}: machine units"),
            subtitle: format!(
                "±100 V · computer time τ = {} t (the time axis is τ) · {} pots, {} sign reversers",
                a.time_scale,
                report.pots.len(),
                report.inverters
            ),
            lanes,
            solution_label: "amplifier output",
            record_label: "",
        };
        seda::plot::recorder_svg(&chart, plot).map_err(|e| usage(e.to_string()))?;
    }
    if a.json {
        out!("{}", serde_json::to_string_pretty(&report).expect("json"));
        return Ok(());
    }
    out!(
        "{}: {} pots, {} function generators, {} sign reversers, time scale {}",
        title,
        report.pots.len(),
        report.functions.len(),
        report.inverters,
        a.time_scale
    );
    for p in &report.pots {
        out!(
            "  {} {:<10} setting {:.4} gain {:>2}{}{}  ({}: {:+.5})",
            p.number,
            p.block,
            p.setting,
            p.gain,
            if p.inverter { " inv." } else { "" },
            if p.realisable { "" } else { "  CANNOT BE SET" },
            p.realises,
            p.coefficient
        );
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    report_overloads(&machine, a.time_scale)
}

fn run(a: &RunArgs) -> Result<(), Failure> {
    if a.machine_units || a.overload_check {
        let (program, report, machine) = machine_program(&a.diagram, &a.pots, a.time_scale)?;
        let mut m = Machine::new(&program, program.pot_values(&[]))?;
        let x0 = m.initial_state();
        let trace = engine::simulate(&mut m, &x0, &program.run)?;
        out!(
            "{} in machine units: {} RK4 steps in computer time (×{}), {} pots",
            program.name,
            trace.steps,
            a.time_scale,
            report.pots.len()
        );
        for c in trace.summary() {
            out!(
                "  {:<10} min {:>9.3} V  max {:>9.3} V",
                c.name,
                c.min,
                c.max
            );
        }
        if let Some(out) = &a.out {
            write_atomic(out, trace.to_csv().as_bytes())
                .map_err(|e| usage(format!("cannot write {}: {e}", out.display())))?;
        }
        if a.overload_check {
            report_overloads(&machine, a.time_scale)?;
        }
        return Ok(());
    }
    let program = load(&a.diagram)?;
    let values = pot_values(&program, &a.pots, &[])?;
    let run = settings(&program, a)?;
    let records: Vec<Record> = a
        .overlay
        .iter()
        .map(|p| Record::load(p))
        .collect::<Result<_, _>>()?;
    for r in &records {
        let matched: Vec<&String> = r
            .names
            .iter()
            .filter(|n| program.channels.iter().any(|c| &c.name == *n))
            .collect();
        if matched.is_empty() {
            return Err(usage(format!(
                "{}: no column is named like a recorder channel ({}); columns are {}",
                r.path.display(),
                program
                    .channels
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                r.names.join(", ")
            )));
        }
        for n in r.names.iter().filter(|n| !matched.contains(n)) {
            eprintln!(
                "warning: {}: column `{n}` is not a recorder channel of the diagram; not drawn",
                r.path.display()
            );
        }
    }
    let mut machine = Machine::new(&program, values)?;
    let x0 = machine.initial_state();
    let start = Instant::now();
    let mut trace = engine::simulate(&mut machine, &x0, &run)?;
    let wall = start.elapsed().as_secs_f64();
    if let Some(sigma) = a.noise {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(usage(format!(
                "--noise {sigma}: give a standard deviation >= 0"
            )));
        }
        trace.add_noise(sigma, a.seed);
    }
    if let Some(out) = &a.out {
        write_atomic(out, trace.to_csv().as_bytes())
            .map_err(|e| usage(format!("cannot write {}: {e}", out.display())))?;
    }
    if let Some(plot) = &a.plot {
        let lanes: Vec<Lane> = trace
            .names
            .iter()
            .enumerate()
            .map(|(i, name)| Lane {
                name,
                unit: &trace.units[i],
                solution: Some((&trace.t, &trace.values[i])),
                record: records
                    .iter()
                    .find_map(|r| r.column(name).map(|c| (r.t.as_slice(), c))),
                residual: false,
            })
            .collect();
        let chart = RecorderChart {
            title: a.title.clone().unwrap_or_else(|| program.name.clone()),
            subtitle: format!(
                "{} · RK4, dt = {} s, {} steps{}",
                a.diagram.display(),
                run.dt,
                trace.steps,
                describe_overrides(&a.pots)
            ),
            lanes,
            solution_label: &a.label,
            record_label: &a.overlay_label,
        };
        seda::plot::recorder_svg(&chart, plot).map_err(|e| usage(e.to_string()))?;
    }
    let summary = trace.summary();
    if a.json {
        let j = serde_json::json!({
            "diagram": a.diagram.display().to_string(),
            "name": program.name,
            "t_end": run.t_end,
            "dt": run.dt,
            "sample": run.sample,
            "steps": trace.steps,
            "samples": trace.t.len(),
            "wall_time_s": wall,
            "steps_per_s": trace.steps as f64 / wall.max(1e-12),
            "channels": summary,
        });
        out!("{}", serde_json::to_string_pretty(&j).expect("json"));
    } else {
        out!(
            "{}: {} RK4 steps of {} s in {:.3} s",
            program.name,
            trace.steps,
            run.dt,
            wall
        );
        for c in &summary {
            let period = c
                .period
                .map(|p| format!("{p:.4} s"))
                .unwrap_or_else(|| "—".into());
            out!(
                "  {:<10} min {:>12.5e}  max {:>12.5e}  final {:>12.5e} {:<4} period {period}",
                c.name,
                c.min,
                c.max,
                c.final_value,
                c.unit
            );
        }
    }
    Ok(())
}

fn pair(s: &str, what: &str) -> Result<(String, String), Failure> {
    let (a, b) = s
        .split_once('=')
        .ok_or_else(|| usage(format!("`{s}` is not {what}")))?;
    Ok((a.trim().to_string(), b.trim().to_string()))
}

fn selection(r: &RecordArgs) -> Result<seda::record::Selection, Failure> {
    use seda::record::From;
    let map = r
        .map
        .iter()
        .map(|m| pair(m, "CHANNEL=COLUMN (e.g. --map phi=roll_angle)"))
        .collect::<Result<_, _>>()?;
    let units = r
        .unit
        .iter()
        .map(|m| pair(m, "CHANNEL=UNIT (e.g. --unit phi=deg)"))
        .collect::<Result<_, _>>()?;
    let from = match r.from.as_deref() {
        None => None,
        Some("release") => Some(From::Release),
        Some(x) => Some(From::Time(x.parse().map_err(|_| {
            usage(format!("--from {x}: give a time in s or `release`"))
        })?)),
    };
    Ok(seda::record::Selection {
        map,
        units,
        from,
        to: r.to,
    })
}

fn fit(a: &FitArgs) -> Result<(), Failure> {
    use seda::fit::{FitOptions, default_tune, solution_at_records};
    let program = load(&a.diagram)?;
    let start = pot_values(&program, &a.pots, &[])?;
    let sel = selection(&a.rec)?;
    let wanted: Vec<String> = program.channels.iter().map(|c| c.name.clone()).collect();
    let required: Vec<String> = sel.map.iter().map(|(c, _)| c.clone()).collect();
    let mut records = Vec::new();
    for path in &a.records {
        let rec = Record::load(path)?;
        records.push(rec.select(&wanted, &required, &sel)?);
    }
    let mut bounds = Vec::new();
    for b in &a.bounds {
        let (name, range) = pair(b, "POT=LO:HI (e.g. --bound n_z=-1000:0)")?;
        let (lo, hi) = range
            .split_once(':')
            .and_then(|(l, h)| Some((l.trim().parse::<f64>().ok()?, h.trim().parse::<f64>().ok()?)))
            .ok_or_else(|| usage(format!("--bound {b}: give LO:HI as numbers")))?;
        bounds.push((name, lo, hi));
    }
    let tune = if a.tune.is_empty() {
        default_tune(&program)
    } else {
        a.tune.clone()
    };
    let options = FitOptions {
        tune,
        tune_initial: a.tune_initial,
        bounds,
        dt: a.dt,
        stages: if a.no_continuation {
            vec![1.0]
        } else {
            vec![0.3, 0.6, 1.0]
        },
        ..FitOptions::default()
    };
    let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} fitting {msg} [{elapsed}]")
                .expect("template"),
        );
        Some(b)
    } else {
        None
    };
    let mut progress = |evals: usize, cost: f64| {
        if let Some(b) = &bar {
            b.set_message(format!("{evals} runs, χ² = {:.4e}", 2.0 * cost));
            b.tick();
        }
    };
    let report =
        seda::fit::fit(&program, start, &records, &options, &mut progress).map_err(|e| {
            let code = if matches!(
                e,
                seda::fit::FitError::Engine(_) | seda::fit::FitError::Minimiser(_)
            ) {
                1
            } else {
                2
            };
            Failure {
                code,
                text: format!("error: {e}"),
            }
        })?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let dt = a.dt.unwrap_or(program.run.dt);
    if let Some(out) = &a.out {
        let mut y = format!(
            "# Fitted by seda fit {} to {}\n# chi2_reduced {:.4}, {} samples, {} iterations, converged: {}\n",
            a.diagram.display(),
            a.records
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            report.chi2_reduced,
            report.samples,
            report.iterations,
            report.converged
        );
        y.push_str(&format!(
            "source: \"seda fit {}\"\npots:\n",
            a.diagram.display()
        ));
        for i in 0..report.names.len() {
            y.push_str(&format!(
                "  {}: {{value: {:e}, description: \"fitted ± {:.3e} (start {})\"}}\n",
                report.names[i], report.values[i], report.stderr[i], report.start[i]
            ));
        }
        // Pots the fit held at values other than the diagram's (--set, --pots).
        let defaults = program.pot_values(&[]);
        for (i, pd) in program.pots.iter().enumerate() {
            if !pd.derived
                && !report.names.contains(&pd.name)
                && report.pot_values[i] != defaults[i]
            {
                y.push_str(&format!(
                    "  {}: {{value: {:e}, description: \"held during the fit\"}}\n",
                    pd.name, report.pot_values[i]
                ));
            }
        }
        for ic in &report.initial {
            y.push_str(&format!(
                "# record {} starts with {} = {:e}{}\n",
                ic.record + 1,
                ic.state,
                ic.value,
                ic.stderr
                    .map(|e| format!(" ± {e:.2e} (fitted)"))
                    .unwrap_or_default()
            ));
        }
        write_atomic(out, y.as_bytes())
            .map_err(|e| usage(format!("cannot write {}: {e}", out.display())))?;
    }
    if let Some(plot) = &a.plot {
        let sol = solution_at_records(&program, &report, &records, dt)?;
        let mut names = Vec::new();
        for (ri, rec) in records.iter().enumerate() {
            for ch in &rec.channels {
                let label = if records.len() == 1 {
                    ch.name.clone()
                } else {
                    format!("{}: {}", ri + 1, ch.name)
                };
                names.push((ri, ch, label));
            }
        }
        let listing: Vec<String> = records
            .iter()
            .enumerate()
            .map(|(i, r)| format!("{} = {} from {:.3} s", i + 1, r.path.display(), r.t0))
            .collect();
        let lanes: Vec<Lane> = names
            .iter()
            .map(|(ri, ch, label)| {
                let tc = program
                    .channels
                    .iter()
                    .position(|c| c.name == ch.name)
                    .expect("channel");
                Lane {
                    name: label,
                    unit: &program.channels[tc].unit,
                    solution: Some((&ch.t, &sol[*ri][tc])),
                    record: Some((&ch.t, &ch.v)),
                    residual: true,
                }
            })
            .collect();
        let chart = RecorderChart {
            title: format!("{}: fitted", program.name),
            subtitle: format!(
                "{} · tuned {} · χ²_red {:.3} · records {} (time from each record's start)",
                a.diagram.display(),
                report.names.join(", "),
                report.chi2_reduced,
                listing.join("; ")
            ),
            lanes,
            solution_label: "solution of the fitted equation of motion",
            record_label: "model test result",
        };
        seda::plot::recorder_svg(&chart, plot).map_err(|e| usage(e.to_string()))?;
    }
    if a.json {
        let pots: serde_json::Map<String, serde_json::Value> = report
            .names
            .iter()
            .zip(&report.values)
            .map(|(n, v)| (n.clone(), serde_json::json!(v)))
            .collect();
        let stderr: serde_json::Map<String, serde_json::Value> = report
            .names
            .iter()
            .zip(&report.stderr)
            .map(|(n, v)| (n.clone(), serde_json::json!(v)))
            .collect();
        let j = serde_json::json!({
            "pots": pots,
            "stderr": stderr,
            "start": report.start,
            "names": report.names,
            "correlation": report.correlation,
            "rms": report.channels.iter().map(|c| serde_json::json!({"record": a.records[c.record].display().to_string(), "channel": c.channel, "rms": c.rms, "noise": c.noise, "samples": c.samples})).collect::<Vec<_>>(),
            "noise": report.channels.iter().map(|c| c.noise).collect::<Vec<_>>(),
            "initial": report.initial,
            "chi2_reduced": report.chi2_reduced,
            "iterations": report.iterations,
            "evaluations": report.evaluations,
            "converged": report.converged,
            "reason": report.reason,
            "wall_time_s": report.wall_time_s,
            "warnings": report.warnings,
        });
        out!("{}", serde_json::to_string_pretty(&j).expect("json"));
    } else {
        out!(
            "{}: fitted {} pots to {} record(s), {} samples: {} iterations, {} runs of the diagram, {:.3} s, {}",
            program.name,
            report.names.len(),
            records.len(),
            report.samples,
            report.iterations,
            report.evaluations,
            report.wall_time_s,
            if report.converged {
                "converged"
            } else {
                "NOT converged"
            }
        );
        out!(
            "  {:<10} {:>14} {:>14} {:>12} {:>8}",
            "pot",
            "start",
            "fitted",
            "std. error",
            "rel."
        );
        for i in 0..report.names.len() {
            out!(
                "  {:<10} {:>14.6e} {:>14.6e} {:>12.3e} {:>7.2}%",
                report.names[i],
                report.start[i],
                report.values[i],
                report.stderr[i],
                100.0 * report.stderr[i] / report.values[i].abs().max(1e-300)
            );
        }
        if report.names.len() > 1 {
            out!("  correlation:");
            for (i, row) in report.correlation.iter().enumerate() {
                let cells: Vec<String> = row.iter().map(|c| format!("{c:+.3}")).collect();
                out!("    {:<10} {}", report.names[i], cells.join(" "));
            }
        }
        for c in &report.channels {
            out!(
                "  {} {:<8} rms {:.3e} against noise {:.3e} ({:.2}×)",
                a.records[c.record].display(),
                c.channel,
                c.rms,
                c.noise,
                c.rms / c.noise.max(1e-300)
            );
        }
        out!("  χ²_red = {:.4} ({})", report.chi2_reduced, report.reason);
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

fn decay(a: &DecayArgs) -> Result<(), Failure> {
    use seda::fit::decay::{DecayOptions, analyse};
    let rec = Record::load(&a.record)?;
    let sel = selection(&a.rec)?;
    let trimmed = rec.select(
        std::slice::from_ref(&a.channel),
        std::slice::from_ref(&a.channel),
        &sel,
    )?;
    let ch = &trimmed.channels[0];
    let unit_given = sel
        .units
        .iter()
        .find(|(c, _)| *c == a.channel)
        .map(|(_, u)| u.as_str());
    let angle = a.angle
        || matches!(unit_given, Some("deg" | "degree" | "degrees" | "rad"))
        || ["phi", "theta", "psi", "roll", "pitch"].contains(&a.channel.as_str());
    let unit = if angle {
        "rad"
    } else {
        unit_given
            .map(|u| if u == "mm" || u == "cm" { "m" } else { u })
            .unwrap_or("")
    };
    if let Some(c) = a.restoring
        && !(c.is_finite() && c > 0.0)
    {
        return Err(usage(format!(
            "--restoring {c}: give the restoring coefficient as a positive number (C in I x'' + … + C x = 0)"
        )));
    }
    let o = DecayOptions {
        cubic: a.cubic,
        restoring: a.restoring,
        angle,
    };
    let r = analyse(&a.channel, unit, &ch.t, &ch.v, ch.noise, &o).map_err(|e| Failure {
        code: 2,
        text: format!("error: {}: {e}", a.record.display()),
    })?;
    if let Some(plot) = &a.plot {
        let title = format!(
            "Decay of {} in {} (from t = {:.3} s)",
            a.channel,
            a.record.display(),
            trimmed.t0
        );
        seda::plot::decay_svg(&r, &title, plot).map_err(|e| usage(e.to_string()))?;
    }
    if a.json {
        out!("{}", serde_json::to_string_pretty(&r).expect("json"));
    } else {
        out!(
            "{} `{}` from t = {:.3} s: {} extremes above the noise (σ = {:.2e} {unit}), level {:.3e}, period {:.4} s (ω = {:.4} rad/s)",
            a.record.display(),
            a.channel,
            trimmed.t0,
            r.extremes.len(),
            r.noise,
            r.level,
            r.period,
            r.omega
        );
        out!(
            "  Δ = a x_m + b x_m²{}: a = {:.5e} ± {:.1e}, b = {:.5e} ± {:.1e} /{unit}{}",
            if r.cubic { " + c x_m³" } else { "" },
            r.a,
            r.a_stderr,
            r.b,
            r.b_stderr,
            if r.cubic {
                format!(", c = {:.4e} ± {:.1e} /{unit}²", r.c, r.c_stderr)
            } else {
                String::new()
            }
        );
        out!(
            "  per unit inertia (ITTC 3.3): α = {:.5} 1/s, β = {:.5} /{unit}, γ = {:.4e}",
            r.per_inertia.alpha,
            r.per_inertia.beta,
            r.per_inertia.gamma
        );
        if let Some(c) = &r.coefficients {
            out!(
                "  with C = {}: B1 = {:.4e}, B2 = {:.4e}, B3 = {:.4e} (Hallberg's n1 = {:.4e}, n2 = {:.4e}), I = C/ω² = {:.4e}",
                c.restoring,
                c.b1,
                c.b2,
                c.b3,
                c.n1,
                c.n2,
                c.inertia
            );
        }
        for e in &r.equivalent {
            out!(
                "  at amplitude {:.4e} {unit}: equivalent α_e = {:.5} 1/s, ζ_e = {:.5}{}",
                e.amplitude,
                e.alpha_e,
                e.zeta_e,
                e.bertin_n
                    .map(|n| format!(", Bertin's N = {n:.4} ({:.2}°)", e.amplitude.to_degrees()))
                    .unwrap_or_default()
            );
        }
        out!(
            "  half period against amplitude: {:+.3e} ± {:.1e} s per {unit}",
            r.period_slope,
            r.period_slope_stderr
        );
    }
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

fn diagnose(a: &DiagnoseArgs) -> Result<(), Failure> {
    use seda::diagnose::{DiagnoseOptions, diagnose as run_diagnosis};
    let program = load(&a.diagram)?;
    let mut file = diagram::load_flat(&a.diagram)?;
    // --pots / --set change the diagram's start values
    let values = pot_values(&program, &a.pots, &[])?;
    for (k, spec) in file.pots.0.iter_mut() {
        if let Some(i) = program.pot_index(&k.value)
            && !program.pots[i].derived
        {
            spec.value.value.value = diagram::schema::Value::Number(values[i]);
        }
    }
    let sel = selection(&a.rec)?;
    let wanted: Vec<String> = program.channels.iter().map(|c| c.name.clone()).collect();
    let required: Vec<String> = sel.map.iter().map(|(c, _)| c.clone()).collect();
    let mut records = Vec::new();
    for path in &a.records {
        records.push(Record::load(path)?.select(&wanted, &required, &sel)?);
    }
    let mut options = DiagnoseOptions {
        tune: a.tune.clone(),
        dt: a.dt,
        ..DiagnoseOptions::default()
    };
    if let Some(t) = a.threads {
        options.threads = t.max(1);
    }
    let quiet = a.json;
    let progress = move |m: &str| {
        if !quiet || std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            eprintln!("diagnose: {m}");
        }
    };
    let r = run_diagnosis(&file, &records, &options, &progress).map_err(|e| Failure {
        code: 2,
        text: format!("error: {e}"),
    })?;
    let names: Vec<String> = a.records.iter().map(|p| p.display().to_string()).collect();
    if let Some(out) = &a.out {
        let mut header = vec![
            format!(
                "Patched by seda diagnose from {} against {}.",
                a.diagram.display(),
                names.join(", ")
            ),
            "Every pot holds its fitted value; the blocks seda added are marked `seda diagnose:`."
                .to_string(),
        ];
        if r.nothing_missing {
            header.push(
                "Nothing was found missing: this is the diagram as given, with fitted pots.".into(),
            );
        }
        for f in r.findings.iter().filter(|f| f.accepted) {
            header.push(format!(
                "Added {} in the {} equation: ΔBIC {:+.1}.",
                f.physics, f.equation, f.delta_bic
            ));
        }
        let y = diagram::emit::to_yaml(&r.patched, &header, &r.notes);
        write_atomic(out, y.as_bytes())
            .map_err(|e| usage(format!("cannot write {}: {e}", out.display())))?;
    }
    if let Some(plot) = &a.plot {
        let dt = a.dt.unwrap_or(program.run.dt);
        let patched = diagram::compile_parsed(Path::new("<patched>"), "", &r.patched)
            .map_err(|d| usage(d.to_string()))?;
        let (Some(br), Some(fr)) = (&r.baseline_report, &r.final_report) else {
            return Err(usage("no fit to draw".into()));
        };
        let before = seda::fit::solution_at_records(&program, br, &records, dt)?;
        let after = seda::fit::solution_at_records(&patched.program, fr, &records, dt)?;
        // a record channel's index in the diagram as given and as patched
        // (records are selected by the diagram's channels, so both exist)
        let index = |p: &Program, name: &str| {
            p.channels
                .iter()
                .position(|c| c.name == name)
                .expect("channel")
        };
        let channel_pair = |name: &str| (index(&program, name), index(&patched.program, name));
        let mut labels = Vec::new();
        for (ri, rec) in records.iter().enumerate() {
            for ch in &rec.channels {
                for stage in ["before", "after"] {
                    let l = if records.len() == 1 {
                        format!("{} {stage}", ch.name)
                    } else {
                        format!("{}: {} {stage}", ri + 1, ch.name)
                    };
                    labels.push((ri, ch, stage, l));
                }
            }
        }
        let lanes: Vec<Lane> = labels
            .iter()
            .map(|(ri, ch, stage, l)| {
                let (tc, pc) = channel_pair(&ch.name);
                let sol = if *stage == "before" {
                    &before[*ri][tc]
                } else {
                    &after[*ri][pc]
                };
                Lane {
                    name: l,
                    unit: &program.channels[tc].unit,
                    solution: Some((&ch.t, sol)),
                    record: Some((&ch.t, &ch.v)),
                    residual: true,
                }
            })
            .collect();
        let found: Vec<String> = r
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
                r.baseline.chi2,
                r.final_fit.chi2,
                r.samples,
                names.join(", ")
            ),
            lanes,
            solution_label: "solution of the equation of motion",
            record_label: "model test result",
        };
        seda::plot::recorder_svg(&chart, plot).map_err(|e| usage(e.to_string()))?;
        // and the decay curves of records and models, beside it
        use seda::fit::decay::{DecayOptions, analyse};
        let o = DecayOptions {
            cubic: false,
            restoring: None,
            angle: false,
        };
        let mut reports = Vec::new();
        for (ri, rec) in records.iter().enumerate() {
            for ch in &rec.channels {
                let (tc, pc) = channel_pair(&ch.name);
                let Ok(rr) = analyse(&ch.name, "", &ch.t, &ch.v, ch.noise, &o) else {
                    continue;
                };
                let br = analyse(&ch.name, "", &ch.t, &before[ri][tc], ch.noise, &o).ok();
                let ar = analyse(&ch.name, "", &ch.t, &after[ri][pc], ch.noise, &o).ok();
                let t = if records.len() == 1 {
                    ch.name.clone()
                } else {
                    format!("record {}: {}", ri + 1, ch.name)
                };
                reports.push((t, rr, br, ar));
            }
        }
        let panels: Vec<seda::plot::DecayPanel> = reports
            .iter()
            .map(|(t, rr, br, ar)| seda::plot::DecayPanel {
                title: t.clone(),
                record: rr,
                before: br.as_ref(),
                after: ar.as_ref(),
            })
            .collect();
        if !panels.is_empty() {
            let stem = plot
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let dpath = plot.with_file_name(format!("{stem}_decay.svg"));
            seda::plot::decay_compare_svg(
                &format!("{}: decay curves", program.name),
                &panels,
                &dpath,
            )
            .map_err(|e| usage(e.to_string()))?;
        }
    }
    if a.json {
        let j = serde_json::json!({
            "noise": r.noise.iter().map(|c| serde_json::json!({"record": names[c.record], "channel": c.channel, "noise": c.noise})).collect::<Vec<_>>(),
            "baseline": r.baseline,
            "signatures": r.signatures,
            "findings": r.findings,
            "final": r.final_fit,
            "nothing_missing": r.nothing_missing,
            "fits": r.fits,
            "wall_time_s": r.wall_time_s,
        });
        out!("{}", serde_json::to_string_pretty(&j).expect("json"));
        return Ok(());
    }
    out!(
        "{} against {}: {} samples, {} fits in {:.1} s",
        program.name,
        names.join(", "),
        r.samples,
        r.fits,
        r.wall_time_s
    );
    out!(
        "The diagram as given, fitted (χ² {:.1}, BIC {:.1}):",
        r.baseline.chi2,
        r.baseline.bic
    );
    for c in &r.baseline.rms {
        out!(
            "  {} {:<8} RMS {:.3e} against noise {:.3e} ({:.2}×)",
            names[c.record],
            c.channel,
            c.rms,
            c.noise,
            c.rms / c.noise.max(1e-300)
        );
    }
    out!("Where the solution misses the records:");
    for s in &r.signatures {
        out!("  - {s}");
    }
    let accepted: Vec<_> = r.findings.iter().filter(|f| f.accepted).collect();
    if accepted.is_empty() {
        out!(
            "Nothing is missing: no candidate improves the fit beyond what its extra pots explain and also predicts the held-out halves better."
        );
    }
    for (k, f) in accepted.iter().enumerate() {
        out!(
            "Finding {}: {} in the {} equation",
            k + 1,
            f.physics,
            f.equation
        );
        out!("  {}", f.explanation);
        for (i, p) in f.pots.iter().enumerate() {
            if let (Some(v), Some(e)) = (f.values.get(i), f.stderr.get(i)) {
                out!("  {p} = {v:.5e} ± {e:.2e}");
            }
        }
        for (b, af) in f.rms_before.iter().zip(&f.rms_after) {
            out!(
                "  {} {:<8} RMS {:.3e} → {:.3e} (noise {:.3e})",
                names[b.record],
                b.channel,
                b.rms,
                af.rms,
                b.noise
            );
        }
        if let Some(v) = &f.validation {
            out!(
                "  evidence: ΔBIC {:+.1}; held-out second halves χ² {:.1} → {:.1}",
                f.delta_bic,
                v.chi2_without,
                v.chi2_with
            );
        }
    }
    out!("Other candidates:");
    for f in r.findings.iter().filter(|f| !f.accepted) {
        out!(
            "  {:<30} {:<6} round {}: {}",
            f.physics,
            f.equation,
            f.round,
            f.verdict
        );
    }
    out!(
        "Final: χ² {:.1}, BIC {:.1}",
        r.final_fit.chi2,
        r.final_fit.bic
    );
    Ok(())
}

fn describe_overrides(p: &PotArgs) -> String {
    let mut parts: Vec<String> = p
        .pots
        .iter()
        .map(|f| format!("pots {}", f.display()))
        .collect();
    parts.extend(p.set.iter().cloned());
    if parts.is_empty() {
        String::new()
    } else {
        format!(" · {}", parts.join(", "))
    }
}

fn bench(a: &BenchArgs) -> Result<(), Failure> {
    if let Some(hull) = &a.strip {
        return bench_strip(hull, a.repeats, a.json);
    }
    let program = load(&a.diagram)?;
    if a.fit {
        let r = seda::bench::fit_benchmark(&program).map_err(|e| Failure {
            code: 1,
            text: format!("error: {e}"),
        })?;
        if a.json {
            out!("{}", serde_json::to_string_pretty(&r).expect("json"));
        } else {
            out!("{}: {r}", a.diagram.display());
        }
        return Ok(());
    }
    let forcing: Vec<PotAssignment> = if a.free {
        Vec::new()
    } else {
        [("F_z", -10.0), ("F_t", -15.0), ("omega", 5.4)]
            .iter()
            .map(|(n, v)| PotAssignment {
                name: n.to_string(),
                value: *v,
                pos: None,
            })
            .collect()
    };
    let values = pot_values(&program, &a.pots, &forcing)?;
    let mut machine = Machine::new(&program, values)?;
    let concealed = ["test1.csv", "test2.csv"].map(|f| Path::new("tests/data/concealed").join(f));
    let r = seda::bench::suite(
        &a.diagram,
        &mut machine,
        a.steps,
        a.repeats,
        Path::new("diagrams/hallberg_simplified.yaml"),
        &concealed,
    )
    .map_err(|e| Failure {
        code: 1,
        text: format!("error: {e}"),
    })?;
    if a.json {
        out!("{}", serde_json::to_string_pretty(&r).expect("json"));
    } else {
        out!("{r}");
    }
    Ok(())
}

fn demo(diagrams: &Path, plots: &Path, data: &Path) -> Result<(), Failure> {
    let d = |f: &str| diagrams.join(f);
    let p = |f: &str| plots.join(f);
    let base = |diagram: PathBuf, pots: Vec<PathBuf>, plot: PathBuf| RunArgs {
        diagram,
        pots: PotArgs { pots, set: vec![] },
        t_end: None,
        dt: None,
        sample: None,
        out: None,
        plot: Some(plot),
        overlay: vec![],
        machine_units: false,
        time_scale: 5.0,
        overload_check: false,
        noise: None,
        seed: 1,
        title: None,
        label: "solution of the equation of motion".into(),
        overlay_label: "model test result".into(),
        json: false,
    };
    let mut runs = vec![
        base(
            d("hallberg_complete.yaml"),
            vec![],
            p("hallberg_complete_test1.svg"),
        ),
        base(
            d("hallberg_complete.yaml"),
            vec![d("pots/test2.yaml")],
            p("hallberg_complete_test2.svg"),
        ),
        base(
            d("hallberg_simplified.yaml"),
            vec![],
            p("hallberg_simplified_test1.svg"),
        ),
        base(
            d("damped_oscillator.yaml"),
            vec![],
            p("damped_oscillator.svg"),
        ),
        base(d("roll_decay.yaml"), vec![], p("roll_decay.svg")),
    ];
    // Hallberg's Figs. 15–19: each variant of Table 2 against line a.
    // Synthetic records of the demo go under target/ (named in the pictures).
    let scratch = PathBuf::from("target").join("seda-demo");
    let line_a = scratch.join("hallberg_waves_a.csv");
    let mut a = base(d("hallberg_waves.yaml"), vec![], p("hallberg_waves_a.svg"));
    a.out = Some(line_a.clone());
    a.label = "Table 2 line a".into();
    runs.insert(0, a);
    let variants = [
        ("b", "line b: linear hydrostatics (Fig. 15)"),
        ("c", "line c: no hydrostatic coupling (Fig. 16)"),
        ("d", "line d: hydrodynamic coupling (Fig. 17)"),
        ("e", "line e: non-linear damping (Fig. 18)"),
        ("f", "line f: surge phase (Fig. 19)"),
    ];
    for (line, label) in variants {
        let mut r = base(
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
        run(r)?;
        out!(
            "  → {}",
            r.plot
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        );
    }

    // Potentiometer fitting, as Hallberg did with tests 1 and 2: records of
    // the complete equation (with noise), fitted with the simplified one.
    let mut test_records = Vec::new();
    for (k, pots) in [vec![], vec![d("pots/test2.yaml")]].into_iter().enumerate() {
        let csv = scratch.join(format!("test{}.csv", k + 1));
        let mut r = base(
            d("hallberg_complete.yaml"),
            pots,
            scratch.join("unused.svg"),
        );
        r.plot = None;
        r.out = Some(csv.clone());
        r.t_end = Some(8.0);
        r.sample = Some(0.02);
        r.noise = Some(1e-4);
        r.seed = 11 + k as u64;
        run(&r)?;
        test_records.push(csv);
    }
    let fit_args = |diagram: PathBuf,
                    records: Vec<PathBuf>,
                    tune: &[&str],
                    set: Vec<String>,
                    rec: RecordArgs,
                    plot: PathBuf| FitArgs {
        diagram,
        records,
        tune: tune.iter().map(|s| s.to_string()).collect(),
        tune_initial: true,
        bounds: vec![],
        pots: PotArgs { pots: vec![], set },
        rec,
        dt: None,
        no_continuation: false,
        out: None,
        plot: Some(plot),
        json: false,
    };
    let kvlcc2 = data.join("kvlcc2/model_test_21337.csv");
    let release = || RecordArgs {
        from: Some("release".into()),
        ..RecordArgs::default()
    };
    let fits = [
        fit_args(
            d("hallberg_simplified.yaml"),
            test_records.clone(),
            &["a_z", "n_z", "a_t", "n_t"],
            vec![],
            RecordArgs::default(),
            p("fit_hallberg_simplified.svg"),
        ),
        fit_args(
            d("roll_decay.yaml"),
            vec![kvlcc2.clone()],
            &["alpha", "omega0"],
            vec!["beta=0".into()],
            release(),
            p("fit_kvlcc2_linear.svg"),
        ),
        fit_args(
            d("roll_decay.yaml"),
            vec![kvlcc2.clone()],
            &["alpha", "beta", "omega0"],
            vec![],
            release(),
            p("fit_kvlcc2_quadratic.svg"),
        ),
    ];
    for f in &fits {
        fit(f)?;
        out!(
            "  → {}",
            f.plot
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        );
    }
    let decay_plot = p("decay_kvlcc2.svg");
    decay(&DecayArgs {
        record: kvlcc2.clone(),
        channel: "phi".into(),
        rec: release(),
        cubic: false,
        restoring: None,
        angle: true,
        plot: Some(decay_plot.clone()),
        json: false,
    })?;
    out!("  → {}", decay_plot.display());

    // Missing physics: a concealed effect, Hallberg's own story, and KVLCC2.
    let diag = |diagram: PathBuf,
                records: Vec<PathBuf>,
                rec: RecordArgs,
                dt: f64,
                plot: PathBuf,
                out: Option<PathBuf>| DiagnoseArgs {
        diagram,
        records,
        tune: vec![],
        pots: PotArgs::default(),
        rec,
        dt: Some(dt),
        threads: None,
        out,
        plot: Some(plot),
        json: false,
    };
    let concealed = data.join("concealed");
    let diagnoses = [
        diag(
            d("hallberg_simplified.yaml"),
            vec![concealed.join("test1.csv"), concealed.join("test2.csv")],
            RecordArgs::default(),
            0.005,
            p("diagnose_concealed.svg"),
            None,
        ),
        diag(
            d("hallberg_simplified.yaml"),
            test_records.clone(),
            RecordArgs::default(),
            0.005,
            p("diagnose_hallberg.svg"),
            None,
        ),
        diag(
            d("roll_decay.yaml"),
            vec![kvlcc2.clone()],
            release(),
            0.01,
            p("diagnose_kvlcc2.svg"),
            None,
        ),
    ];
    for a in &diagnoses {
        diagnose(a)?;
        out!(
            "  → {}",
            a.plot
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        );
    }
    // The analog machine: scaling, the pot-setting sheet, the wiring diagram.
    scale_cmd(&ScaleArgs {
        diagram: d("hallberg_complete.yaml"),
        pots: PotArgs::default(),
        time_scale: 5.0,
        plot: Some(p("hallberg_scaled.svg")),
        sheet: Some(p("hallberg_pots.md")),
        out: None,
        json: false,
    })?;
    out!(
        "  → {} and {}",
        p("hallberg_scaled.svg").display(),
        p("hallberg_pots.md").display()
    );
    for f in ["hallberg_complete", "hallberg_simplified", "roll_decay"] {
        draw(&d(&format!("{f}.yaml")), &p(&format!("wiring_{f}.svg")))?;
    }
    // Strip theory: the Davidson-A at Beukelman's speeds, the Canada model
    // with Hallberg's and Motora's coefficients (REFERENCE §1) marked at
    // the natural frequency, as in Hallberg's Figs. 11–14.
    let hallberg: [(&str, &[(&str, f64)]); 3] = [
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
        use seda::strip::theory::{Heading, StripModel};
        let mut hull = load_hull(&d(&format!("hulls/{hull_file}")))?;
        hull.speed = froude * (hull.g * hull.lpp).sqrt();
        let model = StripModel::from_hull(&hull);
        let hydro = hull.hydrostatics();
        let t = (hull.lpp / hull.g).sqrt();
        let omegas: Vec<f64> = (0..=80)
            .filter_map(|i| model.wave_frequency((0.6 + 0.1 * i as f64) / t, Heading::Head))
            .collect();
        let results = model.sweep(&omegas, Heading::Head);
        let fit_marks: Vec<seda::strip::report::FitMark> = if marks {
            hallberg
                .iter()
                .map(|(label, pots)| {
                    let pots: Vec<(String, f64)> =
                        pots.iter().map(|(n, v)| (n.to_string(), *v)).collect();
                    seda::strip::report::FitMark::from_pots(label, &pots, Some(5.4), &model)
                        .map_err(usage)
                })
                .collect::<Result<_, _>>()?
        } else {
            Vec::new()
        };
        seda::strip::report::coefficient_plot(
            &hull,
            &model,
            hydro.volume,
            Heading::Head,
            &results,
            &fit_marks,
            &p(out_file),
        )
        .map_err(|e| usage(e.to_string()))?;
        out!(
            "strip theory, {} at Fn {froude}: → {}",
            hull.name,
            p(out_file).display()
        );
    }
    section(&SectionArgs {
        lewis: true,
        beam: Some(0.54),
        draft: Some(0.226),
        area_coefficient: Some(0.95),
        half_breadth: None,
        coefficients: Vec::new(),
        omega: Vec::new(),
        sweep: Some("0.5:15:0.25".into()),
        rho: 1000.0,
        g: 9.80665,
        json: false,
        plot: Some(p("section_lewis_canada_midship.svg")),
        sway_roll: true,
        quiet: true,
    })?;
    let _ = std::fs::remove_dir_all(&scratch);
    Ok(())
}

/// Frequencies from --omega and --sweep FROM:TO:STEP.
fn frequencies(omega: &[f64], sweep: &Option<String>) -> Result<Vec<f64>, Failure> {
    let mut out: Vec<f64> = omega.to_vec();
    if let Some(sw) = sweep {
        let parts: Vec<&str> = sw.split(':').collect();
        let nums: Option<Vec<f64>> = parts.iter().map(|p| p.trim().parse::<f64>().ok()).collect();
        let Some(n) = nums.filter(|n| n.len() == 3) else {
            return Err(usage(format!(
                "--sweep `{sw}`: expected FROM:TO:STEP, e.g. 1:15:0.25"
            )));
        };
        let (a, b, h) = (n[0], n[1], n[2]);
        if !(a > 0.0 && b >= a && h > 0.0 && (b - a) / h <= 100_000.0) {
            return Err(usage(format!(
                "--sweep `{sw}`: needs 0 < FROM ≤ TO and STEP > 0 (at most 100000 frequencies)"
            )));
        }
        let n = ((b - a) / h + 1e-9).floor() as usize;
        out.extend((0..=n).map(|i| a + h * i as f64));
    }
    if out.is_empty() {
        return Err(usage(
            "give a frequency: --omega W or --sweep FROM:TO:STEP".into(),
        ));
    }
    if let Some(w) = out.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
        return Err(usage(format!(
            "frequency {w} rad/s: frequencies must be positive"
        )));
    }
    Ok(out)
}

fn load_hull(path: &Path) -> Result<seda::strip::hull::Hull, Failure> {
    let hull = seda::strip::hullfile::load_hull(path).map_err(|d| Failure {
        code: 2,
        text: render(&d),
    })?;
    if !hull.warnings.is_empty() {
        eprintln!("{}", render(&Diagnostics(hull.warnings.clone())));
    }
    Ok(hull)
}

fn strip(a: &StripArgs) -> Result<(), Failure> {
    use seda::strip::report::{self as rep, KP};
    use seda::strip::theory::{Heading, StripModel};
    let mut hull = load_hull(&a.hull)?;
    if let Some(v) = a.speed {
        if !(v.is_finite() && v >= 0.0) {
            return Err(usage(format!("--speed {v}: a speed in m/s, ≥ 0")));
        }
        hull.speed = v;
    }
    if let Some(f) = a.froude {
        if !(f.is_finite() && f >= 0.0) {
            return Err(usage(format!("--fn {f}: a Froude number ≥ 0")));
        }
        hull.speed = f * (hull.g * hull.lpp).sqrt();
    }
    let heading = match a.heading.as_str() {
        "head" => Heading::Head,
        "following" => Heading::Following,
        h => {
            return Err(usage(format!(
                "--heading `{h}`: head or following (heave and pitch only; oblique seas need sway, roll and yaw)"
            )));
        }
    };
    let model = StripModel::from_hull(&hull);
    let mut omegas = frequencies(&a.omega, &a.sweep)?;
    if a.encounter {
        let mut w = Vec::new();
        for we in &omegas {
            match model.wave_frequency(*we, heading) {
                Some(x) => w.push(x),
                None => {
                    return Err(usage(format!(
                        "no {} wave has encounter frequency {we} rad/s at V = {:.3} m/s",
                        heading.name(),
                        hull.speed
                    )));
                }
            }
        }
        omegas = w;
    }
    if a.emit_pots.is_some() && omegas.len() != 1 {
        return Err(usage(format!(
            "--emit-pots needs one frequency (--omega W), not {}",
            omegas.len()
        )));
    }
    let hydro = hull.hydrostatics();
    let results = model.sweep(&omegas, heading);
    let nonlinear = if a.nonlinear || a.emit_pots.is_some() {
        let opts = seda::strip::nonlinear::NonlinearOptions::for_hull(&hull);
        Some(seda::strip::nonlinear::fit(&hull, &opts).map_err(|e| {
            usage(format!(
                "{}: non-linear hydrostatics: {e}",
                a.hull.display()
            ))
        })?)
    } else {
        None
    };
    // units
    let mut units = a.units.clone();
    let mut diagram_names: Vec<String> = Vec::new();
    if let Some(d) = &a.for_diagram {
        let program = load(d)?;
        diagram_names = program
            .pots
            .iter()
            .filter(|p| !p.derived)
            .map(|p| p.name.clone())
            .collect();
        if units.is_none() {
            let kp = program
                .pots
                .iter()
                .any(|p| p.unit.as_deref().is_some_and(|u| u.contains("kp")));
            units = Some(if kp { "kp" } else { "si" }.into());
        }
    }
    let units = units.unwrap_or_else(|| "si".into());
    let factor = match units.as_str() {
        "si" => 1.0,
        "kp" => KP,
        u => return Err(usage(format!("--units `{u}`: si or kp"))),
    };
    if let (Some(file), Some(d)) = (&a.emit_pots, &a.for_diagram) {
        let r = &results[0];
        let (settings, left) = rep::pot_settings(
            &diagram_names,
            &model,
            r,
            nonlinear.as_ref(),
            a.wave_amplitude,
            factor,
        );
        if settings.is_empty() {
            return Err(usage(format!(
                "{}: none of its pots ({}) is one seda's strip back end can set (Hallberg's names: a_z, n_z, b_z, p_z, q_z1, …)",
                d.display(),
                diagram_names.join(", ")
            )));
        }
        let text = rep::pot_file(
            &hull,
            heading,
            r,
            &settings,
            &left,
            &d.display().to_string(),
        );
        write_atomic(file, text.as_bytes())
            .map_err(|e| usage(format!("cannot write {}: {e}", file.display())))?;
        eprintln!(
            "{} pots for {} → {}{}",
            settings.len(),
            d.display(),
            file.display(),
            if left.is_empty() {
                String::new()
            } else {
                format!(" (left as they are: {})", left.join(", "))
            }
        );
    }
    if let Some(plot) = &a.plot {
        let marks = fit_marks(&a.mark, a.mark_omega, &model)?;
        rep::coefficient_plot(&hull, &model, hydro.volume, heading, &results, &marks, plot)
            .map_err(|e| usage(e.to_string()))?;
        eprintln!("coefficients → {}", plot.display());
    }
    if a.json {
        let j = serde_json::json!({
            "hull": hull.name,
            "file": a.hull.display().to_string(),
            "conventions": rep::CONVENTIONS,
            "speed_m_s": hull.speed,
            "froude_number": hull.froude_number(),
            "heading": heading.name(),
            "mass_kg": model.mass,
            "iyy_kg_m2": model.inertia,
            "hydrostatics": rep::hydrostatics_json(&hull, &hydro),
            "nonlinear_hydrostatics": nonlinear.as_ref().map(rep::nonlinear_json),
            "frequencies": results.iter().map(|r| rep::frequency_json(&model, hydro.volume, r)).collect::<Vec<_>>(),
            "warnings": hull.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        });
        out!("{}", serde_json::to_string_pretty(&j).expect("json"));
    } else {
        out!(
            "{}",
            rep::text_table(&hull, &hydro, heading, &results, factor, nonlinear.as_ref())
        );
    }
    Ok(())
}

/// Coefficients of a Hallberg-diagram fit (`seda fit --json`) as strip
/// coefficients at a frequency, for marking on the plot.
fn fit_marks(
    files: &[PathBuf],
    omega: Option<f64>,
    model: &seda::strip::theory::StripModel,
) -> Result<Vec<seda::strip::report::FitMark>, Failure> {
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(f)
            .map_err(|e| usage(format!("cannot read {}: {e}", f.display())))?;
        let j: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
            usage(format!(
                "{}:{}:{}: not JSON ({e}); give the output of `seda fit --json`",
                f.display(),
                e.line(),
                e.column()
            ))
        })?;
        let Some(pots) = j.get("pots").and_then(|p| p.as_object()) else {
            return Err(usage(format!(
                "{}: no \"pots\" object; give the output of `seda fit --json`",
                f.display()
            )));
        };
        let pots: Vec<(String, f64)> = pots
            .iter()
            .filter_map(|(k, v)| v.as_f64().map(|v| (k.clone(), v)))
            .collect();
        let mark = seda::strip::report::FitMark::from_pots(
            &f.file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default(),
            &pots,
            omega,
            model,
        )
        .map_err(|e| usage(format!("{}: {e}", f.display())))?;
        out.push(mark);
    }
    Ok(out)
}

fn section(a: &SectionArgs) -> Result<(), Failure> {
    use seda::strip::multipole::{HeaveSolver, added_mass_infinite_frequency};
    use seda::strip::section::Mapping;
    let map = if a.lewis {
        let (Some(b), Some(t), Some(s)) = (a.beam, a.draft, a.area_coefficient) else {
            return Err(usage(
                "--lewis needs --beam B --draft T --area-coefficient σ".into(),
            ));
        };
        Mapping::lewis(b, t, s).map_err(|e| usage(e.to_string()))?
    } else if let Some(h) = a.half_breadth {
        Mapping::from_coefficients(h, &a.coefficients).map_err(|e| usage(e.to_string()))?
    } else {
        return Err(usage(
            "give a section: --lewis --beam B --draft T --area-coefficient σ, or --half-breadth Y --coefficients a1,a3,…".into(),
        ));
    };
    if !map.is_regular() {
        return Err(usage(format!(
            "the mapping (M = {:.5} m, a = {:?}) has loops or crosses the centre plane: it is not a ship section",
            map.m, map.a
        )));
    }
    if !(a.rho > 0.0 && a.g > 0.0) {
        return Err(usage("--rho and --g must be positive".into()));
    }
    let omegas = frequencies(&a.omega, &a.sweep)?;
    let solver = HeaveSolver::for_mapping(&map);
    let b2 = map.half_breadth();
    let norm = a.rho * std::f64::consts::PI * b2 * b2 / 2.0;
    let inf = added_mass_infinite_frequency(&map, a.rho);
    let rows: Vec<_> = omegas
        .iter()
        .map(|&w| solver.solve(w, a.rho, a.g))
        .collect();
    let sway_roll: Vec<seda::strip::multipole::SwayRollCoefficients> = if a.sway_roll {
        let s = seda::strip::multipole::SwayRollSolver::for_mapping(&map);
        omegas.iter().map(|&w| s.solve(w, a.rho, a.g)).collect()
    } else {
        Vec::new()
    };
    let limit = seda::strip::theory::SECTION_CHECK_LIMIT;
    if let Some(plot) = &a.plot {
        let xs: Vec<f64> = rows.iter().map(|r| r.omega * r.omega * b2 / a.g).collect();
        let panel =
            |title: &str,
             y: &str,
             f: &dyn Fn(&seda::strip::multipole::SectionCoefficients) -> f64| {
                seda::plot::CoefficientPanel {
                    title: title.into(),
                    y_label: y.into(),
                    points: xs.iter().zip(&rows).map(|(x, r)| (*x, f(r))).collect(),
                    marks: Vec::new(),
                }
            };
        let mut panels = vec![
            panel("heave added mass", "m′ / (ρπ(B/2)²/2)", &|r| {
                r.added_mass / norm
            }),
            panel("heave damping", "N′ / (ρπ(B/2)²/2 ω)", &|r| {
                r.damping / (norm * r.omega)
            }),
            panel("heave: radiated wave amplitude", "Ā", &|r| r.wave_ratio),
        ];
        let sr_panel =
            |title: &str,
             y: &str,
             f: &dyn Fn(&seda::strip::multipole::SwayRollCoefficients) -> f64| {
                seda::plot::CoefficientPanel {
                    title: title.into(),
                    y_label: y.into(),
                    points: xs.iter().zip(&sway_roll).map(|(x, r)| (*x, f(r))).collect(),
                    marks: Vec::new(),
                }
            };
        if a.sway_roll {
            let n4 = norm * b2 * b2;
            panels.push(sr_panel("sway added mass", "m22 / (ρπ(B/2)²/2)", &|r| {
                r.added_mass[0][0] / norm
            }));
            panels.push(sr_panel("sway damping", "N22 / (ρπ(B/2)²/2 ω)", &|r| {
                r.damping[0][0] / (norm * r.omega)
            }));
            panels.push(sr_panel(
                "sway–roll coupling",
                "m24 / (ρπ(B/2)³/2)",
                &|r| r.added_mass[0][1] / (norm * b2),
            ));
            panels.push(sr_panel(
                "roll added inertia",
                "m44 / (ρπ(B/2)⁴/2)",
                &|r| r.added_mass[1][1] / n4,
            ));
            panels.push(sr_panel(
                "roll damping (wave part)",
                "N44 / (ρπ(B/2)⁴/2 ω)",
                &|r| r.damping[1][1] / (n4 * r.omega),
            ));
            panels.push(sr_panel(
                "sway–roll damping",
                "N24 / (ρπ(B/2)³/2 ω)",
                &|r| r.damping[0][1] / (norm * b2 * r.omega),
            ));
        }
        seda::plot::coefficients_svg(
            "Section coefficients (Ursell–Tasai multipoles)",
            &format!(
                "B = {:.4} m, T = {:.4} m, σ = {:.4}; M = {:.5} m, a = {:?}; infinite-frequency m′ = {:.4} ρπ(B/2)²/2",
                2.0 * b2,
                map.draught(),
                map.area_coefficient(),
                map.m,
                map.a,
                inf / norm
            ),
            "ξ = ω² (B/2) / g",
            &panels,
            3,
            plot,
        )
        .map_err(|e| usage(e.to_string()))?;
        eprintln!("section coefficients → {}", plot.display());
    }
    if a.quiet {
        return Ok(());
    }
    if a.json {
        let j = serde_json::json!({
            "conventions": "heave; m′ (kg/m), N′ (N s/m²) per unit length of both sides, F = −m′z̈ − N′ż; C = m′/(ρπ(B/2)²/2), N̄ = N′/(ρπ(B/2)²/2·ω); Ā = radiated wave amplitude per heave amplitude; xi = ω²(B/2)/g",
            "beam": 2.0 * b2, "draught": map.draught(), "area_coefficient": map.area_coefficient(),
            "mapping": {"M": map.m, "a": map.a},
            "added_mass_infinite_frequency": inf,
            "frequencies": rows.iter().map(|r| serde_json::json!({
                "omega": r.omega, "xi": r.omega * r.omega * b2 / a.g,
                "added_mass": r.added_mass, "damping": r.damping,
                "added_mass_coefficient": r.added_mass / norm,
                "damping_coefficient": r.damping / (norm * r.omega),
                "wave_ratio": r.wave_ratio,
                "energy_check": r.energy_error, "body_condition_residual": r.residual,
                "warning": (r.energy_error.max(r.residual) > limit).then_some("the multipole solution does not satisfy its checks here: do not trust these values"),
            })).collect::<Vec<_>>(),
            "sway_roll": a.sway_roll.then(|| sway_roll.iter().map(|r| serde_json::json!({
                "omega": r.omega,
                "conventions": "sway y (m), roll about the waterline at the centre plane (rad, right-handed about x, x forward, z up); F_i = −m_ij ẍ_j − N_ij ẋ_j per unit length",
                "m22": r.added_mass[0][0], "m24": r.added_mass[0][1], "m42": r.added_mass[1][0], "m44": r.added_mass[1][1],
                "N22": r.damping[0][0], "N24": r.damping[0][1], "N42": r.damping[1][0], "N44": r.damping[1][1],
                "wave_ratio_sway": r.wave_ratio[0], "wave_ratio_roll_per_rad": r.wave_ratio[1],
                "energy_check": r.energy_error, "body_condition_residual": r.residual,
                "warning": (r.energy_error.max(r.residual) > limit).then_some("the multipole solution does not satisfy its checks here: do not trust these values"),
            })).collect::<Vec<_>>()),
        });
        out!("{}", serde_json::to_string_pretty(&j).expect("json"));
    } else {
        out!(
            "section: B {:.4} m, T {:.4} m, σ {:.4}, M {:.5} m, a {:?}; m′∞ = {:.4} kg/m",
            2.0 * b2,
            map.draught(),
            map.area_coefficient(),
            map.m,
            map.a,
            inf
        );
        out!(
            "{:>9} {:>8} {:>12} {:>12} {:>8} {:>8} {:>8} {:>9}",
            "ω rad/s",
            "ξ",
            "m′ kg/m",
            "N′ Ns/m²",
            "C",
            "N̄",
            "Ā",
            "check"
        );
        for r in &rows {
            out!(
                "{:>9.4} {:>8.4} {:>12.5e} {:>12.5e} {:>8.4} {:>8.4} {:>8.4} {:>9.1e}{}",
                r.omega,
                r.omega * r.omega * b2 / a.g,
                r.added_mass,
                r.damping,
                r.added_mass / norm,
                r.damping / (norm * r.omega),
                r.wave_ratio,
                r.energy_error.max(r.residual),
                if r.energy_error.max(r.residual) > limit {
                    "  UNRELIABLE"
                } else {
                    ""
                }
            );
        }
        if a.sway_roll {
            out!("sway and roll (roll about the waterline at the centre plane):");
            out!(
                "{:>9} {:>11} {:>11} {:>11} {:>11} {:>11} {:>11} {:>9}",
                "ω rad/s",
                "m22 kg/m",
                "N22",
                "m24 kg",
                "N24",
                "m44 kg m",
                "N44",
                "check"
            );
            for r in &sway_roll {
                let c = r.energy_error.max(r.residual);
                out!(
                    "{:>9.4} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>9.1e}{}",
                    r.omega,
                    r.added_mass[0][0],
                    r.damping[0][0],
                    r.added_mass[0][1],
                    r.damping[0][1],
                    r.added_mass[1][1],
                    r.damping[1][1],
                    c,
                    if c > limit { "  UNRELIABLE" } else { "" }
                );
            }
        }
    }
    Ok(())
}

fn bench_strip(path: &Path, repeats: usize, json: bool) -> Result<(), Failure> {
    use seda::strip::theory::{Heading, StripModel};
    let hull = load_hull(path)?;
    let omegas: Vec<f64> = (0..100).map(|i| 1.0 + 14.0 * i as f64 / 99.0).collect();
    let mut best = f64::INFINITY;
    let mut sections = 0;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let model = StripModel::from_hull(&hull);
        let r = model.sweep(&omegas, Heading::Head);
        let dt = t.elapsed().as_secs_f64();
        sections = model.strips.iter().filter(|s| s.mapping.is_some()).count();
        assert_eq!(r.len(), omegas.len());
        best = best.min(dt);
    }
    if json {
        out!(
            "{}",
            serde_json::json!({"hull": hull.name, "stations": hull.stations.len(), "mapped_sections": sections, "frequencies": omegas.len(), "best_wall_time_s": best, "threads": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)})
        );
    } else {
        out!(
            "strip theory, {} ({} stations, {} mapped sections) × {} frequencies, heave and pitch coefficients, wave forces and RAOs: {:.3} s (best of {}), {} threads",
            hull.name,
            hull.stations.len(),
            sections,
            omegas.len(),
            best,
            repeats.max(1),
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        );
    }
    Ok(())
}

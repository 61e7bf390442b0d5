//! The table, record-playback and limiter blocks against known solutions,
//! in single runs and batched lanes; their validation; `seda scale` with
//! every coefficient settable.

use crate::common::tmp;
use seda::engine::{Batch, Machine, Program, Trace, simulate, simulate_batch};
use std::path::{Path, PathBuf};

/// Write `text` as `name` in a fresh directory, with `files` beside it.
fn write_dir(name: &str, text: &str, files: &[(&str, &str)]) -> PathBuf {
    let p = tmp(name);
    let dir = p.parent().unwrap();
    for (f, t) in files {
        std::fs::write(dir.join(f), t).unwrap();
    }
    std::fs::write(&p, text).unwrap();
    p
}

fn load(p: &Path) -> Program {
    match seda::diagram::load(p) {
        Ok(c) => c.program,
        Err(e) => panic!("{}: {e}", p.display()),
    }
}

fn run(p: &Program) -> Trace {
    let mut m = Machine::new(p, p.pot_values(&[])).unwrap();
    let x0 = m.initial_state();
    simulate(&mut m, &x0, &p.run).unwrap()
}

fn worst(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// x'' = −x − q·g(x) with g = x² from the square generator or a table.
fn quadratic_restoring(g: &str) -> String {
    format!(
        "run: {{t_end: 10, dt: 0.001, sample: 0.01}}
pots:
  q: 0.8
blocks:
  - {{id: xd, kind: integrator, input: xdd}}
  - {{id: x, kind: integrator, input: xd, initial: 0.4}}
  - {g}
  - {{id: Q, kind: pot, input: g, pot: q}}
  - {{id: xdd, kind: summer, inputs: [-x, -Q]}}
recorder:
  - {{signal: x}}
  - {{signal: g}}
"
    )
}

fn square_points(h: f64) -> String {
    let n = (1.0 / h).round() as i64;
    (-n..=n)
        .map(|i| {
            let x = i as f64 * h;
            format!("[{x}, {}]", x * x)
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[test]
fn a_table_of_x_squared_reproduces_the_square_generator() {
    let reference = run(&load(&write_dir(
        "sq.yaml",
        &quadratic_restoring("{id: g, kind: function, fn: square, input: x}"),
        &[],
    )));
    let x_ref = reference.channel("x").unwrap();
    // Linear interpolation with step h errs by at most h²/4 on x² (its
    // second derivative is 2): with h = 0.01 the restoring force is off
    // by ≤ q·2.5e-5 and the motion by a few times that.
    let h = 0.01;
    let lin = run(&load(&write_dir(
        "lin.yaml",
        &quadratic_restoring(&format!(
            "{{id: g, kind: table, input: x, points: [{}]}}",
            square_points(h)
        )),
        &[],
    )));
    let (gl, xl) = (lin.channel("g").unwrap(), lin.channel("x").unwrap());
    for (x, g) in xl.iter().zip(gl) {
        assert!(*g >= x * x && g - x * x <= h * h / 4.0 + 1e-15, "{x} {g}");
    }
    let e_lin = worst(xl, x_ref);
    eprintln!("x² table: linear within {e_lin:e}");
    assert!(e_lin < 10.0 * 0.8 * h * h / 4.0, "linear: {e_lin:e}");
    // The natural cubic spline through points of x² is exact inside but
    // for its end conditions, whose error decays away from the ends (the
    // motion stays 0.6 from them): far smaller than the linear table's.
    let cub = run(&load(&write_dir(
        "cub.yaml",
        &quadratic_restoring(&format!(
            "{{id: g, kind: table, input: x, interpolation: cubic, points: [{}]}}",
            square_points(0.05)
        )),
        &[],
    )));
    let e_cub = worst(cub.channel("x").unwrap(), x_ref);
    eprintln!("x² table: cubic within {e_cub:e}");
    assert!(e_cub < 1e-9, "cubic: {e_cub:e}");
}

/// The bilinear spring F = −k(x)·x with k = 2 for x > 0 and 1 below,
/// released from x0 at rest: a half cosine at ω₁ = √2 on the stiff side, a
/// half sine at ω₂ = 1 on the soft side.
fn bilinear(x0: f64, t: f64) -> f64 {
    let (w1, w2) = (2f64.sqrt(), 1.0);
    let (q1, h2) = (std::f64::consts::FRAC_PI_2 / w1, std::f64::consts::PI / w2);
    let period = 2.0 * q1 + h2;
    let s = t % period;
    let v = x0 * w1; // speed through zero
    if s < q1 {
        x0 * (w1 * s).cos()
    } else if s < q1 + h2 {
        -(v / w2) * (w2 * (s - q1)).sin()
    } else {
        x0 * (w1 * (s - q1 - h2 - q1)).cos()
    }
}

#[test]
fn linear_interpolation_is_exact_on_a_piecewise_linear_law() {
    let text = "run: {t_end: 12, dt: 0.0005, sample: 0.01}
blocks:
  - {id: xd, kind: integrator, input: F}
  - {id: x, kind: integrator, input: xd, initial: 0.5}
  - {id: F, kind: table, input: -x, points: [[-2, -4], [0, 0], [2, 2]]}
recorder:
  - {signal: x}
  - {signal: F}
";
    let tr = run(&load(&write_dir("bilinear.yaml", text, &[])));
    let (x, f) = (tr.channel("x").unwrap(), tr.channel("F").unwrap());
    for (x, f) in x.iter().zip(f) {
        let law = if *x > 0.0 { -2.0 * x } else { -x };
        assert!(
            (f - law).abs() <= 4e-16 * law.abs().max(1e-300),
            "{x}: {f} vs {law}"
        );
    }
    let e =
        tr.t.iter()
            .zip(x)
            .map(|(t, v)| (v - bilinear(0.5, *t)).abs())
            .fold(0.0, f64::max);
    eprintln!("bilinear spring: within {e:e} of its closed form");
    assert!(e < 1e-6, "against the piecewise closed form: {e:e}");
}

#[test]
fn table_points_from_a_csv_equal_the_same_points_inline() {
    let csv = "# y = x^2, h = 0.01\nx;y\n".to_string()
        + &(-100..=100)
            .map(|i| format!("{};{}\n", i as f64 * 0.01, (i as f64 * 0.01).powi(2)))
            .collect::<String>();
    let inline = run(&load(&write_dir(
        "inline.yaml",
        &quadratic_restoring(&format!(
            "{{id: g, kind: table, input: x, points: [{}]}}",
            square_points(0.01)
        )),
        &[],
    )));
    let file = run(&load(&write_dir(
        "file.yaml",
        &quadratic_restoring("{id: g, kind: table, input: x, file: sq.csv}"),
        &[("sq.csv", &csv)],
    )));
    assert_eq!(inline.values, file.values);
}

const W: f64 = 1.3;

/// x'' = −4x − 0.2x' + F, F = eta (played back) or sin(ω t).
fn forced(forcing: &str) -> String {
    format!(
        "run: {{t_end: 15, dt: 0.001, sample: 0.005}}
pots:
  omega: {W}
blocks:
  - {{id: xd, kind: integrator, input: xdd}}
  - {{id: x, kind: integrator, input: xd}}
  {forcing}
  - {{id: K, kind: pot, input: x, pot: -4}}
  - {{id: C, kind: pot, input: xd, pot: -0.2}}
  - {{id: xdd, kind: summer, inputs: [K, C, eta]}}
recorder:
  - {{signal: x}}
  - {{signal: eta}}
"
    )
}

fn sine_record(dt: f64, t_end: f64) -> String {
    let n = (t_end / dt).round() as usize;
    "# sin(1.3 t), sampled every 0.01 s\nt,eta,other\n".to_string()
        + &(0..=n)
            .map(|i| {
                let t = i as f64 * dt;
                format!("{t},{},0\n", (W * t).sin())
            })
            .collect::<String>()
}

#[test]
fn a_recorded_sine_played_back_reproduces_the_function_generator_forcing() {
    let reference = run(&load(&write_dir(
        "fg.yaml",
        &forced(
            "- {id: time, kind: time}
  - {id: wt, kind: pot, input: time, pot: omega}
  - {id: eta, kind: function, fn: sin, input: wt}",
        ),
        &[],
    )));
    let x_ref = reference.channel("x").unwrap();
    let rec = sine_record(0.01, 20.0);
    for (interp, bound_f, bound_x) in [
        ("linear", 1.1 * (W * 0.01f64).powi(2) / 8.0, 3e-5),
        ("cubic", 2e-9, 2e-9),
    ] {
        let tr = run(&load(&write_dir(
            "rec.yaml",
            &forced(&format!(
                "- {{id: eta, kind: record, file: wave.csv, column: eta, interpolation: {interp}}}"
            )),
            &[("wave.csv", &rec)],
        )));
        let ef = worst(
            tr.channel("eta").unwrap(),
            reference.channel("eta").unwrap(),
        );
        let ex = worst(tr.channel("x").unwrap(), x_ref);
        eprintln!("sine record, {interp}: forcing within {ef:e}, motion within {ex:e}");
        assert!(ef < bound_f, "{interp}: forcing off by {ef:e}");
        assert!(ex < bound_x, "{interp}: motion off by {ex:e}");
    }
}

#[test]
fn a_record_shorter_than_the_run_is_refused_at_validation_and_at_run_time() {
    let rec = sine_record(0.01, 10.0);
    let p = write_dir(
        "short.yaml",
        &forced("- {id: eta, kind: record, file: wave.csv, column: eta}"),
        &[("wave.csv", &rec)],
    );
    let e = seda::diagram::load(&p).unwrap_err().to_string();
    assert!(e.contains(&format!("{}:7:35", p.display())), "{e}");
    assert!(
        e.contains("covers t = 0 … 10 s") && e.contains("0 to 15 s"),
        "{e}"
    );
    // a run that the command line makes longer fails before it starts
    let ok = write_dir(
        "ok.yaml",
        &forced("- {id: eta, kind: record, file: wave.csv, column: eta}")
            .replace("t_end: 15", "t_end: 9"),
        &[("wave.csv", &rec)],
    );
    let p = load(&ok);
    let mut m = Machine::new(&p, p.pot_values(&[])).unwrap();
    let mut longer = p.run;
    longer.t_end = 12.0;
    let x0 = m.initial_state();
    let err = simulate(&mut m, &x0, &longer).unwrap_err().to_string();
    assert!(
        err.contains("record block `eta` plays back t = 0 … 10 s"),
        "{err}"
    );
}

/// Potential of the saturating spring F = −limit(k x, −F, F).
fn potential(k: f64, f: f64, x: f64) -> f64 {
    let xs = f / k;
    if x.abs() <= xs {
        0.5 * k * x * x
    } else {
        f * x.abs() - 0.5 * f * xs
    }
}

/// x(t) of x'' = −limit(k x, −F, F) released at rest from x0 > F/k: a
/// parabola at constant force, a stretch of the linear oscillation
/// through the middle, the mirror image on the other side.
fn saturating(k: f64, f: f64, x0: f64, t: f64) -> f64 {
    let (w, xs) = (k.sqrt(), f / k);
    let t1 = (2.0 * (x0 - xs) / f).sqrt();
    let v1 = -f * t1;
    let r = (xs * xs + (v1 / w).powi(2)).sqrt();
    let phi = (-v1 / (w * r)).asin();
    let tb = (std::f64::consts::PI - 2.0 * phi) / w;
    let half = 2.0 * t1 + tb;
    let s = t % (2.0 * half);
    let (s, sign) = if s < half { (s, 1.0) } else { (s - half, -1.0) };
    sign * if s < t1 {
        x0 - 0.5 * f * s * s
    } else if s < t1 + tb {
        r * (w * (s - t1) + phi).cos()
    } else {
        let u = s - t1 - tb;
        -xs + v1 * u + 0.5 * f * u * u
    }
}

fn limiter_text(lo: &str) -> String {
    format!(
        "run: {{t_end: 20, dt: 0.0005, sample: 0.01}}
pots:
  k: 9
  F: 0.6
blocks:
  - {{id: xd, kind: integrator, input: xdd}}
  - {{id: x, kind: integrator, input: xd, initial: 0.5}}
  - {{id: S, kind: pot, input: x, pot: k}}
  - {{id: L, kind: limiter, input: -S, min: {lo}, max: F}}
  - {{id: xdd, kind: summer, inputs: [L]}}
recorder:
  - {{signal: x}}
  - {{signal: xd}}
  - {{signal: L}}
"
    )
}

#[test]
fn a_saturating_spring_follows_its_piecewise_solution_and_keeps_its_energy() {
    let tr = run(&load(&write_dir("lim.yaml", &limiter_text("\"-F\""), &[])));
    let (x, v, l) = (
        tr.channel("x").unwrap(),
        tr.channel("xd").unwrap(),
        tr.channel("L").unwrap(),
    );
    assert!(l.iter().all(|f| f.abs() <= 0.6));
    assert!(l.contains(&0.6) && l.contains(&-0.6));
    let e0 = potential(9.0, 0.6, 0.5);
    let (mut worst_e, mut worst_x) = (0.0f64, 0.0f64);
    for i in 0..x.len() {
        let e = 0.5 * v[i] * v[i] + potential(9.0, 0.6, x[i]);
        worst_e = worst_e.max((e - e0).abs());
        assert!((e - e0).abs() < 1e-7, "energy at {}: {e} vs {e0}", tr.t[i]);
        let want = saturating(9.0, 0.6, 0.5, tr.t[i]);
        worst_x = worst_x.max((x[i] - want).abs());
        assert!(
            (x[i] - want).abs() < 5e-6,
            "x at {}: {} vs {want}",
            tr.t[i],
            x[i]
        );
    }
    eprintln!("saturating spring: energy within {worst_e:e}, x within {worst_x:e}");
}

#[test]
fn batched_lanes_of_the_new_blocks_equal_single_runs_to_the_bit() {
    let rec = sine_record(0.01, 20.0);
    let text = "run: {t_end: 10, dt: 0.001, sample: 0.01}
pots:
  k: 9
  F: 0.6
  c: -0.1
blocks:
  - {id: xd, kind: integrator, input: xdd}
  - {id: x, kind: integrator, input: xd, initial: 0.3}
  - {id: S, kind: pot, input: x, pot: k}
  - {id: L, kind: limiter, input: -S, min: \"-F\", max: F}
  - {id: g, kind: table, input: xd, interpolation: cubic, points: [[-2, 1], [-1, 0.2], [0, 0], [1, -0.3], [2, -1.5]]}
  - {id: G, kind: pot, input: g, pot: 1}
  - {id: eta, kind: record, file: wave.csv, column: eta, interpolation: cubic}
  - {id: E, kind: pot, input: eta, pot: c}
  - {id: xdd, kind: summer, inputs: [L, G, E]}
recorder:
  - {signal: x}
  - {signal: L}
";
    let p = load(&write_dir("batch.yaml", text, &[("wave.csv", &rec)]));
    let sets: Vec<Vec<f64>> = [
        (9.0, 0.6, -0.1),
        (4.0, 0.3, 0.2),
        (16.0, 1.0, 0.0),
        (9.0, 0.2, -0.5),
        (1.0, 5.0, 1.0),
    ]
    .iter()
    .map(|&(k, f, c)| vec![k, f, c])
    .collect();
    let batch = Batch::new(&p, &sets);
    assert!(batch.is_batched());
    let x0 = batch.initial_states();
    let lanes = simulate_batch(&batch, &x0, &p.run, None);
    for (pots, lane) in sets.iter().zip(lanes) {
        let mut m = Machine::new(&p, pots.clone()).unwrap();
        let x0 = m.initial_state();
        let single = simulate(&mut m, &x0, &p.run).unwrap();
        assert_eq!(lane.unwrap().values, single.values, "{pots:?}");
    }
}

/// `seda check`-style errors: file:line:column and the hint.
/// (A position in one of `files` when `want[0]` names it.)
fn rejects(text: &str, files: &[(&str, &str)], line: usize, col: usize, want: &[&str]) {
    let p = write_dir("bad.yaml", text, files);
    let e = seda::diagram::load(&p).unwrap_err().to_string();
    let in_file = files
        .iter()
        .find(|(f, _)| want.first() == Some(f))
        .map(|(f, _)| p.with_file_name(f))
        .unwrap_or(p.clone());
    let at = format!("{}:{line}:{col}", in_file.display());
    assert!(e.contains(&at), "expected {at} in\n{e}");
    for w in want {
        assert!(e.contains(w), "expected `{w}` in\n{e}");
    }
}

#[test]
fn bad_tables_records_and_limiters_are_positioned_with_a_hint() {
    let head = "run: {t_end: 1, dt: 0.01}\nblocks:\n  - {id: x, kind: time}\n";
    let tail = "recorder: [{signal: y}]\n";
    rejects(
        &format!(
            "{head}  - {{id: y, kind: table, input: x, points: [[0, 0], [2, 1],\n      [1, 3]]}}\n{tail}"
        ),
        &[],
        5,
        7,
        &[
            "x must increase from point to point: point 2 has x = 1 after x = 2",
            "sort the points by x",
        ],
    );
    rejects(
        &format!(
            "{head}  - {{id: y, kind: table, input: x, interpolation: cubik, points: [[0, 0], [1, 1]]}}\n{tail}"
        ),
        &[],
        4,
        51,
        &["unknown interpolation `cubik`", "did you mean `cubic`?"],
    );
    rejects(
        &format!("{head}  - {{id: y, kind: table, input: x, file: nowhere.csv}}\n{tail}"),
        &[],
        4,
        42,
        &[
            "cannot read the table",
            "nowhere.csv",
            "relative to the diagram",
        ],
    );
    rejects(
        &format!("{head}  - {{id: y, kind: table, input: x, file: t.csv}}\n{tail}"),
        &[("t.csv", "x,y\n0,0\n1,0.5\n0.5,1\n")],
        4,
        1,
        &["t.csv", "point 2 has x = 0.5 after x = 1"],
    );
    rejects(
        &format!("{head}  - {{id: y, kind: table, input: x, points: [[0, 0, 1]]}}\n{tail}"),
        &[],
        4,
        45,
        &["a point is [x, y], got 3 numbers"],
    );
    rejects(
        &format!("{head}  - {{id: y, kind: record, file: w.csv, column: eta}}\n{tail}"),
        &[("w.csv", "t,eta2\n0,0\n2,1\n")],
        4,
        48,
        &["has no column `eta`", "did you mean `eta2`?"],
    );
    rejects(
        &format!("{head}  - {{id: y, kind: record, file: w.csv}}\n{tail}"),
        &[],
        4,
        19,
        &["needs the `column` it plays back"],
    );
    rejects(
        &format!(
            "pots: {{lo: 2}}\n{head}  - {{id: y, kind: limiter, input: x, min: lo, max: 1}}\n{tail}"
        ),
        &[],
        5,
        43,
        &["the limiter's min 2 is above its max 1"],
    );
    rejects(
        &format!("{head}  - {{id: y, kind: limiter, input: x, max: 1}}\n{tail}"),
        &[],
        4,
        19,
        &["a limiter needs `min` and `max`"],
    );
    rejects(
        &format!(
            "{head}  - {{id: y, kind: limiter, input: x, min: 0, max: 1, points: [[0, 1]]}}\n{tail}"
        ),
        &[],
        4,
        62,
        &["field `points` does not apply to a limiter"],
    );
}

#[test]
fn the_new_blocks_are_drawn_written_back_and_scaled() {
    let rec = sine_record(0.01, 20.0);
    let text = "run: {t_end: 10, dt: 0.001, sample: 0.01}
pots:
  k: 9
  F: 0.6
blocks:
  - {id: xd, kind: integrator, input: xdd}
  - {id: x, kind: integrator, input: xd, initial: 0.3}
  - {id: S, kind: pot, input: x, pot: k}
  - {id: L, kind: limiter, input: -S, min: \"-F\", max: F}
  - {id: g, kind: table, input: -xd, interpolation: cubic, points: [[-2, -1.5], [-1, -0.2], [0, 0], [1, 0.3], [2, 1.5]]}
  - {id: eta, kind: record, file: wave.csv, column: eta, gain: 0.5, time_scale: 1}
  - {id: xdd, kind: summer, inputs: [L, g, eta]}
recorder:
  - {signal: x}
  - {signal: xd}
";
    let path = write_dir("all.yaml", text, &[("wave.csv", &rec)]);
    let flat = seda::diagram::load_flat(&path).unwrap();
    // drawn: each with its symbol
    let svg = seda::plot::wiring_svg(&flat, &|_| None);
    assert!(
        svg.contains("table (cubic)")
            && svg.contains("record wave.csv")
            && svg.contains("limit [-F, F]")
    );
    assert_eq!(svg.matches("<polyline").count(), 2);
    // written back and read again: the same run
    let y = seda::model::yaml::write(&flat, &[], &[]);
    let again = write_dir("again.yaml", &y, &[]);
    let (a, b) = (run(&load(&path)), run(&load(&again)));
    assert_eq!(a.values, b.values);
    // scaled: the machine-unit run gives the physical one back
    let (report, machine) = seda::scale::scale(&flat, 5.0).unwrap();
    let p = seda::diagram::compile_parsed(Path::new("m"), "", &machine)
        .unwrap()
        .program;
    let m = run(&p);
    for (c, name) in ["x", "xd"].iter().enumerate() {
        let k = report.signals.iter().find(|s| s.block == *name).unwrap().k;
        let peak = a.values[c].iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for i in 0..a.t.len() {
            assert!((m.t[i] / 5.0 - a.t[i]).abs() < 1e-9);
            assert!(
                (m.values[c][i] / k - a.values[c][i]).abs() < 1e-9 * peak,
                "{name} at {}",
                a.t[i]
            );
        }
    }
    assert!(
        report
            .pots
            .iter()
            .all(|p| p.realisable && (0.0..=1.0).contains(&p.setting))
    );
}

#[test]
fn the_complete_diagram_scales_with_every_setting_in_zero_one() {
    let flat =
        seda::diagram::load_flat(&crate::common::root().join("diagrams/hallberg_complete.yaml"))
            .unwrap();
    let (report, _) = seda::scale::scale(&flat, 5.0).unwrap();
    for p in &report.pots {
        assert!(p.realisable, "{} ({}) {}", p.number, p.block, p.coefficient);
        assert!(
            (0.0..=1.0).contains(&p.setting),
            "{} {}",
            p.number,
            p.setting
        );
    }
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    // the z·θ multiplier's 100 k_zt/(k_z k_θ) was 125: its output's scale
    // is lowered from 5 to 2, the coefficient becomes 50
    assert_eq!(report.rescaled.len(), 1, "{:?}", report.rescaled);
    assert!(
        report.rescaled[0].contains("(z_t): k_z_t lowered from 5000000 to 2000000"),
        "{}",
        report.rescaled[0]
    );
    let p = report.pots.iter().find(|p| p.block == "z_t").unwrap();
    assert!(
        (p.coefficient - 50.0).abs() < 1e-9 && p.extra_amplifier && (p.setting - 0.5).abs() < 1e-12
    );
}

#[test]
fn the_shipped_examples_check_run_and_draw() {
    let dir = crate::common::root().join("diagrams/examples");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "yaml") {
            continue;
        }
        let c = seda::diagram::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            c.warnings.0.is_empty(),
            "{}: {}",
            path.display(),
            c.warnings
        );
        let tr = run(&c.program);
        assert!(tr.values.iter().flatten().all(|v| v.is_finite()));
        let out = tmp("w.svg");
        let (code, _, err) = crate::common::seda(&[
            "draw",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(crate::svg::well_formed(
            &std::fs::read_to_string(&out).unwrap()
        ));
        n += 1;
    }
    assert_eq!(n, 2);
}

#[test]
fn seda_check_exits_2_at_the_position_of_a_bad_block() {
    let p = write_dir(
        "cli.yaml",
        "run: {t_end: 1, dt: 0.01}\nblocks:\n  - {id: x, kind: time}\n  - {id: y, kind: record, file: gone.csv, column: eta}\nrecorder: [{signal: y}]\n",
        &[],
    );
    let (code, out, err) = crate::common::seda(&["check", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(
        err.contains(&format!(
            "{}:4:33: error: block `y`: cannot read the record",
            p.display()
        )),
        "{err}"
    );
    assert!(err.contains("relative to the diagram's file") && !err.contains("panicked"));
}

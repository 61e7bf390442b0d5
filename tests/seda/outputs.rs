//! Outputs for scripts: trace CSVs that other tools read with no options,
//! JSON with a schema and units, WAMIT files of strip results.

use crate::common::{root, seda, tmp};
use std::f64::consts::PI;

/// The trace CSV's first line is the header with units in brackets; then
/// numbers only. Python's `csv` (when python3 is installed) reads it as a
/// header and rows of floats; seda's own reader reads it back.
#[test]
fn trace_csv_is_a_plain_table_with_units_in_the_header() {
    let out = tmp("trace.csv");
    let (code, _, err) = seda(&[
        "run",
        "diagrams/damped_oscillator.yaml",
        "--t-end",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t [s],x [m],xd [m/s]"));
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    assert_eq!(first.len(), 3);
    assert_eq!(first[0], 0.0);
    for l in lines {
        assert!(
            l.split(',').all(|c| c.parse::<f64>().is_ok()),
            "not numbers: {l}"
        );
    }
    let rec = seda::record::Record::load(&out).unwrap();
    assert_eq!(rec.names, vec!["x", "xd"]);
    assert_eq!(
        rec.units(),
        vec![Some("m".to_string()), Some("m/s".to_string())]
    );
    // Python's csv module, when there is a python3
    let script = "import csv,sys\n\
r=list(csv.reader(open(sys.argv[1])))\n\
assert r[0]==['t [s]','x [m]','xd [m/s]'], r[0]\n\
v=[[float(c) for c in row] for row in r[1:]]\n\
assert v[0][0]==0.0 and len(v)>10\n\
print(len(v))\n";
    match std::process::Command::new("python3")
        .arg("-c")
        .arg(script)
        .arg(&out)
        .output()
    {
        Ok(o) if o.status.success() => {
            let n: usize = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
            assert_eq!(n, rec.t.len());
        }
        Ok(o) if String::from_utf8_lossy(&o.stderr).contains("AssertionError") => {
            panic!("python csv: {}", String::from_utf8_lossy(&o.stderr))
        }
        _ => {} // no python3: the exact lines above are the check
    }
}

fn numbers(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .map(|l| {
            l.split_whitespace()
                .map(|c| c.parse::<f64>().unwrap_or_else(|_| panic!("`{c}` in {l}")))
                .collect()
        })
        .collect()
}

/// `seda strip --wamit`: the WAMIT `.1` and `.3` files of the Davidson-A
/// hull, read back and made dimensional with WAMIT's conventions
/// (A = Abar ρ L^k, B = Bbar ρ ω L^k, k = 3, 4, 5; X = Xbar ρ g L^m, m = 2,
/// 3; ω = 2π/PER), equal seda's own A(ω), B(ω), F(ω) to 1e-6.
#[test]
fn wamit_files_read_back_as_seda_s_coefficients() {
    let prefix = tmp("davidson");
    let ulen: f64 = 3.481;
    let (code, _, err) = seda(&[
        "strip",
        "diagrams/hulls/davidson_a.yaml",
        "--sweep",
        "4:12:2",
        "--wamit",
        prefix.to_str().unwrap(),
        "--ulen",
        "3.481",
    ]);
    assert_eq!(code, 0, "{err}");
    let one = std::fs::read_to_string(prefix.with_extension("1")).unwrap();
    let three = std::fs::read_to_string(prefix.with_extension("3")).unwrap();
    let (one, three) = (numbers(&one), numbers(&three));
    let omegas = [4.0, 6.0, 8.0, 10.0, 12.0];
    assert_eq!(one.len(), 4 * omegas.len());
    assert_eq!(three.len(), 2 * omegas.len());
    let hull =
        seda::strip::hullfile::load_hull(&root().join("diagrams/hulls/davidson_a.yaml")).unwrap();
    let model = seda::strip::theory::StripModel::from_hull(&hull);
    let results = model
        .sweep(&omegas, seda::strip::theory::Heading::Head)
        .unwrap();
    let (rho, g) = (hull.rho, hull.g);
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-6 * b.abs().max(1e-12),
            "{what}: {a} against seda's {b}"
        );
    };
    for (n, r) in results.iter().enumerate() {
        let c = &r.coefficients;
        let want = [
            (3, 3, c.a33, c.b33, 3),
            (3, 5, c.a35, c.b35, 4),
            (5, 3, c.a53, c.b53, 4),
            (5, 5, c.a55, c.b55, 5),
        ];
        for (m, (i, j, a, b, k)) in want.into_iter().enumerate() {
            let row = &one[4 * n + m];
            assert_eq!(row.len(), 5, "PER I J Abar Bbar: {row:?}");
            close(row[0], 2.0 * PI / omegas[n], "PER");
            assert_eq!((row[1], row[2]), (i as f64, j as f64));
            let w = 2.0 * PI / row[0];
            let lk = ulen.powi(k);
            close(
                row[3] * rho * lk,
                a,
                &format!("A{i}{j} at ω = {}", omegas[n]),
            );
            close(
                row[4] * rho * w * lk,
                b,
                &format!("B{i}{j} at ω = {}", omegas[n]),
            );
        }
        for (m, (i, x, e)) in [(3, r.f3, 2), (5, r.f5, 3)].into_iter().enumerate() {
            let row = &three[2 * n + m];
            assert_eq!(row.len(), 7, "PER BETA I Mod Pha Re Im: {row:?}");
            close(row[0], 2.0 * PI / omegas[n], "PER");
            assert_eq!(row[1], 180.0, "head waves travel to β = 180°");
            assert_eq!(row[2], i as f64);
            let s = rho * g * ulen.powi(e);
            close(row[3] * s, x.norm(), &format!("|F{i}|"));
            close(row[5] * s, x.re, &format!("Re F{i}"));
            close(row[6] * s, x.im, &format!("Im F{i}"));
            let pha = row[4].to_radians();
            assert!(
                (row[3] * pha.cos() - row[5]).abs() < 1e-6 * row[3],
                "Mod cos Pha = Re"
            );
            assert!(
                (row[3] * pha.sin() - row[6]).abs() < 1e-6 * row[3],
                "Mod sin Pha = Im"
            );
        }
    }
    // a bad length scale is refused before anything is written
    let prefix2 = tmp("bad");
    let (code, _, err) = seda(&[
        "strip",
        "diagrams/hulls/davidson_a.yaml",
        "--omega",
        "5",
        "--wamit",
        prefix2.to_str().unwrap(),
        "--ulen",
        "0",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--ulen"), "{err}");
    assert!(!prefix2.with_extension("1").exists());
}

/// Every `--json` carries its schema id and units; `check` and `draw`
/// have one; a fit refers to its records as `{index, path}`.
#[test]
fn json_has_schema_units_and_records_by_index_and_path() {
    use crate::common::seda_json;
    let j = seda_json(&["check", "diagrams/damped_oscillator.yaml", "--json"]);
    assert_eq!(j["schema"], "seda.check/1");
    assert_eq!(j["units"]["pots.n"], "N s/m");
    assert_eq!(j["units"]["channels.x"], "m");
    let states: Vec<&str> = j["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(states, ["xd", "x"]);
    let n = j["pots"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "n")
        .unwrap();
    assert_eq!(n["unit"], "N s/m");
    assert!(n["value"].as_f64().unwrap() < 0.0);
    let svg = tmp("d.svg");
    let j = seda_json(&[
        "draw",
        "diagrams/damped_oscillator.yaml",
        "--out",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(j["schema"], "seda.draw/1");
    assert_eq!(j["out"], svg.to_str().unwrap());
    assert_eq!(
        j["bytes"].as_u64().unwrap(),
        std::fs::metadata(&svg).unwrap().len()
    );
    let j = seda_json(&[
        "run",
        "diagrams/damped_oscillator.yaml",
        "--t-end",
        "2",
        "--json",
    ]);
    assert_eq!(j["schema"], "seda.run/1");
    assert_eq!(j["units"]["dt"], "s");
    assert_eq!(j["units"]["channels.x"], "m");
    // a fit to two records: each referred to by index and path
    let rec = |name: &str, n: f64| {
        let p = tmp(name);
        let (code, _, err) = seda(&[
            "run",
            "diagrams/damped_oscillator.yaml",
            "--set",
            &format!("n={n}"),
            "--t-end",
            "6",
            "--noise",
            "1e-4",
            "--out",
            p.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        p.to_str().unwrap().to_string()
    };
    let (r0, r1) = (rec("a.csv", -0.5), rec("b.csv", -0.5));
    let j = seda_json(&[
        "fit",
        "diagrams/damped_oscillator.yaml",
        "--record",
        &r0,
        "--record",
        &r1,
        "--tune",
        "n",
        "--json",
    ]);
    assert_eq!(j["schema"], "seda.fit/1");
    assert_eq!(j["units"]["pots.n"], "N s/m");
    let rms = j["rms"].as_array().unwrap();
    assert_eq!(
        rms[0]["record"],
        serde_json::json!({"index": 0, "path": r0})
    );
    assert!(
        rms.iter()
            .any(|c| c["record"] == serde_json::json!({"index": 1, "path": r1}))
    );
    for ic in j["initial"].as_array().unwrap() {
        let i = ic["record"]["index"].as_u64().unwrap() as usize;
        assert_eq!(ic["record"]["path"], [&r0, &r1][i].as_str());
    }
}

/// `seda run --display-unit x=mm`: the CSV, the JSON and the plot's lane
/// label in mm, the values 1000 × those in m; a unit that does not
/// convert is refused with exit 2.
#[test]
fn display_unit_converts_and_labels_run_outputs() {
    let (m_csv, mm_csv, svg) = (tmp("m.csv"), tmp("mm.csv"), tmp("mm.svg"));
    let base = ["run", "diagrams/damped_oscillator.yaml", "--t-end", "2"];
    let (code, _, err) = seda(&[&base[..], &["--out", m_csv.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{err}");
    let j = crate::common::seda_json(
        &[
            &base[..],
            &[
                "--display-unit",
                "x=mm",
                "--out",
                mm_csv.to_str().unwrap(),
                "--plot",
                svg.to_str().unwrap(),
                "--json",
            ],
        ]
        .concat(),
    );
    let m = seda::record::Record::load(&m_csv).unwrap();
    let mm = seda::record::Record::load(&mm_csv).unwrap();
    assert_eq!(mm.units()[0].as_deref(), Some("mm"));
    assert_eq!(mm.units()[1].as_deref(), Some("m/s"));
    for (a, b) in m.columns[0].iter().zip(&mm.columns[0]) {
        assert!(
            (b - 1000.0 * a).abs() <= 1e-9 * b.abs().max(1e-9),
            "{a} m, {b} mm"
        );
    }
    assert_eq!(m.columns[1], mm.columns[1]);
    let x = &j["channels"][0];
    assert_eq!(x["unit"], "mm");
    assert_eq!(j["units"]["channels.x"], "mm");
    let max = x["max"].as_f64().unwrap();
    let want = 1000.0 * m.columns[0].iter().copied().fold(f64::MIN, f64::max);
    assert!((max / want - 1.0).abs() < 1e-6, "{max} against {want}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("x [mm]"), "the lane is labelled in mm");
    let (code, _, err) = seda(&[&base[..], &["--display-unit", "x=deg"]].concat());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("does not convert"), "{err}");
}

/// `seda fit --display-unit`: the picture shows heave in mm and pitch in
/// degrees (labels and values: Hallberg's test 1 starts at 30 mm), the fit
/// itself unchanged; a unit that does not convert exits 2.
#[test]
fn fit_pictures_in_display_units() {
    let svg = tmp("fit_display.svg");
    let args = [
        "fit",
        "diagrams/hallberg_simplified.yaml",
        "--record",
        "tests/data/concealed/test1.csv",
        "--tune",
        "a_z,n_z",
        "--plot",
        svg.to_str().unwrap(),
        "--display-unit",
        "z=mm",
        "--display-unit",
        "theta=deg",
    ];
    let (code, out, err) = seda(&args);
    assert_eq!(code, 0, "{err}");
    let (code2, out2, err2) = seda(&args[..6]);
    assert_eq!(code2, 0, "{err2}");
    // (the first line carries the wall time)
    let table = |o: &str| o.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(
        table(&out),
        table(&out2),
        "the fit does not depend on the display units"
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("z [mm]") && text.contains("theta [deg]"),
        "labels"
    );
    assert!(
        !text.contains("z [m]") && !text.contains("theta [rad]"),
        "labels"
    );
    // the heave lane's ticks reach the 30-mm release: ±40 mm
    assert!(text.lines().any(|l| l.trim() == "40"), "ticks in mm");
    let (code, _, err) = seda(&[
        "fit",
        "diagrams/hallberg_simplified.yaml",
        "--record",
        "tests/data/concealed/test1.csv",
        "--display-unit",
        "theta=kp",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("does not convert"), "{err}");
}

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
        rec.units,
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

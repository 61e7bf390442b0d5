//! Records as laboratories write them: CSV dialects parsed to the exact
//! numbers, units converted, any column as time, MATLAB v5 files, positioned
//! errors, the 10× range warning and per-record options.

use crate::common::*;
use seda::engine::{Machine, RunSettings, simulate};
use seda::fit::{FitOptions, fit};
use seda::record::{Delimiter, Record, Selection, Start, Trimmed};
use std::path::Path;

fn sel(map: &[(&str, &str)], units: &[(&str, &str)]) -> Selection {
    Selection {
        map: map
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect(),
        units: units
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect(),
        ..Selection::default()
    }
}

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn semicolon_decimal_comma_preamble_and_units_row() {
    let text = "Test: flap decay 3\nDate;2026-12-19\n# channel list follows\n\
Time;Heave;Pitch\nms;mm;deg\n0;12,5;1,5\n10;12,25;-1,25\n20;12;1e-1\n";
    let r = Record::parse(Path::new("lab.csv"), text).unwrap();
    assert_eq!(r.t, vec![0.0, 0.01, 0.02]);
    assert_eq!(r.names, names(&["Heave", "Pitch"]));
    assert_eq!(
        r.columns,
        vec![vec![12.5, 12.25, 12.0], vec![1.5, -1.25, 0.1]]
    );
    assert_eq!(r.info[0].unit.as_deref(), Some("mm"));
    assert_eq!(r.info[1].unit.as_deref(), Some("deg"));
    let f = &r.format;
    assert_eq!(f.delimiter, Some(Delimiter::Semicolon));
    assert!(f.decimal_comma);
    assert_eq!((f.header_line, f.preamble, f.units_row), (4, 2, Some(5)));
    let s = sel(&[("z", "Heave"), ("theta", "Pitch")], &[]);
    let tr = r
        .select(&names(&["z", "theta"]), &names(&["z", "theta"]), &s)
        .unwrap();
    assert_eq!(tr.channels[0].v, vec![12.5e-3, 12.25e-3, 12.0e-3]);
    let d = std::f64::consts::PI / 180.0;
    assert_eq!(tr.channels[1].v, vec![1.5 * d, -1.25 * d, 0.1 * d]);
    assert_eq!(
        r.describe(&names(&["z", "theta"]), &s).unwrap(),
        "lab.csv: ';' delimited, decimal comma, 2 preamble lines skipped, header on line 4, \
units row; t in ms → s; z from `Heave`; z in mm → m; theta from `Pitch`; theta in deg → rad"
    );
}

#[test]
fn tab_whitespace_and_units_in_names() {
    let r = Record::parse(Path::new("a.tsv"), "t\tz (cm)\n0\t0,5\n0,1\t-0,25\n").unwrap();
    assert_eq!(r.format.delimiter, Some(Delimiter::Tab));
    assert!(r.format.decimal_comma);
    assert_eq!(
        (r.t.clone(), r.columns[0].clone()),
        (vec![0.0, 0.1], vec![0.5, -0.25])
    );
    assert_eq!(r.info[0].unit.as_deref(), Some("cm"));
    let r = Record::parse(
        Path::new("b.txt"),
        "Time [s]   Heave (mm)  pitch/deg\n  0.00  1.5  2\n  0.05  3.25  -4\n",
    )
    .unwrap();
    assert_eq!(r.format.delimiter, Some(Delimiter::Whitespace));
    assert_eq!(r.names, names(&["Heave", "pitch"]));
    assert_eq!(r.t, vec![0.0, 0.05]);
    assert_eq!(r.columns, vec![vec![1.5, 3.25], vec![2.0, -4.0]]);
    assert_eq!(
        (r.info[0].unit.as_deref(), r.info[1].unit.as_deref()),
        (Some("mm"), Some("deg"))
    );
    // seda's trace CSV, new (units in the names) and old (`# units:` line)
    for text in [
        "t [s],z [m],theta [rad]\n0,1e-3,2e-3\n0.01,-1e-3,4e-3\n",
        "# units: t [s], z [m], theta [rad]\nt,z,theta\n0,1e-3,2e-3\n0.01,-1e-3,4e-3\n",
    ] {
        let r = Record::parse(Path::new("trace.csv"), text).unwrap();
        assert_eq!(r.names, names(&["z", "theta"]));
        assert_eq!(r.t, vec![0.0, 0.01]);
        assert_eq!(r.columns, vec![vec![1e-3, -1e-3], vec![2e-3, 4e-3]]);
        assert_eq!(r.info[1].unit.as_deref(), Some("rad"));
        assert_eq!(r.format.delimiter, Some(Delimiter::Comma));
        assert!(!r.format.decimal_comma);
        let tr = r
            .select(&names(&["z", "theta"]), &[], &Selection::default())
            .unwrap();
        assert_eq!(tr.channels[1].v, vec![2e-3, 4e-3]);
    }
    // quoted header cells, a trailing delimiter
    let r = Record::parse(Path::new("q.csv"), "\"t\",\"z [mm]\",\n0,1,\n1,2,\n").unwrap();
    assert_eq!(
        (r.names.clone(), r.columns[0].clone()),
        (names(&["z"]), vec![1.0, 2.0])
    );
}

#[test]
fn any_column_is_time_in_ms() {
    let text = "stamp;z;Time [ms]\n1;0,1;0\n2;0,2;20\n3;0,3;40\n";
    let r = Record::parse_with(Path::new("m.csv"), text, &sel(&[("t", "Time [ms]")], &[])).unwrap();
    assert_eq!(r.t, vec![0.0, 0.02, 0.04]);
    assert_eq!(r.names, names(&["stamp", "z"]));
    let r = Record::parse_with(
        Path::new("m.csv"),
        text,
        &sel(&[("t", "stamp")], &[("t", "ms")]),
    )
    .unwrap();
    assert_eq!(r.t, vec![0.001, 0.002, 0.003]);
    assert!(
        r.format.notes.contains(&"t in ms → s".to_string()),
        "{:?}",
        r.format.notes
    );
    // no time column: positioned, with the fix
    let e = Record::parse(Path::new("m.csv"), "stamp;z\n1;0,1\n2;0,2\n")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("m.csv:1:1: error: no time column"), "{e}");
    assert!(e.contains("--map t=<column>"), "{e}");
}

#[test]
fn gaps_are_filled_or_refused_and_jitter_kept() {
    // one missing sample at 0.03 s: resampled onto the 0.01 s grid
    let r = Record::parse(
        Path::new("g.csv"),
        "t,z\n0,0\n0.01,1\n0.02,2\n0.04,4\n0.05,5\n",
    )
    .unwrap();
    assert_eq!(r.t.len(), 6);
    assert!((r.columns[0][3] - 3.0).abs() < 1e-12);
    assert!(
        r.format.notes[0]
            .starts_with("resampled linearly onto a uniform 0.01 s grid: 1 gap filled"),
        "{:?}",
        r.format.notes
    );
    // jitter is kept as it is
    let r = Record::parse(Path::new("j.csv"), "t,z\n0,0\n0.0101,1\n0.0199,2\n0.03,3\n").unwrap();
    assert_eq!(r.t, vec![0.0, 0.0101, 0.0199, 0.03]);
    assert!(r.format.notes.is_empty());
    // a long gap is refused at its row
    let mut text = String::from("t,z\n");
    for i in (0..10).chain(20..30) {
        text.push_str(&format!("{},{}\n", i as f64 * 0.1, i));
    }
    let e = Record::parse(Path::new("gap.csv"), &text)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("gap.csv:12:1: error: a gap in the sampling"),
        "{e}"
    );
    // ... unless it lies outside the part used
    let s = Selection {
        to: Some(0.95),
        ..Selection::default()
    };
    assert!(Record::parse_with(Path::new("gap.csv"), &text, &s).is_ok());
}

#[test]
fn errors_are_positioned() {
    // a bad cell: the dialect seen and line:column
    let e = Record::parse(Path::new("r.csv"), "t;z\n0;1,5\n0,1;2,5\n0,2;x,5\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("r.csv:4:5: error: `x,5` in column `z` is not a number (read as ';' delimited with a decimal comma)"),
        "{e}"
    );
    // decreasing time
    let e = Record::parse(Path::new("r.csv"), "t\tz\n0\t1\n0.2\t1\n0.1\t1\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("r.csv:4:1: error: time 0.1 s does not increase"),
        "{e}"
    );
    // an unknown unit in a header cell, found when the column is used
    let r = Record::parse(Path::new("r.csv"), "t,z [furlong]\n0,1\n0.1,2\n").unwrap();
    let e = r
        .select(&names(&["z"]), &[], &Selection::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("r.csv:1:6: error: unknown unit `furlong` for column `z`"),
        "{e}"
    );
    // ... and in a --unit value
    let r = Record::parse(Path::new("r.csv"), "t,z\n0,1\n0.1,2\n").unwrap();
    let e = r
        .select(&names(&["z"]), &[], &sel(&[], &[("z", "furlong")]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("r.csv: --unit z=furlong: unknown unit `furlong`"),
        "{e}"
    );
    assert!(e.contains("known units: m, cm, mm, rad, deg, s, ms"), "{e}");
    // a unit of the wrong kind for the diagram's channel
    let mut s = sel(&[], &[("z", "deg")]);
    s.channel_units = vec![("z".into(), "m".into())];
    let e = r.select(&names(&["z"]), &[], &s).unwrap_err().to_string();
    assert!(
        e.contains(
            "column `z` is in deg (an angle) but the diagram's channel `z` is in m (a length)"
        ),
        "{e}"
    );
    // a time unit that is not one
    let e = Record::parse_with(
        Path::new("r.csv"),
        "t [mm],z\n0,1\n1,2\n",
        &Selection::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("r.csv:1:4: error: the time column `t` is in mm"),
        "{e}"
    );
}

/// The fields of a struct: (name, values).
type Fields<'a> = &'a [(&'a str, &'a [f64])];

/// A MATLAB v5 file: `vars` as double column vectors, `structs` as 1×1
/// structs of such fields; `compress` wraps every variable in a zlib stream
/// of stored (uncompressed) deflate blocks, as `-v7` does (with deflate).
fn mat_v5(vars: &[(&str, &[f64])], structs: &[(&str, Fields<'_>)], compress: bool) -> Vec<u8> {
    fn element(ty: u32, data: &[u8]) -> Vec<u8> {
        let mut out = ty.to_le_bytes().to_vec();
        out.extend((data.len() as u32).to_le_bytes());
        out.extend(data);
        while !out.len().is_multiple_of(8) {
            out.push(0);
        }
        out
    }
    fn head(class: u32, dims: [i32; 2], name: &str) -> Vec<u8> {
        let mut b = element(6, &[class.to_le_bytes(), 0u32.to_le_bytes()].concat());
        b.extend(element(
            5,
            &[dims[0].to_le_bytes(), dims[1].to_le_bytes()].concat(),
        ));
        b.extend(element(1, name.as_bytes()));
        b
    }
    fn vector(name: &str, v: &[f64]) -> Vec<u8> {
        let mut b = head(6, [v.len() as i32, 1], name);
        let data: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        b.extend(element(9, &data));
        element(14, &b)
    }
    fn zlib_stored(data: &[u8]) -> Vec<u8> {
        let mut out = vec![0x78, 0x01];
        let chunks: Vec<&[u8]> = data.chunks(65535).collect();
        for (i, c) in chunks.iter().enumerate() {
            out.push(u8::from(i + 1 == chunks.len()));
            out.extend((c.len() as u16).to_le_bytes());
            out.extend((!(c.len() as u16)).to_le_bytes());
            out.extend(*c);
        }
        let (mut a, mut b) = (1u32, 0u32);
        for &x in data {
            a = (a + x as u32) % 65521;
            b = (b + a) % 65521;
        }
        out.extend(((b << 16) | a).to_be_bytes());
        out
    }
    let mut out = format!("{:<116}", "MATLAB 5.0 MAT-file, written by seda's tests").into_bytes();
    out.extend([0u8; 8]);
    out.extend([0x00, 0x01, b'I', b'M']);
    let mut elements: Vec<Vec<u8>> = vars.iter().map(|(n, v)| vector(n, v)).collect();
    for (name, fields) in structs {
        let len = fields.iter().map(|(f, _)| f.len()).max().unwrap_or(0) + 1;
        let mut b = head(2, [1, 1], name);
        b.extend(element(5, &(len as i32).to_le_bytes()));
        let mut fnames = Vec::new();
        for (f, _) in *fields {
            let mut x = f.as_bytes().to_vec();
            x.resize(len, 0);
            fnames.extend(x);
        }
        b.extend(element(1, &fnames));
        for (_, v) in *fields {
            b.extend(vector("", v));
        }
        elements.push(element(14, &b));
    }
    for e in elements {
        if compress {
            let z = zlib_stored(&e);
            out.extend(15u32.to_le_bytes());
            out.extend((z.len() as u32).to_le_bytes());
            out.extend(z);
        } else {
            out.extend(e);
        }
    }
    out
}

#[test]
fn mat_files_are_read_variables_and_struct_fields() {
    let t = [0.0, 0.01, 0.02, 0.03];
    let z = [0.03, 0.029, 0.027, 0.024];
    let th = [0.0, 1e-3, 2e-3, 2.5e-3];
    for compress in [false, true] {
        let p = tmp("rec.mat");
        std::fs::write(
            &p,
            mat_v5(&[("t", &t), ("z", &z), ("theta", &th)], &[], compress),
        )
        .unwrap();
        let r = Record::load(&p).unwrap();
        assert_eq!(r.t, t.to_vec());
        assert_eq!(r.column("z").unwrap(), &z);
        assert_eq!(r.column("theta").unwrap(), &th);
        assert_eq!(r.format.source, seda::record::Source::Mat);
        // a struct of channels, the time picked with --map t=
        let p = tmp("struct.mat");
        let ms: Vec<f64> = t.iter().map(|x| x * 1000.0).collect();
        std::fs::write(
            &p,
            mat_v5(&[], &[("data", &[("stamp", &ms), ("heave", &z)])], compress),
        )
        .unwrap();
        let r = Record::load_with(&p, &sel(&[("t", "data.stamp")], &[("t", "ms")])).unwrap();
        assert_eq!(r.t, t.to_vec());
        let tr = r
            .select(
                &names(&["z"]),
                &names(&["z"]),
                &sel(&[("z", "data.heave")], &[]),
            )
            .unwrap();
        assert_eq!(tr.channels[0].v, z.to_vec());
    }
    // a damaged file is an error, never a panic
    let good = mat_v5(&[("t", &t), ("z", &z)], &[("s", &[("theta", &th)])], true);
    for cut in (0..good.len()).step_by(7) {
        let p = tmp("cut.mat");
        let mut b = good.clone();
        b.truncate(cut.max(128));
        if cut % 2 == 1 && cut < b.len() {
            b[cut] ^= 0x5a;
        }
        std::fs::write(&p, &b).unwrap();
        let _ = Record::load(&p);
    }
    // v7.3 (HDF5): exit 2, with the fix
    let p = tmp("v73.mat");
    let mut b = format!(
        "{:<116}",
        "MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Sat Dec 19"
    )
    .into_bytes();
    b.resize(512, 0);
    b.extend(b"\x89HDF\r\n\x1a\n");
    std::fs::write(&p, &b).unwrap();
    let (code, _, err) = seda(&["decay", p.to_str().unwrap(), "--channel", "z"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("v7.3 (HDF5)") && err.contains("'-v7'") && err.contains("v73.mat"),
        "{err}"
    );
}

/// The simplified diagram's trace with noise, as seda writes it.
fn trace_csv(set: &[(&str, f64)], seed: u64) -> (String, seda::engine::Trace) {
    let p = diagram("hallberg_simplified.yaml");
    let mut m = Machine::new(&p, pots(&p, set)).unwrap();
    let x0 = m.initial_state();
    let run = RunSettings {
        t_end: 4.0,
        dt: 0.001,
        sample: 0.02,
        limit: 1e9,
    };
    let mut tr = simulate(&mut m, &x0, &run).unwrap();
    tr.add_noise(2e-5, seed);
    (tr.to_csv(), tr)
}

/// The same trace as a DAQ writes it: a preamble, `;`, decimal commas,
/// names of its own, a units row in ms, mm and deg.
fn lab_csv(tr: &seda::engine::Trace) -> String {
    let mut s = String::from("Model test export\nOperator;seda tests\nZeit;Hub;Nick\nms;mm;deg\n");
    let iz = tr.names.iter().position(|n| n == "z").unwrap();
    let it = tr.names.iter().position(|n| n == "theta").unwrap();
    for (i, t) in tr.t.iter().enumerate() {
        let row = format!(
            "{};{};{}\n",
            t * 1000.0,
            tr.values[iz][i] * 1000.0,
            tr.values[it][i].to_degrees()
        );
        s.push_str(&row.replace('.', ","));
    }
    s
}

#[test]
fn a_lab_dialect_in_mm_and_deg_fits_like_the_plain_csv() {
    let p = diagram("hallberg_simplified.yaml");
    let wanted: Vec<String> = p.channels.iter().map(|c| c.name.clone()).collect();
    let (plain, tr) = trace_csv(&[], 7);
    let plain = Record::parse(Path::new("plain.csv"), &plain)
        .unwrap()
        .select(&wanted, &[], &Selection::default())
        .unwrap();
    let mut s = sel(&[("t", "Zeit"), ("z", "Hub"), ("theta", "Nick")], &[]);
    s.channel_units = vec![("z".into(), "m".into()), ("theta".into(), "rad".into())];
    let lab = Record::parse_with(Path::new("lab.csv"), &lab_csv(&tr), &s)
        .unwrap()
        .select(&wanted, &wanted, &s)
        .unwrap();
    for (a, b) in plain.channels.iter().zip(&lab.channels) {
        for (x, y) in a.v.iter().zip(&b.v) {
            assert!((x - y).abs() <= 1e-12 * x.abs().max(1e-3), "{x} {y}");
        }
    }
    let options = FitOptions {
        tune: names(&["a_z", "n_z"]),
        ..FitOptions::default()
    };
    let start = pots(&p, &[("a_z", 50.0), ("n_z", -90.0)]);
    let fa = fit(&p, start.clone(), &[plain], &options, &mut |_, _| {}).unwrap();
    let fb = fit(&p, start, &[lab], &options, &mut |_, _| {}).unwrap();
    for (x, y) in fa.pots.iter().zip(&fb.pots) {
        assert!(
            (x.value - y.value).abs() <= 1e-6 * x.value.abs(),
            "{} vs {}",
            x.value,
            y.value
        );
    }
    let a_z = fa.pots[0].value;
    assert!((a_z - 57.0).abs() < 1.0, "{a_z}");
}

#[test]
fn the_kvlcc2_decay_in_a_lab_dialect_decays_like_the_original() {
    let src =
        std::fs::read_to_string(root().join("tests/data/kvlcc2/model_test_21337.csv")).unwrap();
    let mut lines = src.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let iphi = header.iter().position(|h| *h == "phi").unwrap();
    let mut lab =
        String::from("# KVLCC2 roll decay, as a DAQ would write it\nTime (ms)\tRoll (deg)\n");
    for l in lines {
        let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        lab.push_str(&format!("{}\t{}\n", c[0] * 1000.0, c[iphi].to_degrees()).replace('.', ","));
    }
    let p = tmp("kvlcc2_lab.txt");
    std::fs::write(&p, lab).unwrap();
    let base = ["--channel", "phi", "--from", "release", "--json"];
    let a = seda_json(
        &[
            &["decay", "tests/data/kvlcc2/model_test_21337.csv"],
            &base[..],
        ]
        .concat(),
    );
    let ps = format!("{}:map=phi=Roll", p.display());
    let (code, out, err) = seda(&[&["decay", ps.as_str()], &base[..]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(
            "tab delimited, decimal comma; t in ms → s; phi from `Roll`; phi in deg → rad"
        ),
        "{err}"
    );
    let b: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["a", "b"] {
        let (x, y) = (a[k].as_f64().unwrap(), b[k].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-9 * x.abs(), "{k}: {x} vs {y}");
    }
    assert_eq!(
        a["points"].as_array().unwrap().len(),
        b["points"].as_array().unwrap().len()
    );
}

#[test]
fn a_channel_ten_times_its_declared_range_warns_with_the_fix() {
    // the roll decay diagram declares max 0.2 on phi; a record in degrees
    let mut text = String::from("t,phi\n");
    for i in 0..300 {
        let t = i as f64 * 0.01;
        text.push_str(&format!(
            "{t},{}\n",
            -9.6 * (-0.05 * t).exp() * (2.474 * t).cos()
        ));
    }
    let rec = tmp("roll_deg.csv");
    std::fs::write(&rec, &text).unwrap();
    let svg = tmp("o.svg");
    let args = |r: &str| {
        vec![
            "run".to_string(),
            "diagrams/roll_decay.yaml".into(),
            "--t-end".into(),
            "3".into(),
            "--overlay".into(),
            r.to_string(),
            "--plot".into(),
            svg.to_str().unwrap().into(),
        ]
    };
    let a = args(rec.to_str().unwrap());
    let (code, _, err) = seda(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(&format!(
            "warning: {}: phi reaches 9.6 but the diagram declares max 0.2: is it in degrees? --unit phi=deg",
            rec.display()
        )),
        "{err}"
    );
    // the per-record unit on the overlay converts it, and the warning goes
    let a = args(&format!("{}:unit=phi=deg", rec.display()));
    let (code, _, err) = seda(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("reaches"), "{err}");
    assert!(err.contains("phi in deg → rad"), "{err}");
}

#[test]
fn per_record_options_on_two_records_with_different_units() {
    let (c1, _) = trace_csv(&[], 11);
    let (_, tr2) = trace_csv(&[("z0", 0.0), ("theta0", 0.03)], 12);
    let (c2, _) = trace_csv(&[("z0", 0.0), ("theta0", 0.03)], 12);
    let plain1 = tmp("r1.csv");
    let plain2 = tmp("r2.csv");
    let lab2 = tmp("r2_lab.csv");
    std::fs::write(&plain1, c1).unwrap();
    std::fs::write(&plain2, c2).unwrap();
    // record 2 in the lab's dialect, heave with the wrong sign
    let text = lab_csv(&tr2)
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i < 4 {
                return format!("{l}\n");
            }
            let c: Vec<&str> = l.split(';').collect();
            let z = c[1];
            let z = if let Some(s) = z.strip_prefix('-') {
                s.to_string()
            } else {
                format!("-{z}")
            };
            format!("{};{};{}\n", c[0], z, c[2])
        })
        .collect::<String>();
    std::fs::write(&lab2, text).unwrap();
    let fit_args = |r1: &str, r2: &str| {
        seda_json(&[
            "fit",
            "diagrams/hallberg_simplified.yaml",
            "--record",
            r1,
            "--record",
            r2,
            "--tune",
            "a_z,n_z",
            "--no-continuation",
            "--from",
            "0.1",
            "--json",
        ])
    };
    let a = fit_args(plain1.to_str().unwrap(), plain2.to_str().unwrap());
    let spec = format!(
        "{}:map=t=Zeit,map=z=Hub,map=theta=Nick,scale=z=-1,from=0.1",
        lab2.display()
    );
    let b = fit_args(plain1.to_str().unwrap(), &spec);
    for k in ["a_z", "n_z"] {
        let (x, y) = (
            a["pots"][k].as_f64().unwrap(),
            b["pots"][k].as_f64().unwrap(),
        );
        assert!((x - y).abs() <= 1e-6 * x.abs(), "{k}: {x} vs {y}");
    }
    // an unknown per-record key: exit 2 naming it, in every command
    for cmd in [
        vec!["fit", "diagrams/hallberg_simplified.yaml", "--record"],
        vec!["diagnose", "diagrams/hallberg_simplified.yaml", "--record"],
        vec!["run", "diagrams/hallberg_simplified.yaml", "--overlay"],
        vec!["decay", "--channel", "z"],
    ] {
        let bad = format!("{}:form=0.1", plain1.display());
        let mut args = cmd.clone();
        args.push(&bad);
        let (code, _, err) = seda(&args);
        assert_eq!(code, 2, "{cmd:?}: {err}");
        assert!(
            err.contains("unknown per-record option `form`"),
            "{cmd:?}: {err}"
        );
    }
}

#[test]
fn selection_with_overrides_per_channel() {
    let base = Selection {
        units: vec![("z".into(), "mm".into()), ("theta".into(), "deg".into())],
        from: Some(Start::Release),
        ..Selection::default()
    };
    let o = seda::record::spec::parse("r.csv:unit=z=cm,to=3")
        .unwrap()
        .options;
    let s = base.with(&o);
    assert_eq!(
        s.units,
        vec![
            ("theta".to_string(), "deg".to_string()),
            ("z".to_string(), "cm".to_string())
        ]
    );
    assert_eq!((s.from, s.to), (Some(Start::Release), Some(3.0)));
    let _: Option<Trimmed> = None;
}

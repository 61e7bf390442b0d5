//! Analog scaling: the scaled machine program gives the physical solution
//! back; every setting in [0, 1]; overloads found where they happen.

use crate::common::root;
use seda::scale::{overload_check, scale};
use std::path::Path;

fn run_file(file: &seda::model::Diagram) -> seda::engine::Trace {
    let p = seda::diagram::compile_parsed(Path::new("x"), "", file)
        .unwrap()
        .program;
    let mut m = seda::Machine::new(&p, p.pot_values(&[])).unwrap();
    let x0 = m.initial_state();
    seda::simulate(&mut m, &x0, &p.run).unwrap()
}

#[test]
fn scaled_equals_unscaled_after_unscaling_for_every_shipped_diagram() {
    for f in [
        "hallberg_complete.yaml",
        "hallberg_simplified.yaml",
        "hallberg_waves.yaml",
        "damped_oscillator.yaml",
        "roll_decay.yaml",
    ] {
        let flat = seda::diagram::load_flat(&root().join("diagrams").join(f)).unwrap();
        let (report, machine) = scale(&flat, 5.0).unwrap();
        let phys = run_file(&flat);
        let mach = run_file(&machine);
        assert_eq!(phys.t.len(), mach.t.len(), "{f}");
        for (c, name) in phys.names.iter().enumerate() {
            let sig = flat.recorder[c].signal.clone();
            let k = report.signals.iter().find(|s| s.block == sig).unwrap().k;
            let scale_v = phys.values[c].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..phys.t.len() {
                assert!((mach.t[i] / 5.0 - phys.t[i]).abs() < 1e-9, "{f} time");
                let back = mach.values[c][i] / k;
                assert!(
                    (back - phys.values[c][i]).abs() <= 1e-10 * scale_v,
                    "{f} {name} at {}: {back} vs {}",
                    phys.t[i],
                    phys.values[c][i]
                );
            }
        }
        // every pot a setting in [0, 1] with gain 1 or 10
        for p in &report.pots {
            if p.realisable {
                assert!(
                    (0.0..=1.0).contains(&p.setting),
                    "{f} {}: {}",
                    p.number,
                    p.setting
                );
                assert!(p.gain == 1.0 || p.gain == 10.0);
                let realised = p.setting * p.gain * if p.extra_amplifier { 10.0 } else { 1.0 };
                assert!(
                    (realised - p.coefficient.abs()).abs() < 1e-9 * (1.0 + p.coefficient.abs())
                );
            }
        }
        // every amplifier inside ±100 V and using at least a fifth of it
        let (over, _) = overload_check(&machine, 5.0, 5.0).unwrap();
        assert!(over.is_empty(), "{f}: {:?}", over);
        for s in &report.signals {
            assert!(
                s.peak_volts <= 100.0 + 1e-9 && (s.max == 0.0 || s.peak_volts >= 20.0),
                "{f} {}: {} V",
                s.block,
                s.peak_volts
            );
        }
    }
}

#[test]
fn the_simplified_sheet_checked_by_hand() {
    let flat = seda::diagram::load_flat(&root().join("diagrams/hallberg_simplified.yaml")).unwrap();
    let (r, _) = scale(&flat, 5.0).unwrap();
    let k = |b: &str| r.signals.iter().find(|s| s.block == b).unwrap().k;
    // z and theta are declared max 0.05 (m, rad): k = 2000 V/m
    assert_eq!(k("z").round(), 2000.0);
    assert_eq!(k("theta").round(), 2000.0);
    // z' peaks near 0.03·5.5 ≈ 0.16 m/s in test 1: 100/0.16 → 500 V s/m
    assert_eq!(k("zd").round(), 500.0);
    // The integrator z = ∫ z' dt: coefficient k_z / (β k_zd) = 2000 / (5 · 500) = 0.8
    let p = r.pots.iter().find(|p| p.block == "z").unwrap();
    assert!(
        (p.coefficient - 0.8).abs() < 1e-12 && (p.setting - 0.8).abs() < 1e-12 && p.gain == 1.0
    );
    // The pot Z_b = b_z z: coefficient −1697 · k_Z_b / k_z
    let pb = r.pots.iter().find(|p| p.block == "Z_b").unwrap();
    let expect = -1697.0 * k("Z_b") / 2000.0;
    assert!(
        (pb.coefficient - expect).abs() < 1e-9,
        "{} {}",
        pb.coefficient,
        expect
    );
    assert!(
        !pb.inverter,
        "a negative coefficient needs no sign reverser"
    );
    // 1/a_z into z'': coefficient k_zdd / (57 k_Z_sum)
    let pa = r.pots.iter().find(|p| p.block == "zdd").unwrap();
    assert!((pa.coefficient - k("zdd") / (57.0 * k("Z_sum"))).abs() < 1e-12);
    assert!(
        pa.inverter,
        "a positive coefficient through an inverting amplifier needs a sign reverser"
    );
}

#[test]
fn an_underscaled_diagram_reports_the_overload_where_and_when() {
    // declare z at most 0.01 m while test 1 releases it at 0.03 m
    let mut flat =
        seda::diagram::load_flat(&root().join("diagrams/hallberg_simplified.yaml")).unwrap();
    flat.block_mut("z").unwrap().max = Some(0.01);
    let (r, machine) = scale(&flat, 5.0).unwrap();
    assert_eq!(
        r.signals.iter().find(|s| s.block == "z").unwrap().k.round(),
        10000.0
    );
    let (over, _) = overload_check(&machine, 5.0, 5.0).unwrap();
    let z = over.iter().find(|o| o.block == "z").expect("z overloads");
    // 10000 V/m × 0.03 m = 300 V from the release
    assert_eq!(z.first_time, Some(0.0));
    assert!((z.peak_volts - 300.0).abs() < 1e-6, "{}", z.peak_volts);
    // and z comes back inside ±100 V only after |z| < 0.01 m: later blocks
    // fed by z (Z_b) are scaled from the run and may overload too, but
    // nothing upstream of z (its velocity) does
    assert!(over.iter().all(|o| o.block != "zd"));
}

#[test]
fn draw_writes_valid_svg_for_every_shipped_diagram() {
    let dir = root().join("diagrams");
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "yaml") {
            continue;
        }
        let out = crate::common::tmp(&format!(
            "{}.svg",
            path.file_stem().unwrap().to_string_lossy()
        ));
        let (code, _, err) = crate::common::seda(&[
            "draw",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let svg = std::fs::read_to_string(&out).unwrap();
        assert!(
            svg.starts_with("<svg") && crate::svg::well_formed(&svg),
            "{}",
            path.display()
        );
        // every block is drawn and labelled
        let flat = seda::diagram::load_flat(&path).unwrap();
        // every connection is drawn: a wire, or for an integrator's input a
        // return along the lanes below
        let pic = crate::svg::Svg::read(&out);
        let wires = pic
            .paths
            .iter()
            .filter(|p| p.contains("fill=\"none\"") && p.contains("stroke-width=\"1.1\""))
            .count();
        let returns = pic.paths.iter().filter(|p| p.contains("#2e7d32")).count();
        let connections: usize = flat.blocks.iter().map(|b| b.kind.inputs().len()).sum();
        assert_eq!(wires + returns, connections, "{}", path.display());
        let integrators = flat.blocks.iter().filter(|b| b.is_integrator()).count();
        assert_eq!(returns, integrators, "{}", path.display());
        if let Some(name) = &flat.name {
            assert!(pic.has_text(name), "{} misses its title", path.display());
        }
        for b in &flat.blocks {
            assert!(
                svg.contains(&format!(">{}</text>", b.id)),
                "{} misses {}",
                path.display(),
                b.id
            );
        }
    }
}

#[test]
fn scale_command_writes_the_sheet_and_reports_overloads() {
    let sheet = crate::common::tmp("sheet.md");
    let (code, out, err) = crate::common::seda(&[
        "scale",
        "diagrams/hallberg_simplified.yaml",
        "--time-scale",
        "5",
        "--sheet",
        sheet.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("every amplifier stays within ±100 V"), "{out}");
    let md = std::fs::read_to_string(&sheet).unwrap();
    assert!(md.contains("| P01 |") && md.contains("scaled equation"));
    let (code, out, err) = crate::common::seda(&[
        "run",
        "diagrams/hallberg_simplified.yaml",
        "--machine-units",
        "--overload-check",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("V"), "{out}");
}

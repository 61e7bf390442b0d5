//! What the pictures show: a diagnosis's before and after lanes on one
//! scale, a page per record; coefficient plots with a legend per marked
//! source and names clear of the markers; a unit on every axis.

use crate::common::{seda, tmp};
use crate::svg::{Area, Svg, Text};
use seda::plot::{CoefficientPanel, coefficients_svg_string};

/// The plot areas top to bottom.
fn lanes(pic: &Svg) -> Vec<Area> {
    let mut a = pic.plot_areas();
    a.sort_by(|x, y| x.top.total_cmp(&y.top));
    a
}

#[test]
fn diagnosis_of_six_records_has_a_page_each_with_before_and_after_on_one_scale() {
    // six decays of the damped oscillator from different heels, with noise
    let mut records = Vec::new();
    for k in 1..=6 {
        let csv = tmp(&format!("decay{k}.csv"));
        let (code, _, err) = seda(&[
            "run",
            "diagrams/damped_oscillator.yaml",
            "--set",
            &format!("x0={}", 0.02 * k as f64),
            "--set",
            "n=-0.8",
            "--t-end",
            "4",
            "--sample",
            "0.02",
            "--noise",
            "2e-4",
            "--seed",
            &k.to_string(),
            "--out",
            csv.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        records.push(csv);
    }
    let svg = tmp("six.svg");
    let mut args = vec![
        "diagnose",
        "diagrams/damped_oscillator.yaml",
        "--dt",
        "0.005",
        "--tune",
        "n,b",
        "--plot",
        svg.to_str().unwrap(),
    ];
    for r in &records {
        args.push("--record");
        args.push(r.to_str().unwrap());
    }
    let (code, _, err) = seda(&args);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("a page per record"), "{err}");
    assert!(!svg.exists(), "FILE.svg is not written for six records");
    let dir = svg.parent().unwrap();
    let pages: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("six-") && n.ends_with(".svg"))
        .collect();
    assert_eq!(pages.len(), 6, "{pages:?}");
    for k in 1..=6 {
        let pic = Svg::read(&dir.join(format!("six-{k}.svg")));
        assert!(pic.height < 1600.0, "page {k} is {} px high", pic.height);
        pic.assert_texts(&[
            &format!("record {k} of 6"),
            &format!("decay{k}.csv"),
            "on one scale",
            "t [s]",
        ]);
        // x before, its residual, x after, its residual; the same for xd
        assert_eq!(
            pic.y_labels(),
            [
                "x before [m]",
                "residual [m]",
                "x after [m]",
                "residual [m]",
                "xd before [m/s]",
                "residual [m/s]",
                "xd after [m/s]",
                "residual [m/s]"
            ]
        );
        let areas = lanes(&pic);
        assert_eq!(areas.len(), 8);
        for (before, after) in [(0, 2), (1, 3), (4, 6), (5, 7)] {
            let (tb, ta) = (pic.y_ticks(&areas[before]), pic.y_ticks(&areas[after]));
            assert!(tb.len() >= 3, "lane {before}: ticks {tb:?}");
            assert_eq!(
                tb, ta,
                "page {k}: lanes {before} and {after} differ in range"
            );
            // the range is symmetric about the zero line
            let top = tb.iter().cloned().fold(f64::MIN, f64::max);
            let bottom = tb.iter().cloned().fold(f64::MAX, f64::min);
            assert!((top + bottom).abs() < 1e-12 * top.abs(), "{tb:?}");
        }
        // each residual lane gives its RMS in the channel's unit
        let notes: Vec<&Text> = pic
            .texts
            .iter()
            .filter(|t| t.content.starts_with("rms "))
            .collect();
        assert_eq!(notes.len(), 4, "page {k}");
        assert!(notes[0].content.ends_with(" m"), "{}", notes[0].content);
        assert!(notes[2].content.ends_with(" m/s"), "{}", notes[2].content);
    }
    // the decay curves: every axis with its unit
    let decay = Svg::read(&dir.join("six_decay.svg"));
    assert!(decay.has_text("x_m [m]"), "{:?}", decay.texts);
    for l in decay.y_labels() {
        assert_eq!(l, "Δ / x_m [-]");
    }
}

/// Two sources marked on two panels, at the same point and at the right
/// edge: a legend entry each; every name beside its marker, covering no
/// marker and no other name.
#[test]
fn coefficient_marks_have_a_legend_and_names_clear_of_the_markers() {
    let curve: Vec<(f64, f64)> = (0..=40)
        .map(|i| (i as f64 * 0.1, 1.0 + 0.1 * i as f64))
        .collect();
    let panels = vec![
        CoefficientPanel {
            title: "added mass".into(),
            y_label: "A33/ρ∇ [-]".into(),
            points: curve.clone(),
            marks: vec![
                (2.0, 1.2, " Hallberg".into()),
                (2.0, 1.2, " Motora".into()),
                (4.0, 5.0, " Hallberg".into()),
            ],
        },
        CoefficientPanel {
            title: "damping".into(),
            y_label: "B33/ρ∇ √(L/g) [-]".into(),
            points: curve,
            marks: vec![
                (1.0, 2.0, " Motora".into()),
                (1.05, 2.02, " Hallberg".into()),
            ],
        },
    ];
    let pic = Svg::parse(
        &coefficients_svg_string("coefficients", "two sources", "ω_e √(L/g) [-]", &panels, 2)
            .unwrap(),
    );
    // the legend in the header: a marker and a name per source
    let header = 80.0;
    for source in ["Hallberg", "Motora"] {
        assert!(
            pic.texts
                .iter()
                .any(|t| t.content == source && t.y < header),
            "no legend entry {source}"
        );
    }
    let legend_markers = pic.circle_list.iter().filter(|c| c.1 < header).count();
    assert_eq!(legend_markers, 2);
    let markers: Vec<_> = pic.circle_list.iter().filter(|c| c.1 >= header).collect();
    assert_eq!(markers.len(), 5);
    // two inks: the sources differ
    let fills: std::collections::BTreeSet<&str> = pic
        .source
        .split("<circle")
        .skip(1)
        .filter_map(|c| c.split("fill=\"").nth(1)?.split('"').next())
        .collect();
    assert_eq!(fills.len(), 2, "{fills:?}");
    // the names in the panels
    let names: Vec<&Text> = pic
        .texts
        .iter()
        .filter(|t| t.y >= header && (t.content == "Hallberg" || t.content == "Motora"))
        .collect();
    assert_eq!(names.len(), 5);
    let overlap =
        |a: [f64; 4], b: [f64; 4]| a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
    for (i, n) in names.iter().enumerate() {
        let b = n.bounds();
        for &&(cx, cy, r) in &markers {
            assert!(
                !overlap(b, [cx - r, cy - r, cx + r, cy + r]),
                "`{}` at ({}, {}) covers the marker at ({cx}, {cy})",
                n.content,
                n.x,
                n.y
            );
        }
        for m in &names[i + 1..] {
            assert!(
                !overlap(b, m.bounds()),
                "`{}` and `{}` overlap",
                n.content,
                m.content
            );
        }
        // and beside a marker
        let near = markers
            .iter()
            .map(|&&(cx, cy, _)| ((n.x - cx).powi(2) + (n.y - cy).powi(2)).sqrt())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near < 40.0,
            "`{}` is {near} px from every marker",
            n.content
        );
    }
    // every axis with its unit
    assert_eq!(pic.y_labels(), ["A33/ρ∇ [-]", "B33/ρ∇ √(L/g) [-]"]);
    assert_eq!(
        pic.texts
            .iter()
            .filter(|t| t.content == "ω_e √(L/g) [-]")
            .count(),
        2
    );
}

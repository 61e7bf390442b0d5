//! The decay-curve picture (Hallberg Fig. 10, ITTC §3.3): Δ/x_m against
//! x_m with the fitted line a + b x_m (+ c x_m²) of ITTC eq. 3.12 divided by
//! x_m, and the half period against amplitude. Owns [`decay_svg`] (one
//! record's analysis) and [`decay_compare_svg`] (record against model
//! before and after a diagnosis); the numbers come from `fit::decay`.

use super::{INK_RECORD, INK_SOLUTION, MAJOR, MINOR, PAPER, PlotError, TEXT};
use crate::source::write_atomic;
use plotters::prelude::*;
use std::path::Path;

/// Hallberg's Fig. 10 / ITTC §3.3: the decrement per mean amplitude,
/// Δ/x_m against x_m, with the fitted a + b x_m (+ c x_m²); and the half
/// period against amplitude underneath.
pub fn decay_svg(
    r: &crate::fit::decay::DecayReport,
    title: &str,
    path: &Path,
) -> Result<(), PlotError> {
    write_svg(path, &decay_svg_string(r, title)?)
}

fn write_svg(path: &Path, svg: &str) -> Result<(), PlotError> {
    write_atomic(path, svg.as_bytes()).map_err(|source| PlotError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// [`decay_svg`] as SVG text.
pub fn decay_svg_string(
    r: &crate::fit::decay::DecayReport,
    title: &str,
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 820)).into_drawing_area();
        let e = |x: DrawingAreaErrorKind<_>| PlotError::Draw(format!("{x:?}"));
        root.fill(&PAPER).map_err(e)?;
        let (head, body) = root.split_vertically(70);
        head.draw(&Text::new(
            title.to_string(),
            (20, 12),
            ("sans-serif", 22).into_font().color(&TEXT),
        ))
        .map_err(e)?;
        let fit_text = if r.cubic {
            format!(
                "Δ = a x_m + b x_m² + c x_m³:  a = {:.4e} ± {:.1e},  b = {:.4e} ± {:.1e} /{u},  c = {:.3e} ± {:.1e} /{u}²",
                r.a,
                r.a_stderr,
                r.b,
                r.b_stderr,
                r.c,
                r.c_stderr,
                u = r.unit
            )
        } else {
            format!(
                "Δ = a x_m + b x_m²:  a = {:.4e} ± {:.1e},  b = {:.4e} ± {:.1e} /{u};  α = {:.4} 1/s, β = {:.4} /{u}, T = {:.4} s",
                r.a,
                r.a_stderr,
                r.b,
                r.b_stderr,
                r.per_inertia.alpha,
                r.per_inertia.beta,
                r.period,
                u = r.unit
            )
        };
        head.draw(&Text::new(
            fit_text,
            (20, 42),
            ("sans-serif", 14).into_font().color(&TEXT),
        ))
        .map_err(e)?;
        let (top, bottom) = body.split_vertically(430);
        let xmax = r.points.iter().map(|p| p.x_m).fold(0.0, f64::max) * 1.08;
        let ys: Vec<f64> = r.points.iter().map(|p| p.delta / p.x_m).collect();
        let ymax = ys
            .iter()
            .cloned()
            .fold(0.0, f64::max)
            .max(r.a + r.b * xmax + r.c * xmax * xmax)
            * 1.15;
        let ymin = ys.iter().cloned().fold(0.0, f64::min).min(0.0);
        let unit = if r.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", r.unit)
        };
        let mut chart = ChartBuilder::on(&top)
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..xmax.max(1e-12), ymin..ymax.max(1e-12))
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(format!("mean amplitude x_m{unit}"))
            .y_desc("Δ / x_m [-]")
            .axis_desc_style(("sans-serif", 15).into_font().color(&TEXT))
            .label_style(("sans-serif", 12).into_font().color(&TEXT))
            .bold_line_style(MAJOR.stroke_width(1))
            .light_line_style(MINOR.stroke_width(1))
            .draw()
            .map_err(e)?;
        let curve: Vec<(f64, f64)> = (0..=100)
            .map(|i| {
                let x = xmax * i as f64 / 100.0;
                (x, r.a + r.b * x + r.c * x * x)
            })
            .collect();
        chart
            .draw_series(LineSeries::new(curve, INK_SOLUTION.stroke_width(2)))
            .map_err(e)?;
        chart
            .draw_series(
                r.points
                    .iter()
                    .map(|p| Circle::new((p.x_m, p.delta / p.x_m), 4, INK_RECORD.filled())),
            )
            .map_err(e)?;
        // half period against amplitude
        let hp: Vec<f64> = r.points.iter().map(|p| p.half_period).collect();
        let (hmin, hmax) = hp
            .iter()
            .fold((f64::INFINITY, 0.0f64), |m, &x| (m.0.min(x), m.1.max(x)));
        let pad = ((hmax - hmin) * 0.3).max(0.002 * hmax);
        let mut chart = ChartBuilder::on(&bottom)
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..xmax.max(1e-12), (hmin - pad)..(hmax + pad))
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(format!("mean amplitude x_m{unit}"))
            .y_desc("half period [s]")
            .axis_desc_style(("sans-serif", 15).into_font().color(&TEXT))
            .label_style(("sans-serif", 12).into_font().color(&TEXT))
            .bold_line_style(MAJOR.stroke_width(1))
            .light_line_style(MINOR.stroke_width(1))
            .draw()
            .map_err(e)?;
        chart
            .draw_series(
                r.points
                    .iter()
                    .map(|p| Circle::new((p.x_m, p.half_period), 4, INK_RECORD.filled())),
            )
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(svg)
}

/// One panel of [`decay_compare_svg`]: a channel's decay points from the
/// record and from the model before and after a diagnosis.
pub struct DecayPanel<'a> {
    /// Heading of the panel (the channel and record).
    pub title: String,
    /// Decay analysis of the record (drawn as dots).
    pub record: &'a crate::fit::decay::DecayReport,
    /// Decay analysis of the diagram as given (dashed), if run.
    pub before: Option<&'a crate::fit::decay::DecayReport>,
    /// Decay analysis of the patched diagram (solid), if run.
    pub after: Option<&'a crate::fit::decay::DecayReport>,
}

/// Decay curves (Δ/x_m against x_m) of records and models side by side:
/// record as dots, the diagram as given dashed, as patched solid.
pub fn decay_compare_svg(title: &str, panels: &[DecayPanel], path: &Path) -> Result<(), PlotError> {
    write_svg(path, &decay_compare_svg_string(title, panels)?)
}

/// [`decay_compare_svg`] as SVG text.
pub fn decay_compare_svg_string(title: &str, panels: &[DecayPanel]) -> Result<String, PlotError> {
    if panels.is_empty() {
        return Err(PlotError::Empty("no channel has a decay curve".into()));
    }
    let cols = panels.len().min(2);
    let rows = panels.len().div_ceil(cols);
    let (pw, ph) = (560u32, 340u32);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (pw * cols as u32, 60 + ph * rows as u32))
            .into_drawing_area();
        let e = |x: DrawingAreaErrorKind<_>| PlotError::Draw(format!("{x:?}"));
        root.fill(&PAPER).map_err(e)?;
        let (head, body) = root.split_vertically(60);
        head.draw(&Text::new(
            title.to_string(),
            (16, 10),
            ("sans-serif", 20).into_font().color(&TEXT),
        ))
        .map_err(e)?;
        head.draw(&Text::new(
            "Δ/x_m against x_m — dots: record; dashed: the diagram as given; solid: as patched"
                .to_string(),
            (16, 36),
            ("sans-serif", 13).into_font().color(&TEXT),
        ))
        .map_err(e)?;
        let areas = body.split_evenly((rows, cols));
        for (area, p) in areas.iter().zip(panels) {
            let pts = |r: &crate::fit::decay::DecayReport| -> Vec<(f64, f64)> {
                r.points.iter().map(|q| (q.x_m, q.delta / q.x_m)).collect()
            };
            let rec = pts(p.record);
            let all: Vec<(f64, f64)> = rec
                .iter()
                .chain(p.before.map(pts).unwrap_or_default().iter())
                .chain(p.after.map(pts).unwrap_or_default().iter())
                .copied()
                .collect();
            let xmax = all.iter().map(|q| q.0).fold(0.0, f64::max) * 1.08;
            let ymax = all.iter().map(|q| q.1).fold(0.0, f64::max) * 1.15;
            let ymin = all.iter().map(|q| q.1).fold(0.0, f64::min).min(0.0);
            let mut chart = ChartBuilder::on(area)
                .caption(p.title.clone(), ("sans-serif", 14).into_font().color(&TEXT))
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(64)
                .build_cartesian_2d(0.0..xmax.max(1e-12), ymin..ymax.max(1e-12))
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc(if p.record.unit.is_empty() {
                    "x_m".to_string()
                } else {
                    format!("x_m [{}]", p.record.unit)
                })
                .y_desc("Δ / x_m [-]")
                .label_style(("sans-serif", 11).into_font().color(&TEXT))
                .bold_line_style(MAJOR.stroke_width(1))
                .light_line_style(MINOR.stroke_width(1))
                .draw()
                .map_err(e)?;
            if let Some(b) = p.before {
                chart
                    .draw_series(DashedLineSeries::new(
                        pts(b),
                        6,
                        4,
                        INK_SOLUTION.stroke_width(2),
                    ))
                    .map_err(e)?;
            }
            if let Some(a) = p.after {
                chart
                    .draw_series(LineSeries::new(pts(a), INK_SOLUTION.stroke_width(2)))
                    .map_err(e)?;
            }
            chart
                .draw_series(rec.iter().map(|&q| Circle::new(q, 4, INK_RECORD.filled())))
                .map_err(e)?;
        }
        root.present().map_err(e)?;
    }
    Ok(svg)
}

//! Coefficients against frequency, one small chart per coefficient, in the
//! manner of Hallberg's Figs. 11–14 and Beukelman's Figs. 2–11 (strip
//! theory as a line, a fitted or measured value as a marked point).
//!
//! Owns the panel grid of the strip-theory reports (`seda strip`, `seda
//! section`); the values come from the strip theory (Beukelman eq. 4–12)
//! and the fit, not from here.

use super::{INK_RECORD, INK_SOLUTION, MAJOR, MINOR, PAPER, PlotError, TEXT};
use crate::source::write_atomic;
use plotters::prelude::*;
use std::path::Path;

/// One panel: a curve y(x) and optional marked points (x, y, label).
#[derive(Debug, Clone)]
pub struct CoefficientPanel {
    /// The coefficient's name, above the panel (e.g. `a_z`).
    pub title: String,
    /// Label of the y axis, with the unit.
    pub y_label: String,
    /// The curve, (x, y) in drawing order (e.g. strip theory against ω).
    pub points: Vec<(f64, f64)>,
    /// Marked points (x, y, label), e.g. a coefficient fitted to a decay
    /// record, at its frequency.
    pub marks: Vec<(f64, f64, String)>,
}

/// A grid of panels sharing the x axis label; `columns` per row.
pub fn coefficients_svg(
    title: &str,
    subtitle: &str,
    x_label: &str,
    panels: &[CoefficientPanel],
    columns: usize,
    path: &Path,
) -> Result<(), PlotError> {
    let svg = coefficients_svg_string(title, subtitle, x_label, panels, columns)?;
    write_atomic(path, svg.as_bytes()).map_err(|source| PlotError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// [`coefficients_svg`] as SVG text.
///
/// # Errors
/// [`PlotError::Draw`] if the backend fails.
pub fn coefficients_svg_string(
    title: &str,
    subtitle: &str,
    x_label: &str,
    panels: &[CoefficientPanel],
    columns: usize,
) -> Result<String, PlotError> {
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let (pw, ph) = (420u32, 300u32);
    let width = pw * columns as u32;
    let height = 80 + ph * rows as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        let e = |x: DrawingAreaErrorKind<_>| PlotError::Draw(format!("{x:?}"));
        root.fill(&PAPER).map_err(e)?;
        let (head, body) = root.split_vertically(80);
        head.draw(&Text::new(
            title.to_string(),
            (20, 12),
            ("sans-serif", 22).into_font().color(&TEXT),
        ))
        .map_err(e)?;
        head.draw(&Text::new(
            subtitle.to_string(),
            (20, 46),
            ("sans-serif", 13).into_font().color(&TEXT),
        ))
        .map_err(e)?;
        let areas = body.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let finite: Vec<(f64, f64)> = panel
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            let all_x = finite
                .iter()
                .map(|p| p.0)
                .chain(panel.marks.iter().map(|m| m.0));
            let all_y = finite
                .iter()
                .map(|p| p.1)
                .chain(panel.marks.iter().map(|m| m.1));
            let (mut x0, mut x1) = bounds(all_x);
            let (mut y0, mut y1) = bounds(all_y);
            y0 = y0.min(0.0);
            y1 = y1.max(0.0);
            if x1 <= x0 {
                x0 -= 1.0;
                x1 += 1.0;
            }
            if y1 <= y0 {
                y0 -= 1.0;
                y1 += 1.0;
            }
            let pad = 0.08 * (y1 - y0);
            // enough decimals that six labels over the span differ
            let decimals = (-((y1 - y0 + 2.0 * pad) / 6.0).log10())
                .ceil()
                .clamp(0.0, 8.0) as usize;
            let span = y1 - y0 + 2.0 * pad;
            let y_fmt = move |v: &f64| {
                // a tick at round-off from zero is zero (and −0 is 0)
                let v = if v.abs() < 1e-6 * span { 0.0 } else { *v + 0.0 };
                if decimals > 4 {
                    format!("{v:.1e}")
                } else {
                    format!("{v:.decimals$}")
                }
            };
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .caption(&panel.title, ("sans-serif", 15).into_font().color(&TEXT))
                .x_label_area_size(34)
                .y_label_area_size(62)
                .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
                .map_err(e)?;
            chart
                .configure_mesh()
                .bold_line_style(MAJOR)
                .light_line_style(MINOR)
                .x_desc(x_label)
                .y_desc(panel.y_label.as_str())
                .label_style(("sans-serif", 11).into_font().color(&TEXT))
                .axis_desc_style(("sans-serif", 12).into_font().color(&TEXT))
                .x_labels(6)
                .y_labels(6)
                .y_label_formatter(&y_fmt)
                .draw()
                .map_err(e)?;
            chart
                .draw_series(LineSeries::new(
                    finite.clone(),
                    INK_SOLUTION.stroke_width(2),
                ))
                .map_err(e)?;
            for (x, y, label) in &panel.marks {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (*x, *y),
                        5,
                        INK_RECORD.filled(),
                    )))
                    .map_err(e)?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        label.clone(),
                        (*x, *y),
                        ("sans-serif", 11).into_font().color(&INK_RECORD),
                    )))
                    .map_err(e)?;
            }
        }
        root.present().map_err(e)?;
    }
    Ok(svg)
}

fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if lo > hi { (0.0, 1.0) } else { (lo, hi) }
}

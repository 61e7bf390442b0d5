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
    /// Label of the y axis, with the unit (`[-]` when non-dimensional).
    pub y_label: String,
    /// The curve, (x, y) in drawing order (e.g. strip theory against ω).
    pub points: Vec<(f64, f64)>,
    /// Marked points (x, y, source), e.g. a coefficient fitted to a decay
    /// record, at its frequency. Each source has its colour and an entry in
    /// the picture's legend; its name is also written beside each of its
    /// points, clear of every marker and of the other names.
    pub marks: Vec<(f64, f64, String)>,
}

/// The inks of the marked sources, in the order of their first appearance.
const SOURCE_INKS: [RGBColor; 5] = [
    INK_RECORD,
    RGBColor(0, 125, 60),
    RGBColor(130, 50, 160),
    RGBColor(215, 115, 0),
    RGBColor(0, 130, 150),
];

/// Radius of a marker (px).
const MARK_R: i32 = 5;
/// Font size of the names beside the markers (px).
const MARK_FONT: i32 = 11;

/// The box (left, top, right, bottom; px) of a name of `chars` characters
/// at `(x, y)`, anchored at its left (`left`) or right end, centred
/// vertically.
fn label_box(x: i32, y: i32, chars: usize, left: bool) -> [i32; 4] {
    // a generous width per character of the sans-serif font
    let w = (chars as f64 * 0.62 * MARK_FONT as f64).ceil() as i32;
    let h = MARK_FONT + 2;
    if left {
        [x, y - h / 2, x + w, y + h / 2]
    } else {
        [x - w, y - h / 2, x, y + h / 2]
    }
}

fn overlaps(a: &[i32; 4], b: &[i32; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Where the name of each marker goes: right of its marker, or left when
/// it would leave `bounds` (left, right; px); moved down (then up) by a
/// line until it covers no marker and no name placed before. Returns
/// (x, y, anchored left) per marker.
pub(crate) fn place_labels(
    markers: &[(i32, i32)],
    names: &[&str],
    bounds: (i32, i32),
) -> Vec<(i32, i32, bool)> {
    let marker_boxes: Vec<[i32; 4]> = markers
        .iter()
        .map(|&(x, y)| {
            [
                x - MARK_R - 1,
                y - MARK_R - 1,
                x + MARK_R + 1,
                y + MARK_R + 1,
            ]
        })
        .collect();
    let mut placed: Vec<[i32; 4]> = Vec::new();
    let mut out = Vec::new();
    let gap = MARK_R + 4;
    for (&(x, y), name) in markers.iter().zip(names) {
        let chars = name.chars().count();
        let right_fits = label_box(x + gap, y, chars, true)[2] <= bounds.1;
        let (lx, left) = if right_fits || x - gap - (chars as i32 * 7) < bounds.0 {
            (x + gap, true)
        } else {
            (x - gap, false)
        };
        let step = MARK_FONT + 3;
        let mut choice = (lx, y, left);
        for k in 0..12 {
            // 0, +1, −1, +2, −2 … lines
            let dy = if k % 2 == 0 { k / 2 } else { -(k / 2 + 1) } * step;
            let b = label_box(lx, y + dy, chars, left);
            if !marker_boxes.iter().any(|m| overlaps(&b, m))
                && !placed.iter().any(|p| overlaps(&b, p))
            {
                choice = (lx, y + dy, left);
                break;
            }
        }
        placed.push(label_box(choice.0, choice.1, chars, choice.2));
        out.push(choice);
    }
    out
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
            (20, 40),
            ("sans-serif", 13).into_font().color(&TEXT),
        ))
        .map_err(e)?;
        // the legend: one entry per marked source
        let mut sources: Vec<String> = Vec::new();
        for m in panels.iter().flat_map(|p| &p.marks) {
            let name = m.2.trim().to_string();
            if !sources.contains(&name) {
                sources.push(name);
            }
        }
        let ink = |name: &str| {
            let k = sources.iter().position(|s| s == name.trim()).unwrap_or(0);
            SOURCE_INKS[k % SOURCE_INKS.len()]
        };
        if !sources.is_empty() {
            let mut lx = 20;
            head.draw(&Text::new(
                "marked:".to_string(),
                (lx, 58),
                ("sans-serif", 12).into_font().color(&TEXT),
            ))
            .map_err(e)?;
            lx += 56;
            for s in &sources {
                head.draw(&Circle::new((lx, 65), MARK_R, ink(s).filled()))
                    .map_err(e)?;
                head.draw(&Text::new(
                    s.clone(),
                    (lx + 10, 58),
                    ("sans-serif", 12).into_font().color(&TEXT),
                ))
                .map_err(e)?;
                lx += 30 + (s.chars().count() as f64 * 7.0) as i32;
            }
        }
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
                        MARK_R,
                        ink(label).filled(),
                    )))
                    .map_err(e)?;
            }
            // the names beside the markers, in picture pixels
            let markers: Vec<(i32, i32)> = panel
                .marks
                .iter()
                .map(|(x, y, _)| chart.backend_coord(&(*x, *y)))
                .collect();
            let names: Vec<&str> = panel.marks.iter().map(|m| m.2.trim()).collect();
            let (xr, _) = chart.plotting_area().get_pixel_range();
            let spots = place_labels(&markers, &names, (xr.start, xr.end));
            for ((name, (lx, ly, left)), _) in names.iter().zip(spots).zip(&markers) {
                use plotters::style::text_anchor::{HPos, Pos, VPos};
                let h = if left { HPos::Left } else { HPos::Right };
                root.draw(&Text::new(
                    name.to_string(),
                    (lx, ly),
                    ("sans-serif", MARK_FONT)
                        .into_font()
                        .color(&ink(name))
                        .pos(Pos::new(h, VPos::Center)),
                ))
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

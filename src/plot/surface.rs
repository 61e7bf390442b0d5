//! The restoring-force surface as a picture (Masri & Caughey 1979): the
//! binned mean of the missing force over displacement × velocity as a
//! diverging colour map (blue negative, white zero, red positive; empty
//! bins paper), the samples' trajectory over it in grey, axes labelled
//! with the channel and its units, and the colour scale labelled with the
//! force unit. Entry point: [`surface_svg`].

use crate::diagnose::surface::ForceSurface;
use std::fmt::Write;

const W: f64 = 640.0;
const H: f64 = 520.0;
const LEFT: f64 = 80.0;
const TOP: f64 = 60.0;
const PW: f64 = 420.0;
const PH: f64 = 380.0;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Diverging colour of `v` in [−1, 1]: blue – white – red.
fn colour(v: f64) -> String {
    let v = v.clamp(-1.0, 1.0);
    let (r, g, b) = if v >= 0.0 {
        (255.0, 255.0 * (1.0 - v), 255.0 * (1.0 - v))
    } else {
        (255.0 * (1.0 + v), 255.0 * (1.0 + v), 255.0)
    };
    format!("rgb({:.0},{:.0},{:.0})", r, g, b)
}

fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let step = super::nice_step(hi - lo, 5.0);
    let first = (lo / step).ceil();
    let mut out = Vec::new();
    // each tick as a whole multiple of the step (no accumulated round-off,
    // so the tick at zero is exactly 0)
    let mut k = 0.0;
    while (first + k) * step <= hi + 1e-9 * step && out.len() < 20 {
        out.push((first + k) * step);
        k += 1.0;
    }
    out
}

fn label(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e-2 && v.abs() < 1e4 {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.1e}")
    }
}

/// SVG text of the surface; `title` heads it (e.g. the record and what
/// the analysis says).
pub fn surface_svg(s: &ForceSurface, title: &str) -> String {
    let nx = s.x_edges.len().saturating_sub(1).max(1);
    let nv = s.v_edges.len().saturating_sub(1).max(1);
    let (x0, x1) = (s.x_edges[0], s.x_edges[nx]);
    let (v0, v1) = (s.v_edges[0], s.v_edges[nv]);
    let sx = |x: f64| LEFT + (x - x0) / (x1 - x0).max(1e-300) * PW;
    let sy = |v: f64| TOP + PH - (v - v0) / (v1 - v0).max(1e-300) * PH;
    let fmax = s
        .mean
        .iter()
        .flatten()
        .fold(0.0f64, |a, &b| a.max(b.abs()))
        .max(1e-300);
    let mut o = String::new();
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(o, r##"<rect width="{W}" height="{H}" fill="#fcf9ee"/>"##);
    let _ = writeln!(
        o,
        r##"<text x="{LEFT}" y="24" font-size="14" fill="#3c281e">{}</text>"##,
        esc(title)
    );
    let _ = writeln!(
        o,
        r##"<text x="{LEFT}" y="42" font-size="11" fill="#3c281e">missing force {} in the `{}` equation, binned mean over {} × {} bins; grey: the samples' trajectory</text>"##,
        esc(&s.quantity),
        esc(&s.channel),
        nx,
        nv
    );
    // cells
    for ix in 0..nx {
        for iv in 0..nv {
            let b = ix * nv + iv;
            let Some(m) = s.mean.get(b).copied().flatten() else {
                continue;
            };
            let (xa, xb) = (sx(s.x_edges[ix]), sx(s.x_edges[ix + 1]));
            let (ya, yb) = (sy(s.v_edges[iv + 1]), sy(s.v_edges[iv]));
            let _ = writeln!(
                o,
                r#"<rect x="{xa:.1}" y="{ya:.1}" width="{:.1}" height="{:.1}" fill="{}"><title>{} samples, mean {:.3e} {}</title></rect>"#,
                xb - xa,
                yb - ya,
                colour(m / fmax),
                s.count[b],
                m,
                esc(&s.force_unit)
            );
        }
    }
    // trajectory (at most 4000 points)
    let step = (s.samples.len() / 4000).max(1);
    let pts: Vec<String> = s
        .samples
        .iter()
        .step_by(step)
        .map(|p| format!("{:.1},{:.1}", sx(p[0]), sy(p[1])))
        .collect();
    if !pts.is_empty() {
        let _ = writeln!(
            o,
            r##"<polyline points="{}" fill="none" stroke="#555" stroke-opacity="0.45" stroke-width="0.7"/>"##,
            pts.join(" ")
        );
    }
    // frame, axes, ticks
    let _ = writeln!(
        o,
        r##"<rect x="{LEFT}" y="{TOP}" width="{PW}" height="{PH}" fill="none" stroke="#3c281e"/>"##
    );
    for x in ticks(x0, x1) {
        let px = sx(x);
        let _ = writeln!(
            o,
            r##"<line x1="{px:.1}" y1="{}" x2="{px:.1}" y2="{}" stroke="#3c281e"/><text x="{px:.1}" y="{}" text-anchor="middle">{}</text>"##,
            TOP + PH,
            TOP + PH + 5.0,
            TOP + PH + 18.0,
            label(x)
        );
    }
    for v in ticks(v0, v1) {
        let py = sy(v);
        let _ = writeln!(
            o,
            r##"<line x1="{}" y1="{py:.1}" x2="{LEFT}" y2="{py:.1}" stroke="#3c281e"/><text x="{}" y="{:.1}" text-anchor="end">{}</text>"##,
            LEFT - 5.0,
            LEFT - 8.0,
            py + 4.0,
            label(v)
        );
    }
    let _ = writeln!(
        o,
        r##"<text x="{}" y="{}" text-anchor="middle">{} ({})</text>"##,
        LEFT + PW / 2.0,
        TOP + PH + 38.0,
        esc(&s.channel),
        esc(&s.x_unit)
    );
    let _ = writeln!(
        o,
        r##"<text transform="translate({},{}) rotate(-90)" text-anchor="middle">{}′ ({})</text>"##,
        LEFT - 58.0,
        TOP + PH / 2.0,
        esc(&s.channel),
        esc(&s.v_unit)
    );
    // colour scale
    let cx = LEFT + PW + 30.0;
    let steps = 40;
    for k in 0..steps {
        let v = 1.0 - 2.0 * (k as f64 + 0.5) / steps as f64;
        let _ = writeln!(
            o,
            r#"<rect x="{cx}" y="{:.1}" width="18" height="{:.1}" fill="{}"/>"#,
            TOP + PH * k as f64 / steps as f64,
            PH / steps as f64 + 0.3,
            colour(v)
        );
    }
    let _ = writeln!(
        o,
        r##"<rect x="{cx}" y="{TOP}" width="18" height="{PH}" fill="none" stroke="#3c281e"/>"##
    );
    for (frac, v) in [(0.0, fmax), (0.5, 0.0), (1.0, -fmax)] {
        let _ = writeln!(
            o,
            r##"<text x="{}" y="{:.1}">{}</text>"##,
            cx + 24.0,
            TOP + PH * frac + 4.0,
            label(v)
        );
    }
    let _ = writeln!(
        o,
        r##"<text transform="translate({},{}) rotate(-90)" text-anchor="middle">{} ({})</text>"##,
        cx + 90.0,
        TOP + PH / 2.0,
        esc(&s.quantity),
        esc(&s.force_unit)
    );
    let _ = writeln!(
        o,
        r##"<text x="{LEFT}" y="{}" font-size="10" fill="#3c281e">{}</text>"##,
        H - 12.0,
        esc(&s.method)
    );
    o.push_str("</svg>\n");
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::surface::{SurfaceInput, SurfaceOptions, force_surface, tests::case};

    #[test]
    fn the_picture_has_cells_trajectory_and_labels() {
        let (t, r, x, v) = case(&|x, _| -4000.0 * x * x * x, 1e-5, 1);
        let input = SurfaceInput {
            channel: "z",
            unit: "m",
            t: &t,
            r: &r,
            x: &x,
            v: &v,
            omega_n: 5.4,
            zeta: 0.05,
            inertia: Some((60.0, "kp")),
        };
        let s = force_surface(&input, 1e-5, &SurfaceOptions::default()).unwrap();
        let svg = surface_svg(&s, "test1.csv: a cubic restoring");
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("<polyline"));
        assert!(svg.contains("z (m)") && svg.contains("z′ (m/s)") && svg.contains("ΔF (kp)"));
        let cells = svg.matches("samples, mean").count();
        assert_eq!(cells, s.mean.iter().flatten().count());
        assert!(cells > 20);
    }
}

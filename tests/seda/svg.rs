//! A small reader for the SVG files seda writes, so that tests can assert
//! what a picture shows — its lanes (one rotated y-axis label per lane),
//! channel and axis labels, legend text, and its curves (polylines with
//! many points, inside a plot area) — rather than only that it ends in
//! `</svg>`.
//!
//! A plot area is found from the chart's mesh: the vertical grid lines of a
//! panel share one top and bottom, the horizontal ones one left and right.

#![allow(dead_code)]

use std::path::Path;

/// A text element: its content (entities decoded) and whether it is
/// rotated (a y-axis label).
#[derive(Debug, Clone)]
pub struct Text {
    pub content: String,
    pub rotated: bool,
    /// The anchor point (NaN where the element has none).
    pub x: f64,
    pub y: f64,
    /// `start`, `middle` or `end` (empty where not given).
    pub anchor: String,
    /// Font size (px; NaN where not given).
    pub size: f64,
}

impl Text {
    /// An estimate of the text's box (left, top, right, bottom): about
    /// 0.6 of the font size per character, the font size high, centred on
    /// the anchor's line.
    pub fn bounds(&self) -> [f64; 4] {
        let w = 0.6 * self.size * self.content.chars().count() as f64;
        let (l, r) = match self.anchor.as_str() {
            "end" => (self.x - w, self.x),
            "middle" => (self.x - w / 2.0, self.x + w / 2.0),
            _ => (self.x, self.x + w),
        };
        [l, self.y - self.size / 2.0, r, self.y + self.size / 2.0]
    }
}

/// A rectangle in picture coordinates (y downwards).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Area {
    pub left: f64,
    pub top: f64,
    pub right: f64,
    pub bottom: f64,
}

impl Area {
    pub fn width(&self) -> f64 {
        self.right - self.left
    }
    pub fn height(&self) -> f64 {
        self.bottom - self.top
    }
    /// Contains the point, allowing `tol` pixels for stroke rounding.
    pub fn contains(&self, (x, y): (f64, f64), tol: f64) -> bool {
        x >= self.left - tol
            && x <= self.right + tol
            && y >= self.top - tol
            && y <= self.bottom + tol
    }
}

#[derive(Debug, Clone)]
pub struct Svg {
    pub source: String,
    pub width: f64,
    pub height: f64,
    pub texts: Vec<Text>,
    pub polylines: Vec<Vec<(f64, f64)>>,
    /// `<line>` elements as (x1, y1, x2, y2).
    pub lines: Vec<[f64; 4]>,
    /// The `<path …>` tags, attributes and all.
    pub paths: Vec<String>,
    pub circles: usize,
    /// The circles as (cx, cy, r), in document order.
    pub circle_list: Vec<(f64, f64, f64)>,
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')?;
    Some(tag[i..i + j].to_string())
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name)
        .and_then(|v| v.trim_end_matches("px").parse().ok())
        .unwrap_or(f64::NAN)
}

fn decode(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

/// Minimal well-formedness: every opened element is closed, in order.
pub fn well_formed(svg: &str) -> bool {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        rest = &rest[i + 1..];
        let Some(j) = rest.find('>') else {
            return false;
        };
        let tag = &rest[..j];
        rest = &rest[j + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            if stack.pop().as_deref() != Some(name.trim()) {
                return false;
            }
        } else if !tag.ends_with('/') {
            let name = tag.split_whitespace().next().unwrap_or("").to_string();
            stack.push(name);
        }
    }
    stack.is_empty()
}

impl Svg {
    /// Read and parse `path`; panics unless it is a well-formed SVG with a
    /// finite size.
    pub fn read(path: &Path) -> Svg {
        let s = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        Svg::parse(&s)
    }

    pub fn parse(s: &str) -> Svg {
        assert!(
            s.starts_with("<svg"),
            "not an SVG: {}",
            &s[..s.len().min(80)]
        );
        assert!(well_formed(s), "SVG not well formed");
        let head = &s[..s.find('>').unwrap()];
        let (width, height) = (num(head, "width"), num(head, "height"));
        assert!(width > 0.0 && height > 0.0, "SVG size {width} × {height}");
        let mut svg = Svg {
            source: s.to_string(),
            width,
            height,
            texts: Vec::new(),
            polylines: Vec::new(),
            lines: Vec::new(),
            paths: Vec::new(),
            circles: 0,
            circle_list: Vec::new(),
        };
        let mut rest = s;
        while let Some(i) = rest.find('<') {
            rest = &rest[i + 1..];
            let j = rest.find('>').unwrap();
            let tag = &rest[..j];
            rest = &rest[j + 1..];
            let name = tag.split_whitespace().next().unwrap_or("");
            match name {
                "text" => {
                    let end = rest.find("</text>").expect("text closed");
                    // nested <tspan> are flattened
                    let mut content = String::new();
                    let mut inner = &rest[..end];
                    while let Some(k) = inner.find('<') {
                        content.push_str(&inner[..k]);
                        inner = &inner[inner[k..].find('>').map_or(inner.len(), |e| k + e + 1)..];
                    }
                    content.push_str(inner);
                    svg.texts.push(Text {
                        content: decode(content.trim()),
                        rotated: attr(tag, "transform").is_some_and(|t| t.contains("rotate")),
                        x: num(tag, "x"),
                        y: num(tag, "y"),
                        anchor: attr(tag, "text-anchor").unwrap_or_default(),
                        size: num(tag, "font-size"),
                    });
                }
                "polyline" => {
                    let pts = attr(tag, "points").unwrap_or_default();
                    let p: Vec<(f64, f64)> = pts
                        .split_whitespace()
                        .map(|xy| {
                            let (x, y) = xy.split_once(',').expect("x,y");
                            (x.parse().unwrap(), y.parse().unwrap())
                        })
                        .collect();
                    svg.polylines.push(p);
                }
                "line" => svg.lines.push([
                    num(tag, "x1"),
                    num(tag, "y1"),
                    num(tag, "x2"),
                    num(tag, "y2"),
                ]),
                "path" => svg.paths.push(tag.to_string()),
                "circle" => {
                    svg.circles += 1;
                    svg.circle_list
                        .push((num(tag, "cx"), num(tag, "cy"), num(tag, "r")));
                }
                _ => {}
            }
        }
        svg
    }

    /// Some text element contains `s`.
    pub fn has_text(&self, s: &str) -> bool {
        self.texts.iter().any(|t| t.content.contains(s))
    }

    /// Require every one of `wanted` to appear in some text element.
    pub fn assert_texts(&self, wanted: &[&str]) {
        for w in wanted {
            assert!(
                self.has_text(w),
                "no text `{w}` in the picture; it has {:?}",
                self.texts.iter().map(|t| &t.content).collect::<Vec<_>>()
            );
        }
    }

    /// The rotated labels (one per lane or panel), in document order.
    pub fn y_labels(&self) -> Vec<&str> {
        self.texts
            .iter()
            .filter(|t| t.rotated)
            .map(|t| t.content.as_str())
            .collect()
    }

    /// The numbers written left of a plot area, level with it: its y-axis
    /// tick labels, top to bottom.
    pub fn y_ticks(&self, area: &Area) -> Vec<f64> {
        self.texts
            .iter()
            .filter(|t| !t.rotated && t.x <= area.left + 1.0 && t.x >= area.left - 60.0)
            .filter(|t| t.y >= area.top - 6.0 && t.y <= area.bottom + 6.0)
            .filter_map(|t| t.content.parse::<f64>().ok())
            .collect()
    }

    /// The curves: polylines of at least `min_points` points.
    pub fn curves(&self, min_points: usize) -> Vec<&Vec<(f64, f64)>> {
        self.polylines
            .iter()
            .filter(|p| p.len() >= min_points)
            .collect()
    }

    /// The plot areas: each pairs a group of vertical grid lines (same top
    /// and bottom) with a group of horizontal ones (same left and right),
    /// at least two of each inside the other; at least 40 px each way.
    pub fn plot_areas(&self) -> Vec<Area> {
        use std::collections::BTreeMap;
        let key = |a: f64, b: f64| {
            (
                (a.min(b) * 2.0).round() as i64,
                (a.max(b) * 2.0).round() as i64,
            )
        };
        let mut vert: BTreeMap<(i64, i64), Vec<f64>> = BTreeMap::new();
        let mut horiz: BTreeMap<(i64, i64), Vec<f64>> = BTreeMap::new();
        for &[x1, y1, x2, y2] in &self.lines {
            if x1 == x2 && (y1 - y2).abs() >= 40.0 {
                vert.entry(key(y1, y2)).or_default().push(x1);
            } else if y1 == y2 && (x1 - x2).abs() >= 40.0 {
                horiz.entry(key(x1, x2)).or_default().push(y1);
            }
        }
        let mut areas = Vec::new();
        for (&(t, b), xs) in &vert {
            let (top, bottom) = (t as f64 / 2.0, b as f64 / 2.0);
            for (&(l, r), ys) in &horiz {
                let (left, right) = (l as f64 / 2.0, r as f64 / 2.0);
                // panels side by side share a row's vertical extent, lanes
                // one above another a column's horizontal one: take the
                // lines of each group that fall inside the other
                let xs_in = xs.iter().filter(|&&x| x >= left - 1.0 && x <= right + 1.0);
                let ys_in = ys.iter().filter(|&&y| y >= top - 1.0 && y <= bottom + 1.0);
                if xs_in.count() >= 2 && ys_in.count() >= 2 {
                    areas.push(Area {
                        left,
                        top,
                        right,
                        bottom,
                    });
                }
            }
        }
        areas
    }

    /// Every curve (≥ `min_points` points) lies inside one plot area, spans
    /// at least `span` of that area's width and is not flat; returns the
    /// number of curves.
    pub fn assert_curves_inside(&self, min_points: usize, span: f64) -> usize {
        let areas = self.plot_areas();
        assert!(!areas.is_empty(), "no plot area found");
        let curves = self.curves(min_points);
        for (k, c) in curves.iter().enumerate() {
            let area = areas
                .iter()
                .find(|a| c.iter().all(|&p| a.contains(p, 1.5)))
                .unwrap_or_else(|| {
                    panic!(
                        "curve {k} ({} points) lies in no plot area of {areas:?}",
                        c.len()
                    )
                });
            let (x0, x1) = c
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.0), b.max(p.0))
                });
            let (y0, y1) = c
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.1), b.max(p.1))
                });
            assert!(
                x1 - x0 >= span * area.width(),
                "curve {k} spans {} of {} px",
                x1 - x0,
                area.width()
            );
            assert!(y1 - y0 > 2.0, "curve {k} is flat");
        }
        curves.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-lane chart: vertical grid lines per lane, horizontal ones
    /// shared by both lanes' width; one curve in each lane.
    fn chart(second_curve: &str) -> String {
        let mut s =
            String::from(r#"<svg width="400" height="300" xmlns="http://www.w3.org/2000/svg">"#);
        for (top, bottom) in [(10, 130), (160, 280)] {
            for x in [50, 150, 250, 350] {
                s += &format!(r#"<line x1="{x}" y1="{bottom}" x2="{x}" y2="{top}"/>"#);
            }
            for y in [top, (top + bottom) / 2, bottom] {
                s += &format!(r#"<line x1="50" y1="{y}" x2="350" y2="{y}"/>"#);
            }
        }
        s += r#"<text transform="rotate(270, 10, 70)">z [m]</text><text>t &amp; more</text>"#;
        let first: String = (0..=30)
            .map(|i| format!("{},{} ", 50 + 10 * i, 70 + (i % 5) * 10))
            .collect();
        s += &format!(r#"<polyline points="{first}"/><polyline points="{second_curve}"/></svg>"#);
        s
    }

    #[test]
    fn finds_lanes_labels_and_curves() {
        let second: String = (0..=30)
            .map(|i| format!("{},{} ", 50 + 10 * i, 200 + (i % 3) * 10))
            .collect();
        let svg = Svg::parse(&chart(&second));
        assert_eq!(svg.plot_areas().len(), 2, "{:?}", svg.plot_areas());
        assert_eq!(svg.y_labels(), ["z [m]"]);
        assert!(svg.has_text("t & more"));
        assert_eq!(svg.assert_curves_inside(20, 0.9), 2);
    }

    #[test]
    #[should_panic(expected = "lies in no plot area")]
    fn a_curve_across_two_lanes_is_refused() {
        let second: String = (0..=30)
            .map(|i| format!("{},{} ", 50 + 10 * i, 100 + i * 5))
            .collect();
        Svg::parse(&chart(&second)).assert_curves_inside(20, 0.9);
    }

    #[test]
    #[should_panic(expected = "not well formed")]
    fn an_unclosed_element_is_refused() {
        Svg::parse(r#"<svg width="1" height="1"><g></svg>"#);
    }
}

//! Hull files: the YAML schema, its validation with file:line:column
//! positions, and the construction of a [`Hull`] (stations with their
//! contours and conformal mappings). The format is documented in
//! `diagrams/hulls/README.md`.
//!
//! A hull is given either by `offsets` (a half-section contour per station,
//! mapped by [`Mapping::close_fit`]) or by `coefficients` (Beukelman's
//! multi-coefficient mappings, REFERENCE §2, Table 1). Every error found
//! is reported, not only the first; unknown keys get a "did you mean".
//!
//! This module owns the file format and its checks, and the making of
//! each [`HullStation`]: for offsets, the waterline half-breadth, the
//! immersed contour resampled and mapped by the nearest of the close fit
//! with `close_fit_terms` coefficients (default
//! [`DEFAULT_CLOSE_FIT_TERMS`], [`Mapping::close_fit`]; fewer where that
//! loops) and the Lewis form of the section's beam, draught and area, with
//! its fit error; for coefficients, the mapping of Beukelman's Table 1 form
//! ([`Mapping::from_coefficients`], M = y_w / (1 + Σa)) and a contour drawn
//! from it for the exact hydrostatics; in both cases a section too narrow
//! or too shallow is kept as degenerate (no mapping, no added mass). The
//! hull is SI, in the axes of [`super::hull`] (x from the aft
//! perpendicular forward, z up from the base line, the design waterline
//! at z = T); density and gravity default to [`DEFAULT_DENSITY`] and
//! [`DEFAULT_G`]. Findings that do not stop the use of the hull (loops,
//! poor fits, a hull that would not float at its draught with its mass)
//! are the hull's `warnings`. No paper equations are implemented here:
//! the physics is in [`super::section`] and [`super::hull`].

use super::section::{Mapping, SectionError};
use crate::source::{Diagnostic, Diagnostics, Pos, nearest};
use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_saphyr::{Location, Spanned};
use std::fmt;
use std::path::Path;

pub use super::hull::{Appendage, BilgeKeels, Hull, HullStation, RollProperties};

/// Default water density (kg/m³): fresh water, as in a towing tank.
pub const DEFAULT_DENSITY: f64 = 1000.0;
/// Default acceleration of gravity (m/s²), the standard value.
pub const DEFAULT_G: f64 = 9.80665;
/// Default number of close-fit coefficients a1 … a_{2N−1} for offsets.
pub const DEFAULT_CLOSE_FIT_TERMS: usize = 8;
/// Points the immersed part of an offset section is resampled to (equally
/// spaced along the polygon through the offsets) for the close fit.
const FIT_POINTS: usize = 41;
/// A section whose waterline half-breadth is below this fraction of the
/// hull's largest, or whose immersed depth is below this fraction of the
/// draught, is an end: no mapping.
const DEGENERATE: f64 = 0.01;
/// Points on a mapped contour from the keel to the waterline.
const MAPPING_POINTS: usize = 361;
/// Height of the wall-sided extension of a coefficient section above the
/// waterline, as a fraction of the draught.
const WALL_ABOVE: f64 = 1.0;

const TOP_KEYS: &[&str] = &[
    "name",
    "description",
    "lpp",
    "draught",
    "density",
    "g",
    "mass",
    "displacement",
    "kg",
    "lcg",
    "kyy",
    "kyy_over_lpp",
    "speed",
    "stations",
    "close_fit_terms",
    "offsets",
    "coefficients",
    "roll",
];
const OFFSET_KEYS: &[&str] = &["x", "station", "points", "bilge_radius"];
const COEFF_KEYS: &[&str] = &["x", "station", "half_breadth", "a", "bilge_radius"];
const ROLL_KEYS: &[&str] = &["kxx", "kxx_over_beam", "bilge_keels", "appendages"];
const KEEL_KEYS: &[&str] = &["length", "breadth", "x_mid", "girth"];
const APPENDAGE_KEYS: &[&str] = &["kind", "area", "x"];
const SPEED_KEYS: &[&str] = &["v", "fn"];
const FORMAT_DOC: &str = "diagrams/hulls/README.md";

/// A YAML node with the source position of every value.
#[derive(Debug, Clone)]
enum Node {
    Null,
    Bool,
    Num(f64),
    Str(String),
    Seq(Vec<Spanned<Node>>),
    Map(Vec<(Spanned<String>, Spanned<Node>)>),
}

impl Node {
    fn kind(&self) -> &'static str {
        match self {
            Node::Null => "nothing",
            Node::Bool => "a boolean",
            Node::Num(_) => "a number",
            Node::Str(_) => "a string",
            Node::Seq(_) => "a list",
            Node::Map(_) => "a mapping",
        }
    }
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Node;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a YAML value")
            }
            fn visit_bool<E: de::Error>(self, _: bool) -> Result<Node, E> {
                Ok(Node::Bool)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Node, E> {
                Ok(Node::Num(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Node, E> {
                Ok(Node::Num(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Node, E> {
                Ok(Node::Num(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Node, E> {
                Ok(Node::Str(v.to_string()))
            }
            fn visit_string<E: de::Error>(self, v: String) -> Result<Node, E> {
                Ok(Node::Str(v))
            }
            fn visit_unit<E: de::Error>(self) -> Result<Node, E> {
                Ok(Node::Null)
            }
            fn visit_none<E: de::Error>(self) -> Result<Node, E> {
                Ok(Node::Null)
            }
            fn visit_some<D2: Deserializer<'de>>(self, d: D2) -> Result<Node, D2::Error> {
                Node::deserialize(d)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<Node, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = s.next_element::<Spanned<Node>>()? {
                    v.push(x);
                }
                Ok(Node::Seq(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Node, A::Error> {
                let mut v = Vec::new();
                while let Some(k) = m.next_key::<Spanned<String>>()? {
                    v.push((k, m.next_value::<Spanned<Node>>()?));
                }
                Ok(Node::Map(v))
            }
        }
        d.deserialize_any(V)
    }
}

type SNode = Spanned<Node>;

struct Ctx<'a> {
    path: &'a Path,
    diags: Diagnostics,
}

impl Ctx<'_> {
    fn pos(&self, loc: &Location) -> Option<Pos> {
        (loc.line() > 0).then(|| Pos::new(self.path, loc.line() as usize, loc.column() as usize))
    }
    fn error(&mut self, loc: &Location, msg: impl Into<String>, help: impl Into<String>) {
        self.diags
            .push(Diagnostic::error(self.pos(loc), msg).with_help(help));
    }
    fn warn(&mut self, loc: &Location, msg: impl Into<String>, help: impl Into<String>) {
        self.diags
            .push(Diagnostic::warning(self.pos(loc), msg).with_help(help));
    }

    /// The fields of a mapping, each known key once; unknown keys and
    /// duplicates are reported. `None` if the node is not a mapping.
    fn fields<'n>(
        &mut self,
        node: &'n SNode,
        known: &[&'static str],
        what: &str,
    ) -> Option<Fields<'n>> {
        let Node::Map(entries) = &node.value else {
            self.error(
                &node.referenced,
                format!("{what} must be a mapping, found {}", node.value.kind()),
                format!("write {what} as `key: value` lines; see {FORMAT_DOC}"),
            );
            return None;
        };
        let mut out = Fields {
            loc: node.referenced,
            entries: Vec::new(),
        };
        for (k, v) in entries {
            let key = k.value.trim();
            if !known.contains(&key) {
                let help = match nearest(key, known.iter().copied()) {
                    Some(n) => format!("did you mean `{n}`?"),
                    None => format!("{what} takes: {}", known.join(", ")),
                };
                self.error(
                    &k.referenced,
                    format!("unknown key `{key}` in {what}"),
                    help,
                );
            } else if out.entries.iter().any(|(n, _, _)| *n == key) {
                self.error(
                    &k.referenced,
                    format!("`{key}` is given twice in {what}"),
                    "give each key once",
                );
            } else {
                out.entries.push((known_name(known, key), k.referenced, v));
            }
        }
        Some(out)
    }

    /// A finite number of a size a hull can have: |v| ≤ 10¹⁵ for a mass
    /// in kg, ≤ 10⁶ for anything else (lengths in m, speeds, ratios), so
    /// that the hydrostatics (volumes, moments of inertia) stay finite.
    fn number(&mut self, node: &SNode, what: &str, unit: &str) -> Option<f64> {
        let limit = if unit == "kg" { 1e15 } else { 1e6 };
        match &node.value {
            Node::Num(v) if v.is_finite() && v.abs() > limit => {
                self.error(
                    &node.referenced,
                    format!("{what} is {v:e} {unit}, beyond any hull (at most {limit:e} in size)"),
                    format!("check the value and its unit ({unit})"),
                );
                None
            }
            Node::Num(v) if v.is_finite() => Some(*v),
            Node::Num(v) => {
                self.error(
                    &node.referenced,
                    format!("{what} is {v}, not a finite number"),
                    format!("give {what} as a finite number ({unit})"),
                );
                None
            }
            other => {
                self.error(
                    &node.referenced,
                    format!("{what} must be a number ({unit}), found {}", other.kind()),
                    format!("give {what} as a number in {unit}"),
                );
                None
            }
        }
    }

    /// A finite number > 0 (or ≥ 0 with `allow_zero`).
    fn positive(&mut self, node: &SNode, what: &str, unit: &str, allow_zero: bool) -> Option<f64> {
        let v = self.number(node, what, unit)?;
        if v < 0.0 || (v == 0.0 && !allow_zero) {
            let bound = if allow_zero { "≥ 0" } else { "> 0" };
            self.error(
                &node.referenced,
                format!("{what} is {v} {unit}; it must be {bound}"),
                format!("give {what} in {unit}, {bound}"),
            );
            return None;
        }
        Some(v)
    }

    fn integer(&mut self, node: &SNode, what: &str, lo: usize, hi: usize) -> Option<usize> {
        let v = self.number(node, what, "a whole number")?;
        if v.fract() != 0.0 || v < lo as f64 || v > hi as f64 {
            self.error(
                &node.referenced,
                format!("{what} is {v}; it must be a whole number from {lo} to {hi}"),
                format!("give {what} as a whole number in {lo}..={hi}"),
            );
            return None;
        }
        Some(v as usize)
    }
}

fn known_name(known: &[&'static str], key: &str) -> &'static str {
    known.iter().find(|k| **k == key).copied().unwrap_or("?")
}

struct Fields<'n> {
    /// Position of the mapping.
    loc: Location,
    entries: Vec<(&'static str, Location, &'n SNode)>,
}

impl<'n> Fields<'n> {
    fn get(&self, key: &str) -> Option<&'n SNode> {
        self.entries.iter().find(|e| e.0 == key).map(|e| e.2)
    }
    fn key_loc(&self, key: &str) -> Location {
        self.entries
            .iter()
            .find(|e| e.0 == key)
            .map(|e| e.1)
            .unwrap_or(self.loc)
    }
}

/// Where a station lies: x in m, or a station number.
enum StationAt {
    X(f64),
    Number(f64),
}

/// A section as read, before the hull is put together.
enum SectionInput {
    Offsets { points: Vec<(f64, f64)> },
    Coefficients { half_breadth: f64, a: Vec<f64> },
}

struct StationInput {
    at: StationAt,
    loc: Location,
    section: SectionInput,
    /// `bilge_radius` (m), for roll damping.
    bilge_radius: Option<f64>,
}

/// Read, validate and build a hull file.
pub fn load_hull(path: &Path) -> Result<Hull, Diagnostics> {
    let bytes = std::fs::read(path).map_err(|e| {
        Diagnostics(vec![
            Diagnostic::error(None, format!("cannot read {}: {e}", path.display()))
                .with_help("check the path"),
        ])
    })?;
    let text = crate::source::decode_utf8(path, bytes).map_err(|pos| {
        Diagnostics(vec![
            Diagnostic::error(Some(pos), "the hull file is not UTF-8 text").with_help(format!(
                "save the hull file as UTF-8 text; see {FORMAT_DOC}"
            )),
        ])
    })?;
    parse_hull(&text, path)
}

/// Validate and build a hull from the text of a hull file; `path` names
/// the file in the positions of the diagnostics. On success the hull's
/// `warnings` hold any findings that do not stop its use; on failure every
/// error found (with any warnings) is returned.
pub fn parse_hull(text: &str, path: &Path) -> Result<Hull, Diagnostics> {
    let root: SNode = match serde_saphyr::from_str(text) {
        Ok(r) => r,
        Err(e) => {
            let mut d = crate::model::yaml::yaml_error(path, &e);
            if !d.message.contains("non-finite") && !d.message.contains("duplicate") {
                d.help = Some(format!(
                    "check the YAML syntax at this position (indentation, brackets, quotes); the hull format is described in {FORMAT_DOC}"
                ));
            }
            return Err(Diagnostics(vec![d]));
        }
    };
    let mut ctx = Ctx {
        path,
        diags: Diagnostics::default(),
    };
    let hull = read_hull(&mut ctx, &root);
    match hull {
        Some(mut h) if !ctx.diags.has_errors() => {
            h.warnings = ctx.diags.0;
            Ok(h)
        }
        _ => {
            if !ctx.diags.has_errors() {
                ctx.diags.push(Diagnostic::error(
                    None,
                    format!("{} does not describe a hull", path.display()),
                ));
            }
            Err(ctx.diags)
        }
    }
}

fn read_hull(ctx: &mut Ctx, root: &SNode) -> Option<Hull> {
    if matches!(root.value, Node::Null) {
        ctx.error(
            &root.referenced,
            "the hull file is empty",
            format!("give at least lpp, draught, mass properties and stations; see {FORMAT_DOC}"),
        );
        return None;
    }
    let f = ctx.fields(root, TOP_KEYS, "the hull file")?;
    let top = f.loc;
    let require = |ctx: &mut Ctx, key: &str, help: &str| -> Option<&SNode> {
        let v = f.get(key);
        if v.is_none() {
            ctx.error(&top, format!("missing `{key}`"), help.to_string());
        }
        v
    };

    let name = match f.get("name") {
        Some(n) => match &n.value {
            Node::Str(s) => s.clone(),
            Node::Num(v) => v.to_string(),
            other => {
                ctx.error(
                    &n.referenced,
                    format!("`name` must be text, found {}", other.kind()),
                    "write name: Some hull",
                );
                String::new()
            }
        },
        None => ctx
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "hull".into()),
    };
    if let Some(d) = f.get("description")
        && !matches!(d.value, Node::Str(_))
    {
        ctx.error(
            &d.referenced,
            format!("`description` must be text, found {}", d.value.kind()),
            "write description: free text",
        );
    }
    let lpp = require(
        ctx,
        "lpp",
        "add `lpp: <m>`, the length between perpendiculars",
    )
    .and_then(|n| ctx.positive(n, "lpp", "m", false));
    let draught = require(ctx, "draught", "add `draught: <m>`, the design draught T")
        .and_then(|n| ctx.positive(n, "draught", "m", false));
    let rho = match f.get("density") {
        Some(n) => ctx.positive(n, "density", "kg/m³", false),
        None => Some(DEFAULT_DENSITY),
    };
    let g = match f.get("g") {
        Some(n) => ctx.positive(n, "g", "m/s²", false),
        None => Some(DEFAULT_G),
    };
    if let (Some(r), Some(n)) = (rho, f.get("density"))
        && !(900.0..=1100.0).contains(&r)
    {
        ctx.warn(
            &n.referenced,
            format!("density {r} kg/m³ is unlike water"),
            "fresh water is 1000 kg/m³, sea water 1025 kg/m³",
        );
    }

    // mass: a number, or `displacement: from_hull`
    enum MassSpec {
        Given(f64),
        FromHull,
    }
    let mass = match (f.get("mass"), f.get("displacement")) {
        (Some(_), Some(_)) => {
            ctx.error(
                &f.key_loc("displacement"),
                "both `mass` and `displacement` are given",
                "give either `mass: <kg>` or `displacement: from_hull` (mass = ρ∇ at the draught)",
            );
            None
        }
        (Some(m), None) => ctx.positive(m, "mass", "kg", false).map(MassSpec::Given),
        (None, Some(d)) => match &d.value {
            Node::Str(s) if s.trim() == "from_hull" => Some(MassSpec::FromHull),
            other => {
                let shown = match other {
                    Node::Str(s) => format!("`{s}`"),
                    o => o.kind().to_string(),
                };
                ctx.error(
                    &d.referenced,
                    format!("`displacement` is {shown}; the only value is `from_hull`"),
                    "write `displacement: from_hull` (mass = ρ∇ at the draught), or give `mass: <kg>` instead",
                );
                None
            }
        },
        (None, None) => {
            ctx.error(
                &top,
                "missing the mass: neither `mass` nor `displacement` is given",
                "add `mass: <kg>`, or `displacement: from_hull` for mass = ρ∇ at the draught",
            );
            None
        }
    };
    let kg = require(
        ctx,
        "kg",
        "add `kg: <m>`, the height of the CG above the base line",
    )
    .and_then(|n| ctx.positive(n, "kg", "m above the base line", false));
    enum LcgSpec {
        Given(f64, Location),
        FromHull(Location),
    }
    let lcg = require(
        ctx,
        "lcg",
        "add `lcg: <m from the AP>`, or `lcg: from_hull` for the CG above the centre of buoyancy",
    )
    .and_then(|n| match &n.value {
        Node::Str(s) if s.trim() == "from_hull" => Some(LcgSpec::FromHull(n.referenced)),
        Node::Str(s) => {
            ctx.error(
                &n.referenced,
                format!("`lcg` is `{s}`; give a number (m from the AP) or `from_hull`"),
                "`lcg: from_hull` puts the CG at the centre of buoyancy (no trim)",
            );
            None
        }
        _ => ctx
            .number(n, "lcg", "m from the aft perpendicular")
            .map(|v| LcgSpec::Given(v, n.referenced)),
    });
    let kyy = match (f.get("kyy"), f.get("kyy_over_lpp")) {
        (Some(_), Some(_)) => {
            ctx.error(
                &f.key_loc("kyy_over_lpp"),
                "both `kyy` and `kyy_over_lpp` are given",
                "give one: `kyy: <m>` or `kyy_over_lpp: <ratio>`",
            );
            None
        }
        (Some(n), None) => ctx.positive(n, "kyy", "m", false),
        (None, Some(n)) => ctx
            .positive(n, "kyy_over_lpp", "a ratio", false)
            .and_then(|r| lpp.map(|l| r * l)),
        (None, None) => {
            ctx.error(
                &top,
                "missing the pitch radius of gyration",
                "add `kyy: <m>` or `kyy_over_lpp: <ratio>` (0.25 is usual)",
            );
            None
        }
    };
    let speed = match f.get("speed") {
        None => Some(0.0),
        Some(n) => read_speed(ctx, n, lpp, g),
    };
    let n_stations = f
        .get("stations")
        .and_then(|n| ctx.integer(n, "stations", 1, 10_000));
    let terms = match f.get("close_fit_terms") {
        Some(n) => ctx.integer(n, "close_fit_terms", 1, 40),
        None => Some(DEFAULT_CLOSE_FIT_TERMS),
    };
    if f.get("close_fit_terms").is_some() && f.get("offsets").is_none() {
        ctx.warn(
            &f.key_loc("close_fit_terms"),
            "`close_fit_terms` applies to offsets only; it is ignored here",
            "remove it, or give the hull as `offsets`",
        );
    }

    // stations
    let stations_in = match (f.get("offsets"), f.get("coefficients")) {
        (Some(_), Some(_)) => {
            ctx.error(
                &f.key_loc("coefficients"),
                "both `offsets` and `coefficients` are given",
                "give the sections one way: `offsets` (contours) or `coefficients` (mappings)",
            );
            None
        }
        (Some(o), None) => read_stations(ctx, o, "offsets", draught),
        (None, Some(c)) => read_stations(ctx, c, "coefficients", draught),
        (None, None) => {
            ctx.error(
                &top,
                "no sections: neither `offsets` nor `coefficients` is given",
                format!("add `offsets:` (a contour per station) or `coefficients:` (a mapping per section); see {FORMAT_DOC}"),
            );
            None
        }
    };
    let stations_in = stations_in?;
    let roll_in = match f.get("roll") {
        Some(n) => read_roll(ctx, n),
        None => Some(RollInput::default()),
    };

    // station positions
    let mut xs = Vec::with_capacity(stations_in.len());
    for s in &stations_in {
        match s.at {
            StationAt::X(x) => xs.push(Some(x)),
            StationAt::Number(k) => match (n_stations, lpp) {
                (Some(n), Some(l)) => xs.push(Some(k * l / n as f64)),
                (None, _) if f.get("stations").is_none() => {
                    ctx.error(
                        &s.loc,
                        "`station:` needs the number of station intervals at the top level",
                        "add `stations: 20` (stations 0 = AP … 20 = FP), or give `x:` in m",
                    );
                    xs.push(None);
                }
                _ => xs.push(None),
            },
        }
    }
    if stations_in.len() < 3 {
        let loc = f
            .get("offsets")
            .or(f.get("coefficients"))
            .map(|n| n.referenced)
            .unwrap_or(top);
        ctx.error(
            &loc,
            format!("{} station(s); a hull needs at least 3", stations_in.len()),
            "give at least three stations from the stern to the bow",
        );
    }
    let mut prev: Option<f64> = None;
    for (s, x) in stations_in.iter().zip(&xs) {
        let Some(x) = *x else { continue };
        if let Some(p) = prev
            && x <= p
        {
            ctx.error(
                &s.loc,
                format!("station at x = {x} m does not lie forward of the one before (x = {p} m)"),
                "list the stations from aft to forward with x (or station numbers) increasing",
            );
        }
        prev = Some(x);
    }
    if let (Some(l), Some(first), Some(last)) = (
        lpp,
        xs.first().copied().flatten(),
        xs.last().copied().flatten(),
    ) && (last - first < 0.5 * l || last - first > 1.5 * l)
    {
        ctx.warn(
            &f.get("offsets")
                .or(f.get("coefficients"))
                .map(|n| n.referenced)
                .unwrap_or(top),
            format!(
                "the stations span {:.4} m, against L_pp = {l} m",
                last - first
            ),
            "check the units of x and lpp (both m)",
        );
    }

    // everything the construction needs must be there
    let (Some(lpp), Some(t), Some(rho), Some(g), Some(mass), Some(kg), Some(lcg), Some(kyy)) =
        (lpp, draught, rho, g, mass, kg, lcg, kyy)
    else {
        return None;
    };
    let (Some(speed), Some(terms), Some(roll_in)) = (speed, terms, roll_in) else {
        return None;
    };
    if ctx.diags.has_errors() {
        return None;
    }
    let xs: Vec<f64> = xs.into_iter().flatten().collect();

    let max_hb = stations_in
        .iter()
        .map(|s| match &s.section {
            SectionInput::Coefficients { half_breadth, .. } => *half_breadth,
            SectionInput::Offsets { points } => super::hull::half_breadth_at(points, t),
        })
        .fold(0.0, f64::max);
    if max_hb <= 0.0 {
        ctx.error(
            &top,
            "no station has any breadth at the waterline",
            "check the draught against the offsets (z above the base line)",
        );
        return None;
    }
    let mut stations = Vec::with_capacity(stations_in.len());
    let mut fitter = Fitter {
        terms,
        cache: Vec::new(),
    };
    for (s, &x) in stations_in.iter().zip(&xs) {
        stations.push(match &s.section {
            SectionInput::Coefficients { half_breadth, a } => {
                coefficient_station(ctx, s.loc, x, *half_breadth, a, t, max_hb)
            }
            SectionInput::Offsets { points } => {
                offset_station(ctx, s.loc, x, points, t, max_hb, &mut fitter)
            }
        });
    }

    let mut hull = Hull {
        name,
        lpp,
        draught: t,
        rho,
        g,
        mass: 0.0,
        kg,
        lcg: 0.0,
        kyy,
        speed,
        stations,
        roll: Default::default(),
        warnings: Vec::new(),
    };
    hull.roll = finish_roll(ctx, roll_in, &stations_in, &hull, &xs)?;
    // mass properties that come from the hull: first with the CG at the
    // mid-station, to find ∇ and the LCB
    let (lcg_value, lcg_loc) = match lcg {
        LcgSpec::Given(v, loc) => (Some(v), loc),
        LcgSpec::FromHull(loc) => (None, loc),
    };
    hull.lcg = lcg_value.unwrap_or(0.5 * (xs[0] + xs[xs.len() - 1]));
    let h = hull.hydrostatics();
    if ![h.volume, h.buoyant_mass, h.lcb]
        .iter()
        .all(|v| v.is_finite())
    {
        ctx.error(
            &top,
            format!(
                "the hydrostatics of the hull are not finite (volume {} m³, LCB {} m)",
                h.volume, h.lcb
            ),
            "check the offsets and dimensions for absurd values",
        );
        return None;
    }
    if h.volume <= 0.0 {
        ctx.error(
            &top,
            "the hull displaces no water at its draught",
            "check the draught against the offsets (z above the base line)",
        );
        return None;
    }
    if lcg_value.is_none() {
        hull.lcg = h.lcb;
    }
    hull.mass = match mass {
        MassSpec::Given(m) => {
            let rel = m / h.buoyant_mass - 1.0;
            if rel.abs() > 0.01 {
                ctx.warn(
                    &f.key_loc("mass"),
                    format!(
                        "mass {m} kg against ρ∇ = {:.4} kg at the draught ({:+.1} %): the hull would not float at its draught",
                        h.buoyant_mass,
                        100.0 * rel
                    ),
                    "check mass, density and draught; `displacement: from_hull` sets mass = ρ∇",
                );
            }
            m
        }
        MassSpec::FromHull => h.buoyant_mass,
    };
    if hull.lcg < xs[0] || hull.lcg > xs[xs.len() - 1] {
        ctx.error(
            &lcg_loc,
            format!(
                "lcg {} m lies outside the hull (stations from x = {} to {} m)",
                hull.lcg,
                xs[0],
                xs[xs.len() - 1]
            ),
            "give lcg in m from the aft perpendicular, forward positive",
        );
        return None;
    }
    if lcg_value.is_some() && (hull.lcg - h.lcb).abs() > 0.005 * lpp {
        ctx.warn(
            &lcg_loc,
            format!(
                "lcg {} m is {:.4} m from the centre of buoyancy (x = {:.4} m): the hull would trim",
                hull.lcg,
                hull.lcg - h.lcb,
                h.lcb
            ),
            "in equilibrium without trim LCG = LCB; `lcg: from_hull` sets it so",
        );
    }
    if kg > 4.0 * t {
        ctx.warn(
            &f.key_loc("kg"),
            format!("kg {kg} m is more than four draughts above the base line"),
            "kg is the height of the CG above the base line (m)",
        );
    }
    Some(hull)
}

/// The `roll:` block as read, before the positions are checked against
/// the stations.
#[derive(Default)]
struct RollInput {
    kxx: Option<f64>,
    kxx_over_beam: Option<(f64, Location)>,
    keels: Option<(BilgeKeels, Location)>,
    appendages: Vec<(Appendage, Location)>,
}

fn read_roll(ctx: &mut Ctx, n: &SNode) -> Option<RollInput> {
    let f = ctx.fields(n, ROLL_KEYS, "`roll`")?;
    let mut out = RollInput::default();
    let mut ok = true;
    match (f.get("kxx"), f.get("kxx_over_beam")) {
        (Some(_), Some(_)) => {
            ctx.error(
                &f.key_loc("kxx_over_beam"),
                "both `kxx` and `kxx_over_beam` are given in `roll`",
                "give one: `kxx: <m>` or `kxx_over_beam: <ratio>` (0.35–0.45 is usual)",
            );
            ok = false;
        }
        (Some(v), None) => match ctx.positive(v, "roll.kxx", "m", false) {
            Some(k) => out.kxx = Some(k),
            None => ok = false,
        },
        (None, Some(v)) => match ctx.positive(v, "roll.kxx_over_beam", "a ratio", false) {
            Some(k) => out.kxx_over_beam = Some((k, v.referenced)),
            None => ok = false,
        },
        (None, None) => {}
    }
    if let Some(k) = f.get("bilge_keels") {
        match ctx.fields(k, KEEL_KEYS, "`roll.bilge_keels`") {
            Some(kf) => {
                let need = |ctx: &mut Ctx, key: &str, what: &str| -> Option<f64> {
                    match kf.get(key) {
                        Some(v) => ctx.positive(v, what, "m", false),
                        None => {
                            ctx.error(
                                &kf.loc,
                                format!("missing `{key}` in `roll.bilge_keels`"),
                                format!("add `{key}: <m>`; the keels need length, breadth and x_mid; see {FORMAT_DOC}"),
                            );
                            None
                        }
                    }
                };
                let length = need(ctx, "length", "roll.bilge_keels.length");
                let breadth = need(ctx, "breadth", "roll.bilge_keels.breadth");
                let x_mid = match kf.get("x_mid") {
                    Some(v) => ctx.number(v, "roll.bilge_keels.x_mid", "m from the AP"),
                    None => {
                        ctx.error(
                            &kf.loc,
                            "missing `x_mid` in `roll.bilge_keels`",
                            "add `x_mid: <m from the AP>`, the middle of the keels",
                        );
                        None
                    }
                };
                let girth = match kf.get("girth") {
                    Some(v) => ctx
                        .positive(v, "roll.bilge_keels.girth", "m", false)
                        .map(Some),
                    None => Some(None),
                };
                match (length, breadth, x_mid, girth) {
                    (Some(length), Some(breadth), Some(x_mid), Some(girth)) => {
                        out.keels = Some((
                            BilgeKeels {
                                length,
                                breadth,
                                x_mid,
                                girth,
                            },
                            k.referenced,
                        ))
                    }
                    _ => ok = false,
                }
            }
            None => ok = false,
        }
    }
    if let Some(a) = f.get("appendages") {
        let Node::Seq(items) = &a.value else {
            ctx.error(
                &a.referenced,
                format!("`roll.appendages` must be a list, found {}", a.value.kind()),
                "write each appendage as `- {kind: skeg, area: <m²>, x: <m from the AP>}`",
            );
            return None;
        };
        for item in items {
            let Some(af) = ctx.fields(item, APPENDAGE_KEYS, "an appendage") else {
                ok = false;
                continue;
            };
            let kind = match af.get("kind").map(|k| &k.value) {
                Some(Node::Str(s)) if s.trim() == "skeg" || s.trim() == "rudder" => {
                    Some(s.trim().to_string())
                }
                Some(_) => {
                    ctx.error(
                        &af.key_loc("kind"),
                        "an appendage's `kind` must be `skeg` or `rudder`",
                        "write `kind: skeg` or `kind: rudder`",
                    );
                    None
                }
                None => {
                    ctx.error(
                        &af.loc,
                        "the appendage has no `kind`",
                        "add `kind: skeg` or `kind: rudder`",
                    );
                    None
                }
            };
            let area = match af.get("area") {
                Some(v) => ctx.positive(v, "appendage area", "m²", false),
                None => {
                    ctx.error(
                        &af.loc,
                        "the appendage has no `area`",
                        "add `area: <m²>`, its lateral area",
                    );
                    None
                }
            };
            let x = match af.get("x") {
                Some(v) => ctx.number(v, "appendage x", "m from the AP"),
                None => {
                    ctx.error(
                        &af.loc,
                        "the appendage has no `x`",
                        "add `x: <m from the AP>`, its centre",
                    );
                    None
                }
            };
            match (kind, area, x) {
                (Some(kind), Some(area), Some(x)) => out
                    .appendages
                    .push((Appendage { kind, area, x }, item.referenced)),
                _ => ok = false,
            }
        }
    }
    ok.then_some(out)
}

/// Check the `roll:` positions against the stations and build the hull's
/// [`RollProperties`].
fn finish_roll(
    ctx: &mut Ctx,
    r: RollInput,
    stations_in: &[StationInput],
    hull: &Hull,
    xs: &[f64],
) -> Option<RollProperties> {
    let (first, last) = (xs[0], xs[xs.len() - 1]);
    let mut ok = true;
    let beam = 2.0
        * hull
            .stations
            .iter()
            .map(|s| s.half_breadth)
            .fold(0.0, f64::max);
    let kxx = match r.kxx_over_beam {
        Some((k, _)) => Some(k * beam),
        None => r.kxx,
    };
    if let Some((k, loc)) = &r.keels {
        let (a, b) = (k.x_mid - 0.5 * k.length, k.x_mid + 0.5 * k.length);
        if k.x_mid < first || k.x_mid > last {
            ctx.error(
                loc,
                format!(
                    "bilge keels' x_mid {} m lies outside the hull (stations from x = {first} to {last} m)",
                    k.x_mid
                ),
                "give x_mid in m from the aft perpendicular, forward positive",
            );
            ok = false;
        } else if a < first || b > last {
            ctx.warn(
                loc,
                format!("the bilge keels run from x = {a} to {b} m, beyond the stations ({first} to {last} m)"),
                "check length and x_mid; only the part over the stations counts",
            );
        }
        if k.breadth > 0.5 * hull.draught {
            ctx.warn(
                loc,
                format!("bilge-keel breadth {} m is more than half the draught", k.breadth),
                "breadth is the keel's height normal to the hull (m), usually a few per cent of the beam",
            );
        }
    }
    for (a, loc) in &r.appendages {
        if a.x < first || a.x > last {
            ctx.error(
                loc,
                format!(
                    "the {} at x = {} m lies outside the hull ({first} to {last} m)",
                    a.kind, a.x
                ),
                "give x in m from the aft perpendicular, forward positive",
            );
            ok = false;
        }
    }
    let mut bilge_radius = Vec::with_capacity(stations_in.len());
    for (s, st) in stations_in.iter().zip(&hull.stations) {
        if let Some(rad) = s.bilge_radius {
            let d = hull.draught - st.contour.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            if rad > d.min(st.half_breadth) {
                ctx.error(
                    &s.loc,
                    format!(
                        "bilge_radius {rad} m is larger than the section's draught ({d:.4} m) or half-breadth ({:.4} m)",
                        st.half_breadth
                    ),
                    "the bilge radius is the radius of the turn of the bilge (m); 0 for a sharp corner",
                );
                ok = false;
            }
        }
        bilge_radius.push(s.bilge_radius);
    }
    ok.then_some(RollProperties {
        kxx,
        bilge_keels: r.keels.map(|k| k.0),
        bilge_radius,
        appendages: r.appendages.into_iter().map(|a| a.0).collect(),
    })
}

fn read_speed(ctx: &mut Ctx, n: &SNode, lpp: Option<f64>, g: Option<f64>) -> Option<f64> {
    let f = ctx.fields(n, SPEED_KEYS, "`speed`")?;
    match (f.get("v"), f.get("fn")) {
        (Some(_), Some(_)) => {
            ctx.error(
                &f.key_loc("fn"),
                "`speed` gives both `v` and `fn`",
                "give one: `speed: {v: <m/s>}` or `speed: {fn: <Froude number>}`",
            );
            None
        }
        (Some(v), None) => ctx.positive(v, "speed v", "m/s", true),
        (None, Some(fr)) => {
            let fr = ctx.positive(fr, "speed fn (Froude number)", "V/√(gL)", true)?;
            Some(fr * (g? * lpp?).sqrt())
        }
        (None, None) => {
            ctx.error(
                &f.loc,
                "`speed` gives neither `v` nor `fn`",
                "write `speed: {v: <m/s>}` or `speed: {fn: <Froude number>}`; leave it out for zero speed",
            );
            None
        }
    }
}

fn read_stations(
    ctx: &mut Ctx,
    list: &SNode,
    kind: &'static str,
    draught: Option<f64>,
) -> Option<Vec<StationInput>> {
    let Node::Seq(items) = &list.value else {
        ctx.error(
            &list.referenced,
            format!(
                "`{kind}` must be a list of stations, found {}",
                list.value.kind()
            ),
            format!("write each station as a `- ` item; see {FORMAT_DOC}"),
        );
        return None;
    };
    let what = if kind == "offsets" {
        "an offsets station"
    } else {
        "a coefficients section"
    };
    let keys = if kind == "offsets" {
        OFFSET_KEYS
    } else {
        COEFF_KEYS
    };
    let mut out = Vec::new();
    let mut ok = true;
    for item in items {
        let Some(f) = ctx.fields(item, keys, what) else {
            ok = false;
            continue;
        };
        let at = match (f.get("x"), f.get("station")) {
            (Some(_), Some(_)) => {
                ctx.error(
                    &f.key_loc("station"),
                    "both `x` and `station` are given",
                    "give the position once: `x: <m from the AP>` or `station: <number>`",
                );
                None
            }
            (Some(x), None) => ctx.number(x, "x", "m from the AP").map(StationAt::X),
            (None, Some(s)) => ctx
                .positive(s, "station", "a station number", true)
                .map(StationAt::Number),
            (None, None) => {
                ctx.error(
                    &f.loc,
                    "the station has no position",
                    "add `x: <m from the AP>` or `station: <number>`",
                );
                None
            }
        };
        let section = if kind == "offsets" {
            read_points(ctx, &f, draught).map(|points| SectionInput::Offsets { points })
        } else {
            read_coefficients(ctx, &f)
        };
        let bilge_radius = match f.get("bilge_radius") {
            Some(n) => ctx.positive(n, "bilge_radius", "m", true).map(Some),
            None => Some(None),
        };
        match (at, section, bilge_radius) {
            (Some(at), Some(section), Some(bilge_radius)) => out.push(StationInput {
                at,
                loc: item.referenced,
                section,
                bilge_radius,
            }),
            _ => ok = false,
        }
    }
    ok.then_some(out)
}

fn read_points(ctx: &mut Ctx, f: &Fields, draught: Option<f64>) -> Option<Vec<(f64, f64)>> {
    let Some(p) = f.get("points") else {
        ctx.error(
            &f.loc,
            "the station has no `points`",
            "add `points: [[y, z], …]`, the half-section from the keel up (m)",
        );
        return None;
    };
    let Node::Seq(list) = &p.value else {
        ctx.error(
            &p.referenced,
            format!(
                "`points` must be a list of [y, z] pairs, found {}",
                p.value.kind()
            ),
            "write points: [[0, 0], [0.1, 0.02], …] (half-breadth y, height z above base, m)",
        );
        return None;
    };
    let mut pts = Vec::with_capacity(list.len());
    let mut ok = true;
    for item in list {
        let pair = match &item.value {
            Node::Seq(v) if v.len() == 2 => {
                let y = ctx.number(&v[0], "y", "m, half-breadth");
                let z = ctx.number(&v[1], "z", "m above the base line");
                if let Some(y) = y
                    && y < 0.0
                {
                    ctx.error(
                        &v[0].referenced,
                        format!("negative half-breadth y = {y} m"),
                        "offsets are half-breadths from the centre plane, y ≥ 0",
                    );
                    ok = false;
                }
                y.zip(z)
            }
            other => {
                let found = match other {
                    Node::Seq(v) => format!("a list of {} values", v.len()),
                    o => o.kind().to_string(),
                };
                ctx.error(
                    &item.referenced,
                    format!("a point must be a pair [y, z], found {found}"),
                    "write each point as [half-breadth, height above base] in m",
                );
                None
            }
        };
        match pair {
            Some(p) => pts.push((p, item.referenced)),
            None => ok = false,
        }
    }
    if !ok {
        return None;
    }
    if pts.len() < 2 {
        ctx.error(
            &p.referenced,
            format!("{} point(s); a section needs at least 2", pts.len()),
            "give the half-section from the keel (y = 0) to above the waterline",
        );
        return None;
    }
    let max_y = pts.iter().map(|p| p.0.0).fold(0.0, f64::max);
    let ((y0, _), loc0) = pts[0];
    if y0 > 1e-3 * max_y.max(1e-12) {
        ctx.error(
            &loc0,
            format!("the contour starts at y = {y0} m, off the centre plane"),
            "start at the keel on the centre plane: put [0, z_keel] first (a flat bottom is then the line to the next point)",
        );
        ok = false;
    }
    for w in pts.windows(2) {
        let (((_, z0), _), ((_, z1), loc1)) = (w[0], w[1]);
        if z1 < z0 {
            ctx.error(
                &loc1,
                format!("z = {z1} m lies below the point before (z = {z0} m)"),
                "list the points from the keel upward, z (height above base) not decreasing",
            );
            ok = false;
        }
    }
    if let Some(t) = draught {
        let ((_, ztop), loc) = pts[pts.len() - 1];
        if ztop < t {
            ctx.error(
                &loc,
                format!("the contour ends at z = {ztop} m, below the waterline (draught {t} m)"),
                "continue the contour above the waterline (z ≥ the draught), e.g. by the freeboard",
            );
            ok = false;
        }
    }
    ok.then(|| pts.into_iter().map(|(p, _)| p).collect())
}

fn read_coefficients(ctx: &mut Ctx, f: &Fields) -> Option<SectionInput> {
    let hb = match f.get("half_breadth") {
        Some(n) => ctx.positive(n, "half_breadth", "m", true),
        None => {
            ctx.error(
                &f.loc,
                "the section has no `half_breadth`",
                "add `half_breadth: <m>`, y_w at the waterline",
            );
            None
        }
    };
    let a = match f.get("a") {
        Some(n) => match &n.value {
            Node::Seq(v) if !v.is_empty() => {
                let vals: Vec<Option<f64>> = v
                    .iter()
                    .enumerate()
                    .map(|(i, x)| ctx.number(x, &format!("a{}", 2 * i + 1), "a ratio"))
                    .collect();
                vals.into_iter().collect::<Option<Vec<f64>>>()
            }
            other => {
                ctx.error(
                    &n.referenced,
                    format!(
                        "`a` must be a non-empty list of numbers, found {}",
                        other.kind()
                    ),
                    "write a: [a1, a3, a5, …] as in Beukelman's Table 1",
                );
                None
            }
        },
        None => {
            ctx.error(
                &f.loc,
                "the section has no mapping coefficients `a`",
                "add `a: [a1, a3, a5, …]`",
            );
            None
        }
    };
    let (hb, a) = (hb?, a?);
    let sum = 1.0 + a.iter().sum::<f64>();
    if sum <= 0.0 {
        ctx.error(
            &f.get("a").map(|n| n.referenced).unwrap_or(f.loc),
            format!(
                "1 + a1 + a3 + … = {sum}; the mapping scale M = y_w/(1 + Σa) would not be positive"
            ),
            "check the signs of the coefficients",
        );
        return None;
    }
    Some(SectionInput::Coefficients {
        half_breadth: hb,
        a,
    })
}

fn coefficient_station(
    ctx: &mut Ctx,
    loc: Location,
    x: f64,
    half_breadth: f64,
    a: &[f64],
    t: f64,
    max_hb: f64,
) -> HullStation {
    let wall = |y: f64| vec![(0.0, t), (y, t), (y, t * (1.0 + WALL_ABOVE))];
    let Ok(m) = Mapping::from_coefficients(half_breadth, a) else {
        // zero breadth: no section
        return HullStation {
            x,
            mapping: None,
            fit_error: None,
            half_breadth,
            contour: wall(half_breadth),
        };
    };
    let mut contour: Vec<(f64, f64)> = (0..MAPPING_POINTS)
        .map(|i| {
            let th = 0.5 * std::f64::consts::PI * (1.0 - i as f64 / (MAPPING_POINTS - 1) as f64);
            let (y, z) = m.point(th);
            (y.max(0.0), t + z)
        })
        .collect();
    contour[0].0 = 0.0;
    let last = contour.len() - 1;
    contour[last] = (half_breadth, t);
    contour.push((half_breadth, t * (1.0 + WALL_ABOVE)));
    let degenerate = half_breadth < DEGENERATE * max_hb || m.draught() < DEGENERATE * t;
    if !degenerate && !m.is_regular() {
        ctx.warn(
            &loc,
            format!("the mapping at x = {x:.4} m has loops (its contour crosses itself)"),
            "check the coefficients; added mass and damping of such a section are unreliable",
        );
    }
    if !degenerate && m.draught() > 1.05 * t {
        ctx.warn(
            &loc,
            format!(
                "the section at x = {x:.4} m reaches {:.4} m below the waterline, deeper than the draught {t} m",
                m.draught()
            ),
            "its keel lies below the base line; check the coefficients or the draught",
        );
    }
    HullStation {
        x,
        mapping: (!degenerate).then_some(m),
        fit_error: None,
        half_breadth,
        contour,
    }
}

/// The immersed part of a contour (z non-decreasing) below z = t, as a
/// polyline from the keel to the waterline point.
fn immersed_polyline(points: &[(f64, f64)], t: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for w in points.windows(2) {
        let ((y0, z0), (y1, z1)) = (w[0], w[1]);
        if z0 >= t {
            break;
        }
        out.push((y0, z0));
        if z1 >= t {
            let s = if z1 > z0 { (t - z0) / (z1 - z0) } else { 0.0 };
            out.push((y0 + s * (y1 - y0), t));
            return out;
        }
    }
    out
}

/// `n` points equally spaced along a polyline.
fn resample(poly: &[(f64, f64)], n: usize) -> Vec<(f64, f64)> {
    let seg: Vec<f64> = poly
        .windows(2)
        .map(|w| ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt())
        .collect();
    let total: f64 = seg.iter().sum();
    if total <= 0.0 || poly.len() < 2 {
        return poly.to_vec();
    }
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    let mut start = 0.0;
    for i in 0..n {
        let s = total * i as f64 / (n - 1) as f64;
        while k + 1 < seg.len() && start + seg[k] < s {
            start += seg[k];
            k += 1;
        }
        let u = if seg[k] > 0.0 {
            ((s - start) / seg[k]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (p, q) = (poly[k], poly[k + 1]);
        out.push((p.0 + u * (q.0 - p.0), p.1 + u * (q.1 - p.1)));
    }
    out
}

/// Close fits already made, by their points (stations of one shape are
/// fitted once).
/// The best fit, and the fit error of the requested fit if it looped
/// (`Some(None)` when looping without a known error).
type FitResult = (Option<Fit>, Option<Option<f64>>);

struct Fitter {
    /// Close-fit coefficients asked for.
    terms: usize,
    cache: Vec<(Vec<(f64, f64)>, FitResult)>,
}

/// A mapping of offsets and its RMS distance from them (m); `terms` 0 for
/// a Lewis form.
#[derive(Clone)]
struct Fit {
    mapping: Mapping,
    error: f64,
    terms: usize,
}

/// RMS distance (m) of `pts` from the contour of `m`, by a dense sampling
/// of the contour.
fn contour_distance_rms(m: &Mapping, pts: &[(f64, f64)]) -> f64 {
    const N: usize = 500;
    let curve: Vec<(f64, f64)> = (0..=N)
        .map(|i| m.point(0.5 * std::f64::consts::PI * i as f64 / N as f64))
        .collect();
    let d2: f64 = pts
        .iter()
        .map(|&(py, pz)| {
            curve
                .windows(2)
                .map(|w| {
                    let ((y0, z0), (y1, z1)) = (w[0], w[1]);
                    let (dy, dz) = (y1 - y0, z1 - z0);
                    let l2 = dy * dy + dz * dz;
                    let u = if l2 > 0.0 {
                        (((py - y0) * dy + (pz - z0) * dz) / l2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    (y0 + u * dy - py).powi(2) + (z0 + u * dz - pz).powi(2)
                })
                .fold(f64::INFINITY, f64::min)
        })
        .sum();
    (d2 / pts.len().max(1) as f64).sqrt()
}

/// The best regular mapping of the offsets `pts` (waterline → keel, z ≤ 0):
/// [`Mapping::close_fit`] with `terms` coefficients (or, where that loops,
/// the best regular one with fewer) and
/// the Lewis form with the section's beam, draught and area, whichever lies
/// nearest the offsets. Also, when the `terms`-term close fit itself was not regular,
/// `Some` of its fit error if known.
fn best_close_fit(pts: &[(f64, f64)], terms: usize) -> FitResult {
    let mut best: Option<Fit> = None;
    let mut failed = None;
    let mut consider = |f: Fit| {
        if best.as_ref().is_none_or(|b| f.error < b.error) {
            best = Some(f);
        }
    };
    for n in (1..=terms).rev() {
        match Mapping::close_fit(pts, n) {
            Ok((mapping, _)) => {
                let error = contour_distance_rms(&mapping, pts);
                consider(Fit {
                    mapping,
                    error,
                    terms: n,
                });
                if n == terms {
                    break;
                }
            }
            Err(e) if n == terms => {
                failed = Some(match e {
                    SectionError::CloseFitLoops { fit_error, .. } => Some(fit_error),
                    _ => None,
                });
            }
            Err(_) => {}
        }
    }
    // the Lewis form of the same beam, draught and area
    let beam = 2.0 * pts.first().map(|p| p.0).unwrap_or(0.0);
    let draught = -pts.last().map(|p| p.1).unwrap_or(0.0);
    let mut poly: Vec<(f64, f64)> = pts.iter().rev().map(|&(y, z)| (y, z + draught)).collect();
    poly.dedup();
    let area = super::hull::immersion(&poly, draught).area;
    if beam > 0.0 && draught > 0.0 {
        let sigma = area / (beam * draught);
        if let Ok(mapping) = Mapping::lewis(beam, draught, sigma) {
            let error = contour_distance_rms(&mapping, pts);
            consider(Fit {
                mapping,
                error,
                terms: 0,
            });
        }
    }
    (best, failed)
}

fn offset_station(
    ctx: &mut Ctx,
    loc: Location,
    x: f64,
    points: &[(f64, f64)],
    t: f64,
    max_hb: f64,
    fitter: &mut Fitter,
) -> HullStation {
    let half_breadth = super::hull::half_breadth_at(points, t);
    let depth = t - points[0].1;
    let mut st = HullStation {
        x,
        mapping: None,
        fit_error: None,
        half_breadth,
        contour: points.to_vec(),
    };
    if half_breadth < DEGENERATE * max_hb || depth < DEGENERATE * t {
        return st;
    }
    let poly = immersed_polyline(points, t);
    // close_fit wants (y, z ≤ 0 from the waterline), waterline → keel
    let pts: Vec<(f64, f64)> = resample(&poly, FIT_POINTS)
        .into_iter()
        .rev()
        .map(|(y, z)| (y, (z - t).min(0.0)))
        .collect();
    let terms = fitter.terms;
    let cached = fitter
        .cache
        .iter()
        .find(|(p, _)| *p == pts)
        .map(|(_, r)| r.clone());
    let (fit, failed) = match cached {
        Some(r) => r,
        None => {
            let r = best_close_fit(&pts, terms);
            fitter.cache.push((pts.clone(), r.clone()));
            r
        }
    };
    match fit {
        Some(Fit { mapping, error, terms: used }) => {
            let label = match used {
                0 => "a Lewis form".to_string(),
                1 => "1 term".to_string(),
                n => format!("{n} terms"),
            };
            let scale = depth.max(half_breadth);
            // a regular fallback that fits within 1 % of the section's size
            // is what the user wanted: say nothing
            if let Some(e) = failed
                && error > 0.01 * scale
            {
                ctx.warn(
                    &loc,
                    format!(
                        "the {terms}-term close fit at x = {x:.4} m is not regular (its contour loops{}); the best regular mapping, {label}, misses the offsets by {error:.2e} m RMS",
                        e.map(|e| format!(", fit error {e:.2e} m")).unwrap_or_default()
                    ),
                    "set `close_fit_terms` lower, or smooth the offsets",
                );
            }
            if error > 0.02 * scale {
                ctx.warn(
                    &loc,
                    format!(
                        "the mapping ({label}) at x = {x:.4} m misses the offsets by {error:.2e} m RMS ({:.1} % of the section's size)",
                        100.0 * error / scale
                    ),
                    "hard chines and corners are fitted poorly by a mapping; its added mass and damping are approximate",
                );
            }
            st.mapping = Some(mapping);
            st.fit_error = Some(error);
        }
        None => ctx.warn(
            &loc,
            format!("no regular mapping of the section at x = {x:.4} m"),
            "the station counts in the hydrostatics but has no added mass or damping; check the offsets",
        ),
    }
    st
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Hull, Diagnostics> {
        parse_hull(text, Path::new("t.yaml"))
    }

    const BOX: &str = "name: box
lpp: 2.0
draught: 0.1
displacement: from_hull
kg: 0.1
lcg: 1.0
kyy_over_lpp: 0.25
offsets:
  - {x: 0.0, points: [[0, 0], [0.2, 0], [0.2, 0.3]]}
  - {x: 1.0, points: [[0, 0], [0.2, 0], [0.2, 0.3]]}
  - {x: 2.0, points: [[0, 0], [0.2, 0], [0.2, 0.3]]}
";

    #[test]
    fn a_box_loads() {
        let h = parse(BOX).unwrap();
        assert_eq!(h.stations.len(), 3);
        assert!((h.mass - 1000.0 * 2.0 * 0.4 * 0.1).abs() < 1e-9);
        assert!((h.kyy - 0.5).abs() < 1e-12);
        assert!(h.stations.iter().all(|s| s.mapping.is_some()));
    }

    #[test]
    fn unknown_keys_are_suggested() {
        let e = parse(&BOX.replace("draught: 0.1", "draugth: 0.1")).unwrap_err();
        let s = e.to_string();
        assert!(s.contains("t.yaml:3:1"), "{s}");
        assert!(s.contains("did you mean `draught`"), "{s}");
        assert!(s.contains("missing `draught`"), "{s}");
    }
}

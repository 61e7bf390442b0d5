//! Write a diagram back as YAML (what `seda diagnose` writes for a patched
//! diagram): every section in the format of `diagrams/README.md`, blocks as
//! flow mappings, with comment lines where the caller asks for them.

use super::schema::{BlockSpec, DiagramFile, Value};
use std::fmt::Write;

fn q(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

fn value(v: &Value) -> String {
    match v {
        Value::Number(x) => format!("{x:e}"),
        Value::Expr(s) => q(s),
    }
}

/// YAML text of `file`. `notes` gives comment lines to put above the block
/// or pot with that id/name; `header` goes at the top.
pub fn to_yaml(file: &DiagramFile, header: &[String], notes: &[(String, String)]) -> String {
    let mut y = String::new();
    for h in header {
        let _ = writeln!(y, "# {h}");
    }
    let note = |y: &mut String, key: &str| {
        for (k, n) in notes {
            if k == key {
                let _ = writeln!(y, "  # {n}");
            }
        }
    };
    if let Some(n) = &file.name {
        let _ = writeln!(y, "name: {}", q(n));
    }
    if let Some(d) = &file.description {
        let _ = writeln!(y, "description: {}", q(d));
    }
    if let Some(u) = &file.units {
        let _ = writeln!(y, "units: {}", q(u));
    }
    if let Some(r) = &file.run {
        let _ = write!(y, "run: {{t_end: {}, dt: {}", r.t_end.value, r.dt.value);
        if let Some(s) = &r.sample {
            let _ = write!(y, ", sample: {}", s.value);
        }
        if let Some(l) = &r.limit {
            let _ = write!(y, ", limit: {:e}", l.value);
        }
        y.push_str("}\n");
    }
    y.push_str("\npots:\n");
    for (k, spec) in &file.pots.0 {
        note(&mut y, &k.value);
        let p = &spec.value;
        let _ = write!(y, "  {}: {{value: {}", k.value, value(&p.value.value));
        if let Some(m) = p.min {
            let _ = write!(y, ", min: {m:e}");
        }
        if let Some(m) = p.max {
            let _ = write!(y, ", max: {m:e}");
        }
        if let Some(u) = &p.unit {
            let _ = write!(y, ", unit: {}", q(u));
        }
        if let Some(d) = &p.description {
            let _ = write!(y, ", description: {}", q(d));
        }
        y.push_str("}\n");
    }
    y.push_str("\nblocks:\n");
    for b in file.blocks.iter().flat_map(|b| b.value.iter()) {
        note(&mut y, &b.id.value);
        let _ = writeln!(y, "  - {}", block(b));
    }
    y.push_str("\nrecorder:\n");
    for c in file.recorder.iter().flat_map(|r| r.value.iter()) {
        let _ = write!(y, "  - {{signal: {}", c.signal.value);
        if let Some(n) = &c.name {
            let _ = write!(y, ", name: {}", n.value);
        }
        if let Some(u) = &c.unit {
            let _ = write!(y, ", unit: {}", q(u));
        }
        y.push_str("}\n");
    }
    y
}

fn block(b: &BlockSpec) -> String {
    let mut s = format!("{{id: {}, kind: {}", b.id.value, b.kind.value);
    if let Some(x) = &b.input {
        let _ = write!(s, ", input: {}", q(&x.value));
    }
    if let Some(xs) = &b.inputs {
        let list: Vec<String> = xs.iter().map(|x| q(&x.value)).collect();
        let _ = write!(s, ", inputs: [{}]", list.join(", "));
    }
    if let Some(f) = &b.function {
        let _ = write!(s, ", fn: {}", f.value);
    }
    if let Some(p) = &b.pot {
        let _ = write!(s, ", pot: {}", q(&p.value));
    }
    if let Some(v) = &b.initial {
        let _ = write!(s, ", initial: {}", value(&v.value));
    }
    if let Some(v) = &b.value {
        let _ = write!(s, ", value: {}", value(&v.value));
    }
    if let Some(m) = &b.max {
        let _ = write!(s, ", max: {}", m.value);
    }
    if let Some(l) = &b.label {
        let _ = write!(s, ", label: {}", q(l));
    }
    s.push('}');
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn a_written_diagram_compiles_to_the_same_program() {
        for f in [
            "hallberg_complete.yaml",
            "roll_decay.yaml",
            "hallberg_waves.yaml",
        ] {
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("diagrams")
                .join(f);
            let flat = crate::diagram::load_flat(&path).unwrap();
            let text = to_yaml(&flat, &["test".into()], &[]);
            let again = crate::diagram::compile(Path::new("x.yaml"), &text)
                .unwrap_or_else(|e| panic!("{f}: {e}\n{text}"));
            let orig = crate::diagram::load(&path).unwrap();
            assert_eq!(again.program.ops, orig.program.ops, "{f}");
            assert_eq!(
                again.program.pot_values(&[]),
                orig.program.pot_values(&[]),
                "{f}"
            );
        }
    }
}

/// One pot of a pot file written by [`pot_file_yaml`].
#[derive(Debug, Clone, PartialEq)]
pub struct PotFileEntry {
    /// The pot's name.
    pub name: String,
    /// Its value.
    pub value: f64,
    /// Written as `{value: …, description: "…"}` when given.
    pub description: Option<String>,
    /// A comment line written above the pot.
    pub comment: Option<String>,
    /// Significant digits of the value (`None`: every digit, as `{:e}`).
    pub digits: Option<usize>,
}

impl PotFileEntry {
    /// A pot with every digit of its value and a description.
    pub fn described(name: &str, value: f64, description: String) -> Self {
        PotFileEntry {
            name: name.to_string(),
            value,
            description: Some(description),
            comment: None,
            digits: None,
        }
    }
}

fn comment_lines(y: &mut String, indent: &str, text: &str) {
    for line in text.split(['\n', '\r']) {
        let _ = writeln!(y, "{indent}# {line}");
    }
}

fn pot_number(v: f64, digits: Option<usize>) -> String {
    match digits {
        None => format!("{v:e}"),
        Some(_) if v == 0.0 => "0".into(),
        Some(d) => format!("{:.*e}", d.saturating_sub(1), v)
            .parse::<f64>()
            .map(|x| x.to_string())
            .unwrap_or_else(|_| v.to_string()),
    }
}

/// The one writer of pot files (YAML loadable with `seda run --pots`, read
/// by [`crate::diagram::load_pot_file`]): `header` and `trailer` as comment
/// lines (a line break in them starts a new comment line), `source:`, then
/// `pots:` with each entry.
pub fn pot_file_yaml(
    header: &[String],
    source: &str,
    pots: &[PotFileEntry],
    trailer: &[String],
) -> String {
    let mut y = String::new();
    for h in header {
        comment_lines(&mut y, "", h);
    }
    let _ = writeln!(y, "source: {}\npots:", q(source));
    for p in pots {
        if let Some(c) = &p.comment {
            comment_lines(&mut y, "  ", c);
        }
        let v = pot_number(p.value, p.digits);
        match &p.description {
            Some(d) => {
                let _ = writeln!(y, "  {}: {{value: {v}, description: {}}}", p.name, q(d));
            }
            None => {
                let _ = writeln!(y, "  {}: {v}", p.name);
            }
        }
    }
    for t in trailer {
        comment_lines(&mut y, "", t);
    }
    y
}

//! A [`Model`] written as a model file (TOML) that [`Model::parse`] reads back into an equal
//! model: every expression keeps its exact text (a number is written as a TOML number only
//! where the reader gives back the same text, else as an expression string).

use std::fmt::Write as _;

use super::{DhConvention, Joint, Limits, Model, PExpr, Placement};

impl Model {
    /// The model as a model file (TOML), with a header comment (its name and description,
    /// which for an imported URDF says where it came from) and the parameters' docs as
    /// comments. [`Model::parse`] reads it back into an equal model.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "# Model `{}`, written by robot-sim.",
            comment(&self.name)
        );
        if let Some(d) = &self.description {
            for line in wrap(&comment(d), 88) {
                let _ = writeln!(out, "# {line}");
            }
        }
        out.push('\n');
        let _ = writeln!(out, "name = {}", string(&self.name));
        if let Some(d) = &self.description {
            let _ = writeln!(out, "description = {}", string(d));
        }
        let dh = match self.dh {
            Some(DhConvention::Standard) => "standard",
            Some(DhConvention::Modified) => "modified",
            None => "none",
        };
        let _ = writeln!(out, "dh = \"{dh}\"");
        let _ = writeln!(out, "gravity = {}", vec3(&self.gravity));
        if let Some(tool) = &self.tool {
            let _ = writeln!(out, "tool = {}", frame(&tool.xyz, &tool.rpy));
        }
        if !self.parameters.is_empty() {
            out.push_str("\n[parameters]\n");
        }
        for p in &self.parameters {
            let value = param_value(&p.value_text, p.value);
            match p.doc.as_deref() {
                None => {
                    let _ = writeln!(out, "{} = {value}", key(&p.name));
                }
                Some(doc) if comment_safe(doc) => {
                    let _ = writeln!(out, "{} = {value} # {doc}", key(&p.name));
                }
                Some(doc) => {
                    let _ = writeln!(
                        out,
                        "{} = {{ value = {value}, doc = {} }}",
                        key(&p.name),
                        string(doc)
                    );
                }
            }
        }
        for j in &self.joints {
            out.push('\n');
            joint(&mut out, j);
        }
        out
    }
}

fn joint(out: &mut String, j: &Joint) {
    let kind = match j.kind {
        super::JointKind::Revolute => "revolute",
        super::JointKind::Prismatic => "prismatic",
    };
    out.push_str("[[joints]]\n");
    let _ = writeln!(out, "name = {}", string(&j.name));
    let _ = writeln!(out, "type = \"{kind}\"");
    match &j.placement {
        Placement::Dh(row) => {
            for (k, e) in [
                ("a", &row.a),
                ("alpha", &row.alpha),
                ("d", &row.d),
                ("theta", &row.theta),
            ] {
                let _ = writeln!(out, "{k} = {}", expr(e));
            }
        }
        Placement::Frame(f) => {
            let _ = writeln!(out, "origin = {}", frame(&f.xyz, &f.rpy));
            let _ = writeln!(out, "axis = {}", vec3(&f.axis));
        }
    }
    let _ = writeln!(out, "mass = {}", expr(&j.mass));
    let zero = PExpr::zero();
    if j.com.iter().any(|e| *e != zero) {
        let _ = writeln!(out, "com = {}", vec3(&j.com));
    }
    if j.inertia.iter().flatten().any(|e| *e != zero) {
        let rows: Vec<String> = j.inertia.iter().map(vec3).collect();
        let _ = writeln!(out, "inertia = [{}]", rows.join(", "));
    }
    if j.viscous != zero {
        let _ = writeln!(out, "viscous = {}", expr(&j.viscous));
    }
    if j.coulomb != zero {
        let _ = writeln!(out, "coulomb = {}", expr(&j.coulomb));
    }
    if !j.limits.is_empty() {
        let _ = writeln!(out, "limits = {}", limits(&j.limits));
    }
}

fn limits(l: &Limits) -> String {
    let parts: Vec<String> = [
        ("lower", l.lower),
        ("upper", l.upper),
        ("velocity", l.velocity),
        ("effort", l.effort),
    ]
    .into_iter()
    .filter_map(|(k, v)| v.map(|v| format!("{k} = {}", float(v))))
    .collect();
    format!("{{ {} }}", parts.join(", "))
}

fn frame(xyz: &[PExpr; 3], rpy: &[PExpr; 3]) -> String {
    format!("{{ xyz = {}, rpy = {} }}", vec3(xyz), vec3(rpy))
}

fn vec3(v: &[PExpr; 3]) -> String {
    format!("[{}, {}, {}]", expr(&v[0]), expr(&v[1]), expr(&v[2]))
}

/// An expression as a TOML value that the reader turns back into the same expression: a
/// TOML number where it gives back the same text, else the expression as a string.
fn expr(e: &PExpr) -> String {
    match e {
        PExpr::Num(t) => number(t).unwrap_or_else(|| string(t)),
        PExpr::Neg(inner) => match inner.as_ref() {
            PExpr::Num(t) if t.parse::<f64>().is_ok_and(|v| v != 0.0) => {
                number(t).map_or_else(|| string(&e.to_string()), |n| format!("-{n}"))
            }
            _ => string(&e.to_string()),
        },
        _ => string(&e.to_string()),
    }
}

/// The TOML number that the reader reads as `Num(text)`, if there is one: an integer as
/// written (no leading zeros, within i64), or a float whose shortest round-trip text is
/// `text` (written with an exponent when that text has no decimal point).
fn number(text: &str) -> Option<String> {
    let digits = text.bytes().all(|b| b.is_ascii_digit());
    if digits && (text == "0" || !text.starts_with('0')) && text.parse::<i64>().is_ok() {
        return Some(text.to_owned());
    }
    let value: f64 = text.parse().ok()?;
    if !value.is_finite() || format!("{value}") != text {
        return None;
    }
    Some(if text.contains('.') {
        text.to_owned()
    } else {
        format!("{value:e}")
    })
}

/// A parameter's value from its `value_text` (as the reader makes it).
fn param_value(text: &str, value: f64) -> String {
    let (sign, digits) = match text.strip_prefix('-') {
        Some(d) => ("-", d),
        None => ("", text),
    };
    match number(digits) {
        Some(n) => format!("{sign}{n}"),
        None => float(value),
    }
}

/// A finite float as a TOML number that reads back as the same value.
fn float(v: f64) -> String {
    let text = format!("{v}");
    if text.contains('.') || text.parse::<i64>().is_ok() {
        text
    } else {
        format!("{v:e}")
    }
}

/// A TOML basic string.
fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A key: bare when it can be, else quoted.
fn key(k: &str) -> String {
    let bare = !k.is_empty()
        && k.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    if bare { k.to_owned() } else { string(k) }
}

/// Whether a doc can be a trailing `# comment` that reads back as itself.
fn comment_safe(doc: &str) -> bool {
    !doc.is_empty() && doc.trim() == doc && !doc.chars().any(char::is_control)
}

/// Text for a comment: control characters as spaces.
fn comment(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// Words into lines of at most `width` characters (a longer word on a line of its own).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_only_where_they_read_back() {
        assert_eq!(number("0").as_deref(), Some("0"));
        assert_eq!(number("12").as_deref(), Some("12"));
        assert_eq!(number("0.5").as_deref(), Some("0.5"));
        assert_eq!(number("0.0"), None);
        assert_eq!(number("1e-3"), None);
        assert_eq!(number("007"), None);
        assert_eq!(number("0.10"), None);
        let big = format!("{}", 1e300);
        assert_eq!(number(&big).as_deref(), Some("1e300"));
        assert_eq!(expr(&PExpr::Num("0.0".into())), "\"0.0\"");
        assert_eq!(
            expr(&PExpr::Neg(Box::new(PExpr::Num("0.25".into())))),
            "-0.25"
        );
        assert_eq!(
            expr(&PExpr::Neg(Box::new(PExpr::Num("0".into())))),
            "\"-0\""
        );
        assert_eq!(float(3.0), "3");
        assert_eq!(float(1e300), "1e300");
        assert_eq!(param_value("-2", -2.0), "-2");
    }

    #[test]
    fn strings_escape() {
        assert_eq!(string("a\"b\\c\nd\u{1}"), "\"a\\\"b\\\\c\\nd\\u0001\"");
        assert_eq!(key("m1"), "m1");
        assert_eq!(key("a b"), "\"a b\"");
    }
}

//! Stage 1: the TOML document's structure, walked by hand over toml's spanned tree so that
//! every unknown key, missing field and wrong type is reported, each at its own position, in
//! one pass (serde's derive would stop at the first).
//!
//! The result is a [`Model`] with placeholders where something was wrong, plus [`Sites`]: the
//! source positions the semantic checks of stage 2 point at.

use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

mod joint;

use super::diag::Diags;
use super::pexpr::{PExpr, PExprError};
use super::{DhConvention, Model, Parameter};

const TOP_KEYS: &[&str] = &[
    "name",
    "description",
    "dh",
    "gravity",
    "parameters",
    "joints",
    "tool",
];
const PARAM_KEYS: &[&str] = &["value", "doc"];

/// Where in the source an expression was written.
#[derive(Clone, Debug)]
pub(crate) struct Site {
    /// The TOML value (for strings: including the quotes).
    pub span: Range<usize>,
    /// Source offset of the string's first character, when the string's text appears
    /// verbatim in the source (no escapes), so offsets into it map to source offsets.
    pub content: Option<usize>,
}

impl Site {
    /// The source range of byte `offset` of the expression text (the whole value if the text
    /// does not map onto the source).
    pub fn at(&self, offset: usize) -> Range<usize> {
        match self.content {
            Some(c) => c + offset..c + offset + 1,
            None => self.span.clone(),
        }
    }
}

/// An expression that parsed, with what it is and where it was written.
#[derive(Clone, Debug)]
pub(crate) struct Located {
    /// e.g. "`mass` of joint 2", "`gravity[1]`".
    pub what: String,
    pub expr: PExpr,
    /// The expression text if it was a string (to point at names inside it).
    pub text: Option<String>,
    pub site: Site,
}

/// Source positions of one joint.
#[derive(Clone, Debug, Default)]
pub(crate) struct JointSites {
    /// The `[[joints]]` header (or inline table).
    pub table: Range<usize>,
    /// The `name` value, if given.
    pub name: Option<Range<usize>>,
    /// Index into [`Sites::exprs`] of the mass, if it parsed.
    pub mass: Option<usize>,
    /// Indices into [`Sites::exprs`] of the inertia entries that parsed.
    pub inertia: [[Option<usize>; 3]; 3],
    /// The `inertia` value, if given.
    pub inertia_span: Option<Range<usize>>,
    /// Indices into [`Sites::exprs`] of `viscous` and `coulomb`, if given and parsed.
    pub friction: [Option<usize>; 2],
}

/// Source positions of one parameter.
#[derive(Clone, Debug)]
pub(crate) struct ParamSite {
    pub name: Range<usize>,
    /// Whether the value was a valid finite number (otherwise the model's value is a
    /// placeholder).
    pub value_ok: bool,
}

/// Everything stage 2 needs to point at the source.
#[derive(Clone, Debug, Default)]
pub(crate) struct Sites {
    pub exprs: Vec<Located>,
    pub params: Vec<ParamSite>,
    pub joints: Vec<JointSites>,
}

/// Walks the document; structural problems go to `diags`, and the model gets placeholders.
pub(crate) fn build(
    source: &str,
    root: &Spanned<DeTable<'_>>,
    diags: &mut Diags,
) -> (Model, Sites) {
    let mut w = Walker {
        source,
        diags,
        sites: Sites::default(),
    };
    let top = root.get_ref();
    w.unknown_keys(top, TOP_KEYS, "at the top level");

    let name = w.required_string(top, "name", "missing top-level field `name`");
    let description = top
        .get("description")
        .and_then(|v| w.string(v, "`description`"));
    let dh = w.dh(top);
    let gravity = match top.get("gravity") {
        Some(v) => w.vec3(v, "gravity", ""),
        None => {
            w.diags.error(
                0..0,
                "missing top-level field `gravity` (the acceleration of gravity in the base frame, e.g. `gravity = [0, \"-g\", 0]`)",
            );
            zeros3()
        }
    };
    let parameters = match top.get("parameters") {
        Some(v) => w.parameters(v),
        None => Vec::new(),
    };
    let joints = w.joints(top, dh);
    let tool = top.get("tool").map(|v| w.tool(v));
    let model = Model {
        name,
        description,
        dh,
        gravity,
        parameters,
        joints,
        tool,
    };
    (model, w.sites)
}

fn zeros3() -> [PExpr; 3] {
    [PExpr::zero(), PExpr::zero(), PExpr::zero()]
}

struct Walker<'a, 's> {
    source: &'a str,
    diags: &'a mut Diags<'s>,
    sites: Sites,
}

impl Walker<'_, '_> {
    fn unknown_keys(&mut self, table: &DeTable<'_>, allowed: &[&str], place: &str) {
        for (key, _) in table.iter() {
            let k: &str = key.get_ref();
            if !allowed.contains(&k) {
                let hint = closest(k, allowed)
                    .map(|c| format!(" (did you mean `{c}`?)"))
                    .unwrap_or_default();
                self.diags.error(
                    key.span(),
                    format!(
                        "unknown key `{k}` {place}{hint}; allowed keys: {}",
                        allowed.join(", ")
                    ),
                );
            }
        }
    }

    fn string(&mut self, v: &Spanned<DeValue<'_>>, what: &str) -> Option<String> {
        match v.get_ref() {
            DeValue::String(s) => Some(s.to_string()),
            other => {
                self.diags.error(
                    v.span(),
                    format!(
                        "{what} must be a string, found {}",
                        article(other.type_str())
                    ),
                );
                None
            }
        }
    }

    fn required_string(&mut self, table: &DeTable<'_>, key: &str, missing: &str) -> String {
        match table.get(key) {
            Some(v) => self.string(v, &format!("`{key}`")).unwrap_or_default(),
            None => {
                self.diags.error(0..0, missing);
                String::new()
            }
        }
    }

    fn dh(&mut self, top: &DeTable<'_>) -> Option<DhConvention> {
        let Some(v) = top.get("dh") else {
            self.diags.error(
                0..0,
                "missing top-level field `dh` (the DH convention: `standard`, `modified`, or `none` when every joint has `origin` and `axis`)",
            );
            return Some(DhConvention::Standard);
        };
        match self.string(v, "`dh`").as_deref() {
            Some("standard") => Some(DhConvention::Standard),
            Some("modified") => Some(DhConvention::Modified),
            Some("none") => None,
            Some(other) => {
                self.diags.error(
                    v.span(),
                    format!(
                        "unknown DH convention `{other}`; expected `standard`, `modified` or `none`"
                    ),
                );
                Some(DhConvention::Standard)
            }
            None => Some(DhConvention::Standard),
        }
    }

    /// A number or expression string; records it in the sites and returns its index.
    fn expr(&mut self, v: &Spanned<DeValue<'_>>, what: String) -> (PExpr, Option<usize>) {
        let (expr, text, content) = match v.get_ref() {
            DeValue::Integer(i) => match integer(i.as_str(), i.radix()) {
                Some(e) => (e, None, None),
                None => {
                    self.diags
                        .error(v.span(), format!("{what}: integer `{i}` is out of range"));
                    return (PExpr::zero(), None);
                }
            },
            DeValue::Float(f) => match float(f.as_str()) {
                Ok(e) => (e, None, None),
                Err(msg) => {
                    self.diags.error(v.span(), format!("{what}: {msg}"));
                    return (PExpr::zero(), None);
                }
            },
            DeValue::String(s) => {
                let content = string_content(self.source, v.span(), s);
                match PExpr::parse(s) {
                    Ok(e) => (e, Some(s.to_string()), content),
                    Err(PExprError { offset, kind }) => {
                        let site = Site {
                            span: v.span(),
                            content,
                        };
                        self.diags.error(
                            site.at(offset),
                            format!(
                                "syntax error in {what}: {kind} (in `{}`)",
                                super::pexpr::excerpt(s)
                            ),
                        );
                        return (PExpr::zero(), None);
                    }
                }
            }
            other => {
                self.diags.error(
                    v.span(),
                    format!(
                        "{what} must be a number or an expression string, found {}",
                        article(other.type_str())
                    ),
                );
                return (PExpr::zero(), None);
            }
        };
        self.sites.exprs.push(Located {
            what,
            expr: expr.clone(),
            text,
            site: Site {
                span: v.span(),
                content,
            },
        });
        (expr, Some(self.sites.exprs.len() - 1))
    }

    /// An array of exactly `n` values.
    fn array<'v, 'i>(
        &mut self,
        v: &'v Spanned<DeValue<'i>>,
        n: usize,
        what: &str,
        example: &str,
    ) -> Option<&'v [Spanned<DeValue<'i>>]> {
        match v.get_ref() {
            DeValue::Array(items) if items.len() == n => Some(items),
            DeValue::Array(items) => {
                self.diags.error(
                    v.span(),
                    format!(
                        "{what} must be an array of {n} entries{example}, found {} entr{}",
                        items.len(),
                        if items.len() == 1 { "y" } else { "ies" }
                    ),
                );
                None
            }
            other => {
                self.diags.error(
                    v.span(),
                    format!(
                        "{what} must be an array of {n} entries{example}, found {}",
                        article(other.type_str())
                    ),
                );
                None
            }
        }
    }

    /// A 3-vector of expressions; `of` is appended to the entries' labels (" of joint 2").
    fn vec3(&mut self, v: &Spanned<DeValue<'_>>, key: &str, of: &str) -> [PExpr; 3] {
        let mut out = zeros3();
        if let Some(items) = self.array(v, 3, &format!("`{key}`{of}"), " (x, y, z)") {
            for (i, item) in items.iter().enumerate() {
                out[i] = self.expr(item, format!("`{key}[{i}]`{of}")).0;
            }
        }
        out
    }

    fn parameters(&mut self, v: &Spanned<DeValue<'_>>) -> Vec<Parameter> {
        let DeValue::Table(table) = v.get_ref() else {
            self.diags.error(
                v.span(),
                format!(
                    "`parameters` must be a table of `name = value`, found {}",
                    article(v.get_ref().type_str())
                ),
            );
            return Vec::new();
        };
        let mut entries: Vec<_> = table.iter().collect();
        entries.sort_by_key(|(k, _)| k.span().start);
        let mut out = Vec::new();
        for (key, value) in entries {
            let name: &str = key.get_ref();
            let (number, doc) = self.param_value(name, value);
            let doc = doc.or_else(|| trailing_comment(self.diags, value.span().end));
            let (value, value_text, value_ok) = match number {
                Some((value, text)) => (value, text, true),
                None => (f64::NAN, String::new(), false),
            };
            self.sites.params.push(ParamSite {
                name: key.span(),
                value_ok,
            });
            out.push(Parameter {
                name: name.to_owned(),
                value,
                value_text,
                doc,
            });
        }
        out
    }

    /// The value (and its text) and the `doc` of one parameter.
    fn param_value(
        &mut self,
        name: &str,
        v: &Spanned<DeValue<'_>>,
    ) -> (Option<(f64, String)>, Option<String>) {
        match v.get_ref() {
            DeValue::Table(t) => {
                self.unknown_keys(t, PARAM_KEYS, &format!("in parameter `{name}`"));
                let doc = t
                    .get("doc")
                    .and_then(|d| self.string(d, &format!("`doc` of parameter `{name}`")));
                let value = match t.get("value") {
                    Some(val) => self.plain_number(name, val),
                    None => {
                        self.diags.error(
                            v.span(),
                            format!("parameter `{name}`: missing field `value`"),
                        );
                        None
                    }
                };
                (value, doc)
            }
            _ => (self.plain_number(name, v), None),
        }
    }

    fn plain_number(&mut self, name: &str, v: &Spanned<DeValue<'_>>) -> Option<(f64, String)> {
        let expr = match v.get_ref() {
            DeValue::Integer(i) => integer(i.as_str(), i.radix())
                .ok_or_else(|| format!("parameter `{name}`: integer `{i}` is out of range")),
            DeValue::Float(f) => float(f.as_str()).map_err(|m| format!("parameter `{name}`: {m}")),
            DeValue::String(s) => Err(format!(
                "parameter `{name}` must be a plain number, found the string \"{s}\" (parameter values cannot be expressions)"
            )),
            other => Err(format!(
                "parameter `{name}` must be a number or a table `{{ value = .., doc = \"..\" }}`, found {}",
                article(other.type_str())
            )),
        };
        let text = match expr {
            Ok(PExpr::Num(t)) => t,
            Ok(PExpr::Neg(inner)) => format!("-{inner}"),
            Ok(other) => other.to_string(),
            Err(msg) => {
                self.diags.error(v.span(), msg);
                return None;
            }
        };
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() => Some((x, text)),
            _ => {
                self.diags.error(
                    v.span(),
                    format!("parameter `{name}`: `{text}` is not a finite number"),
                );
                None
            }
        }
    }
}

/// "an integer", "a string", ...
fn article(type_name: &str) -> String {
    let an = matches!(type_name.as_bytes().first(), Some(b'a' | b'i'));
    format!("{} {type_name}", if an { "an" } else { "a" })
}

/// A TOML integer as `Num` (negative: `Neg(Num)`); `None` if out of range.
fn integer(digits: &str, radix: u32) -> Option<PExpr> {
    let value = i128::from_str_radix(digits, radix).ok()?;
    let num = PExpr::Num(value.unsigned_abs().to_string());
    Some(if value < 0 {
        PExpr::Neg(Box::new(num))
    } else {
        num
    })
}

/// A TOML float as `Num` with Rust's shortest round-trip text (negative: `Neg(Num)`).
fn float(text: &str) -> Result<PExpr, String> {
    let value: f64 = text
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if !value.is_finite() {
        return Err(format!("`{text}` is not a finite number"));
    }
    let num = PExpr::Num(format!("{}", value.abs()));
    Ok(if value < 0.0 {
        PExpr::Neg(Box::new(num))
    } else {
        num
    })
}

/// Source offset of the first character of a string value, if its text is verbatim there.
fn string_content(source: &str, span: Range<usize>, value: &str) -> Option<usize> {
    let raw = source.get(span.clone())?;
    let (delim, mut start) = if raw.starts_with("\"\"\"") || raw.starts_with("'''") {
        (3, span.start + 3)
    } else {
        (1, span.start + 1)
    };
    // A newline right after an opening `"""` is not part of the string.
    if delim == 3 {
        if source[start..].starts_with("\r\n") {
            start += 2;
        } else if source[start..].starts_with('\n') {
            start += 1;
        }
    }
    let end = span.end.checked_sub(delim)?;
    (source.get(start..end)? == value).then_some(start)
}

/// The `# comment` after `offset` on its line, trimmed; `None` if there is none or it is
/// empty.
fn trailing_comment(diags: &Diags, offset: usize) -> Option<String> {
    let rest = diags.index().rest_of_line(offset).trim_start();
    let comment = rest.strip_prefix('#')?.trim();
    (!comment.is_empty()).then(|| comment.to_owned())
}

/// The allowed key closest to a misspelt one, if it is close (edit distance <= 2).
fn closest<'k>(key: &str, allowed: &[&'k str]) -> Option<&'k str> {
    allowed
        .iter()
        .map(|a| (edit_distance(key, a), *a))
        .filter(|(d, _)| *d <= 2 && *d < key.len())
        .min_by_key(|(d, _)| *d)
        .map(|(_, a)| a)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

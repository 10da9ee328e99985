//! The `[[joints]]` tables and the `tool` frame: DH rows or general frames, inertia,
//! friction, limits.

use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::super::frame::{quarter_turn_expr, quarter_turns};
use super::super::{DhConvention, DhRow, Joint, JointFrame, JointKind, Limits, Placement, Tool};
use super::{JointSites, PExpr, Walker, article, zeros3};

const JOINT_KEYS: &[&str] = &[
    "name", "type", "a", "alpha", "d", "theta", "origin", "axis", "mass", "com", "inertia",
    "viscous", "coulomb", "limits",
];
const DH_KEYS: [&str; 4] = ["a", "alpha", "d", "theta"];
const FRAME_KEYS: &[&str] = &["xyz", "rpy"];
const LIMIT_KEYS: &[&str] = &["lower", "upper", "velocity", "effort"];

impl Walker<'_, '_> {
    pub(super) fn joints(&mut self, top: &DeTable<'_>, dh: Option<DhConvention>) -> Vec<Joint> {
        let Some(v) = top.get("joints") else {
            self.diags.error(
                0..0,
                "missing top-level field `joints` (one `[[joints]]` table per joint, base to tip)",
            );
            return Vec::new();
        };
        let DeValue::Array(items) = v.get_ref() else {
            self.diags.error(
                v.span(),
                format!(
                    "`joints` must be an array of tables (write one `[[joints]]` table per joint), found {}",
                    article(v.get_ref().type_str())
                ),
            );
            return Vec::new();
        };
        if items.is_empty() {
            self.diags.error(
                v.span(),
                "the model has no joints; add at least one `[[joints]]` table",
            );
        }
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let number = i + 1;
            let DeValue::Table(t) = item.get_ref() else {
                self.diags.error(
                    item.span(),
                    format!(
                        "joint {number} must be a table, found {}",
                        article(item.get_ref().type_str())
                    ),
                );
                continue;
            };
            out.push(self.joint(number, item.span(), t, dh));
        }
        out
    }

    fn joint(
        &mut self,
        number: usize,
        span: Range<usize>,
        t: &DeTable<'_>,
        dh: Option<DhConvention>,
    ) -> Joint {
        let of = format!(" of joint {number}");
        self.unknown_keys(t, JOINT_KEYS, &format!("in joint {number}"));
        let mut sites = JointSites {
            table: span.clone(),
            ..JointSites::default()
        };
        let name = match t.get("name") {
            Some(v) => {
                sites.name = Some(v.span());
                self.string(v, &format!("`name`{of}"))
                    .unwrap_or_else(|| format!("q{number}"))
            }
            None => format!("q{number}"),
        };
        let kind = match t.get("type") {
            None => {
                self.diags.error(
                    span.clone(),
                    format!("joint {number}: missing field `type` (`revolute` or `prismatic`)"),
                );
                JointKind::Revolute
            }
            Some(v) => match self.string(v, &format!("`type`{of}")).as_deref() {
                Some("revolute") => JointKind::Revolute,
                Some("prismatic") => JointKind::Prismatic,
                Some(other) => {
                    self.diags.error(
                        v.span(),
                        format!(
                            "joint {number}: unknown joint type `{other}`; expected `revolute` or `prismatic`"
                        ),
                    );
                    JointKind::Revolute
                }
                None => JointKind::Revolute,
            },
        };
        let field = |w: &mut Self, key: &str, required: bool| -> (PExpr, Option<usize>) {
            match t.get(key) {
                Some(v) => w.expr(v, format!("`{key}`{of}")),
                None => {
                    if required {
                        w.diags.error(
                            span.clone(),
                            format!("joint {number}: missing field `{key}`"),
                        );
                    }
                    (PExpr::zero(), None)
                }
            }
        };
        let placement = if t.get("origin").is_some() || t.get("axis").is_some() || dh.is_none() {
            for key in DH_KEYS {
                if let Some((k, _)) = t.get_key_value(key) {
                    self.diags.error(
                        k.span(),
                        format!(
                            "joint {number}: `{key}` is a DH key, but the joint is placed by `origin` and `axis`; give one or the other"
                        ),
                    );
                }
            }
            Placement::Frame(self.joint_frame(number, &span, t))
        } else {
            Placement::Dh(DhRow {
                a: field(self, "a", true).0,
                alpha: field(self, "alpha", true).0,
                d: field(self, "d", true).0,
                theta: field(self, "theta", true).0,
            })
        };
        let (mass, mass_site) = field(self, "mass", true);
        let (viscous, viscous_site) = field(self, "viscous", false);
        let (coulomb, coulomb_site) = field(self, "coulomb", false);
        sites.mass = mass_site;
        sites.friction = [viscous_site, coulomb_site];
        let com = match t.get("com") {
            Some(v) => self.vec3(v, "com", &of),
            None => zeros3(),
        };
        let mut inertia = [zeros3(), zeros3(), zeros3()];
        if let Some(v) = t.get("inertia") {
            sites.inertia_span = Some(v.span());
            let what = format!("`inertia`{of}");
            if let Some(rows) = self.array(v, 3, &what, " (3 rows of 3)") {
                for (r, row) in rows.iter().enumerate() {
                    let row_what = format!("row {r} of `inertia`{of}");
                    if let Some(cells) = self.array(row, 3, &row_what, "") {
                        for (c, cell) in cells.iter().enumerate() {
                            let (e, site) = self.expr(cell, format!("`inertia[{r}][{c}]`{of}"));
                            inertia[r][c] = e;
                            sites.inertia[r][c] = site;
                        }
                    }
                }
            }
        }
        let limits = match t.get("limits") {
            Some(v) => self.limits(v, &of),
            None => Limits::default(),
        };
        self.sites.joints.push(sites);
        Joint {
            name,
            kind,
            placement,
            mass,
            com,
            inertia,
            viscous,
            coulomb,
            limits,
        }
    }

    /// `origin = { xyz, rpy }` and `axis` of a joint placed by a general frame.
    fn joint_frame(&mut self, number: usize, span: &Range<usize>, t: &DeTable<'_>) -> JointFrame {
        let of = format!(" of joint {number}");
        let (xyz, rpy) = match t.get("origin") {
            Some(v) => self.origin(v, "origin", &of),
            None => (zeros3(), zeros3()),
        };
        let axis = match t.get("axis") {
            Some(v) => self.axis(v, &of),
            None => {
                self.diags.error(
                    span.clone(),
                    format!(
                        "joint {number}: missing field `axis` (the joint axis in the joint frame, e.g. `axis = [0, 0, 1]`)"
                    ),
                );
                [PExpr::zero(), PExpr::zero(), PExpr::Num("1".into())]
            }
        };
        JointFrame { xyz, rpy, axis }
    }

    /// An inline table `{ xyz = [..], rpy = [..] }` (both default to zeros); an rpy angle that
    /// is a multiple of pi/2 to double precision is taken as exactly it.
    fn origin(
        &mut self,
        v: &Spanned<DeValue<'_>>,
        key: &str,
        of: &str,
    ) -> ([PExpr; 3], [PExpr; 3]) {
        let DeValue::Table(table) = v.get_ref() else {
            self.diags.error(
                v.span(),
                format!(
                    "`{key}`{of} must be a table `{{ xyz = [x, y, z], rpy = [roll, pitch, yaw] }}`, found {}",
                    article(v.get_ref().type_str())
                ),
            );
            return (zeros3(), zeros3());
        };
        self.unknown_keys(table, FRAME_KEYS, &format!("in `{key}`{of}"));
        let xyz = match table.get("xyz") {
            Some(x) => self.vec3(x, &format!("{key}.xyz"), of),
            None => zeros3(),
        };
        let mut rpy = zeros3();
        if let Some(r) = table.get("rpy") {
            let what = format!("`{key}.rpy`{of}");
            if let Some(items) = self.array(r, 3, &what, " (roll, pitch, yaw)") {
                for (i, item) in items.iter().enumerate() {
                    let label = ["roll", "pitch", "yaw"][i];
                    let (e, _) = self.expr(item, format!("`{key}.rpy[{i}]` ({label}){of}"));
                    // The double nearest to k pi/2 is k pi/2; anything else stays as written.
                    rpy[i] = match quarter_turns(&e) {
                        Some((k, _)) => quarter_turn_expr(k),
                        None => e,
                    };
                }
            }
        }
        (xyz, rpy)
    }

    /// `axis = [x, y, z]`: plain numbers, not all zero.
    fn axis(&mut self, v: &Spanned<DeValue<'_>>, of: &str) -> [PExpr; 3] {
        let mut out = zeros3();
        let Some(items) = self.array(v, 3, &format!("`axis`{of}"), " (x, y, z)") else {
            out[2] = PExpr::Num("1".into());
            return out;
        };
        let mut norm = 0.0;
        for (i, item) in items.iter().enumerate() {
            let (e, _) = self.expr(item, format!("`axis[{i}]`{of}"));
            match e.eval(&|_| None) {
                Ok(x) if x.is_finite() => norm += x * x,
                _ => {
                    self.diags.error(
                        item.span(),
                        format!("`axis[{i}]`{of} must be a plain number, found `{e}`"),
                    );
                    norm = f64::NAN;
                }
            }
            out[i] = e;
        }
        if norm == 0.0 {
            self.diags.error(
                v.span(),
                format!("`axis`{of} is the zero vector; give the joint's direction"),
            );
            out[2] = PExpr::Num("1".into());
        }
        out
    }

    /// `tool = { xyz, rpy }`: the end-effector frame in the last link's frame.
    pub(super) fn tool(&mut self, v: &Spanned<DeValue<'_>>) -> Tool {
        let (xyz, rpy) = self.origin(v, "tool", "");
        Tool { xyz, rpy }
    }

    /// `limits = { lower, upper, velocity, effort }`, plain numbers.
    fn limits(&mut self, v: &Spanned<DeValue<'_>>, of: &str) -> Limits {
        let DeValue::Table(table) = v.get_ref() else {
            self.diags.error(
                v.span(),
                format!(
                    "`limits`{of} must be a table `{{ lower = .., upper = .., velocity = .., effort = .. }}`, found {}",
                    article(v.get_ref().type_str())
                ),
            );
            return Limits::default();
        };
        self.unknown_keys(table, LIMIT_KEYS, &format!("in `limits`{of}"));
        let get = |w: &mut Self, key: &str, nonnegative: bool| -> Option<f64> {
            let item = table.get(key)?;
            let value = match item.get_ref() {
                DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
                    .ok()
                    .map(|x| x as f64),
                DeValue::Float(f) => f.as_str().parse::<f64>().ok(),
                _ => None,
            };
            match value {
                Some(x) if x.is_finite() && (!nonnegative || x >= 0.0) => Some(x),
                Some(x) if x.is_finite() => {
                    w.diags.error(
                        item.span(),
                        format!("`limits.{key}`{of} must be >= 0, found {x}"),
                    );
                    None
                }
                _ => {
                    w.diags.error(
                        item.span(),
                        format!("`limits.{key}`{of} must be a finite number"),
                    );
                    None
                }
            }
        };
        let limits = Limits {
            lower: get(self, "lower", false),
            upper: get(self, "upper", false),
            velocity: get(self, "velocity", true),
            effort: get(self, "effort", true),
        };
        if let (Some(lo), Some(hi)) = (limits.lower, limits.upper)
            && lo > hi
        {
            self.diags.error(
                v.span(),
                format!("`limits`{of}: lower = {lo} is above upper = {hi}"),
            );
        }
        limits
    }
}

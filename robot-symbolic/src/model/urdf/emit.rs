//! The chosen chain as a [`Model`]: joint names as identifiers, a mass parameter per link,
//! gravity as `-g` along z, frames, axes, friction and limits.

use std::collections::{HashMap, HashSet};

use super::super::check::{bad_parameter_name, bad_symbol_name};
use super::super::diag::Diags;
use super::chain::Chain;
use super::tree::{Kind, Tree};
use super::value::Num;
use super::value::name_list;
use crate::model::{
    Joint, JointFrame, JointKind, Limits, Model, PExpr, Parameter, Placement, Tool,
};

/// How far from 1 an axis' length may be and still be kept as written.
const UNIT_TOLERANCE: f64 = 1e-9;

/// Builds the model; problems go to `diags` (the model is then a placeholder).
pub(crate) fn model(tree: &Tree, chain: &Chain, path: &str, diags: &mut Diags) -> Model {
    let mut names = Names::default();
    names.taken.insert("g".to_owned());
    let mut parameters = vec![Parameter {
        name: "g".to_owned(),
        value: 9.81,
        value_text: "9.81".to_owned(),
        doc: Some(format!(
            "acceleration of gravity [m/s^2], along -z of the root link `{}` (the ROS convention)",
            tree.links[tree.root].name
        )),
    }];
    let mut mass_names = Vec::new();
    for cj in &chain.joints {
        let link = &tree.links[tree.joints[cj.joint].child];
        let base = format!("{}_mass", identifier(&link.name));
        let name = names.unique(&base, |n| bad_parameter_name(n).is_none());
        let value = if cj.body.mass.value == 0.0 {
            0.0
        } else {
            cj.body.mass.value
        };
        let doc = if cj.lumped.is_empty() {
            format!("mass of link `{}` [kg]", link.name)
        } else {
            format!(
                "mass of link `{}` with {} lumped on [kg]",
                link.name,
                name_list(cj.lumped.iter().map(|&l| tree.links[l].name.as_str()))
            )
        };
        parameters.push(Parameter {
            name: name.clone(),
            value,
            // Plain, as the TOML writer writes it; a lumped (computed) mass is rounded to
            // 15 digits already (see `decimal`), so this is 1.495522, not 1.4955219999999998.
            value_text: format!("{value}"),
            doc: Some(doc),
        });
        mass_names.push(name);
    }
    let mut joints = Vec::new();
    for (cj, mass) in chain.joints.iter().zip(mass_names) {
        let uj = &tree.joints[cj.joint];
        let base = identifier(&uj.name);
        let name = names.unique(&base, |n| bad_symbol_name(n).is_none());
        if name != uj.name {
            diags.warning(
                uj.span.start..uj.span.start + 1,
                format!(
                    "joint `{}`: the model names it `{name}` (joint names must be identifiers, distinct from each other and from the parameters, not reserved)",
                    uj.name
                ),
            );
        }
        let kind = if uj.kind == Kind::Prismatic {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let axis = axis(uj, diags);
        let b = &cj.body;
        joints.push(Joint {
            name,
            kind,
            placement: Placement::Frame(JointFrame {
                xyz: cj.origin.xyz.clone().map(|n| n.expr()),
                rpy: cj.origin.rpy.clone().map(|a| a.expr()),
                axis,
            }),
            mass: PExpr::Param(mass),
            com: b.com.clone().map(|n| n.expr()),
            inertia: b.inertia.clone().map(|row| row.map(|n| n.expr())),
            viscous: uj.damping.as_ref().map_or_else(PExpr::zero, Num::expr),
            coulomb: uj.friction.as_ref().map_or_else(PExpr::zero, Num::expr),
            limits: limits(uj, diags),
        });
    }
    massless_tail(tree, chain, diags);
    let root = &tree.links[tree.root].name;
    let tip = &tree.links[chain.tip].name;
    let description = format!(
        "Imported from {path} (URDF robot `{}`): the chain `{root}` -> `{tip}`, {} movable joint{}; the bodies behind fixed and off-chain joints (held at zero) are lumped onto the links they hang from, those on the fixed base dropped.",
        tree.name,
        joints.len(),
        if joints.len() == 1 { "" } else { "s" }
    );
    Model {
        name: tree.name.clone(),
        description: Some(description),
        dh: None,
        gravity: [
            PExpr::zero(),
            PExpr::zero(),
            PExpr::Neg(Box::new(PExpr::Param("g".to_owned()))),
        ],
        parameters,
        joints,
        tool: chain.tool.as_ref().map(|p| Tool {
            xyz: p.xyz.clone().map(|n| n.expr()),
            rpy: p.rpy.clone().map(|a| a.expr()),
        }),
    }
}

/// A name as an identifier: every character but ASCII letters, digits and `_` becomes `_`,
/// a leading digit gets a `_` before it.
fn identifier(name: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if out.is_empty() {
        out.push('_');
    } else if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    out
}

/// The names given out, and the next suffix to try per base name.
#[derive(Default)]
struct Names {
    taken: HashSet<String>,
    next: HashMap<String, usize>,
}

impl Names {
    /// `base`, else `base_` if `base` is not allowed, then `_2`, `_3`, ... until free.
    fn unique(&mut self, base: &str, allowed: impl Fn(&str) -> bool) -> String {
        let mut base = base.to_owned();
        if !allowed(&base) {
            base.push('_');
        }
        let mut name = base.clone();
        let k = self.next.entry(base.clone()).or_insert(2);
        while self.taken.contains(&name) || !allowed(&name) {
            name = format!("{base}_{k}");
            *k += 1;
        }
        self.taken.insert(name.clone());
        name
    }
}

/// The joint axis: the URDF default (1, 0, 0) when `<axis>` is missing, normalized (with a
/// warning) when not of unit length; zero is an error.
fn axis(uj: &super::tree::Joint, diags: &mut Diags) -> [PExpr; 3] {
    let Some((xyz, span)) = &uj.axis else {
        return [PExpr::Num("1".into()), PExpr::zero(), PExpr::zero()];
    };
    let norm = xyz.iter().map(|n| n.value * n.value).sum::<f64>().sqrt();
    if norm == 0.0 || !norm.is_finite() {
        diags.error(
            span.clone(),
            format!(
                "joint `{}`: the axis is the zero vector; give the joint's direction",
                uj.name
            ),
        );
        return [PExpr::Num("1".into()), PExpr::zero(), PExpr::zero()];
    }
    if (norm - 1.0).abs() <= UNIT_TOLERANCE {
        return xyz.clone().map(|n| n.expr());
    }
    let unit = xyz.clone().map(|n| Num::computed(n.value / norm));
    diags.warning(
        span.clone(),
        format!(
            "joint `{}`: the axis has length {norm}; it is taken as the unit vector ({}, {}, {})",
            uj.name,
            unit[0].expr(),
            unit[1].expr(),
            unit[2].expr()
        ),
    );
    unit.map(|n| n.expr())
}

/// `<limit>` as [`Limits`]: a continuous joint has no position limits; `lower == upper`
/// (an exporter's placeholder, also both missing: URDF's default is 0) means none either,
/// and a velocity or effort of 0 means no such limit (each with a warning). A revolute or
/// prismatic joint without `<limit>`, or without the `effort` or `velocity` URDF requires
/// in it, is taken as unlimited there, with a warning.
fn limits(uj: &super::tree::Joint, diags: &mut Diags) -> Limits {
    let of = format!("joint `{}`", uj.name);
    let needs_limit = matches!(uj.kind, Kind::Revolute | Kind::Prismatic);
    let Some(el) = &uj.limit else {
        if needs_limit {
            let kind = if uj.kind == Kind::Revolute {
                "revolute"
            } else {
                "prismatic"
            };
            diags.warning(
                uj.span.start..uj.span.start + 1,
                format!(
                    "{of} is {kind} but has no `<limit>`, which URDF requires for revolute and prismatic joints: taken as having no position, velocity or effort limit"
                ),
            );
        }
        return Limits::default();
    };
    let mut out = Limits::default();
    if needs_limit {
        for (what, value) in [("effort", el.effort), ("velocity", el.velocity)] {
            if value.is_none() {
                diags.warning(
                    el.span.clone(),
                    format!(
                        "{of}: `<limit>` has no `{what}`, which URDF requires: taken as no {what} limit"
                    ),
                );
            }
        }
    }
    if uj.kind != Kind::Continuous {
        // URDF's defaults for a missing bound are 0.
        let (lo, hi) = (el.lower.unwrap_or(0.0), el.upper.unwrap_or(0.0));
        if el.lower.is_none() && el.upper.is_none() {
            diags.warning(
                el.span.clone(),
                format!(
                    "{of}: `<limit>` gives neither lower nor upper (URDF's default is 0 for both, an exporter's placeholder): taken as no position limits"
                ),
            );
        } else if lo == hi {
            diags.warning(
                el.span.clone(),
                format!(
                    "{of}: `<limit>` gives lower = upper = {lo} (an exporter's placeholder): taken as no position limits"
                ),
            );
        } else if lo > hi {
            diags.error(
                el.span.clone(),
                format!("{of}: `<limit>` lower = {lo} is above upper = {hi}"),
            );
        } else {
            out.lower = Some(lo);
            out.upper = Some(hi);
        }
    }
    for (what, value, slot) in [
        ("velocity", el.velocity, &mut out.velocity),
        ("effort", el.effort, &mut out.effort),
    ] {
        match value {
            Some(v) if v < 0.0 => diags.error(
                el.span.clone(),
                format!("{of}: `<limit>` {what} = {v} is negative"),
            ),
            Some(0.0) => diags.warning(
                el.span.clone(),
                format!("{of}: `<limit>` {what} = 0 (an exporter's placeholder): taken as no {what} limit"),
            ),
            other => *slot = other,
        }
    }
    out
}

/// A warning when the links from some joint to the tip carry nothing: M(q) is then singular.
fn massless_tail(tree: &Tree, chain: &Chain, diags: &mut Diags) {
    let empty = |b: &super::chain::LinkBody| {
        b.mass.value == 0.0 && b.inertia.iter().flatten().all(|n| n.value == 0.0)
    };
    let Some(first) = (0..chain.joints.len())
        .rev()
        .take_while(|&k| empty(&chain.joints[k].body))
        .last()
    else {
        return;
    };
    let uj = &tree.joints[chain.joints[first].joint];
    diags.warning(
        uj.span.start..uj.span.start + 1,
        format!(
            "joint `{}` and the joints after it move no mass and no inertia, so M(q) is singular (the equations derive, but forward dynamics and simulate fail)",
            uj.name
        ),
    );
}

//! Whole-model printouts of derived equations: the lecture's notation, LaTeX, JSON.

use crate::derive::Equations;
use crate::expr::{Expr, Notation, Printer};
use crate::model::JointKind;
use crate::symbols::SymbolKind;
use serde_json::{Value, json};
use std::fmt::Write;

fn kind_name(k: JointKind) -> &'static str {
    match k {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
    }
}

/// The equations in the lecture's notation, one term a line.
pub fn text(eq: &Equations) -> String {
    let p = Printer::new(&eq.symbols, Notation::Text);
    let n = eq.dof();
    let mut s = String::new();
    let joints: Vec<String> = eq
        .symbols
        .joints
        .iter()
        .map(|j| format!("{} ({})", j.name, kind_name(j.kind)))
        .collect();
    let _ = writeln!(s, "# {}: {} joints: {}", eq.name, n, joints.join(", "));
    let _ = writeln!(s, "# tau = M(q) qdd + V(q, qd) + F(qd) + g(q)");
    let _ = writeln!(
        s,
        "# Ci = cos(qi), Si = sin(qi), C12 = cos(q1 + q2), qdi = dqi/dt; sign(0) = 0"
    );
    let params: Vec<String> = eq
        .symbols
        .symbols()
        .iter()
        .filter_map(|sym| match &sym.kind {
            SymbolKind::Parameter { default, .. } => Some(format!("{} = {default}", sym.name)),
            SymbolKind::Derived(_) => None,
        })
        .chain(
            eq.symbols
                .folded
                .iter()
                .map(|(n, v)| format!("{n} = {v} (folded)")),
        )
        .collect();
    if !params.is_empty() {
        let _ = writeln!(s, "# parameters: {}", params.join(", "));
    }
    let _ = writeln!(s, "\nM(q):");
    for i in 0..n {
        for j in i..n {
            let _ = writeln!(
                s,
                "  M{}{} = {}",
                i + 1,
                j + 1,
                p.expr(&eq.mass_matrix[i][j])
            );
        }
    }
    if n > 1 {
        let _ = writeln!(s, "  (symmetric: Mji = Mij)");
    }
    let mut section = |title: &str, name: &str, v: &[Expr]| {
        let _ = writeln!(s, "\n{title}:");
        for (i, e) in v.iter().enumerate() {
            let _ = writeln!(s, "  {name}{} = {}", i + 1, p.expr(e));
        }
    };
    section("V(q, qd)", "V", &eq.other_effects);
    section("g(q)", "g", &eq.gravity);
    section("F(qd)", "F", &eq.friction);
    let _ = writeln!(s, "\nEnergy:");
    let _ = writeln!(s, "  T = {}", p.expr(&eq.kinetic_energy));
    let _ = writeln!(s, "  P = {}", p.expr(&eq.potential_energy));
    s
}

/// The equations as a LaTeX `align*` block a user can paste into a report.
pub fn latex(eq: &Equations) -> String {
    let p = Printer::new(&eq.symbols, Notation::Latex);
    let n = eq.dof();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "% {}: equations of motion tau = M(q) qdd + V(q, qd) + F(qd) + g(q)",
        eq.name
    );
    let _ = writeln!(
        s,
        "% C_{{i}} = \\cos q_i, S_{{i}} = \\sin q_i, C_{{12}} = \\cos(q_1 + q_2)"
    );
    let _ = writeln!(s, "\\begin{{align*}}");
    let mut lines = Vec::new();
    for i in 0..n {
        for j in i..n {
            lines.push(format!(
                "M_{{{}{}}} &= {}",
                i + 1,
                j + 1,
                p.expr(&eq.mass_matrix[i][j])
            ));
        }
    }
    for (name, v) in [
        ("V", &eq.other_effects),
        ("g", &eq.gravity),
        ("F", &eq.friction),
    ] {
        for (i, e) in v.iter().enumerate() {
            lines.push(format!("{name}_{{{}}} &= {}", i + 1, p.expr(e)));
        }
    }
    lines.push(format!("T &= {}", p.expr(&eq.kinetic_energy)));
    lines.push(format!("P &= {}", p.expr(&eq.potential_energy)));
    let _ = writeln!(s, "{}", lines.join(" \\\\\n"));
    let _ = writeln!(s, "\\end{{align*}}");
    s
}

/// The equations as JSON: every entry as a formula in the code syntax
/// ([`Expr::parse`] reads it back), plus the model's joints and parameters.
pub fn json(eq: &Equations) -> Value {
    let p = Printer::new(&eq.symbols, Notation::Code);
    let vec = |v: &[Expr]| Value::from(v.iter().map(|e| p.expr(e)).collect::<Vec<_>>());
    let mat = |m: &[Vec<Expr>]| Value::from(m.iter().map(|r| vec(r)).collect::<Vec<_>>());
    let params: Vec<Value> = eq
        .symbols
        .symbols()
        .iter()
        .filter_map(|sym| match &sym.kind {
            SymbolKind::Parameter { default, doc } => {
                Some(json!({"name": sym.name, "default": default, "doc": doc}))
            }
            SymbolKind::Derived(_) => None,
        })
        .collect();
    let derived: Vec<Value> = eq
        .symbols
        .symbols()
        .iter()
        .filter_map(|sym| match &sym.kind {
            SymbolKind::Derived(d) => Some(json!({"name": sym.name, "definition": d.to_string()})),
            SymbolKind::Parameter { .. } => None,
        })
        .chain(
            eq.symbols
                .const_angles()
                .iter()
                .map(|a| json!({"name": a.name, "definition": a.def.to_string(), "angle": true})),
        )
        .collect();
    json!({
        "model": eq.name,
        "dof": eq.dof(),
        "joints": eq.symbols.joints.iter().map(|j| json!({"name": j.name, "type": kind_name(j.kind)})).collect::<Vec<_>>(),
        "parameters": params,
        "folded_parameters": eq.symbols.folded.iter().map(|(n, v)| json!({"name": n, "value": v})).collect::<Vec<_>>(),
        "derived_constants": derived,
        "M": mat(&eq.mass_matrix),
        "V": vec(&eq.other_effects),
        "g": vec(&eq.gravity),
        "F": vec(&eq.friction),
        "C": mat(&eq.coriolis),
        "kinetic_energy": p.expr(&eq.kinetic_energy),
        "potential_energy": p.expr(&eq.potential_energy),
        "joint_positions": eq.joint_positions.iter().map(|v| vec(v)).collect::<Vec<_>>(),
    })
}

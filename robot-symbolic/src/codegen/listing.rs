//! A program as numbered assignments a person can read and check, as SYMORO users read
//! its customized Newton-Euler: `derive --format program`.

use super::ir::{Id, Op, Program};
use std::collections::HashMap;
use std::fmt::Write;

/// The program as text: a header with the operation counts, one line per operation
/// (`t12 = t3 * t7`), inputs by name (parameters as in the model file, `q1`, `qd1`, `u1`),
/// literals inline, and the outputs at the end (`m11 = t40`). The sine and cosine of one
/// argument are one `sin_cos` line, as the generated code computes them.
pub fn listing(p: &Program, title: &str) -> String {
    let mut names: Vec<String> = Vec::with_capacity(p.nodes().len());
    let mut k = 0;
    for n in p.nodes() {
        names.push(match n.op {
            Op::Param(j) => p.params()[j as usize].clone(),
            Op::Q(j) => format!("q{}", j + 1),
            Op::Qd(j) => format!("qd{}", j + 1),
            Op::U(j) => format!("u{}", j + 1),
            Op::Const(v) => format!("{v}"),
            _ => {
                k += 1;
                format!("t{k}")
            }
        });
    }
    let cos_of: HashMap<Id, usize> = p
        .nodes()
        .iter()
        .enumerate()
        .filter_map(|(i, n)| match n.op {
            Op::Cos(a) => Some((a, i)),
            _ => None,
        })
        .collect();
    // Each sin/cos pair is printed at the earlier of its two nodes, as one sin_cos.
    let mut pair_at: HashMap<usize, (usize, usize, Id)> = HashMap::new();
    let mut paired = std::collections::HashSet::new();
    for (i, n) in p.nodes().iter().enumerate() {
        if let Op::Sin(arg) = n.op {
            if let Some(&ci) = cos_of.get(&arg) {
                pair_at.insert(i.min(ci), (i, ci, arg));
                paired.insert(i.max(ci));
            }
        }
    }
    let c = p.op_counts();
    let mut out = String::new();
    let _ = writeln!(out, "{title}: {} operations ({c})", c.total());
    let a = |id: Id| names[id.index()].as_str();
    for (i, n) in p.nodes().iter().enumerate() {
        if n.op.is_leaf() || paired.contains(&i) {
            continue;
        }
        let rhs = match n.op {
            Op::Add(x, y) => format!("{} + {}", a(x), a(y)),
            Op::Sub(x, y) => format!("{} - {}", a(x), a(y)),
            Op::Mul(x, y) => format!("{} * {}", a(x), a(y)),
            Op::Div(x, y) => format!("{} / {}", a(x), a(y)),
            Op::Neg(x) => format!("-{}", a(x)),
            Op::Sqrt(x) => format!("sqrt({})", a(x)),
            Op::Tan(x) => format!("tan({})", a(x)),
            Op::Powf(x, y) => format!("{} ^ {}", a(x), a(y)),
            Op::Sign(x) => format!("sign({})", a(x)),
            _ if pair_at.contains_key(&i) => {
                let (si, ci, arg) = pair_at[&i];
                let _ = writeln!(
                    out,
                    "  ({}, {}) = sin_cos({})",
                    names[si],
                    names[ci],
                    a(arg)
                );
                continue;
            }
            Op::Sin(x) => format!("sin({})", a(x)),
            Op::Cos(x) => format!("cos({})", a(x)),
            _ => unreachable!("leaves are skipped"),
        };
        let _ = writeln!(out, "  {} = {rhs}", names[i]);
    }
    for o in p.outputs() {
        let _ = writeln!(out, "  {} = {}", o.name, a(o.node));
    }
    out
}

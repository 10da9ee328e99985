//! The sines and cosines of a program that one vectorized call can compute together: those
//! whose arguments need no other trigonometry (the joint angles and their sums, as a rule).
//! The Rust backend and the JIT both evaluate them with one `sin_cos_array` / `sin_cos_n`.

use std::collections::{HashMap, HashSet};

use super::ir::{Id, Op, Program};

/// One argument of a [`Program::trig_group`], with the nodes of its sine and cosine (either
/// may be absent).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrigArg {
    /// The argument's node.
    pub arg: Id,
    /// Position of its `sin` node, if the program has one.
    pub sin: Option<usize>,
    /// Position of its `cos` node, if the program has one.
    pub cos: Option<usize>,
}

impl Program {
    /// The sines and cosines among nodes `start..` whose arguments need no trigonometry, one
    /// entry per argument in the order of its first sine or cosine; empty when fewer than two
    /// arguments qualify (one angle gains nothing from a vectorized call).
    pub fn trig_group(&self, start: usize) -> Vec<TrigArg> {
        let nodes = self.nodes();
        let mut has_trig = vec![false; nodes.len()];
        for (i, node) in nodes.iter().enumerate() {
            has_trig[i] = matches!(node.op, Op::Sin(_) | Op::Cos(_) | Op::Tan(_))
                || node.op.args().any(|a| has_trig[a.index()]);
        }
        let (mut sin_of, mut cos_of) = (HashMap::new(), HashMap::new());
        for (i, node) in nodes.iter().enumerate().skip(start) {
            match node.op {
                Op::Sin(a) => sin_of.insert(a, i),
                Op::Cos(a) => cos_of.insert(a, i),
                _ => None,
            };
        }
        let mut group = Vec::new();
        let mut seen = HashSet::new();
        for node in &nodes[start.min(nodes.len())..] {
            let (Op::Sin(a) | Op::Cos(a)) = node.op else {
                continue;
            };
            if !has_trig[a.index()] && seen.insert(a) {
                group.push(TrigArg {
                    arg: a,
                    sin: sin_of.get(&a).copied(),
                    cos: cos_of.get(&a).copied(),
                });
            }
        }
        if group.len() < 2 {
            group.clear();
        }
        group
    }

    /// Which nodes the group's arguments are computed from, the arguments included (none
    /// of them trigonometry, by the group's choice).
    pub fn needed_by(&self, group: &[TrigArg]) -> Vec<bool> {
        let nodes = self.nodes();
        let mut need = vec![false; nodes.len()];
        for t in group {
            need[t.arg.index()] = true;
        }
        for i in (0..nodes.len()).rev() {
            if need[i] {
                for a in nodes[i].op.args() {
                    need[a.index()] = true;
                }
            }
        }
        need
    }
}

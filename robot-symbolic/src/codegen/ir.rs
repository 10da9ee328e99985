//! The straight-line program both backends share: an SSA list of f64 operations, built
//! through a hash-consing [`Builder`] so that a subexpression used twice is computed once.

use std::collections::HashMap;

/// A node of a [`Program`] (or of the [`Builder`] making it): only the builder hands them
/// out, and a node only refers to nodes before it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Id(u32);

impl Id {
    /// The node's position in [`Program::nodes`] (or in the builder).
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// The node at position `i`.
    pub(crate) fn from_index(i: usize) -> Id {
        Id(u32::try_from(i).expect("fewer than 2^32 nodes"))
    }
}

/// One SSA operation over f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// Model parameter `i` (the `i`-th entry of [`Program::params`]).
    Param(u16),
    /// Position of joint `i` (0-based).
    Q(u16),
    /// Velocity of joint `i` (0-based).
    Qd(u16),
    /// Entry `i` of the third input vector: the accelerations of inverse dynamics, the
    /// torques of forward dynamics.
    U(u16),
    /// A literal.
    Const(f64),
    /// `a + b`.
    Add(Id, Id),
    /// `a - b`.
    Sub(Id, Id),
    /// `a * b`.
    Mul(Id, Id),
    /// `a / b`.
    Div(Id, Id),
    /// `-a`.
    Neg(Id),
    /// `sqrt(a)`.
    Sqrt(Id),
    /// `sin(a)`; with a [`Op::Cos`] of the same argument both come from one `sin_cos`.
    Sin(Id),
    /// `cos(a)`.
    Cos(Id),
    /// `tan(a)`.
    Tan(Id),
    /// `a ^ b` (real exponent).
    Powf(Id, Id),
    /// MATLAB `sign(a)`, with sign(0) = 0.
    Sign(Id),
}

impl Op {
    /// The operands.
    pub fn args(&self) -> impl Iterator<Item = Id> {
        let (a, b) = match *self {
            Op::Param(_) | Op::Q(_) | Op::Qd(_) | Op::U(_) | Op::Const(_) => (None, None),
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) | Op::Powf(a, b) => {
                (Some(a), Some(b))
            }
            Op::Neg(a) | Op::Sqrt(a) | Op::Sin(a) | Op::Cos(a) | Op::Tan(a) | Op::Sign(a) => {
                (Some(a), None)
            }
        };
        a.into_iter().chain(b)
    }

    /// Whether this is an input or a literal (free to repeat in generated code).
    pub fn is_leaf(&self) -> bool {
        matches!(
            self,
            Op::Param(_) | Op::Q(_) | Op::Qd(_) | Op::U(_) | Op::Const(_)
        )
    }
}

/// Hashable form of an op (f64 by its bits).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum OpKey {
    Leaf(u8, u64),
    Bin(u8, Id, Id),
    Un(u8, Id),
}

fn key(op: &Op) -> OpKey {
    match *op {
        Op::Param(i) => OpKey::Leaf(0, i as u64),
        Op::Q(i) => OpKey::Leaf(1, i as u64),
        Op::Qd(i) => OpKey::Leaf(2, i as u64),
        Op::U(i) => OpKey::Leaf(4, i as u64),
        // -0.0 and 0.0 are one constant here: they only arise from folding.
        Op::Const(c) => OpKey::Leaf(3, if c == 0.0 { 0 } else { c.to_bits() }),
        Op::Add(a, b) => OpKey::Bin(0, a, b),
        Op::Sub(a, b) => OpKey::Bin(1, a, b),
        Op::Mul(a, b) => OpKey::Bin(2, a, b),
        Op::Div(a, b) => OpKey::Bin(3, a, b),
        Op::Powf(a, b) => OpKey::Bin(4, a, b),
        Op::Neg(a) => OpKey::Un(0, a),
        Op::Sqrt(a) => OpKey::Un(1, a),
        Op::Sin(a) => OpKey::Un(2, a),
        Op::Cos(a) => OpKey::Un(3, a),
        Op::Tan(a) => OpKey::Un(4, a),
        Op::Sign(a) => OpKey::Un(5, a),
    }
}

/// What a node depends on, for ordering: parameter-only nodes first, then configuration-only ones,
/// then the rest (a stable order that keeps every node after its operands).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    /// Literals and parameters, and anything computed from them only.
    Params,
    /// Depends on the joint positions (angles, sines and cosines), not on velocities.
    Config,
    /// Everything else.
    State,
}

/// A node: an operation and a name suggestion for generated code.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// The operation.
    pub op: Op,
    /// Preferred local name (`c12`, `m2_a1_a2`), if the lowering had a good one.
    pub name: Option<String>,
    /// Dependency class.
    pub stage: Stage,
}

/// A named output of a program.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// Name used for the local in generated code (`m11`, `v2`, `x1`).
    pub name: String,
    /// The node holding the value.
    pub node: Id,
}

/// A straight-line program: nodes in evaluation order and the outputs read from them.
///
/// Inputs are [`Op::Param`], [`Op::Q`], [`Op::Qd`] and [`Op::U`] nodes; parameter `i` is the model
/// parameter named `params()[i]` (none when the parameters were folded in).
///
/// Only [`Builder::finish`] makes one, so that its invariants hold: every node comes after
/// its operands, the parameter-only nodes form a prefix, every output is a node.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    params: Vec<String>,
    dof: usize,
    nodes: Vec<Node>,
    outputs: Vec<Output>,
}

impl Program {
    /// Names of the model parameters, in input order.
    pub fn params(&self) -> &[String] {
        &self.params
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The nodes, each after its operands; parameter-only nodes form a prefix.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// Node `id`.
    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.index()]
    }

    /// The outputs, in order.
    pub fn outputs(&self) -> &[Output] {
        &self.outputs
    }

    /// How often each node is used as an operand or an output.
    pub fn use_counts(&self) -> Vec<u32> {
        let mut uses = vec![0u32; self.nodes.len()];
        for n in &self.nodes {
            for a in n.op.args() {
                uses[a.index()] += 1;
            }
        }
        for o in &self.outputs {
            uses[o.node.index()] += 1;
        }
        uses
    }

    /// Number of arithmetic operations (excluding inputs and literals), a cost measure.
    pub fn op_count(&self) -> usize {
        self.nodes.iter().filter(|n| !n.op.is_leaf()).count()
    }

    /// Number of leading nodes that depend on the parameters only.
    pub fn param_prefix(&self) -> usize {
        self.nodes
            .iter()
            .take_while(|n| n.stage == Stage::Params)
            .count()
    }
}

/// Operation counts of a program by kind (a sine and cosine of one argument count as one
/// `sin_cos`, as both backends compute them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Multiplications.
    pub mul: usize,
    /// Additions and subtractions.
    pub add: usize,
    /// Negations.
    pub neg: usize,
    /// Divisions.
    pub div: usize,
    /// Calls of sin, cos, sin_cos, tan, sqrt, powf and sign.
    pub calls: usize,
}

impl OpCounts {
    /// All operations.
    pub fn total(&self) -> usize {
        self.mul + self.add + self.neg + self.div + self.calls
    }
}

impl std::fmt::Display for OpCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} mul + {} add + {} neg + {} div + {} calls",
            self.mul, self.add, self.neg, self.div, self.calls
        )
    }
}

impl Program {
    /// Operation counts by kind.
    pub fn op_counts(&self) -> OpCounts {
        let mut c = OpCounts::default();
        let sines: std::collections::HashSet<Id> = self
            .nodes
            .iter()
            .filter_map(|n| match n.op {
                Op::Sin(a) => Some(a),
                _ => None,
            })
            .collect();
        for n in &self.nodes {
            match n.op {
                Op::Mul(..) => c.mul += 1,
                Op::Add(..) | Op::Sub(..) => c.add += 1,
                Op::Neg(_) => c.neg += 1,
                Op::Div(..) => c.div += 1,
                // The cosine of an argument whose sine is computed comes with it.
                Op::Cos(a) if sines.contains(&a) => {}
                Op::Sin(_) | Op::Cos(_) | Op::Tan(_) | Op::Sqrt(_) | Op::Powf(..) | Op::Sign(_) => {
                    c.calls += 1
                }
                _ => {}
            }
        }
        c
    }
}

/// Builds a [`Program`], sharing equal nodes and folding zeros, ones and literals.
#[derive(Default)]
pub struct Builder {
    nodes: Vec<Node>,
    index: HashMap<OpKey, Id>,
    params: Vec<String>,
    dof: usize,
    /// Move negations outwards and into subtractions (see [`Builder::with_sign_folding`]).
    signs: bool,
}

impl Builder {
    /// A builder for an arm with `dof` joints and these parameter inputs.
    pub fn new(params: Vec<String>, dof: usize) -> Builder {
        Builder {
            params,
            dof,
            ..Builder::default()
        }
    }

    /// Also folds signs: `a + (-b)` is `a - b`, `(-a) * b` is `-(a * b)`, `-(a - b)` is
    /// `b - a`, so that a negation costs nothing where a sum absorbs it. Each rewrite is
    /// exact in floating point (up to the sign of a zero). Off by default, so that the
    /// closed-form programs keep their evaluation order bit for bit.
    pub fn with_sign_folding(mut self) -> Builder {
        self.signs = true;
        self
    }

    /// Number of nodes so far (a measure of the work a lowering did).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether no node was pushed yet.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The rewrite of [`Builder::with_sign_folding`], if one applies.
    fn fold_signs(&mut self, op: Op) -> Option<Id> {
        let neg = |s: &Builder, id: Id| match s.op(id) {
            Op::Neg(x) => Some(x),
            _ => None,
        };
        match op {
            Op::Add(a, b) => match (neg(self, a), neg(self, b)) {
                (_, Some(y)) => Some(self.push(Op::Sub(a, y))),
                (Some(x), None) => Some(self.push(Op::Sub(b, x))),
                _ => None,
            },
            Op::Sub(a, b) => match (neg(self, a), neg(self, b)) {
                (_, Some(y)) => Some(self.push(Op::Add(a, y))),
                (Some(x), None) => {
                    let s = self.push(Op::Add(x, b));
                    Some(self.push(Op::Neg(s)))
                }
                _ => None,
            },
            Op::Mul(a, b) => match (neg(self, a), neg(self, b)) {
                (Some(x), Some(y)) => Some(self.push(Op::Mul(x, y))),
                (Some(x), None) => {
                    let m = self.push(Op::Mul(x, b));
                    Some(self.push(Op::Neg(m)))
                }
                (None, Some(y)) => {
                    let m = self.push(Op::Mul(a, y));
                    Some(self.push(Op::Neg(m)))
                }
                _ => None,
            },
            Op::Neg(a) => match self.op(a) {
                Op::Sub(x, y) => Some(self.push(Op::Sub(y, x))),
                _ => None,
            },
            _ => None,
        }
    }

    /// The op of a node.
    pub fn op(&self, id: Id) -> Op {
        self.nodes[id.index()].op
    }

    /// The literal value of a node, if it is one.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.op(id) {
            Op::Const(c) => Some(c),
            _ => None,
        }
    }

    /// Sets the name hint of a node, unless it has one (the first, most specific name wins).
    pub fn name(&mut self, id: Id, name: impl Into<String>) {
        let n = &mut self.nodes[id.index()];
        if n.name.is_none() && !n.op.is_leaf() {
            n.name = Some(name.into());
        }
    }

    /// The name hint of a node.
    pub fn name_of(&self, id: Id) -> Option<&str> {
        self.nodes[id.index()].name.as_deref()
    }

    /// Adds (or finds) a node, folding what can be folded.
    pub fn push(&mut self, op: Op) -> Id {
        if let Some(id) = self.fold(op) {
            return id;
        }
        if self.signs {
            if let Some(id) = self.fold_signs(op) {
                return id;
            }
        }
        let k = key(&op);
        if let Some(&id) = self.index.get(&k) {
            return id;
        }
        // a + b and b + a are one node (the first spelling is kept).
        if let Op::Add(a, b) | Op::Mul(a, b) = op {
            let swapped = if matches!(op, Op::Add(..)) {
                Op::Add(b, a)
            } else {
                Op::Mul(b, a)
            };
            if let Some(&id) = self.index.get(&key(&swapped)) {
                return id;
            }
        }
        let stage = match op {
            Op::Param(_) | Op::Const(_) => Stage::Params,
            Op::Q(_) => Stage::Config,
            Op::Qd(_) | Op::U(_) => Stage::State,
            _ => self.args_stage(&op),
        };
        let id = Id::from_index(self.nodes.len());
        self.nodes.push(Node {
            op,
            name: None,
            stage,
        });
        self.index.insert(k, id);
        id
    }

    fn args_stage(&self, op: &Op) -> Stage {
        op.args()
            .map(|a| self.nodes[a.index()].stage)
            .max()
            .unwrap_or(Stage::Params)
    }

    fn fold(&mut self, op: Op) -> Option<Id> {
        let c = |id: Id| self.as_const(id);
        let lit = |s: &mut Builder, v: f64| Some(s.push(Op::Const(v)));
        match op {
            Op::Add(a, b) => match (c(a), c(b)) {
                (Some(x), Some(y)) => lit(self, x + y),
                (Some(0.0), _) => Some(b),
                (_, Some(0.0)) => Some(a),
                _ => None,
            },
            Op::Sub(a, b) => match (c(a), c(b)) {
                (Some(x), Some(y)) => lit(self, x - y),
                (Some(0.0), _) => Some(self.push(Op::Neg(b))),
                (_, Some(0.0)) => Some(a),
                _ => None,
            },
            Op::Mul(a, b) => match (c(a), c(b)) {
                (Some(x), Some(y)) => lit(self, x * y),
                (Some(0.0), _) | (_, Some(0.0)) => lit(self, 0.0),
                (Some(1.0), _) => Some(b),
                (_, Some(1.0)) => Some(a),
                (Some(-1.0), _) => Some(self.push(Op::Neg(b))),
                (_, Some(-1.0)) => Some(self.push(Op::Neg(a))),
                _ => None,
            },
            Op::Div(a, b) => match (c(a), c(b)) {
                (Some(x), Some(y)) if y != 0.0 => lit(self, x / y),
                (_, Some(1.0)) => Some(a),
                _ => None,
            },
            Op::Neg(a) => match self.op(a) {
                Op::Const(x) => lit(self, -x),
                Op::Neg(x) => Some(x),
                _ => None,
            },
            Op::Sqrt(a) => c(a).map(|x| x.sqrt()).and_then(|v| lit(self, v)),
            Op::Sin(a) => c(a).map(|x| x.sin()).and_then(|v| lit(self, v)),
            Op::Cos(a) => c(a).map(|x| x.cos()).and_then(|v| lit(self, v)),
            Op::Tan(a) => c(a).map(|x| x.tan()).and_then(|v| lit(self, v)),
            Op::Powf(a, b) => match (c(a), c(b)) {
                (Some(x), Some(y)) => lit(self, x.powf(y)),
                (_, Some(1.0)) => Some(a),
                _ => None,
            },
            Op::Sign(a) => c(a).map(crate::codegen::sign).and_then(|v| lit(self, v)),
            Op::Param(_) | Op::Q(_) | Op::Qd(_) | Op::U(_) | Op::Const(_) => None,
        }
    }

    /// A literal.
    pub fn lit(&mut self, v: f64) -> Id {
        self.push(Op::Const(v))
    }

    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        self.push(Op::Add(a, b))
    }

    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        self.push(Op::Sub(a, b))
    }

    /// `a * b`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        self.push(Op::Mul(a, b))
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        self.push(Op::Neg(a))
    }

    /// Finishes the program: drops nodes no output needs and puts parameter-only nodes
    /// first, trigonometry next (both orders keep operands before their users).
    pub fn finish(self, outputs: Vec<Output>) -> Program {
        let n = self.nodes.len();
        let mut live = vec![false; n];
        for o in &outputs {
            live[o.node.index()] = true;
        }
        for i in (0..n).rev() {
            if live[i] {
                for a in self.nodes[i].op.args() {
                    live[a.index()] = true;
                }
            }
        }
        let mut order: Vec<usize> = (0..n).filter(|&i| live[i]).collect();
        order.sort_by_key(|&i| self.nodes[i].stage);
        let mut remap = vec![Id(u32::MAX); n];
        for (new, &old) in order.iter().enumerate() {
            remap[old] = Id::from_index(new);
        }
        let r = |id: Id| remap[id.index()];
        let nodes = order
            .iter()
            .map(|&old| {
                let node = &self.nodes[old];
                let op = match node.op {
                    Op::Add(a, b) => Op::Add(r(a), r(b)),
                    Op::Sub(a, b) => Op::Sub(r(a), r(b)),
                    Op::Mul(a, b) => Op::Mul(r(a), r(b)),
                    Op::Div(a, b) => Op::Div(r(a), r(b)),
                    Op::Powf(a, b) => Op::Powf(r(a), r(b)),
                    Op::Neg(a) => Op::Neg(r(a)),
                    Op::Sqrt(a) => Op::Sqrt(r(a)),
                    Op::Sin(a) => Op::Sin(r(a)),
                    Op::Cos(a) => Op::Cos(r(a)),
                    Op::Tan(a) => Op::Tan(r(a)),
                    Op::Sign(a) => Op::Sign(r(a)),
                    leaf => leaf,
                };
                Node {
                    op,
                    name: node.name.clone(),
                    stage: node.stage,
                }
            })
            .collect();
        let outputs = outputs
            .into_iter()
            .map(|o| Output {
                name: o.name,
                node: r(o.node),
            })
            .collect();
        Program {
            params: self.params,
            dof: self.dof,
            nodes,
            outputs,
        }
    }
}

//! From evalexpr's operator trees to one [`Tape`] for all joints.
//!
//! Each tree is typed as it is compiled (every variable and literal is a float after
//! [`super::floats_only`], comparisons give booleans) and only what evaluates exactly as
//! evalexpr evaluates it, and cannot fail, is compiled: arithmetic, `^`, `%`, unary minus,
//! comparisons, `&&`, `||`, `!`, `if(c, a, b)`, the functions of [`super::FUNCTIONS`] and the
//! float functions of evalexpr's `math::` builtins, on the types they accept. A text with
//! anything else (a string, a tuple as a value, an integer-only builtin, `;` chains, a
//! wrong argument count, a boolean result) is left to evalexpr's tree, which gives its
//! answer or its error as before.
//!
//! The values of all joints share one program: equal subexpressions are computed once
//! (`sin(t)` in every joint's text costs one call), and operations on constants are done
//! here, once. Both are exact: the same operation on the same operands gives the same bits.

use std::collections::HashMap;
use std::f64::consts::{E, PI};

use evalexpr::{Node, Operator, Value};

use super::tape::{Binary, Input, Instr, Reg, Tape, Unary};
use super::{Slot, variable_slot};

/// A value of the program being built.
type Id = usize;

/// A node of the program being built, before registers are assigned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Op {
    Input(Input),
    /// A constant, by its bits (so that `0.0`, `-0.0` and each NaN stay apart).
    Const(u64),
    Unary(Unary, Id),
    Binary(Binary, Id, Id),
    Select(Id, Id, Id),
}

/// What a subtree evaluates to, with its type.
#[derive(Clone, Debug)]
enum Val {
    Num(Id),
    Bool(Id),
    Tuple(Vec<Val>),
}

/// The shared program of every joint: nodes with hash-consing and constant folding.
#[derive(Default)]
struct Builder {
    ops: Vec<Op>,
    index: HashMap<Op, Id>,
}

impl Builder {
    fn constant_of(&self, id: Id) -> Option<f64> {
        match self.ops[id] {
            Op::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn intern(&mut self, op: Op) -> Id {
        // A constant condition picks its branch (evalexpr computes both; neither can fail).
        if let Op::Select(c, a, b) = op {
            if let Some(c) = self.constant_of(c) {
                return if c != 0.0 { a } else { b };
            }
        }
        // Operations on constants are computed now, as the tape would compute them.
        let folded = match op {
            Op::Unary(u, a) => self.constant_of(a).map(|x| u.apply(x)),
            Op::Binary(b, x, y) => match (self.constant_of(x), self.constant_of(y)) {
                (Some(x), Some(y)) => Some(b.apply(x, y)),
                _ => None,
            },
            _ => None,
        };
        let op = folded.map_or(op, |v| Op::Const(v.to_bits()));
        if let Some(&id) = self.index.get(&op) {
            return id;
        }
        self.ops.push(op);
        self.index.insert(op, self.ops.len() - 1);
        self.ops.len() - 1
    }

    fn constant(&mut self, v: f64) -> Id {
        self.intern(Op::Const(v.to_bits()))
    }

    fn unary(&mut self, u: Unary, a: Id) -> Id {
        self.intern(Op::Unary(u, a))
    }

    fn binary(&mut self, b: Binary, x: Id, y: Id) -> Id {
        self.intern(Op::Binary(b, x, y))
    }
}

/// Compiles the trees of the joints (`trees[j]` is joint `j`'s) of an `n`-joint arm: the
/// program for the joints it can express (0 for the others), and the joints left to
/// evalexpr.
pub(super) fn compile(trees: &[&Node], n: usize) -> (Tape, Vec<usize>) {
    let mut b = Builder::default();
    let mut outputs = Vec::new();
    let mut rest = Vec::new();
    for (joint, tree) in trees.iter().enumerate() {
        match b.value(tree, n) {
            Some(Val::Num(id)) => outputs.push(id),
            _ => {
                rest.push(joint);
                outputs.push(b.constant(0.0));
            }
        }
    }
    match emit(&b.ops, &outputs) {
        Some(tape) => (tape, rest),
        // More registers than a tape can name: every joint is left to evalexpr.
        None => (Tape::zeros(trees.len()), (0..trees.len()).collect()),
    }
}

impl Builder {
    /// The value of the tree `root`, or `None` if the tape cannot compute it as evalexpr
    /// does. Iterative (post-order with explicit stacks): texts within the limits may be
    /// 1000 operators deep, and the caller's stack is not ours to spend.
    fn value(&mut self, root: &Node, n: usize) -> Option<Val> {
        let mut todo: Vec<(&Node, bool)> = vec![(root, false)];
        let mut done: Vec<Val> = Vec::new();
        while let Some((node, children_done)) = todo.pop() {
            if children_done {
                let args = done.split_off(done.len() - node.children().len());
                // Anything not compiled makes every node above it not compiled either.
                done.push(self.combine(node, args, n)?);
            } else {
                todo.push((node, true));
                todo.extend(node.children().iter().rev().map(|c| (c, false)));
            }
        }
        done.pop()
    }

    /// The value of `node` from its children's values `args`.
    fn combine(&mut self, node: &Node, args: Vec<Val>, n: usize) -> Option<Val> {
        let nums = |args: &[Val]| match *args {
            [Val::Num(x), Val::Num(y)] => Some((x, y)),
            _ => None,
        };
        let binary = |b: &mut Builder, op: Binary| {
            let (x, y) = nums(&args)?;
            Some(b.binary(op, x, y))
        };
        let op = node.operator();
        match op {
            Operator::RootNode => match <[Val; 1]>::try_from(args) {
                Ok([v]) => Some(v),
                Err(_) => None,
            },
            Operator::Const { value } => match value {
                Value::Float(x) => Some(Val::Num(self.constant(*x))),
                Value::Boolean(v) => Some(Val::Bool(self.constant(f64::from(u8::from(*v))))),
                _ => None,
            },
            Operator::VariableIdentifierRead { identifier } => {
                let joint = |i: usize| u16::try_from(i).ok();
                let id = match variable_slot(identifier, n)? {
                    Slot::T => self.intern(Op::Input(Input::T)),
                    Slot::Q(i) => self.intern(Op::Input(Input::Q(joint(i)?))),
                    Slot::Qd(i) => self.intern(Op::Input(Input::Qd(joint(i)?))),
                    Slot::G(i) => self.intern(Op::Input(Input::G(joint(i)?))),
                    Slot::Pi => self.constant(PI),
                    Slot::E => self.constant(E),
                };
                Some(Val::Num(id))
            }
            Operator::Add => binary(self, Binary::Add).map(Val::Num),
            Operator::Sub => binary(self, Binary::Sub).map(Val::Num),
            Operator::Mul => binary(self, Binary::Mul).map(Val::Num),
            Operator::Div => binary(self, Binary::Div).map(Val::Num),
            Operator::Mod => binary(self, Binary::Rem).map(Val::Num),
            Operator::Exp => binary(self, Binary::Pow).map(Val::Num),
            Operator::Gt => binary(self, Binary::Gt).map(Val::Bool),
            Operator::Lt => binary(self, Binary::Lt).map(Val::Bool),
            Operator::Geq => binary(self, Binary::Ge).map(Val::Bool),
            Operator::Leq => binary(self, Binary::Le).map(Val::Bool),
            Operator::Neg => match *args {
                [Val::Num(x)] => Some(Val::Num(self.unary(Unary::Neg, x))),
                _ => None,
            },
            // Values of one type compare by value; of two types, evalexpr says unequal (not
            // compiled: nobody writes that on purpose).
            Operator::Eq | Operator::Neq => {
                let op = if *op == Operator::Eq {
                    Binary::Eq
                } else {
                    Binary::Ne
                };
                match *args {
                    [Val::Num(x), Val::Num(y)] | [Val::Bool(x), Val::Bool(y)] => {
                        Some(Val::Bool(self.binary(op, x, y)))
                    }
                    _ => None,
                }
            }
            Operator::And | Operator::Or => {
                let op = if *op == Operator::And {
                    Binary::And
                } else {
                    Binary::Or
                };
                match *args {
                    [Val::Bool(x), Val::Bool(y)] => Some(Val::Bool(self.binary(op, x, y))),
                    _ => None,
                }
            }
            Operator::Not => match *args {
                [Val::Bool(x)] => Some(Val::Bool(self.unary(Unary::Not, x))),
                _ => None,
            },
            Operator::Tuple => Some(Val::Tuple(args)),
            Operator::FunctionIdentifier { identifier } => match <[Val; 1]>::try_from(args) {
                Ok([argument]) => self.call(identifier, argument),
                Err(_) => None,
            },
            _ => None,
        }
    }

    /// A function call, as [`super::call_math`] or evalexpr's builtins answer it.
    fn call(&mut self, name: &str, argument: Val) -> Option<Val> {
        if let Some(op) = unary_function(name) {
            let Val::Num(x) = argument else { return None };
            return Some(Val::Num(self.unary(op, x)));
        }
        if let Some(op) = binary_function(name) {
            let Val::Tuple(items) = argument else {
                return None;
            };
            let [Val::Num(x), Val::Num(y)] = items[..] else {
                return None;
            };
            return Some(Val::Num(self.binary(op, x, y)));
        }
        if let Some(op) = predicate(name) {
            let Val::Num(x) = argument else { return None };
            return Some(Val::Bool(self.unary(op, x)));
        }
        match name {
            // call_math: a fold over a non-empty tuple from its first item, or one number.
            "min" | "max" => {
                let op = if name == "min" {
                    Binary::Min
                } else {
                    Binary::Max
                };
                let items = match argument {
                    Val::Num(x) => return Some(Val::Num(x)),
                    Val::Tuple(items) if !items.is_empty() => items,
                    _ => return None,
                };
                let mut ids = items.iter().map(|v| match v {
                    Val::Num(x) => Some(*x),
                    _ => None,
                });
                let mut acc = ids.next()??;
                for id in ids {
                    acc = self.binary(op, acc, id?);
                }
                Some(Val::Num(acc))
            }
            // evalexpr's builtin: three arguments, a boolean condition; the value is the
            // chosen branch as it is, so both branches must have one type.
            "if" => {
                let Val::Tuple(items) = argument else {
                    return None;
                };
                match items[..] {
                    [Val::Bool(c), Val::Num(a), Val::Num(b)] => {
                        Some(Val::Num(self.intern(Op::Select(c, a, b))))
                    }
                    [Val::Bool(c), Val::Bool(a), Val::Bool(b)] => {
                        Some(Val::Bool(self.intern(Op::Select(c, a, b))))
                    }
                    _ => None,
                }
            }
            _ => None,
        }
    }
}

/// One-argument float functions: this crate's (see [`super::call_math`]), then evalexpr's
/// `math::` builtins (which this crate's names do not shadow).
fn unary_function(name: &str) -> Option<Unary> {
    Some(match name {
        "sin" | "math::sin" => Unary::Sin,
        "cos" | "math::cos" => Unary::Cos,
        "tan" | "math::tan" => Unary::Tan,
        "asin" | "math::asin" => Unary::Asin,
        "acos" | "math::acos" => Unary::Acos,
        "atan" | "math::atan" => Unary::Atan,
        "sinh" | "math::sinh" => Unary::Sinh,
        "cosh" | "math::cosh" => Unary::Cosh,
        "tanh" | "math::tanh" => Unary::Tanh,
        "math::asinh" => Unary::Asinh,
        "math::acosh" => Unary::Acosh,
        "math::atanh" => Unary::Atanh,
        "exp" | "math::exp" => Unary::Exp,
        "math::exp2" => Unary::Exp2,
        "ln" | "log" | "math::ln" => Unary::Ln,
        "log2" | "math::log2" => Unary::Log2,
        "log10" | "math::log10" => Unary::Log10,
        "sqrt" | "math::sqrt" => Unary::Sqrt,
        "cbrt" | "math::cbrt" => Unary::Cbrt,
        "abs" | "math::abs" => Unary::Abs,
        "sign" => Unary::Sign,
        "floor" => Unary::Floor,
        "ceil" => Unary::Ceil,
        "round" => Unary::Round,
        _ => return None,
    })
}

/// Two-argument float functions (a tuple of two numbers).
fn binary_function(name: &str) -> Option<Binary> {
    Some(match name {
        "atan2" | "math::atan2" => Binary::Atan2,
        "pow" | "math::pow" => Binary::Pow,
        "hypot" | "math::hypot" => Binary::Hypot,
        "math::log" => Binary::Log,
        _ => return None,
    })
}

/// evalexpr's float predicates.
fn predicate(name: &str) -> Option<Unary> {
    Some(match name {
        "math::is_nan" => Unary::IsNan,
        "math::is_finite" => Unary::IsFinite,
        "math::is_infinite" => Unary::IsInfinite,
        "math::is_normal" => Unary::IsNormal,
        _ => return None,
    })
}

/// How a live node is emitted.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Step {
    /// As its operation.
    Node,
    /// A product used once, by a sum or difference: emitted with it ([`Step::Fused`]).
    Absorbed,
    /// A sum or difference with a product operand `a * b`, and its other operand `c`.
    Fused(Fusion, Id, Id, Id),
}

/// Which of the fused instructions.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Fusion {
    MulAdd,
    AddMul,
    MulSub,
    SubMul,
}

/// Assigns registers: constants and inputs keep theirs, every other value gets one that
/// is free again after its last use; a product used once by a sum or difference is fused
/// with it. `None` if more registers than a [`Reg`] can name.
fn emit(ops: &[Op], outputs: &[Id]) -> Option<Tape> {
    // What the outputs need, and how often each value is used.
    let mut live = vec![false; ops.len()];
    for &id in outputs {
        live[id] = true;
    }
    for id in (0..ops.len()).rev() {
        if live[id] {
            for a in operands(&ops[id]) {
                live[a] = true;
            }
        }
    }
    let mut uses = vec![0_usize; ops.len()];
    for (_, op) in ops.iter().enumerate().filter(|(id, _)| live[*id]) {
        for a in operands(op) {
            uses[a] += 1;
        }
    }
    for &id in outputs {
        uses[id] += 1;
    }
    // Products used once, by a sum or difference, go with it.
    let mut steps = vec![Step::Node; ops.len()];
    let product = |m: Id| match ops[m] {
        Op::Binary(Binary::Mul, a, b) if uses[m] == 1 => Some((a, b)),
        _ => None,
    };
    for (id, op) in ops.iter().enumerate().filter(|(id, _)| live[*id]) {
        let fused = match *op {
            Op::Binary(Binary::Add, x, y) => match (product(x), product(y)) {
                (_, Some((a, b))) => Some((Fusion::AddMul, y, a, b, x)),
                (Some((a, b)), None) => Some((Fusion::MulAdd, x, a, b, y)),
                (None, None) => None,
            },
            Op::Binary(Binary::Sub, x, y) => match (product(x), product(y)) {
                (_, Some((a, b))) => Some((Fusion::SubMul, y, a, b, x)),
                (Some((a, b)), None) => Some((Fusion::MulSub, x, a, b, y)),
                (None, None) => None,
            },
            _ => None,
        };
        if let Some((kind, m, a, b, c)) = fused {
            steps[m] = Step::Absorbed;
            steps[id] = Step::Fused(kind, a, b, c);
        }
    }
    let args = |id: Id| match steps[id] {
        Step::Node => operands(&ops[id]),
        Step::Absorbed => Vec::new(),
        Step::Fused(_, a, b, c) => vec![a, b, c],
    };
    let emitted = |id: &Id| live[*id] && steps[*id] != Step::Absorbed;
    // Where each value is last used.
    let mut last_use = vec![0_usize; ops.len()];
    for id in (0..ops.len()).filter(emitted) {
        for a in args(id) {
            last_use[a] = id;
        }
    }
    for &id in outputs {
        last_use[id] = usize::MAX;
    }
    let mut initial = Vec::new();
    let mut loads = Vec::new();
    let mut code = Vec::new();
    let mut reg: Vec<Reg> = vec![0; ops.len()];
    let mut free: Vec<Reg> = Vec::new();
    let next = |initial: &mut Vec<f64>, value: f64| -> Option<Reg> {
        let r = Reg::try_from(initial.len()).ok()?;
        initial.push(value);
        Some(r)
    };
    for id in (0..ops.len()).filter(emitted) {
        let args = args(id);
        // Operands used for the last time free their registers before the result takes
        // one: an instruction reads its operands before it writes.
        for (k, &a) in args.iter().enumerate() {
            let temporary = matches!(ops[a], Op::Unary(..) | Op::Binary(..) | Op::Select(..));
            if temporary && last_use[a] == id && !args[..k].contains(&a) {
                free.push(reg[a]);
            }
        }
        reg[id] = match ops[id] {
            Op::Const(bits) => next(&mut initial, f64::from_bits(bits))?,
            Op::Input(input) => {
                let r = next(&mut initial, 0.0)?;
                loads.push((r, input));
                r
            }
            _ => match free.pop() {
                Some(r) => r,
                None => next(&mut initial, 0.0)?,
            },
        };
        let dst = reg[id];
        let r = |x: Id| reg[x];
        match (steps[id], ops[id]) {
            (Step::Fused(kind, a, b, c), _) => {
                let (a, b, c) = (r(a), r(b), r(c));
                code.push(match kind {
                    Fusion::MulAdd => Instr::MulAdd { dst, a, b, c },
                    Fusion::AddMul => Instr::AddMul { dst, a, b, c },
                    Fusion::MulSub => Instr::MulSub { dst, a, b, c },
                    Fusion::SubMul => Instr::SubMul { dst, a, b, c },
                });
            }
            (_, Op::Unary(op, a)) => code.push(Instr::unary(op, dst, r(a))),
            (_, Op::Binary(op, a, b)) => code.push(Instr::binary(op, dst, r(a), r(b))),
            (_, Op::Select(c, a, b)) => code.push(Instr::Select {
                dst,
                cond: r(c),
                a: r(a),
                b: r(b),
            }),
            (_, Op::Const(_) | Op::Input(_)) => {}
        }
    }
    let outputs = outputs.iter().map(|&id| reg[id]).collect();
    Some(Tape::new(initial, loads, code, outputs))
}

fn operands(op: &Op) -> Vec<Id> {
    match *op {
        Op::Input(_) | Op::Const(_) => Vec::new(),
        Op::Unary(_, a) => vec![a],
        Op::Binary(_, a, b) => vec![a, b],
        Op::Select(c, a, b) => vec![c, a, b],
    }
}

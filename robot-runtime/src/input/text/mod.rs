//! Torque inputs from text expressions ([`ExprTorque`]): the only part of the inputs that
//! needs evalexpr.
//!
//! The texts are parsed with evalexpr 11 (MIT; later versions are AGPL, do not upgrade).
//! The user writes them as in the script:
//!
//! - variables `t`, `q1`..`qN`, `qd1`..`qdN` (joints numbered from 1), constants `pi`, `e`;
//! - the model's gravity torques `g1`..`gN` at the current `q` (so `--tau g1 --tau g2`
//!   holds an arm still): an expression using them needs the arm, bound with
//!   [`ExprTorque::with_arm`];
//! - functions `sin cos tan asin acos atan atan2(y, x) sinh cosh tanh exp ln log` (natural
//!   log, as MATLAB) `log2 log10 sqrt cbrt abs sign` (MATLAB's, `sign(0) = 0`)
//!   `floor ceil round min max pow(x, y) hypot(x, y)`, operators `+ - * / % ^`, and
//!   evalexpr's own builtins (`if(c, a, b)`, comparisons, `math::...`);
//! - every number is a float: integer literals are converted when parsing, so `1/2` is
//!   0.5, not evalexpr's integer division 0.
//!
//! Errors (syntax, unknown variable, wrong number of expressions, a non-numeric result) are
//! reported by [`ExprTorque::parse`], before a run starts, naming the joint and the text.
//!
//! # Evaluation
//!
//! evalexpr's tree evaluation allocates at every node, which made an RK4 step of the
//! lecture's arm with a text torque cost 16 times the step with the same torque as a
//! closure (2.0 us against 0.12 us). So the trees are compiled once, when parsing, into one
//! register program for all joints (`compile`, `tape`): equal subexpressions of the joints
//! computed once, constants folded, a product used once by a sum fused with it, no
//! allocation when evaluating; the step now costs about 1.45 times the closure's
//! (`cargo bench -p robot-runtime --bench torque`). It gives evalexpr's values bit for bit.
//! What the program cannot express exactly as evalexpr does (strings, tuples as values,
//! integer builtins, `;` chains, ...) stays with evalexpr's tree for that joint, with its
//! answers and errors.

mod compile;
mod tape;

use std::f64::consts::{E, PI};

use evalexpr::{
    Context, EvalexprError, EvalexprResult, Node, Operator, Value, build_operator_tree,
};
use nalgebra::SVector;

use super::{InputError, TorqueInput};
use crate::dynamics::{Dynamics, sign};
use tape::Tape;

/// One parsed expression.
#[derive(Clone, Debug)]
struct Compiled {
    source: String,
    tree: Node,
}

/// Joint torques from text expressions, one per joint, in `t`, `q1..qN`, `qd1..qdN`.
///
/// The texts are parsed once into evalexpr operator trees and compiled into one register
/// program for all joints (see the module docs), evaluated without allocation; a text the
/// program cannot express is evaluated by evalexpr, with a stack-allocated context filled
/// in place from `(t, q, qd)`.
#[derive(Clone, Debug)]
pub struct ExprTorque<const N: usize> {
    exprs: Vec<Compiled>,
    /// Whether some expression reads `g1..gN`.
    gravity: bool,
    /// The compiled joints.
    tape: Tape,
    /// The joints (0-based, in order) left to evalexpr's tree.
    by_tree: Vec<usize>,
}

/// Functions the user can call by their plain names.
const FUNCTIONS: &[&str] = &[
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "exp", "ln",
    "log", "log2", "log10", "sqrt", "cbrt", "abs", "sign", "floor", "ceil", "round", "min", "max",
    "pow", "hypot",
];

impl<const N: usize> ExprTorque<N> {
    /// Parses one expression per joint and validates each by evaluating it once at
    /// `t = 0, q = qd = 0`.
    pub fn parse<S: AsRef<str>>(expressions: &[S]) -> Result<Self, InputError> {
        if expressions.len() != N {
            return Err(InputError::WrongCount {
                expected: N,
                got: expressions.len(),
            });
        }
        let mut exprs = Vec::with_capacity(N);
        for (i, text) in expressions.iter().enumerate() {
            let source = text.as_ref().to_owned();
            let invalid = |message: String| InputError::Invalid {
                joint: i + 1,
                expression: source.clone(),
                message,
            };
            if source.trim().is_empty() {
                return Err(invalid("empty expression (write 0 for no torque)".into()));
            }
            check_size(&source).map_err(invalid)?;
            let mut tree = build_operator_tree(&source).map_err(|e| invalid(e.to_string()))?;
            floats_only(&mut tree);
            check_tree(&tree, N).map_err(invalid)?;
            exprs.push(Compiled { source, tree });
        }
        let gravity = exprs.iter().any(|c| {
            c.tree
                .iter_read_variable_identifiers()
                .any(|v| matches!(variable_slot(v, N), Some(Slot::G(_))))
        });
        let trees: Vec<&Node> = exprs.iter().map(|c| &c.tree).collect();
        let (tape, by_tree) = compile::compile(&trees, N);
        let input = ExprTorque {
            exprs,
            gravity,
            tape,
            by_tree,
        };
        let zero = SVector::zeros();
        input
            .eval(0.0, &zero, &zero, Some(&zero))
            .map_err(|e| match e {
                InputError::Evaluation {
                    joint,
                    expression,
                    message,
                    ..
                } => InputError::Invalid {
                    joint,
                    expression,
                    message,
                },
                other => other,
            })?;
        Ok(input)
    }

    /// The expressions as written.
    pub fn expressions(&self) -> Vec<&str> {
        self.exprs.iter().map(|c| c.source.as_str()).collect()
    }

    /// Whether an expression uses the model's gravity torques `g1..gN` (then it needs
    /// the arm: [`ExprTorque::with_arm`]).
    pub fn uses_gravity(&self) -> bool {
        self.gravity
    }

    /// The expressions evaluated with `arm`'s terms (`g1..gN` = `arm.gravity(q)`, computed
    /// only when used): the input to simulate `arm` with.
    pub fn with_arm<'a, D: Dynamics<N> + ?Sized>(&'a self, arm: &'a D) -> WithArm<'a, N, D> {
        WithArm { expr: self, arm }
    }

    /// Evaluates with the gravity torques `g` (`None`: not available, an error if used).
    #[inline]
    fn eval(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        g: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, InputError> {
        if self.gravity && g.is_none() {
            return Err(self.gravity_unavailable(t));
        }
        if self.tape.is_small() && self.by_tree.is_empty() {
            // The fast path, apart from the others so that the torques stay in registers.
            let zero = SVector::zeros();
            Ok(self.tape.eval_small(t, q, qd, g.unwrap_or(&zero)))
        } else {
            self.eval_any(t, q, qd, g)
        }
    }

    /// The error of an expression reading `g1..gN` without the arm.
    #[cold]
    #[inline(never)]
    fn gravity_unavailable(&self, t: f64) -> InputError {
        let (i, c) = self
            .exprs
            .iter()
            .enumerate()
            .find(|(_, c)| {
                c.tree
                    .iter_read_variable_identifiers()
                    .any(|v| matches!(variable_slot(v, N), Some(Slot::G(_))))
            })
            .unwrap_or((0, &self.exprs[0]));
        InputError::Evaluation {
            joint: i + 1,
            expression: c.source.clone(),
            t,
            message: "the gravity torques g1.. need the arm: use ExprTorque::with_arm".into(),
        }
    }

    /// The program's torques (of any size), and those of the joints left to evalexpr by
    /// their trees.
    #[inline(never)]
    fn eval_any(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        g: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, InputError> {
        let mut tau = self.tape.eval(t, q, qd, g.unwrap_or(&SVector::zeros()));
        if self.by_tree.is_empty() {
            return Ok(tau);
        }
        let ctx = VarContext::<N> {
            t: Value::Float(t),
            q: std::array::from_fn(|i| Value::Float(q[i])),
            qd: std::array::from_fn(|i| Value::Float(qd[i])),
            g: std::array::from_fn(|i| Value::Float(g.map_or(0.0, |g| g[i]))),
        };
        // The compiled joints cannot fail: the first failure is the first failing joint's.
        for &i in &self.by_tree {
            let c = &self.exprs[i];
            let fail = |message: String| InputError::Evaluation {
                joint: i + 1,
                expression: c.source.clone(),
                t,
                message,
            };
            let value = c
                .tree
                .eval_with_context(&ctx)
                .map_err(|e| fail(e.to_string()))?;
            tau[i] = match value {
                Value::Float(x) => x,
                Value::Int(k) => k as f64,
                other => return Err(fail(format!("the result {other} is not a number"))),
            };
        }
        Ok(tau)
    }
}

impl<const N: usize> TorqueInput<N> for ExprTorque<N> {
    /// Evaluates the expressions (an expression using `g1..gN` needs
    /// [`ExprTorque::with_arm`]: here it is an error).
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, InputError> {
        self.eval(t, q, qd, None)
    }
}

/// Text expressions bound to an arm, so that they can use its terms (`g1..gN`); made by
/// [`ExprTorque::with_arm`].
pub struct WithArm<'a, const N: usize, D: ?Sized> {
    expr: &'a ExprTorque<N>,
    arm: &'a D,
}

impl<const N: usize, D: Dynamics<N> + ?Sized> TorqueInput<N> for WithArm<'_, N, D> {
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, InputError> {
        if self.expr.gravity {
            let g = self.arm.gravity(q);
            self.expr.eval(t, q, qd, Some(&g))
        } else {
            self.expr.eval(t, q, qd, None)
        }
    }
}

/// Longest torque text accepted, in bytes.
pub const MAX_TEXT_LEN: usize = 10_000;
/// Most operators (and commas) in one torque text.
pub const MAX_OPERATORS: usize = 1_000;
/// Deepest nesting of parentheses in one torque text.
pub const MAX_NESTING: usize = 64;
/// Longest run of signs and `!` in a row (`- - x`).
const MAX_SIGN_RUN: usize = 8;

/// Bounds the size and depth of a text before evalexpr sees it: evalexpr parses and
/// evaluates by recursion (a deep text overflows the stack) and re-walks its tree for each
/// prefix operator (a long run of signs takes quadratic time).
fn check_size(text: &str) -> Result<(), String> {
    if text.len() > MAX_TEXT_LEN {
        return Err(format!(
            "the expression is {} bytes long; the limit is {MAX_TEXT_LEN}",
            text.len()
        ));
    }
    let (mut depth, mut operators, mut run) = (0_usize, 0_usize, 0_usize);
    for c in text.chars() {
        match c {
            '(' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Err(format!(
                        "parentheses nested more than {MAX_NESTING} levels deep"
                    ));
                }
            }
            ')' => depth = depth.saturating_sub(1),
            _ => {}
        }
        if "+-*/%^!&|<>=,".contains(c) {
            operators += 1;
            if operators > MAX_OPERATORS {
                return Err(format!(
                    "more than {MAX_OPERATORS} operators in one expression"
                ));
            }
        }
        if "+-!".contains(c) {
            run += 1;
            if run > MAX_SIGN_RUN {
                return Err(format!("more than {MAX_SIGN_RUN} signs in a row"));
            }
        } else if !c.is_whitespace() {
            run = 0;
        }
    }
    Ok(())
}

/// Rewrites every integer literal as a float, so that arithmetic is never integer arithmetic.
fn floats_only(node: &mut Node) {
    if let Operator::Const {
        value: Value::Int(k),
    } = node.operator()
    {
        *node.operator_mut() = Operator::Const {
            value: Value::Float(*k as f64),
        };
    }
    for child in node.children_mut() {
        floats_only(child);
    }
}

/// Rejects unknown variables and assignments before the run.
fn check_tree(node: &Node, n: usize) -> Result<(), String> {
    if let Some(name) = node.iter_write_variable_identifiers().next() {
        return Err(format!("assigning to `{name}` is not allowed"));
    }
    for name in node.iter_read_variable_identifiers() {
        if variable_slot(name, n).is_none() {
            let names = if n == 1 {
                "t, q1, qd1, g1, pi, e".to_owned()
            } else {
                format!("t, q1..q{n}, qd1..qd{n}, g1..g{n}, pi, e")
            };
            return Err(format!("unknown variable `{name}` (known: {names})"));
        }
    }
    Ok(())
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    T,
    Q(usize),
    Qd(usize),
    /// The model's gravity torque of a joint.
    G(usize),
    Pi,
    E,
}

/// Maps a variable name to its value slot; joints are numbered from 1 without leading zeros.
fn variable_slot(name: &str, n: usize) -> Option<Slot> {
    let joint = |digits: &str| -> Option<usize> {
        if digits.is_empty()
            || digits.starts_with('0')
            || !digits.bytes().all(|b| b.is_ascii_digit())
        {
            return None;
        }
        let k: usize = digits.parse().ok()?;
        (1..=n).contains(&k).then_some(k - 1)
    };
    match name {
        "t" => Some(Slot::T),
        "pi" => Some(Slot::Pi),
        "e" => Some(Slot::E),
        _ => {
            if let Some(rest) = name.strip_prefix("qd") {
                joint(rest).map(Slot::Qd)
            } else if let Some(rest) = name.strip_prefix('g') {
                joint(rest).map(Slot::G)
            } else {
                name.strip_prefix('q').and_then(joint).map(Slot::Q)
            }
        }
    }
}

static PI_VALUE: Value = Value::Float(PI);
static E_VALUE: Value = Value::Float(E);

/// The variables of one evaluation, on the stack.
struct VarContext<const N: usize> {
    t: Value,
    q: [Value; N],
    qd: [Value; N],
    g: [Value; N],
}

impl<const N: usize> Context for VarContext<N> {
    fn get_value(&self, identifier: &str) -> Option<&Value> {
        Some(match variable_slot(identifier, N)? {
            Slot::T => &self.t,
            Slot::Q(i) => &self.q[i],
            Slot::Qd(i) => &self.qd[i],
            Slot::G(i) => &self.g[i],
            Slot::Pi => &PI_VALUE,
            Slot::E => &E_VALUE,
        })
    }

    fn call_function(&self, identifier: &str, argument: &Value) -> EvalexprResult<Value> {
        call_math(identifier, argument)
    }

    fn are_builtin_functions_disabled(&self) -> bool {
        false
    }

    fn set_builtin_functions_disabled(&mut self, _disabled: bool) -> EvalexprResult<()> {
        Err(EvalexprError::CustomMessage(
            "builtin functions cannot be disabled here".into(),
        ))
    }
}

fn number(v: &Value) -> EvalexprResult<f64> {
    match v {
        Value::Float(x) => Ok(*x),
        Value::Int(k) => Ok(*k as f64),
        other => Err(EvalexprError::expected_number(other.clone())),
    }
}

/// Reads the arguments of an `arity`-argument function without cloning the tuple.
fn args<const A: usize>(v: &Value) -> EvalexprResult<[f64; A]> {
    match (A, v) {
        (1, _) => {
            let x = number(v)?;
            Ok([x; A])
        }
        (_, Value::Tuple(items)) if items.len() == A => {
            let mut out = [0.0; A];
            for (o, item) in out.iter_mut().zip(items) {
                *o = number(item)?;
            }
            Ok(out)
        }
        (_, Value::Tuple(items)) => Err(EvalexprError::wrong_function_argument_amount(
            items.len(),
            A,
        )),
        _ => Err(EvalexprError::wrong_function_argument_amount(1, A)),
    }
}

fn call_math(name: &str, arg: &Value) -> EvalexprResult<Value> {
    let unary = |f: fn(f64) -> f64| -> EvalexprResult<Value> {
        let [x] = args::<1>(arg)?;
        Ok(Value::Float(f(x)))
    };
    let binary = |f: fn(f64, f64) -> f64| -> EvalexprResult<Value> {
        let [x, y] = args::<2>(arg)?;
        Ok(Value::Float(f(x, y)))
    };
    match name {
        "sin" => unary(f64::sin),
        "cos" => unary(f64::cos),
        "tan" => unary(f64::tan),
        "asin" => unary(f64::asin),
        "acos" => unary(f64::acos),
        "atan" => unary(f64::atan),
        "atan2" => binary(f64::atan2),
        "sinh" => unary(f64::sinh),
        "cosh" => unary(f64::cosh),
        "tanh" => unary(f64::tanh),
        "exp" => unary(f64::exp),
        "ln" | "log" => unary(f64::ln),
        "log2" => unary(f64::log2),
        "log10" => unary(f64::log10),
        "sqrt" => unary(f64::sqrt),
        "cbrt" => unary(f64::cbrt),
        "abs" => unary(f64::abs),
        "sign" => unary(sign),
        "floor" => unary(f64::floor),
        "ceil" => unary(f64::ceil),
        "round" => unary(f64::round),
        "pow" => binary(f64::powf),
        "hypot" => binary(f64::hypot),
        "min" | "max" => {
            let pick = if name == "min" { f64::min } else { f64::max };
            match arg {
                Value::Tuple(items) if !items.is_empty() => {
                    let mut acc = number(&items[0])?;
                    for item in &items[1..] {
                        acc = pick(acc, number(item)?);
                    }
                    Ok(Value::Float(acc))
                }
                other => Ok(Value::Float(number(other)?)),
            }
        }
        _ => {
            debug_assert!(!FUNCTIONS.contains(&name));
            Err(EvalexprError::FunctionIdentifierNotFound(name.to_owned()))
        }
    }
}

#[cfg(test)]
mod tests;

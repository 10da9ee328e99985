//! Joint torque inputs tau(t, q, qd): closures, constants, zero, and text expressions.
//!
//! Text expressions ([`ExprTorque`]) are parsed with evalexpr 11 (MIT; later versions are
//! AGPL, do not upgrade). The user writes them as in the script:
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

use std::f64::consts::{E, PI};

use evalexpr::{
    Context, EvalexprError, EvalexprResult, Node, Operator, Value, build_operator_tree,
};
use nalgebra::SVector;
use thiserror::Error;

use crate::dynamics::{Dynamics, sign};

/// A torque law for an `N`-joint arm.
///
/// Implemented for closures `Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>`,
/// for a constant [`SVector`] (and [`ConstantTorque`]), for [`ZeroTorque`] and for
/// [`ExprTorque`].
pub trait TorqueInput<const N: usize> {
    /// Joint torques at time `t` and state `(q, qd)`.
    fn torque(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N>;

    /// Like [`torque`](Self::torque) but able to fail; the integrators call this one.
    ///
    /// The default never fails; inputs that can (text expressions) override it so that a
    /// failure mid-run is an error rather than a NaN.
    #[inline]
    fn try_torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, InputError> {
        Ok(self.torque(t, q, qd))
    }
}

impl<const N: usize, F> TorqueInput<N> for F
where
    F: Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
{
    #[inline]
    fn torque(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self(t, q, qd)
    }
}

impl<const N: usize> TorqueInput<N> for SVector<f64, N> {
    #[inline]
    fn torque(&self, _t: f64, _q: &SVector<f64, N>, _qd: &SVector<f64, N>) -> SVector<f64, N> {
        *self
    }
}

/// A torque that does not depend on time or state (the script's step input `tau1 = 0.1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantTorque<const N: usize>(pub SVector<f64, N>);

impl<const N: usize> TorqueInput<N> for ConstantTorque<N> {
    #[inline]
    fn torque(&self, _t: f64, _q: &SVector<f64, N>, _qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.0
    }
}

/// No torque on any joint.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ZeroTorque;

impl<const N: usize> TorqueInput<N> for ZeroTorque {
    #[inline]
    fn torque(&self, _t: f64, _q: &SVector<f64, N>, _qd: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::zeros()
    }
}

/// Why a torque input could not be built or evaluated.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum InputError {
    /// One expression per joint is needed.
    #[error("expected {expected} torque expressions (one per joint), got {got}")]
    WrongCount {
        /// Number of joints.
        expected: usize,
        /// Number of expressions given.
        got: usize,
    },
    /// The text does not parse, or uses something that is not allowed.
    #[error("torque expression for joint {joint} (`{}`): {message}", excerpt(.expression))]
    Invalid {
        /// Joint number, from 1.
        joint: usize,
        /// The expression as written.
        expression: String,
        /// What is wrong.
        message: String,
    },
    /// Evaluation failed during a run.
    #[error(
        "torque expression for joint {joint} (`{}`) failed at t = {t}: {message}",
        excerpt(.expression)
    )]
    Evaluation {
        /// Joint number, from 1.
        joint: usize,
        /// The expression as written.
        expression: String,
        /// Simulation time.
        t: f64,
        /// What went wrong.
        message: String,
    },
    /// A torque is NaN or infinite.
    #[error("non-finite torque on joint {joint} at t = {t}: {value}")]
    NonFinite {
        /// Joint number, from 1.
        joint: usize,
        /// Simulation time.
        t: f64,
        /// The value.
        value: f64,
    },
}

/// One compiled expression.
#[derive(Clone, Debug)]
struct Compiled {
    source: String,
    tree: Node,
}

/// Joint torques from text expressions, one per joint, in `t`, `q1..qN`, `qd1..qdN`.
///
/// The texts are parsed once into evalexpr operator trees; evaluating looks variables up in
/// a stack-allocated context filled in place from `(t, q, qd)` (no hash map, no strings).
/// evalexpr itself still allocates a small argument vector per tree node, so a text input
/// costs far more than a closure: use a closure where speed matters.
#[derive(Clone, Debug)]
pub struct ExprTorque<const N: usize> {
    exprs: Vec<Compiled>,
    /// Whether some expression reads `g1..gN`.
    gravity: bool,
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
        let input = ExprTorque { exprs, gravity };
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
    fn eval(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        g: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, InputError> {
        if self.gravity && g.is_none() {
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
            return Err(InputError::Evaluation {
                joint: i + 1,
                expression: c.source.clone(),
                t,
                message: "the gravity torques g1.. need the arm: use ExprTorque::with_arm".into(),
            });
        }
        let ctx = VarContext::<N> {
            t: Value::Float(t),
            q: std::array::from_fn(|i| Value::Float(q[i])),
            qd: std::array::from_fn(|i| Value::Float(qd[i])),
            g: std::array::from_fn(|i| Value::Float(g.map_or(0.0, |g| g[i]))),
        };
        let mut tau = SVector::zeros();
        for (i, c) in self.exprs.iter().enumerate() {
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
    /// Evaluates the expressions; a failure gives NaN torques (use
    /// [`try_torque`](TorqueInput::try_torque) to see the error; the integrators do).
    fn torque(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.eval(t, q, qd, None)
            .unwrap_or_else(|_| SVector::repeat(f64::NAN))
    }

    fn try_torque(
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
    fn torque(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.try_torque(t, q, qd)
            .unwrap_or_else(|_| SVector::repeat(f64::NAN))
    }

    fn try_torque(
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

/// The start of a long expression text, for messages.
fn excerpt(text: &str) -> String {
    const SHOWN: usize = 60;
    let count = text.chars().count();
    if count <= SHOWN + 20 {
        return text.to_owned();
    }
    let head: String = text.chars().take(SHOWN).collect();
    format!("{head}... ({count} characters)")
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
mod tests {
    use super::*;

    #[test]
    fn every_listed_function_is_handled() {
        for name in FUNCTIONS {
            let r = call_math(name, &Value::Float(0.5));
            assert!(
                !matches!(r, Err(EvalexprError::FunctionIdentifierNotFound(_))),
                "{name}"
            );
        }
    }
}

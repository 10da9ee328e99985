//! Parameter expressions: the small arithmetic language every number of a model file may be
//! written in (`"m1*l1^2/12"`, `"pi/2"`, `"-g"`).
//!
//! Grammar (whitespace between tokens is ignored):
//!
//! ```text
//! expr   := term (('+' | '-') term)*
//! term   := unary (('*' | '/') unary)*
//! unary  := ('-' | '+') unary | power
//! power  := atom ('^' unary)?                 right associative: a^b^c = a^(b^c)
//! atom   := number | 'pi' | name | func '(' expr ')' | '(' expr ')'
//! func   := 'sin' | 'cos' | 'tan' | 'sqrt'
//! number := digit+ ('.' digit+)? (('e' | 'E') ('+' | '-')? digit+)?
//! name   := [A-Za-z_][A-Za-z0-9_]*
//! ```
//!
//! `^` binds tighter than unary minus, as in mathematics: `-a^2` is `-(a^2)`.

mod eval;
mod lex;
mod parse;
#[cfg(test)]
mod tests;

pub use eval::EvalError;
pub(crate) use lex::name_offsets;
pub use parse::{MAX_TREE_DEPTH, PExprError, PExprErrorKind};

use std::fmt;

/// A parameter expression as written in a model file.
#[derive(Clone, Debug, PartialEq)]
pub enum PExpr {
    /// A decimal literal exactly as written (e.g. "0.4318", "2", "1e-3"); kept as text so that
    /// the symbolic core can turn it into an exact rational.
    ///
    /// The text is always unsigned and follows the `number` rule of the module grammar
    /// (`digit+ ('.' digit+)? ([eE] [+-]? digit+)?`); a negative literal is `Neg(Num(..))`.
    Num(String),
    /// The constant pi.
    Pi,
    /// A named model parameter.
    Param(String),
    /// Unary minus.
    Neg(Box<PExpr>),
    /// Sum.
    Add(Box<PExpr>, Box<PExpr>),
    /// Difference.
    Sub(Box<PExpr>, Box<PExpr>),
    /// Product.
    Mul(Box<PExpr>, Box<PExpr>),
    /// Quotient.
    Div(Box<PExpr>, Box<PExpr>),
    /// Power, base first.
    Pow(Box<PExpr>, Box<PExpr>),
    /// A call of a built-in function.
    Call(Func, Box<PExpr>),
}

/// The built-in functions of parameter expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    /// Sine (radians).
    Sin,
    /// Cosine (radians).
    Cos,
    /// Tangent (radians).
    Tan,
    /// Square root.
    Sqrt,
}

impl Func {
    /// The function's name as written in expressions.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Sqrt => "sqrt",
        }
    }

    /// The function of that name, if there is one.
    pub fn from_name(name: &str) -> Option<Func> {
        match name {
            "sin" => Some(Func::Sin),
            "cos" => Some(Func::Cos),
            "tan" => Some(Func::Tan),
            "sqrt" => Some(Func::Sqrt),
            _ => None,
        }
    }
}

impl PExpr {
    /// The literal `0`.
    pub fn zero() -> PExpr {
        PExpr::Num("0".to_owned())
    }

    /// Whether this is a literal zero (`0`, `0.0`, `0e5`, ... and their negations).
    pub fn is_zero_literal(&self) -> bool {
        match self {
            PExpr::Num(text) => mantissa_is_zero(text),
            PExpr::Neg(inner) => inner.is_zero_literal(),
            _ => false,
        }
    }

    /// The parameter names used, each once, in order of first appearance.
    pub fn params(&self) -> Vec<String> {
        let mut out = Vec::new();
        self.collect_params(&mut out);
        out
    }

    fn collect_params(&self, out: &mut Vec<String>) {
        match self {
            PExpr::Num(_) | PExpr::Pi => {}
            PExpr::Param(name) => {
                if !out.iter().any(|n| n == name) {
                    out.push(name.clone());
                }
            }
            PExpr::Neg(a) | PExpr::Call(_, a) => a.collect_params(out),
            PExpr::Add(a, b)
            | PExpr::Sub(a, b)
            | PExpr::Mul(a, b)
            | PExpr::Div(a, b)
            | PExpr::Pow(a, b) => {
                a.collect_params(out);
                b.collect_params(out);
            }
        }
    }

    /// Binding strength when printed; higher binds tighter.
    fn precedence(&self) -> u8 {
        match self {
            PExpr::Add(..) | PExpr::Sub(..) => 1,
            PExpr::Mul(..) | PExpr::Div(..) => 2,
            PExpr::Neg(..) => 3,
            PExpr::Pow(..) => 4,
            PExpr::Num(_) | PExpr::Pi | PExpr::Param(_) | PExpr::Call(..) => 5,
        }
    }
}

/// Whether the digits before any exponent are all zero.
fn mantissa_is_zero(text: &str) -> bool {
    let mantissa = text.split(['e', 'E']).next().unwrap_or(text);
    !mantissa.is_empty() && mantissa.chars().all(|c| c == '0' || c == '.')
}

/// Writes `e`, in parentheses when it binds looser than `min`.
fn write_operand(f: &mut fmt::Formatter<'_>, e: &PExpr, min: u8) -> fmt::Result {
    if e.precedence() < min {
        write!(f, "({e})")
    } else {
        write!(f, "{e}")
    }
}

impl fmt::Display for PExpr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PExpr::Num(text) => f.write_str(text),
            PExpr::Pi => f.write_str("pi"),
            PExpr::Param(name) => f.write_str(name),
            // `-(-a)` rather than `--a`, and `-(a*b)` since `-a*b` reads as `(-a)*b`.
            PExpr::Neg(a) => {
                f.write_str("-")?;
                write_operand(f, a, 4)
            }
            // Left operands may be as loose as the operator (left associativity); right ones
            // must bind strictly tighter, and a leading minus there gets parentheses too.
            PExpr::Add(a, b) | PExpr::Sub(a, b) => {
                write_operand(f, a, 1)?;
                f.write_str(if matches!(self, PExpr::Add(..)) {
                    " + "
                } else {
                    " - "
                })?;
                if matches!(**b, PExpr::Neg(_)) {
                    write!(f, "({b})")
                } else {
                    write_operand(f, b, 2)
                }
            }
            PExpr::Mul(a, b) => {
                write_operand(f, a, 2)?;
                f.write_str("*")?;
                write_operand(f, b, 4)
            }
            PExpr::Div(a, b) => {
                write_operand(f, a, 2)?;
                f.write_str("/")?;
                write_operand(f, b, 4)
            }
            PExpr::Pow(a, b) => {
                write_operand(f, a, 5)?;
                f.write_str("^")?;
                write_operand(f, b, 4)
            }
            PExpr::Call(func, a) => write!(f, "{}({a})", func.name()),
        }
    }
}

/// The start of an expression's text for a message: the whole text when short, else its
/// first characters and its length.
pub fn excerpt(text: &str) -> String {
    const SHOWN: usize = 60;
    if text.chars().count() <= SHOWN + 20 {
        return text.to_owned();
    }
    let head: String = text.chars().take(SHOWN).collect();
    format!("{head}... ({} characters)", text.chars().count())
}

//! Evaluating parameter expressions at parameter values.

use super::{Func, PExpr, excerpt};

/// Why a parameter expression has no finite value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// A literal that is not a number.
    #[error("`{0}` is not a number")]
    NotANumber(String),
    /// A name the lookup does not know.
    #[error("unknown parameter `{0}`")]
    UnknownParameter(String),
    /// A quotient whose divisor (this expression) is zero.
    #[error("division by zero (`{0}` is 0)")]
    DivisionByZero(Box<PExpr>),
    /// A negative power of a base (this expression) that is zero.
    #[error("division by zero (`{0}` is 0 in a negative power)")]
    ZeroToNegativePower(Box<PExpr>),
    /// A negative base raised to a non-integer power.
    #[error("negative base `{base}` raised to the non-integer power `{exponent}`")]
    NegativeBase {
        /// The base.
        base: Box<PExpr>,
        /// The exponent.
        exponent: Box<PExpr>,
    },
    /// The square root of a negative number.
    #[error("square root of a negative number (`{argument}` is {value})")]
    NegativeSquareRoot {
        /// The argument of `sqrt`.
        argument: Box<PExpr>,
        /// Its value.
        value: f64,
    },
    /// Any other non-finite result (an overflow, say): the start of the expression's text
    /// (see [`excerpt`]).
    #[error("`{0}` is not finite")]
    NotFinite(String),
}

impl PExpr {
    /// Evaluates the expression with `lookup` giving parameter values.
    ///
    /// Errors on an unknown parameter, a division by zero, the square root of a negative
    /// number, or any other non-finite intermediate result.
    pub fn eval(&self, lookup: &dyn Fn(&str) -> Option<f64>) -> Result<f64, EvalError> {
        let value = match self {
            PExpr::Num(text) => text
                .parse::<f64>()
                .map_err(|_| EvalError::NotANumber(text.clone()))?,
            PExpr::Pi => std::f64::consts::PI,
            PExpr::Param(name) => {
                lookup(name).ok_or_else(|| EvalError::UnknownParameter(name.clone()))?
            }
            PExpr::Neg(a) => -a.eval(lookup)?,
            PExpr::Add(a, b) => a.eval(lookup)? + b.eval(lookup)?,
            PExpr::Sub(a, b) => a.eval(lookup)? - b.eval(lookup)?,
            PExpr::Mul(a, b) => a.eval(lookup)? * b.eval(lookup)?,
            PExpr::Div(a, b) => {
                let num = a.eval(lookup)?;
                let den = b.eval(lookup)?;
                if den == 0.0 {
                    return Err(EvalError::DivisionByZero(b.clone()));
                }
                num / den
            }
            PExpr::Pow(a, b) => {
                let base = a.eval(lookup)?;
                let exp = b.eval(lookup)?;
                if base == 0.0 && exp < 0.0 {
                    return Err(EvalError::ZeroToNegativePower(a.clone()));
                }
                if base < 0.0 && exp.fract() != 0.0 {
                    return Err(EvalError::NegativeBase {
                        base: a.clone(),
                        exponent: b.clone(),
                    });
                }
                base.powf(exp)
            }
            PExpr::Call(func, a) => {
                let x = a.eval(lookup)?;
                match func {
                    Func::Sin => x.sin(),
                    Func::Cos => x.cos(),
                    Func::Tan => x.tan(),
                    Func::Sqrt => {
                        if x < 0.0 {
                            return Err(EvalError::NegativeSquareRoot {
                                argument: a.clone(),
                                value: x,
                            });
                        }
                        x.sqrt()
                    }
                }
            }
        };
        if value.is_finite() {
            Ok(value)
        } else {
            Err(EvalError::NotFinite(excerpt(&self.to_string())))
        }
    }
}

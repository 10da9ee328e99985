//! Evaluating parameter expressions at parameter values.

use super::{Func, PExpr, excerpt};

impl PExpr {
    /// Evaluates the expression with `lookup` giving parameter values.
    ///
    /// Errors (as a message naming the problem) on an unknown parameter, a division by zero,
    /// the square root of a negative number, or any other non-finite intermediate result.
    pub fn eval(&self, lookup: &dyn Fn(&str) -> Option<f64>) -> Result<f64, String> {
        let value = match self {
            PExpr::Num(text) => text
                .parse::<f64>()
                .map_err(|_| format!("`{text}` is not a number"))?,
            PExpr::Pi => std::f64::consts::PI,
            PExpr::Param(name) => {
                lookup(name).ok_or_else(|| format!("unknown parameter `{name}`"))?
            }
            PExpr::Neg(a) => -a.eval(lookup)?,
            PExpr::Add(a, b) => a.eval(lookup)? + b.eval(lookup)?,
            PExpr::Sub(a, b) => a.eval(lookup)? - b.eval(lookup)?,
            PExpr::Mul(a, b) => a.eval(lookup)? * b.eval(lookup)?,
            PExpr::Div(a, b) => {
                let num = a.eval(lookup)?;
                let den = b.eval(lookup)?;
                if den == 0.0 {
                    return Err(format!("division by zero (`{b}` is 0)"));
                }
                num / den
            }
            PExpr::Pow(a, b) => {
                let base = a.eval(lookup)?;
                let exp = b.eval(lookup)?;
                if base == 0.0 && exp < 0.0 {
                    return Err(format!("division by zero (`{a}` is 0 in a negative power)"));
                }
                if base < 0.0 && exp.fract() != 0.0 {
                    return Err(format!(
                        "negative base `{a}` raised to the non-integer power `{b}`"
                    ));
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
                            return Err(format!("square root of a negative number (`{a}` is {x})"));
                        }
                        x.sqrt()
                    }
                }
            }
        };
        if value.is_finite() {
            Ok(value)
        } else {
            Err(format!("`{}` is not finite", excerpt(&self.to_string())))
        }
    }
}

//! Lowering of model-file expressions into canonical [`Expr`]s, filling the symbol table.
//!
//! Parameters become polynomial variables (or exact rationals when their values are folded
//! in). What the canonical form cannot hold exactly as a polynomial (`1/m1`, `sqrt(2)`, a
//! `pi` outside an angle) becomes a *derived constant*: an opaque symbol with its defining
//! expression, computed from the parameters before use. A constant angle that is not a
//! multiple of pi/2 (a twist of 0.3 rad) joins the trigonometric basis as an angle of its
//! own, so that sin^2 + cos^2 = 1 still holds structurally.
//!
//! The `joint` submodule lowers whole joints (DH rows or general frames), the gravity vector
//! and the tool ([`lower_model`]).

mod error;
mod joint;

use crate::expr::{Angle, Expr, Freq, Var};
use crate::model::exact::{
    MAX_EXACT_BITS, MAX_EXACT_EXPONENT, MAX_EXPANDED_TERMS, TooLarge, power_terms,
};
use crate::model::{Func, Model, PExpr, excerpt};
use crate::rational::Rat;
use crate::symbols::{ConstAngle, JointSymbol, Symbol, SymbolKind, Symbols};
use std::collections::HashMap;

pub use error::LowerError;
pub use joint::{
    LoweredJoint, LoweredModel, LoweredPlacement, LoweredTool, Turn, lower_model, plane,
};

/// Whether parameters stay symbols or are folded into exact rationals.
#[derive(Clone, Debug, Default)]
pub enum ParamMode {
    /// Parameters stay symbols: equations for any parameter values.
    #[default]
    Symbolic,
    /// Parameters are replaced by these values (missing ones by their defaults).
    Folded(HashMap<String, f64>),
    /// Only these parameters are replaced by these values; the others stay symbols.
    Partial(HashMap<String, f64>),
}

/// Exact rational of an `f64` given by a user: its shortest round-trip decimal.
pub fn rat_of_f64(v: f64) -> Option<Rat> {
    if !v.is_finite() {
        return None;
    }
    Rat::parse_decimal(&format!("{v}"))
}

/// A number without parameters, exactly, if it is rational and within
/// [`MAX_EXACT_BITS`] (a larger one is left to [`CanonicalLowering::scalar`], which says so).
fn pure_number(e: &PExpr) -> Option<Rat> {
    let r = match e {
        PExpr::Num(s) => Rat::parse_decimal(s)?,
        PExpr::Neg(a) => -pure_number(a)?,
        PExpr::Add(a, b) => &pure_number(a)? + &pure_number(b)?,
        PExpr::Sub(a, b) => &pure_number(a)? - &pure_number(b)?,
        PExpr::Mul(a, b) => &pure_number(a)? * &pure_number(b)?,
        PExpr::Div(a, b) => &pure_number(a)? * &pure_number(b)?.recip()?,
        PExpr::Pow(a, b) => {
            let n = pure_number(b)?.to_i64()?;
            let n = i32::try_from(n)
                .ok()
                .filter(|n| i64::from(n.abs()) <= MAX_EXACT_EXPONENT)?;
            let base = pure_number(a)?;
            // Sized before it is computed.
            if base.bits() * u64::from(n.unsigned_abs()) > MAX_EXACT_BITS {
                return None;
            }
            base.pow(n)?
        }
        _ => return None,
    };
    (r.bits() <= MAX_EXACT_BITS).then_some(r)
}

/// `r` such that `e = r * pi`, for expressions built from pi and numbers only.
fn pi_multiple(e: &PExpr) -> Option<Rat> {
    match e {
        PExpr::Pi => Some(Rat::ONE),
        PExpr::Neg(a) => Some(-pi_multiple(a)?),
        PExpr::Add(a, b) => Some(&pi_multiple(a)? + &pi_multiple(b)?),
        PExpr::Sub(a, b) => Some(&pi_multiple(a)? - &pi_multiple(b)?),
        PExpr::Mul(a, b) => match (pi_multiple(a), pi_multiple(b)) {
            (Some(m), None) => Some(&m * &pure_number(b)?),
            (None, Some(m)) => Some(&m * &pure_number(a)?),
            _ => None,
        },
        PExpr::Div(a, b) => Some(&pi_multiple(a)? * &pure_number(b)?.recip()?),
        _ => match pure_number(e) {
            Some(z) if z.is_zero() => Some(Rat::ZERO),
            _ => None,
        },
    }
}

/// Splits a sum into signed terms.
fn flatten_sum<'a>(e: &'a PExpr, sign: i32, out: &mut Vec<(i32, &'a PExpr)>) {
    match e {
        PExpr::Add(a, b) => {
            flatten_sum(a, sign, out);
            flatten_sum(b, sign, out);
        }
        PExpr::Sub(a, b) => {
            flatten_sum(a, sign, out);
            flatten_sum(b, -sign, out);
        }
        PExpr::Neg(a) => flatten_sum(a, -sign, out),
        _ => out.push((sign, e)),
    }
}

/// Lowers model expressions into canonical ones, filling a symbol table: the stage before
/// [`crate::codegen::lower::ProgramLowering`], which lowers canonical expressions into
/// program nodes.
pub struct CanonicalLowering {
    /// The table being filled.
    pub symbols: Symbols,
    folded: Option<HashMap<String, Rat>>,
    by_text: HashMap<String, u16>,
    angle_by_text: HashMap<String, u16>,
}

impl CanonicalLowering {
    /// A lowering for `model` (its parameters become symbols 0.., in file order, unless
    /// folded).
    pub fn new(model: &Model, mode: &ParamMode) -> Result<CanonicalLowering, LowerError> {
        let mut symbols = Symbols::default();
        let mut by_text = HashMap::new();
        let folded = match mode {
            ParamMode::Symbolic => {
                for p in &model.parameters {
                    by_text.insert(p.name.clone(), symbols.symbols.len() as u16);
                    symbols.symbols.push(Symbol {
                        name: p.name.clone(),
                        kind: SymbolKind::Parameter {
                            default: p.value,
                            doc: p.doc.clone(),
                        },
                    });
                }
                None
            }
            ParamMode::Folded(values) | ParamMode::Partial(values) => {
                let partial = matches!(mode, ParamMode::Partial(_));
                let mut exact = HashMap::new();
                for p in &model.parameters {
                    if partial && !values.contains_key(&p.name) {
                        by_text.insert(p.name.clone(), symbols.symbols.len() as u16);
                        symbols.symbols.push(Symbol {
                            name: p.name.clone(),
                            kind: SymbolKind::Parameter {
                                default: p.value,
                                doc: p.doc.clone(),
                            },
                        });
                        continue;
                    }
                    let v = values.get(&p.name).copied().unwrap_or(p.value);
                    let r = match values.get(&p.name) {
                        Some(v) => rat_of_f64(*v),
                        None => Rat::parse_decimal(&p.value_text).or_else(|| rat_of_f64(p.value)),
                    }
                    .ok_or_else(|| LowerError::ParameterNotFinite {
                        name: p.name.clone(),
                        value: v,
                    })?;
                    exact.insert(p.name.clone(), r);
                    symbols.folded.push((p.name.clone(), v));
                }
                for name in values.keys() {
                    if model.parameter(name).is_none() {
                        return Err(LowerError::UnknownFoldedParameter {
                            name: name.clone(),
                            known: model.parameters.iter().map(|p| p.name.clone()).collect(),
                        });
                    }
                }
                Some(exact)
            }
        };
        symbols.joints = model
            .joints
            .iter()
            .map(|j| JointSymbol {
                name: j.name.clone(),
                kind: j.kind,
            })
            .collect();
        Ok(CanonicalLowering {
            symbols,
            folded,
            by_text,
            angle_by_text: HashMap::new(),
        })
    }

    fn atom(&mut self, e: &PExpr) -> Expr {
        let text = e.to_string();
        let id = match self.by_text.get(&text) {
            Some(&id) => id,
            None => {
                let id = self.symbols.symbols.len() as u16;
                self.symbols.symbols.push(Symbol {
                    name: format!("({text})"),
                    kind: SymbolKind::Derived(e.clone()),
                });
                self.by_text.insert(text, id);
                id
            }
        };
        Expr::var(Var::Param(id))
    }

    /// Lowers a scalar expression of the parameters; an exact constant over
    /// [`MAX_EXACT_BITS`] is an error ([`LowerError::TooLarge`]), found before a power
    /// computes it.
    pub fn scalar(&mut self, e: &PExpr) -> Result<Expr, LowerError> {
        let r = self.scalar_unbounded(e)?;
        if r.terms().any(|(_, c)| c.bits() > MAX_EXACT_BITS) {
            return Err(too_large(e));
        }
        Ok(r)
    }

    fn scalar_unbounded(&mut self, e: &PExpr) -> Result<Expr, LowerError> {
        Ok(match e {
            PExpr::Num(s) => Expr::constant(
                Rat::parse_decimal(s).ok_or_else(|| LowerError::NotDecimal(s.clone()))?,
            ),
            PExpr::Pi => self.atom(e),
            PExpr::Param(name) => match self.folded.as_ref().and_then(|f| f.get(name)) {
                Some(value) => Expr::constant(value.clone()),
                None => match self.by_text.get(name) {
                    Some(&id) => Expr::var(Var::Param(id)),
                    None => return Err(LowerError::UnknownParameter(name.clone())),
                },
            },
            PExpr::Neg(a) => -&self.scalar(a)?,
            PExpr::Add(a, b) => &self.scalar(a)? + &self.scalar(b)?,
            PExpr::Sub(a, b) => &self.scalar(a)? - &self.scalar(b)?,
            PExpr::Mul(a, b) => multiplied(e, &self.scalar(a)?, &self.scalar(b)?)?,
            PExpr::Div(a, b) => {
                let den = self.scalar(b)?;
                match den.as_constant() {
                    Some(c) if c.is_zero() => {
                        return Err(LowerError::DivisionByZero(Box::new(e.clone())));
                    }
                    Some(c) => self.scalar(a)?.scale(&c.recip().expect("nonzero")),
                    None => {
                        let num = self.scalar(a)?;
                        num.mul(
                            &self.atom(&PExpr::Div(Box::new(PExpr::Num("1".into())), b.clone())),
                        )
                    }
                }
            }
            PExpr::Pow(a, b) => {
                let exp = self.scalar(b)?.as_constant().and_then(|c| c.to_i64());
                let base = match exp {
                    Some(n) if (0..=MAX_EXACT_EXPONENT).contains(&n) => self.scalar(a)?,
                    Some(n) if (-MAX_EXACT_EXPONENT..0).contains(&n) => {
                        self.scalar(&PExpr::Div(Box::new(PExpr::Num("1".into())), a.clone()))?
                    }
                    _ => return Ok(self.atom(e)),
                };
                let n = exp.map_or(0, i64::unsigned_abs);
                let bits = base.terms().map(|(_, c)| c.bits()).max().unwrap_or(0);
                // Sized before it is computed: (bits * n) bound the power's coefficients'
                // size up to the sums of their products.
                if bits.saturating_mul(n) > MAX_EXACT_BITS {
                    return Err(too_large(e));
                }
                let t = base.term_count() as u64;
                let terms = power_terms(t, n);
                if terms > MAX_EXPANDED_TERMS && terms > t {
                    return Err(expands(e));
                }
                base.pow(n as u32)
            }
            PExpr::Call(f, x) => {
                let arg = self.scalar(x)?;
                match (f, arg.as_constant()) {
                    (Func::Sqrt, Some(c)) if c.is_negative() => {
                        return Err(LowerError::NegativeSquareRoot(Box::new(e.clone())));
                    }
                    (Func::Sqrt, Some(c)) if c.is_zero() || c.is_one() => Expr::constant(c),
                    (Func::Sin | Func::Cos | Func::Tan, _) => {
                        let (k, quarter) = self.angle(x, &e.to_string())?;
                        if k.is_empty() {
                            let (s, co) = (Expr::sin(vec![], quarter), Expr::cos(vec![], quarter));
                            match f {
                                Func::Sin => s,
                                Func::Cos => co,
                                _ => match co.as_constant() {
                                    Some(c) if c.is_zero() => {
                                        return Err(LowerError::TangentPole(Box::new(e.clone())));
                                    }
                                    _ => s,
                                },
                            }
                        } else {
                            match f {
                                Func::Sin => Expr::sin(k, quarter),
                                Func::Cos => Expr::cos(k, quarter),
                                _ => self.atom(e),
                            }
                        }
                    }
                    _ => self.atom(e),
                }
            }
        })
    }

    /// Lowers an angle: returns the angle combination (empty, or one constant angle) and
    /// the multiple of pi/2 that is folded exactly into the phase.
    pub fn angle(&mut self, e: &PExpr, name: &str) -> Result<(Freq, i32), LowerError> {
        let mut parts = Vec::new();
        flatten_sum(e, 1, &mut parts);
        let mut turns = Rat::ZERO;
        let mut rest: Vec<(i32, &PExpr)> = Vec::new();
        for (s, t) in parts {
            match pi_multiple(t) {
                Some(m) => turns = if s < 0 { &turns - &m } else { &turns + &m },
                None => rest.push((s, t)),
            }
        }
        // Multiples of pi/2 are exact; any other multiple of pi stays inside the atom.
        let quarters = &turns * &Rat::int(2);
        let (quarter, rest_expr) = match quarters.to_i64() {
            Some(n) => (n.rem_euclid(4) as i32, rebuild(&rest)),
            None => (0, Some(e.clone())),
        };
        let Some(rest_expr) = rest_expr else {
            return Ok((vec![], quarter));
        };
        if let Some(c) = self.scalar(&rest_expr)?.as_constant() {
            if c.is_zero() {
                return Ok((vec![], quarter));
            }
        }
        let text = rest_expr.to_string();
        let id = match self.angle_by_text.get(&text) {
            Some(&id) => id,
            None => {
                let id = self.symbols.angles.len() as u16;
                let display = match &rest_expr {
                    PExpr::Param(p) => p.clone(),
                    _ => name.to_string(),
                };
                self.symbols.angles.push(ConstAngle {
                    name: display,
                    def: rest_expr.clone(),
                });
                self.angle_by_text.insert(text, id);
                id
            }
        };
        Ok((vec![(Angle::Const(id), 1)], quarter))
    }
}

/// `x * y`, the lowering of `e`, unless it multiplies terms out beyond
/// [`MAX_EXPANDED_TERMS`] (refused before the product when it is sure to).
fn multiplied(e: &PExpr, x: &Expr, y: &Expr) -> Result<Expr, LowerError> {
    let (tx, ty) = (x.term_count() as u64, y.term_count() as u64);
    let most = MAX_EXPANDED_TERMS.max(tx).max(ty);
    // Distinct products merge into fewer terms only so far.
    if tx.min(ty) > 1 && tx.saturating_mul(ty) > 100 * most {
        return Err(expands(e));
    }
    let p = x.mul(y);
    if p.term_count() as u64 > most {
        return Err(expands(e));
    }
    Ok(p)
}

/// The error of a product or power in `e` expanding to too many terms.
fn expands(e: &PExpr) -> LowerError {
    LowerError::TooLarge(TooLarge::Terms(excerpt(&e.to_string())))
}

/// The error of an exact constant over the limit in `e`.
fn too_large(e: &PExpr) -> LowerError {
    LowerError::TooLarge(TooLarge::Computed(excerpt(&e.to_string())))
}

/// Rebuilds a sum from signed terms (`None` when empty).
fn rebuild(terms: &[(i32, &PExpr)]) -> Option<PExpr> {
    let mut acc: Option<PExpr> = None;
    for &(s, t) in terms {
        let t = t.clone();
        acc = Some(match (acc, s) {
            (None, 1) => t,
            (None, _) => PExpr::Neg(Box::new(t)),
            (Some(a), 1) => PExpr::Add(Box::new(a), Box::new(t)),
            (Some(a), _) => PExpr::Sub(Box::new(a), Box::new(t)),
        });
    }
    acc
}

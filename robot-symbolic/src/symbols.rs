//! The symbol table of one derivation: parameters and derived constants (polynomial
//! symbols), constant angles of the trigonometric basis, and the joints. It is filled by
//! [`crate::lowering`]; printing and parsing read its names through [`Names`].

pub use crate::expr::JointVar;
use crate::expr::{Angle, Expr, Names, Var};
use crate::model::{EvalError, JointKind, PExpr};
use std::collections::HashMap;

/// What a polynomial symbol stands for.
#[derive(Clone, Debug, PartialEq)]
pub enum SymbolKind {
    /// A parameter of the model file, with its default value and doc text.
    Parameter {
        /// Default value.
        default: f64,
        /// Doc text from the model file.
        doc: Option<String>,
    },
    /// A constant computed from the parameters by this expression.
    Derived(PExpr),
}

/// A polynomial symbol (`Var::Param`).
#[derive(Clone, Debug, PartialEq)]
pub struct Symbol {
    /// Name as printed.
    pub name: String,
    /// Parameter or derived constant.
    pub kind: SymbolKind,
}

/// A constant angle (`Angle::Const`).
#[derive(Clone, Debug, PartialEq)]
pub struct ConstAngle {
    /// Name as printed.
    pub name: String,
    /// Its value as an expression of the parameters.
    pub def: PExpr,
}

/// A joint as the equations see it.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSymbol {
    /// Name from the model file (`q1` by default).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
}

/// Why a symbol or a constant angle has no finite value at the given parameter values.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ValueError {
    /// Its defining expression does not evaluate.
    #[error("{name}: {source}")]
    Eval {
        /// The symbol's or angle's name.
        name: String,
        /// Why.
        source: EvalError,
    },
    /// Its value is infinite or NaN.
    #[error("{name} = {definition} is not a finite number ({value})")]
    NotFinite {
        /// The symbol's or angle's name.
        name: String,
        /// Its defining expression.
        definition: Box<PExpr>,
        /// Its value.
        value: f64,
    },
}

/// The symbol table of one derivation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Symbols {
    pub(crate) symbols: Vec<Symbol>,
    pub(crate) angles: Vec<ConstAngle>,
    /// The joints, base to tip.
    pub joints: Vec<JointSymbol>,
    /// Parameter values when folded (by name); empty when symbolic.
    pub folded: Vec<(String, f64)>,
}

impl Symbols {
    /// Symbol `id`.
    pub fn symbol(&self, id: u16) -> &Symbol {
        &self.symbols[id as usize]
    }

    /// All symbols, by id.
    pub fn symbols(&self) -> &[Symbol] {
        &self.symbols
    }

    /// Constant angle `id`.
    pub fn const_angle(&self, id: u16) -> &ConstAngle {
        &self.angles[id as usize]
    }

    /// All constant angles, by id.
    pub fn const_angles(&self) -> &[ConstAngle] {
        &self.angles
    }

    /// Id of a symbol by name.
    pub fn find(&self, name: &str) -> Option<u16> {
        self.symbols
            .iter()
            .position(|s| s.name == name)
            .map(|i| i as u16)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joint variable of joint `i` as an angle (revolute) or a polynomial variable.
    pub fn joint_var(&self, i: usize) -> JointVar {
        match self.joints[i].kind {
            JointKind::Revolute => JointVar::Angle(Angle::Joint(i as u16)),
            JointKind::Prismatic => JointVar::Var(Var::Q(i as u16)),
        }
    }

    /// Partial derivative with respect to joint position `i`.
    pub fn diff_q(&self, e: &Expr, i: usize) -> Expr {
        match self.joint_var(i) {
            JointVar::Angle(a) => e.diff_angle(a),
            JointVar::Var(v) => e.diff_var(v),
        }
    }

    /// Time derivative along the motion: sum_i (d e / d q_i) qd_i (no qd dependence).
    pub fn time_derivative(&self, e: &Expr) -> Expr {
        let mut out = Expr::zero();
        for i in 0..self.dof() {
            let d = self.diff_q(e, i);
            if !d.is_zero() {
                out += &d.mul(&Expr::var(Var::Qd(i as u16)));
            }
        }
        out
    }

    /// Values of every symbol and constant angle for evaluation, from parameter values
    /// (by name; missing ones take their defaults).
    pub fn values(
        &self,
        overrides: &HashMap<String, f64>,
    ) -> Result<(Vec<f64>, Vec<f64>), ValueError> {
        let mut params: HashMap<&str, f64> = HashMap::new();
        for (n, v) in &self.folded {
            params.insert(n, *v);
        }
        for s in &self.symbols {
            if let SymbolKind::Parameter { default, .. } = &s.kind {
                params.insert(&s.name, *default);
            }
        }
        for (n, v) in overrides {
            params.insert(n, *v);
        }
        let lookup = |n: &str| params.get(n).copied();
        let ev = |e: &PExpr, name: &str| {
            let v = e.eval(&lookup).map_err(|source| ValueError::Eval {
                name: name.to_owned(),
                source,
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(ValueError::NotFinite {
                    name: name.to_owned(),
                    definition: Box::new(e.clone()),
                    value: v,
                })
            }
        };
        let mut syms = Vec::with_capacity(self.symbols.len());
        for s in &self.symbols {
            syms.push(match &s.kind {
                SymbolKind::Parameter { .. } => params[s.name.as_str()],
                SymbolKind::Derived(e) => ev(e, &s.name)?,
            });
        }
        let mut angles = Vec::with_capacity(self.angles.len());
        for a in &self.angles {
            angles.push(ev(&a.def, &a.name)?);
        }
        Ok((syms, angles))
    }
}

impl Names for Symbols {
    fn dof(&self) -> usize {
        Symbols::dof(self)
    }

    fn joint_var(&self, i: usize) -> JointVar {
        Symbols::joint_var(self, i)
    }

    fn symbol_name(&self, id: u16) -> &str {
        &self.symbol(id).name
    }

    fn const_angle_name(&self, id: u16) -> &str {
        &self.const_angle(id).name
    }

    fn find_symbol(&self, name: &str) -> Option<u16> {
        self.find(name)
    }

    fn find_const_angle(&self, name: &str) -> Option<u16> {
        self.angles
            .iter()
            .position(|a| a.name == name)
            .map(|i| i as u16)
    }
}

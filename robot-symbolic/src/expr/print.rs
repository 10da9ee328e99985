//! Printing canonical expressions: the lecture's notation, LaTeX, and a code syntax that
//! parses back.

use super::{Angle, Expr, Names, TermKey, Var};
use crate::rational::Rat;
use std::fmt::Write;

/// How to print.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Notation {
    /// The lecture's notation: `2 m2 a1 a2 C2`, `S12`, `qd1`.
    Text,
    /// LaTeX: `2 m_{2} a_{1} a_{2} C_{2}`, `\dot{q}_{1}`.
    Latex,
    /// A plain formula that the expression parser reads back: `2*m2*a1*a2*cos(q2)`.
    Code,
}

/// Prints expressions with the names of a model's symbols.
pub struct Printer<'a> {
    names: Option<&'a dyn Names>,
    notation: Notation,
}

/// Splits `m12` into (`m`, `12`) for subscripts.
fn split_index(name: &str) -> (&str, &str) {
    let cut = name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    let cut = if cut == 0 { name.len() } else { cut };
    name.split_at(cut)
}

const GREEK: &[&str] = &[
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega",
];

fn latex_name(name: &str) -> String {
    let (base, idx) = split_index(name);
    let (base, under) = match base.split_once('_') {
        Some((b, u)) => (b, u),
        None => (base, ""),
    };
    let base = if GREEK.contains(&base) {
        format!("\\{base}")
    } else if base.chars().count() > 1 {
        format!("\\mathrm{{{base}}}")
    } else {
        base.to_string()
    };
    let sub = [under, idx]
        .iter()
        .filter(|s| !s.is_empty())
        .cloned()
        .collect::<Vec<_>>()
        .join(",");
    if sub.is_empty() {
        base
    } else {
        format!("{base}_{{{sub}}}")
    }
}

impl<'a> Printer<'a> {
    /// A printer using the model's names (a [`crate::Symbols`], say).
    pub fn new(names: &'a dyn Names, notation: Notation) -> Printer<'a> {
        Printer {
            names: Some(names),
            notation,
        }
    }

    /// A printer without names (symbols print as `p0`, `p1`, ...).
    pub fn anonymous(notation: Notation) -> Printer<'static> {
        Printer {
            names: None,
            notation,
        }
    }

    fn param_name(&self, id: u16) -> String {
        match self.names {
            Some(n) => n.symbol_name(id).to_owned(),
            None => format!("p{id}"),
        }
    }

    fn angle_name(&self, a: Angle) -> String {
        match a {
            Angle::Joint(i) => match self.notation {
                Notation::Latex => format!("q_{{{}}}", i + 1),
                _ => format!("q{}", i + 1),
            },
            Angle::Const(i) => {
                let name = match self.names {
                    Some(n) => n.const_angle_name(i).to_owned(),
                    None => format!("phi{i}"),
                };
                match self.notation {
                    Notation::Latex => latex_name(&name),
                    _ => name,
                }
            }
        }
    }

    fn var(&self, v: Var) -> String {
        let l = self.notation == Notation::Latex;
        match v {
            Var::Param(i) => {
                let n = self.param_name(i);
                if l { latex_name(&n) } else { n }
            }
            Var::Q(i) if l => format!("q_{{{}}}", i + 1),
            Var::Q(i) => format!("q{}", i + 1),
            Var::Qd(i) if l => format!("\\dot{{q}}_{{{}}}", i + 1),
            Var::Qd(i) => format!("qd{}", i + 1),
            Var::Sgn(i) if l => format!("\\operatorname{{sign}}(\\dot{{q}}_{{{}}})", i + 1),
            Var::Sgn(i) => format!("sign(qd{})", i + 1),
        }
    }

    /// The trigonometric factor of a term.
    fn trig(&self, key: &TermKey) -> String {
        // The lecture's shorthand C12 = cos(q1 + q2) where it applies: a sum of distinct
        // joint angles with unit coefficients, joints 1 to 9.
        let short = key
            .angles
            .iter()
            .all(|&(a, c)| c == 1 && matches!(a, Angle::Joint(i) if i < 9));
        if short && self.notation != Notation::Code {
            let digits: String = key
                .angles
                .iter()
                .map(|&(a, _)| match a {
                    Angle::Joint(i) => char::from(b'1' + i as u8),
                    Angle::Const(_) => '?',
                })
                .collect();
            let f = if key.is_sine { "S" } else { "C" };
            return match self.notation {
                Notation::Latex => format!("{f}_{{{digits}}}"),
                _ => format!("{f}{digits}"),
            };
        }
        let mut arg = String::new();
        for (n, &(a, c)) in key.angles.iter().enumerate() {
            let name = self.angle_name(a);
            let mag = c.unsigned_abs();
            if n == 0 {
                if c < 0 {
                    arg.push('-');
                }
            } else {
                arg.push_str(if c < 0 { " - " } else { " + " });
            }
            if mag != 1 {
                match self.notation {
                    Notation::Code => write!(arg, "{mag}*").ok(),
                    _ => write!(arg, "{mag} ").ok(),
                };
            }
            arg.push_str(&name);
        }
        match (self.notation, key.is_sine) {
            (Notation::Latex, true) => format!("\\sin({arg})"),
            (Notation::Latex, false) => format!("\\cos({arg})"),
            (_, true) => format!("sin({arg})"),
            (_, false) => format!("cos({arg})"),
        }
    }

    fn coefficient(&self, c: &Rat) -> String {
        let (n, d) = c.abs().parts_string();
        match self.notation {
            Notation::Latex if d != "1" => format!("\\frac{{{n}}}{{{d}}}"),
            _ if d != "1" => format!("{n}/{d}"),
            _ => n,
        }
    }

    /// One term without its sign.
    fn term(&self, key: &TermKey, c: &Rat) -> String {
        let mut factors: Vec<String> = Vec::new();
        let params = key.monomial.iter().filter(|e| matches!(e.0, Var::Param(_)));
        let state = key
            .monomial
            .iter()
            .filter(|e| !matches!(e.0, Var::Param(_)));
        let pow = |v: Var, e: u32| -> String {
            let s = self.var(v);
            match (e, self.notation) {
                (1, _) => s,
                (_, Notation::Latex) => format!("{s}^{{{e}}}"),
                _ => format!("{s}^{e}"),
            }
        };
        for &(v, e) in params {
            factors.push(pow(v, e));
        }
        if !key.angles.is_empty() {
            factors.push(self.trig(key));
        }
        for &(v, e) in state {
            factors.push(pow(v, e));
        }
        let coef = c.abs();
        if factors.is_empty() || !coef.is_one() {
            factors.insert(0, self.coefficient(&coef));
        }
        let sep = match self.notation {
            Notation::Code => "*",
            _ => " ",
        };
        factors.join(sep)
    }

    /// Prints an expression.
    pub fn expr(&self, e: &Expr) -> String {
        if e.is_zero() {
            return "0".into();
        }
        let mut out = String::new();
        for (i, (k, c)) in e.terms().enumerate() {
            let neg = c.is_negative();
            match (i, neg) {
                (0, true) => out.push('-'),
                (0, false) => {}
                (_, true) => out.push_str(" - "),
                (_, false) => out.push_str(" + "),
            }
            out.push_str(&self.term(k, c));
        }
        out
    }
}

//! Lowering canonical expressions into the shared [`Builder`]: terms grouped by their
//! trigonometric factor, common rational, parameter and state factors pulled out, and every
//! sine and cosine built over its angle combination once.

use super::ir::{Builder, Id, Op};
use crate::expr::{Angle, Expr, Freq, Mono, Var};
use crate::model::{Func, PExpr};
use crate::rational::Rat;
use crate::symbols::{SymbolKind, Symbols};
use std::collections::{BTreeMap, HashMap};

/// A polynomial in the parameters: (coefficient, parameter monomial) pairs.
type ParamPoly = Vec<(Rat, Mono)>;

/// Lowers canonical expressions (those of one derivation) into program nodes: the stage
/// after [`crate::lowering::CanonicalLowering`], which lowers model expressions into them.
pub struct ProgramLowering<'a> {
    /// The program under construction.
    pub builder: Builder,
    syms: &'a Symbols,
    /// Node of each symbol (parameter, derived constant), built on first use.
    sym_nodes: HashMap<u16, Id>,
    /// Node of each constant angle, built on first use.
    angle_nodes: HashMap<u16, Id>,
    /// Parameter input index by name (symbolic mode).
    param_index: HashMap<String, u16>,
    /// Folded parameter values by name (folded mode).
    folded: HashMap<String, f64>,
    /// Build angle combinations by angle addition from single-angle sin_cos (see
    /// [`ProgramLowering::choose_trig`]) rather than one call per combination.
    angle_addition: bool,
    /// The node of each trigonometric factor built so far (angle addition recurses on the
    /// shorter combinations: without this, a combination whose coefficients sum to `L`
    /// would be rebuilt `2^L` times).
    trig_nodes: HashMap<(Freq, bool), Id>,
}

/// A readable identifier fragment for a name from the model file.
pub fn sanitize(name: &str) -> String {
    let mut out = String::new();
    for ch in name.chars() {
        if ch.is_ascii_alphanumeric() {
            out.push(ch.to_ascii_lowercase());
        } else if !out.ends_with('_') && !out.is_empty() {
            out.push('_');
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    out
}

fn split_mono(mono: &Mono) -> (Mono, Mono) {
    mono.iter().partition(|(v, _)| matches!(v, Var::Param(_)))
}

/// Exponent-wise minimum of monomials (the common factor).
fn mono_gcd<'m>(monos: impl IntoIterator<Item = &'m Mono>) -> Mono {
    let mut it = monos.into_iter();
    let Some(first) = it.next() else {
        return Mono::new();
    };
    let mut g = first.clone();
    for m in it {
        g = g
            .iter()
            .filter_map(|&(v, e)| m.iter().find(|x| x.0 == v).map(|&(_, f)| (v, e.min(f))))
            .collect();
    }
    g
}

/// `m / d` for a monomial `d` dividing `m`.
fn mono_div(m: &Mono, d: &Mono) -> Mono {
    m.iter()
        .filter_map(|&(v, e)| {
            let f = d.iter().find(|x| x.0 == v).map_or(0, |x| x.1);
            (e > f).then_some((v, e - f))
        })
        .collect()
}

/// A common rational factor of `coefs` (positive): the smallest magnitude when every
/// coefficient is an integer multiple of it, else 1. The sign is handled separately.
fn rat_content(coefs: &[Rat]) -> Rat {
    let Some(min) = coefs.iter().map(|c| c.abs()).min() else {
        return Rat::ONE;
    };
    let inv = min.recip().expect("coefficients are nonzero");
    if coefs.iter().all(|c| (c * &inv).is_integer()) {
        min
    } else {
        Rat::ONE
    }
}

impl<'a> ProgramLowering<'a> {
    /// A lowerer for expressions over `syms`, with a fresh builder.
    pub fn new(syms: &'a Symbols) -> ProgramLowering<'a> {
        let params: Vec<String> = syms
            .symbols()
            .iter()
            .filter(|s| matches!(s.kind, SymbolKind::Parameter { .. }))
            .map(|s| s.name.clone())
            .collect();
        let param_index = params
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i as u16))
            .collect();
        ProgramLowering {
            builder: Builder::new(params, syms.dof()),
            syms,
            sym_nodes: HashMap::new(),
            angle_nodes: HashMap::new(),
            param_index,
            folded: syms.folded.iter().cloned().collect(),
            angle_addition: false,
            trig_nodes: HashMap::new(),
        }
    }

    /// Picks how the trigonometry of these expressions is computed: one sin/cos call per
    /// distinct angle combination (a sin and cos of the same one fuse into one `sin_cos`),
    /// or one `sin_cos` per angle involved plus angle-addition products, whichever makes
    /// fewer calls. The 2R arm's gravity alone needs cos q1 and cos(q1 + q2): two calls
    /// either way, so direct; all its terms need three combinations of two angles.
    pub fn choose_trig<'e>(&mut self, exprs: impl IntoIterator<Item = &'e Expr>) {
        let mut combos = std::collections::BTreeSet::new();
        let mut angles = std::collections::BTreeSet::new();
        for e in exprs {
            for k in e.freqs() {
                combos.insert(k.clone());
                angles.extend(k.iter().map(|&(a, _)| a));
            }
        }
        let angle_addition = angles.len() < combos.len();
        if angle_addition != self.angle_addition {
            self.trig_nodes.clear();
        }
        self.angle_addition = angle_addition;
    }

    /// Lowers a model-file expression of the parameters (derived constants, constant angles).
    pub fn pexpr(&mut self, e: &PExpr) -> Id {
        match e {
            PExpr::Num(s) => {
                let v = Rat::parse_decimal(s)
                    .map_or_else(|| s.parse().unwrap_or(f64::NAN), |r| r.to_f64());
                self.builder.lit(v)
            }
            PExpr::Pi => self.builder.lit(std::f64::consts::PI),
            PExpr::Param(name) => match self.param_index.get(name) {
                Some(&i) => self.builder.push(Op::Param(i)),
                // Validation guarantees every name is a parameter; folded ones are values.
                None => self
                    .builder
                    .lit(self.folded.get(name).copied().unwrap_or(f64::NAN)),
            },
            PExpr::Neg(a) => {
                let a = self.pexpr(a);
                self.builder.neg(a)
            }
            PExpr::Add(a, c)
            | PExpr::Sub(a, c)
            | PExpr::Mul(a, c)
            | PExpr::Div(a, c)
            | PExpr::Pow(a, c) => {
                let (x, y) = (self.pexpr(a), self.pexpr(c));
                self.builder.push(match e {
                    PExpr::Add(..) => Op::Add(x, y),
                    PExpr::Sub(..) => Op::Sub(x, y),
                    PExpr::Mul(..) => Op::Mul(x, y),
                    PExpr::Div(..) => Op::Div(x, y),
                    _ => Op::Powf(x, y),
                })
            }
            PExpr::Call(f, a) => {
                let x = self.pexpr(a);
                self.builder.push(match f {
                    Func::Sin => Op::Sin(x),
                    Func::Cos => Op::Cos(x),
                    Func::Tan => Op::Tan(x),
                    Func::Sqrt => Op::Sqrt(x),
                })
            }
        }
    }

    /// The node of a polynomial symbol.
    fn symbol(&mut self, id: u16) -> Id {
        if let Some(&n) = self.sym_nodes.get(&id) {
            return n;
        }
        let sym = self.syms.symbol(id);
        let n = match &sym.kind {
            SymbolKind::Parameter { .. } => {
                self.builder.push(Op::Param(self.param_index[&sym.name]))
            }
            SymbolKind::Derived(def) => {
                let def = def.clone();
                let n = self.pexpr(&def);
                self.builder.name(n, derived_name(&def));
                n
            }
        };
        self.sym_nodes.insert(id, n);
        n
    }

    fn var_name(&self, v: Var) -> String {
        match v {
            Var::Param(id) => match &self.syms.symbol(id).kind {
                SymbolKind::Parameter { .. } => sanitize(&self.syms.symbol(id).name),
                SymbolKind::Derived(def) => derived_name(def),
            },
            Var::Q(i) => format!("q{}", i + 1),
            Var::Qd(i) => format!("qd{}", i + 1),
            Var::Sgn(i) => format!("sgn{}", i + 1),
        }
    }

    fn var(&mut self, v: Var) -> Id {
        match v {
            Var::Param(id) => self.symbol(id),
            Var::Q(i) => self.builder.push(Op::Q(i)),
            Var::Qd(i) => self.builder.push(Op::Qd(i)),
            Var::Sgn(i) => {
                let qd = self.builder.push(Op::Qd(i));
                let s = self.builder.push(Op::Sign(qd));
                self.builder.name(s, format!("sgn{}", i + 1));
                s
            }
        }
    }

    /// Name of a monomial: `m2_a1_a2`, `a1sq`.
    fn mono_name(&self, m: &Mono) -> String {
        let parts: Vec<String> = m
            .iter()
            .map(|&(v, e)| {
                let n = self.var_name(v);
                match e {
                    1 => n,
                    2 => format!("{n}sq"),
                    3 => format!("{n}cu"),
                    _ => format!("{n}p{e}"),
                }
            })
            .collect();
        parts.join("_")
    }

    /// The product of a monomial, left to right; powers are nodes of their own so that
    /// `a1^2` is shared by `m1 a1^2` and `m2 a1^2`.
    fn mono(&mut self, m: &Mono) -> Id {
        let mut acc: Option<Id> = None;
        for (i, &(v, e)) in m.iter().enumerate() {
            let x = self.var(v);
            let mut pw = x;
            for _ in 1..e {
                pw = self.builder.mul(pw, x);
            }
            if e > 1 {
                let name = self.mono_name(&m[i..=i].to_vec());
                self.builder.name(pw, name);
            }
            acc = Some(match acc {
                None => pw,
                Some(a) => {
                    let n = self.builder.mul(a, pw);
                    let name = self.mono_name(&m[..=i].to_vec());
                    self.builder.name(n, name);
                    n
                }
            });
        }
        acc.unwrap_or_else(|| self.builder.lit(1.0))
    }

    /// `|c| * x`, with the sign returned: (negative, node).
    fn scaled(&mut self, c: &Rat, x: Id) -> (bool, Id) {
        let abs = c.abs();
        let n = if abs.is_one() {
            x
        } else {
            let l = self.builder.lit(abs.to_f64());
            self.builder.mul(l, x)
        };
        (c.is_negative(), n)
    }

    /// A signed sum, subtracting the negative summands (all negative: negated sum).
    pub fn signed_sum(&mut self, terms: &[(bool, Id)]) -> Id {
        let Some(first) = terms.iter().position(|t| !t.0) else {
            let pos: Vec<_> = terms.iter().map(|&(_, x)| (false, x)).collect();
            if pos.is_empty() {
                return self.builder.lit(0.0);
            }
            let s = self.signed_sum(&pos);
            return self.builder.neg(s);
        };
        let mut acc = terms[first].1;
        for (i, &(neg, x)) in terms.iter().enumerate() {
            if i != first {
                acc = if neg {
                    self.builder.sub(acc, x)
                } else {
                    self.builder.add(acc, x)
                };
            }
        }
        acc
    }

    /// A polynomial in the parameters as (sign, node), its rational content pulled out.
    fn param_poly(&mut self, poly: &ParamPoly) -> (bool, Id) {
        let coefs: Vec<Rat> = poly.iter().map(|t| t.0.clone()).collect();
        let r = rat_content(&coefs);
        let neg_all = coefs.iter().all(|c| c.is_negative());
        let r = if neg_all { -r } else { r };
        let inv = r.recip().expect("nonzero");
        let common = mono_gcd(poly.iter().map(|t| &t.1));
        let mut terms = Vec::new();
        for (c, m) in poly {
            let node = self.mono(&mono_div(m, &common));
            terms.push(self.scaled(&(c * &inv), node));
        }
        let sum = self.signed_sum(&terms);
        let f = self.mono(&common);
        let prod = self.builder.mul(f, sum);
        if !common.is_empty() && poly.len() > 1 {
            self.builder
                .name(prod, format!("k_{}", self.mono_name(&common)));
        }
        self.scaled(&r, prod)
    }

    /// The node of `cos(k . phi)` or `sin(k . phi)`.
    ///
    /// With angle addition (see [`ProgramLowering::choose_trig`]) only single angles call sin/cos
    /// (one fused `sin_cos` each) and every combination is built from them by the formulas, peeling one unit of the last angle
    /// at a time: `cos(r + a) = cos r cos a - sin r sin a`, `sin(r + a) = sin r cos a +
    /// cos r sin a`. Shared prefixes are shared (the builder hash-conses), so an arm with
    /// N joints makes at most N sin_cos calls whatever combinations its equations hold.
    fn trig(&mut self, k: &Freq, sin: bool) -> Id {
        if let Some(&n) = self.trig_nodes.get(&(k.clone(), sin)) {
            return n;
        }
        let node = self.trig_uncached(k, sin);
        self.trig_nodes.insert((k.clone(), sin), node);
        node
    }

    /// [`ProgramLowering::trig`] without the cache.
    fn trig_uncached(&mut self, k: &Freq, sin: bool) -> Id {
        let single = matches!(k.as_slice(), [(_, 1)]);
        if single || !self.angle_addition {
            return self.trig_call(k, sin);
        }
        let &(a, c) = k.last().expect("a trigonometric factor has an angle");
        let step = c.signum();
        let mut rest = k.clone();
        let last = rest.len() - 1;
        rest[last].1 -= step;
        if rest[last].1 == 0 {
            rest.pop();
        }
        let (ca, sa) = (
            self.trig_call(&vec![(a, 1)], false),
            self.trig_call(&vec![(a, 1)], true),
        );
        let (cr, sr) = (self.trig(&rest, false), self.trig(&rest, true));
        let node = match (sin, step > 0) {
            (false, true) => {
                let (x, y) = (self.builder.mul(cr, ca), self.builder.mul(sr, sa));
                self.builder.sub(x, y)
            }
            (false, false) => {
                let (x, y) = (self.builder.mul(cr, ca), self.builder.mul(sr, sa));
                self.builder.add(x, y)
            }
            (true, true) => {
                let (x, y) = (self.builder.mul(sr, ca), self.builder.mul(cr, sa));
                self.builder.add(x, y)
            }
            (true, false) => {
                let (x, y) = (self.builder.mul(sr, ca), self.builder.mul(cr, sa));
                self.builder.sub(x, y)
            }
        };
        let name = self.trig_name(k, sin);
        self.builder.name(node, name);
        node
    }

    /// `c12`, `s2`, `cm1_3`: the name of a trigonometric node.
    fn trig_name(&self, k: &Freq, sin: bool) -> String {
        let mut suffix = String::new();
        let sep = if self.syms.dof() > 9 { "_" } else { "" };
        for (i, &(a, c)) in k.iter().enumerate() {
            let name = match a {
                Angle::Joint(j) => format!("{}", j + 1),
                Angle::Const(id) => format!("_{}", sanitize(&self.syms.const_angle(id).name)),
            };
            if i > 0 && !name.starts_with('_') {
                suffix.push_str(sep);
            }
            match c {
                1 => {}
                -1 => suffix.push('m'),
                c if c < 0 => suffix.push_str(&format!("m{}x", -c)),
                c => suffix.push_str(&format!("{c}x")),
            }
            suffix.push_str(&name);
        }
        format!("{}{suffix}", if sin { 's' } else { 'c' })
    }

    /// A direct sin/cos of the angle `k . phi`.
    fn trig_call(&mut self, k: &Freq, sin: bool) -> Id {
        let mut terms = Vec::new();
        for &(a, c) in k {
            let node = match a {
                Angle::Joint(j) => self.builder.push(Op::Q(j)),
                Angle::Const(id) => self.const_angle(id),
            };
            terms.push(self.scaled(&Rat::int(c as i64), node));
        }
        let angle = self.signed_sum(&terms);
        let node = self
            .builder
            .push(if sin { Op::Sin(angle) } else { Op::Cos(angle) });
        let name = self.trig_name(k, sin);
        self.builder.name(node, name);
        node
    }

    fn const_angle(&mut self, id: u16) -> Id {
        if let Some(&n) = self.angle_nodes.get(&id) {
            return n;
        }
        let a = self.syms.const_angle(id).clone();
        let n = self.pexpr(&a.def);
        self.builder.name(n, sanitize(&a.name));
        self.angle_nodes.insert(id, n);
        n
    }

    /// Lowers a canonical expression. Terms are grouped by trigonometric factor; in each
    /// group the common rational, parameter and state factors are pulled out, so that the
    /// lecture's `V1 = -m2 a1 a2 S2 qd2 (2 qd1 + qd2)` comes out in that shape.
    pub fn expr(&mut self, e: &Expr) -> Id {
        // trig factor -> state monomial -> parameter polynomial
        let mut groups: BTreeMap<(Freq, bool), BTreeMap<Mono, ParamPoly>> = BTreeMap::new();
        for (key, c) in e.terms() {
            let (pm, sm) = split_mono(&key.monomial);
            groups
                .entry((key.angles.clone(), key.is_sine))
                .or_default()
                .entry(sm)
                .or_default()
                .push((c.clone(), pm));
        }
        let mut summands = Vec::new();
        for ((k, sin), by_state) in &groups {
            let t = if k.is_empty() {
                None
            } else {
                Some(self.trig(k, *sin))
            };
            summands.push(self.group(t, by_state));
        }
        self.signed_sum(&summands)
    }

    /// `t * sum_S C_S * S` as (sign, node).
    fn group(&mut self, t: Option<Id>, by_state: &BTreeMap<Mono, ParamPoly>) -> (bool, Id) {
        if by_state.len() == 1 {
            // One state monomial: (parameter coefficient * trig) * state, so that the
            // product of coefficient and trig is shared between entries.
            let (s, poly) = by_state.iter().next().expect("one entry");
            let (neg, k) = self.param_poly(poly);
            let head = self.times_trig(k, t);
            let st = self.mono(s);
            let n = self.builder.mul(head, st);
            return (neg, n);
        }
        // Several: common parameter and rational factors of all coefficients, and the
        // common state factor, in front of the inner sum.
        let all: Vec<Rat> = by_state.values().flatten().map(|t| t.0.clone()).collect();
        let mut r = rat_content(&all);
        if all.iter().all(|c| c.is_negative()) {
            r = -r;
        }
        let inv = r.recip().expect("nonzero");
        let pcommon = mono_gcd(by_state.values().flatten().map(|t| &t.1));
        let scommon = mono_gcd(by_state.keys());
        let mut inner = Vec::new();
        for (s, poly) in by_state {
            let reduced: ParamPoly = poly
                .iter()
                .map(|(c, m)| (c * &inv, mono_div(m, &pcommon)))
                .collect();
            let (neg, k) = self.param_poly(&reduced);
            let st = self.mono(&mono_div(s, &scommon));
            let n = self.builder.mul(k, st);
            inner.push((neg, n));
        }
        let inner = self.signed_sum(&inner);
        let f = self.mono(&pcommon);
        let head = self.times_trig(f, t);
        let sc = self.mono(&scommon);
        let head = self.builder.mul(head, sc);
        let n = self.builder.mul(head, inner);
        self.scaled(&r, n)
    }

    fn times_trig(&mut self, k: Id, t: Option<Id>) -> Id {
        let Some(t) = t else { return k };
        let n = self.builder.mul(k, t);
        if let (Some(kn), Some(tn)) = (self.builder.name_of(k), self.builder.name_of(t)) {
            let name = format!("{kn}_{tn}");
            self.builder.name(n, name);
        } else if let (Op::Param(_), Some(tn)) = (self.builder.op(k), self.builder.name_of(t)) {
            if let Op::Param(i) = self.builder.op(k) {
                let name = format!("{}_{tn}", sanitize(&self.param_name(i)));
                self.builder.name(n, name);
            }
        }
        n
    }

    fn param_name(&self, i: u16) -> String {
        self.syms
            .symbols()
            .iter()
            .filter(|s| matches!(s.kind, SymbolKind::Parameter { .. }))
            .nth(i as usize)
            .map_or_else(String::new, |s| s.name.clone())
    }
}

/// A name for a derived constant: `inv_m1` for `1/m1`, else its text made an identifier.
fn derived_name(def: &PExpr) -> String {
    if let PExpr::Div(a, b) = def {
        if matches!(&**a, PExpr::Num(n) if n == "1") {
            return format!("inv_{}", sanitize(&b.to_string()));
        }
    }
    let s = sanitize(&def.to_string());
    if s.is_empty() || s.len() > 24 {
        "k".to_owned()
    } else {
        format!("k_{s}")
    }
}

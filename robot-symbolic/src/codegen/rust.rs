//! The Rust backend: a [`Program`] as `let` statements and output expressions.
//!
//! A node gets a `let` when it is used more than once, is a sine or cosine, or is an
//! output; everything else is written inline with the parentheses the program's evaluation
//! order needs, so the generated code computes bit for bit what the [`super::Tape`] does.

use super::ir::{Id, Op, Program};
use super::trig::TrigArg;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use std::collections::{HashMap, HashSet};

/// The body of a generated function.
pub struct Body {
    /// The statements computing every output.
    pub stmts: TokenStream,
    /// One expression per output (a local, an input or a literal).
    pub outputs: Vec<TokenStream>,
    /// Whether `q` is read.
    pub uses_q: bool,
    /// Whether `qd` is read.
    pub uses_qd: bool,
    /// Whether the third input vector is read.
    pub uses_u: bool,
}

const KEYWORDS: &[&str] = &[
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for",
    "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return",
    "self", "Self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where",
    "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen", "union",
];

/// An identifier for a name from the model file (raw when it is a keyword).
pub fn ident(name: &str) -> Ident {
    if KEYWORDS.contains(&name) && !matches!(name, "self" | "Self" | "crate" | "super") {
        Ident::new_raw(name, Span::call_site())
    } else {
        Ident::new(name, Span::call_site())
    }
}

/// A float literal (negative values as a negation, so the token is valid).
pub fn float(v: f64) -> TokenStream {
    float_prec(v).0
}

/// `v` as a fraction `n / d` with a small denominator, if that is what it is exactly and
/// its decimal form is long (`1.0 / 3.0` reads better than `0.3333333333333333`; the
/// compiler folds it to the same value).
fn fraction(v: f64) -> Option<(f64, f64)> {
    if format!("{v}").len() <= 10 {
        return None;
    }
    (2..=1000).map(f64::from).find_map(|d| {
        let n = (v * d).round();
        (n != 0.0 && n.abs() < 1e9 && n / d == v).then_some((n, d))
    })
}

/// A literal and its precedence.
fn float_prec(v: f64) -> (TokenStream, u8) {
    if let Some((n, d)) = fraction(v.abs()) {
        let (n, d) = (Literal::f64_unsuffixed(n), Literal::f64_unsuffixed(d));
        return if v < 0.0 {
            (quote!(-#n / #d), PROD)
        } else {
            (quote!(#n / #d), PROD)
        };
    }
    let t = float_plain(v);
    (t, if v < 0.0 { UNARY } else { ATOM })
}

fn float_plain(v: f64) -> TokenStream {
    if v.is_nan() {
        quote!(f64::NAN)
    } else if v.is_infinite() {
        if v > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        }
    } else if v < 0.0 || (v == 0.0 && v.is_sign_negative()) {
        let l = Literal::f64_unsuffixed(-v);
        quote!(-#l)
    } else {
        let l = Literal::f64_unsuffixed(v);
        quote!(#l)
    }
}

// Precedence levels of the emitted expressions.
const SUM: u8 = 1;
const PROD: u8 = 2;
const UNARY: u8 = 3;
const ATOM: u8 = 4;

struct Emitter<'p> {
    p: &'p Program,
    /// How each computed node is read: its local, or its slot of the temporaries array.
    names: Vec<Option<TokenStream>>,
    param: &'p dyn Fn(usize) -> TokenStream,
    /// The name of the third input vector ([`Op::U`]).
    u: Ident,
    /// The lanes type when the values are `Lanes<L>` rather than f64 (see [`emit_lanes`]).
    lanes: Option<TokenStream>,
}

impl Emitter<'_> {
    /// Expression of a node and its precedence.
    fn expr(&self, id: Id) -> (TokenStream, u8) {
        if let Some(n) = &self.names[id.index()] {
            return (quote!(#n), ATOM);
        }
        let paren = |s: &Self, a: Id, min: u8| {
            let (t, p) = s.expr(a);
            if p < min { quote!((#t)) } else { t }
        };
        match self.p.node(id).op {
            Op::Param(i) => ((self.param)(i as usize), ATOM),
            Op::Q(i) => {
                let i = Literal::usize_unsuffixed(i as usize);
                (quote!(q[#i]), ATOM)
            }
            Op::Qd(i) => {
                let i = Literal::usize_unsuffixed(i as usize);
                (quote!(qd[#i]), ATOM)
            }
            Op::U(i) => {
                let i = Literal::usize_unsuffixed(i as usize);
                let u = &self.u;
                (quote!(#u[#i]), ATOM)
            }
            Op::Const(c) => float_prec(c),
            // Left-associative: the right operand needs parentheses at its own level, so
            // that the floating-point evaluation order is the program's.
            Op::Add(a, b) => {
                let (x, y) = (paren(self, a, SUM), paren(self, b, PROD));
                (quote!(#x + #y), SUM)
            }
            Op::Sub(a, b) => {
                let (x, y) = (paren(self, a, SUM), paren(self, b, PROD));
                (quote!(#x - #y), SUM)
            }
            Op::Mul(a, b) => {
                let (x, y) = (paren(self, a, PROD), paren(self, b, UNARY));
                (quote!(#x * #y), PROD)
            }
            Op::Div(a, b) => {
                let (x, y) = (paren(self, a, PROD), paren(self, b, UNARY));
                (quote!(#x / #y), PROD)
            }
            Op::Neg(a) => {
                // -(x * y) == (-x) * y exactly, and reads better.
                if let (Op::Mul(x, y), None) = (self.p.node(a).op, &self.names[a.index()]) {
                    let (tx, px) = self.expr(x);
                    if px == ATOM {
                        let ty = paren(self, y, UNARY);
                        return (quote!(-#tx * #ty), PROD);
                    }
                }
                let x = paren(self, a, UNARY);
                (quote!(-#x), UNARY)
            }
            Op::Sqrt(a) => self.method(a, quote!(sqrt())),
            Op::Sin(a) | Op::Cos(a) if self.lanes.is_none() => {
                // robot_trig's, as the tapes and the JIT compute them.
                let (x, _) = self.expr(a);
                let part = if matches!(self.p.node(id).op, Op::Sin(_)) {
                    quote!(0)
                } else {
                    quote!(1)
                };
                (quote!(::robot_sim::trig::sin_cos(#x).#part), ATOM)
            }
            Op::Sin(a) => self.method(a, quote!(sin())),
            Op::Cos(a) => self.method(a, quote!(cos())),
            Op::Tan(a) => self.method(a, quote!(tan())),
            Op::Powf(a, b) => {
                let (y, _) = self.expr(b);
                self.method(a, quote!(powf(#y)))
            }
            Op::Sign(a) => {
                if self.lanes.is_some() {
                    return self.method(a, quote!(sign()));
                }
                let (x, _) = self.expr(a);
                (quote!(::robot_sim::sign(#x)), ATOM)
            }
        }
    }

    fn method(&self, recv: Id, call: TokenStream) -> (TokenStream, u8) {
        let t = self.receiver(recv);
        (quote!(#t.#call), ATOM)
    }

    /// A node as the receiver of a method call: over lanes, lifted by `Lanes::from` (the
    /// identity on lanes), since a value computed from parameters alone is an f64.
    fn receiver(&self, recv: Id) -> TokenStream {
        let (t, p) = self.expr(recv);
        match &self.lanes {
            Some(ty) => quote!(#ty::from(#t)),
            None if p < ATOM => quote!((#t)),
            None => t,
        }
    }
}

/// Deepest inline expression before a node gets a `let` of its own (rustc and readers both
/// prefer flat code).
const MAX_INLINE_DEPTH: u32 = 10;

/// Most `let` statements in one function: each opens a lexical scope nested in the
/// previous one, and LLVM's debug-info writer recurses through that nesting (a 20-joint
/// Coriolis matrix of ~10,000 locals overflows its stack). Beyond this, temporaries go
/// to slots of one local array, which the optimizer turns back into registers.
const MAX_LETS: usize = 1500;

/// Emits a program; `param(i)` is the expression reading parameter `i`, `u_name` the name of
/// the third input vector (`qdd`, `tau`) if the program reads one.
pub fn emit(p: &Program, param: &dyn Fn(usize) -> TokenStream, u_name: &str) -> Body {
    emit_with(p, param, u_name, None)
}

/// [`emit`] over lanes: `q`, `qd` and the third input are arrays of `lanes` (a path to
/// `Lanes<L>`), parameters and literals stay f64, and every operation is the f64 one lane by
/// lane, so lane `k` computes bit for bit what [`emit`]'s code computes for state `k`.
/// Outputs may be f64 (a constant, a parameter) or lanes: wrap them in `lanes::from`.
pub fn emit_lanes(
    p: &Program,
    param: &dyn Fn(usize) -> TokenStream,
    u_name: &str,
    lanes: TokenStream,
) -> Body {
    emit_with(p, param, u_name, Some(lanes))
}

fn emit_with(
    p: &Program,
    param: &dyn Fn(usize) -> TokenStream,
    u_name: &str,
    lanes: Option<TokenStream>,
) -> Body {
    let uses = p.use_counts();
    let n = p.nodes().len();
    let mut sin_of = HashMap::new();
    let mut cos_of = HashMap::new();
    for (i, node) in p.nodes().iter().enumerate() {
        match node.op {
            Op::Sin(a) => {
                sin_of.insert(a, i);
            }
            Op::Cos(a) => {
                cos_of.insert(a, i);
            }
            _ => {}
        }
    }
    let mut eff = uses.clone();
    for (a, _) in sin_of.iter().filter(|(a, _)| cos_of.contains_key(*a)) {
        // A sin_cos reads its argument once.
        eff[a.index()] -= 1;
    }
    let mut out_name: HashMap<Id, &str> = HashMap::new();
    for o in p.outputs() {
        out_name.entry(o.node).or_insert(&o.name);
    }
    let mut taken: HashSet<String> = ["p", "q", "qd", "self"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let fresh = |base: &str, taken: &mut HashSet<String>| {
        let base = if KEYWORDS.contains(&base) {
            format!("{base}_")
        } else {
            base.to_owned()
        };
        let mut name = base.clone();
        let mut k = 2;
        while !taken.insert(name.clone()) {
            name = format!("{base}_{k}");
            k += 1;
        }
        Ident::new(&name, Span::call_site())
    };
    let mut names: Vec<Option<Ident>> = vec![None; n];
    let mut temp = 0;
    let mut bound = Vec::new();
    // Depth of each node's inline expression (0 when bound or a leaf).
    let mut depth = vec![0u32; n];
    for (i, node) in p.nodes().iter().enumerate() {
        let is_trig = matches!(node.op, Op::Sin(_) | Op::Cos(_));
        let inline_depth = 1 + node.op.args().map(|a| depth[a.index()]).max().unwrap_or(0);
        let bind = match node.op {
            Op::Param(_) | Op::Const(_) => false,
            Op::Q(_) | Op::Qd(_) | Op::U(_) => eff[i] >= 2,
            _ => {
                eff[i] >= 2
                    || is_trig
                    || inline_depth > MAX_INLINE_DEPTH
                    || (p.outputs().len() > 1 && out_name.contains_key(&Id::from_index(i)))
            }
        };
        if !bind {
            if !node.op.is_leaf() {
                depth[i] = inline_depth;
            }
            continue;
        }
        let base = match (node.op, out_name.get(&Id::from_index(i)), &node.name) {
            (Op::Q(k), _, _) => format!("q{}", k + 1),
            (Op::Qd(k), _, _) => format!("qd{}", k + 1),
            (Op::U(k), _, _) => format!("{u_name}{}", k + 1),
            (_, Some(o), _) => o.to_string(),
            (_, None, Some(h)) => h.clone(),
            _ => {
                temp += 1;
                format!("t{temp}")
            }
        };
        names[i] = Some(fresh(&base, &mut taken));
        bound.push(i);
    }
    let mut em = Emitter {
        p,
        names: vec![None; n],
        param,
        u: Ident::new(u_name, Span::call_site()),
        lanes: lanes.clone(),
    };
    let mut stmts = TokenStream::new();
    let mut done = vec![false; n];
    // Array mode: slot of each bound node.
    let array = bound.len() > MAX_LETS;
    let slot_of: HashMap<usize, usize> = bound.iter().enumerate().map(|(k, &i)| (i, k)).collect();
    let tmp = Ident::new("tmp", Span::call_site());
    let read = |i: usize| -> TokenStream {
        if array {
            let k = Literal::usize_unsuffixed(slot_of[&i]);
            quote!(#tmp[#k])
        } else {
            let name = names[i].clone().expect("bound");
            quote!(#name)
        }
    };
    if array {
        let len = Literal::usize_unsuffixed(bound.len());
        match &lanes {
            Some(ty) => stmts.extend(quote!(let mut #tmp = [#ty::ZERO; #len];)),
            None => stmts.extend(quote!(let mut #tmp = [0.0_f64; #len];)),
        }
    }
    // Every angle whose argument needs no other trigonometry in one sin_cos_array, after
    // the bound nodes its argument needs. Over lanes each sin_cos is already one vectorized
    // evaluation (of the lanes).
    let group = if lanes.is_none() {
        p.trig_group(0)
    } else {
        Vec::new()
    };
    let need = p.needed_by(&group);
    let steps = bound
        .iter()
        .filter(|&&i| need[i])
        .map(|&i| Some(i))
        .chain((!group.is_empty()).then_some(None))
        .chain(bound.iter().map(|&i| Some(i)));
    for step in steps {
        let Some(i) = step else {
            // The group: every angle's sine and cosine in one sin_cos_array.
            let args = group.iter().map(|t| em.expr(t.arg).0);
            let name = |k: Option<usize>| k.map_or(quote!(_), &read);
            let (ss, cs): (Vec<_>, Vec<_>) =
                group.iter().map(|t| (name(t.sin), name(t.cos))).unzip();
            let call = quote!(::robot_sim::trig::sin_cos_array([#(#args),*]));
            if array {
                // Each slot from its lane of the arrays.
                let mut sets = TokenStream::new();
                for (k, &TrigArg { sin: s, cos: c, .. }) in group.iter().enumerate() {
                    let k = Literal::usize_unsuffixed(k);
                    for (node, part) in [(s, quote!(s)), (c, quote!(c))] {
                        if let Some(node) = node {
                            let r = read(node);
                            sets.extend(quote!(#r = #part[#k];));
                        }
                    }
                }
                stmts.extend(quote!({ let (s, c) = #call; #sets }));
            } else {
                stmts.extend(quote!(let ([#(#ss),*], [#(#cs),*]) = #call;));
            }
            for &TrigArg { sin: s, cos: c, .. } in &group {
                for k in [s, c].into_iter().flatten() {
                    done[k] = true;
                    em.names[k] = Some(read(k));
                }
            }
            continue;
        };
        if done[i] {
            continue;
        }
        let node = &p.nodes()[i];
        let pair = match node.op {
            Op::Sin(a) => cos_of.get(&a).map(|&c| (i, c, a)),
            Op::Cos(a) => sin_of.get(&a).map(|&s| (s, i, a)),
            _ => None,
        };
        if let Some((s, c, a)) = pair {
            let t = em.receiver(a);
            let (rs, rc) = (read(s), read(c));
            let call = if lanes.is_some() {
                quote!(#t.sin_cos())
            } else {
                quote!(::robot_sim::trig::sin_cos(#t))
            };
            if array {
                stmts.extend(quote!({ let (s, c) = #call; #rs = s; #rc = c; }));
            } else {
                stmts.extend(quote!(let (#rs, #rc) = #call;));
            }
            done[s] = true;
            done[c] = true;
            em.names[s] = Some(rs);
            em.names[c] = Some(rc);
            continue;
        }
        let (t, _) = em.expr(Id::from_index(i));
        let r = read(i);
        if array {
            let t = match &lanes {
                Some(ty) => quote!(#ty::from(#t)),
                None => t,
            };
            stmts.extend(quote!(#r = #t;));
        } else {
            stmts.extend(quote!(let #r = #t;));
        }
        em.names[i] = Some(r);
        done[i] = true;
    }
    let outputs = p.outputs().iter().map(|o| em.expr(o.node).0).collect();
    let uses_q = p
        .nodes()
        .iter()
        .enumerate()
        .any(|(i, nd)| matches!(nd.op, Op::Q(_)) && uses[i] > 0);
    let uses_qd = p
        .nodes()
        .iter()
        .enumerate()
        .any(|(i, nd)| matches!(nd.op, Op::Qd(_)) && uses[i] > 0);
    let uses_u = p
        .nodes()
        .iter()
        .enumerate()
        .any(|(i, nd)| matches!(nd.op, Op::U(_)) && uses[i] > 0);
    Body {
        stmts,
        outputs,
        uses_q,
        uses_qd,
        uses_u,
    }
}

//! Exact symbolic expressions in a canonical form.
//!
//! Every entry of M, V, g of a serial arm with constant geometry is a polynomial in the
//! parameters, the prismatic joint positions and the joint velocities, times sines and
//! cosines of integer combinations of angles. Products of trigonometric factors are turned
//! into sums, so an expression is a unique sum of terms
//!
//! ```text
//! coefficient * monomial(params, q, qd, sign(qd)) * { 1 | cos(k . phi) | sin(k . phi) }
//! ```
//!
//! with a rational coefficient, `k` an integer vector over the angle variables `phi` (the
//! revolute joint angles and any constant angle of the model that is not a multiple of
//! pi/2), normalised so that its first non-zero entry is positive. Equality of two
//! expressions is then structural equality: no sampling, no floating point.
//!
//! The operations charge their work to a [`meter`], so that a derivation can be run under a
//! budget and abandoned when it would be too large.

mod eval;
pub mod meter;
mod names;
mod parse;
mod print;
mod term;
pub mod vec3;

pub use eval::{EvalContext, TrigCache, sign};
pub use names::{JointVar, Names};
pub use parse::ParseError;
pub use print::{Notation, Printer};
pub use term::{Angle, Freq, Mono, TermKey, Var, combine_freq};

use crate::rational::Rat;
use std::collections::BTreeMap;
use std::collections::btree_map::Entry;
use term::{combine, mono_mul, normalise};

/// A canonical sum of terms. See the module documentation.
#[derive(Clone, Default, PartialEq, Eq, Hash)]
pub struct Expr {
    terms: BTreeMap<TermKey, Rat>,
}

impl std::fmt::Debug for Expr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&Printer::anonymous(Notation::Code).expr(self))
    }
}

impl Expr {
    /// The zero expression.
    pub fn zero() -> Expr {
        Expr::default()
    }

    /// A rational constant.
    pub fn constant(c: Rat) -> Expr {
        let mut e = Expr::zero();
        e.add_term(
            TermKey {
                angles: vec![],
                is_sine: false,
                monomial: vec![],
            },
            c,
        );
        e
    }

    /// The integer constant `n`.
    pub fn int(n: i64) -> Expr {
        Expr::constant(Rat::int(n))
    }

    /// A single variable.
    pub fn var(v: Var) -> Expr {
        let mut e = Expr::zero();
        e.add_term(
            TermKey {
                angles: vec![],
                is_sine: false,
                monomial: vec![(v, 1)],
            },
            Rat::ONE,
        );
        e
    }

    /// `cos(k . phi + quarter_turns * pi/2)`.
    pub fn cos(k: Freq, quarter_turns: i32) -> Expr {
        Expr::trig(k, quarter_turns, false)
    }

    /// `sin(k . phi + quarter_turns * pi/2)`.
    pub fn sin(k: Freq, quarter_turns: i32) -> Expr {
        Expr::trig(k, quarter_turns, true)
    }

    fn trig(mut k: Freq, quarter_turns: i32, sin: bool) -> Expr {
        k.sort();
        k.retain(|e| e.1 != 0);
        // cos(x + n pi/2) and sin(x + n pi/2) in terms of cos x, sin x.
        let n = quarter_turns.rem_euclid(4);
        let (is_sin, sign) = match (sin, n) {
            (false, 0) => (false, 1),
            (false, 1) => (true, -1),
            (false, 2) => (false, -1),
            (false, _) => (true, 1),
            (true, 0) => (true, 1),
            (true, 1) => (false, 1),
            (true, 2) => (true, -1),
            (true, _) => (false, -1),
        };
        let mut e = Expr::zero();
        e.add_trig(k, is_sin, Vec::new(), &Rat::int(sign));
        e
    }

    /// Adds `c * trig(k) * mono`, normalising the angle combination.
    fn add_trig(&mut self, mut k: Freq, sin: bool, mono: Mono, c: &Rat) {
        let flipped = normalise(&mut k);
        if k.is_empty() {
            if !sin {
                self.add_term(
                    TermKey {
                        angles: k,
                        is_sine: false,
                        monomial: mono,
                    },
                    c.clone(),
                );
            }
            return;
        }
        let c = if sin && flipped { -c } else { c.clone() };
        self.add_term(
            TermKey {
                angles: k,
                is_sine: sin,
                monomial: mono,
            },
            c,
        );
    }

    fn add_term(&mut self, key: TermKey, c: Rat) {
        if c.is_zero() {
            return;
        }
        match self.terms.entry(key) {
            Entry::Vacant(v) => {
                v.insert(c);
            }
            Entry::Occupied(mut o) => {
                let s = o.get() + &c;
                if s.is_zero() {
                    o.remove();
                } else {
                    *o.get_mut() = s;
                }
            }
        }
    }

    /// The terms, in canonical order.
    pub fn terms(&self) -> impl Iterator<Item = (&TermKey, &Rat)> {
        self.terms.iter()
    }

    /// Number of terms.
    pub fn term_count(&self) -> usize {
        self.terms.len()
    }

    /// Whether this is exactly zero (has no terms).
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The value if this is a constant.
    pub fn as_constant(&self) -> Option<Rat> {
        match self.terms.len() {
            0 => Some(Rat::ZERO),
            1 => {
                let (k, c) = self.terms.iter().next()?;
                (k.angles.is_empty() && k.monomial.is_empty()).then(|| c.clone())
            }
            _ => None,
        }
    }

    /// `c * self`.
    pub fn scale(&self, c: &Rat) -> Expr {
        if c.is_zero() || !meter::charge(self.term_count()) {
            return Expr::zero();
        }
        Expr {
            terms: self.terms.iter().map(|(k, v)| (k.clone(), v * c)).collect(),
        }
    }

    /// `self + c * other`, in place.
    pub fn add_scaled(&mut self, other: &Expr, c: &Rat) {
        if c.is_zero() || other.is_zero() {
            return;
        }
        if other.term_count() * 16 < self.term_count() || self.is_zero() {
            if !meter::charge(other.term_count()) {
                return;
            }
            for (k, v) in &other.terms {
                self.add_term(k.clone(), v * c);
            }
            return;
        }
        // Comparable sizes: one sorted merge instead of a search per term.
        if !meter::charge(self.term_count() + other.term_count()) {
            return;
        }
        let mine = std::mem::take(&mut self.terms);
        let mut v: Vec<(TermKey, Rat)> = mine.into_iter().collect();
        v.extend(other.terms.iter().map(|(k, x)| (k.clone(), x * c)));
        *self = Expr::from_terms(v);
    }

    /// Builds an expression from terms in any order, merging equal keys.
    fn from_terms(mut v: Vec<(TermKey, Rat)>) -> Expr {
        v.sort_unstable_by(|a, b| a.0.cmp(&b.0));
        let mut merged: Vec<(TermKey, Rat)> = Vec::with_capacity(v.len());
        for (k, c) in v {
            match merged.last_mut() {
                Some(last) if last.0 == k => last.1 = &last.1 + &c,
                _ => {
                    if merged.last().is_some_and(|l| l.1.is_zero()) {
                        merged.pop();
                    }
                    merged.push((k, c));
                }
            }
        }
        if merged.last().is_some_and(|l| l.1.is_zero()) {
            merged.pop();
        }
        Expr {
            terms: merged.into_iter().collect(),
        }
    }

    /// `sum_i c_i * v_i * e_i` for expressions `e_i`, rationals `c_i` and optional single
    /// variables `v_i`, built in one pass (one sort instead of a merge per addition).
    pub fn linear_combination<'a>(
        items: impl IntoIterator<Item = (&'a Expr, Rat, Option<Var>)>,
    ) -> Expr {
        let mut out = Vec::new();
        for (e, c, v) in items {
            if c.is_zero() || !meter::charge(e.term_count()) {
                continue;
            }
            for (k, x) in &e.terms {
                let mono = match v {
                    Some(v) => mono_mul(&k.monomial, &vec![(v, 1)]),
                    None => k.monomial.clone(),
                };
                out.push((
                    TermKey {
                        angles: k.angles.clone(),
                        is_sine: k.is_sine,
                        monomial: mono,
                    },
                    x * &c,
                ));
            }
        }
        Expr::from_terms(out)
    }

    /// `self * other`, with products of sines and cosines turned into sums.
    pub fn mul(&self, other: &Expr) -> Expr {
        if self.is_zero() || other.is_zero() {
            return Expr::zero();
        }
        // Multiplying by a constant or a lone monomial keeps the trigonometric factors.
        if let Some(c) = other.as_constant() {
            return self.scale(&c);
        }
        if let Some(c) = self.as_constant() {
            return other.scale(&c);
        }
        if !meter::charge(self.term_count().saturating_mul(other.term_count())) {
            return Expr::zero();
        }
        let mut out: Vec<(TermKey, Rat)> =
            Vec::with_capacity(2 * self.term_count() * other.term_count());
        let half = Rat::new(1, 2).expect("nonzero denominator");
        let mut push_trig = |mut k: Freq, sin: bool, mono: Mono, c: Rat| {
            let flipped = normalise(&mut k);
            if k.is_empty() {
                if !sin {
                    out.push((
                        TermKey {
                            angles: k,
                            is_sine: false,
                            monomial: mono,
                        },
                        c,
                    ));
                }
                return;
            }
            let c = if sin && flipped { -c } else { c };
            out.push((
                TermKey {
                    angles: k,
                    is_sine: sin,
                    monomial: mono,
                },
                c,
            ));
        };
        for (ka, ca) in &self.terms {
            for (kb, cb) in &other.terms {
                let c = ca * cb;
                let mono = mono_mul(&ka.monomial, &kb.monomial);
                if ka.angles.is_empty() || kb.angles.is_empty() {
                    let (k, sin) = if ka.angles.is_empty() {
                        (kb.angles.clone(), kb.is_sine)
                    } else {
                        (ka.angles.clone(), ka.is_sine)
                    };
                    push_trig(k, sin, mono, c);
                    continue;
                }
                let c = &c * &half;
                let diff = combine(&ka.angles, &kb.angles, -1);
                let sum = combine(&ka.angles, &kb.angles, 1);
                match (ka.is_sine, kb.is_sine) {
                    // cos a cos b = (cos(a-b) + cos(a+b)) / 2
                    (false, false) => {
                        push_trig(diff, false, mono.clone(), c.clone());
                        push_trig(sum, false, mono, c);
                    }
                    // sin a sin b = (cos(a-b) - cos(a+b)) / 2
                    (true, true) => {
                        push_trig(diff, false, mono.clone(), c.clone());
                        push_trig(sum, false, mono, -c);
                    }
                    // sin a cos b = (sin(a+b) + sin(a-b)) / 2
                    (true, false) => {
                        push_trig(sum, true, mono.clone(), c.clone());
                        push_trig(diff, true, mono, c);
                    }
                    // cos a sin b = (sin(a+b) - sin(a-b)) / 2
                    (false, true) => {
                        push_trig(sum, true, mono.clone(), c.clone());
                        push_trig(diff, true, mono, -c);
                    }
                }
            }
        }
        Expr::from_terms(out)
    }

    /// `self ^ n`.
    pub fn pow(&self, n: u32) -> Expr {
        let mut acc = Expr::int(1);
        for _ in 0..n {
            acc = acc.mul(self);
        }
        acc
    }

    /// Partial derivative with respect to a polynomial variable.
    pub fn diff_var(&self, v: Var) -> Expr {
        let mut out = Expr::zero();
        if !meter::charge(self.term_count()) {
            return out;
        }
        for (k, c) in &self.terms {
            if let Some(pos) = k.monomial.iter().position(|e| e.0 == v) {
                let e = k.monomial[pos].1;
                let mut mono = k.monomial.clone();
                if e == 1 {
                    mono.remove(pos);
                } else {
                    mono[pos].1 = e - 1;
                }
                out.add_term(
                    TermKey {
                        angles: k.angles.clone(),
                        is_sine: k.is_sine,
                        monomial: mono,
                    },
                    c * &Rat::int(e as i64),
                );
            }
        }
        out
    }

    /// Partial derivative with respect to an angle variable.
    pub fn diff_angle(&self, a: Angle) -> Expr {
        let mut out = Expr::zero();
        if !meter::charge(self.term_count()) {
            return out;
        }
        for (k, c) in &self.terms {
            if let Some(&(_, ki)) = k.angles.iter().find(|e| e.0 == a) {
                // d cos(u)/da = -k sin(u); d sin(u)/da = k cos(u)
                let f = if k.is_sine {
                    Rat::int(ki as i64)
                } else {
                    Rat::int(-(ki as i64))
                };
                out.add_term(
                    TermKey {
                        angles: k.angles.clone(),
                        is_sine: !k.is_sine,
                        monomial: k.monomial.clone(),
                    },
                    c * &f,
                );
            }
        }
        out
    }

    /// Replaces variables by expressions (`None`: keep the variable).
    pub fn substitute(&self, f: &dyn Fn(Var) -> Option<Expr>) -> Expr {
        let mut out = Expr::zero();
        for (k, c) in &self.terms {
            let mut term = Expr::zero();
            term.add_term(
                TermKey {
                    angles: k.angles.clone(),
                    is_sine: k.is_sine,
                    monomial: vec![],
                },
                c.clone(),
            );
            let mut kept = Mono::new();
            for &(v, e) in &k.monomial {
                match f(v) {
                    Some(x) => term = term.mul(&x.pow(e)),
                    None => kept.push((v, e)),
                }
            }
            if !kept.is_empty() {
                let mut m = Expr::zero();
                m.add_term(
                    TermKey {
                        angles: vec![],
                        is_sine: false,
                        monomial: kept,
                    },
                    Rat::ONE,
                );
                term = term.mul(&m);
            }
            out.add_scaled(&term, &Rat::ONE);
        }
        out
    }

    /// Whether any term contains the variable.
    pub fn contains_var(&self, v: Var) -> bool {
        self.terms
            .keys()
            .any(|k| k.monomial.iter().any(|e| e.0 == v))
    }

    /// Whether any term depends on the angle.
    pub fn contains_angle(&self, a: Angle) -> bool {
        self.terms.keys().any(|k| k.angles.iter().any(|e| e.0 == a))
    }

    /// All distinct angle combinations used (each needs one sin_cos in generated code).
    pub fn freqs(&self) -> impl Iterator<Item = &Freq> {
        self.terms
            .keys()
            .filter(|k| !k.angles.is_empty())
            .map(|k| &k.angles)
    }
}

impl std::ops::Add<&Expr> for &Expr {
    type Output = Expr;
    fn add(self, o: &Expr) -> Expr {
        let mut e = self.clone();
        e.add_scaled(o, &Rat::ONE);
        e
    }
}

impl std::ops::Sub<&Expr> for &Expr {
    type Output = Expr;
    fn sub(self, o: &Expr) -> Expr {
        let mut e = self.clone();
        e.add_scaled(o, &Rat::int(-1));
        e
    }
}

impl std::ops::Mul<&Expr> for &Expr {
    type Output = Expr;
    fn mul(self, o: &Expr) -> Expr {
        Expr::mul(self, o)
    }
}

impl std::ops::Neg for &Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.scale(&Rat::int(-1))
    }
}

impl std::ops::AddAssign<&Expr> for Expr {
    fn add_assign(&mut self, o: &Expr) {
        self.add_scaled(o, &Rat::ONE);
    }
}

impl std::ops::SubAssign<&Expr> for Expr {
    fn sub_assign(&mut self, o: &Expr) {
        self.add_scaled(o, &Rat::int(-1));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(i: u16) -> Angle {
        Angle::Joint(i)
    }

    #[test]
    fn pythagoras_is_structural() {
        let c = Expr::cos(vec![(q(0), 1)], 0);
        let s = Expr::sin(vec![(q(0), 1)], 0);
        assert_eq!(&c.mul(&c) + &s.mul(&s), Expr::int(1));
    }

    #[test]
    fn angle_addition() {
        // cos(a) cos(b) - sin(a) sin(b) = cos(a + b)
        let (ca, sa) = (Expr::cos(vec![(q(0), 1)], 0), Expr::sin(vec![(q(0), 1)], 0));
        let (cb, sb) = (Expr::cos(vec![(q(1), 1)], 0), Expr::sin(vec![(q(1), 1)], 0));
        assert_eq!(
            &ca.mul(&cb) - &sa.mul(&sb),
            Expr::cos(vec![(q(0), 1), (q(1), 1)], 0)
        );
        // sin is odd, cos is even
        assert_eq!(Expr::sin(vec![(q(0), -1)], 0), -&sa);
        assert_eq!(Expr::cos(vec![(q(0), -1)], 0), ca);
        // quarter turns
        assert_eq!(Expr::cos(vec![(q(0), 1)], 1), -&sa);
        assert_eq!(Expr::sin(vec![], 1), Expr::int(1));
        assert_eq!(Expr::cos(vec![], 1), Expr::zero());
    }

    #[test]
    fn derivatives() {
        let x = Expr::var(Var::Qd(0));
        let c = Expr::cos(vec![(q(0), 2)], 0);
        let e = x.pow(3).mul(&c);
        assert_eq!(e.diff_var(Var::Qd(0)), x.pow(2).mul(&c).scale(&Rat::int(3)));
        assert_eq!(
            e.diff_angle(q(0)),
            x.pow(3)
                .mul(&Expr::sin(vec![(q(0), 2)], 0))
                .scale(&Rat::int(-2))
        );
        assert!(e.diff_angle(q(1)).is_zero());
    }
}

//! The parts of a term: polynomial variables, angles, angle combinations, monomials, and
//! the merges of sorted combinations and monomials that products need.

/// A polynomial variable.
///
/// The order of the variants is the order factors are printed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Var {
    /// A model parameter or a derived constant (an atom such as `1/m1`), by symbol id.
    Param(u16),
    /// Position of prismatic joint `i` (0-based).
    Q(u16),
    /// Velocity of joint `i` (0-based).
    Qd(u16),
    /// `sign(qd_i)`, with sign(0) = 0 (Coulomb friction).
    Sgn(u16),
}

/// An angle variable of the trigonometric basis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Angle {
    /// Angle of revolute joint `i` (0-based).
    Joint(u16),
    /// A constant angle of the model (by constant-angle id), e.g. a twist of 0.3 rad.
    Const(u16),
}

/// Integer combination of angles, sorted by angle, no zero entries.
pub type Freq = Vec<(Angle, i32)>;

/// A monomial: sorted variables with positive exponents.
pub type Mono = Vec<(Var, u32)>;

/// The non-coefficient part of a term, `monomial * trig(angles . phi)`: the key under which
/// an expression stores the term's coefficient.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TermKey {
    /// The angle combination; empty for a term without trigonometric factor.
    pub angles: Freq,
    /// `sin` when true, `cos` otherwise (always false when `angles` is empty).
    pub is_sine: bool,
    /// The polynomial factor.
    pub monomial: Mono,
}

/// Negates `k` when its first entry is negative; returns whether it did.
pub(super) fn normalise(k: &mut Freq) -> bool {
    match k.first() {
        Some(&(_, c)) if c < 0 => {
            for e in k.iter_mut() {
                e.1 = -e.1;
            }
            true
        }
        _ => false,
    }
}

/// `a + b` for angle combinations.
pub fn combine_freq(a: &Freq, b: &Freq) -> Freq {
    combine(a, b, 1)
}

/// `a + s * b` for sorted angle combinations.
pub(super) fn combine(a: &Freq, b: &Freq, s: i32) -> Freq {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        if j == b.len() || (i < a.len() && a[i].0 < b[j].0) {
            out.push(a[i]);
            i += 1;
        } else if i == a.len() || b[j].0 < a[i].0 {
            out.push((b[j].0, s * b[j].1));
            j += 1;
        } else {
            let c = a[i].1 + s * b[j].1;
            if c != 0 {
                out.push((a[i].0, c));
            }
            i += 1;
            j += 1;
        }
    }
    out
}

pub(super) fn mono_mul(a: &Mono, b: &Mono) -> Mono {
    if a.is_empty() {
        return b.clone();
    }
    if b.is_empty() {
        return a.clone();
    }
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        if j == b.len() || (i < a.len() && a[i].0 < b[j].0) {
            out.push(a[i]);
            i += 1;
        } else if i == a.len() || b[j].0 < a[i].0 {
            out.push(b[j]);
            j += 1;
        } else {
            out.push((a[i].0, a[i].1 + b[j].1));
            i += 1;
            j += 1;
        }
    }
    out
}

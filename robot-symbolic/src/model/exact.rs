//! A bound on the exact constants a model expression lowers to, checked where the file's
//! positions are known, before anything is derived.
//!
//! The symbolic core keeps every number of a model file exact (a rational of big integers)
//! and the lowering multiplies them out: a product of thousands of decimals, a sum of
//! fractions with ever new denominators or a power of a power makes one constant so large
//! that the derivation takes minutes, or never ends. [`check`] follows the lowering's
//! arithmetic, constants exactly and polynomials of the parameters by a bound (a common
//! denominator of the coefficients and a bound on their numerators, never below what the
//! lowering computes), and stops at the first constant over [`MAX_EXACT_DIGITS`] digits. A
//! power's size is bounded from its base and exponent before it is computed, so no step
//! works on numbers much larger than the limit.

use super::pexpr::{PExpr, excerpt};
use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{One, Signed, ToPrimitive, Zero};

/// The most decimal digits an exact constant of a model may have (numerator or
/// denominator). A decimal of a model file has a few dozen at most.
pub const MAX_EXACT_DIGITS: u64 = 1000;

/// [`MAX_EXACT_DIGITS`] in bits: 1000 * log2(10) = 3321.9, rounded up.
pub const MAX_EXACT_BITS: u64 = 3322;

/// The most terms a product or power in a model expression may expand to (the lowering
/// multiplies polynomials of the parameters out: `(a + b + c + d)^64` has 47,905 terms).
pub const MAX_EXPANDED_TERMS: u64 = 10_000;

/// The largest integer exponent the lowering raises to exactly; a larger power stays an
/// opaque constant, evaluated in floating point.
pub const MAX_EXACT_EXPONENT: i64 = 64;

/// An exact constant over the limit.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TooLarge {
    /// A literal with too many digits (its text, shortened).
    #[error("the number `{0}` has over {MAX_EXACT_DIGITS} digits: write it with fewer")]
    Literal(String),
    /// A product or power expanding to too many terms (the subexpression, shortened).
    #[error(
        "`{0}` expands to over {MAX_EXPANDED_TERMS} terms: write it with fewer (or as a \
         decimal number)"
    )]
    Terms(String),
    /// A computed constant (the subexpression, shortened).
    #[error(
        "exact constant too large (over {MAX_EXACT_DIGITS} digits) in `{0}`: write it as a \
         decimal number"
    )]
    Computed(String),
}

/// What a subexpression lowers to, as far as size goes.
enum Size {
    /// A constant, exactly: numerator and denominator (> 0), coprime.
    Exact(BigInt, BigInt),
    /// A polynomial of the parameters (and opaque constants): a common denominator of its
    /// coefficients, a bound `mag` on log2 of their numerators over it, and a bound on its
    /// number of terms.
    Bound { den: BigInt, mag: u64, terms: u64 },
}

impl Size {
    /// A parameter or an opaque constant: one term, coefficient 1.
    fn atom() -> Size {
        Size::Bound {
            den: BigInt::one(),
            mag: 0,
            terms: 1,
        }
    }

    fn bound(&self) -> (BigInt, u64, u64) {
        match self {
            Size::Exact(n, d) => (d.clone(), n.bits(), 1),
            Size::Bound { den, mag, terms } => (den.clone(), *mag, *terms),
        }
    }

    fn terms(&self) -> u64 {
        match self {
            Size::Exact(..) => 1,
            Size::Bound { terms, .. } => *terms,
        }
    }

    fn too_large(&self) -> bool {
        match self {
            Size::Exact(n, d) => n.bits() > MAX_EXACT_BITS || d.bits() > MAX_EXACT_BITS,
            Size::Bound { den, mag, .. } => den.bits() > MAX_EXACT_BITS || *mag >= MAX_EXACT_BITS,
        }
    }
}

/// Checks that every exact constant `e` lowers to has at most [`MAX_EXACT_DIGITS`] digits.
pub fn check(e: &PExpr) -> Result<(), TooLarge> {
    size(e).map(|_| ())
}

fn size(e: &PExpr) -> Result<Size, TooLarge> {
    let too_large = || TooLarge::Computed(excerpt(&e.to_string()));
    let s = match e {
        PExpr::Num(text) => literal(text)?,
        PExpr::Pi | PExpr::Param(_) => Size::atom(),
        PExpr::Neg(a) => match size(a)? {
            Size::Exact(n, d) => Size::Exact(-n, d),
            bound => bound,
        },
        PExpr::Add(a, b) | PExpr::Sub(a, b) => add(size(a)?, size(b)?),
        PExpr::Mul(a, b) => {
            let (a, b) = (size(a)?, size(b)?);
            let most = a.terms().max(b.terms());
            expanded(e, mul(a, b), most)?
        }
        PExpr::Div(a, b) => match (size(a)?, size(b)?) {
            (a, Size::Exact(n, d)) if !n.is_zero() => {
                let sign = if n.is_negative() {
                    -BigInt::one()
                } else {
                    BigInt::one()
                };
                mul(a, Size::Exact(d * sign, n.abs()))
            }
            // `a * (1/b)`, the quotient an opaque constant (or a division by zero, an error
            // of its own).
            (a, _) => mul(a, Size::atom()),
        },
        PExpr::Pow(a, b) => {
            let base = size(a)?;
            let most = base.terms();
            match size(b)? {
                Size::Exact(n, d) if d.is_one() => match n.to_i64() {
                    Some(n) if n.abs() <= MAX_EXACT_EXPONENT => {
                        expanded(e, pow(base, n).ok_or_else(too_large)?, most)?
                    }
                    _ => Size::atom(),
                },
                _ => Size::atom(),
            }
        }
        PExpr::Call(_, x) => {
            size(x)?;
            Size::atom()
        }
    };
    if s.too_large() {
        return Err(too_large());
    }
    Ok(s)
}

/// `s`, the size of product or power `e` of operands of at most `most` terms, unless it
/// multiplied terms out beyond [`MAX_EXPANDED_TERMS`] (sums are only as long as their text).
fn expanded(e: &PExpr, s: Size, most: u64) -> Result<Size, TooLarge> {
    if s.terms() > MAX_EXPANDED_TERMS && s.terms() > most {
        return Err(TooLarge::Terms(excerpt(&e.to_string())));
    }
    Ok(s)
}

/// A literal (`digit+ ('.' digit+)? ([eE] [+-]? digit+)?`), exactly.
fn literal(text: &str) -> Result<Size, TooLarge> {
    let too_large = || TooLarge::Literal(excerpt(text));
    let (mantissa, exp) = match text.find(['e', 'E']) {
        Some(i) => (&text[..i], text[i + 1..].parse::<i64>().unwrap_or(i64::MAX)),
        None => (text, 0),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    if (int.len() + frac.len()) as u64 > MAX_EXACT_DIGITS {
        return Err(too_large());
    }
    let scale = exp.saturating_sub(frac.len() as i64);
    if scale.unsigned_abs() > MAX_EXACT_DIGITS {
        return Err(too_large());
    }
    let digits: BigInt = format!("{int}{frac}").parse().map_err(|_| too_large())?;
    let ten = BigInt::from(10).pow(scale.unsigned_abs() as u32);
    Ok(if scale >= 0 {
        Size::Exact(digits * ten, BigInt::one())
    } else {
        reduced(digits, ten)
    })
}

fn reduced(n: BigInt, d: BigInt) -> Size {
    let g = n.gcd(&d);
    if g.is_one() || g.is_zero() {
        Size::Exact(n, d)
    } else {
        Size::Exact(n / &g, d / &g)
    }
}

/// Bits of `x` as a bound on log2 of `x` (x >= 1).
fn log2_bound(x: &BigInt) -> u64 {
    x.bits()
}

fn add(a: Size, b: Size) -> Size {
    if let (Size::Exact(p, q), Size::Exact(r, s)) = (&a, &b) {
        return reduced(p * s + r * q, q * s);
    }
    let ((da, ma, ta), (db, mb, tb)) = (a.bound(), b.bound());
    let den = da.lcm(&db);
    let mag = (ma + log2_bound(&(&den / &da))).max(mb + log2_bound(&(&den / &db))) + 1;
    Size::Bound {
        den,
        mag,
        terms: ta.saturating_add(tb),
    }
}

fn mul(a: Size, b: Size) -> Size {
    if let (Size::Exact(p, q), Size::Exact(r, s)) = (&a, &b) {
        return reduced(p * r, q * s);
    }
    let ((da, ma, ta), (db, mb, tb)) = (a.bound(), b.bound());
    // A coefficient of the product sums at most min(ta, tb) products of coefficients.
    let sums = u64::from(ta.min(tb).max(1).next_power_of_two().trailing_zeros());
    Size::Bound {
        den: da * db,
        mag: ma + mb + sums,
        terms: ta.saturating_mul(tb),
    }
}

/// `a ^ n`, `|n| <= MAX_EXACT_EXPONENT`; `None` if it would be over the limit (decided
/// before computing it).
fn pow(a: Size, n: i64) -> Option<Size> {
    let k = n.unsigned_abs();
    let fits = |bits: u64| bits.saturating_mul(k) <= MAX_EXACT_BITS;
    Some(match a {
        _ if n == 0 => Size::Exact(BigInt::one(), BigInt::one()),
        Size::Exact(p, q) if n > 0 || !p.is_zero() => {
            if !(fits(p.bits()) && fits(q.bits())) {
                return None;
            }
            let (p, q) = (p.pow(k as u32), q.pow(k as u32));
            if n > 0 {
                Size::Exact(p, q)
            } else if p.is_negative() {
                Size::Exact(-q, -p)
            } else {
                Size::Exact(q, p)
            }
        }
        Size::Bound { den, mag, terms } if n > 0 => {
            let sums = u64::from(terms.max(1).next_power_of_two().trailing_zeros());
            let mag = (mag + sums).saturating_mul(k);
            if !fits(den.bits()) || mag >= MAX_EXACT_BITS {
                return None;
            }
            Size::Bound {
                den: den.pow(k as u32),
                mag,
                terms: power_terms(terms, k),
            }
        }
        // 1/a for a non-constant `a` (or 0^-n, an error of its own) is an opaque constant.
        _ => Size::atom(),
    })
}

/// A bound on the terms of the `k`-th power of a sum of `t` terms: the monomials of degree
/// `k` in `t` variables, C(k + t - 1, k), saturating just above [`MAX_EXPANDED_TERMS`].
pub(crate) fn power_terms(t: u64, k: u64) -> u64 {
    let mut c: u128 = 1;
    for i in 1..=u128::from(k) {
        // C(t - 1 + i, i) from C(t - 2 + i, i - 1): exact at every step.
        c = c * (u128::from(t.max(1)) - 1 + i) / i;
        if c > u128::from(MAX_EXPANDED_TERMS) {
            return MAX_EXPANDED_TERMS + 1;
        }
    }
    c as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(text: &str) -> bool {
        check(&PExpr::parse(text).expect("parses")).is_ok()
    }

    #[test]
    fn ordinary_expressions_pass() {
        for text in [
            "m1*l1^2/12",
            "0.4318",
            "-pi/2",
            "(a1 + a2)^64",
            "1.1^64",
            "1.1^100000",
            "2^-64",
            "sqrt(2)/2",
            "a1/3 + a1/7 + a1/11",
        ] {
            assert!(ok(text), "{text}");
        }
        let sum = vec!["a1/30000"; 30_000].join(" + ");
        assert!(ok(&sum));
        assert!(ok(&format!("2*({sum})/3")));
        let prod = vec!["a1"; 30_000].join("*");
        assert!(ok(&format!("({prod})^0")));
        assert!(ok(&prod));
    }

    #[test]
    fn large_constants_are_caught() {
        let prod = vec!["1.0000001"; 5000].join("*");
        for text in [
            prod.as_str(),
            "((1.0000001^64)^64)^64",
            "(1.0000001^64)^64",
            "sin(((1.0000001^64)^64)^64)",
            "a1*(1.0000001^64)^64",
            "((a1 + 1.0000001)^64)^64",
        ] {
            let e = check(&PExpr::parse(text).expect("parses")).expect_err(text);
            assert!(matches!(e, TooLarge::Computed(_)), "{text}: {e}");
            assert!(e.to_string().len() < 300, "{e}");
        }
        for text in ["(a1+a2+m1+m2+g+b1+b2+c1+c2)^64", "((a1+a2+m1+m2)^8)^8"] {
            let e = check(&PExpr::parse(text).expect("parses")).expect_err(text);
            assert!(matches!(e, TooLarge::Terms(_)), "{text}: {e}");
        }
        assert_eq!(power_terms(2, 64), 65);
        assert_eq!(power_terms(4, 8), 165);
        let long = format!("0.{}", "3".repeat(10_000));
        let e = check(&PExpr::parse(&long).expect("parses")).expect_err("long");
        assert!(e.to_string().contains("has over 1000 digits"), "{e}");
    }
}

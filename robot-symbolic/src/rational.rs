//! Exact rational numbers: `i128` fast path, big integers when a value outgrows it.
//!
//! Decimal constants of model files (0.4318, 9.81) are kept exact, and products of many
//! of them (a 7-joint arm) overflow even 128 bits; the representation switches to `BigInt`
//! there and back as soon as the value fits again, so that equal values are always equal
//! structurally.

use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{One, Signed, ToPrimitive, Zero};
use std::cmp::Ordering;
use std::fmt;

/// An exact rational number in lowest terms with a positive denominator.
///
/// The representation is private: every constructor and operation reduces, so that equal
/// values are equal structurally (`==`, `Hash`) and an expression's terms merge.
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct Rat(Repr);

/// The two sizes of a [`Rat`], both in lowest terms; a value is `Big` only when it does
/// not fit `Small`.
#[derive(Clone, PartialEq, Eq, Hash)]
enum Repr {
    /// numerator, denominator (> 0), coprime.
    Small(i128, i128),
    /// numerator, denominator (> 0), coprime; only for values that do not fit `Small`.
    Big(Box<(BigInt, BigInt)>),
}

impl Rat {
    /// Zero.
    pub const ZERO: Rat = Rat(Repr::Small(0, 1));
    /// One.
    pub const ONE: Rat = Rat(Repr::Small(1, 1));

    /// The integer `n`.
    pub fn int(n: i64) -> Rat {
        Rat(Repr::Small(n as i128, 1))
    }

    /// `n / d`; `None` when `d == 0`.
    pub fn new(n: i64, d: i64) -> Option<Rat> {
        if d == 0 {
            return None;
        }
        Some(Rat::from_i128(n as i128, d as i128))
    }

    fn from_i128(n: i128, d: i128) -> Rat {
        let g = n.gcd(&d);
        let (n, d) = if g > 1 { (n / g, d / g) } else { (n, d) };
        if d < 0 {
            match (n.checked_neg(), d.checked_neg()) {
                (Some(n), Some(d)) => Rat(Repr::Small(n, d)),
                _ => Rat::from_big(BigInt::from(n), BigInt::from(d)),
            }
        } else {
            Rat(Repr::Small(n, d))
        }
    }

    fn from_big(n: BigInt, d: BigInt) -> Rat {
        let g = n.gcd(&d);
        let (mut n, mut d) = if g.is_one() { (n, d) } else { (n / &g, d / &g) };
        if d.is_negative() {
            n = -n;
            d = -d;
        }
        match (n.to_i128(), d.to_i128()) {
            (Some(n), Some(d)) => Rat(Repr::Small(n, d)),
            _ => Rat(Repr::Big(Box::new((n, d)))),
        }
    }

    fn big_parts(&self) -> (BigInt, BigInt) {
        match &self.0 {
            Repr::Small(n, d) => (BigInt::from(*n), BigInt::from(*d)),
            Repr::Big(b) => (b.0.clone(), b.1.clone()),
        }
    }

    /// Parses a decimal literal exactly: `2`, `0.4318`, `1e-3`, `2.5E+2`.
    pub fn parse_decimal(text: &str) -> Option<Rat> {
        let text = text.trim();
        let (mantissa, exp) = match text.find(['e', 'E']) {
            Some(i) => (&text[..i], text[i + 1..].parse::<i32>().ok()?),
            None => (text, 0),
        };
        let (neg, mantissa) = match mantissa.strip_prefix('-') {
            Some(m) => (true, m),
            None => (false, mantissa.strip_prefix('+').unwrap_or(mantissa)),
        };
        let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        if int.is_empty() && frac.is_empty() {
            return None;
        }
        if !int.bytes().chain(frac.bytes()).all(|b| b.is_ascii_digit()) {
            return None;
        }
        let digits: BigInt = format!("{int}{frac}0").parse::<BigInt>().ok()? / 10;
        let scale = exp - frac.len() as i32;
        if scale.unsigned_abs() > 400 {
            return None;
        }
        let ten = BigInt::from(10).pow(scale.unsigned_abs());
        let (n, d) = if scale >= 0 {
            (digits * ten, BigInt::one())
        } else {
            (digits, ten)
        };
        Some(Rat::from_big(if neg { -n } else { n }, d))
    }

    /// Whether this is zero.
    pub fn is_zero(&self) -> bool {
        matches!(self.0, Repr::Small(0, _))
    }

    /// Whether this is one.
    pub fn is_one(&self) -> bool {
        matches!(self.0, Repr::Small(1, 1))
    }

    /// Whether this is negative.
    pub fn is_negative(&self) -> bool {
        match &self.0 {
            Repr::Small(n, _) => *n < 0,
            Repr::Big(b) => b.0.is_negative(),
        }
    }

    /// Whether this is an integer.
    pub fn is_integer(&self) -> bool {
        match &self.0 {
            Repr::Small(_, d) => *d == 1,
            Repr::Big(b) => b.1.is_one(),
        }
    }

    /// The value as an `i64` if it is an integer that fits.
    pub fn to_i64(&self) -> Option<i64> {
        match &self.0 {
            Repr::Small(n, 1) => i64::try_from(*n).ok(),
            _ => None,
        }
    }

    /// Nearest `f64` (correctly rounded for small values, close for big ones).
    pub fn to_f64(&self) -> f64 {
        match &self.0 {
            Repr::Small(n, 1) => *n as f64,
            Repr::Small(n, d) if n.unsigned_abs() < 1 << 53 && *d < 1 << 53 => {
                *n as f64 / *d as f64
            }
            Repr::Small(n, d) => {
                Rat(Repr::Big(Box::new((BigInt::from(*n), BigInt::from(*d))))).to_f64()
            }
            Repr::Big(b) => {
                // Shift both into f64's range; only bits far below the 53 significant ones
                // go. A denominator shifted to zero is an overflow (inf), as it should be.
                let cut = b.0.bits().max(b.1.bits()).saturating_sub(1000);
                let (n, d) = (&b.0 >> cut, &b.1 >> cut);
                n.to_f64().unwrap_or(f64::NAN) / d.to_f64().unwrap_or(f64::NAN)
            }
        }
    }

    /// Absolute value.
    pub fn abs(&self) -> Rat {
        if self.is_negative() {
            -self
        } else {
            self.clone()
        }
    }

    /// Multiplicative inverse; `None` for zero.
    pub fn recip(&self) -> Option<Rat> {
        if self.is_zero() {
            return None;
        }
        Some(match &self.0 {
            Repr::Small(n, d) => Rat::from_i128(*d, *n),
            Repr::Big(b) => Rat::from_big(b.1.clone(), b.0.clone()),
        })
    }

    /// `self ^ e` for an integer exponent; `None` for `0 ^ negative`.
    pub fn pow(&self, e: i32) -> Option<Rat> {
        let base = if e < 0 { self.recip()? } else { self.clone() };
        let mut acc = Rat::ONE;
        for _ in 0..e.unsigned_abs() {
            acc = &acc * &base;
        }
        Some(acc)
    }

    /// The bits of the larger of numerator and denominator (their size, not the value's).
    pub fn bits(&self) -> u64 {
        match &self.0 {
            Repr::Small(n, d) => {
                u64::from(128 - n.unsigned_abs().max(d.unsigned_abs()).leading_zeros())
            }
            Repr::Big(b) => b.0.bits().max(b.1.bits()),
        }
    }

    /// Numerator and denominator as text (for printing big values).
    pub fn parts_string(&self) -> (String, String) {
        match &self.0 {
            Repr::Small(n, d) => (n.to_string(), d.to_string()),
            Repr::Big(b) => (b.0.to_string(), b.1.to_string()),
        }
    }
}

impl Default for Rat {
    fn default() -> Self {
        Rat::ZERO
    }
}

impl std::ops::Add for &Rat {
    type Output = Rat;
    fn add(self, o: &Rat) -> Rat {
        if let (Repr::Small(a, b), Repr::Small(c, d)) = (&self.0, &o.0) {
            if b == d {
                if let Some(n) = a.checked_add(*c) {
                    return if *b == 1 {
                        Rat(Repr::Small(n, 1))
                    } else {
                        Rat::from_i128(n, *b)
                    };
                }
            } else if let (Some(ad), Some(cb), Some(bd)) =
                (a.checked_mul(*d), c.checked_mul(*b), b.checked_mul(*d))
            {
                if let Some(n) = ad.checked_add(cb) {
                    return Rat::from_i128(n, bd);
                }
            }
        }
        let ((a, b), (c, d)) = (self.big_parts(), o.big_parts());
        Rat::from_big(&a * &d + &c * &b, b * d)
    }
}

impl std::ops::Sub for &Rat {
    type Output = Rat;
    fn sub(self, o: &Rat) -> Rat {
        self + &(-o)
    }
}

impl std::ops::Mul for &Rat {
    type Output = Rat;
    fn mul(self, o: &Rat) -> Rat {
        if let (Repr::Small(a, b), Repr::Small(c, d)) = (&self.0, &o.0) {
            if *b == 1 && *d == 1 {
                if let Some(p) = a.checked_mul(*c) {
                    return Rat(Repr::Small(p, 1));
                }
            }
            match (*a, *b, *c, *d) {
                (1, 1, ..) => return o.clone(),
                (_, _, 1, 1) => return self.clone(),
                (-1, 1, ..) => return -o,
                (_, _, -1, 1) => return -self,
                _ => {}
            }
            // Cross-cancel first so that the products stay small.
            let (g1, g2) = (a.gcd(d).max(1), c.gcd(b).max(1));
            let (a, d, c, b) = (a / g1, d / g1, c / g2, b / g2);
            if let (Some(n), Some(m)) = (a.checked_mul(c), b.checked_mul(d)) {
                return Rat(Repr::Small(n, m));
            }
        }
        let ((a, b), (c, d)) = (self.big_parts(), o.big_parts());
        Rat::from_big(a * c, b * d)
    }
}

impl std::ops::Neg for &Rat {
    type Output = Rat;
    fn neg(self) -> Rat {
        match &self.0 {
            Repr::Small(n, d) => match n.checked_neg() {
                Some(m) => Rat(Repr::Small(m, *d)),
                None => Rat::from_big(-BigInt::from(*n), BigInt::from(*d)),
            },
            Repr::Big(b) => Rat::from_big(-b.0.clone(), b.1.clone()),
        }
    }
}

impl std::ops::Neg for Rat {
    type Output = Rat;
    fn neg(self) -> Rat {
        -&self
    }
}

impl PartialOrd for Rat {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Rat {
    fn cmp(&self, other: &Self) -> Ordering {
        let d = self - other;
        if d.is_zero() {
            Ordering::Equal
        } else if d.is_negative() {
            Ordering::Less
        } else {
            Ordering::Greater
        }
    }
}

impl fmt::Display for Rat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (n, d) = self.parts_string();
        if d == "1" {
            write!(f, "{n}")
        } else {
            write!(f, "{n}/{d}")
        }
    }
}

impl fmt::Debug for Rat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl Zero for Rat {
    fn zero() -> Self {
        Rat::ZERO
    }
    fn is_zero(&self) -> bool {
        Rat::is_zero(self)
    }
}

impl std::ops::Add for Rat {
    type Output = Rat;
    fn add(self, o: Rat) -> Rat {
        &self + &o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_are_exact() {
        assert_eq!(Rat::parse_decimal("0.4318"), Rat::new(2159, 5000));
        assert_eq!(Rat::parse_decimal("9.81"), Rat::new(981, 100));
        assert_eq!(Rat::parse_decimal("1e-3"), Rat::new(1, 1000));
        assert_eq!(Rat::parse_decimal("2.5E+2"), Some(Rat::int(250)));
        assert_eq!(Rat::parse_decimal("-.5"), Rat::new(-1, 2));
        assert_eq!(Rat::parse_decimal("1.2.3"), None);
        assert_eq!(Rat::parse_decimal(""), None);
    }

    #[test]
    fn overflow_goes_big_and_back() {
        let x = Rat::parse_decimal("0.4318").unwrap();
        let mut p = Rat::ONE;
        for _ in 0..12 {
            p = &p * &x;
        }
        assert!(matches!(p.0, Repr::Big(_)));
        let mut back = p.clone();
        for _ in 0..12 {
            back = &back * &x.recip().unwrap();
        }
        assert_eq!(back, Rat::ONE);
        // The correctly rounded value (Python: float(Fraction(2159, 5000) ** 12)); powi is off by an ulp.
        assert_eq!(p.to_f64(), 4.201377022915556e-05);
        assert_eq!(&(&p + &Rat::ONE) - &p, Rat::ONE);
        assert_eq!(p.bits(), BigInt::from(5000).pow(12).bits());
        assert_eq!((Rat::new(-3, 4).unwrap().bits(), Rat::ZERO.bits()), (3, 1));
    }
}

//! `L` values of f64 evaluated together: the number type of the batched programs.
//!
//! [`Lanes<L>`] is an array of `L` f64 with the arithmetic of one f64 applied lane by lane:
//! each lane of `a * b` is the f64 product of the lanes, so a program evaluated over
//! `Lanes<L>` gives in lane `k` exactly (bit for bit) what the same program gives over f64
//! for the inputs of lane `k`. Every operation is a loop over `L` that the compiler turns
//! into packed instructions (two lanes per SSE2 instruction on the default x86-64 target,
//! four with AVX); nothing here branches per lane except the rare slow paths of the
//! transcendental functions.
//!
//! Generated code mixes `Lanes<L>` with plain f64 (literals, the model's parameters and what
//! is computed from them alone): the operators take either on either side, and
//! [`Lanes::from`] lifts an f64 (and is the identity on `Lanes`), which is how the generated
//! code calls a function on a value of either type.

use std::ops::{Add, Div, Index, IndexMut, Mul, Neg, Sub};

/// `L` f64 values, each lane computed as one f64 (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const L: usize>(pub [f64; L]);

impl<const L: usize> Lanes<L> {
    /// Every lane zero.
    pub const ZERO: Self = Self([0.0; L]);

    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self([v; L])
    }

    /// Lane `k` is `f(k)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f))
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut out = self.0;
        for x in &mut out {
            *x = f(*x);
        }
        Self(out)
    }

    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = self.0;
        for (x, y) in out.iter_mut().zip(other.0) {
            *x = f(*x, y);
        }
        Self(out)
    }

    /// Square root of each lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    /// Sine and cosine of each lane, as [`crate::trig::sin_cos`] computes them (one
    /// vectorized evaluation of all lanes).
    #[inline(always)]
    pub fn sin_cos(self) -> (Self, Self) {
        let (s, c) = crate::trig::sin_cos_array(self.0);
        (Self(s), Self(c))
    }

    /// Sine of each lane ([`Lanes::sin_cos`]'s).
    #[inline(always)]
    pub fn sin(self) -> Self {
        self.sin_cos().0
    }

    /// Cosine of each lane ([`Lanes::sin_cos`]'s).
    #[inline(always)]
    pub fn cos(self) -> Self {
        self.sin_cos().1
    }

    /// Tangent of each lane (libm's, as f64's `tan`).
    #[inline(always)]
    pub fn tan(self) -> Self {
        self.map(f64::tan)
    }

    /// Each lane to the power of the matching lane of `e` (libm's `pow`).
    #[inline(always)]
    pub fn powf(self, e: impl Into<Self>) -> Self {
        self.zip(e.into(), f64::powf)
    }

    /// MATLAB's `sign` of each lane, as [`crate::sign`] (sign(0) = 0, NaN stays NaN).
    #[inline(always)]
    pub fn sign(self) -> Self {
        self.map(crate::sign)
    }
}

impl<const L: usize> Default for Lanes<L> {
    fn default() -> Self {
        Self::ZERO
    }
}

impl<const L: usize> From<f64> for Lanes<L> {
    #[inline(always)]
    fn from(v: f64) -> Self {
        Self::splat(v)
    }
}

impl<const L: usize> From<[f64; L]> for Lanes<L> {
    #[inline(always)]
    fn from(v: [f64; L]) -> Self {
        Self(v)
    }
}

impl<const L: usize> Index<usize> for Lanes<L> {
    type Output = f64;
    #[inline(always)]
    fn index(&self, k: usize) -> &f64 {
        &self.0[k]
    }
}

impl<const L: usize> IndexMut<usize> for Lanes<L> {
    #[inline(always)]
    fn index_mut(&mut self, k: usize) -> &mut f64 {
        &mut self.0[k]
    }
}

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
}

/// `Lanes op Lanes`, `Lanes op f64` and `f64 op Lanes`, lane by lane.
macro_rules! binary {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const L: usize> $trait for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                self.zip(rhs, |a, b| a $op b)
            }
        }
        impl<const L: usize> $trait<f64> for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: f64) -> Self {
                self.map(|a| a $op rhs)
            }
        }
        impl<const L: usize> $trait<Lanes<L>> for f64 {
            type Output = Lanes<L>;
            #[inline(always)]
            fn $method(self, rhs: Lanes<L>) -> Lanes<L> {
                rhs.map(|b| self $op b)
            }
        }
    };
}

binary!(Add, add, +);
binary!(Sub, sub, -);
binary!(Mul, mul, *);
binary!(Div, div, /);

/// Packs `L` vectors of `N` values into `N` lanes: `out[i][k] = v[k][i]`.
#[inline]
pub fn pack<const N: usize, const L: usize>(v: &[nalgebra::SVector<f64, N>; L]) -> [Lanes<L>; N] {
    std::array::from_fn(|i| Lanes::from_fn(|k| v[k][i]))
}

/// Unpacks `N` lanes into `L` vectors: `out[k][i] = v[i][k]` (the inverse of [`pack`]).
#[inline]
pub fn unpack<const N: usize, const L: usize>(v: &[Lanes<L>; N]) -> [nalgebra::SVector<f64, N>; L] {
    std::array::from_fn(|k| nalgebra::SVector::from_fn(|i, _| v[i][k]))
}

/// Lane `k` of `N` lanes as a vector.
#[inline]
pub fn lane<const N: usize, const L: usize>(
    v: &[Lanes<L>; N],
    k: usize,
) -> nalgebra::SVector<f64, N> {
    nalgebra::SVector::from_fn(|i, _| v[i][k])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_lane_is_the_f64_operation() {
        let a = Lanes([1.5, -2.25, 3.0, 1e-300]);
        let b = Lanes([0.1, 7.0, -0.3, 1e300]);
        for k in 0..4 {
            assert_eq!((a + b)[k], a[k] + b[k]);
            assert_eq!((a - b)[k], a[k] - b[k]);
            assert_eq!((a * b)[k], a[k] * b[k]);
            assert_eq!((a / b)[k], a[k] / b[k]);
            assert_eq!((2.5 * a)[k], 2.5 * a[k]);
            assert_eq!((a / 3.0)[k], a[k] / 3.0);
            assert_eq!((1.0 - a)[k], 1.0 - a[k]);
            assert_eq!((-a)[k], -a[k]);
            assert_eq!(a.sign()[k], crate::sign(a[k]));
            assert_eq!(a.powf(b)[k], a[k].powf(b[k]));
        }
        assert_eq!(Lanes::<4>::from(2.0), Lanes([2.0; 4]));
    }

    #[test]
    fn pack_and_unpack_are_inverse() {
        let v = [
            nalgebra::Vector2::new(1.0, 2.0),
            nalgebra::Vector2::new(3.0, 4.0),
            nalgebra::Vector2::new(5.0, 6.0),
        ];
        let p = pack(&v);
        assert_eq!(p[0], Lanes([1.0, 3.0, 5.0]));
        assert_eq!(p[1], Lanes([2.0, 4.0, 6.0]));
        assert_eq!(unpack(&p), v);
        assert_eq!(lane(&p, 2), v[2]);
    }
}

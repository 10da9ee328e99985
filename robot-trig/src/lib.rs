//! Sine and cosine together, for one angle or for an array of them in one vectorized pass.
//!
//! The generated dynamics of a small arm spend most of their time in `f64::sin_cos` (two libm
//! calls per joint). [`sin_cos_array`] evaluates all the joint angles at once with the same
//! straight-line operations on every lane, which LLVM turns into packed SSE2 arithmetic
//! (`mulpd`, `addpd`, ... at the default x86-64 target, no `target-cpu` flag needed), and
//! [`sin_cos`] is the same computation for one angle. Every lane of the array form equals
//! the scalar function bit for bit, so the generated code, the JIT (through a wrapper) and
//! the tape interpreter can use either and agree exactly.
//!
//! # Algorithm
//!
//! For `|x| <` [`FAST_BOUND`] `= 1.6e6` (the fast path):
//!
//! 1. **Quadrant.** `k = round(x 2/pi)` with the `1.5 * 2^52` trick: `t = x (2/pi) + 1.5 * 2^52`
//!    holds the integer `k` in its low mantissa bits (two's complement for negative `k`),
//!    `t - 1.5 * 2^52` is `k` as an `f64`, and `t`'s two low bits are `k mod 4`. `|k| < 2^20`.
//! 2. **Reduction** (Cody and Waite): `r + r_lo = x - k pi/2` with `pi/2 = P1 + P2 + P3 + P4`,
//!    where `P1`, `P2`, `P3` are `pi/2` and its rests truncated to multiples of `2^-32`, `2^-65`,
//!    `2^-98` (31, 32 and 28 significant bits, so each `k Pi` is exact for `|k| < 2^20`) and `P4`
//!    is the rest rounded (`pi/2` to about `2^-160`). `a = x - k P1` is exact (its terms are
//!    multiples of `min(ulp x, 2^-32)` and `|a| < 1`); so is `s1 = a - k P2` when `|s1| < 2^-12`
//!    (multiples of `2^-65`), and otherwise `|a| > |k P2|` (`|k P2| < 2^-13.9`) and Fast2Sum's
//!    `(a - s1) - k P2` is its exact error; the same holds for `r = s1 - k P3` with `2^-45` and
//!    `2^-98`. The two errors and `k P4` make `r_lo`. The closest a double below the bound comes to
//!    a multiple of `pi/2` is `|r| = 2^-60.5` (`x = 45.553...`, `k = 29`; every `k < 2^20` checked
//!    exactly by `tools/trig_fit.py`), while `r + r_lo` is accurate to about `2^-136` absolute: the
//!    cancellation near the multiples of `pi/2` costs nothing.
//! 3. **Kernels** on `|r| <= pi/4 (+ 2^-32)`, `z = r^2`: `sin r = r - r z S(z)` and
//!    `cos r = 1 - z/2 + z^2 C(z)`, `S` and `C` of degree 5: weighted minimax fits computed for
//!    this module (`tools/trig_fit.py` derives every constant here again, with mpmath), with the
//!    coefficients as the doubles below (relative error `2^-57.9` for sin, `2^-63.9` for cos),
//!    evaluated in Estrin's scheme (pairs, then `z^2` and `z^4`) for a short dependency chain.
//!    `r_lo` enters to first order, `- r_lo cos r` and `- r r_lo`. For cos near `|r| = pi/4`,
//!    `1 - z/2` would lose bits (the rounding of `z` alone is a quarter of the result's ulp, and
//!    `1 - z/2` is rounded again before the rest is added): `r^2/2 = h + h_lo` with `h = rh^2/2`
//!    exact (`rh`: `r`'s upper 26 bits, Veltkamp's split) and `h_lo` below `2^-26 h`, and
//!    `1 - h = w + w_lo` exactly (`w = 1 - h`, `w_lo = (1 - w) - h`), so cos's only rounding of
//!    size is its last addition.
//! 4. **Quadrant selection** without branches: `sin x` is `sin r`, `cos r`, `-sin r`, `-cos r` for
//!    `k mod 4 = 0, 1, 2, 3` and `cos x` is `cos r`, `-sin r`, `-cos r`, `sin r`: an exchange of
//!    the bit patterns masked by `k`'s bit 0 and a sign bit each, `k`'s bit 1 for sin, bit 1 xor
//!    bit 0 for cos. The signs of zero come out of the arithmetic (`r_lo` is carried negated, so
//!    that `sin(-0.0) = -0.0 - (-0.0 * S + 0.0) = -0.0`), not of a select, which would keep LLVM
//!    from vectorizing two lanes.
//!
//! At or beyond the bound, and for infinities and NaN, the result is std's `f64::sin` and
//! `f64::cos` (libm): there `k P1` would no longer be exact. [`sin_cos_array`] computes every
//! lane on the fast path first, then makes one check whether any lane needs the fallback
//! and recomputes only those lanes; [`sin_cos`] is the array form of one lane, so the two
//! agree on every input. Arguments that large are rare for joint angles (1.6e6 rad is a
//! quarter of a million turns), and there the libm call is the slow part anyway.
//!
//! # Accuracy
//!
//! Within 1 ulp of glibc's `sin` and `cos` (std's `f64::sin`, `f64::cos`) for every `f64`,
//! for sine and cosine separately, and equal to them on the fallback. By the analysis above
//! the fast path's error is the last rounding (0.5 ulp) plus, for the sin kernel, the
//! roundings of its `r^3` term, up to a ninth of the result: about 0.3 ulp more at most
//! (0.74 ulp the largest measured on 40,000 arguments against a 200-bit reference), and for
//! the cos kernel a few hundredths (0.56 ulp); glibc's own error is below 1 ulp, so the two
//! results, both doubles, are less than 2 ulp and so at most 1 ulp apart. `tests/trig.rs`
//! checks ten million arguments (the doubles nearest `k pi/2` and `k pi/4` for `k` up to
//! `10^6` and their neighbours among them): the largest difference is 1 ulp, for about 1.8%
//! of arguments spread over a few turns (mostly from the sin kernel near `|r| = pi/4`), none
//! on the subnormals and for `|x| <= 1e-3`; on the fallback the results are libm's own.
//!
//! # Why
//!
//! Two scalar libm calls per angle cost more than the rest of a 2R arm's inverse dynamics.
//! This path has no table, no call and no branch but the one check; it computes sin and cos
//! from one reduction, and two lanes share each SSE2 instruction (`benches/trig.rs`: two
//! angles in well under the time of two `f64::sin_cos`). Rust does not contract `a * b + c`
//! into an FMA and this module writes none, so the fast path's results do not depend on the
//! CPU: the same bits on every x86-64, scalar or vector.

/// Fast-path bound on `|x|`: below it `|k| = |round(x 2/pi)| < 2^20`, so `k * P1` (31 bits
/// times 20 bits) is exact. At or above it, and for infinities and NaN, [`sin_cos`] and
/// [`sin_cos_array`] return std's `f64::sin` and `f64::cos`.
pub const FAST_BOUND: f64 = 1.6e6;

/// `1.5 * 2^52`: adding it rounds a value of magnitude below `2^51` to an integer, which then
/// sits in the low mantissa bits.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// `2/pi`, rounded (only the choice of `k` depends on it, the reduction does not).
const FRAC_2_PI: f64 = core::f64::consts::FRAC_2_PI;
/// `pi/2 = P1 + P2 + P3 + P4`: `P1` = `0x1.921fb544p+0` (`pi/2` truncated to a multiple of
/// `2^-32`: 31 significant bits).
const P1: f64 = 1.5707963267341256;
/// `0x1.0b4611a6p-34`: the rest truncated to a multiple of `2^-65` (32 bits).
const P2: f64 = 6.077100506303966e-11;
/// `0x1.3198a2ep-69`: the rest truncated to a multiple of `2^-98` (28 bits).
const P3: f64 = 2.0222662487111665e-21;
/// `0x1.b839a252049c1p-104`: the rest, rounded (`pi/2` to about `2^-160`).
const P4: f64 = 8.4784276603689e-32;
/// Veltkamp's splitting constant `2^27 + 1`.
const SPLIT: f64 = 134_217_729.0;
/// The sign bit of an `f64`.
const SIGN: u64 = 1 << 63;

/// `sin r = r - r z S(z)`: `S(z) = S[0] + S[1] z + ... + S[5] z^5`, a weighted minimax fit
/// on `z <= (pi/4 + 2^-30)^2`, the coefficients rounded to doubles one at a time (lowest
/// first, the others refitted). Relative error `2^-57.9`.
const S: [f64; 6] = [
    0.1666666666666663,      // 0x1.5555555555548p-3
    -0.008333333333321842,   // -0x1.111111110f731p-7
    0.0001984126982936123,   // 0x1.a01a019be95fcp-13
    -2.7557313539858666e-6,  // -0x1.71de355578d31p-19
    2.505073466037736e-8,    // 0x1.ae5e4bd2098bdp-26
    -1.5895452487187603e-10, // -0x1.5d8b713f56d56p-33
];

/// `cos r = 1 - z/2 + z^2 C(z)`, fitted as [`S`]. Relative error `2^-63.9`.
const C: [f64; 6] = [
    0.041666666666666595,    // 0x1.555555555554bp-5
    -0.0013888888888873342,  // -0x1.6c16c16c15015p-10
    2.480158728900209e-5,    // 0x1.a01a019c8f257p-16
    -2.7557314217045674e-7,  // -0x1.27e4f7f191992p-22
    2.087570539751561e-9,    // 0x1.1ee9dbcf539bbp-29
    -1.1358749345366593e-11, // -0x1.8fa684c57c0e2p-37
];

/// Whether `x` takes the fallback (libm): `|x| >= FAST_BOUND`, infinite or NaN.
// `!(a < b)` on purpose: true for NaN too, in one unordered compare (`cmpnltpd`), where
// `a >= b || a.is_nan()` takes two and an `or`.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
#[inline(always)]
fn needs_fallback(x: f64) -> bool {
    !(x.abs() < FAST_BOUND)
}

/// The fast path for one lane: straight-line, no branch, no call (only meaningful when
/// `!needs_fallback(x)`; other inputs give garbage, never a panic).
#[inline(always)]
fn kernel(x: f64) -> (f64, f64) {
    // k = round(x 2/pi); t's low bits hold k in two's complement.
    let t = x * FRAC_2_PI + ROUND;
    let k = t - ROUND;
    let q = t.to_bits();

    // r + r_lo = x - k pi/2 (see the module's doc for why each step is exact).
    let a = x - k * P1;
    let b = k * P2;
    let s1 = a - b;
    let e1 = (a - s1) - b;
    let c = k * P3;
    let r = s1 - c;
    let e2 = (s1 - r) - c;
    // The tail with its sign flipped, t_lo = -r_lo: with it the sums below keep the sign
    // of a zero (sin(-0.0) = -0.0) without a select, which would stop LLVM's SLP vectorizer.
    let t_lo = k * P4 - (e1 + e2);

    let z = r * r;
    let z2 = z * z;
    let z4 = z2 * z2;

    // S(z) and C(z) in Estrin's scheme: pairs, then z^2 and z^4.
    let sp = (S[0] + S[1] * z) + (z2 * (S[2] + S[3] * z) + z4 * (S[4] + S[5] * z));
    let cp = (C[0] + C[1] * z) + (z2 * (C[2] + C[3] * z) + z4 * (C[4] + C[5] * z));

    // r^2/2 = h + h_lo: r = rh + rl with rh of 26 bits (Veltkamp's split), so h = rh^2/2 is
    // exact and h_lo = rl (r + rh)/2 is below 2^-26 h. Then 1 - h = w + w_lo exactly.
    let p = r * SPLIT;
    let rh = p - (p - r);
    let rl = r - rh;
    let h = 0.5 * (rh * rh);
    let h_lo = 0.5 * (rl * (r + rh));
    let w = 1.0 - h;
    let w_lo = (1.0 - w) - h;

    // sin(r + r_lo) = r - (r z S - r_lo cos r), cos r ~ w to first order in r_lo.
    let sin_r = r - ((r * z) * sp + t_lo * w);
    // cos(r + r_lo) = w + (w_lo - h_lo + z^2 C - r r_lo).
    let cos_r = w + (w_lo + (z2 * cp + (r * t_lo - h_lo)));

    // Quadrant: swap on k's bit 0; sin's sign is k's bit 1, cos's is bit 1 xor bit 0.
    let (sb, cb) = (sin_r.to_bits(), cos_r.to_bits());
    let swap = (sb ^ cb) & (q & 1).wrapping_neg();
    let sin_sign = (q << 62) & SIGN;
    let cos_sign = sin_sign ^ (q << 63);
    let sin_bits = sb ^ swap ^ sin_sign;
    let cos_bits = cb ^ swap ^ cos_sign;
    (f64::from_bits(sin_bits), f64::from_bits(cos_bits))
}

/// Recompute the lanes that need the fallback.
#[cold]
#[inline(never)]
fn fallback_lanes<const L: usize>(x: &[f64; L], sin: &mut [f64; L], cos: &mut [f64; L]) {
    for i in 0..L {
        if needs_fallback(x[i]) {
            (sin[i], cos[i]) = (x[i].sin(), x[i].cos());
        }
    }
}

/// `(sin x, cos x)`, within 1 ulp of std's `f64::sin` and `f64::cos` (libm) for every `x`
/// (equal to them for `|x| >= FAST_BOUND`, infinities and NaN); `sin(-0.0) = -0.0`. Bit for
/// bit the same as every lane of [`sin_cos_array`]. See the module's documentation.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // The one-lane array: the same kernel, the same check, the same fallback.
    let ([sin], [cos]) = sin_cos_array([x]);
    (sin, cos)
}

/// `(sin x[i], cos x[i])` for every lane, each equal to [`sin_cos`]`(x[i])` bit for bit.
///
/// All lanes go through the fast path's straight-line code together (LLVM vectorizes the
/// loop: two lanes per SSE2 instruction); then one check whether any lane is at or beyond
/// [`FAST_BOUND`], infinite or NaN, and only those lanes are recomputed with libm.
#[inline]
pub fn sin_cos_array<const L: usize>(x: [f64; L]) -> ([f64; L], [f64; L]) {
    let mut sin = [0.0; L];
    let mut cos = [0.0; L];
    // An even count of lanes in the loop, the odd last one alone: LLVM vectorizes a loop with
    // a small constant trip count only if its vector width (2) divides it.
    let even = L - L % 2;
    for i in 0..even {
        (sin[i], cos[i]) = kernel(x[i]);
    }
    if even < L {
        (sin[L - 1], cos[L - 1]) = kernel(x[L - 1]);
    }
    let mut slow = false;
    for i in 0..L {
        slow |= needs_fallback(x[i]);
    }
    if slow {
        fallback_lanes(&x, &mut sin, &mut cos);
    }
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `P1`, `P2`, `P3` are multiples of `2^-32`, `2^-65`, `2^-98` with at most 33
    /// significant bits, so that `k * Pi` is exact for `|k| < 2^20`.
    #[test]
    fn pieces_of_pi_over_2() {
        for (p, lsb) in [(P1, -32), (P2, -65), (P3, -98)] {
            let m = p * 2f64.powi(-lsb);
            assert_eq!(m, m.trunc(), "{p:e} is not a multiple of 2^{lsb}");
            assert!(m < 2f64.powi(33));
        }
        assert_eq!(P1 + P2, core::f64::consts::FRAC_PI_2);
        // The largest k below the bound.
        assert!((FAST_BOUND * FRAC_2_PI).round() < 2f64.powi(20));
    }
}

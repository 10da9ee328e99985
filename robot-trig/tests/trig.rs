//! `trig::sin_cos` against libm (std's `f64::sin`, `f64::cos`) on ten million arguments:
//! at most 1 ulp apart for sine and cosine separately, libm's signed zeros and NaNs kept, and
//! `sin_cos_array::<2>`, `<4>`, `<8>` (and `<3>`, `<7>`) equal to the scalar bit for bit.
//! Each set of arguments is a test of its own (they run in parallel) and prints its maximum
//! and its count of 1-ulp differences:
//!
//! ```text
//! cargo test -p robot-trig --test trig -- --nocapture            # dev profile: ~10 s
//! cargo test -p robot-trig --test trig --release -- --nocapture  # vectorized: ~1.5 s
//! ```
//!
//! The dev profile (opt-level 0 for this crate) runs every lane as scalar code; the release
//! build is where LLVM vectorizes the arrays (packed SSE2), so the bit-for-bit comparison
//! of the lanes with the scalar means most there. `benches/trig.rs` checks it too, before
//! it measures.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use robot_trig::{FAST_BOUND, sin_cos, sin_cos_array};

/// SplitMix64: seeded, reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    fn sign(&mut self, x: f64) -> f64 {
        if self.next() & 1 == 0 { x } else { -x }
    }
}

/// The distance of two finite doubles in units in the last place (the number of doubles
/// from one to the other; +0 and -0 are the same point).
fn ulps(a: f64, b: f64) -> u64 {
    fn key(x: f64) -> i128 {
        let bits = x.to_bits();
        let magnitude = (bits & !(1 << 63)) as i128;
        if bits >> 63 == 1 {
            -magnitude
        } else {
            magnitude
        }
    }
    (key(a) - key(b)).unsigned_abs() as u64
}

/// The `n`-th double after `x` (before it for negative `n`), for finite positive `x`.
fn step(x: f64, n: i64) -> f64 {
    f64::from_bits(x.to_bits().wrapping_add_signed(n))
}

/// The double nearest `k c` for `c = hi + lo` (`lo` the rounding error of `hi`): the exact
/// `k hi` (an FMA gives its rounding error) plus `k lo`, rounded once.
fn nearest_multiple(k: f64, hi: f64, lo: f64) -> f64 {
    let p = k * hi;
    let e = k.mul_add(hi, -p);
    p + (e + k * lo)
}

/// `pi/2 - FRAC_PI_2` and `pi/4 - FRAC_PI_4`, rounded.
const PI_2_LO: f64 = 6.123233995736766e-17;
const PI_4_LO: f64 = 3.061616997868383e-17;

#[derive(Default)]
struct Report {
    n: u64,
    max_sin: u64,
    max_cos: u64,
    one_sin: u64,
    one_cos: u64,
    /// An argument with the largest difference, for sin and for cos.
    worst: (f64, f64),
}

impl Report {
    /// One argument against libm.
    fn scalar(&mut self, x: f64) -> (f64, f64) {
        let (s, c) = sin_cos(x);
        let (ls, lc) = (x.sin(), x.cos());
        for (ours, libm, max, one, worst) in [
            (
                s,
                ls,
                &mut self.max_sin,
                &mut self.one_sin,
                &mut self.worst.0,
            ),
            (
                c,
                lc,
                &mut self.max_cos,
                &mut self.one_cos,
                &mut self.worst.1,
            ),
        ] {
            if libm.is_nan() {
                assert!(ours.is_nan(), "x = {x:e}: libm NaN, ours {ours:e}");
                continue;
            }
            if libm == 0.0 {
                assert_eq!(
                    ours.to_bits(),
                    libm.to_bits(),
                    "x = {x:e}: the sign of zero"
                );
            }
            let d = ulps(ours, libm);
            if d == 1 {
                *one += 1;
            }
            if d > *max {
                *max = d;
                *worst = x;
            }
        }
        self.n += 1;
        (s, c)
    }

    /// Eight arguments: each against libm, and the arrays of 8, 4, 2, 7 and 3 against the
    /// scalar.
    fn chunk(&mut self, x: [f64; 8]) {
        let scalar = x.map(|x| self.scalar(x));
        let same = |lane: usize, (s, c): (f64, f64), l: usize| {
            let (es, ec) = scalar[lane];
            assert!(
                s.to_bits() == es.to_bits() && c.to_bits() == ec.to_bits(),
                "sin_cos_array::<{l}> lane of x = {:e}: ({s:e}, {c:e}) != ({es:e}, {ec:e})",
                x[lane]
            );
        };
        let (s8, c8) = sin_cos_array(x);
        for i in 0..8 {
            same(i, (s8[i], c8[i]), 8);
        }
        for h in 0..2 {
            let (s4, c4) = sin_cos_array::<4>(x[4 * h..4 * h + 4].try_into().unwrap());
            for i in 0..4 {
                same(4 * h + i, (s4[i], c4[i]), 4);
            }
        }
        for q in 0..4 {
            let (s2, c2) = sin_cos_array([x[2 * q], x[2 * q + 1]]);
            for i in 0..2 {
                same(2 * q + i, (s2[i], c2[i]), 2);
            }
        }
        // Odd lengths: pairs and a last lane alone (the Panda has 7 joints).
        let (s7, c7) = sin_cos_array::<7>(x[..7].try_into().unwrap());
        for i in 0..7 {
            same(i, (s7[i], c7[i]), 7);
        }
        let (s3, c3) = sin_cos_array::<3>(x[5..].try_into().unwrap());
        for i in 0..3 {
            same(5 + i, (s3[i], c3[i]), 3);
        }
    }

    fn all(&mut self, xs: impl IntoIterator<Item = f64>) {
        let mut buf = [0.0; 8];
        let mut len = 0;
        for x in xs {
            buf[len] = x;
            len += 1;
            if len == 8 {
                self.chunk(buf);
                len = 0;
            }
        }
        if len > 0 {
            // Pad with the first argument of the chunk.
            for i in len..8 {
                buf[i] = buf[0];
            }
            let n = self.n;
            self.chunk(buf);
            self.n = n + len as u64;
        }
    }

    fn finish(&self, name: &str) {
        println!(
            "trig {name}: {} arguments; sin: max {} ulp, {} at 1 ulp; cos: max {} ulp, {} at 1 ulp",
            self.n, self.max_sin, self.one_sin, self.max_cos, self.one_cos
        );
        assert!(
            self.max_sin <= 1 && self.max_cos <= 1,
            "{name}: {} ulp for sin at x = {:e}, {} ulp for cos at x = {:e}",
            self.max_sin,
            self.worst.0,
            self.max_cos,
            self.worst.1
        );
    }
}

fn run(name: &str, xs: impl IntoIterator<Item = f64>) -> Report {
    let mut report = Report::default();
    report.all(xs);
    report.finish(name);
    report
}

fn random(seed: u64, n: usize, mut draw: impl FnMut(&mut Rng) -> f64) -> impl Iterator<Item = f64> {
    let mut rng = Rng(seed);
    (0..n).map(move |_| draw(&mut rng))
}

/// 2,000,000 uniform in [-2 pi, 2 pi].
#[test]
fn uniform_two_turns() {
    run(
        "[-2pi, 2pi]",
        random(1, 2_000_000, |r| r.uniform(-2.0 * PI, 2.0 * PI)),
    );
}

/// 1,000,000 uniform in [-1e3, 1e3].
#[test]
fn uniform_thousand() {
    run(
        "[-1e3, 1e3]",
        random(2, 1_000_000, |r| r.uniform(-1e3, 1e3)),
    );
}

/// 500,000 around the fast path's bound (half of them beyond it), and the 129 doubles
/// nearest it on either sign.
#[test]
fn near_the_bound() {
    let around = random(3, 400_000, |r| {
        let x = r.uniform(0.5 * FAST_BOUND, 2.0 * FAST_BOUND);
        r.sign(x)
    });
    let close = random(4, 100_000, |r| {
        let x = FAST_BOUND * (1.0 + r.uniform(-1e-9, 1e-9));
        r.sign(x)
    });
    let next = (-64..=64).flat_map(|n| [step(FAST_BOUND, n), -step(FAST_BOUND, n)]);
    run("near the bound", around.chain(close).chain(next));
}

/// 1,500,000 with log-uniform magnitudes from 1e-300 to 1e300, either sign.
#[test]
fn log_uniform() {
    run(
        "|x| log-uniform in [1e-300, 1e300]",
        random(5, 1_500_000, |r| {
            let x = (r.uniform(-300.0, 300.0) * std::f64::consts::LN_10).exp();
            r.sign(x)
        }),
    );
}

/// 250,000 random subnormals, either sign.
#[test]
fn subnormals() {
    run(
        "subnormals",
        random(6, 250_000, |r| {
            let bits = r.next() & ((1 << 52) - 1) | (r.next() & (1 << 63));
            f64::from_bits(bits.max(1))
        }),
    );
}

/// The doubles nearest k pi/2 for k = 1..=10^6 (either sign) and their neighbours: the
/// cancellation cases of the reduction; 3,000,000 arguments.
#[test]
fn multiples_of_pi_over_2() {
    let mut rng = Rng(7);
    let xs = (1..=1_000_000).flat_map(move |k| {
        let x = rng.sign(nearest_multiple(k as f64, FRAC_PI_2, PI_2_LO));
        [x, step(x, -1), step(x, 1)]
    });
    run("nearest k pi/2, k <= 1e6, and neighbours", xs);
}

/// The doubles nearest k pi/4 for odd k up to 10^6 (the even ones are the multiples of
/// pi/2) and their neighbours: the ends of the kernels' interval; 1,500,000 arguments.
#[test]
fn multiples_of_pi_over_4() {
    let mut rng = Rng(8);
    let xs = (1..=1_000_000).step_by(2).flat_map(move |k| {
        let x = rng.sign(nearest_multiple(k as f64, FRAC_PI_4, PI_4_LO));
        [x, step(x, -1), step(x, 1)]
    });
    run("nearest k pi/4, odd k <= 1e6, and neighbours", xs);
}

/// 250,000 uniform in [-1e-3, 1e-3] (where the kernels' corrections are tiny) and the
/// special values: zeros, infinities, NaNs, the extremes.
#[test]
fn small_and_special() {
    let small = random(9, 250_000, |r| r.uniform(-1e-3, 1e-3));
    let special = [
        0.0,
        -0.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        -f64::NAN,
        f64::from_bits(0x7ff0_0000_0000_0001),
        f64::from_bits(0xfff8_dead_beef_0001),
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        f64::from_bits(1),
        -f64::from_bits(1),
        f64::MAX,
        f64::MIN,
        f64::EPSILON,
        2f64.powi(-26),
        2f64.powi(-27),
        FRAC_PI_4,
        -FRAC_PI_4,
        step(FRAC_PI_4, 1),
        step(FRAC_PI_4, -1),
        FRAC_PI_2,
        PI,
        2.0 * PI,
        1.0,
        -1.0,
        // |x - 29 pi/2| = 2^-60.5: the closest to a multiple of pi/2 below the bound.
        f64::from_bits(0x4046_c6cb_c45d_c8de),
    ];
    run("[-1e-3, 1e-3] and specials", small.chain(special));
}

/// The signed zeros and the NaNs, directly.
#[test]
fn zeros_and_nans() {
    let (s, c) = sin_cos(-0.0);
    assert_eq!((s.to_bits(), c), ((-0.0f64).to_bits(), 1.0));
    let (s, c) = sin_cos(0.0);
    assert_eq!((s.to_bits(), c), (0, 1.0));
    for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
    let (s, c) = sin_cos_array([-0.0, f64::NAN, 0.5, f64::INFINITY]);
    assert_eq!(s[0].to_bits(), (-0.0f64).to_bits());
    assert!(s[1].is_nan() && c[1].is_nan() && s[3].is_nan() && c[3].is_nan());
    assert_eq!((s[2], c[2]), sin_cos(0.5));
}

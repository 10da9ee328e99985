//! Sines and cosines of 1, 2, 4 and 8 angles: std's `f64::sin_cos` per angle (two libm calls)
//! against `trig::sin_cos` per angle and `trig::sin_cos_array` over all of them, in ns per
//! evaluation of the whole set (divide by the count for ns per angle).
//!
//! ```text
//! cargo bench -p robot-trig
//! ```
//!
//! A time is the thread's CPU time (as in benches/bookkeeping.rs): the machine may be loaded,
//! and wall time would then count the time the thread waits for a core. Before measuring, the
//! optimized (vectorized) arrays are checked against the scalar bit for bit.
//!
//! Medians on the 2-core EPYC (Zen 3) dev machine, with other builds running:
//!
//! ```text
//! angles   std f64::sin_cos   trig::sin_cos   trig::sin_cos_array
//! 1        17.0 ns            14.3 ns         13.3 ns
//! 2        29.3 ns            29.3 ns         14.3 ns   (7.1 ns an angle)
//! 4        55.2 ns            55.9 ns         27.9 ns   (7.0)
//! 8        106.5 ns           107.8 ns        52.2 ns   (6.5)
//! ```
//!
//! SSE2 holds two `f64`: 4 and 8 angles are two and four packed chains, so an angle costs
//! about what it costs in a pair.

use std::hint::black_box;

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use robot_trig::{sin_cos, sin_cos_array};

/// The calling thread's CPU time, for criterion.
struct CpuTime;

/// The thread's CPU time, ns.
fn cpu_ns() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec for the call to fill.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    ts.tv_sec as f64 * 1e9 + ts.tv_nsec as f64
}

impl Measurement for CpuTime {
    type Intermediate = f64;
    type Value = f64;

    fn start(&self) -> f64 {
        cpu_ns()
    }

    fn end(&self, start: f64) -> f64 {
        cpu_ns() - start
    }

    fn add(&self, a: &f64, b: &f64) -> f64 {
        a + b
    }

    fn zero(&self) -> f64 {
        0.0
    }

    fn to_f64(&self, value: &f64) -> f64 {
        *value
    }

    fn formatter(&self) -> &dyn ValueFormatter {
        &Nanoseconds
    }
}

/// Values in ns, shown in ns.
struct Nanoseconds;

impl ValueFormatter for Nanoseconds {
    fn scale_values(&self, _typical: f64, _values: &mut [f64]) -> &'static str {
        "ns"
    }

    /// This bench sets no throughput.
    fn scale_throughputs(
        &self,
        _typical: f64,
        _: &Throughput,
        _values: &mut [f64],
    ) -> &'static str {
        "ns"
    }

    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

/// Joint angles of either sign, in and beyond [-pi/4, pi/4] (every quadrant).
const ANGLES: [f64; 8] = [-0.7, 0.3, 1.2, -2.5, 0.9, 3.0, -1.4, 2.2];

fn group<const N: usize>(c: &mut Criterion<CpuTime>) {
    let x: [f64; N] = ANGLES[..N].try_into().unwrap();
    let mut g = c.benchmark_group("sin_cos");
    g.bench_function(BenchmarkId::new("std", N), |b| {
        b.iter(|| black_box(black_box(x).map(f64::sin_cos)))
    });
    g.bench_function(BenchmarkId::new("scalar", N), |b| {
        b.iter(|| black_box(black_box(x).map(sin_cos)))
    });
    g.bench_function(BenchmarkId::new("array", N), |b| {
        b.iter(|| black_box(sin_cos_array(black_box(x))))
    });
    g.finish();
}

/// The optimized arrays against the scalar, bit for bit, on 2^16 arguments in [-8, 8] (the
/// tests' dev-profile build does not vectorize).
fn check_lanes() {
    let mut state = 1u64;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 * (16.0 / (1u64 << 53) as f64) - 8.0
    };
    for _ in 0..1 << 13 {
        let x: [f64; 8] = std::array::from_fn(|_| next());
        let scalar = x.map(sin_cos);
        let lanes = |(s, c): (&[f64], &[f64]), at: usize| {
            for (i, (s, c)) in s.iter().zip(c).enumerate() {
                let (es, ec) = scalar[at + i];
                assert!(
                    s.to_bits() == es.to_bits() && c.to_bits() == ec.to_bits(),
                    "sin_cos_array lane of {} differs from sin_cos",
                    x[at + i]
                );
            }
        };
        let (s, c) = sin_cos_array(x);
        lanes((&s, &c), 0);
        for h in [0, 4] {
            let (s, c) = sin_cos_array::<4>(x[h..h + 4].try_into().unwrap());
            lanes((&s, &c), h);
        }
        for q in [0, 2, 4, 6] {
            let (s, c) = sin_cos_array([x[q], x[q + 1]]);
            lanes((&s, &c), q);
        }
    }
}

fn sin_cos_sets(c: &mut Criterion<CpuTime>) {
    check_lanes();
    group::<1>(c);
    group::<2>(c);
    group::<4>(c);
    group::<8>(c);
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(CpuTime);
    targets = sin_cos_sets
}
criterion_main!(benches);

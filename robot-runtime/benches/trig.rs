//! Sines and cosines of 1, 2, 4 and 8 angles: std's `f64::sin_cos` per angle (two libm calls)
//! against `trig::sin_cos` per angle and `trig::sin_cos_array` over all of them, in ns per
//! evaluation of the whole set (divide by the count for ns per angle).
//!
//! ```text
//! cargo bench -p robot-runtime --bench trig
//! ```

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use robot_runtime::trig::{sin_cos, sin_cos_array};

/// Joint angles of either sign, in and beyond [-pi/4, pi/4] (every quadrant).
const ANGLES: [f64; 8] = [-0.7, 0.3, 1.2, -2.5, 0.9, 3.0, -1.4, 2.2];

fn group<const N: usize>(c: &mut Criterion) {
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

fn sin_cos_sets(c: &mut Criterion) {
    check_lanes();
    group::<1>(c);
    group::<2>(c);
    group::<4>(c);
    group::<8>(c);
}

criterion_group!(benches, sin_cos_sets);
criterion_main!(benches);

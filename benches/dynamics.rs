//! Generated dynamics of planar_2r and planar_3r: M, V, g and all terms together, with the
//! parameter struct and with the parameters folded in.

use criterion::{Criterion, criterion_group, criterion_main};
use robot_sim::Dynamics;
use robot_sim::nalgebra::SVector;
use std::hint::black_box;

#[robot_sim::model("models/planar_2r.toml")]
struct Planar2R;
#[robot_sim::model("models/planar_2r.toml", folded)]
struct Planar2RFolded;
#[robot_sim::model("models/planar_3r.toml")]
struct Planar3R;
#[robot_sim::model("models/planar_3r.toml", folded)]
struct Planar3RFolded;

/// A tiny xorshift for reproducible states.
fn states<const N: usize>(count: usize) -> Vec<(SVector<f64, N>, SVector<f64, N>)> {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 6.0 - 3.0
    };
    (0..count)
        .map(|_| {
            (
                SVector::from_fn(|_, _| next()),
                SVector::from_fn(|_, _| next()),
            )
        })
        .collect()
}

fn bench_arm<const N: usize>(c: &mut Criterion, name: &str, arm: &impl Dynamics<N>) {
    let xs = states::<N>(64);
    let mut i = 0;
    let mut next = || {
        i = (i + 1) % xs.len();
        xs[i]
    };
    let mut g = c.benchmark_group(name);
    g.bench_function("mass_matrix", |b| {
        b.iter(|| arm.mass_matrix(black_box(&next().0)))
    });
    g.bench_function("other_effects", |b| {
        b.iter(|| {
            let (q, qd) = next();
            arm.other_effects(black_box(&q), black_box(&qd))
        })
    });
    g.bench_function("gravity", |b| b.iter(|| arm.gravity(black_box(&next().0))));
    g.bench_function("terms", |b| {
        b.iter(|| {
            let (q, qd) = next();
            arm.terms(black_box(&q), black_box(&qd))
        })
    });
    g.finish();
}

fn dynamics(c: &mut Criterion) {
    bench_arm(c, "planar_2r/params", black_box(&Planar2R::default()));
    bench_arm(c, "planar_2r/folded", &Planar2RFolded);
    bench_arm(c, "planar_3r/params", black_box(&Planar3R::default()));
    bench_arm(c, "planar_3r/folded", &Planar3RFolded);
}

criterion_group!(benches, dynamics);
criterion_main!(benches);

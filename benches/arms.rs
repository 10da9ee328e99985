//! Generated dynamics of arms from 2 to 20 joints: forward and inverse dynamics, M, C and
//! one RK4 step, for the parameter-struct variant (and folded for the 2R and the PUMA).
//! `cargo bench --bench arms`; the comparison with Pinocchio is bench/pinocchio/run.sh.

use criterion::{Criterion, criterion_group, criterion_main};
use robot_sim::integrate::{System, rk4_step};
use robot_sim::nalgebra::SVector;
use robot_sim::{Dynamics, FrictionModel, ZeroTorque};
use std::hint::black_box;

#[robot_sim::model("models/planar_2r.toml")]
struct Planar2R;
#[robot_sim::model("models/planar_2r.toml", folded)]
struct Planar2RFolded;
#[robot_sim::model("models/planar_3r.toml")]
struct Planar3R;
#[robot_sim::model("examples/models/puma560.toml")]
struct Puma;
#[robot_sim::model("examples/models/puma560.toml", folded)]
struct PumaFolded;
#[robot_sim::model("examples/models/panda.toml")]
struct Panda;
#[robot_sim::model("examples/models/chain12.toml")]
struct Chain12;
#[robot_sim::model("examples/models/chain20.toml")]
struct Chain20;

/// Reproducible states (xorshift): q, qd, and a torque or acceleration.
fn states<const N: usize>(count: usize) -> Vec<[SVector<f64, N>; 3]> {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..count)
        .map(|_| std::array::from_fn(|_| SVector::from_fn(|_, _| next())))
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
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            let [q, qd, tau] = next();
            robot_sim::forward_dynamics(arm, black_box(&q), black_box(&qd), black_box(&tau))
        })
    });
    g.bench_function("inverse_dynamics", |b| {
        b.iter(|| {
            let [q, qd, qdd] = next();
            arm.inverse_dynamics(black_box(&q), black_box(&qd), black_box(&qdd))
        })
    });
    g.bench_function("mass_matrix", |b| {
        b.iter(|| arm.mass_matrix(black_box(&next()[0])))
    });
    g.bench_function("coriolis_matrix", |b| {
        b.iter(|| {
            let [q, qd, _] = next();
            arm.coriolis_matrix(black_box(&q), black_box(&qd))
        })
    });
    let system = System::new(arm, &ZeroTorque, FrictionModel::Exact);
    g.bench_function("rk4_step", |b| {
        b.iter(|| {
            let [q, qd, _] = next();
            rk4_step(&system, 0.0, black_box(&q), black_box(&qd), 1e-3)
        })
    });
    g.finish();
}

fn arms(c: &mut Criterion) {
    bench_arm(c, "2r/params", black_box(&Planar2R::default()));
    bench_arm(c, "2r/folded", &Planar2RFolded);
    bench_arm(c, "3r/params", black_box(&Planar3R::default()));
    bench_arm(c, "puma560/params", black_box(&Puma::default()));
    bench_arm(c, "puma560/folded", &PumaFolded);
    bench_arm(c, "panda/params", black_box(&Panda::default()));
    bench_arm(c, "chain12/params", black_box(&Chain12::default()));
    bench_arm(c, "chain20/params", black_box(&Chain20::default()));
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = arms
}
criterion_main!(benches);

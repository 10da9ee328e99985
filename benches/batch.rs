//! Batched RK4 steps over lanes against the scalar step, per state: `cargo bench --bench
//! batch`. Each group times one RK4 step of one state (`scalar`), of 4 states
//! (`lanes4`) and of 8 (`lanes8`); criterion's throughput line gives states per second, so
//! the ratio of `lanesL` to `scalar` there is the batching's gain on this machine.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use robot_sim::batch::{Batch, rk4_step_lanes};
use robot_sim::integrate::{System, rk4_step};
use robot_sim::lanes::pack;
use robot_sim::nalgebra::SVector;
use robot_sim::{BatchDynamics, ConstantTorque, FrictionModel};
use std::hint::black_box;

#[robot_sim::model("models/planar_2r.toml")]
struct Planar2R;
#[robot_sim::model("examples/models/puma560.toml")]
struct Puma;
#[robot_sim::model("examples/models/panda.toml")]
struct Panda;

fn states<const N: usize, const L: usize>(seed: &mut u64) -> [SVector<f64, N>; L] {
    let mut next = || {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    std::array::from_fn(|_| SVector::from_fn(|_, _| next()))
}

fn lanes<const N: usize, const L: usize>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    arm: &impl BatchDynamics<N>,
) {
    let mut seed = 0x9e37_79b9_7f4a_7c15;
    let xs: Vec<[Batch<N, L>; 3]> = (0..16)
        .map(|_| {
            let [q, qd, tau] = [(); 3].map(|_| pack(&states::<N, L>(&mut seed)));
            [q, qd, tau]
        })
        .collect();
    let mut i = 0;
    g.throughput(Throughput::Elements(L as u64));
    g.bench_function(format!("lanes{L}"), |b| {
        b.iter(|| {
            i = (i + 1) % xs.len();
            let [q, qd, tau] = &xs[i];
            rk4_step_lanes(arm, black_box(q), black_box(qd), black_box(tau), 1e-3)
        })
    });
}

fn bench<const N: usize>(c: &mut Criterion, name: &str, arm: &impl BatchDynamics<N>) {
    let mut g = c.benchmark_group(format!("batch/{name}"));
    let mut seed = 0x1234_5678_9abc_def1;
    let xs: Vec<[SVector<f64, N>; 3]> = (0..16).map(|_| states::<N, 3>(&mut seed)).collect();
    let mut i = 0;
    g.throughput(Throughput::Elements(1));
    g.bench_function("scalar", |b| {
        b.iter(|| {
            i = (i + 1) % xs.len();
            let [q, qd, tau] = &xs[i];
            let input = ConstantTorque(*tau);
            let system = System::new(arm, &input, FrictionModel::Exact);
            rk4_step(&system, 0.0, black_box(q), black_box(qd), 1e-3)
        })
    });
    lanes::<N, 4>(&mut g, arm);
    lanes::<N, 8>(&mut g, arm);
    g.finish();
}

fn batch(c: &mut Criterion) {
    bench(c, "planar_2r", &Planar2R::default());
    bench(c, "puma560", &Puma::default());
    bench(c, "panda", &Panda::default());
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = batch
}
criterion_main!(benches);

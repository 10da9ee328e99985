//! Sweep throughput on 1 and 2 threads: 32 RK4 runs of 2 s at dt = 1e-3.

// The generated arm in tests/common names the runtime `::robot_sim`.
extern crate robot_runtime as robot_sim;

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Duration;

use common::{Params, Planar2R};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use robot_runtime::input::ZeroTorque;
use robot_runtime::integrate::{IntegratorKind, SimConfig};
use robot_runtime::nalgebra::Vector2;
use robot_runtime::sweep::{Case, run_cases};

fn sweep(c: &mut Criterion) {
    let cases: Vec<_> = (0..32)
        .map(|k| Case {
            arm: Planar2R::new(Params {
                m2: 0.5 + 0.05 * k as f64,
                c1: 0.5,
                c2: 0.5,
                ..Params::default()
            }),
            input: ZeroTorque,
            config: SimConfig::new(
                IntegratorKind::Rk4,
                1e-3,
                2.0,
                Vector2::new(0.1 * k as f64, 0.0),
                Vector2::zeros(),
            ),
        })
        .collect();
    let mut g = c.benchmark_group("sweep_32x_rk4_2s");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.throughput(Throughput::Elements(cases.len() as u64));
    for threads in [1, 2] {
        g.bench_function(format!("threads={threads}"), |b| {
            b.iter(|| run_cases(&cases, threads).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, sweep);
criterion_main!(benches);

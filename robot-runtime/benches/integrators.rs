//! One integrator step and one 10 s run of the hand-written lecture 2R arm.

// The generated arm in tests/common names the runtime `::robot_sim`.
extern crate robot_runtime as robot_sim;

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::time::Duration;

use common::Planar2R;
use criterion::{Criterion, criterion_group, criterion_main};
use robot_runtime::forward::{FrictionModel, forward_dynamics};
use robot_runtime::input::{ExprTorque, ZeroTorque};
use robot_runtime::integrate::{
    IntegratorKind, SimConfig, System, lecture_euler_step, rk4_step, simulate,
};
use robot_runtime::nalgebra::Vector2;

fn steps(c: &mut Criterion) {
    let arm = Planar2R::lecture(9.81, 0.5, 0.5);
    let (q, qd) = (Vector2::new(-0.7, 0.3), Vector2::new(1.2, -0.4));
    let zero = System::new(&arm, &ZeroTorque, FrictionModel::Exact);
    let expr = ExprTorque::<2>::parse(&["0", "0.5*sin(t)"]).unwrap();
    let text = System::new(&arm, &expr, FrictionModel::Exact);
    let mut g = c.benchmark_group("step");
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            forward_dynamics(
                black_box(&arm),
                black_box(&q),
                black_box(&qd),
                &Vector2::zeros(),
            )
        })
    });
    g.bench_function("lecture-euler", |b| {
        b.iter(|| lecture_euler_step(&zero, black_box(0.5), black_box(&q), black_box(&qd), 0.01))
    });
    g.bench_function("rk4", |b| {
        b.iter(|| rk4_step(&zero, black_box(0.5), black_box(&q), black_box(&qd), 1e-3))
    });
    g.bench_function("rk4-expression-torque", |b| {
        b.iter(|| rk4_step(&text, black_box(0.5), black_box(&q), black_box(&qd), 1e-3))
    });
    g.finish();
}

fn runs(c: &mut Criterion) {
    let arm = Planar2R::lecture(9.81, 0.5, 0.5);
    let mut g = c.benchmark_group("run_10s_dt1e-3");
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    for kind in [IntegratorKind::LectureEuler, IntegratorKind::Rk4] {
        let cfg = SimConfig::new(kind, 1e-3, 10.0, Vector2::zeros(), Vector2::zeros());
        g.bench_function(kind.name(), |b| {
            b.iter(|| simulate(&arm, &ZeroTorque, black_box(&cfg)).unwrap())
        });
    }
    let mut cfg = SimConfig::new(
        IntegratorKind::Rk45,
        1e-3,
        10.0,
        Vector2::zeros(),
        Vector2::zeros(),
    );
    cfg.friction = FrictionModel::Smooth {
        velocity_scale: 1e-2,
    };
    g.bench_function("rk45-smooth-friction", |b| {
        b.iter(|| simulate(&arm, &ZeroTorque, black_box(&cfg)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, steps, runs);
criterion_main!(benches);

//! How long the symbolic derivation takes: the lecture's arm, and general planar arms of
//! 4, 6 and 8 joints (symbolic lengths, centres of mass, masses and inertias), plus the
//! PUMA 560 (6 spatial joints, folded decimal parameters).

use criterion::{Criterion, criterion_group, criterion_main};
use robot_symbolic::{Equations, Method, ParamMode, model::Model};
use std::hint::black_box;

/// A planar nR arm with every parameter symbolic.
fn planar(n: usize) -> Model {
    let mut s = String::from(
        "name = \"planar\"\ndh = \"standard\"\ngravity = [0, \"-g\", 0]\n[parameters]\ng = 9.81\n",
    );
    for i in 1..=n {
        s += &format!("l{i} = 0.3\nr{i} = 0.15\nm{i} = 1.0\nI{i} = 0.01\nb{i} = 0.1\n");
    }
    for i in 1..=n {
        s += &format!(
            "[[joints]]\ntype = \"revolute\"\na = \"l{i}\"\nalpha = 0\nd = 0\ntheta = 0\nmass = \"m{i}\"\n\
             com = [\"-r{i}\", 0, 0]\ninertia = [[0, 0, 0], [0, 0, 0], [0, 0, \"I{i}\"]]\nviscous = \"b{i}\"\n"
        );
    }
    Model::parse(&s, "planar.toml")
        .expect("generated model is valid")
        .model
}

fn bench(c: &mut Criterion) {
    let lecture = Model::parse(
        include_str!("../../models/planar_2r.toml"),
        "planar_2r.toml",
    )
    .unwrap()
    .model;
    let mut g = c.benchmark_group("derive");
    g.sample_size(20);
    g.bench_function("planar_2r", |b| {
        b.iter(|| {
            Equations::derive(
                black_box(&lecture),
                &ParamMode::Symbolic,
                Method::NewtonEuler,
            )
            .unwrap()
        })
    });
    for n in [4, 6, 8] {
        let m = planar(n);
        g.bench_function(format!("planar_{n}r"), |b| {
            b.iter(|| {
                Equations::derive(black_box(&m), &ParamMode::Symbolic, Method::NewtonEuler).unwrap()
            })
        });
    }
    let puma = Model::parse(
        include_str!("../../examples/models/puma560.toml"),
        "puma560.toml",
    )
    .unwrap()
    .model;
    g.bench_function("puma560_folded", |b| {
        b.iter(|| {
            Equations::derive(
                black_box(&puma),
                &ParamMode::Folded(Default::default()),
                Method::NewtonEuler,
            )
            .unwrap()
        })
    });
    g.finish();
    // The programs of every function (what the macro and the run-time path build): the
    // recursion for large arms.
    let mut g = c.benchmark_group("codegen");
    for (name, src) in [
        (
            "puma560",
            include_str!("../../examples/models/puma560.toml"),
        ),
        ("panda", include_str!("../../examples/models/panda.toml")),
        (
            "chain20",
            include_str!("../../examples/models/chain20.toml"),
        ),
    ] {
        let model = Model::parse(src, name).unwrap().model;
        g.bench_function(name, |b| {
            b.iter(|| {
                robot_symbolic::codegen::choose(
                    black_box(&model),
                    &ParamMode::Symbolic,
                    robot_symbolic::codegen::Strategy::Auto,
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

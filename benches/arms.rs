//! Generated dynamics of arms from 2 to 20 joints: forward and inverse dynamics, M, C and
//! one RK4 step, for the parameter-struct variant (and folded for the 2R and the PUMA), and
//! the same arms loaded at run time: their programs compiled to machine code at load time
//! (`jit`) and interpreted (`tape`), a 12-joint arm padded into 16 (`padded16`), and the
//! JIT's compile time of all programs of an arm (`jit_compile`).
//! `cargo bench --bench arms`; the comparison with Pinocchio is bench/pinocchio/run.sh.

use criterion::{Criterion, criterion_group, criterion_main};
use robot_sim::integrate::{System, rk4_step};
use robot_sim::nalgebra::SVector;
#[cfg(feature = "symbolic")]
use robot_sim::runtime_model::{Backend, RuntimeModel};
#[cfg(feature = "symbolic")]
use robot_sim::symbolic::ParamMode;
#[cfg(feature = "symbolic")]
use robot_sim::symbolic::codegen::{Strategy, choose};
#[cfg(feature = "symbolic")]
use robot_sim::symbolic::model::Model;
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

/// An arm of the repository loaded at run time, evaluated by `backend`.
#[cfg(feature = "symbolic")]
fn runtime<const N: usize>(file: &str, backend: Backend) -> RuntimeModel<N> {
    let model = Model::load_with(std::path::Path::new(file), None)
        .unwrap()
        .model;
    let ps = choose(&model, &ParamMode::Symbolic, Strategy::Auto)
        .unwrap()
        .programs;
    let arm = RuntimeModel::<N>::padded_from_programs_on(&model, &ps, backend).unwrap();
    assert_eq!(arm.backend(), backend, "{file}: {:?}", arm.jit_error());
    arm
}

/// Compile time of every program of an arm (the 16 a run-time model holds).
#[cfg(feature = "symbolic")]
fn jit_compile(c: &mut Criterion) {
    use robot_sim::runtime_model::jit::{JitOptions, compile};
    use robot_sim::symbolic::codegen::recursive::kinematics;
    use robot_sim::symbolic::derive::Arm;
    let mut g = c.benchmark_group("jit_compile");
    g.sample_size(10);
    for (name, file) in [
        ("puma560", "examples/models/puma560.toml"),
        ("panda", "examples/models/panda.toml"),
        ("panda_urdf", "examples/urdf/panda.urdf"),
        ("chain20", "examples/models/chain20.toml"),
    ] {
        let tip = name.ends_with("urdf").then_some("panda_hand");
        let model = Model::load_with(std::path::Path::new(file), tip)
            .unwrap()
            .model;
        let ps = choose(&model, &ParamMode::Symbolic, Strategy::Auto)
            .unwrap()
            .programs;
        let kin = kinematics::programs(&Arm::new(&model, &ParamMode::Symbolic).unwrap());
        let mut all: Vec<_> = ps.named().iter().map(|(_, p)| *p).collect();
        all.extend([
            &kin.link_poses,
            &kin.end_effector_pose,
            &kin.jacobian,
            &kin.jacobian_dot_qd,
        ]);
        for (variant, opts) in [
            ("default", JitOptions::default()),
            (
                "one_thread",
                JitOptions {
                    threads: 1,
                    ..JitOptions::default()
                },
            ),
            (
                "optimized",
                JitOptions {
                    optimize: true,
                    ..JitOptions::default()
                },
            ),
        ] {
            g.bench_function(format!("{name}/{variant}"), |b| {
                b.iter(|| compile(black_box(&all), opts).unwrap())
            });
        }
    }
    g.finish();
}

#[cfg(not(feature = "symbolic"))]
fn jit_compile(_: &mut Criterion) {}

fn arms(c: &mut Criterion) {
    bench_arm(c, "2r/params", black_box(&Planar2R::default()));
    bench_arm(c, "2r/folded", &Planar2RFolded);
    bench_arm(c, "3r/params", black_box(&Planar3R::default()));
    bench_arm(c, "puma560/params", black_box(&Puma::default()));
    bench_arm(c, "puma560/folded", &PumaFolded);
    bench_arm(c, "panda/params", black_box(&Panda::default()));
    bench_arm(c, "chain12/params", black_box(&Chain12::default()));
    bench_arm(c, "chain20/params", black_box(&Chain20::default()));
    #[cfg(feature = "symbolic")]
    for backend in [Backend::Jit, Backend::Tape] {
        let b = if backend == Backend::Jit {
            "jit"
        } else {
            "tape"
        };
        bench_arm(
            c,
            &format!("puma560/{b}"),
            &runtime::<6>("examples/models/puma560.toml", backend),
        );
        bench_arm(
            c,
            &format!("panda/{b}"),
            &runtime::<7>("examples/models/panda.toml", backend),
        );
        bench_arm(
            c,
            &format!("chain12/{b}"),
            &runtime::<12>("examples/models/chain12.toml", backend),
        );
        bench_arm(
            c,
            &format!("chain12/{b}_padded16"),
            &runtime::<16>("examples/models/chain12.toml", backend),
        );
        bench_arm(
            c,
            &format!("chain20/{b}"),
            &runtime::<20>("examples/models/chain20.toml", backend),
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = arms, jit_compile
}
criterion_main!(benches);

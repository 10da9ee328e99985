//! A run-time model through the `Dynamics` and `Kinematics` traits: the machine code and the
//! tapes agree bit for bit (padded arms included), and threads sharing one model get the
//! bits one thread gets.

mod common;

use nalgebra::SVector;
use robot_model::{Backend, RuntimeModel};
use robot_runtime::{Dynamics, Kinematics};
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::{Strategy, choose};
use robot_symbolic::model::Model;

fn load(file: &str, tip: Option<&str>) -> Model {
    Model::load_with(&common::root().join(file), tip)
        .unwrap()
        .model
}

fn build<const N: usize>(model: &Model, backend: Backend) -> RuntimeModel<N> {
    let ps = choose(model, &ParamMode::Symbolic, Strategy::Auto)
        .unwrap()
        .programs;
    RuntimeModel::<N>::padded_from_programs_on(model, &ps, backend).unwrap()
}

/// Everything the traits compute at one state, as bits.
fn fingerprint<const N: usize>(arm: &RuntimeModel<N>, seed: u64) -> Vec<u64> {
    let n = arm.dof();
    let mut s = common::Stream::new(seed);
    let mut v = || SVector::<f64, N>::from_fn(|i, _| if i < n { s.value() } else { 0.0 });
    let (q, qd, u) = (v(), v(), v());
    let mut out: Vec<f64> = Vec::new();
    out.extend(arm.mass_matrix(&q).iter());
    out.extend(arm.other_effects(&q, &qd).iter());
    out.extend(arm.coriolis_matrix(&q, &qd).iter());
    out.extend(arm.gravity(&q).iter());
    out.extend(arm.friction(&qd).iter());
    let t = arm.terms(&q, &qd);
    out.extend(
        t.mass_matrix
            .iter()
            .chain(&t.other_effects)
            .chain(&t.gravity),
    );
    out.push(arm.kinetic_energy(&q, &qd));
    out.push(arm.potential_energy(&q));
    out.extend(
        arm.joint_positions(&q)
            .iter()
            .flat_map(|p| p.iter().copied()),
    );
    out.extend(arm.inverse_dynamics(&q, &qd, &u).iter());
    if let Ok(qdd) = arm.forward_dynamics(&q, &qd, &u) {
        out.extend(qdd.iter());
    }
    for (r, p) in arm.link_poses(&q) {
        out.extend(r.iter().chain(p.iter()));
    }
    out.extend(arm.jacobian(&q).iter());
    out.extend(arm.jacobian_dot_qd(&q, &qd).iter());
    out.into_iter().map(f64::to_bits).collect()
}

fn same_on_both_backends<const N: usize>(model: &Model) {
    let jit = build::<N>(model, Backend::Jit);
    let tape = build::<N>(model, Backend::Tape);
    if cfg!(feature = "jit") {
        assert_eq!(jit.backend(), Backend::Jit, "{:?}", jit.jit_error());
    }
    assert_eq!(tape.backend(), Backend::Tape);
    for seed in 0..50 {
        assert_eq!(
            fingerprint(&jit, seed),
            fingerprint(&tape, seed),
            "{}",
            model.name
        );
    }
}

#[test]
fn the_machine_code_and_the_tapes_agree_through_the_traits() {
    same_on_both_backends::<2>(&load("models/planar_2r.toml", None));
    same_on_both_backends::<6>(&load("examples/models/puma560.toml", None));
    same_on_both_backends::<7>(&load("examples/urdf/panda.urdf", Some("panda_hand")));
    // Padded: a 6-joint arm in 8, a 12-joint one in 16.
    same_on_both_backends::<8>(&load("examples/urdf/ur5_robot.urdf", None));
    same_on_both_backends::<16>(&load("examples/models/chain12.toml", None));
}

#[test]
fn a_parameter_change_reaches_the_machine_code() {
    let model = load("models/planar_2r.toml", None);
    for backend in [Backend::Jit, Backend::Tape] {
        let mut arm = build::<2>(&model, backend);
        let q = SVector::from([0.3, -0.4]);
        let before = arm.gravity(&q);
        arm.set_parameter("g", 0.0).unwrap();
        assert_eq!(arm.gravity(&q), SVector::<f64, 2>::zeros());
        arm.set_parameter("g", 9.81).unwrap();
        assert_eq!(arm.gravity(&q), before);
    }
}

fn threads_agree<const N: usize>(model: &Model, backend: Backend) {
    let arm = build::<N>(model, backend);
    let alone: Vec<Vec<u64>> = (0..40).map(|s| fingerprint(&arm, s)).collect();
    let shared = &arm;
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4)
            .map(|t| {
                scope.spawn(move || {
                    // Each thread walks the states in its own order, all at once.
                    (0..40u64)
                        .map(|k| {
                            let s = (k * 7 + 13 * t) % 40;
                            (s, fingerprint(shared, s))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for h in handles {
            for (s, bits) in h.join().unwrap() {
                assert_eq!(bits, alone[s as usize], "{} on {backend:?}", model.name);
            }
        }
    });
}

#[test]
fn four_threads_sharing_one_model_get_the_bits_of_one() {
    fn is_sync<T: Sync + Send>(_: &T) {}
    let panda = load("examples/urdf/panda.urdf", Some("panda_hand"));
    let chain = load("examples/models/chain12.toml", None);
    for backend in [Backend::Jit, Backend::Tape] {
        is_sync(&build::<7>(&panda, backend));
        threads_agree::<7>(&panda, backend);
        threads_agree::<16>(&chain, backend);
    }
}

//! The oracle test of random 7- to 20-joint arms on the run-time model's two back ends: M,
//! V, g, C, inverse and forward dynamics, the energies and the end-effector pose through the
//! `Dynamics` and `Kinematics` traits against the independent spatial-vector oracle of
//! robot-symbolic's tests, and the machine code's bits equal to the tapes'.

#[path = "../../robot-symbolic/tests/oracle/mod.rs"]
mod oracle;

use std::collections::HashMap;

use nalgebra::SVector;
use oracle::random_arm::{random_arm_toml, random_state};
use oracle::{NumArm, rel_err};
use robot_model::{Backend, RuntimeModel};
use robot_runtime::{Dynamics, Kinematics};
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::{Strategy, choose};
use robot_symbolic::model::Model;

const N: usize = 32;

fn padded(v: &[f64]) -> SVector<f64, N> {
    SVector::from_fn(|i, _| v.get(i).copied().unwrap_or(0.0))
}

/// The `n x n` block of an `N x N` matrix, row-major.
fn block(m: &nalgebra::SMatrix<f64, N, N>, n: usize) -> Vec<f64> {
    (0..n)
        .flat_map(|i| (0..n).map(move |j| m[(i, j)]))
        .collect()
}

fn check(seed: u64, n: usize, dh: &str, prismatic: bool) {
    let text = random_arm_toml(seed, n, dh, prismatic);
    let model = Model::parse(&text, "random.toml").unwrap().model;
    let ps = choose(&model, &ParamMode::Symbolic, Strategy::Auto)
        .unwrap()
        .programs;
    let jit = RuntimeModel::<N>::padded_from_programs_on(&model, &ps, Backend::Jit).unwrap();
    let tape = RuntimeModel::<N>::padded_from_programs_on(&model, &ps, Backend::Tape).unwrap();
    if cfg!(feature = "jit") {
        assert_eq!(jit.backend(), Backend::Jit, "{:?}", jit.jit_error());
    }
    let num = NumArm::from_model(&model, &HashMap::new());
    let what = format!("{n} joints, {dh}, seed {seed}");
    for k in 0..3 {
        let (q, qd, qdd) = random_state(seed.wrapping_add(k), n);
        let (q, qd, qdd) = (padded(&q), padded(&qd), padded(&qdd));
        let (qs, qds, qdds) = (
            &q.as_slice()[..n],
            &qd.as_slice()[..n],
            &qdd.as_slice()[..n],
        );
        for arm in [&jit, &tape] {
            let m = block(&arm.mass_matrix(&q), n);
            let m_ref: Vec<f64> = num.mass_matrix(qs).into_iter().flatten().collect();
            assert!(rel_err(&m, &m_ref, 1e-12) < 1e-9, "M {what}");
            let floor = (1e-3 * oracle::max_abs(&m)).max(1e-9);
            let v = arm.other_effects(&q, &qd);
            assert!(
                rel_err(&v.as_slice()[..n], &num.other_effects(qs, qds), floor) < 1e-9,
                "V {what}"
            );
            let g = arm.gravity(&q);
            assert!(
                rel_err(&g.as_slice()[..n], &num.gravity(qs), floor) < 1e-9,
                "g {what}"
            );
            let c = block(&arm.coriolis_matrix(&q, &qd), n);
            let c_ref: Vec<f64> = num.coriolis_matrix(qs, qds).into_iter().flatten().collect();
            assert!(rel_err(&c, &c_ref, floor) < 1e-9, "C {what}");
            let tau = arm.inverse_dynamics(&q, &qd, &qdd);
            let tau_ref = num.inverse_dynamics(qs, qds, qdds);
            assert!(
                rel_err(&tau.as_slice()[..n], &tau_ref, 1e-9) < 1e-9,
                "id {what}"
            );
            let fd = arm.forward_dynamics(&q, &qd, &padded(&tau_ref)).unwrap();
            let fd_ref = num.forward_dynamics(qs, qds, &tau_ref);
            assert!(
                rel_err(&fd.as_slice()[..n], &fd_ref, 1.0) < 1e-7,
                "fd {what}"
            );
            let ke = arm.kinetic_energy(&q, &qd);
            assert!(
                (ke - num.kinetic_energy(qs, qds)).abs() < 1e-9 * ke.abs().max(1.0),
                "T {what}"
            );
            let pe = arm.potential_energy(&q);
            assert!(
                (pe - num.potential_energy(qs)).abs() < 1e-9 * pe.abs().max(1.0),
                "P {what}"
            );
            let (r, p) = arm.end_effector_pose(&q);
            let (r_ref, p_ref) = num.end_effector_pose(qs);
            let pose: Vec<f64> = (0..3)
                .flat_map(|i| (0..3).map(move |j| r[(i, j)]))
                .chain(p.iter().copied())
                .collect();
            let mut pose_ref: Vec<f64> = r_ref.iter().flatten().copied().collect();
            pose_ref.extend(p_ref);
            assert!(rel_err(&pose, &pose_ref, 1.0) < 1e-12, "pose {what}");
        }
        // The two back ends: the same bits.
        let bits = |a: &RuntimeModel<N>| -> Vec<u64> {
            let mut v: Vec<f64> = a.mass_matrix(&q).iter().copied().collect();
            v.extend(a.coriolis_matrix(&q, &qd).iter());
            v.extend(a.inverse_dynamics(&q, &qd, &qdd).iter());
            v.extend(a.forward_dynamics(&q, &qd, &qdd).unwrap().iter());
            v.push(a.kinetic_energy(&q, &qd));
            v.extend(a.jacobian(&q).iter());
            v.into_iter().map(f64::to_bits).collect()
        };
        assert_eq!(bits(&jit), bits(&tape), "{what}");
    }
}

#[test]
fn random_arms_of_7_to_20_joints_match_the_oracle_on_both_back_ends() {
    for n in 7..=20 {
        for (k, dh) in ["standard", "modified"].into_iter().enumerate() {
            check(7000 + 31 * n as u64 + k as u64, n, dh, n % 3 == 0);
        }
    }
}

//! Issue 11, section 3: the stick-slip (Karnopp-style) friction law. rk45 runs the lecture's
//! arm with Coulomb friction, agrees with RK4 at a small step, and a joint under a load
//! below its Coulomb level does not creep under any integrator.

// The generated arm in tests/common names the runtime `::robot_sim`.
extern crate robot_runtime as robot_sim;

mod common;

use common::Planar2R;
use robot_runtime::forward::{forward_dynamics_with, stick_slip_accelerations};
use robot_runtime::input::{ExprTorque, ZeroTorque};
use robot_runtime::integrate::{FrictionModel, IntegratorKind, SimConfig, SimError, simulate};
use robot_runtime::nalgebra::Vector2;
use robot_runtime::trajectory::Trajectory;

fn config(kind: IntegratorKind, dt: f64, duration: f64) -> SimConfig<2> {
    let mut c = SimConfig::new(kind, dt, duration, Vector2::zeros(), Vector2::zeros());
    c.friction = FrictionModel::StickSlip;
    c
}

/// Largest |q| difference at the samples both trajectories have (`fine` sampled more often).
fn max_q_diff(coarse: &Trajectory<2>, fine: &Trajectory<2>) -> f64 {
    let ratio = (fine.len() - 1) / (coarse.len() - 1);
    coarse
        .samples()
        .iter()
        .zip(fine.samples().iter().step_by(ratio))
        .map(|(a, b)| {
            assert!((a.t - b.t).abs() < 1e-9);
            (a.q - b.q).amax()
        })
        .fold(0.0, f64::max)
}

#[test]
fn rk45_with_stick_slip_runs_the_lecture_arm_and_agrees_with_fine_rk4() {
    let arm = Planar2R::lecture(9.81, 0.5, 0.5);
    // The exact law makes rk45 give up where joint 2 sticks (t ~ 0.27 s).
    let mut exact = config(IntegratorKind::Rk45, 0.01, 2.0);
    exact.friction = FrictionModel::Exact;
    exact.max_steps = 20_000;
    let e = simulate(&arm, &ZeroTorque, &exact).expect_err("the exact law collapses rk45");
    assert!(matches!(e, SimError::StepLimit { .. }), "{e}");
    assert!(e.to_string().contains("--friction stick-slip"), "{e}");
    assert!(e.to_string().contains("--max-steps"), "{e}");

    let adaptive = simulate(&arm, &ZeroTorque, &config(IntegratorKind::Rk45, 0.01, 10.0))
        .expect("rk45 with stick-slip runs");
    assert!(
        adaptive.stats().accepted_steps < 5_000,
        "{:?}",
        adaptive.stats()
    );
    let reference = simulate(&arm, &ZeroTorque, &config(IntegratorKind::Rk4, 1e-4, 10.0))
        .expect("fine rk4 runs");
    let diff = max_q_diff(&adaptive, &reference);
    assert!(diff < 1e-4, "rk45 and rk4 differ by {diff:e} rad");
    // Both come to rest, exactly.
    let (a, r) = (
        adaptive.samples().last().unwrap(),
        reference.samples().last().unwrap(),
    );
    assert_eq!(a.qd, Vector2::zeros());
    assert_eq!(r.qd, Vector2::zeros());
}

#[test]
fn a_step_below_the_coulomb_level_does_not_creep_with_any_integrator() {
    // The lecture's "step on joint 1": tau1 = 0.1 < c1 = 0.5, no gravity.
    let arm = Planar2R::lecture(0.0, 0.5, 0.5);
    let input = ExprTorque::<2>::parse(&["0.1", "0"]).unwrap();
    for kind in IntegratorKind::ALL {
        for dt in [0.01, 0.001] {
            let traj = simulate(&arm, &input, &config(kind, dt, 5.0)).expect("runs");
            for s in traj.samples() {
                assert_eq!(s.q, Vector2::zeros(), "{kind} dt {dt} at t = {}", s.t);
                assert_eq!(s.qd, Vector2::zeros(), "{kind} dt {dt} at t = {}", s.t);
            }
        }
    }
    // The exact law creeps with the lecture's Euler (the lecture's own runs, unchanged).
    let mut exact = config(IntegratorKind::LectureEuler, 0.01, 5.0);
    exact.friction = FrictionModel::Exact;
    let traj = simulate(&arm, &input, &exact).expect("runs");
    assert!(traj.samples().last().unwrap().q[0] > 0.01);
}

#[test]
fn a_push_above_the_coulomb_level_breaks_free() {
    let arm = Planar2R::lecture(0.0, 0.5, 0.5);
    let input = ExprTorque::<2>::parse(&["0.8", "0"]).unwrap();
    for kind in [
        IntegratorKind::Rk45,
        IntegratorKind::Rk4,
        IntegratorKind::LectureEuler,
    ] {
        let traj = simulate(&arm, &input, &config(kind, 0.01, 1.0)).expect("runs");
        let last = traj.samples().last().unwrap();
        assert!(last.q[0] > 0.01, "{kind}: {:?}", last.q);
    }
}

#[test]
fn the_stick_slip_law_holds_joints_at_rest_within_their_coulomb_level() {
    let arm = Planar2R::lecture(9.81, 0.5, 0.5);
    let q = Vector2::new(-1.2, 0.3);
    let zero = Vector2::zeros();
    // Gravity on joint 1 at this pose is far above c1: it breaks free (whether joint 2 is
    // then held depends on the coupling), and falls.
    let (qdd, stuck) = stick_slip_accelerations(&arm, &q, &zero, &zero).expect("solves");
    assert!(!stuck[0]);
    assert!(qdd[0] < -0.1, "{qdd:?}");
    if stuck[1] {
        assert_eq!(qdd[1], 0.0);
    }
    // Holding torques that cancel gravity up to less than c: both stick.
    let g = robot_runtime::Dynamics::gravity(&arm, &q);
    let tau = g + Vector2::new(0.3, -0.2);
    let (qdd, stuck) = stick_slip_accelerations(&arm, &q, &zero, &tau).expect("solves");
    assert_eq!(stuck, [true, true]);
    assert_eq!(qdd, zero);
    // A sliding state is the exact law.
    let qd = Vector2::new(0.4, -0.7);
    let a = forward_dynamics_with(&arm, &q, &qd, &tau, FrictionModel::StickSlip).unwrap();
    let b = forward_dynamics_with(&arm, &q, &qd, &tau, FrictionModel::Exact).unwrap();
    assert_eq!(a, b);
}

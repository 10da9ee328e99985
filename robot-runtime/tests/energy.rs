//! Energy: conservation, the lecture Euler's gain, the power balance, dissipation.

// The generated arm in tests/common names the runtime `::robot_sim`.
extern crate robot_runtime as robot_sim;

mod common;

use common::Planar2R;
use robot_runtime::Dynamics;
use robot_runtime::input::{TorqueInput, ZeroTorque};
use robot_runtime::integrate::{IntegratorKind, SimConfig, simulate};
use robot_runtime::nalgebra::{SVector, Vector2};
use robot_runtime::trajectory::Trajectory;

fn config(kind: IntegratorKind, dt: f64, duration: f64) -> SimConfig<2> {
    SimConfig::new(kind, dt, duration, Vector2::zeros(), Vector2::zeros())
}

/// Largest |E - E0| relative to the largest kinetic energy of the run (E0 = 0 here, so a
/// plain relative error would be meaningless).
fn energy_drift(traj: &Trajectory<2>) -> f64 {
    let e = traj.total_energy_series();
    let scale = traj
        .kinetic_energy_series()
        .iter()
        .fold(0.0_f64, |m, x| m.max(*x));
    e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / scale
}

#[test]
fn rk4_conserves_energy_without_friction() {
    let arm = Planar2R::lecture(9.81, 0.0, 0.0);
    let traj = simulate(&arm, &ZeroTorque, &config(IntegratorKind::Rk4, 1e-3, 20.0)).unwrap();
    let drift = energy_drift(&traj);
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
}

#[test]
fn lecture_euler_gains_energy_without_friction() {
    let arm = Planar2R::lecture(9.81, 0.0, 0.0);
    let traj = simulate(
        &arm,
        &ZeroTorque,
        &config(IntegratorKind::LectureEuler, 0.01, 12.0),
    )
    .unwrap();
    let e = traj.total_energy_series();
    let gain = e.last().unwrap() - e[0];
    // The arm starts at E = 0 and gains several joules: the non-physical swing-up.
    assert!(gain > 0.5, "energy gain {gain}");
    let drift = energy_drift(&traj);
    assert!(drift > 1e-2, "{drift}");
}

#[test]
fn semi_implicit_euler_keeps_energy_bounded() {
    let arm = Planar2R::lecture(9.81, 0.0, 0.0);
    let traj = simulate(
        &arm,
        &ZeroTorque,
        &config(IntegratorKind::SemiImplicit, 1e-3, 20.0),
    )
    .unwrap();
    let e = traj.total_energy_series();
    let scale = traj
        .kinetic_energy_series()
        .iter()
        .fold(0.0_f64, |m, x| m.max(*x));
    let half = e.len() / 2;
    let drift = |xs: &[f64]| xs.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / scale;
    let (first, second) = (drift(&e[..half]), drift(&e[half..]));
    // First order, but the error oscillates instead of growing.
    assert!(
        first < 0.05 && second < 0.05 && second < 1.5 * first,
        "{first:e} {second:e}"
    );
}

/// E(T) - E(0) against the trapezoid integral of qd^T (tau - F).
fn power_balance(arm: &Planar2R, input: &impl TorqueInput<2>, cfg: &SimConfig<2>) -> (f64, f64) {
    let traj = simulate(arm, input, cfg).unwrap();
    let s = traj.samples();
    let power = |k: usize| s[k].qd.dot(&(s[k].tau - arm.friction(&s[k].qd)));
    let mut work = 0.0;
    for k in 1..s.len() {
        work += 0.5 * (power(k - 1) + power(k)) * (s[k].t - s[k - 1].t);
    }
    let de = s.last().unwrap().total_energy() - s[0].total_energy();
    (de, work)
}

#[test]
fn energy_balance_with_torque_and_friction() {
    let input = |t: f64, _: &SVector<f64, 2>, _: &SVector<f64, 2>| {
        Vector2::new(3.0 * (2.0 * t).sin(), 1.0 * t.cos())
    };
    // Viscous only: the power is smooth and the trapezoid rule is second order.
    let arm = Planar2R::lecture(9.81, 0.5, 0.0);
    let (de, work) = power_balance(&arm, &input, &config(IntegratorKind::Rk4, 1e-3, 10.0));
    assert!((de - work).abs() < 1e-5, "dE = {de}, work = {work}");
    // With Coulomb friction the power has kinks where a joint reverses; still close.
    let arm = Planar2R::lecture(9.81, 0.5, 0.2);
    let (de, work) = power_balance(&arm, &input, &config(IntegratorKind::Rk4, 1e-3, 10.0));
    assert!((de - work).abs() < 1e-3, "dE = {de}, work = {work}");
}

#[test]
fn friction_without_torque_never_adds_energy() {
    let dt = 1e-3;
    for c in [0.0, 0.5] {
        let arm = Planar2R::lecture(9.81, 0.5, c);
        let traj = simulate(&arm, &ZeroTorque, &config(IntegratorKind::Rk4, dt, 12.0)).unwrap();
        let e = traj.total_energy_series();
        let worst = e.windows(2).map(|w| w[1] - w[0]).fold(f64::MIN, f64::max);
        // Smooth friction: RK4's local error on a ~20 J system. Coulomb: a step that
        // straddles a velocity reversal applies the wrong sign for part of the step, an
        // error of at most c |qd| dt with |qd| <= |qdd| dt there.
        let qdd_max = traj
            .samples()
            .iter()
            .map(|s| s.qdd.amax())
            .fold(0.0, f64::max);
        let bound = 1e-9 + 2.0 * c * qdd_max * dt * dt;
        assert!(
            worst < bound,
            "c = {c}: energy rose by {worst:e} in one step (bound {bound:e})"
        );
        assert!(e.last().unwrap() < &(e[0] - 1.0));
    }
}

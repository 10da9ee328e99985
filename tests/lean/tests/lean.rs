//! The lean configuration works: generated dynamics, forward dynamics, the integrators.

use robot_sim::nalgebra::SVector;
use robot_sim::{Dynamics, FrictionModel, IntegratorKind, forward_dynamics};
use robot_sim_lean::{Planar3R, fall};

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    let arm = Planar3R::default();
    let q = SVector::from([0.3, -0.5, 0.8]);
    let qd = SVector::from([0.2, 0.1, -0.4]);
    let qdd = SVector::from([1.0, -2.0, 0.5]);
    let tau = arm.inverse_dynamics(&q, &qd, &qdd);
    let back = forward_dynamics(&arm, &q, &qd, &tau).unwrap();
    assert!((back - qdd).amax() < 1e-10, "{back} vs {qdd}");
    // tau = M qdd + V + F + g, term by term.
    let m = arm.mass_matrix(&q);
    let sum = m * qdd + arm.other_effects(&q, &qd) + arm.friction(&qd) + arm.gravity(&q);
    assert!((sum - tau).amax() < 1e-10);
    assert_eq!(Planar3R::DOF, 3);
    assert_eq!(Planar3R::NAME, "planar_3r");
}

#[test]
fn without_friction_rk4_keeps_the_energy() {
    let mut arm = Planar3R::default();
    let p = &mut arm.params;
    (p.b1, p.b2, p.b3, p.c1, p.c2, p.c3) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let run = fall(&arm, IntegratorKind::Rk4, [0.0, 0.3, -0.2], 2.0).unwrap();
    assert_eq!(run.len(), 2001);
    let e0 = run.samples()[0].total_energy();
    let drift = run
        .samples()
        .iter()
        .map(|s| (s.total_energy() - e0).abs())
        .fold(0.0, f64::max);
    assert!(drift < 1e-5, "energy drift {drift} J"); // of some 10 J moved
    // It did move: from horizontal, the first link swings down.
    let lowest = run.samples().iter().map(|s| s.q[0]).fold(0.0, f64::min);
    assert!(lowest < -0.5, "q1 went down to {lowest} only");
}

#[test]
fn with_friction_every_integrator_loses_energy() {
    let arm = Planar3R::default();
    for integrator in IntegratorKind::ALL {
        let run = fall(&arm, integrator, [0.0, 0.0, 0.0], 3.0).unwrap();
        let (first, last) = (run.samples()[0], *run.last().unwrap());
        assert!(
            last.total_energy() < first.total_energy() - 1.0,
            "{integrator:?}: {} J -> {} J",
            first.total_energy(),
            last.total_energy()
        );
    }
}

#[test]
fn stick_slip_holds_a_hanging_arm() {
    // Hanging straight down the arm is in equilibrium: with stick-slip friction it stays.
    let arm = Planar3R::default();
    let q0 = SVector::from([-std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
    let mut config =
        robot_sim::SimConfig::new(IntegratorKind::Rk45, 1e-2, 1.0, q0, SVector::zeros());
    config.friction = FrictionModel::StickSlip;
    let run = robot_sim::simulate(&arm, &robot_sim::ZeroTorque, &config).unwrap();
    assert!((run.last().unwrap().q - q0).amax() < 1e-9);
}

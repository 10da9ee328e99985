//! Adaptive Dormand-Prince 5(4) against a fine fixed-step reference.

// The generated arm in tests/common names the runtime `::robot_sim`.
extern crate robot_runtime as robot_sim;

mod common;

use common::Planar2R;
use robot_runtime::input::{ExprTorque, ZeroTorque};
use robot_runtime::integrate::{FrictionModel, IntegratorKind, SimConfig, SimError, simulate};
use robot_runtime::nalgebra::Vector2;
use robot_runtime::trajectory::Trajectory;

fn max_error(a: &Trajectory<2>, b: &Trajectory<2>) -> f64 {
    assert_eq!(a.len(), b.len());
    a.samples()
        .iter()
        .zip(b.samples())
        .map(|(x, y)| {
            assert_eq!(x.t, y.t);
            (x.q - y.q).amax().max((x.qd - y.qd).amax())
        })
        .fold(0.0, f64::max)
}

#[test]
fn rk45_meets_its_tolerance_at_the_samples() {
    let arm = Planar2R::lecture(9.81, 0.5, 0.0);
    let q0 = Vector2::new(0.3, -0.5);
    let qd0 = Vector2::new(0.0, 1.0);
    let input = ExprTorque::<2>::parse(&["0.2*cos(t)", "0.5*sin(t)"]).unwrap();
    // Reference: RK4 at dt = 1e-4 (error ~1e-13), sampled every 0.01 s below by a
    // separate run at the coarse grid of the adaptive one.
    let fine = SimConfig::new(IntegratorKind::Rk4, 1e-4, 5.0, q0, qd0);
    let reference = simulate(&arm, &input, &fine).unwrap();
    let every_100: Vec<_> = reference.samples().iter().step_by(100).copied().collect();

    let mut cfg = SimConfig::new(IntegratorKind::Rk45, 0.01, 5.0, q0, qd0);
    cfg.rtol = 1e-8;
    cfg.atol = 1e-10;
    let adaptive = simulate(&arm, &input, &cfg).unwrap();
    assert_eq!(adaptive.len(), every_100.len());
    let err = adaptive
        .samples()
        .iter()
        .zip(&every_100)
        .map(|(x, y)| {
            assert!((x.t - y.t).abs() < 1e-12);
            (x.q - y.q).amax().max((x.qd - y.qd).amax())
        })
        .fold(0.0, f64::max);
    assert!(err < 1e-6, "max error {err:e}");

    let stats = adaptive.stats();
    assert!(stats.accepted_steps > 10);
    // Steps are not tied to the 500 sample intervals.
    assert!(stats.accepted_steps < 500, "{stats:?}");
    assert!(stats.function_evaluations >= 6 * (stats.accepted_steps + stats.rejected_steps));

    // A looser tolerance takes fewer steps and is less accurate, but still close.
    cfg.rtol = 1e-4;
    cfg.atol = 1e-6;
    let loose = simulate(&arm, &input, &cfg).unwrap();
    assert!(loose.stats().accepted_steps < stats.accepted_steps);
    let loose_err = max_error(&loose, &adaptive);
    assert!(loose_err < 1e-2 && loose_err > err, "{loose_err:e}");
}

#[test]
fn rk45_with_coulomb_friction_needs_the_smooth_law() {
    let arm = Planar2R::lecture(9.81, 0.5, 0.5);
    let mut cfg = SimConfig::new(
        IntegratorKind::Rk45,
        0.01,
        12.0,
        Vector2::zeros(),
        Vector2::zeros(),
    );
    // Exact sign(): joint 2 sticks at t ~ 0.27 s and the step size collapses; the run
    // stops at max_steps with a message that says what to do.
    cfg.max_steps = 20_000;
    let err = simulate(&arm, &ZeroTorque, &cfg).unwrap_err();
    assert!(
        matches!(err, SimError::StepLimit { steps: 20_000, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("FrictionModel::Smooth"), "{err}");
    assert!(err.to_string().contains("--friction stick-slip"), "{err}");
    // The smooth law: the lecture's settling, in a few thousand steps.
    cfg.friction = FrictionModel::Smooth {
        velocity_scale: 1e-2,
    };
    let traj = simulate(&arm, &ZeroTorque, &cfg).unwrap();
    let last = traj.last().unwrap();
    assert!(
        (last.q[0] + std::f64::consts::FRAC_PI_2).abs() < 1e-2,
        "{}",
        last.q[0]
    );
    assert!(last.q[1].abs() < 1e-2, "{}", last.q[1]);
    assert!(traj.stats().accepted_steps < 20_000, "{:?}", traj.stats());
    // Exactly at rest without load stays at rest, with either law.
    let still = Planar2R::lecture(0.0, 0.5, 0.5);
    for friction in [
        FrictionModel::Exact,
        FrictionModel::Smooth {
            velocity_scale: 1e-3,
        },
    ] {
        let cfg = SimConfig { friction, ..cfg };
        let traj = simulate(&still, &ZeroTorque, &cfg).unwrap();
        assert!(traj.samples().iter().all(|s| s.q == Vector2::zeros()));
    }
}

#[test]
fn sample_times_are_exact_multiples_of_dt() {
    let arm = Planar2R::default();
    for kind in robot_runtime::integrate::IntegratorKind::ALL {
        let cfg = SimConfig::new(kind, 0.01, 1.0, Vector2::new(0.1, 0.2), Vector2::zeros());
        let traj = simulate(&arm, &ZeroTorque, &cfg).unwrap();
        assert_eq!(traj.len(), 101, "{kind}");
        for (i, t) in traj.times().iter().enumerate() {
            assert_eq!(*t, i as f64 * 0.01, "{kind}");
        }
    }
    // duration / dt not an integer: the last sample is at floor.
    let cfg = SimConfig::new(
        IntegratorKind::Rk4,
        0.3,
        1.0,
        Vector2::zeros(),
        Vector2::zeros(),
    );
    let traj = simulate(&arm, &ZeroTorque, &cfg).unwrap();
    assert_eq!(traj.times(), vec![0.0, 0.3, 0.6, 0.3 * 3.0]);
}

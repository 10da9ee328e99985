//! Failures: bad models, bad configs, bad inputs, blow-ups.

// The generated arm in tests/common names the runtime `::robot_sim`.
extern crate robot_runtime as robot_sim;

mod common;

use common::{Params, Planar2R};
use robot_runtime::forward::{DynamicsError, FrictionModel, forward_dynamics};
use robot_runtime::input::{ExprTorque, InputError, ZeroTorque};
use robot_runtime::integrate::{ConfigError, IntegratorKind, SimConfig, SimError, simulate};
use robot_runtime::nalgebra::{SVector, Vector2};

fn cfg() -> SimConfig<2> {
    SimConfig::new(
        IntegratorKind::Rk4,
        0.01,
        1.0,
        Vector2::new(0.1, 0.2),
        Vector2::zeros(),
    )
}

#[test]
fn forward_dynamics_of_a_massless_arm_is_an_error() {
    let z = Vector2::zeros();
    for (m1, m2) in [(0.0, 0.0), (2.0, 0.0)] {
        let arm = Planar2R::new(Params {
            m1,
            m2,
            ..Params::default()
        });
        let err = forward_dynamics(&arm, &z, &z, &z).unwrap_err();
        assert!(
            matches!(err, DynamicsError::NotPositiveDefinite { .. }),
            "{err:?}"
        );
        assert!(err.to_string().contains("not positive definite"), "{err}");
        let sim = simulate(&arm, &ZeroTorque, &cfg()).unwrap_err();
        assert!(matches!(sim, SimError::Dynamics { step: 0, .. }), "{sim}");
    }
    // Negative mass: indefinite.
    let arm = Planar2R::new(Params {
        m2: -1.0,
        ..Params::default()
    });
    assert!(forward_dynamics(&arm, &z, &z, &z).is_err());
}

#[test]
fn forward_dynamics_rejects_non_finite_input() {
    let arm = Planar2R::default();
    let z = Vector2::zeros();
    let nan = Vector2::new(f64::NAN, 0.0);
    for (q, qd, tau) in [
        (nan, z, z),
        (z, nan, z),
        (z, z, Vector2::new(0.0, f64::INFINITY)),
    ] {
        let err = forward_dynamics(&arm, &q, &qd, &tau).unwrap_err();
        assert!(matches!(err, DynamicsError::NonFinite { .. }), "{err:?}");
    }
    // And a regular call inverts inverse dynamics.
    let (q, qd, qdd) = (
        Vector2::new(0.3, 1.1),
        Vector2::new(-0.4, 0.9),
        Vector2::new(2.0, -1.0),
    );
    use robot_runtime::Dynamics;
    let tau = arm.inverse_dynamics(&q, &qd, &qdd);
    let back = forward_dynamics(&arm, &q, &qd, &tau).unwrap();
    assert!((back - qdd).amax() < 1e-12);
}

#[test]
fn bad_configs_are_errors_before_running() {
    let arm = Planar2R::default();
    let cases: Vec<(SimConfig<2>, &str)> = vec![
        (SimConfig { dt: 0.0, ..cfg() }, "dt"),
        (SimConfig { dt: -0.01, ..cfg() }, "dt"),
        (
            SimConfig {
                dt: f64::NAN,
                ..cfg()
            },
            "dt",
        ),
        (
            SimConfig {
                duration: 0.0,
                ..cfg()
            },
            "duration",
        ),
        (
            SimConfig {
                duration: f64::INFINITY,
                ..cfg()
            },
            "duration",
        ),
        (
            SimConfig {
                duration: 0.001,
                ..cfg()
            },
            "shorter",
        ),
        (
            SimConfig {
                dt: 1e-9,
                duration: 100.0,
                ..cfg()
            },
            "limit",
        ),
        (
            SimConfig {
                q0: Vector2::new(f64::NAN, 0.0),
                ..cfg()
            },
            "q0",
        ),
        (
            SimConfig {
                qd0: Vector2::new(0.0, f64::INFINITY),
                ..cfg()
            },
            "qd0",
        ),
        (
            SimConfig {
                friction: FrictionModel::Smooth {
                    velocity_scale: 0.0,
                },
                ..cfg()
            },
            "velocity_scale",
        ),
        (
            SimConfig {
                integrator: IntegratorKind::Rk45,
                rtol: 0.0,
                ..cfg()
            },
            "rtol",
        ),
        (
            SimConfig {
                integrator: IntegratorKind::Rk45,
                atol: -1.0,
                ..cfg()
            },
            "atol",
        ),
        (
            SimConfig {
                integrator: IntegratorKind::Rk45,
                safety: 1.5,
                ..cfg()
            },
            "safety",
        ),
    ];
    for (config, what) in cases {
        let err = simulate(&arm, &ZeroTorque, &config).unwrap_err();
        assert!(matches!(err, SimError::Config(_)), "{err}");
        assert!(
            err.to_string().contains(what),
            "{err} should mention {what}"
        );
        assert!(err.trajectory().is_none());
    }
    assert!(matches!(
        SimConfig { dt: 0.0, ..cfg() }.validate(),
        Err(ConfigError::OutOfRange { field: "dt", .. })
    ));
}

#[test]
fn integrator_names() {
    for kind in IntegratorKind::ALL {
        assert_eq!(kind.to_string().parse::<IntegratorKind>(), Ok(kind));
    }
    assert_eq!("lecture-euler".parse(), Ok(IntegratorKind::LectureEuler));
    assert_eq!("semi-implicit".parse(), Ok(IntegratorKind::SemiImplicit));
    let err = "RK4".parse::<IntegratorKind>().unwrap_err().to_string();
    for name in IntegratorKind::NAMES {
        assert!(err.contains(name), "{err}");
    }
}

#[test]
fn expression_errors_name_the_joint_and_the_text() {
    let wrong = ExprTorque::<2>::parse(&["0"]).unwrap_err();
    assert_eq!(
        wrong,
        InputError::WrongCount {
            expected: 2,
            got: 1
        }
    );
    for (exprs, joint, needle) in [
        (["0", "sin("], 2, "sin("),
        (["x + 1", "0"], 1, "`x`"),
        (["q3", "0"], 1, "q3"),
        (["qd0", "0"], 1, "qd0"),
        (["0", "foo(t)"], 2, "foo"),
        (["0", "\"text\""], 2, "not a number"),
        (["a = 1", "0"], 1, "assign"),
        (["", "0"], 1, "empty"),
    ] {
        let err = ExprTorque::<2>::parse(&exprs).unwrap_err();
        let msg = err.to_string();
        match &err {
            InputError::Invalid {
                joint: j,
                expression,
                ..
            } => {
                assert_eq!(*j, joint, "{msg}");
                assert_eq!(expression, exprs[joint - 1]);
            }
            other => panic!("{other:?}"),
        }
        assert!(msg.contains(&format!("joint {joint}")), "{msg}");
        assert!(msg.contains(needle), "{msg} should contain {needle}");
    }
}

#[test]
fn expression_failing_mid_run_is_an_error_with_the_samples_so_far() {
    let arm = Planar2R::default();
    let input = ExprTorque::<2>::parse(&["0", "if(t > 0.5, \"oops\", 0.1)"]).unwrap();
    let err = simulate(&arm, &input, &cfg()).unwrap_err();
    match &err {
        SimError::Input { t, trajectory, .. } => {
            assert!(*t >= 0.5 && *t < 0.52, "{t}");
            assert!(trajectory.len() >= 50);
        }
        other => panic!("{other}"),
    }
    // A NaN torque is an error too, not a NaN run.
    let input = ExprTorque::<2>::parse(&["sqrt(t - 0.3)", "0"]).unwrap();
    let err = simulate(&arm, &input, &cfg()).unwrap_err();
    assert!(
        matches!(
            err,
            SimError::Input {
                step: 0,
                source: InputError::NonFinite { joint: 1, .. },
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn a_blow_up_stops_the_run_and_keeps_the_samples() {
    // Negative damping pumps energy in exponentially.
    let arm = Planar2R::lecture(9.81, -20.0, 0.0);
    let config = SimConfig::new(
        IntegratorKind::LectureEuler,
        0.01,
        60.0,
        Vector2::zeros(),
        Vector2::zeros(),
    );
    let err = simulate(&arm, &ZeroTorque, &config).unwrap_err();
    let msg = err.to_string();
    match &err {
        SimError::BlowUp {
            t,
            step,
            trajectory,
            ..
        } => {
            assert_eq!(*t, *step as f64 * 0.01);
            assert_eq!(trajectory.len(), *step);
            assert!(
                msg.contains(&format!("step {step}")) && msg.contains("t = "),
                "{msg}"
            );
            assert!(msg.contains("smaller dt"), "{msg}");
        }
        other => panic!("{other}"),
    }
    // The same through a closure that returns an exploding torque.
    let arm = Planar2R::lecture(9.81, 0.5, 0.0);
    let input =
        |t: f64, _: &SVector<f64, 2>, _: &SVector<f64, 2>| Vector2::new((5.0 * t).exp(), 0.0);
    let err = simulate(
        &arm,
        &input,
        &SimConfig {
            duration: 20.0,
            ..cfg()
        },
    )
    .unwrap_err();
    assert!(matches!(err, SimError::BlowUp { .. }), "{err}");
    assert!(err.trajectory().unwrap().len() > 10);
}

#[test]
fn rk45_step_limit() {
    let arm = Planar2R::default();
    let config = SimConfig {
        integrator: IntegratorKind::Rk45,
        max_steps: 3,
        rtol: 1e-12,
        atol: 1e-14,
        ..cfg()
    };
    let err = simulate(&arm, &ZeroTorque, &config).unwrap_err();
    assert!(matches!(err, SimError::StepLimit { steps: 3, .. }), "{err}");
}

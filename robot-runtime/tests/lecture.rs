//! The lecture's reference case (docs/lecture.md) with the lecture's Euler.

// The generated arm in tests/common names the runtime `::robot_sim`.
extern crate robot_runtime as robot_sim;

mod common;

use std::f64::consts::FRAC_PI_2;

use common::{Params, Planar2R};
use robot_runtime::input::{ConstantTorque, ExprTorque, TorqueInput, ZeroTorque};
use robot_runtime::integrate::{IntegratorKind, SimConfig, simulate};
use robot_runtime::nalgebra::{SVector, Vector2};
use robot_runtime::trajectory::Trajectory;
use robot_runtime::{Dynamics, sign};

fn lecture_config() -> SimConfig<2> {
    SimConfig::new(
        IntegratorKind::LectureEuler,
        0.01,
        12.0,
        Vector2::zeros(),
        Vector2::zeros(),
    )
}

fn run(arm: &Planar2R, input: &impl TorqueInput<2>) -> Trajectory<2> {
    simulate(arm, input, &lecture_config()).expect("lecture run")
}

/// The script's loop body, typed in from the transcript, with MATLAB's 2x2 `inv`
/// written out as the adjugate over the determinant.
fn script_steps(p: &Params, mut q: [f64; 2], mut qd: [f64; 2], steps: usize) -> Vec<[f64; 4]> {
    let Params {
        m1,
        m2,
        a1,
        a2,
        g,
        b1,
        b2,
        c1,
        c2,
    } = *p;
    let dt = 0.01;
    let mut out = vec![[q[0], q[1], qd[0], qd[1]]];
    for i in 0..steps {
        let t = i as f64 * dt;
        let (th1, th2, th1dot, th2dot) = (q[0], q[1], qd[0], qd[1]);
        let m11 =
            a1.powi(2) * m1 + a1.powi(2) * m2 + a2.powi(2) * m2 + 2.0 * a1 * a2 * m2 * th2.cos();
        let m21 = a2 * m2 * (a2 + a1 * th2.cos());
        let m12 = a2 * m2 * (a2 + a1 * th2.cos());
        let m22 = a2.powi(2) * m2;
        let oe_v1 = -a1 * a2 * m2 * th2dot * th2.sin() * (2.0 * th1dot + th2dot);
        let oe_v2 = a1 * a2 * m2 * th1dot.powi(2) * th2.sin();
        let g1 = a2 * m2 * (th1 + th2).cos() + a1 * m1 * th1.cos() + a1 * m2 * th1.cos();
        let g2 = a2 * m2 * (th1 + th2).cos();
        let (g1, g2) = (g * g1, g * g2);
        let fr1 = b1 * th1dot + c1 * sign(th1dot);
        let fr2 = b2 * th2dot + c2 * sign(th2dot);
        let (tau1, tau2) = (0.0, 0.5 * t.sin());
        let r1 = tau1 - (oe_v1 + fr1 + g1);
        let r2 = tau2 - (oe_v2 + fr2 + g2);
        let det = m11 * m22 - m12 * m21;
        let (i11, i12, i21, i22) = (m22 / det, -m12 / det, -m21 / det, m11 / det);
        let qdd = [i11 * r1 + i12 * r2, i21 * r1 + i22 * r2];
        let qd_new = [qd[0] + qdd[0] * dt, qd[1] + qdd[1] * dt];
        q = [
            q[0] + qd[0] * dt + 0.5 * qdd[0] * dt.powi(2),
            q[1] + qd[1] * dt + 0.5 * qdd[1] * dt.powi(2),
        ];
        qd = qd_new;
        out.push([q[0], q[1], qd[0], qd[1]]);
    }
    out
}

fn check_first_steps(p: Params, q0: [f64; 2], qd0: [f64; 2]) {
    let arm = Planar2R::new(p);
    let input = ExprTorque::<2>::parse(&["0", "0.5*sin(t)"]).unwrap();
    let config = SimConfig {
        q0: Vector2::from(q0),
        qd0: Vector2::from(qd0),
        duration: 0.03,
        ..lecture_config()
    };
    let traj = simulate(&arm, &input, &config).unwrap();
    assert_eq!(traj.len(), 4);
    let expected = script_steps(&p, q0, qd0, 3);
    for (s, e) in traj.samples().iter().zip(&expected) {
        let got = [s.q[0], s.q[1], s.qd[0], s.qd[1]];
        for k in 0..4 {
            let tol = 1e-14 * e[k].abs().max(1.0);
            assert!(
                (got[k] - e[k]).abs() <= tol,
                "t = {}: component {k}: {} vs script {}",
                s.t,
                got[k],
                e[k]
            );
        }
    }
}

#[test]
fn lecture_euler_reproduces_the_script_first_steps() {
    let p = Params {
        c1: 0.5,
        c2: 0.5,
        ..Params::default()
    };
    // The lecture's start (stretched out, at rest) ...
    check_first_steps(p, [0.0, 0.0], [0.0, 0.0]);
    // ... and a general state, where V and both friction terms are non-zero.
    check_first_steps(p, [0.3, -0.2], [0.1, 0.4]);
}

#[test]
fn the_eight_runs_of_the_table_run_to_their_end() {
    let sine2 = |t: f64, _: &SVector<f64, 2>, _: &SVector<f64, 2>| Vector2::new(0.0, 0.5 * t.sin());
    let step1 = ConstantTorque(Vector2::new(0.1, 0.0));
    let runs: Vec<(&str, Planar2R, &dyn TorqueInput<2>)> = vec![
        (
            "gravity, friction",
            Planar2R::lecture(9.81, 0.5, 0.5),
            &ZeroTorque,
        ),
        (
            "wrong sign",
            Planar2R::lecture(-9.81, 0.5, 0.5),
            &ZeroTorque,
        ),
        (
            "viscous only",
            Planar2R::lecture(9.81, 0.5, 0.0),
            &ZeroTorque,
        ),
        (
            "no friction",
            Planar2R::lecture(9.81, 0.0, 0.0),
            &ZeroTorque,
        ),
        ("no gravity", Planar2R::lecture(0.0, 0.5, 0.5), &ZeroTorque),
        ("step on joint 1", Planar2R::lecture(0.0, 0.5, 0.5), &step1),
        ("sine on joint 2", Planar2R::lecture(0.0, 0.5, 0.5), &sine2),
        (
            "sine, viscous only",
            Planar2R::lecture(0.0, 0.5, 0.0),
            &sine2,
        ),
    ];
    for (name, arm, input) in runs {
        let traj =
            simulate(&arm, input, &lecture_config()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(traj.len(), 1201, "{name}");
        let last = traj.last().unwrap();
        assert_eq!(last.t, 12.0, "{name}");
        assert!(last.q.iter().all(|x| x.is_finite()), "{name}");
        assert_eq!(traj.stats().accepted_steps, 1200, "{name}");
    }
}

#[test]
fn gravity_with_friction_settles_hanging_down() {
    let traj = run(&Planar2R::lecture(9.81, 0.5, 0.5), &ZeroTorque);
    let last = traj.last().unwrap();
    assert!(
        (last.q[0] + FRAC_PI_2).abs() < 1e-2,
        "theta1 = {}",
        last.q[0]
    );
    assert!(last.q[1].abs() < 1e-2, "theta2 = {}", last.q[1]);
    // It did swing on the way: theta1 went below -pi/2.
    assert!(traj.joint_series(0).iter().any(|&x| x < -FRAC_PI_2 - 0.1));
}

#[test]
fn no_gravity_no_torque_stays_exactly_at_rest() {
    // With c > 0 this also shows that sign(0) = 0 matters: signum(0) = 1 would put a
    // Coulomb torque on the resting joints and move them.
    let arm = Planar2R::lecture(0.0, 0.5, 0.5);
    assert_eq!(arm.friction(&Vector2::zeros()), Vector2::zeros());
    let traj = run(&arm, &ZeroTorque);
    for s in traj.samples() {
        assert!(
            s.q.iter().chain(&s.qd).chain(&s.qdd).all(|&x| x == 0.0),
            "t = {}",
            s.t
        );
        assert_eq!(s.total_energy(), 0.0);
    }
}

#[test]
fn wrong_sign_run_is_the_exact_mirror_image_of_the_gravity_run() {
    // Every term is odd under (q, qd, g) -> -(q, qd, g) and IEEE arithmetic is symmetric
    // under negation (cos is even and sin odd in the platform libm), so the mirror is exact.
    let down = run(&Planar2R::lecture(9.81, 0.5, 0.5), &ZeroTorque);
    let up = run(&Planar2R::lecture(-9.81, 0.5, 0.5), &ZeroTorque);
    for (a, b) in down.samples().iter().zip(up.samples()) {
        assert_eq!(a.t, b.t);
        assert_eq!(a.q, -b.q, "t = {}", a.t);
        assert_eq!(a.qd, -b.qd, "t = {}", a.t);
        assert_eq!(a.qdd, -b.qdd, "t = {}", a.t);
    }
    // And the wrong sign "holds up": theta1 ends near +pi/2.
    assert!((up.last().unwrap().q[0] - FRAC_PI_2).abs() < 1e-2);
}

#[test]
fn step_and_sine_inputs_move_the_arm_through_coupling() {
    let arm = Planar2R::lecture(0.0, 0.5, 0.0);
    let sine = ExprTorque::<2>::parse(&["0", "0.5*sin(t)"]).unwrap();
    let traj = run(&arm, &sine);
    // Only joint 2 is driven, yet joint 1 moves.
    let q1_max = traj
        .joint_series(0)
        .iter()
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(q1_max > 1e-3, "{q1_max}");
    assert_eq!(traj.torque_series(1)[100], 0.5 * 1.0_f64.sin());
}

#[test]
fn generated_arm_runs_like_the_hand_written_equations() {
    // The whole 12 s gravity-and-friction run: the macro-generated arm against (5)-(8)
    // typed in by hand.
    let p = Params {
        c1: 0.5,
        c2: 0.5,
        ..Params::default()
    };
    let generated = run(&Planar2R::new(p), &ZeroTorque);
    let by_hand = simulate(
        &common::HandWritten2R::new(p),
        &ZeroTorque,
        &lecture_config(),
    )
    .expect("lecture run");
    assert_eq!(generated.len(), by_hand.len());
    for (a, b) in generated.samples().iter().zip(by_hand.samples()) {
        for i in 0..2 {
            assert!(
                (a.q[i] - b.q[i]).abs() < 1e-12,
                "t = {}: q{} {} vs {}",
                a.t,
                i + 1,
                a.q[i],
                b.q[i]
            );
        }
    }
}

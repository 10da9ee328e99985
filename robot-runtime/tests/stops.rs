//! Joint stops: contact times and impacts against the lecture's arm worked by hand, energy
//! that never rises, joints that stay within their range, and the schemes agreeing.

// The generated arm in tests/common names the runtime `::robot_sim`.
extern crate robot_runtime as robot_sim;

mod common;

use common::{Params, Planar2R};
use robot_runtime::nalgebra::SVector;
use robot_runtime::stops::{JointStops, StopSide};
use robot_runtime::{
    Dynamics, FrictionModel, IntegratorKind, SimConfig, Trajectory, ZeroTorque, simulate,
};

type V2 = SVector<f64, 2>;

fn free_arm(g: f64) -> Planar2R {
    Planar2R::new(Params {
        g,
        b1: 0.0,
        b2: 0.0,
        ..Params::default()
    })
}

fn stops(lower: [f64; 2], upper: [f64; 2]) -> JointStops<2> {
    JointStops {
        lower: V2::from(lower),
        upper: V2::from(upper),
    }
}

fn run(
    arm: &Planar2R,
    kind: IntegratorKind,
    dt: f64,
    duration: f64,
    (q0, qd0): (V2, V2),
    s: JointStops<2>,
) -> Trajectory<2> {
    let mut c = SimConfig::new(kind, dt, duration, q0, qd0);
    c.stops = s;
    c.friction = FrictionModel::Exact;
    c.rtol = 1e-10;
    c.atol = 1e-12;
    simulate(arm, &ZeroTorque, &c).expect("runs")
}

/// Without gravity, the arm stretched out (q2 = 0) and turning at w about joint 1 turns
/// rigidly (V = 0 there, so qdd = 0): q1 = q1(0) + w t exactly, and it reaches an upper stop
/// at 0.5 rad at t* = (0.5 - 0.1) / w. The plastic impact stops joint 1; the impulse on it,
/// through M, leaves joint 2 with qd2+ = -w (M^-1)_21 / (M^-1)_11 = w M_21 / M_22
/// = w (m2 a2^2 + m2 a1 a2) / (m2 a2^2) = w (1 + a1 / a2), and the kinetic energy falls from
/// 1/2 M_11 w^2 to 1/2 M_22 qd2+^2.
#[test]
fn a_rigidly_turning_arm_hits_its_stop_when_and_as_worked_by_hand() {
    let arm = free_arm(0.0);
    let p = Params::default();
    let w = 2.0;
    let t_star = (0.5 - 0.1) / w;
    let qd2 = w * (1.0 + p.a1 / p.a2);
    let m11 = (p.m1 + p.m2) * p.a1 * p.a1 + p.m2 * p.a2 * p.a2 + 2.0 * p.m2 * p.a1 * p.a2;
    let m22 = p.m2 * p.a2 * p.a2;
    let lost = 0.5 * m11 * w * w - 0.5 * m22 * qd2 * qd2;
    let s = stops([-3.0, f64::NEG_INFINITY], [0.5, f64::INFINITY]);
    let start = (V2::new(0.1, 0.0), V2::new(w, 0.0));
    for (kind, dt, tol) in [
        (IntegratorKind::Rk45, 0.01, 1e-9),
        (IntegratorKind::Rk4, 0.01, 1e-9),
        (IntegratorKind::Rk4, 0.0137, 1e-9),
        (IntegratorKind::LectureEuler, 0.01, 1e-9),
    ] {
        let traj = run(&arm, kind, dt, 0.5, start, s);
        let hits = traj.stop_hits();
        assert!(!hits.is_empty(), "{kind}: no contact");
        let h = hits[0];
        assert_eq!((h.joint, h.side), (0, StopSide::Upper), "{kind}");
        assert!(
            (h.t - t_star).abs() < tol,
            "{kind}: contact at {} not {t_star}",
            h.t
        );
        assert!((h.velocity - w).abs() < tol, "{kind}: {}", h.velocity);
        assert!(
            (h.energy_lost - lost).abs() < 1e-9,
            "{kind}: {}",
            h.energy_lost
        );
        // Right after the contact: joint 1 on its stop at rest, joint 2 at w (1 + a1/a2).
        let after = traj
            .samples()
            .iter()
            .find(|x| x.t > h.t)
            .expect("a sample after");
        assert_eq!(after.q[0], 0.5, "{kind}");
        assert_eq!(after.qd[0], 0.0, "{kind}");
        assert!((after.qd[1] - qd2).abs() < 1e-6, "{kind}: {}", after.qd[1]);
        assert!((traj.work().stops - lost).abs() < 1e-9, "{kind}");
    }
}

/// The lecture's arm without friction falls from stretched out onto a stop of joint 1 at
/// -1.0 rad (and joint 2 has stops at +-2): every sample within the range, the energy
/// never above its start, and E(end) - E(0) = -(energy the stops took) to the integrator's
/// accuracy; rk45 and a fine rk4 agree on the first contact.
#[test]
fn a_falling_arm_stays_within_its_stops_and_loses_energy_only_at_impacts() {
    let arm = free_arm(9.81);
    let s = stops([-1.0, -2.0], [1.0, 2.0]);
    let start = (V2::zeros(), V2::zeros());
    let mut first = Vec::new();
    for (kind, dt) in [(IntegratorKind::Rk45, 0.01), (IntegratorKind::Rk4, 1e-3)] {
        let traj = run(&arm, kind, dt, 4.0, start, s);
        let e0 = traj.samples()[0].total_energy();
        for x in traj.samples() {
            for i in 0..2 {
                assert!(
                    x.q[i] >= s.lower[i] && x.q[i] <= s.upper[i],
                    "{kind}: {x:?}"
                );
            }
            assert!(
                x.total_energy() <= e0 + 1e-6,
                "{kind}: energy rose at {}",
                x.t
            );
        }
        let hits = traj.stop_hits();
        assert!(hits.len() >= 2, "{kind}: {hits:?}");
        assert!(hits.iter().all(|h| h.energy_lost >= 0.0));
        let last = traj.last().unwrap().total_energy();
        let w = traj.work();
        assert_eq!(w.input, 0.0);
        assert_eq!(w.friction, 0.0);
        let drift = (last - e0) + w.stops;
        assert!(
            drift.abs() < 1e-6 * w.stops.max(1.0),
            "{kind}: drift {drift}"
        );
        // Between impacts nothing dissipates: the energy just before each impact is E0
        // minus what the earlier impacts took.
        first.push(hits[0]);
    }
    assert_eq!(first[0].joint, first[1].joint);
    assert!((first[0].t - first[1].t).abs() < 1e-8, "{first:?}");
    assert!(
        (first[0].velocity - first[1].velocity).abs() < 1e-6,
        "{first:?}"
    );
}

/// A joint pushed onto its stop by gravity rests there exactly, and leaves it when the
/// torque on it turns to pull it off.
#[test]
fn a_joint_rests_on_its_stop_while_pushed_and_leaves_when_pulled() {
    let arm = free_arm(9.81);
    // Joint 1 hangs on its lower stop at -0.3 rad (gravity pulls it down to -pi/2).
    let s = stops([-0.3, -3.0], [3.0, 3.0]);
    for kind in [
        IntegratorKind::Rk45,
        IntegratorKind::Rk4,
        IntegratorKind::LectureEuler,
    ] {
        let traj = run(&arm, kind, 0.01, 2.0, (V2::new(-0.3, 0.0), V2::zeros()), s);
        // Joint 2 swings down; joint 1 stays exactly on its stop until joint 2's swing pulls
        // it up (the reaction of link 2 on link 1), if ever; never below it.
        assert!(traj.samples().iter().all(|x| x.q[0] >= -0.3), "{kind}");
        assert_eq!(traj.samples()[1].q[0], -0.3, "{kind}: rests on its stop");
        assert_eq!(traj.samples()[1].qd[0], 0.0, "{kind}");
    }
    // Gravity off and a torque pulling joint 1 up: it leaves the stop at once.
    let arm = free_arm(0.0);
    let pull = robot_runtime::ConstantTorque(V2::new(1.0, 0.0));
    let mut c = SimConfig::new(
        IntegratorKind::Rk45,
        0.01,
        0.5,
        V2::new(-0.3, 0.0),
        V2::zeros(),
    );
    c.stops = s;
    let traj = simulate(&arm, &pull, &c).expect("runs");
    assert!(traj.last().unwrap().q[0] > -0.2, "{:?}", traj.last());
    assert!(traj.stop_hits().is_empty());
}

/// Without stops nothing changes: the same run, bit for bit, as with stops far away.
#[test]
fn stops_out_of_reach_change_nothing() {
    let arm = free_arm(9.81);
    let start = (V2::zeros(), V2::zeros());
    for kind in [IntegratorKind::Rk45, IntegratorKind::Rk4] {
        let free = run(&arm, kind, 0.01, 2.0, start, JointStops::none());
        let far = run(
            &arm,
            kind,
            0.01,
            2.0,
            start,
            stops([-1e3, -1e3], [1e3, 1e3]),
        );
        assert_eq!(free.samples(), far.samples(), "{kind}");
    }
}

#[test]
fn a_start_outside_the_stops_is_a_configuration_error() {
    let arm = free_arm(9.81);
    let mut c = SimConfig::new(
        IntegratorKind::Rk45,
        0.01,
        1.0,
        V2::new(2.0, 0.0),
        V2::zeros(),
    );
    c.stops = stops([-1.0, -1.0], [1.0, 1.0]);
    let e = simulate(&arm, &ZeroTorque, &c).unwrap_err().to_string();
    assert!(e.contains("joint 1 starts at 2"), "{e}");
    c.q0 = V2::zeros();
    c.stops = stops([1.0, -1.0], [1.0, 1.0]);
    let e = simulate(&arm, &ZeroTorque, &c).unwrap_err().to_string();
    assert!(e.contains("not a range"), "{e}");
    // The arm's kinetic energy is what the hits are measured in.
    assert!(arm.kinetic_energy(&V2::zeros(), &V2::zeros()) == 0.0);
}

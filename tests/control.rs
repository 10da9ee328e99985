//! Controllers on the lecture's arm: computed torque and feedforward with the exact model,
//! PD plus gravity to a set point (viscous and Coulomb friction), plain PD's steady-state
//! error, a 20 % mass mismatch, torque saturation, user controllers, and `g1..gN` in
//! torque expressions.

#[cfg(feature = "text-torques")]
use robot_sim::ExprTorque;
use robot_sim::control::profile::{Profile, Shape};
use robot_sim::control::{ClosedLoop, Gains, Law, Tracker, tracking_stats};
use robot_sim::models::Planar2R;
use robot_sim::nalgebra::SVector;
use robot_sim::{Dynamics, IntegratorKind, SimConfig, Trajectory, simulate};
use std::f64::consts::FRAC_PI_2;

type V2 = SVector<f64, 2>;

fn hanging() -> V2 {
    V2::from([-FRAC_PI_2, 0.0])
}

fn horizontal() -> V2 {
    V2::zeros()
}

/// Runs `law` on `plant` with `model` as the controller's model, RK4 at dt = 1e-3, from
/// the start of `reference` at rest.
fn run(
    plant: &Planar2R,
    model: &Planar2R,
    law: Law,
    gains: Gains<2>,
    reference: Profile<2>,
    duration: f64,
) -> (Trajectory<2>, Tracker<2>) {
    let q0 = reference.at(0.0).q;
    let ctl = Tracker::new(law, gains, reference);
    let input = ClosedLoop::new(&ctl, model);
    let config = SimConfig::new(IntegratorKind::Rk4, 1e-3, duration, q0, V2::zeros());
    let traj = simulate(plant, &input, &config).expect("run");
    (traj, ctl)
}

fn max_error(traj: &Trajectory<2>, reference: &Profile<2>) -> f64 {
    let s = tracking_stats(traj, reference);
    s.max_error.iter().copied().fold(0.0, f64::max)
}

fn quintic(move_time: f64) -> Profile<2> {
    Profile::point_to_point(Shape::Quintic, hanging(), horizontal(), 0.0, move_time).unwrap()
}

#[test]
fn computed_torque_with_exact_model_follows_a_quintic_to_1e_6() {
    // The lecture's arm with gravity, viscous and Coulomb friction.
    let arm = Planar2R::default();
    let (traj, ctl) = run(
        &arm,
        &arm,
        Law::ComputedTorque,
        Gains::critically_damped(10.0),
        quintic(2.0),
        3.0,
    );
    let e = max_error(&traj, &ctl.reference);
    println!("computed torque, exact model: max |e| = {e:.3e} rad");
    assert!(e < 1e-6, "max |e| = {e}");
    assert!((traj.last().unwrap().q - horizontal()).amax() < 1e-6);
}

/// Without Coulomb friction: with it (and sign(0) = 0) the open loop's `c sign(qd_des)`
/// and the arm's `c sign(qd)` differ where a velocity leaves or meets zero (the first RK4
/// stages see qd = 0 while qd_des > 0; a joint that should stay still picks up rounding
/// and then feels the full +-c), a kick of order c dt that no feedback corrects: max |e|
/// is then ~2e-4 rad on the same move.
#[test]
fn feedforward_with_exact_model_follows_a_short_move_to_1e_6() {
    let mut arm = Planar2R::default();
    arm.params.c1 = 0.0;
    arm.params.c2 = 0.0;
    let (traj, ctl) = run(
        &arm,
        &arm,
        Law::Feedforward,
        Gains::critically_damped(0.0),
        quintic(0.5),
        0.5,
    );
    let e = max_error(&traj, &ctl.reference);
    println!("feedforward, exact model (viscous friction), 0.5 s move: max |e| = {e:.3e} rad");
    assert!(e < 1e-6, "max |e| = {e}");
}

#[test]
fn pd_gravity_reaches_a_set_point_with_viscous_friction() {
    let mut arm = Planar2R::default();
    arm.params.c1 = 0.0;
    arm.params.c2 = 0.0;
    // A step: the reference is the set point from t = 0 on.
    let target = V2::from([0.3, 0.6]);
    let set_point = Profile::point_to_point(Shape::Quintic, target, target, 0.0, 1.0).unwrap();
    let ctl = Tracker::new(
        Law::PdGravity,
        Gains {
            kp: V2::from([50.0, 20.0]),
            kd: V2::from([10.0, 4.0]),
        },
        set_point,
    );
    let input = ClosedLoop::new(&ctl, &arm);
    let config = SimConfig::new(IntegratorKind::Rk4, 1e-3, 10.0, hanging(), V2::zeros());
    let traj = simulate(&arm, &input, &config).unwrap();
    let last = traj.last().unwrap();
    let e = (target - last.q).amax();
    println!("pd-gravity, viscous friction: |e(10 s)| = {e:.3e} rad");
    assert!(e < 1e-6, "final error {e}");
    assert!(last.qd.amax() < 1e-5);
}

#[test]
fn pd_gravity_with_coulomb_friction_stops_inside_the_stiction_band() {
    let arm = Planar2R::default(); // c1 = c2 = 0.5 N m
    let target = horizontal();
    let set_point = Profile::point_to_point(Shape::Quintic, target, target, 0.0, 1.0).unwrap();
    let kp = V2::from([20.0, 10.0]);
    let ctl = Tracker::new(
        Law::PdGravity,
        Gains {
            kp,
            kd: V2::from([6.0, 2.0]),
        },
        set_point,
    );
    let input = ClosedLoop::new(&ctl, &arm);
    // A fixed-step scheme chatters around qd = 0 and creeps at a rate ~ dt: dt = 0.1 ms.
    let config = SimConfig::new(IntegratorKind::Rk4, 1e-4, 10.0, hanging(), V2::zeros());
    let traj = simulate(&arm, &input, &config).unwrap();
    let s = traj.samples();
    let last = s.last().unwrap();
    let e = target - last.q;
    let (_, c) = arm.friction_coefficients();
    // Stopped: over the last second the arm does not move (beyond the chatter).
    let tail = &s[s.len() - 10_000..];
    let drift = tail
        .iter()
        .map(|x| (x.q - last.q).amax())
        .fold(0.0, f64::max);
    println!(
        "pd-gravity, Coulomb friction: e = [{:.4}, {:.4}] rad, |Kp e| = [{:.3}, {:.3}] N m \
         (band c = [{}, {}]), drift over the last 1 s {drift:.2e} rad",
        e[0],
        e[1],
        (kp[0] * e[0]).abs(),
        (kp[1] * e[1]).abs(),
        c[0],
        c[1]
    );
    assert!(drift < 5e-4, "still moving: {drift}");
    // Stiction holds it visibly off the target.
    assert!(e.amax() > 5e-3, "{e}");
    for i in 0..2 {
        assert!(
            (kp[i] * e[i]).abs() <= c[i] * 1.02,
            "joint {}: |Kp e| = {} above c = {}",
            i + 1,
            (kp[i] * e[i]).abs(),
            c[i]
        );
    }

    // With stick-slip friction the arm sticks for good (no chatter, no creep), at dt = 1 ms,
    // inside the same band.
    let mut config = SimConfig::new(IntegratorKind::Rk4, 1e-3, 10.0, hanging(), V2::zeros());
    config.friction = robot_sim::FrictionModel::StickSlip;
    let traj = simulate(&arm, &input, &config).unwrap();
    let s = traj.samples();
    let last = s.last().unwrap();
    let e = target - last.q;
    let drift = s[s.len() - 1000..]
        .iter()
        .map(|x| (x.q - last.q).amax())
        .fold(0.0, f64::max);
    println!(
        "pd-gravity, stick-slip friction: e = [{:.4}, {:.4}] rad, |Kp e| = [{:.3}, {:.3}] N m, \
         drift over the last 1 s {drift:.2e} rad",
        e[0],
        e[1],
        (kp[0] * e[0]).abs(),
        (kp[1] * e[1]).abs(),
    );
    assert!(drift < 1e-9, "still moving: {drift}");
    assert!(e.amax() > 5e-3, "{e}");
    for i in 0..2 {
        assert!(
            (kp[i] * e[i]).abs() <= c[i] * (1.0 + 1e-9),
            "joint {}",
            i + 1
        );
    }
}

#[test]
fn plain_pd_keeps_the_steady_state_error_g_over_kp() {
    let mut arm = Planar2R::default();
    arm.params.c1 = 0.0;
    arm.params.c2 = 0.0;
    let target = horizontal();
    let set_point = Profile::point_to_point(Shape::Quintic, target, target, 0.0, 1.0).unwrap();
    let kp = V2::from([100.0, 100.0]);
    let ctl = Tracker::new(
        Law::Pd,
        Gains {
            kp,
            kd: V2::from([20.0, 20.0]),
        },
        set_point,
    );
    let input = ClosedLoop::new(&ctl, &arm);
    let config = SimConfig::new(IntegratorKind::Rk4, 1e-3, 15.0, hanging(), V2::zeros());
    let traj = simulate(&arm, &input, &config).unwrap();
    let last = traj.last().unwrap();
    let e = target - last.q;
    // At rest Kp e = g(q): the error that gravity leaves.
    let predicted = arm.gravity(&last.q).component_div(&kp);
    println!(
        "plain pd: e = [{:.5}, {:.5}] rad, g(q)/Kp = [{:.5}, {:.5}] rad",
        e[0], e[1], predicted[0], predicted[1]
    );
    assert!(e[0] > 0.1, "a visible sag on joint 1: {}", e[0]);
    assert!((e - predicted).amax() < 1e-6, "{e} vs {predicted}");
    assert!(last.qd.amax() < 1e-6);
}

/// The controller's masses 20 % too large. Computed torque settles next to the target,
/// with the steady-state error its wrong gravity model leaves, `Kp e = M^(q)^-1 (g - g^)`
/// (no integral action), about 0.03 rad here; feedforward has no feedback to hold the arm
/// and it falls away from the path.
#[test]
fn with_20_percent_mass_mismatch_computed_torque_converges_and_feedforward_does_not() {
    let plant = Planar2R::default();
    let mut model = plant;
    model.params.m1 *= 1.2;
    model.params.m2 *= 1.2;
    let target = horizontal();
    let gains = Gains::critically_damped(10.0);
    let (ct, ctl) = run(
        &plant,
        &model,
        Law::ComputedTorque,
        gains,
        quintic(2.0),
        5.0,
    );
    let ct_stats = tracking_stats(&ct, &ctl.reference);
    let last = ct.last().unwrap();
    let ct_final = target - last.q;
    let predicted = (model.mass_matrix(&last.q).try_inverse().unwrap()
        * (plant.gravity(&last.q) - model.gravity(&last.q)))
    .component_div(&gains.kp);
    let (ff, ctl) = run(
        &plant,
        &model,
        Law::Feedforward,
        Gains::critically_damped(0.0),
        quintic(2.0),
        5.0,
    );
    let ff_stats = tracking_stats(&ff, &ctl.reference);
    let ff_final = (target - ff.last().unwrap().q).amax();
    println!(
        "20 % mass mismatch: computed torque max |e| = {:.4} rad, e(5 s) = [{:.5}, {:.5}] rad \
         (predicted [{:.5}, {:.5}]), |qd(5 s)| = {:.1e}; feedforward max |e| = {:.3} rad, \
         |e(5 s)| = {ff_final:.3} rad",
        ct_stats.max_error.iter().copied().fold(0.0, f64::max),
        ct_final[0],
        ct_final[1],
        predicted[0],
        predicted[1],
        last.qd.amax(),
        ff_stats.max_error.iter().copied().fold(0.0, f64::max),
    );
    // Computed torque: at rest, at the error the mismatch predicts, within 0.05 rad.
    assert!(last.qd.amax() < 1e-4, "settled: {}", last.qd);
    assert!(
        (ct_final - predicted).amax() < 1e-4,
        "{ct_final} vs {predicted}"
    );
    assert!(ct_stats.max_error.iter().all(|e| *e < 0.05));
    // Feedforward: far off.
    assert!(ff_final > 0.5, "feedforward: {ff_final}");
}

#[test]
fn torque_saturation_clips_every_joint() {
    let arm = Planar2R::default();
    let ctl = Tracker::new(Law::PdGravity, Gains::critically_damped(20.0), quintic(0.3));
    let limits = V2::from([12.0, 4.0]);
    let input = ClosedLoop::new(&ctl, &arm).with_limits(limits);
    let config = SimConfig::new(IntegratorKind::Rk4, 1e-3, 2.0, hanging(), V2::zeros());
    let traj = simulate(&arm, &input, &config).unwrap();
    let max1 = traj
        .torque_series(0)
        .iter()
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    let max2 = traj
        .torque_series(1)
        .iter()
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(max1 <= 12.0 && max2 <= 4.0, "{max1} {max2}");
    assert!(max1 == 12.0, "the limit is reached: {max1}");
}

#[test]
fn a_user_controller_is_a_closure() {
    let mut arm = Planar2R::default();
    arm.params.c1 = 0.0;
    arm.params.c2 = 0.0;
    let hold = V2::from([0.2, -0.3]);
    // Gravity compensation plus a stiff spring to `hold`.
    let ctl = move |_t: f64, q: &V2, qd: &V2, m: &dyn Dynamics<2>| {
        m.gravity(q) + (hold - q) * 200.0 - qd * 30.0
    };
    let input = ClosedLoop::new(&ctl, &arm);
    let config = SimConfig::new(IntegratorKind::Rk4, 1e-3, 5.0, hold, V2::zeros());
    let traj = simulate(&arm, &input, &config).unwrap();
    assert!((traj.last().unwrap().q - hold).amax() < 1e-9);
}

#[test]
#[cfg(feature = "text-torques")]
fn torque_expressions_see_the_gravity_terms() {
    let mut arm = Planar2R::default();
    arm.params.c1 = 0.0;
    arm.params.c2 = 0.0;
    let q0 = V2::from([0.4, -0.7]);
    let tau = ExprTorque::<2>::parse(&["g1", "g2"]).unwrap();
    assert!(tau.uses_gravity());
    let config = SimConfig::new(IntegratorKind::Rk4, 1e-3, 2.0, q0, V2::zeros());
    let traj = simulate(&arm, &tau.with_arm(&arm), &config).unwrap();
    assert!(
        (traj.last().unwrap().q - q0).amax() < 1e-12,
        "the arm is held"
    );
    // Gravity compensation plus a PD on joint 2.
    let tau = ExprTorque::<2>::parse(&["g1", "g2 + 10*(0.5 - q2) - 3*qd2"]).unwrap();
    let config = SimConfig::new(IntegratorKind::Rk4, 1e-3, 5.0, q0, V2::zeros());
    let traj = simulate(&arm, &tau.with_arm(&arm), &config).unwrap();
    let q2 = traj.last().unwrap().q[1];
    assert!((q2 - 0.5).abs() < 1e-3, "{q2}");
    // Without the arm, a clear error.
    let e = simulate(&arm, &tau, &config).unwrap_err().to_string();
    assert!(e.contains("need the arm"), "{e}");
    // Unknown beyond N.
    let e = ExprTorque::<2>::parse(&["g3", "0"])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown variable `g3`") && e.contains("g1..g2"),
        "{e}"
    );
}

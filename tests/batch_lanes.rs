//! Batched forward dynamics and RK4 over lanes against the scalar generated code: every lane
//! bit for bit, for L = 1, 2, 4 and 8, on arms of 2 to 12 joints (closed forms and
//! recursions, parameter structs and folded constants, a URDF).

use robot_sim::batch::{rk4_run_lanes, rk4_step_lanes};
use robot_sim::integrate::{System, rk4_step};
use robot_sim::lanes::{Lanes, lane, pack};
use robot_sim::models::{Planar2R, Planar3R};
use robot_sim::nalgebra::SVector;
use robot_sim::{BatchDynamics, ConstantTorque, Dynamics, DynamicsError, FrictionModel};

#[robot_sim::model("examples/models/puma560.toml")]
struct Puma;

#[robot_sim::model("examples/models/panda.toml", folded)]
struct PandaFolded;

#[robot_sim::model("examples/models/chain12.toml")]
struct Chain12;

#[robot_sim::model("examples/urdf/ur5_robot.urdf")]
struct Ur5;

fn xorshift(s: &mut u64) -> f64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    (*s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}

fn states<const N: usize, const L: usize>(seed: &mut u64, scale: f64) -> [SVector<f64, N>; L] {
    std::array::from_fn(|_| SVector::from_fn(|_, _| scale * xorshift(seed)))
}

fn bits<const N: usize>(v: &SVector<f64, N>) -> [u64; N] {
    std::array::from_fn(|i| v[i].to_bits())
}

fn lanes_match<const N: usize, const L: usize>(arm: &impl BatchDynamics<N>, seed: &mut u64) {
    for _ in 0..20 {
        let (q, qd, tau) = (
            states::<N, L>(seed, 3.0),
            states::<N, L>(seed, 2.0),
            states::<N, L>(seed, 5.0),
        );
        let qdd = arm
            .forward_dynamics_lanes(&pack(&q), &pack(&qd), &pack(&tau))
            .unwrap();
        for k in 0..L {
            let scalar = arm.forward_dynamics(&q[k], &qd[k], &tau[k]).unwrap();
            assert_eq!(
                bits(&lane(&qdd, k)),
                bits(&scalar),
                "{} lane {k} of {L}",
                arm.model_name()
            );
        }
        // One RK4 step of each lane: the scalar step with the same constant torque.
        let h = 1e-3;
        let (q1, qd1) = rk4_step_lanes(arm, &pack(&q), &pack(&qd), &pack(&tau), h).unwrap();
        for k in 0..L {
            let input = ConstantTorque(tau[k]);
            let system = System::new(arm, &input, FrictionModel::Exact);
            let (sq, sqd) = rk4_step(&system, 0.0, &q[k], &qd[k], h).unwrap();
            assert_eq!(
                bits(&lane(&q1, k)),
                bits(&sq),
                "{} rk4 q lane {k}",
                arm.model_name()
            );
            assert_eq!(
                bits(&lane(&qd1, k)),
                bits(&sqd),
                "{} rk4 qd lane {k}",
                arm.model_name()
            );
        }
    }
}

fn all_widths<const N: usize>(arm: &impl BatchDynamics<N>) {
    let mut seed = 0x9e37_79b9_7f4a_7c15;
    lanes_match::<N, 1>(arm, &mut seed);
    lanes_match::<N, 2>(arm, &mut seed);
    lanes_match::<N, 4>(arm, &mut seed);
    lanes_match::<N, 8>(arm, &mut seed);
}

#[test]
fn lecture_arm_lanes_equal_scalar() {
    all_widths(&Planar2R::default());
}

#[test]
fn planar_3r_lanes_equal_scalar() {
    all_widths(&Planar3R::default());
}

#[test]
fn puma_lanes_equal_scalar() {
    all_widths(&Puma::default());
}

#[test]
fn folded_panda_lanes_equal_scalar() {
    all_widths(&PandaFolded);
}

#[test]
fn chain12_lanes_equal_scalar() {
    // Unoptimized (this test crate's profile), 8 lanes of a 3,000-node program take more
    // stack than a test thread's 2 MB: every temporary has a slot of its own.
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(|| all_widths(&Chain12::default()))
        .unwrap()
        .join()
        .unwrap();
}

#[test]
fn ur5_urdf_lanes_equal_scalar() {
    all_widths(&Ur5::default());
}

#[test]
fn the_failing_lane_is_named_with_the_scalar_error() {
    let arm = Planar2R::default();
    let mut q = [SVector::<f64, 2>::new(0.1, 0.2); 4];
    q[2][1] = f64::NAN;
    let zero = pack(&[SVector::<f64, 2>::zeros(); 4]);
    let err = arm
        .forward_dynamics_lanes(&pack(&q), &zero, &zero)
        .unwrap_err();
    let scalar = arm
        .forward_dynamics(&q[2], &SVector::zeros(), &SVector::zeros())
        .unwrap_err();
    // (NaN != NaN, so the values compare as printed.)
    assert_eq!(err.lane, 2);
    assert_eq!(err.error.to_string(), scalar.to_string());
    assert!(
        matches!(scalar, DynamicsError::NonFinite { .. }),
        "{scalar}"
    );
    assert!(err.to_string().starts_with("lane 2: "), "{err}");
}

#[test]
fn a_run_of_lanes_is_the_scalar_run() {
    let arm = Puma::default();
    let mut seed = 7;
    let (q, qd, tau) = (
        states::<6, 4>(&mut seed, 1.0),
        states::<6, 4>(&mut seed, 1.0),
        states::<6, 4>(&mut seed, 1.0),
    );
    let (qn, qdn) = rk4_run_lanes(&arm, (pack(&q), pack(&qd)), &pack(&tau), 1e-3, 200).unwrap();
    for k in 0..4 {
        let input = ConstantTorque(tau[k]);
        let system = System::new(&arm, &input, FrictionModel::Exact);
        let (mut sq, mut sqd) = (q[k], qd[k]);
        for _ in 0..200 {
            (sq, sqd) = rk4_step(&system, 0.0, &sq, &sqd, 1e-3).unwrap();
        }
        assert_eq!(bits(&lane(&qn, k)), bits(&sq));
        assert_eq!(bits(&lane(&qdn, k)), bits(&sqd));
    }
    let _: Lanes<4> = qn[0];
}

#[cfg(feature = "sweeps")]
#[test]
fn a_sweep_over_lanes_gives_each_state_its_scalar_result_in_order() {
    let arm = Puma::default();
    let mut seed = 11;
    // 11 states: two groups of 4 and a short one of 3; state 5 cannot be integrated.
    let mut cases: Vec<[SVector<f64, 6>; 3]> =
        (0..11).map(|_| states::<6, 3>(&mut seed, 1.0)).collect();
    cases[5][0][3] = f64::INFINITY;
    let out = robot_sim::sweep::rk4_final_states::<6, 4, _>(&arm, &cases, 1e-3, 50, 2).unwrap();
    assert_eq!(out.len(), cases.len());
    for (k, (case, got)) in cases.iter().zip(&out).enumerate() {
        let input = ConstantTorque(case[2]);
        let system = System::new(&arm, &input, FrictionModel::Exact);
        let (mut q, mut qd) = (case[0], case[1]);
        let mut failed = None;
        for _ in 0..50 {
            match rk4_step(&system, 0.0, &q, &qd, 1e-3) {
                Ok(s) => (q, qd) = s,
                Err(e) => {
                    failed = Some(e.to_string());
                    break;
                }
            }
        }
        match (got, failed) {
            (Ok((gq, gqd)), None) => {
                assert_eq!(bits(gq), bits(&q), "state {k}");
                assert_eq!(bits(gqd), bits(&qd), "state {k}");
            }
            (Err(e), Some(f)) => assert_eq!(e.to_string(), f, "state {k}"),
            (g, f) => panic!("state {k}: sweep {g:?}, scalar {f:?}"),
        }
    }
    assert!(out[5].is_err());
}

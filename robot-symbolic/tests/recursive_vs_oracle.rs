//! The recursive programs of 7- to 20-joint random arms against an independent numeric
//! spatial-vector implementation (tests/oracle), and their own identities: dM/dt - 2C
//! skew-symmetric, fd(id(qdd)) = qdd, and the power balance of the energies.

mod oracle;

use oracle::random_arm::{ArbArm, arb_arm, arb_framed_arm, random_state};
use oracle::{NumArm, rel_err};
use proptest::prelude::*;
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::{Budget, Program, Programs, Strategy, choose};
use robot_symbolic::model::Model;
use std::collections::HashMap;

struct Tapes<'a> {
    ps: &'a Programs,
    params: HashMap<String, f64>,
}

impl Tapes<'_> {
    fn run(&self, p: &Program, q: &[f64], qd: &[f64], u: &[f64]) -> Vec<f64> {
        let t = p.tape();
        let mut inputs: Vec<f64> = t.params().iter().map(|n| self.params[n]).collect();
        inputs.extend_from_slice(q);
        inputs.extend_from_slice(qd);
        if t.uses_u() {
            inputs.extend_from_slice(u);
        }
        let mut out = vec![0.0; t.output_len()];
        let mut scratch = vec![0.0; t.scratch_len()];
        t.eval(&inputs, &mut out, &mut scratch);
        out
    }
}

fn flat(m: &[Vec<f64>]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn check_arm(arm: &ArbArm, folded: bool) -> Result<(), TestCaseError> {
    let model = Model::parse(&arm.toml, "random.toml").unwrap().model;
    check_model(&model, arm, folded, Strategy::Auto)
}

fn check_model(
    model: &Model,
    arm: &ArbArm,
    folded: bool,
    strategy: Strategy,
) -> Result<(), TestCaseError> {
    let n = model.joints.len();
    let mode = if folded {
        ParamMode::Folded(HashMap::new())
    } else {
        ParamMode::Symbolic
    };
    let choice = choose(model, &mode, strategy).unwrap();
    if strategy == Strategy::Auto && !choice.closed_form.is_empty() {
        // The automatic strategy takes a closed form only where it was derived within its
        // budget (a large arm of mostly prismatic joints has a cheap one), never past it.
        prop_assert!(
            choice.closed_form_units <= Budget::AUTO.units,
            "closed form beyond the automatic budget: {} units",
            choice.closed_form_units
        );
    }
    let tapes = Tapes {
        ps: &choice.programs,
        params: model.parameter_map(),
    };
    let ps = tapes.ps;
    let num = NumArm::from_model(model, &HashMap::new());
    for k in 0..3 {
        let (q, qd, qdd) = random_state(arm.seed.wrapping_add(k), n);
        let m = tapes.run(&ps.mass_matrix, &q, &qd, &[]);
        let tol = 1e-9;
        let what = format!("{} joints, {}, folded {folded}", n, arm.dh);
        prop_assert!(
            rel_err(&m, &flat(&num.mass_matrix(&q)), 1e-12) < tol,
            "M {what}"
        );
        // Terms that vanish exactly (V and C of a single joint, g along its axis) are
        // compared at a thousandth of the arm's inertia scale: the oracle's rounding there
        // is 1e-17, not zero.
        let floor = (1e-3 * oracle::max_abs(&m)).max(1e-9);
        let v = tapes.run(&ps.other_effects, &q, &qd, &[]);
        let v_ref = num.other_effects(&q, &qd);
        prop_assert!(
            rel_err(&v, &v_ref, floor) < tol,
            "V {what}: {v:?} vs the oracle's {v_ref:?}\n{}",
            arm.toml
        );
        let g = tapes.run(&ps.gravity, &q, &qd, &[]);
        prop_assert!(rel_err(&g, &num.gravity(&q), floor) < tol, "g {what}");
        let c = tapes.run(&ps.coriolis_matrix, &q, &qd, &[]);
        let c_ref = num.coriolis_matrix(&q, &qd);
        prop_assert!(rel_err(&c, &flat(&c_ref), floor) < tol, "C {what}");
        let tau = tapes.run(&ps.inverse_dynamics, &q, &qd, &qdd);
        let tau_ref = num.inverse_dynamics(&q, &qd, &qdd);
        prop_assert!(rel_err(&tau, &tau_ref, 1e-9) < tol, "id {what}");
        let fd = tapes.run(&ps.forward_dynamics, &q, &qd, &tau_ref);
        prop_assert!(rel_err(&fd[..n], &qdd, 1.0) < 1e-7, "fd(id(qdd)) {what}");
        let fd_ref = num.forward_dynamics(&q, &qd, &tau_ref);
        prop_assert!(rel_err(&fd[..n], &fd_ref, 1.0) < 1e-7, "fd vs ABA {what}");
        let terms = tapes.run(&ps.terms, &q, &qd, &[]);
        let nn = n * n;
        prop_assert!(rel_err(&terms[..nn], &m, 1e-12) < 1e-12, "terms M {what}");
        prop_assert!(
            rel_err(&terms[nn..nn + n], &v, 1e-9) < 1e-12,
            "terms V {what}"
        );
        let ke = tapes.run(&ps.kinetic_energy, &q, &qd, &[])[0];
        let pe = tapes.run(&ps.potential_energy, &q, &qd, &[])[0];
        prop_assert!(
            (ke - num.kinetic_energy(&q, &qd)).abs() < 1e-9 * ke.abs().max(1.0),
            "T {what}"
        );
        prop_assert!(
            (pe - num.potential_energy(&q)).abs() < 1e-9 * pe.abs().max(1.0),
            "P {what}"
        );
        let jp = tapes.run(&ps.joint_positions, &q, &qd, &[]);
        let jp_ref: Vec<f64> = num.joint_positions(&q).into_iter().flatten().collect();
        prop_assert!(rel_err(&jp, &jp_ref, 1.0) < 1e-12, "positions {what}");
        let pose = tapes.run(&ps.end_effector_pose, &q, &qd, &[]);
        let (r, p) = num.end_effector_pose(&q);
        let mut pose_ref: Vec<f64> = r.iter().flatten().copied().collect();
        pose_ref.extend(p);
        prop_assert!(rel_err(&pose, &pose_ref, 1.0) < 1e-12, "pose {what}");
        // dM/dt - 2C skew-symmetric, with dM/dt by central differences of the M program.
        let h = 1e-6;
        let shifted = |s: f64| -> Vec<f64> {
            let qs: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + s * h * b).collect();
            tapes.run(&ps.mass_matrix, &qs, &qd, &[])
        };
        let (mp, mm) = (shifted(1.0), shifted(-1.0));
        let mdot: Vec<f64> = mp
            .iter()
            .zip(&mm)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect();
        let scale = mdot.iter().fold(1.0_f64, |s, x| s.max(x.abs()));
        for i in 0..n {
            for j in 0..n {
                let nij = mdot[i * n + j] - 2.0 * c[i * n + j];
                let nji = mdot[j * n + i] - 2.0 * c[j * n + i];
                prop_assert!((nij + nji).abs() < 1e-6 * scale, "skew {what} ({i},{j})");
            }
        }
        // Power balance: d(T + P)/dt = qd . (tau - F) along the motion that fd gives.
        let f = tapes.run(&ps.friction, &q, &qd, &[]);
        let power: f64 = (0..n).map(|i| qd[i] * (tau_ref[i] - f[i])).sum();
        let energy = |s: f64| {
            let qs: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + s * h * b).collect();
            let qds: Vec<f64> = qd.iter().zip(&qdd).map(|(a, b)| a + s * h * b).collect();
            tapes.run(&ps.kinetic_energy, &qs, &qds, &[])[0]
                + tapes.run(&ps.potential_energy, &qs, &qds, &[])[0]
        };
        let de = (energy(1.0) - energy(-1.0)) / (2.0 * h);
        prop_assert!(
            (de - power).abs() < 1e-5 * power.abs().max(1.0),
            "power {what}: {de} vs {power}"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn large_random_arms_match_the_oracle(arm in arb_arm(7..=20), folded in any::<bool>()) {
        check_arm(&arm, folded)?;
    }

    #[test]
    fn random_framed_arms_match_the_oracle(arm in arb_framed_arm(1..=14), folded in any::<bool>()) {
        let model = Model::parse(&arm.toml, "random.toml").unwrap().model;
        check_model(&model, &arm, folded, Strategy::Recursive)?;
    }
}

#[test]
fn every_size_from_7_to_20_both_conventions() {
    for n in 7..=20 {
        for (k, dh) in ["standard", "modified"].into_iter().enumerate() {
            let seed = 1000 + 31 * n as u64 + k as u64;
            let toml = oracle::random_arm::random_arm_toml(seed, n, dh, n % 2 == 0);
            let arm = ArbArm {
                toml,
                n,
                dh,
                prismatic: n % 2 == 0,
                seed,
            };
            check_arm(&arm, n % 3 == 0).unwrap();
        }
    }
    // Both forward-dynamics algorithms were checked above: CRBA + L D L^T for the shorter
    // chains, the articulated-body algorithm (its pivot outputs are `dscale`) for the longer.
    let kind = |n: usize| {
        let toml = oracle::random_arm::random_arm_toml(7, n, "standard", false);
        let model = Model::parse(&toml, "random.toml").unwrap().model;
        let ps = choose(&model, &ParamMode::Symbolic, Strategy::Auto)
            .unwrap()
            .programs;
        ps.forward_dynamics.outputs()[2 * n].name.clone()
    };
    assert_eq!(kind(7), "mdiag1");
    assert_eq!(kind(20), "dscale1");
}

#[test]
fn the_frames_fixture_matches_the_oracle() {
    // Axes along x, y and -z and a tilted one, exact, snapped and general rpy angles, a
    // prismatic joint along a tilted axis and a DH row between frames.
    let path = format!("{}/tests/fixtures/frames.toml", env!("CARGO_MANIFEST_DIR"));
    let model = Model::load(std::path::Path::new(&path)).unwrap().model;
    for (seed, folded) in [(1, false), (2, true)] {
        let arm = ArbArm {
            toml: String::new(),
            n: model.joints.len(),
            dh: "frames.toml",
            prismatic: true,
            seed,
        };
        for strategy in [Strategy::Recursive, Strategy::Auto] {
            check_model(&model, &arm, folded, strategy).unwrap();
        }
    }
}

#[test]
fn a_mostly_prismatic_7_joint_arm_may_take_a_closed_form_and_still_matches() {
    // Found by proptest: five prismatic joints of seven make the closed form cheap enough
    // for the automatic strategy; the programs must still match the oracle.
    let seed = 1_199_411_765_812_206_752;
    let arm = ArbArm {
        toml: oracle::random_arm::random_arm_toml(seed, 7, "standard", true),
        n: 7,
        dh: "standard",
        prismatic: true,
        seed,
    };
    check_arm(&arm, false).unwrap();
}

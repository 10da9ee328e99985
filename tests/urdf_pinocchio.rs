//! Real robots' URDF files against Pinocchio 4.1's own URDF parser: M, V, g, C, inverse and
//! forward dynamics, the end-effector pose and its Jacobian at 30 states per robot, from
//! the committed fixtures of tests/fixtures/urdf (see its README for how they were made).
//!
//! Pinocchio's rnea and aba know no friction; the URDFs' `<dynamics damping friction>` are
//! added here from the fixture's own copy of them (b qd + c sign(qd)), independently of the
//! model. Both strategies (closed form where it is derived, recursion) are checked.

use robot_sim::symbolic::ParamMode;
use robot_sim::symbolic::codegen::{Program, Strategy, choose};
use robot_sim::symbolic::model::Model;
use serde_json::Value;
use std::path::Path;

const FIXTURES: &[&str] = &[
    "ur5_robot",
    "panda",
    "double_pendulum",
    "xarm7",
    "lumping",
    "axes_test",
];

/// Pinocchio's figures are compared to 1e-9, relative to 1 or to the figure's size.
const TOL: f64 = 1e-9;

fn repo(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("not a number: {x}")))
        .collect()
}

fn matf(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().flat_map(vecf).collect()
}

fn run(p: &Program, params: &[f64], q: &[f64], qd: &[f64], u: &[f64]) -> Vec<f64> {
    let t = p.tape();
    let mut inputs = params[..t.params().len()].to_vec();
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

fn close(what: &str, ours: &[f64], theirs: &[f64]) -> f64 {
    assert_eq!(ours.len(), theirs.len(), "{what}: lengths");
    let mut worst = 0.0_f64;
    for (k, (a, b)) in ours.iter().zip(theirs).enumerate() {
        let err = (a - b).abs() / b.abs().max(1.0);
        worst = worst.max(err);
        assert!(err <= TOL, "{what}[{k}]: ours {a}, Pinocchio {b}");
    }
    worst
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

fn check(name: &str, strategy: Strategy) -> f64 {
    let text = std::fs::read_to_string(repo(&format!("tests/fixtures/urdf/{name}.json"))).unwrap();
    let fx: Value = serde_json::from_str(&text).unwrap();
    let urdf = repo(fx["urdf"].as_str().unwrap());
    // Like with like: the chain to the fixture's frame (its `tip`, else its `ee_frame`, the
    // last movable joint's child, which the generator used; robot-sim's default tip may lie
    // past it, at a tool frame such as the xArm7's `link_eef`).
    let tip = fx["tip"].as_str().or(fx["ee_frame"].as_str());
    let model = Model::load_with(Path::new(&urdf), tip)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .model;
    let n = fx["nq"].as_u64().unwrap() as usize;
    assert_eq!(model.joints.len(), n, "{name}: joints");
    let names: Vec<&str> = fx["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(
        model
            .joints
            .iter()
            .map(|j| j.name.as_str())
            .collect::<Vec<_>>(),
        names,
        "{name}"
    );
    let (damping, friction) = (vecf(&fx["damping"]), vecf(&fx["friction"]));
    let choice = choose(&model, &ParamMode::Symbolic, strategy).unwrap();
    let (ps, kin) = (&choice.programs, &choice.kinematics);
    let params: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
    let mut worst = 0.0_f64;
    for (s, st) in fx["states"].as_array().unwrap().iter().enumerate() {
        let at = format!("{name} ({strategy:?}) state {s}");
        let (q, qd, qdd, tau) = (
            vecf(&st["q"]),
            vecf(&st["qd"]),
            vecf(&st["qdd"]),
            vecf(&st["tau"]),
        );
        let fric: Vec<f64> = (0..n)
            .map(|i| damping[i] * qd[i] + friction[i] * sign(qd[i]))
            .collect();
        let r = |p: &Program, u: &[f64]| run(p, &params, &q, &qd, u);
        worst = worst.max(close(
            &format!("{at} M"),
            &r(&ps.mass_matrix, &[]),
            &matf(&st["M"]),
        ));
        worst = worst.max(close(
            &format!("{at} V"),
            &r(&ps.other_effects, &[]),
            &vecf(&st["V"]),
        ));
        worst = worst.max(close(
            &format!("{at} g"),
            &r(&ps.gravity, &[]),
            &vecf(&st["g"]),
        ));
        worst = worst.max(close(
            &format!("{at} C"),
            &r(&ps.coriolis_matrix, &[]),
            &matf(&st["C"]),
        ));
        worst = worst.max(close(&format!("{at} F"), &r(&ps.friction, &[]), &fric));
        let id: Vec<f64> = r(&ps.inverse_dynamics, &qdd)
            .iter()
            .zip(&fric)
            .map(|(t, f)| t - f)
            .collect();
        worst = worst.max(close(&format!("{at} rnea"), &id, &vecf(&st["rnea"])));
        let with_friction: Vec<f64> = tau.iter().zip(&fric).map(|(t, f)| t + f).collect();
        let fd = r(&ps.forward_dynamics, &with_friction);
        worst = worst.max(close(&format!("{at} aba"), &fd[..n], &vecf(&st["aba"])));
        let pose = r(&kin.end_effector_pose, &[]);
        worst = worst.max(close(
            &format!("{at} ee rotation"),
            &pose[..9],
            &matf(&st["ee_rotation"]),
        ));
        worst = worst.max(close(
            &format!("{at} ee position"),
            &pose[9..12],
            &vecf(&st["ee_position"]),
        ));
        // The dynamics programs' own end-effector pose is the same frame.
        close(
            &format!("{at} ee pose (dynamics)"),
            &r(&ps.end_effector_pose, &[]),
            &pose,
        );
        worst = worst.max(close(
            &format!("{at} J"),
            &r(&kin.jacobian, &[]),
            &matf(&st["jacobian"]),
        ));
    }
    eprintln!("{name} ({strategy:?}): worst relative difference {worst:.1e}");
    worst
}

#[test]
fn every_shipped_urdf_agrees_with_pinocchio() {
    for name in FIXTURES {
        check(name, Strategy::Auto);
    }
}

#[test]
fn the_recursion_alone_agrees_with_pinocchio() {
    for name in FIXTURES {
        check(name, Strategy::Recursive);
    }
}

#[test]
fn the_closed_form_agrees_with_pinocchio_on_the_small_arms() {
    for name in ["double_pendulum", "lumping", "axes_test"] {
        check(name, Strategy::ClosedForm);
    }
}

//! Issue 9: the models imported from URDF against Pinocchio 4.1's dynamics of the same files
//! (tests/fixtures/urdf/*.json): M(q), V(q, qd), g(q) and the end-effector pose at 30 states,
//! evaluated from the recursive programs' tapes.

use robot_symbolic::ParamMode;
use robot_symbolic::codegen::{Program, Strategy, choose};
use robot_symbolic::model::Model;
use serde_json::Value;
use std::path::Path;

fn repo(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

/// Evaluates a program's tape at (params, q, qd).
fn eval(p: &Program, params: &[f64], q: &[f64], qd: &[f64]) -> Vec<f64> {
    let t = p.tape();
    let mut inputs: Vec<f64> = params[..t.params().len()].to_vec();
    inputs.extend_from_slice(q);
    inputs.extend_from_slice(qd);
    if t.uses_u() {
        inputs.extend(std::iter::repeat_n(0.0, q.len()));
    }
    let mut out = vec![0.0; t.output_len()];
    let mut scratch = vec![0.0; t.scratch_len()];
    t.eval(&inputs, &mut out, &mut scratch);
    out
}

fn floats(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(items) => items.iter().flat_map(floats).collect(),
        other => vec![other.as_f64().unwrap()],
    }
}

fn check(fixture: &str) {
    let fx: Value = serde_json::from_str(
        &std::fs::read_to_string(repo(&format!("tests/fixtures/urdf/{fixture}.json"))).unwrap(),
    )
    .unwrap();
    let urdf = fx["urdf"].as_str().unwrap();
    let source = std::fs::read_to_string(repo(urdf)).unwrap();
    // Like with like: the chain to the fixture's frame (its `tip`, else its `ee_frame`, the
    // last movable joint's child: the default tip may lie past it, at a tool frame).
    let tip = fx["tip"].as_str().or(fx["ee_frame"].as_str());
    let model = Model::parse_urdf(&source, urdf, tip).unwrap().model;
    let programs = choose(&model, &ParamMode::Symbolic, Strategy::Recursive)
        .unwrap()
        .programs;
    let params: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
    let mut worst = 0.0_f64;
    for (s, state) in fx["states"].as_array().unwrap().iter().enumerate() {
        let q = floats(&state["q"]);
        let qd = floats(&state["qd"]);
        let mut pose = floats(&state["ee_rotation"]);
        pose.extend(floats(&state["ee_position"]));
        for (what, program, want) in [
            ("M", &programs.mass_matrix, floats(&state["M"])),
            ("V", &programs.other_effects, floats(&state["V"])),
            ("g", &programs.gravity, floats(&state["g"])),
            ("pose", &programs.end_effector_pose, pose),
        ] {
            let got = eval(program, &params, &q, &qd);
            assert_eq!(got.len(), want.len(), "{fixture} {what}");
            let scale = want.iter().fold(1e-3_f64, |m, x| m.max(x.abs()));
            for (k, (x, y)) in got.iter().zip(&want).enumerate() {
                let rel = (x - y).abs() / scale;
                worst = worst.max(rel);
                assert!(
                    rel < 1e-9,
                    "{fixture} state {s} {what}[{k}]: ours {x}, Pinocchio {y}"
                );
            }
        }
    }
    eprintln!("{fixture}: worst relative difference {worst:.1e}");
}

#[test]
fn lumping_and_axes_arms() {
    check("lumping");
    check("axes_test");
    check("double_pendulum");
}

#[test]
fn ur5() {
    check("ur5_robot");
}

#[test]
fn panda_to_its_hand() {
    check("panda");
}

#[test]
fn xarm7() {
    check("xarm7");
}

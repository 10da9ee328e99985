//! The machine code against the tape interpreter: equal bits for every program of every
//! model file in the repository, at 1,000 random states each (the JIT emits the tape's
//! operations in the tape's order and calls the same libm functions).
#![cfg(feature = "jit")]

mod common;

use std::mem::MaybeUninit;

use robot_model::jit::{JitOptions, compile};
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::recursive::kinematics;
use robot_symbolic::codegen::{Program, Strategy, choose};
use robot_symbolic::derive::Arm;
use robot_symbolic::model::Model;

/// Every program of `model` under `strategy`, named.
fn programs(model: &Model, strategy: Strategy) -> Vec<(String, Program)> {
    let choice = choose(model, &ParamMode::Symbolic, strategy).unwrap();
    let arm = Arm::new(model, &ParamMode::Symbolic).unwrap();
    let kin = kinematics::programs(&arm);
    let mut out: Vec<(String, Program)> = choice
        .programs
        .named()
        .iter()
        .map(|(n, p)| (n.to_string(), (*p).clone()))
        .collect();
    out.push(("link_poses".into(), kin.link_poses));
    out.push(("kinematics end_effector_pose".into(), kin.end_effector_pose));
    out.push(("jacobian".into(), kin.jacobian));
    out.push(("jacobian_dot_qd".into(), kin.jacobian_dot_qd));
    out
}

/// Compiles `ps` with `opts` and compares each with its tape at `states` random states.
fn compare(label: &str, model: &Model, ps: &[(String, Program)], opts: JitOptions, states: usize) {
    let list: Vec<&Program> = ps.iter().map(|(_, p)| p).collect();
    let jits = compile(&list, opts).unwrap();
    let n = model.joints.len();
    let mut stream = common::Stream::new(n as u64 + ps.len() as u64);
    for ((name, p), jit) in ps.iter().zip(&jits) {
        let tape = p.tape();
        let params: Vec<f64> = tape
            .params()
            .iter()
            .map(|name| model.parameter(name).unwrap().value)
            .collect();
        let mut scratch = vec![0.0; tape.scratch_len()];
        tape.eval_params(&params, &mut scratch);
        let pre = scratch[..p.param_prefix()].to_vec();
        let mut want = vec![0.0; tape.output_len()];
        let mut buf = vec![MaybeUninit::uninit(); tape.output_len()];
        for k in 0..states {
            let (q, qd, u) = (stream.vec(n), stream.vec(n), stream.vec(n));
            tape.eval_state(&q, &qd, &u, &mut want, &mut scratch);
            let got = jit.eval(&pre, &q, &qd, &u, &mut buf);
            for (j, (a, b)) in got.iter().zip(&want).enumerate() {
                assert!(
                    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "{label}: {name} output {j} ({}) at state {k}: jit {a:e}, tape {b:e} \
                     ({} pieces)",
                    p.outputs()[j].name,
                    jit.pieces()
                );
            }
        }
    }
}

#[test]
fn every_program_of_every_model_file_gives_the_tapes_bits() {
    for (label, model) in common::every_model() {
        let ps = programs(&model, Strategy::Auto);
        compare(&label, &model, &ps, JitOptions::default(), 1000);
    }
}

#[test]
fn programs_cut_into_pieces_give_the_same_bits() {
    // Small pieces: many values cross from one to the next through the spill buffer.
    let models = common::every_model();
    for (label, model) in models.iter().filter(|(l, _)| {
        l.ends_with("puma560.toml") || l.ends_with("chain12.toml") || l.contains("xarm7")
    }) {
        let ps = programs(model, Strategy::Auto);
        for max_nodes in [5, 300] {
            let opts = JitOptions {
                max_nodes,
                ..JitOptions::default()
            };
            compare(label, model, &ps, opts, 50);
        }
    }
}

#[test]
fn the_closed_form_and_unoptimized_code_give_the_same_bits() {
    for (label, model) in common::every_model()
        .iter()
        .filter(|(_, m)| m.joints.len() <= 3)
    {
        let ps = programs(model, Strategy::ClosedForm);
        compare(label, model, &ps, JitOptions::default(), 1000);
        let opts = JitOptions {
            optimize: false,
            ..JitOptions::default()
        };
        compare(label, model, &ps, opts, 200);
    }
}

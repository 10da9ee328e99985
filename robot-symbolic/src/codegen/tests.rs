//! The tape against the symbolic core's evaluation, and the shape of the programs.

use super::*;
use crate::expr::EvalContext;
use crate::lowering::ParamMode;
use crate::model::Model;
use crate::{Equations, Method};
use std::collections::HashMap;

fn xorshift(s: &mut u64) -> f64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

fn model(file: &str) -> Model {
    let path = format!("{}/../models/{file}", env!("CARGO_MANIFEST_DIR"));
    Model::load(std::path::Path::new(&path)).unwrap().model
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * scale.max(a.abs()).max(b.abs()).max(1e-300)
}

fn exprs_of<'e>(eq: &'e Equations, which: &str) -> Vec<&'e Expr> {
    let n = eq.dof();
    let flat = |m: &'e [Vec<Expr>]| m.iter().flatten().collect::<Vec<_>>();
    match which {
        "mass_matrix" => flat(&eq.mass_matrix),
        "coriolis_matrix" => flat(&eq.coriolis),
        "other_effects" => eq.other_effects.iter().collect(),
        "gravity" => eq.gravity.iter().collect(),
        "friction" => eq.friction.iter().collect(),
        "friction_coefficients" => eq.viscous.iter().chain(&eq.coulomb).collect(),
        "terms" => {
            let mut v = flat(&eq.mass_matrix);
            v.extend(
                eq.other_effects
                    .iter()
                    .chain(&eq.gravity)
                    .chain(&eq.friction),
            );
            assert_eq!(v.len(), n * n + 3 * n);
            v
        }
        "kinetic_energy" => vec![&eq.kinetic_energy],
        "potential_energy" => vec![&eq.potential_energy],
        "joint_positions" => eq.joint_positions.iter().flatten().collect(),
        _ => unreachable!(),
    }
}

fn check_tapes(file: &str, mode: ParamMode, overrides: HashMap<String, f64>) {
    check_tapes_at(file, mode, overrides, 1000);
}

fn check_tapes_at(file: &str, mode: ParamMode, overrides: HashMap<String, f64>, states: usize) {
    let m = model(file);
    let eq = Equations::derive(&m, &mode, Method::NewtonEuler).unwrap();
    let ps = program_for(&eq);
    let (params, const_angles) = eq.symbols.values(&overrides).unwrap();
    let n = eq.dof();
    let all = [
        ("mass_matrix", &ps.mass_matrix),
        ("other_effects", &ps.other_effects),
        ("coriolis_matrix", &ps.coriolis_matrix),
        ("gravity", &ps.gravity),
        ("friction", &ps.friction),
        ("friction_coefficients", &ps.friction_coefficients),
        ("terms", &ps.terms),
        ("kinetic_energy", &ps.kinetic_energy),
        ("potential_energy", &ps.potential_energy),
        ("joint_positions", &ps.joint_positions),
    ];
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    for (name, prog) in all {
        let tape = prog.tape();
        let exprs = exprs_of(&eq, name);
        assert_eq!(tape.output_len(), exprs.len(), "{name}");
        let mut inputs: Vec<f64> = tape
            .params()
            .iter()
            .map(|p| {
                overrides
                    .get(p)
                    .copied()
                    .unwrap_or(m.parameter(p).unwrap().value)
            })
            .collect();
        let np = inputs.len();
        inputs.resize(np + 2 * n, 0.0);
        let mut out = vec![0.0; tape.output_len()];
        let mut scratch = vec![0.0; tape.scratch_len()];
        for state in 0..states {
            for i in 0..n {
                inputs[np + i] = (xorshift(&mut seed) * 2.0 - 1.0) * std::f64::consts::PI;
                // Every tenth state has joints at rest: sign(0) = 0.
                inputs[np + n + i] = if state % 10 == 0 {
                    0.0
                } else {
                    (xorshift(&mut seed) * 2.0 - 1.0) * 3.0
                };
            }
            tape.eval(&inputs, &mut out, &mut scratch);
            let ctx = EvalContext {
                params: params.clone(),
                const_angles: const_angles.clone(),
                q: inputs[np..np + n].to_vec(),
                qd: inputs[np + n..].to_vec(),
            };
            for (k, e) in exprs.iter().enumerate() {
                let want = e.eval(&ctx);
                assert!(
                    close(out[k], want, e.magnitude(&ctx)),
                    "{file} {name}[{k}] at {:?}: tape {} != {want}",
                    &inputs[np..],
                    out[k]
                );
            }
        }
    }
}

#[test]
fn tape_matches_symbolic_evaluation() {
    for file in ["planar_2r.toml", "planar_3r.toml"] {
        check_tapes(file, ParamMode::Symbolic, HashMap::new());
        let changed: HashMap<String, f64> = [("m2".to_owned(), 1.7), ("g".to_owned(), 3.5)].into();
        check_tapes(file, ParamMode::Symbolic, changed.clone());
        check_tapes(file, ParamMode::Folded(HashMap::new()), HashMap::new());
        check_tapes(file, ParamMode::Folded(changed.clone()), changed);
    }
}

#[test]
fn tape_matches_symbolic_evaluation_on_a_six_joint_spatial_arm() {
    // The PUMA 560 (standard DH, decimal parameters, full inertia tensors): the tapes the
    // CLI simulates such files with, against the canonical expressions.
    let puma = "../examples/models/puma560.toml";
    check_tapes_at(puma, ParamMode::Symbolic, HashMap::new(), 20);
    check_tapes_at(puma, ParamMode::Folded(HashMap::new()), HashMap::new(), 20);
}

#[test]
fn tape_matches_symbolic_evaluation_on_a_mixed_arm() {
    // Prismatic joint, modified DH, constant angles, derived constants, tilted gravity.
    let mixed = "../robot-symbolic/tests/fixtures/mixed.toml";
    check_tapes_at(mixed, ParamMode::Symbolic, HashMap::new(), 200);
    let changed: HashMap<String, f64> =
        [("tw".to_owned(), -0.7), ("rho".to_owned(), 7800.0)].into();
    check_tapes_at(mixed, ParamMode::Symbolic, changed.clone(), 200);
    check_tapes_at(mixed, ParamMode::Folded(changed.clone()), changed, 200);
}

#[test]
fn hoisted_parameters_give_the_same_outputs() {
    let eq = Equations::derive(
        &model("planar_3r.toml"),
        &ParamMode::Symbolic,
        Method::NewtonEuler,
    )
    .unwrap();
    let tape = program_for(&eq).terms.tape();
    let params: Vec<f64> = (0..tape.params().len())
        .map(|i| 0.5 + i as f64 * 0.1)
        .collect();
    let (q, qd) = ([0.3, -1.2, 2.0], [0.5, 0.0, -1.0]);
    let mut inputs = params.clone();
    inputs.extend(q.iter().chain(&qd));
    let mut scratch = vec![0.0; tape.scratch_len()];
    let (mut a, mut b) = (vec![0.0; tape.output_len()], vec![0.0; tape.output_len()]);
    tape.eval(&inputs, &mut a, &mut scratch);
    scratch.fill(f64::NAN);
    tape.eval_params(&params, &mut scratch);
    tape.eval_state(&q, &qd, &[], &mut b, &mut scratch);
    tape.eval_state(&q, &qd, &[], &mut b, &mut scratch);
    assert_eq!(a, b);
    assert!(a.iter().all(|x| x.is_finite()));
}

#[test]
fn trigonometry_and_symmetry_are_shared() {
    let eq = Equations::derive(
        &model("planar_2r.toml"),
        &ParamMode::Symbolic,
        Method::NewtonEuler,
    )
    .unwrap();
    let ps = program_for(&eq);
    let count = |p: &Program, f: fn(&Op) -> bool| p.nodes().iter().filter(|n| f(&n.op)).count();
    // terms needs cos q1, sin/cos q2 and cos(q1 + q2): one sin and one cos of each joint
    // angle, cos(q1 + q2) by angle addition from them.
    assert_eq!(count(&ps.terms, |o| matches!(o, Op::Cos(_))), 2);
    assert_eq!(count(&ps.terms, |o| matches!(o, Op::Sin(_))), 2);
    for n in ps.terms.nodes() {
        if let Op::Sin(a) | Op::Cos(a) = n.op {
            assert!(
                matches!(ps.terms.node(a).op, Op::Q(_)),
                "sin/cos of a sum: {n:?}"
            );
        }
    }
    // M21 is M12's node.
    assert_eq!(
        ps.mass_matrix.outputs()[1].node,
        ps.mass_matrix.outputs()[2].node
    );
    // The tape fuses sin and cos of q2 into one sin_cos.
    let tape = ps.terms.tape();
    assert!(format!("{tape:?}").contains("SinCos"));
    // m2 a1 a2 (or its product with a trig factor) is computed once and used several times.
    let uses = ps.terms.use_counts();
    let shared = ps
        .terms
        .nodes()
        .iter()
        .enumerate()
        .any(|(i, n)| n.name.as_deref() == Some("m2_a1_a2") && uses[i] >= 2);
    assert!(shared, "m2_a1_a2 is not shared");
}

#[test]
fn folding_removes_every_parameter() {
    let eq = Equations::derive(
        &model("planar_2r.toml"),
        &ParamMode::Folded(HashMap::new()),
        Method::NewtonEuler,
    )
    .unwrap();
    let ps = program_for(&eq);
    assert!(ps.terms.params().is_empty());
    assert!(
        !ps.terms
            .nodes()
            .iter()
            .any(|n| matches!(n.op, Op::Param(_)))
    );
    // Zeros are folded: M of the point-mass arm has 2 cos, 2 mul, 2 add and no more.
    assert!(
        ps.mass_matrix.op_count() <= 7,
        "{}",
        ps.mass_matrix.op_count()
    );
}

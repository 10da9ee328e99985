//! The recursive programs against the closed forms, exactly derived: for every model of
//! the repository with at most six joints, at 1000 random states, params and folded.

use robot_symbolic::ParamMode;
use robot_symbolic::codegen::{Program, Strategy, choose};
use robot_symbolic::model::Model;
use std::collections::HashMap;

fn xorshift(s: &mut u64) -> f64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

fn load(path: &str) -> Model {
    let full = format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"));
    Model::load(std::path::Path::new(&full)).unwrap().model
}

/// Evaluates a program's tape at (params, q, qd, u).
fn eval(p: &Program, params: &[f64], q: &[f64], qd: &[f64], u: &[f64]) -> Vec<f64> {
    let t = p.tape();
    let mut inputs: Vec<f64> = params[..t.params().len()].to_vec();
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

fn check(path: &str, mode: ParamMode, states: usize) {
    check_model(path, &load(path), mode, states);
}

fn check_model(path: &str, model: &Model, mode: ParamMode, states: usize) {
    let n = model.joints.len();
    let rec = choose(model, &mode, Strategy::Recursive).unwrap().programs;
    let cf = choose(model, &mode, Strategy::ClosedForm).unwrap().programs;
    let params: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    // (name, state, recursive outputs, closed-form outputs)
    let mut results = Vec::new();
    for _ in 0..states {
        let mut v = |s: f64| -> Vec<f64> {
            (0..n)
                .map(|_| (xorshift(&mut seed) * 2.0 - 1.0) * s)
                .collect()
        };
        let (q, qd, u) = (v(3.0), v(2.0), v(2.0));
        for ((name, r), (_, c)) in rec.named().into_iter().zip(cf.named()) {
            let (a, b) = (eval(r, &params, &q, &qd, &u), eval(c, &params, &q, &qd, &u));
            assert_eq!(a.len(), b.len(), "{path} {name}");
            results.push((name, (q.clone(), qd.clone(), u.clone()), a, b));
        }
    }
    // Relative to each function's magnitude over all states (an entry that is exactly
    // zero, or a potential energy that passes through zero, is compared at that scale).
    let mut scale: HashMap<&str, f64> = HashMap::new();
    for (name, _, _, b) in &results {
        let s = scale.entry(name).or_insert(1e-300);
        *s = b.iter().fold(*s, |m, x| m.max(x.abs()));
    }
    // A function that is zero exactly but whose terms cancel only numerically (constant
    // angles of general frames are evaluated in floating point) is compared at a thousandth
    // of the arm's largest function instead of its own vanishing size.
    let floor = 1e-3 * scale.values().copied().fold(0.0, f64::max);
    let mut worst = 0.0_f64;
    for (name, state, a, b) in &results {
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            let rel = (x - y).abs() / scale[name].max(floor);
            worst = worst.max(rel);
            assert!(
                rel <= 1e-12,
                "{path} ({mode:?}) {name}[{k}]: recursive {x}, closed form {y} at (q, qd, u) = {state:?}"
            );
        }
    }
    eprintln!("{path} {mode:?}: worst relative difference {worst:.2e}");
}

const MODELS: &[&str] = &[
    "models/planar_2r.toml",
    "models/planar_3r.toml",
    "examples/models/puma560.toml",
    "robot-symbolic/tests/fixtures/mixed.toml",
];

#[test]
fn recursive_equals_closed_form_with_parameters() {
    for m in MODELS {
        check(m, ParamMode::Symbolic, 1000);
    }
}

#[test]
fn recursive_equals_closed_form_folded() {
    for m in MODELS {
        check(m, ParamMode::Folded(HashMap::new()), 1000);
    }
}

#[path = "oracle/random_arm.rs"]
mod random_arm;

#[test]
fn recursive_equals_closed_form_on_random_framed_arms() {
    // General frames (any rpy, any axis) and frames mixed with DH rows, 1 to 3 joints.
    for n in 1..=3 {
        for (k, dh) in ["none", "mixed"].into_iter().enumerate() {
            for seed in 0..4 {
                let toml =
                    random_arm::random_arm_toml(300 + seed, n, dh, (seed + k as u64) % 2 == 0);
                let model = Model::parse(&toml, "random.toml").unwrap().model;
                let label = format!("random {dh} arm, {n} joints, seed {seed}");
                check_model(&label, &model, ParamMode::Symbolic, 100);
            }
        }
    }
}

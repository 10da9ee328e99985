//! The kinematics programs (link poses, Jacobian, Jdot qd) against finite differences of
//! the pose and against the velocities of the independent oracle: planar, spatial,
//! prismatic, both DH conventions.

mod oracle;

use oracle::NumArm;
use oracle::random_arm::{random_arm_toml, random_state};
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::{Program, Strategy, choose};
use robot_symbolic::model::Model;
use std::collections::HashMap;

fn run(p: &Program, params: &HashMap<String, f64>, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let t = p.tape();
    let mut inputs: Vec<f64> = t.params().iter().map(|n| params[n]).collect();
    inputs.extend_from_slice(q);
    inputs.extend_from_slice(qd);
    let mut out = vec![0.0; t.output_len()];
    let mut scratch = vec![0.0; t.scratch_len()];
    t.eval(&inputs, &mut out, &mut scratch);
    out
}

fn check(label: &str, model: &Model, seed: u64) {
    let n = model.joints.len();
    let choice = choose(model, &ParamMode::Symbolic, Strategy::Auto).unwrap();
    let k = &choice.kinematics;
    let params = model.parameter_map();
    let num = NumArm::from_model(model, &HashMap::new());
    for s in 0..5 {
        let (q, qd, qdd) = random_state(seed + s, n);
        let poses = run(&k.link_poses, &params, &q, &qd);
        let tip = &poses[12 * (n - 1)..12 * n];
        // The last frame's pose is the end effector's, as the oracle computes it.
        let (r, p) = num.end_effector_pose(&q);
        for a in 0..3 {
            assert!((tip[9 + a] - p[a]).abs() < 1e-12, "{label}: position");
            for b in 0..3 {
                assert!(
                    (tip[3 * a + b] - r[a][b]).abs() < 1e-12,
                    "{label}: rotation"
                );
            }
        }
        let j = run(&k.jacobian, &params, &q, &qd);
        // Finite differences of the pose along each joint: column i is (dp/dq_i, w_i) with
        // [w_i]x = dR/dq_i R^T.
        let h = 1e-6;
        for i in 0..n {
            let at = |d: f64| {
                let mut qs = q.clone();
                qs[i] += d;
                let ps = run(&k.link_poses, &params, &qs, &qd);
                ps[12 * (n - 1)..12 * n].to_vec()
            };
            let (pp, pm) = (at(h), at(-h));
            let dr = |a: usize, b: usize| (pp[3 * a + b] - pm[3 * a + b]) / (2.0 * h);
            // (dR R^T)_{ab} = sum_c dR_ac R_bc
            let w = |a: usize, b: usize| (0..3).map(|c| dr(a, c) * tip[3 * b + c]).sum::<f64>();
            let fd = [
                (pp[9] - pm[9]) / (2.0 * h),
                (pp[10] - pm[10]) / (2.0 * h),
                (pp[11] - pm[11]) / (2.0 * h),
                w(2, 1),
                w(0, 2),
                w(1, 0),
            ];
            for (r, x) in fd.iter().enumerate() {
                let jr = j[r * n + i];
                assert!(
                    (jr - x).abs() < 1e-6 * jr.abs().max(1.0),
                    "{label}: J[{r}][{i}] = {jr}, finite difference {x}"
                );
            }
        }
        // J qd against the oracle's link velocity (last link, in its frame) turned to base
        // axes.
        let v = num.link_velocities(&q, &qd)[n - 1];
        let rot = |x: [f64; 3]| -> [f64; 3] {
            std::array::from_fn(|a| (0..3).map(|b| r[a][b] * x[b]).sum())
        };
        let (w_ref, v_ref) = (rot([v[0], v[1], v[2]]), rot([v[3], v[4], v[5]]));
        let jqd: Vec<f64> = (0..6)
            .map(|row| (0..n).map(|c| j[row * n + c] * qd[c]).sum())
            .collect();
        for a in 0..3 {
            assert!((jqd[a] - v_ref[a]).abs() < 1e-10, "{label}: J qd linear");
            assert!(
                (jqd[3 + a] - w_ref[a]).abs() < 1e-10,
                "{label}: J qd angular"
            );
        }
        // Jdot qd: the derivative of J(q) qd along the motion at qdd = 0.
        let jdqd = run(&k.jacobian_dot_qd, &params, &q, &qd);
        let jq = |d: f64| -> Vec<f64> {
            let qs: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + d * b).collect();
            let js = run(&k.jacobian, &params, &qs, &qd);
            (0..6)
                .map(|row| (0..n).map(|c| js[row * n + c] * qd[c]).sum())
                .collect()
        };
        let (a, b) = (jq(h), jq(-h));
        for r in 0..6 {
            let fd = (a[r] - b[r]) / (2.0 * h);
            assert!(
                (jdqd[r] - fd).abs() < 1e-5 * fd.abs().max(1.0),
                "{label}: Jdot qd[{r}] = {}, finite difference {fd}",
                jdqd[r]
            );
        }
        let _ = qdd;
    }
}

#[test]
fn repository_models() {
    for f in [
        "models/planar_2r.toml",
        "models/planar_3r.toml",
        "examples/models/puma560.toml",
        "examples/models/panda.toml",
        "robot-symbolic/tests/fixtures/mixed.toml",
        "robot-symbolic/tests/fixtures/frames.toml",
        "examples/models/chain12.toml",
    ] {
        let path = format!("{}/../{f}", env!("CARGO_MANIFEST_DIR"));
        let model = Model::load(std::path::Path::new(&path)).unwrap().model;
        check(f, &model, 11);
    }
}

#[test]
fn random_arms_with_prismatic_joints_in_both_conventions() {
    for n in 1..=9 {
        for dh in ["standard", "modified", "none", "mixed"] {
            let toml = random_arm_toml(500 + n as u64, n, dh, true);
            let model = Model::parse(&toml, "random.toml").unwrap().model;
            check(&format!("{n} joints, {dh}"), &model, 77);
        }
    }
}

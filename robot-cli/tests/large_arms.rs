//! Arms beyond the closed form: 7 to 32 joints through `eval`, `simulate` and `derive`,
//! checked against their own identities (the run-time models padded into a size class:
//! robot-model's tests/large_arms.rs).

mod common;

use common::{robot_sim, root};

fn csv(n: usize, x: f64) -> String {
    vec![format!("{x}"); n].join(",")
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// A 32-joint model: the 20-joint chain with its first 12 joints repeated.
fn chain32() -> String {
    let src = std::fs::read_to_string(root().join("examples/models/chain20.toml")).unwrap();
    let (head, rest) = src.split_once("[[joints]]").unwrap();
    let joints: Vec<String> = rest
        .split("[[joints]]")
        .map(|j| format!("[[joints]]{j}"))
        .collect();
    let mut out = head.replace("name = \"chain20\"", "name = \"chain32\"");
    for j in joints.iter().chain(joints.iter().take(12)) {
        out.push_str(j);
    }
    out
}

#[test]
fn eval_answers_for_20_and_32_joints_and_inverts_itself() {
    let dir = std::env::temp_dir().join(format!("robot-sim-large-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f32 = dir.join("chain32.toml");
    std::fs::write(&f32, chain32()).unwrap();
    for (file, n) in [
        ("examples/models/chain20.toml".to_owned(), 20),
        (f32.display().to_string(), 32),
    ] {
        let (q, qd, qdd) = (csv(n, 0.3), csv(n, -0.2), csv(n, 0.5));
        let (code, out, err) = robot_sim(&["eval", &file, "--q", &q, "--qd", &qd, "--qdd", &qdd]);
        assert_eq!(code, 0, "{err}");
        let j: serde_json::Value = serde_json::from_str(&out).unwrap();
        let tau = numbers(&j["tau"]);
        assert_eq!(tau.len(), n);
        assert_eq!(j["M"].as_array().unwrap().len(), n);
        assert_eq!(numbers(&j["ee_position"]).len(), 3);
        // Forward dynamics of the inverse dynamics' torques gives the accelerations back.
        let tau_arg = tau
            .iter()
            .map(|t| format!("{t:e}"))
            .collect::<Vec<_>>()
            .join(",");
        let (code, out, err) =
            robot_sim(&["eval", &file, "--q", &q, "--qd", &qd, "--tau", &tau_arg]);
        assert_eq!(code, 0, "{err}");
        let j: serde_json::Value = serde_json::from_str(&out).unwrap();
        for a in numbers(&j["qdd"]) {
            assert!((a - 0.5).abs() < 1e-6, "{file}: qdd {a}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simulate_runs_a_20_joint_arm_with_20_columns() {
    let out = std::env::temp_dir().join(format!("robot-sim-c20-{}", std::process::id()));
    let (code, stdout, err) = robot_sim(&[
        "simulate",
        "examples/models/chain20.toml",
        "--duration",
        "0.2",
        "--integrator",
        "rk4",
        "--dt",
        "0.005",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{err}");
    let header = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let cols = header.lines().next().unwrap().split(',').count();
    assert_eq!(cols, 1 + 4 * 20 + 3);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["final"]["q"].as_array().unwrap().len(), 20);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn derive_refuses_to_expand_a_large_arm_and_prints_its_program() {
    let (code, _, err) = robot_sim(&["derive", "examples/models/chain12.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("--format program"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let (code, out, err) = robot_sim(&[
        "derive",
        "examples/models/panda.toml",
        "--format",
        "program",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("forward_dynamics (recursive):"), "{out}");
    assert!(out.contains("sin_cos(q1)"), "{out}");
    assert!(out.contains("  tau7 = "), "{out}");
}

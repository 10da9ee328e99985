//! URDF files on the command line: import round trips, `--tip`, limits in summary.json,
//! the example files in `models`.

mod common;

use common::{TempDir, robot_sim, run_ok, summary};
use serde_json::Value;

/// The shipped URDFs and the tip each needs.
const URDFS: &[(&str, Option<&str>, usize)] = &[
    ("examples/urdf/ur5_robot.urdf", None, 6),
    ("examples/urdf/panda.urdf", Some("panda_hand"), 7),
    ("examples/urdf/xarm7.urdf", None, 7),
    ("examples/urdf/double_pendulum.urdf", None, 2),
];

fn eval(model: &str, tip: Option<&str>, n: usize) -> Value {
    let q: Vec<String> = (0..n)
        .map(|i| format!("{}", 0.3 - 0.17 * i as f64))
        .collect();
    let qd: Vec<String> = (0..n)
        .map(|i| format!("{}", 0.5 - 0.21 * i as f64))
        .collect();
    let tau: Vec<String> = (0..n)
        .map(|i| format!("{}", 1.0 - 0.4 * i as f64))
        .collect();
    let (q, qd, tau) = (q.join(","), qd.join(","), tau.join(","));
    let mut args = vec!["eval", model, "--q", &q, "--qd", &qd, "--tau", &tau];
    if let Some(t) = tip {
        args.extend(["--tip", t]);
    }
    let (code, out, err) = robot_sim(&args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).expect("eval prints JSON")
}

#[test]
fn import_round_trips_every_shipped_urdf() {
    let dir = TempDir::created("import");
    for &(urdf, tip, n) in URDFS {
        let toml = dir.join("arm.toml");
        let mut args = vec!["import", urdf, "-o", toml.to_str().unwrap()];
        if let Some(t) = tip {
            args.extend(["--tip", t]);
        }
        let (code, _, err) = robot_sim(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(err.contains(&format!("({n} joints)")), "{err}");
        // The same numbers, to the last bit, from the URDF and from the imported file; the
        // end-effector frame is named by its link, and in the model file by what it is.
        let mut from_urdf = eval(urdf, tip, n);
        let mut from_toml = eval(toml.to_str().unwrap(), None, n);
        let (by_link, by_kind) = (from_urdf["ee_frame"].take(), from_toml["ee_frame"].take());
        assert!(by_link.is_string(), "{urdf}: {by_link}");
        assert!(
            by_kind == "tool" || by_kind == format!("frame {n}").as_str(),
            "{urdf}: {by_kind}"
        );
        assert_eq!(from_urdf, from_toml, "{urdf}");
        // To standard output too, and the same text.
        let mut args = vec!["import", urdf];
        if let Some(t) = tip {
            args.extend(["--tip", t]);
        }
        let (code, out, _) = robot_sim(&args);
        assert_eq!(code, 0);
        assert_eq!(out, std::fs::read_to_string(&toml).unwrap(), "{urdf}");
    }
}

#[test]
fn a_branching_tree_needs_a_tip_and_says_which() {
    let (code, _, err) = robot_sim(&["eval", "examples/urdf/panda.urdf", "--q", "0", "--qd", "0"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("panda_leftfinger") && err.contains("panda_rightfinger"),
        "{err}"
    );
    assert!(err.contains("--tip"), "{err}");
    let (code, _, err) = robot_sim(&[
        "eval",
        "examples/urdf/panda.urdf",
        "--tip",
        "panda_thumb",
        "--q",
        "0",
        "--qd",
        "0",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("panda_thumb"), "{err}");
    // --tip chooses a link of a URDF: on a TOML file it is an error naming it.
    let (code, _, err) = robot_sim(&[
        "eval",
        "models/planar_2r.toml",
        "--tip",
        "link2",
        "--q",
        "0,0",
        "--qd",
        "0,0",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("tip"), "{err}");
    // The Panda arm with its hand: 7 joints, the end effector at the hand.
    let v = eval("examples/urdf/panda.urdf", Some("panda_hand"), 7);
    assert_eq!(v["ee_position"].as_array().map(Vec::len), Some(3));
}

#[test]
fn simulate_reports_limits_and_uses_the_urdf_names() {
    let dir = TempDir::new("ur5");
    let out = run_ok(
        "simulate",
        &dir,
        &[
            "examples/urdf/ur5_robot.urdf",
            "--integrator",
            "rk4",
            "--duration",
            "1",
            "--no-plots",
        ],
    );
    let s = summary(&dir);
    assert_eq!(s["joints"][0], "shoulder_pan_joint");
    assert_eq!(s["limits"]["joints_with_limits"], 6);
    // Falling freely from q = 0 the UR5 outruns its 3.15 rad/s velocity limits.
    let violations = s["limits"]["violations"].as_array().expect("violations");
    assert!(!violations.is_empty(), "{s}");
    assert!(
        violations.iter().all(|v| v["kind"] == "velocity"),
        "{violations:?}"
    );
    assert_eq!(s["limits"]["within"], false);
    assert!(out.contains("limits: joint"), "{out}");
    // The CSV keeps q1..qN.
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("q1"), "{csv:.200}");
    // An arm at rest inside its limits reports none.
    let dir = TempDir::new("pendulum");
    run_ok(
        "simulate",
        &dir,
        &[
            "examples/urdf/double_pendulum.urdf",
            "--duration",
            "0.5",
            "--no-plots",
        ],
    );
    let s = summary(&dir);
    assert_eq!(
        s["limits"]["violations"].as_array().map(Vec::len),
        Some(0),
        "{s}"
    );
}

#[test]
fn models_lists_the_example_files() {
    let (code, out, err) = robot_sim(&["models"]);
    assert_eq!(code, 0, "{err}");
    for (urdf, tip, _) in URDFS {
        assert!(out.contains(urdf), "{out}");
        if let Some(t) = tip {
            assert!(out.contains(&format!("--tip {t}")), "{out}");
        }
    }
    let (_, json, _) = robot_sim(&["models", "--json"]);
    let v: Value = serde_json::from_str(&json).unwrap();
    let ur5 = v
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["file"] == "examples/urdf/ur5_robot.urdf")
        .expect("the UR5 is listed");
    assert_eq!(ur5["joints"], 6);
    assert_eq!(ur5["builtin"], false);
}

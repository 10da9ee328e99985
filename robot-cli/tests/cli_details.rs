//! Issue 18's smaller points on the command line: `models FILE`, eval's documented keys and
//! its `ee_frame`, the end effector said by simulate and track, track's default move on
//! other arms, rest without Coulomb friction, round-off inertias.

mod common;

use common::{TempDir, robot_sim, run_ok, summary};
use serde_json::Value;

/// `eval` at rest at q = 0: the JSON.
fn eval_zero(model: &str, tip: Option<&str>, n: usize) -> Value {
    let zeros = vec!["0"; n].join(",");
    let mut args = vec!["eval", model, "--q", &zeros, "--qd", &zeros];
    if let Some(t) = tip {
        args.extend(["--tip", t]);
    }
    let (code, out, err) = robot_sim(&args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).expect("JSON")
}

#[test]
fn models_shows_a_files_joints_and_parameters() {
    // A URDF where the tree branches: --tip, and the lumped mass at 15 digits.
    let (code, out, err) =
        robot_sim(&["models", "examples/urdf/panda.urdf", "--tip", "panda_hand"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("panda (7 joints, examples/urdf/panda.urdf)"),
        "{out}"
    );
    assert!(
        out.contains("end effector: link `panda_hand` (--tip)"),
        "{out}"
    );
    assert!(out.contains("  7  panda_joint7  revolute [rad]"), "{out}");
    assert!(
        out.contains("panda_link7_mass = 1.495522  # mass of link `panda_link7` with"),
        "{out}"
    );
    assert!(!out.contains("1.4955219999999998"), "{out}");
    // Without the tip: the candidates.
    let (code, _, err) = robot_sim(&["models", "examples/urdf/panda.urdf"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("panda_leftfinger") && err.contains("--tip"),
        "{err}"
    );
    // A TOML model file, and its JSON.
    let (code, out, err) = robot_sim(&["models", "examples/models/puma560.toml"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("6 joints, examples/models/puma560.toml") && out.contains("parameters"),
        "{out}"
    );
    let (code, out, _) = robot_sim(&["models", "examples/urdf/ur5_robot.urdf", "--json"]);
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (v["joints"].as_u64(), v["ee_frame"].as_str()),
        (Some(6), Some("wrist_3_link"))
    );
    assert!(
        v["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["name"] == "wrist_3_link_mass")
    );
    // Neither a built-in nor a file.
    let (code, _, err) = robot_sim(&["models", "no/such.urdf"]);
    assert_eq!(code, 2);
    assert!(
        err.contains(
            "unknown built-in model `no/such.urdf`, and no such file; built in: planar_2r"
        ),
        "{err}"
    );
}

#[test]
fn help_eval_documents_every_key_and_the_jacobians_frame() {
    let (code, out, _) = robot_sim(&["help", "eval"]);
    assert_eq!(code, 0);
    let v = eval_zero("models/planar_2r.toml", None, 2);
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.extend(["qdd", "tau"]);
    for key in keys {
        assert!(
            out.contains(&format!("\n  {key} "))
                || out.contains(&format!("\n  {key}, "))
                || out.contains(&format!(", {key} ")),
            "`{key}` undocumented:\n{out}"
        );
    }
    assert!(
        out.contains("6 x N")
            && out.contains("rows 0-2 the linear velocity of the end-effector origin"),
        "{out}"
    );
    assert!(
        out.contains("rows 3-5 the angular velocity, both in base axes"),
        "{out}"
    );
    assert!(out.contains("LOCAL_WORLD_ALIGNED"), "{out}");
}

#[test]
fn the_end_effector_is_named() {
    // The UR5: two tool frames fixed to wrist_3_link; it stays the end effector.
    let v = eval_zero("examples/urdf/ur5_robot.urdf", None, 6);
    assert_eq!(v["ee_frame"], "wrist_3_link");
    let t = eval_zero("examples/urdf/ur5_robot.urdf", Some("tool0"), 6);
    assert_eq!(t["ee_frame"], "tool0");
    // tool0 sits 0.0823 m from wrist_3_link's origin.
    assert_ne!(t["ee_position"], v["ee_position"]);
    // The xArm7: its one fixed link past link7 is the tool frame.
    assert_eq!(
        eval_zero("examples/urdf/xarm7.urdf", None, 7)["ee_frame"],
        "link_eef"
    );
    // A TOML model file: its last frame, or its tool.
    assert_eq!(
        eval_zero("models/planar_2r.toml", None, 2)["ee_frame"],
        "frame 2"
    );
    // simulate and track say it.
    let dir = TempDir::new("ur5");
    let (code, _, err) = robot_sim(&[
        "simulate",
        "examples/urdf/ur5_robot.urdf",
        "--duration",
        "0.05",
        "--no-plots",
        "--out",
        dir.s(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("note: end effector: link `wrist_3_link`, the last movable joint's child; fixed to it: `ee_link`, `tool0` (--tip NAME"),
        "{err}"
    );
    let (code, _, err) = robot_sim(&[
        "track",
        "examples/urdf/xarm7.urdf",
        "--move-time",
        "0.05",
        "--duration",
        "0.05",
        "--no-plots",
        "--out",
        dir.s(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("note: end effector: link `link_eef`, the tool frame fixed to `link7`"),
        "{err}"
    );
}

/// A cart-like arm: a prismatic lift (limits [0.05, 0.35] m) first, as TIAGo's torso, then
/// a revolute joint limited to [-0.3, 2], then a continuous one.
const LIFT_ARM: &str = r#"<robot name="lift_arm">
  <link name="base"/>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="torso"/>
    <axis xyz="0 0 1"/><limit lower="0.05" upper="0.35" effort="2000" velocity="0.07"/></joint>
  <link name="torso"><inertial><mass value="10"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="torso"/><child link="upper"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="2" effort="50" velocity="2"/></joint>
  <link name="upper"><inertial><origin xyz="0.2 0 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <joint name="wrist" type="continuous"><parent link="upper"/><child link="hand"/>
    <origin xyz="0.4 0 0"/><axis xyz="1 0 0"/></joint>
  <link name="hand"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
</robot>
"#;

#[test]
fn track_moves_another_arm_within_its_limits_by_default() {
    let dir = TempDir::created("lift");
    let urdf = dir.join("lift_arm.urdf");
    std::fs::write(&urdf, LIFT_ARM).unwrap();
    let out_dir = TempDir::new("out");
    let out = run_ok("track", &out_dir, &[urdf.to_str().unwrap(), "--no-plots"]);
    // The zero configuration clamped (the lift at 0.05 m, not at -pi/2), then a modest move
    // toward each joint's farther limit: 0.1 m up the lift, 0.5 rad toward the shoulder's
    // +2, 0.5 rad on the continuous wrist.
    assert!(
        out.contains("default move (from and to): [0.050, 0.000, 0.000] -> [0.150, 0.500, 0.500]"),
        "{out}"
    );
    let s = summary(&out_dir);
    let q: Vec<f64> = s["final"]["q"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (q[0] - 0.15).abs() < 1e-6 && (q[1] - 0.5).abs() < 1e-6,
        "{q:?}"
    );
    // Only --to given: the start is still the clamped zero configuration.
    let out_dir = TempDir::new("out2");
    let out = run_ok(
        "track",
        &out_dir,
        &[urdf.to_str().unwrap(), "--to", "0.2,1,0", "--no-plots"],
    );
    assert!(
        out.contains("default move (from): [0.050, 0.000, 0.000] -> [0.200, 1.000, 0.000]"),
        "{out}"
    );
    // The lecture's arm keeps its move, and says nothing about it.
    let out_dir = TempDir::new("lecture");
    let out = run_ok("track", &out_dir, &["--no-plots"]);
    assert!(!out.contains("default move"), "{out}");
    let (code, help, _) = robot_sim(&["help", "track"]);
    assert_eq!(code, 0);
    assert!(help.contains("clamped into its position limits"), "{help}");
}

#[test]
fn rest_without_coulomb_friction_is_not_called_chatter() {
    // The double pendulum has damping 0.05 and no Coulomb friction; under the lecture's
    // fixed step it still creeps within the rest band.
    let dir = TempDir::new("pendulum");
    let out = run_ok(
        "simulate",
        &dir,
        &[
            "examples/urdf/double_pendulum.urdf",
            "--integrator",
            "lecture-euler",
            "--duration",
            "60",
            "--no-plots",
        ],
    );
    assert!(out.contains("came to rest at q = "), "{out}");
    assert!(
        !out.contains("Coulomb") && !out.contains("chatter"),
        "{out}"
    );
    assert!(
        out.contains("still moving within that band, |qd| up to"),
        "{out}"
    );
    // The lecture's arm, falling with its Coulomb friction, chatters under a fixed step;
    // with c1 = c2 = 0 it does not.
    let dir = TempDir::new("lecture");
    let out = run_ok("simulate", &dir, &["--no-plots"]);
    assert!(
        out.contains("the exact Coulomb law under a fixed step"),
        "{out}"
    );
}

#[test]
fn icub_like_round_off_inertias_load() {
    // An off-chain link with iCub's head inertia (ixz = 2.40741e-35, all else 0).
    let dir = TempDir::created("icub");
    let urdf = dir.join("head.urdf");
    let src = LIFT_ARM.replace(
        "</robot>",
        r#"<joint name="neck" type="fixed"><parent link="upper"/><child link="head"/></joint>
  <link name="head"><inertial><mass value="1.33687"/><origin xyz="0.0185 -0.1108 6.78454e-18"/>
    <inertia ixx="0" ixy="0" ixz="2.40741e-35" iyy="0" iyz="0" izz="0"/></inertial></link>
</robot>"#,
    );
    std::fs::write(&urdf, src).unwrap();
    let (code, _, err) = robot_sim(&[
        "eval",
        urdf.to_str().unwrap(),
        "--tip",
        "hand",
        "--q",
        "0,0,0",
        "--qd",
        "0,0,0",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("inertia"), "{err}");
}

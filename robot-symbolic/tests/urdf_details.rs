//! Issue 18's smaller points on model files: round-off inertias are zeros, not errors (URDF
//! and TOML), and the numbers in the messages show their size.

use robot_symbolic::model::{Model, Severity};

/// A revolute joint `j` from `base` to `arm` (1 kg, diag(0.1, 0.1, 0.1)), with `off` fixed
/// to `arm` off the chain (so that it is lumped), `off` carrying `inertia` (the attributes).
fn with_off_chain_inertia(inertia: &str) -> String {
    format!(
        r#"<robot name="r">
  <link name="base"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <link name="arm"><inertial><mass value="1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="fix" type="fixed"><parent link="arm"/><child link="off"/></joint>
  <link name="off">
    <inertial><mass value="1.33687"/><origin xyz="0.0185 -0.1108 6.78454e-18"/>
      <inertia {inertia}/></inertial>
  </link>
  <joint name="tip_j" type="revolute"><parent link="arm"/><child link="tip"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <link name="tip"><inertial><mass value="1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
</robot>"#
    )
}

#[test]
fn round_off_inertias_are_zeros() {
    // iCub's `head` (icub.urdf, icub_reduced.urdf): ixz = 2.40741e-35 and nothing else;
    // its `r_hip_2`: ixx = iyy = -5.42101e-20; its `r_lower_leg`: 1.1e-18 with products
    // 100 times smaller. Pinocchio and MuJoCo load these.
    for inertia in [
        r#"ixx="0" ixy="0" ixz="2.40741e-35" iyy="0" iyz="0" izz="0""#,
        r#"ixx="-5.42101e-20" ixy="0" ixz="0" iyy="-5.42101e-20" iyz="0" izz="0""#,
        r#"ixx="1.10961e-18" ixy="5.42101e-20" ixz="-5.42101e-20" iyy="0" iyz="8.47033e-22" izz="0""#,
    ] {
        let src = with_off_chain_inertia(inertia);
        let loaded = Model::parse_urdf(&src, "icub.urdf", Some("tip"))
            .unwrap_or_else(|e| panic!("{inertia}: {e}"));
        assert!(
            loaded
                .warnings
                .iter()
                .all(|w| !w.message.contains("inertia")),
            "{inertia}: {:?}",
            loaded.warnings
        );
    }
}

#[test]
fn a_small_but_physical_inertia_is_still_checked_and_shown() {
    // A negative moment of a gram-sized part (1e-9 kg m^2) is an error, and its numbers are
    // shown as they are, not as -0.000000.
    let src =
        with_off_chain_inertia(r#"ixx="-1e-9" ixy="0" ixz="0" iyy="2e-9" iyz="0" izz="2e-9""#);
    let errors = Model::parse_urdf(&src, "t.urdf", Some("tip"))
        .unwrap_err()
        .0;
    assert_eq!(errors.len(), 1, "{errors:?}");
    let msg = &errors[0].message;
    assert!(
        msg.contains("link `off`") && msg.contains("principal moments -1e-9, 2e-9, 2e-9"),
        "{msg}"
    );
    // The triangle inequality at that scale: a warning, with the numbers.
    let src = with_off_chain_inertia(r#"ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="3e-9""#);
    let loaded = Model::parse_urdf(&src, "t.urdf", Some("tip")).unwrap();
    let w: Vec<&str> = loaded
        .warnings
        .iter()
        .map(|w| w.message.as_str())
        .filter(|m| m.contains("triangle"))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", loaded.warnings);
    assert!(w[0].contains("(1e-9, 1e-9, 3e-9)"), "{}", w[0]);
}

/// The lecture's 2R arm with `inertia` on link 2.
fn toml_with_inertia(inertia: &str) -> String {
    format!(
        r#"name = "r"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
g = 9.81
[[joints]]
type = "revolute"
a = 1
alpha = 0
d = 0
theta = 0
mass = 1
[[joints]]
type = "revolute"
a = 1
alpha = 0
d = 0
theta = 0
mass = 1
inertia = {inertia}
"#
    )
}

#[test]
fn model_files_take_round_off_for_zero_too() {
    let src = toml_with_inertia("[[0, 0, 2.40741e-35], [0, 0, 0], [2.40741e-35, 0, 0]]");
    let loaded = Model::parse(&src, "r.toml").unwrap_or_else(|e| panic!("{e}"));
    assert!(
        loaded
            .warnings
            .iter()
            .all(|w| !w.message.contains("inertia")),
        "{:?}",
        loaded.warnings
    );
    let src = toml_with_inertia("[[-1e-9, 0, 0], [0, 2e-9, 0], [0, 0, 2e-9]]");
    let errors = Model::parse(&src, "r.toml").unwrap_err().0;
    assert!(
        errors.iter().any(|e| e.severity == Severity::Error
            && e.message
                .contains("negative principal moment (principal moments -1e-9, 2e-9, 2e-9)")),
        "{errors:?}"
    );
}

fn repo(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path)
}

/// The significant digits of a decimal text (`0.00172087429762866`: 15).
fn significant(text: &str) -> usize {
    let mantissa = text.split(['e', 'E']).next().unwrap_or(text);
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    digits.trim_start_matches('0').trim_end_matches('0').len()
}

#[test]
fn computed_values_are_printed_and_used_at_15_digits() {
    // The Panda to its hand: link 7 carries the hand and the fingers, 0.735522 + 0.73 +
    // 2 x 0.015 kg, which f64 sums to 1.4955219999999998.
    let path = repo("examples/urdf/panda.urdf");
    let m = Model::load_with(&path, Some("panda_hand")).unwrap().model;
    let p = m.parameter("panda_link7_mass").unwrap();
    assert_eq!((p.value, p.value_text.as_str()), (1.495522, "1.495522"));
    let toml = m.to_toml();
    assert!(toml.contains("panda_link7_mass = 1.495522 #"), "{toml}");
    // The lumped centre of mass and inertia: computed, at most 15 digits each.
    let j = &m.joints[6];
    for e in j.com.iter().chain(j.inertia.iter().flatten()) {
        let text = e.to_string();
        assert!(significant(&text) <= 15, "{text}");
    }
    // The file written reads back to the very same model: what the dynamics uses is what
    // the file says.
    assert_eq!(Model::parse(&toml, "panda.toml").unwrap().model, m);
}

#[test]
fn a_xacro_file_is_said_to_be_one_first() {
    // Links and joints inside a macro: as URDF, the robot has no `<link>`; that is not the
    // news.
    let src = r#"<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="arm">
  <xacro:property name="l" value="0.5"/>
  <xacro:macro name="link" params="name">
    <link name="${name}"/>
  </xacro:macro>
  <xacro:link name="base"/>
  <xacro:link name="upper"/>
</robot>
"#;
    let errors = Model::parse_urdf(src, "arm.urdf.xacro", None)
        .unwrap_err()
        .0;
    assert_eq!(errors.len(), 1, "{errors:?}");
    let e = &errors[0];
    assert_eq!((e.line, e.column), (3, 3));
    assert!(
        e.message
            .starts_with("this is a xacro file, not URDF (`<xacro:property>`)")
            && e.message.contains("xacro robot.urdf.xacro > robot.urdf"),
        "{}",
        e.message
    );
    // `${...}` in a link's or joint's attribute, without any xacro element.
    let src = "<robot name=\"x\">\n<link name=\"${prefix}base\"/>\n</robot>\n";
    let errors = Model::parse_urdf(src, "x.urdf", None).unwrap_err().0;
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert_eq!((errors[0].line, errors[0].column), (2, 13));
    assert!(errors[0].message.contains("xacro file"), "{errors:?}");
    // The prefix undeclared: an XML error, which says xacro too.
    let src = "<robot name=\"x\">\n<xacro:macro name=\"m\"/>\n</robot>\n";
    let errors = Model::parse_urdf(src, "x.urdf", None).unwrap_err().0;
    assert!(errors[0].message.contains("xacro file"), "{errors:?}");
    // A generated URDF keeps the declaration and xacro in comments: it loads.
    let src = r#"<robot name="x" xmlns:xacro="http://wiki.ros.org/xacro">
  <!-- <link name="${prefix}link_eef"/> -->
  <link name="a"/>
  <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>
  <link name="b"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>"#;
    Model::parse_urdf(src, "x.urdf", None).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn revolute_and_prismatic_joints_without_limit_are_warned_about() {
    let src = r#"<robot name="x">
  <link name="a"/>
  <joint name="turn" type="revolute"><parent link="a"/><child link="b"/></joint>
  <link name="b"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="b"/><child link="c"/>
    <limit effort="10"/></joint>
  <link name="c"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="spin" type="continuous"><parent link="c"/><child link="d"/></joint>
  <link name="d"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>"#;
    let loaded = Model::parse_urdf(src, "x.urdf", None).unwrap_or_else(|e| panic!("{e}"));
    let w: Vec<String> = loaded.warnings.iter().map(|d| d.report()).collect();
    let has = |piece: &str| w.iter().any(|r| r.contains(piece));
    assert!(
        has(
            "x.urdf:3:3: warning: joint `turn` is revolute but has no `<limit>`, which URDF requires"
        ),
        "{w:#?}"
    );
    assert!(
        has("x.urdf:7:5: warning: joint `slide`: `<limit>` has no `velocity`"),
        "{w:#?}"
    );
    assert!(
        has("x.urdf:7:5: warning: joint `slide`: `<limit>` gives neither lower nor upper"),
        "{w:#?}"
    );
    assert!(!has("`spin`"), "a continuous joint needs no limit: {w:#?}");
    assert_eq!(w.len(), 3, "{w:#?}");
    let m = &loaded.model;
    assert_eq!(m.joints[0].limits, Default::default());
    assert_eq!(
        (m.joints[1].limits.lower, m.joints[1].limits.effort),
        (None, Some(10.0))
    );
}

#[test]
fn the_default_end_effector_is_the_tool_frame_of_an_unbranched_fixed_chain() {
    let load = |path: &str, tip: Option<&str>| Model::load_with(&repo(path), tip).unwrap();
    // xArm7: link7 -> fixed joint_eef -> link_eef, nothing else: link_eef is the tool.
    let x = load("examples/urdf/xarm7.urdf", None);
    let e = x.end_effector.as_ref().unwrap();
    assert_eq!(
        (e.link.as_str(), e.given, e.last_moving.as_str()),
        ("link_eef", false, "link7")
    );
    assert!(e.fixed_beyond.is_empty());
    assert!(x.model.tool.is_some());
    // The same chain as `--tip link7`, but for the tool frame (here at link7's origin).
    let x7 = load("examples/urdf/xarm7.urdf", Some("link7"));
    assert_eq!(x7.model.joints, x.model.joints);
    assert_eq!(x7.model.tool, None);
    // The UR5: wrist_3_link carries ee_link and tool0, two tool frames: the user chooses.
    let u = load("examples/urdf/ur5_robot.urdf", None);
    let e = u.end_effector.as_ref().unwrap();
    assert_eq!((e.link.as_str(), e.given), ("wrist_3_link", false));
    assert_eq!(e.fixed_beyond, ["ee_link", "tool0"]);
    assert_eq!(u.model.tool, None);
    let t = load("examples/urdf/ur5_robot.urdf", Some("tool0"));
    let e = t.end_effector.as_ref().unwrap();
    assert_eq!(
        (e.link.as_str(), e.given, e.last_moving.as_str()),
        ("tool0", true, "wrist_3_link")
    );
    assert!(t.model.tool.is_some());
    // A fixed chain of two (lumping.urdf: link2 -> payload -> tool): its end.
    let l = load("tests/fixtures/urdf/lumping.urdf", None);
    assert_eq!(l.end_effector.unwrap().link, "tool");
    // A TOML model file has no URDF link.
    assert_eq!(load("models/planar_2r.toml", None).end_effector, None);
}

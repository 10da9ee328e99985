//! Issue 9: URDF files read into `Model`s: the chain, lumping (against Pinocchio 4.1's
//! reference data and a hand computation), exact texts, names, limits, friction, the tip,
//! and the round trip through `Model::to_toml` of every shipped model.

use robot_symbolic::model::{JointKind, Limits, Model, PExpr, Placement};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

fn urdf(path: &str, tip: Option<&str>) -> robot_symbolic::model::Loaded {
    let source = std::fs::read_to_string(repo(path)).unwrap();
    Model::parse_urdf(&source, path, tip).unwrap_or_else(|e| panic!("{e}"))
}

fn fixture(name: &str) -> Value {
    let text = std::fs::read_to_string(repo(&format!("tests/fixtures/urdf/{name}.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn num(text: &str) -> PExpr {
    match text.strip_prefix('-') {
        Some(d) => PExpr::Neg(Box::new(PExpr::Num(d.to_owned()))),
        None => PExpr::Num(text.to_owned()),
    }
}

fn value(e: &PExpr) -> f64 {
    e.eval(&|_| None).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn mass(m: &Model, i: usize) -> f64 {
    m.joints[i].mass.eval(&m.parameter_values()).unwrap()
}

/// Every shipped URDF with the tip its fixture used, and the fixture.
const FIXTURES: [(&str, &str); 6] = [
    ("examples/urdf/panda.urdf", "panda"),
    ("examples/urdf/ur5_robot.urdf", "ur5_robot"),
    ("examples/urdf/double_pendulum.urdf", "double_pendulum"),
    ("examples/urdf/xarm7.urdf", "xarm7"),
    ("tests/fixtures/urdf/lumping.urdf", "lumping"),
    ("tests/fixtures/urdf/axes_test.urdf", "axes_test"),
];

#[test]
fn lumped_inertias_match_pinocchio() {
    // The fixture's frame (`link2`): by default the tip would be `tool`, the end of the
    // fixed chain link2 -> payload -> tool; the lumping is the same either way.
    let m = urdf("tests/fixtures/urdf/lumping.urdf", Some("link2")).model;
    let fx = fixture("lumping");
    let lumped = fx["lumped_inertias"].as_array().unwrap();
    assert_eq!(m.joints.len(), lumped.len());
    for (i, (j, want)) in m.joints.iter().zip(lumped).enumerate() {
        assert!((mass(&m, i) - f(&want["mass"])).abs() < 1e-12, "mass {i}");
        for k in 0..3 {
            let got = value(&j.com[k]);
            assert!(
                (got - f(&want["com"][k])).abs() < 1e-12,
                "com {i} {k}: {got}"
            );
            for c in 0..3 {
                let got = value(&j.inertia[k][c]);
                let w = f(&want["inertia"][k][c]);
                assert!(
                    (got - w).abs() < 1e-12,
                    "inertia {i} [{k}][{c}]: {got} vs {w}"
                );
            }
        }
    }
    // payload is lumped onto link2, the massless tool is not named; world and base_link
    // (fixed to the root) are dropped.
    let doc = m.parameter("link2_mass").unwrap().doc.as_deref().unwrap();
    assert!(
        doc.contains("`payload`") && !doc.contains("`tool`"),
        "{doc}"
    );
    assert_eq!(m.tool, None);
}

#[test]
fn lumping_by_hand() {
    // Link a: 2 kg at its origin, I = diag(1, 1, 1). Fixed to it at x = 1, turned a quarter
    // about z: b, 1 kg at (0, 0.5, 0) in b's frame, I = diag(0.1, 0.2, 0.3).
    // In a's frame b's centre is (1, 0, 0) + Rz(90) (0, 0.5, 0) = (0.5, 0, 0) and its
    // inertia diag(0.2, 0.1, 0.3). Together: 3 kg at (1/6, 0, 0); the parallel-axis terms
    // about y and z are 2 (1/6)^2 + 1 (1/3)^2 = 1/6, none about x.
    let src = r#"<robot name="hand">
      <link name="base"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="a"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <link name="a"><inertial><mass value="2"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="fix" type="fixed"><parent link="a"/><child link="b"/>
        <origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/></joint>
      <link name="b"><inertial><origin xyz="0 0.5 0"/><mass value="1"/>
        <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
    </robot>"#;
    let m = Model::parse_urdf(src, "hand.urdf", None).unwrap().model;
    let j = &m.joints[0];
    assert_eq!(mass(&m, 0), 3.0);
    let com = j.com.clone().map(|e| value(&e));
    assert!((com[0] - 1.0 / 6.0).abs() < 1e-15 && com[1] == 0.0 && com[2] == 0.0);
    let want = [1.2, 1.1 + 1.0 / 6.0, 1.3 + 1.0 / 6.0];
    for r in 0..3 {
        for c in 0..3 {
            let w = if r == c { want[r] } else { 0.0 };
            assert!((value(&j.inertia[r][c]) - w).abs() < 1e-12, "[{r}][{c}]");
        }
    }
}

#[test]
fn masses_names_friction_and_limits_match_the_fixtures() {
    for (path, name) in FIXTURES {
        let fx = fixture(name);
        let tip = fx["tip"].as_str();
        let m = urdf(path, tip).model;
        let names: Vec<&str> = fx["joint_names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        let ours: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(ours, names, "{path}");
        assert_eq!(m.dh, None);
        for (i, j) in m.joints.iter().enumerate() {
            let want = f(&fx["masses"][i]);
            assert!((mass(&m, i) - want).abs() < 1e-12, "{path} mass {i}");
            assert_eq!(value(&j.viscous), f(&fx["damping"][i]), "{path} {i}");
            assert_eq!(value(&j.coulomb), f(&fx["friction"][i]), "{path} {i}");
            let l = &fx["limits"][i];
            let positions = f(&l["lower"]) < f(&l["upper"]);
            let given = |key: &str| (f(&l[key]) != 0.0).then(|| f(&l[key]));
            let want = Limits {
                lower: positions.then(|| f(&l["lower"])),
                upper: positions.then(|| f(&l["upper"])),
                velocity: given("velocity"),
                effort: given("effort"),
            };
            assert_eq!(j.limits, want, "{path} limits {i}");
        }
        let g = m.parameter("g").unwrap();
        assert_eq!(g.value, 9.81);
        assert_eq!(m.gravity[2], PExpr::Neg(Box::new(PExpr::Param("g".into()))));
    }
}

#[test]
fn the_panda_without_a_tip_lists_the_candidates() {
    let source = std::fs::read_to_string(repo("examples/urdf/panda.urdf")).unwrap();
    let err = Model::parse_urdf(&source, "panda.urdf", None).unwrap_err();
    assert_eq!(err.0.len(), 1);
    let msg = &err.0[0].message;
    for name in ["`panda_leftfinger`", "`panda_rightfinger`", "`panda_hand`"] {
        assert!(msg.contains(name), "{msg}");
    }
    assert_eq!(err.0[0].line, 6, "{}", err.0[0].report());
}

#[test]
fn the_panda_to_its_hand() {
    let loaded = urdf("examples/urdf/panda.urdf", Some("panda_hand"));
    let m = &loaded.model;
    assert_eq!(m.joints.len(), 7);
    assert!(m.joints.iter().all(|j| j.kind == JointKind::Revolute));
    // panda_joint8 (z 0.107) then panda_hand_joint (yaw -pi/4): texts kept.
    let tool = m.tool.as_ref().expect("a tool frame");
    assert_eq!(tool.xyz, [num("0"), num("0"), num("0.107")]);
    assert_eq!(tool.rpy, [num("0"), num("0"), num("-0.7853981633974483")]);
    // The fingers are lumped onto the hand, the hand onto link 7.
    assert!((mass(m, 6) - (0.735522 + 0.73 + 0.03)).abs() < 1e-12);
    // No warning about the mimic finger: off the chain it is simply held at zero.
    assert!(loaded.warnings.iter().all(|w| !w.message.contains("mimic")));
    // A link in the middle: everything beyond it lumped onto it.
    let m4 = urdf("examples/urdf/panda.urdf", Some("panda_link4")).model;
    assert_eq!(m4.joints.len(), 4);
    let beyond = 3.587895 + 1.225946 + 1.666555 + 0.735522 + 0.73 + 0.03;
    assert!((mass(&m4, 3) - beyond).abs() < 1e-12);
    assert_eq!(m4.tool, None);
}

#[test]
fn texts_are_kept_where_no_arithmetic_happens() {
    let loaded = urdf("examples/urdf/ur5_robot.urdf", None);
    let m = &loaded.model;
    assert_eq!(m.joints.len(), 6);
    let Placement::Frame(f0) = &m.joints[0].placement else {
        panic!("a frame joint")
    };
    assert_eq!(f0.xyz, [num("0.0"), num("0.0"), num("0.089159")]);
    assert_eq!(f0.axis, [num("0"), num("0"), num("1")]);
    // 1.57079632679 is 4.9e-12 short of pi/2: kept as written (Pinocchio and MuJoCo read
    // it so), without a word; only the double nearest to a multiple of pi/2 snaps.
    let Placement::Frame(f1) = &m.joints[1].placement else {
        panic!("a frame joint")
    };
    assert_eq!(f1.rpy[1], num("1.57079632679"));
    assert!(loaded.warnings.iter().all(|w| !w.message.contains("rpy")));
    assert_eq!(m.joints[2].com, [num("0.0"), num("0.0"), num("0.25")]);
    assert_eq!(m.joints[2].inertia[0][0], num("0.049443313556"));
    assert_eq!(
        m.parameter("upper_arm_link_mass").unwrap().value_text,
        "8.393"
    );
    assert_eq!(m.name, "ur5");
    assert!(m.description.as_deref().unwrap().contains("ur5_robot.urdf"));
    // tool0 and ee_link (massless, fixed to wrist_3_link) change nothing; no tool frame.
    assert_eq!(m.tool, None);
    // The double pendulum's exporter writes upper-case exponents: kept as written.
    let dp = urdf("examples/urdf/double_pendulum.urdf", None).model;
    assert_eq!(dp.joints[0].com[1], num("2.1727E-06"));
}

#[test]
fn joints_of_every_kind_and_axes() {
    let src = r#"<robot name="kinds">
      <link name="base"/>
      <joint name="spin-1" type="continuous"><parent link="base"/><child link="a"/>
        <limit lower="-1" upper="1" velocity="2" effort="3"/></joint>
      <link name="a"><inertial><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="2slide" type="prismatic"><parent link="a"/><child link="my link"/>
        <axis xyz="0 0 2"/><limit lower="0" upper="0.5" velocity="1" effort="10"/>
        <dynamics damping="0.5" friction="1.5"/></joint>
      <link name="my link"><inertial><mass value="0.5"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="g" type="revolute"><parent link="my link"/><child link="c"/>
        <axis xyz="0 -1 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
      <link name="c"/>
    </robot>"#;
    let loaded = Model::parse_urdf(src, "kinds.urdf", None).unwrap();
    let m = &loaded.model;
    let names: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["spin_1", "_2slide", "g_2"]);
    assert_eq!(m.joints[0].kind, JointKind::Revolute);
    assert_eq!(m.joints[1].kind, JointKind::Prismatic);
    // continuous: no position limits; default axis (1, 0, 0).
    assert_eq!(m.joints[0].limits.lower, None);
    assert_eq!(m.joints[0].limits.velocity, Some(2.0));
    let axis = |i: usize| match &m.joints[i].placement {
        Placement::Frame(f) => f.axis.clone(),
        Placement::Dh(_) => panic!("a frame joint"),
    };
    assert_eq!(axis(0), [num("1"), num("0"), num("0")]);
    assert_eq!(axis(1), [num("0"), num("0"), num("1")]);
    assert_eq!(axis(2), [num("0"), num("-1"), num("0")]);
    assert_eq!(m.joints[1].viscous, num("0.5"));
    assert_eq!(m.joints[1].coulomb, num("1.5"));
    assert_eq!(m.joints[1].mass, PExpr::Param("my_link_mass".into()));
    let warned = |s: &str| loaded.warnings.iter().any(|w| w.message.contains(s));
    assert!(warned("`spin-1`") && warned("`_2slide`") && warned("`g_2`"));
    assert!(warned("the axis has length 2"));
    assert!(warned("link `c` has no `<inertial>`"));
    assert!(warned("M(q) is singular"));
    assert_eq!(Model::parse(&m.to_toml(), "kinds.toml").unwrap().model, *m);
}

#[test]
fn off_chain_joints_of_any_type_are_held_at_zero() {
    // A floating and a planar joint and a mimic finger off the chain: lumped, no error.
    let src = r#"<robot name="branches">
      <link name="base"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <link name="arm"><inertial><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="free" type="floating"><parent link="arm"/><child link="ball"/>
        <origin xyz="1 0 0"/></joint>
      <link name="ball"><inertial><mass value="2"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
      <joint name="flat" type="planar"><parent link="arm"/><child link="puck"/></joint>
      <link name="puck"><inertial><mass value="3"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
      <joint name="finger" type="prismatic"><parent link="arm"/><child link="f"/>
        <mimic joint="free"/><limit lower="0" upper="1" velocity="1" effort="1"/></joint>
      <link name="f"/>
      <joint name="base_extra" type="revolute"><parent link="base"/><child link="other"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <link name="other"><inertial><mass value="9"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
    </robot>"#;
    let m = Model::parse_urdf(src, "branches.urdf", Some("arm"))
        .unwrap()
        .model;
    assert_eq!(m.joints.len(), 1);
    // 1 + 2 + 3 kg: `other` hangs from the base and is dropped.
    assert_eq!(mass(&m, 0), 6.0);
    assert!((value(&m.joints[0].com[0]) - 2.0 / 6.0).abs() < 1e-15);
}

/// Every TOML model of the repository and every URDF (with its fixture's tip) through
/// `to_toml` and back.
#[test]
fn round_trips_through_toml() {
    for (path, name) in FIXTURES {
        let tip = fixture(name)["tip"].as_str().map(str::to_owned);
        let m = urdf(path, tip.as_deref()).model;
        let text = m.to_toml();
        let back =
            Model::parse(&text, "back.toml").unwrap_or_else(|e| panic!("{path}: {e}\n{text}"));
        assert_eq!(back.model, m, "{path}");
        assert!(text.starts_with("# Model `"), "{text}");
        assert!(text.contains(&format!("# Imported from {path}")), "{text}");
    }
    let mut tomls = Vec::new();
    for dir in ["models", "examples/models", "robot-symbolic/tests/fixtures"] {
        for entry in std::fs::read_dir(repo(dir)).unwrap() {
            let p = entry.unwrap().path();
            if p.extension().is_some_and(|e| e == "toml") {
                tomls.push(p);
            }
        }
    }
    assert!(tomls.len() >= 6, "{tomls:?}");
    for p in tomls {
        let Ok(loaded) = Model::load(&p) else {
            continue; // a fixture of errors
        };
        let text = loaded.model.to_toml();
        let back = Model::parse(&text, "back.toml")
            .unwrap_or_else(|e| panic!("{}: {e}\n{text}", p.display()));
        assert_eq!(back.model, loaded.model, "{}", p.display());
    }
}

#[test]
fn load_with_reads_either_kind() {
    let dir = std::env::temp_dir().join(format!("robot-sim-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf_text = std::fs::read_to_string(repo("tests/fixtures/urdf/lumping.urdf")).unwrap();
    // By extension, and by content under another extension.
    let by_ext = Model::load_with(&repo("tests/fixtures/urdf/lumping.urdf"), None).unwrap();
    let other = dir.join("arm.txt");
    std::fs::write(&other, &urdf_text).unwrap();
    let by_content = Model::load_with(&other, None).unwrap();
    assert_eq!(by_ext.model.joints, by_content.model.joints);
    // TOML, also written by to_toml.
    let toml = dir.join("arm.toml");
    std::fs::write(&toml, by_ext.model.to_toml()).unwrap();
    assert_eq!(Model::load_with(&toml, None).unwrap().model, by_ext.model);
    let lecture = Model::load_with(&repo("models/planar_2r.toml"), None).unwrap();
    assert_eq!(lecture.model.joints.len(), 2);
    let err = Model::load_with(&repo("models/planar_2r.toml"), Some("link2")).unwrap_err();
    assert!(err.0[0].message.contains("`link2`") && err.0[0].message.contains("TOML"));
    let err = Model::load_with(&dir.join("missing.urdf"), None).unwrap_err();
    assert!(err.0[0].message.contains("cannot read"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

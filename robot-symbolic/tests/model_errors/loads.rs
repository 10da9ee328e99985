//! Files that must load: the shipped models, warnings that are only warnings, parameter
//! docs and values, literals as written.

use super::*;

#[test]
fn the_shipped_models_load_without_errors_or_warnings() {
    for file in ["planar_2r.toml", "planar_3r.toml"] {
        let loaded =
            Model::load(&models_dir().join(file)).unwrap_or_else(|e| panic!("{file}:\n{e}"));
        assert!(
            loaded.warnings.is_empty(),
            "{file}:\n{}",
            render(&loaded.warnings)
        );
    }
}

#[test]
fn planar_2r_is_the_lecture_arm() {
    let loaded =
        Model::load(&models_dir().join("planar_2r.toml")).unwrap_or_else(|e| panic!("{e}"));
    let m = loaded.model;
    assert_eq!(m.name, "planar_2r");
    let names: Vec<&str> = m.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["m1", "m2", "a1", "a2", "g", "b1", "b2", "c1", "c2"]);
    let g = m.parameter("g").unwrap_or_else(|| unreachable!());
    assert_eq!((g.value, g.value_text.as_str()), (9.81, "9.81"));
    assert_eq!(m.parameter("m1").map(|p| p.value_text.as_str()), Some("2"));
    assert!(m.parameters.iter().all(|p| p.doc.is_some()));
    assert_eq!(
        m.gravity[1],
        PExpr::Neg(Box::new(PExpr::Param("g".to_owned())))
    );
    assert_eq!(m.joints.len(), 2);
    assert_eq!(m.joints[1].mass, PExpr::Param("m2".to_owned()));
    assert!(
        m.joints[1]
            .inertia
            .iter()
            .flatten()
            .all(PExpr::is_zero_literal)
    );
}

#[test]
fn puma_560_loads_with_warnings_only() {
    // The classic PUMA 560 parameter set (Armstrong, Khatib and Burdick 1986, as in Corke's
    // toolbox): link 1 has no mass but an inertia, and link 3's principal moments violate the
    // triangle inequality. Physically odd, legal.
    let src = r#"name = "puma560"
dh = "standard"
gravity = [0, 0, -9.81]

[[joints]]
type = "revolute"
a = 0
alpha = "pi/2"
d = 0
theta = 0
mass = 0
inertia = [[0, 0, 0], [0, 0.35, 0], [0, 0, 0]]

[[joints]]
type = "revolute"
a = 0.4318
alpha = 0
d = 0
theta = 0
mass = 17.4
com = [-0.3638, 0.006, 0.2275]
inertia = [[0.13, 0, 0], [0, 0.524, 0], [0, 0, 0.539]]

[[joints]]
type = "revolute"
a = 0.0203
alpha = "-pi/2"
d = 0.15005
theta = 0
mass = 4.8
com = [-0.0203, -0.0141, 0.070]
inertia = [[0.066, 0, 0], [0, 0.086, 0], [0, 0, 0.0125]]

[[joints]]
type = "revolute"
a = 0
alpha = "pi/2"
d = 0.4318
theta = 0
mass = 0.82
com = [0, 0.019, 0]
inertia = [[1.8e-3, 0, 0], [0, 1.3e-3, 0], [0, 0, 1.8e-3]]

[[joints]]
type = "revolute"
a = 0
alpha = "-pi/2"
d = 0
theta = 0
mass = 0.34
inertia = [[0.3e-3, 0, 0], [0, 0.4e-3, 0], [0, 0, 0.3e-3]]

[[joints]]
type = "revolute"
a = 0
alpha = 0
d = 0
theta = 0
mass = 0.09
com = [0, 0, 0.032]
inertia = [[0.15e-3, 0, 0], [0, 0.15e-3, 0], [0, 0, 0.04e-3]]
"#;
    let loaded = Model::parse(src, "puma560.toml").unwrap_or_else(|e| panic!("{e}"));
    let w = &loaded.warnings;
    let text = render(w);
    assert!(w.iter().all(|d| d.severity == Severity::Warning));
    assert!(
        w.iter()
            .any(|d| d.line == 12 && d.message.contains("joint 1: the link has zero mass")),
        "{text}"
    );
    assert!(
        w.iter().any(|d| d.line == 32
            && d.message.contains("joint 3")
            && d.message.contains("triangle")),
        "{text}"
    );
    assert!(text.contains("puma560.toml:12:11: warning:"), "{text}");
    assert_eq!(
        loaded.model.joints[0].dh_row().expect("a DH row").alpha,
        PExpr::Div(Box::new(PExpr::Pi), Box::new(PExpr::Num("2".to_owned())))
    );
    assert_eq!(
        loaded.model.joints[3].inertia[0][0],
        PExpr::Num("0.0018".to_owned())
    );
}

#[test]
fn unused_parameter_is_a_warning() {
    let src = r#"name = "t"
dh = "modified"
gravity = [0, 0, -9.81]
[parameters]
m1 = 1.0
spare = 2
[[joints]]
type = "prismatic"
a = 0
alpha = 0
d = 0
theta = 0
mass = "m1"
"#;
    let loaded = Model::parse(src, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.warnings.len(), 1, "{}", render(&loaded.warnings));
    let w = &loaded.warnings[0];
    assert_eq!((w.line, w.column), (6, 1));
    assert!(
        w.message
            .contains("parameter `spare` is defined but never used")
    );
    assert_eq!(
        w.report(),
        "test.toml:6:1: warning: parameter `spare` is defined but never used"
    );
}

#[test]
fn parameter_docs_defaults_and_setting() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
g = 9.81   # gravity [m/s^2]
m1 = { value = 2, doc = "mass of link 1 [kg]" } # ignored: the table's doc wins
k = -1.5e-3
[[joints]]
type = "revolute"
a = "k^2"
alpha = 0
d = 0
theta = 0
mass = "m1"
"#;
    let mut model = Model::parse(src, "test.toml")
        .unwrap_or_else(|e| panic!("{e}"))
        .model;
    let docs: Vec<Option<&str>> = model.parameters.iter().map(|p| p.doc.as_deref()).collect();
    assert_eq!(
        docs,
        [Some("gravity [m/s^2]"), Some("mass of link 1 [kg]"), None]
    );
    let k = model.parameter("k").unwrap_or_else(|| unreachable!());
    assert_eq!(k.value_text, "-0.0015");
    assert_eq!(
        k.value_expr(),
        PExpr::Neg(Box::new(PExpr::Num("0.0015".to_owned())))
    );
    assert_eq!(model.joints[0].name, "q1");
    assert!(model.set_parameter("m1", 3.0).is_ok());
    assert_eq!(model.parameter_values()("m1"), Some(3.0));
    assert_eq!(
        model.set_parameter("m9", 1.0).map_err(|e| e.to_string()),
        Err("unknown parameter `m9`; the model has: g, m1, k".to_owned())
    );
    let lookup = model.parameter_values();
    let a = model.joints[0]
        .dh_row()
        .map_or(f64::NAN, |row| row.a.eval(&lookup).unwrap_or(f64::NAN));
    assert!((a - 2.25e-6).abs() < 1e-18, "{a}");
}

#[test]
fn missing_file_names_the_path() {
    let path = models_dir().join("no_such_model.toml");
    let err = Model::load(&path).err().unwrap_or_else(|| unreachable!());
    let text = err.to_string();
    assert!(text.contains("no_such_model.toml"), "{text}");
    assert!(text.contains("cannot read model file"), "{text}");
}

#[test]
fn literals_from_toml_numbers() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, -9.81, 0]
[[joints]]
type = "revolute"
a = 1e-3
alpha = -2
d = 0x10
theta = 2.50
mass = 1
"#;
    let j = Model::parse(src, "test.toml")
        .unwrap_or_else(|e| panic!("{e}"))
        .model
        .joints
        .remove(0);
    let j = j.dh_row().expect("a DH row");
    assert_eq!(j.a, PExpr::Num("0.001".to_owned()));
    assert_eq!(j.alpha, PExpr::Neg(Box::new(PExpr::Num("2".to_owned()))));
    assert_eq!(j.d, PExpr::Num("16".to_owned()));
    assert_eq!(j.theta, PExpr::Num("2.5".to_owned()));
}

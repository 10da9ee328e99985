//! Model files that must be rejected (each error at its exact line and column, saying what
//! is wrong), and files that must load.

use std::path::PathBuf;

use robot_symbolic::model::{Diagnostic, Model, PExpr, Severity};

fn errors(source: &str) -> Vec<Diagnostic> {
    match Model::parse(source, "test.toml") {
        Ok(loaded) => panic!("expected errors, the model loaded: {:?}", loaded.model),
        Err(errs) => {
            assert!(!errs.0.is_empty());
            errs.0
        }
    }
}

/// Asserts that the file has exactly one error, at `line`:`column`, containing `phrase`.
fn single_error(source: &str, line: usize, column: usize, phrase: &str) -> Diagnostic {
    let errs = errors(source);
    assert_eq!(errs.len(), 1, "expected one error, got:\n{}", render(&errs));
    let e = errs.into_iter().next().unwrap_or_else(|| unreachable!());
    assert_at(&e, line, column, phrase);
    e
}

fn assert_at(e: &Diagnostic, line: usize, column: usize, phrase: &str) {
    assert_eq!(
        (e.line, e.column),
        (line, column),
        "position of `{}`",
        e.report()
    );
    assert!(
        e.message.contains(phrase),
        "`{}` should contain `{phrase}`",
        e.message
    );
    assert_eq!(e.severity, Severity::Error);
}

fn render(ds: &[Diagnostic]) -> String {
    ds.iter()
        .map(Diagnostic::report)
        .collect::<Vec<_>>()
        .join("\n")
}

fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")
}

#[test]
fn toml_syntax_error() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = @
theta = 0
mass = "m1"
"#;
    single_error(src, 11, 5, "TOML syntax error");
}

#[test]
fn unknown_key_in_a_joint() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "m1"
frction = 0.1
"#;
    let e = single_error(src, 14, 1, "unknown key `frction` in joint 1");
    assert!(e.message.contains("allowed keys: name, type, a, alpha"));
}

#[test]
fn unknown_key_at_top_level_with_suggestion() {
    let src = r#"name = "t"
dh = "standard"
gravty = [0, -9.81, 0]
gravity = [0, -9.81, 0]
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = 1
"#;
    let e = single_error(src, 3, 1, "unknown key `gravty` at the top level");
    assert!(
        e.message.contains("did you mean `gravity`?"),
        "{}",
        e.message
    );
}

#[test]
fn missing_field() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "m1"
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
"#;
    single_error(src, 14, 1, "joint 2: missing field `mass`");
}

#[test]
fn wrong_type() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = true
alpha = 0
d = 0
theta = 0
mass = "m1"
"#;
    single_error(
        src,
        9,
        5,
        "`a` of joint 1 must be a number or an expression string, found a boolean",
    );
}

#[test]
fn wrong_shapes_of_gravity_and_inertia() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, -9.81]
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = 1
inertia = [[1, 0, 0], [0, 1, 0]]
"#;
    let errs = errors(src);
    assert_eq!(errs.len(), 2, "{}", render(&errs));
    assert_at(&errs[0], 3, 11, "`gravity` must be an array of 3 entries");
    assert!(errs[0].message.contains("found 2 entries"));
    assert_at(
        &errs[1],
        11,
        11,
        "`inertia` of joint 1 must be an array of 3 entries",
    );
}

#[test]
fn negative_mass() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "-m1"
"#;
    let e = single_error(src, 13, 8, "joint 1: negative mass");
    assert!(e.message.contains("-1"), "{}", e.message);
}

#[test]
fn asymmetric_inertia() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "m1"
inertia = [[1, 0.1, 0], [0.2, 1, 0], [0, 0, 1]]
"#;
    let e = single_error(src, 14, 26, "joint 1: inertia is not symmetric");
    assert!(
        e.message.contains("inertia[0][1]") && e.message.contains("inertia[1][0]"),
        "{}",
        e.message
    );
}

#[test]
fn symmetric_inertia_written_differently_is_accepted() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "m1"
inertia = [[1, "m1/10", 0], [0.1, 1, 0], [0, 0, 1]]
"#;
    let loaded = Model::parse(src, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.warnings.is_empty(), "{}", render(&loaded.warnings));
}

#[test]
fn unknown_parameter_in_an_expression() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "2*m3"
"#;
    single_error(
        src,
        13,
        11,
        "unknown parameter `m3` in `mass` of joint 1; defined: m1, g",
    );
}

#[test]
fn expression_syntax_error() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "m1 * * 2"
"#;
    let e = single_error(src, 13, 14, "syntax error in `mass` of joint 1");
    assert!(e.message.contains("unexpected `*`"), "{}", e.message);
}

#[test]
fn zero_joints() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, -9.81, 0]
joints = []
"#;
    single_error(src, 4, 10, "the model has no joints");
}

#[test]
fn unknown_joint_type() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "spherical"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "m1"
"#;
    single_error(
        src,
        8,
        8,
        "joint 1: unknown joint type `spherical`; expected `revolute` or `prismatic`",
    );
}

#[test]
fn unknown_dh_convention() {
    let src = r#"name = "t"
dh = "craig"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "m1"
"#;
    single_error(
        src,
        2,
        6,
        "unknown DH convention `craig`; expected `standard`, `modified` or `none`",
    );
}

#[test]
fn duplicate_joint_names() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, -9.81, 0]
[[joints]]
name = "elbow"
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = 1
[[joints]]
name = "elbow"
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = 1
"#;
    single_error(src, 13, 8, "joint 2: duplicate joint name `elbow`");
}

#[test]
fn bad_parameter_names() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, -9.81, 0]
[parameters]
q1 = 1.0
pi = 3.0
qd2 = 1.0
[[joints]]
type = "revolute"
a = "q1 + pi + qd2"
alpha = 0
d = 0
theta = 0
mass = 1
"#;
    let errs = errors(src);
    assert_eq!(errs.len(), 3, "{}", render(&errs));
    assert_at(&errs[0], 5, 1, "bad parameter name `q1`");
    assert_at(&errs[1], 6, 1, "bad parameter name `pi`");
    assert_at(&errs[2], 7, 1, "bad parameter name `qd2`");
}

#[test]
fn division_by_zero_and_sqrt_of_negative_at_the_defaults() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-g", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
type = "revolute"
a = "1/(g - g)"
alpha = 0
d = "sqrt(-m1)"
theta = 0
mass = "m1"
"#;
    let errs = errors(src);
    assert_eq!(errs.len(), 2, "{}", render(&errs));
    assert_at(&errs[0], 9, 5, "`a` of joint 1 cannot be evaluated");
    assert!(errs[0].message.contains("division by zero"));
    assert_at(&errs[1], 11, 5, "`d` of joint 1 cannot be evaluated");
    assert!(errs[1].message.contains("square root of a negative number"));
}

#[test]
fn non_finite_numbers() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, nan, 0]
[parameters]
m1 = inf
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "m1"
"#;
    let errs = errors(src);
    assert_eq!(errs.len(), 2, "{}", render(&errs));
    assert_at(&errs[0], 3, 15, "not a finite number");
    assert_at(
        &errs[1],
        5,
        6,
        "parameter `m1`: `inf` is not a finite number",
    );
}

#[test]
fn parameter_values_must_be_plain_numbers() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, -9.81, 0]
[parameters]
m1 = "2*3"
[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "m1"
"#;
    single_error(src, 5, 6, "parameter `m1` must be a plain number");
}

#[test]
fn many_semantic_errors_are_reported_together() {
    let src = r#"name = "t"
dh = "standard"
gravity = [0, "-gee", 0]
[parameters]
m1 = 1.0
g = 9.81
[[joints]]
name = "shoulder"
type = "revolute"
a = 0.5
alpha = "pi/"
d = 0
theta = 0
mass = "-m1"
inertia = [[1, 2, 0], [0, 1, 0], [0, 0, 1]]
[[joints]]
name = "shoulder"
type = "prismatic"
a = 0.5
alpha = 0
d = 0
theta = 0
mass = "m2"
"#;
    let errs = errors(src);
    let text = render(&errs);
    assert_eq!(errs.len(), 6, "{text}");
    assert_at(&errs[0], 3, 17, "unknown parameter `gee` in `gravity[1]`");
    assert_at(&errs[1], 11, 13, "syntax error in `alpha` of joint 1");
    assert_at(&errs[2], 14, 8, "joint 1: negative mass");
    assert_at(&errs[3], 15, 24, "joint 1: inertia is not symmetric");
    assert_at(&errs[4], 17, 8, "joint 2: duplicate joint name `shoulder`");
    assert_at(
        &errs[5],
        23,
        9,
        "unknown parameter `m2` in `mass` of joint 2",
    );
    assert!(
        text.starts_with("test.toml:3:17: error: unknown parameter"),
        "{text}"
    );
}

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

//! Model files that must be rejected (each error at its exact line and column, saying what
//! is wrong), and (in `loads`) files that must load.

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

mod loads;
mod sizes;

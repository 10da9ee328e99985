//! Never hang: the automatic strategy derives the closed form only where it is cheap (its
//! cost measured under a budget, robot_symbolic::codegen::budget), `--strategy` chooses on
//! every command that derives, and a closed form too large to print or to derive is
//! refused at once. The URDFs are example-robot-data's (tests/fixtures/urdf/README.md):
//! before the budget, `eval` of the SO-100 arm took minutes and `derive` of the xArm7 ran
//! out of memory.
//!
//! No test here measures speed (that is the benchmarks' business): they check the
//! deterministic choice, and a generous hang guard kills a process still running after
//! [`GUARD`] seconds.

mod common;

use common::{TempDir, robot_sim_within, summary};
use serde_json::Value;

/// Seconds after which a command counts as hung.
const GUARD: u64 = 60;

const SO100: &str = "tests/fixtures/urdf/so100.urdf";
const HEXTILT: &str = "tests/fixtures/urdf/hextilt_flying_arm_5.urdf";
const XARM7: &str = "examples/urdf/xarm7.urdf";

fn ok(args: &[&str]) -> (String, String) {
    let (code, out, err) = robot_sim_within(args, GUARD);
    assert_eq!(code, 0, "{args:?}: {err}");
    (out, err)
}

/// A refusal: exit code 2 and an error of one line (after the model's warnings), returned.
fn refused(args: &[&str]) -> String {
    let (code, out, err) = robot_sim_within(args, GUARD);
    assert_eq!(code, 2, "{args:?}: {out}{err}");
    assert!(out.is_empty(), "{out}");
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| !l.contains(": warning: ") && !l.starts_with("note: "))
        .collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].starts_with("robot-sim: error: "), "{err}");
    lines[0].to_owned()
}

fn numbers(v: &Value, out: &mut Vec<f64>) {
    match v {
        Value::Number(x) => out.push(x.as_f64().expect("f64")),
        Value::Array(xs) => xs.iter().for_each(|x| numbers(x, out)),
        Value::Object(m) => m.values().for_each(|x| numbers(x, out)),
        _ => {}
    }
}

/// `eval` of `model` at a state under a strategy: every number of its JSON.
fn eval(model: &str, n: usize, strategy: &str) -> Vec<f64> {
    let state = |k: usize| {
        (0..n)
            .map(|i| format!("{}", 0.1 * (i + k) as f64 - 0.3))
            .collect::<Vec<_>>()
            .join(",")
    };
    let (q, qd, tau) = (state(0), state(3), state(5));
    let (out, _) = ok(&[
        "eval",
        model,
        "--q",
        &q,
        "--qd",
        &qd,
        "--tau",
        &tau,
        "--strategy",
        strategy,
    ]);
    let mut v = Vec::new();
    numbers(&serde_json::from_str(&out).expect("JSON"), &mut v);
    v
}

fn agree(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
            "{what}: {x} vs {y}"
        );
    }
}

/// The function names `derive --format program` labels with `how`.
fn labelled(listing: &str, how: &str) -> Vec<String> {
    let tag = format!(" ({how}): ");
    listing
        .lines()
        .filter(|l| !l.starts_with(' '))
        .filter_map(|l| l.split_once(&tag).map(|(name, _)| name.to_owned()))
        .collect()
}

#[test]
fn so100_evaluates_through_the_recursion_as_every_strategy_agrees() {
    // Six joints, its frames turned by 1.57079 and -1.8 rad (constant angles of the
    // trigonometric basis), diagonal inertias: the closed form costs more than the budget.
    let auto = eval(SO100, 6, "auto");
    agree(&auto, &eval(SO100, 6, "recursive"), "auto vs recursive");
    agree(&auto, &eval(SO100, 6, "closed-form"), "auto vs closed-form");
}

#[test]
fn so100_program_is_the_recursion_and_says_so() {
    let (auto, _) = ok(&["derive", SO100, "--format", "program"]);
    assert!(labelled(&auto, "closed form").is_empty(), "{auto}");
    assert_eq!(labelled(&auto, "recursive").len(), 13, "{auto}");
    let (rec, _) = ok(&[
        "derive",
        SO100,
        "--format",
        "program",
        "--strategy",
        "recursive",
    ]);
    assert_eq!(auto, rec);
    let (closed, _) = ok(&[
        "derive",
        SO100,
        "--format",
        "program",
        "--strategy",
        "closed-form",
    ]);
    assert_eq!(labelled(&closed, "closed form").len(), 13);
    // Its equations print (in well under the limit).
    let (text, _) = ok(&["derive", SO100]);
    assert!(text.contains("M11 = "), "{}", &text[..200.min(text.len())]);
}

#[test]
fn so100_simulates_as_with_the_recursion() {
    let (a, b) = (TempDir::new("auto"), TempDir::new("recursive"));
    let run = |dir: &TempDir, strategy: &str| {
        ok(&[
            "simulate",
            SO100,
            "--duration",
            "2",
            "--no-plots",
            "--strategy",
            strategy,
            "--out",
            dir.s(),
        ])
        .0
    };
    let out = run(&a, "auto");
    assert!(
        out.contains("(recursive: the closed form would cost ~"),
        "{out}"
    );
    run(&b, "recursive");
    let (sa, sb) = (summary(&a), summary(&b));
    assert_eq!(sa["final"], sb["final"]);
}

#[test]
fn hextilt_evaluates_and_tracks_through_the_recursion() {
    // Five joints whose closed form would cost some 0.8 s: declined on the projection from
    // four of them.
    let auto = eval(HEXTILT, 5, "auto");
    agree(&auto, &eval(HEXTILT, 5, "recursive"), "auto vs recursive");
    let (program, _) = ok(&["derive", HEXTILT, "--format", "program"]);
    assert!(labelled(&program, "closed form").is_empty());
    let dir = TempDir::new("track");
    let (out, _) = ok(&[
        "track",
        HEXTILT,
        "--duration",
        "0.2",
        "--move-time",
        "0.1",
        "--no-plots",
        "--out",
        dir.s(),
    ]);
    assert!(
        out.contains("(recursive: the closed form would cost"),
        "{out}"
    );
}

#[test]
fn xarm7_text_derive_is_refused_at_once_naming_format_program() {
    for format in ["text", "latex", "json"] {
        let err = refused(&["derive", XARM7, "--format", format]);
        assert!(err.contains("--format program"), "{err}");
        assert!(err.contains("--expand"), "{err}");
        assert!(
            err.contains("projected from the mass matrix of its first 3 of 7 joints"),
            "{err}"
        );
    }
    // Its programs: the recursion.
    let (program, _) = ok(&["derive", XARM7, "--format", "program"]);
    assert!(labelled(&program, "closed form").is_empty());
}

#[test]
fn a_closed_form_asked_for_and_too_large_is_refused_naming_the_alternatives() {
    let q = "0,0,0,0,0,0,0";
    let err = refused(&[
        "eval",
        XARM7,
        "--q",
        q,
        "--qd",
        q,
        "--strategy",
        "closed-form",
    ]);
    assert!(err.contains("--strategy closed-form: the expanded closed form would take about"));
    assert!(err.contains("`--strategy recursive` (or `auto`)"), "{err}");
    let dir = TempDir::new("out");
    let err = refused(&[
        "simulate",
        XARM7,
        "--strategy",
        "closed-form",
        "--out",
        dir.s(),
    ]);
    assert!(err.contains("`--strategy recursive`"), "{err}");
    assert!(!dir.path().exists());
    let err = refused(&[
        "derive",
        "examples/models/chain12.toml",
        "--format",
        "program",
        "--strategy",
        "closed-form",
    ]);
    assert!(
        err.contains("`--expand` derives the closed form anyway"),
        "{err}"
    );
}

#[test]
fn recursive_text_derive_is_an_error_naming_format_program() {
    let err = refused(&["derive", "models/planar_2r.toml", "--strategy", "recursive"]);
    assert!(err.contains("`--format program`"), "{err}");
    // --strategy closed-form is what the text prints anyway.
    let (a, _) = ok(&["derive", "models/planar_2r.toml"]);
    let (b, _) = ok(&[
        "derive",
        "models/planar_2r.toml",
        "--strategy",
        "closed-form",
    ]);
    assert_eq!(a, b);
}

#[test]
fn the_planar_arm_keeps_its_closed_form_and_a_builtin_derives_the_strategy_asked_for() {
    let (program, _) = ok(&["derive", "models/planar_2r.toml", "--format", "program"]);
    let closed = labelled(&program, "closed form");
    for f in ["coriolis_matrix", "gravity", "other_effects", "terms"] {
        assert!(closed.iter().any(|c| c == f), "{f}: {closed:?}");
    }
    let (a, b) = (TempDir::new("compiled"), TempDir::new("recursive"));
    let (out, err) = ok(&["simulate", "--duration", "1", "--no-plots", "--out", a.s()]);
    assert!(out.contains("(compiled in)"), "{out}");
    // The lecture's scheme drifts, as the lecture shows: a note, nothing else.
    assert!(
        err.lines()
            .all(|l| l.starts_with("note: the energy balance drifts")),
        "{err}"
    );
    let (out, err) = ok(&[
        "simulate",
        "--duration",
        "1",
        "--no-plots",
        "--strategy",
        "recursive",
        "--out",
        b.s(),
    ]);
    assert!(out.contains("(derived at run time)"), "{out}");
    assert!(
        err.contains(
            "note: --strategy recursive: the equations of planar_2r are derived at run time"
        ),
        "{err}"
    );
    assert_eq!(summary(&b)["dynamics"], "derived at run time");
    let q = |d: &TempDir, i: usize| summary(d)["final"]["q"][i].as_f64().expect("q");
    for i in 0..2 {
        assert!((q(&a, i) - q(&b, i)).abs() < 1e-9, "joint {i}");
    }
}

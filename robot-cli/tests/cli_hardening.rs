//! Issue 11: no input crashes the command line, however long or deep; closed pipes end
//! quietly; messages show only the start of a huge expression. Issue 18: exact constants
//! too large to derive with are errors at their position, not minutes of work.

mod common;

use common::{TempDir, robot_sim, robot_sim_within, root};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// The lecture's model file with joint 1's `a` replaced by `a`.
fn model_with_a(dir: &TempDir, name: &str, a: &str) -> PathBuf {
    let src =
        fs::read_to_string(root().join("models/planar_2r.toml")).expect("the lecture's model");
    assert!(src.contains("a = \"a1\""));
    let path = dir.join(name);
    fs::write(
        &path,
        src.replacen("a = \"a1\"", &format!("a = \"{a}\""), 1),
    )
    .expect("write");
    path
}

/// Runs and checks: not a crash (an exit code, not a signal), no panic, within `secs`.
fn no_crash(args: &[&str], secs: u64) -> (i32, String, String) {
    let start = Instant::now();
    let (code, out, err) = robot_sim(args);
    let took = start.elapsed();
    assert!(code == 0 || code == 1 || code == 2, "exit {code}: {err}");
    assert!(
        !err.contains("panicked") && !err.contains("overflow"),
        "{err}"
    );
    assert!(took < Duration::from_secs(secs), "took {took:?}");
    (code, out, err)
}

#[test]
fn a_torque_text_of_40000_terms_is_a_clear_error() {
    let dir = TempDir::created("tau-sum");
    let sum = vec!["0"; 40_000].join("+");
    let out = dir.join("out");
    let (code, _, err) = no_crash(
        &["simulate", "--tau", &sum, "--tau", "0", "--out", s(&out)],
        30,
    );
    assert_eq!(code, 2);
    assert!(err.contains("the limit is"), "{err}");
    assert!(
        err.len() < 400,
        "the message echoes the whole text: {} bytes",
        err.len()
    );
    assert!(!out.exists());
}

#[test]
fn torque_texts_nested_deep_or_with_many_signs_are_clear_errors() {
    let dir = TempDir::created("tau-deep");
    let out = dir.join("out");
    let parens = format!("{}0{}", "(".repeat(60_000), ")".repeat(60_000));
    let signs = format!("{}1", "-".repeat(120_000));
    let short_parens = format!("{}0{}", "(".repeat(100), ")".repeat(100));
    let short_signs = format!("{}1", "-".repeat(100));
    for (text, phrase) in [
        (parens.as_str(), "the limit is"),
        (signs.as_str(), "the limit is"),
        (short_parens.as_str(), "nested more than"),
        (short_signs.as_str(), "signs in a row"),
    ] {
        let (code, _, err) = no_crash(
            &["simulate", "--tau", text, "--tau", "0", "--out", s(&out)],
            30,
        );
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(phrase), "`{err}` lacks `{phrase}`");
        assert!(err.len() < 400, "{} bytes", err.len());
    }
}

#[test]
fn torque_texts_within_the_limits_run() {
    let dir = TempDir::created("tau-fine");
    let out = dir.join("out");
    let sum = vec!["0.001*q1"; 450].join("+");
    let nested = format!("{}0{}", "(".repeat(60), ")".repeat(60));
    for text in [sum.as_str(), nested.as_str(), "- - -0.1"] {
        let (code, _, err) = no_crash(
            &[
                "simulate",
                "--tau",
                text,
                "--tau",
                "0",
                "--duration",
                "0.1",
                "--no-plots",
                "--out",
                s(&out),
            ],
            30,
        );
        assert_eq!(code, 0, "{err}");
    }
}

#[test]
fn a_model_expression_of_30000_terms_derives() {
    let dir = TempDir::created("model-sum");
    let sum = vec!["a1/30000"; 30_000].join(" + ");
    let m = model_with_a(&dir, "sum.toml", &sum);
    let (code, out, err) = no_crash(&["derive", s(&m)], 60);
    assert_eq!(code, 0, "{err}");
    // 30000 * a1/30000 is exactly a1: the lecture's equations come out.
    assert!(
        out.contains("M11 = m1 a1^2 + m2 a1^2 + m2 a2^2 + 2 m2 a1 a2 C2"),
        "{out}"
    );
    let prod = vec!["a1"; 30_000].join("*");
    let m = model_with_a(&dir, "prod.toml", &format!("({prod})^0"));
    let (code, _, err) = no_crash(&["derive", s(&m)], 60);
    assert!(code == 0 || code == 2, "{err}");
}

#[test]
fn deep_model_expressions_are_errors_that_show_only_their_start() {
    let dir = TempDir::created("model-deep");
    for (name, text) in [
        (
            "parens.toml",
            format!("{}a1{}", "(".repeat(60_000), ")".repeat(60_000)),
        ),
        ("signs.toml", format!("{}a1", "-".repeat(120_000))),
    ] {
        let m = model_with_a(&dir, name, &text);
        let (code, _, err) = no_crash(&["derive", s(&m)], 30);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("nested more than 200 levels"), "{err}");
        assert!(err.contains("characters)"), "{err}");
        assert!(
            err.len() < 600,
            "the message echoes the expression: {} bytes",
            err.len()
        );
        // One "error:", not "robot-sim: error: ...: error:".
        assert_eq!(err.matches("error:").count(), 1, "{err}");
    }
}

#[test]
fn exact_constants_too_large_to_derive_with_are_errors_at_their_position() {
    let dir = TempDir::created("exact-size");
    let q = ["--q", "0.1,0.2", "--qd", "0,0"];
    for (name, a, phrase) in [
        (
            "prod5000.toml",
            vec!["1.0000001"; 5_000].join("*"),
            "exact constant too large (over 1000 digits)",
        ),
        (
            "prod50000.toml",
            vec!["1.0000001"; 50_000].join("*"),
            "exact constant too large (over 1000 digits)",
        ),
        (
            "pow.toml",
            "((1.0000001^64)^64)^64".to_owned(),
            "exact constant too large",
        ),
        (
            "terms.toml",
            "(a1 + a2 + m1 + m2 + g + b1 + b2 + c1 + c2)^64".to_owned(),
            "expands to over 10000 terms",
        ),
        (
            "digits.toml",
            format!("0.{}", "3".repeat(10_000)),
            "has over 1000 digits",
        ),
    ] {
        let m = model_with_a(&dir, name, &a);
        let mut args = vec!["eval", s(&m)];
        args.extend(q);
        // A guard against a hang (5,000 factors took 78 s before the bound), not a timing.
        let (code, _, err) = robot_sim_within(&args, 30);
        assert_eq!(code, 2, "{name}: {err}");
        // joint 1's `a`, on line 32 of the lecture's file, its value at column 5.
        let at = format!("{}:32:5: `a` of joint 1: ", m.display());
        assert!(err.contains(&at), "{name}: {err}");
        assert!(err.contains(phrase), "{name}: {err}");
        assert!(err.len() < 600, "{name}: {} bytes", err.len());
    }
}

#[test]
fn command_line_numbers_are_evaluated_in_floating_point_and_shown_short() {
    let prod = vec!["1.0000001"; 5_000].join("*");
    let digits = format!("0.{}", "3".repeat(10_000));
    let deep = format!("{}1{}", "(".repeat(60_000), ")".repeat(60_000));
    // No exact arithmetic on these: a long product or decimal is just a number.
    for q in [format!("{prod},0"), format!("{digits},0")] {
        let (code, _, err) = robot_sim_within(
            &["eval", "models/planar_2r.toml", "--q", &q, "--qd", "0,0"],
            30,
        );
        assert_eq!(code, 0, "{err}");
    }
    for (flag, value, phrase) in [
        ("--q", format!("{deep},0"), "nested more than 200 levels"),
        ("--set", "m1=1.1^100000".to_owned(), "not finite"),
        ("--set", format!("m1={deep}"), "nested more than 200 levels"),
    ] {
        let mut args = vec!["eval", "models/planar_2r.toml", "--qd", "0,0", flag, &value];
        if flag != "--q" {
            args.extend(["--q", "0,0"]);
        }
        let (code, _, err) = robot_sim_within(&args, 30);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(phrase), "{err}");
        assert!(
            err.len() < 400,
            "the message echoes the text: {} bytes",
            err.len()
        );
    }
}

#[test]
fn a_closed_stdout_pipe_ends_quietly() {
    for args in [
        &["derive", "models/planar_2r.toml"][..],
        &[
            "derive",
            "examples/models/puma560.toml",
            "--format",
            "program",
        ][..],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_robot-sim"))
            .args(args)
            .current_dir(root())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("robot-sim runs");
        // Close the read end at once, as `| head -1` does after its line.
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("waits");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.contains("Broken pipe"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
}

#[test]
fn output_every_decimates_the_csv_and_keeps_the_last_sample() {
    let dir = TempDir::created("output-every");
    let out = dir.join("d");
    let (code, _, err) = robot_sim(&[
        "simulate",
        "--out",
        s(&out),
        "--no-plots",
        "--output-every",
        "7",
    ]);
    assert_eq!(code, 0, "{err}");
    let csv = fs::read_to_string(out.join("trajectory.csv")).expect("csv");
    let times: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().expect("t").parse().expect("number"))
        .collect();
    // Samples 0, 7, 14, ..., 1197 and the last, 1200 (t = 12 s).
    assert_eq!(times.len(), 1200 / 7 + 2);
    assert!((times[1] - 0.07).abs() < 1e-12);
    assert_eq!(*times.last().expect("last"), 12.0);
    let (code, _, err) = robot_sim(&["simulate", "--out", s(&out), "--output-every", "0"]);
    assert_eq!(code, 2, "{err}");
}

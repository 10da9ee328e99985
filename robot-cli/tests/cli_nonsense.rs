//! Issue 11, section 4: nonsense in, a clear word out.

mod common;

use common::{TempDir, robot_sim, root};
use std::fs;
use std::path::{Path, PathBuf};

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

fn lecture() -> String {
    fs::read_to_string(root().join("models/planar_2r.toml")).expect("the lecture's model")
}

/// The lecture's model with `from` replaced by `to` (once), written to `dir/name`.
fn edited(dir: &TempDir, name: &str, from: &str, to: &str) -> PathBuf {
    let src = lecture();
    assert!(src.contains(from), "{from}");
    let p = dir.join(name);
    fs::write(&p, src.replacen(from, to, 1)).expect("write");
    p
}

#[test]
fn negative_friction_is_rejected_in_the_file_and_by_set() {
    let dir = TempDir::created("friction");
    let m = edited(&dir, "neg.toml", "b1 = 0.5", "b1 = -0.5");
    let (code, _, err) = robot_sim(&["derive", s(&m)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("negative viscous friction"), "{err}");
    let out = dir.join("out");
    let (code, _, err) = robot_sim(&["simulate", "--set", "c1=-5", "--out", s(&out)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("negative coulomb friction"), "{err}");
    assert!(!out.exists());
    let (code, _, err) = robot_sim(&[
        "eval",
        "models/planar_2r.toml",
        "--q",
        "0,0",
        "--qd",
        "0,0",
        "--set",
        "m2=-1",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("negative mass"), "{err}");
}

#[test]
fn a_negative_principal_moment_is_an_error_and_the_triangle_inequality_a_warning() {
    let dir = TempDir::created("inertia");
    let src = lecture().replacen(
        "com = [0, 0, 0]     # point mass at the tip of link 1",
        "com = [0, 0, 0]\ninertia = [[-0.1, 0, 0], [0, 0.2, 0], [0, 0, 0.2]]",
        1,
    );
    let m = dir.join("neg-inertia.toml");
    fs::write(&m, src).expect("write");
    let (code, _, err) = robot_sim(&["derive", s(&m)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("negative principal moment"), "{err}");
    let (code, _, err) = robot_sim(&[
        "derive",
        "examples/models/puma560.toml",
        "--format",
        "program",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning: ") && err.contains("triangle inequality"),
        "{err}"
    );
}

#[test]
fn a_model_without_mass_warns_that_m_is_singular() {
    let dir = TempDir::created("massless");
    let src = lecture()
        .replacen("m1 = 2.0", "m1 = 0.0", 1)
        .replacen("m2 = 1.0", "m2 = 0.0", 1);
    let m = dir.join("massless.toml");
    fs::write(&m, src).expect("write");
    let (code, _, err) = robot_sim(&["derive", s(&m)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning: ") && err.contains("singular"),
        "{err}"
    );
}

#[test]
fn flags_that_do_not_apply_are_errors() {
    let dir = TempDir::created("flags");
    let out = dir.join("out");
    for (args, phrase) in [
        (
            &["--integrator", "rk4", "--rtol", "1e-3"][..],
            "--rtol: applies only",
        ),
        (&["--atol", "1e-3"][..], "--atol: applies only"),
        (&["--max-steps", "10"][..], "--max-steps: applies only"),
        (
            &["--friction-scale", "0.1"][..],
            "--friction-scale: applies only",
        ),
        (
            &["--friction", "exact", "--friction-scale", "0.1"][..],
            "--friction-scale",
        ),
    ] {
        let mut all = vec!["simulate"];
        all.extend_from_slice(args);
        all.extend(["--out", s(&out)]);
        let (code, _, err) = robot_sim(&all);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(phrase), "{args:?}: {err}");
        assert!(!out.exists());
    }
}

#[test]
fn derive_and_eval_take_built_in_names_and_a_file_of_that_name_wins() {
    let (code, out, err) = robot_sim(&["derive", "planar_3r"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("# planar_3r: 3 joints"), "{out}");
    let (code, out, err) = robot_sim(&["eval", "planar_2r", "--q", "0,0", "--qd", "0,0"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"M\""), "{out}");
    // A file named like a built-in model is used, with a note.
    let dir = TempDir::created("names");
    let f = edited(&dir, "planar_2r", "m1 = 2.0", "m1 = 7.0");
    let (code, out, err) = robot_sim(&["derive", s(&f), "--set", "m2=1"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("m1 = 7"), "{out}");
    let _ = err;
}

#[test]
fn derive_set_substitutes_only_the_named_parameter() {
    let (code, out, err) = robot_sim(&["derive", "models/planar_2r.toml", "--set", "m1=3"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("M11 = m2 a1^2 + m2 a2^2 + 3 a1^2 + 2 m2 a1 a2 C2"),
        "{out}"
    );
    assert!(out.contains("M22 = m2 a2^2"), "{out}");
    assert!(out.contains("m1 = 3 (folded)"), "{out}");
    // --fold still folds everything.
    let (code, out, err) =
        robot_sim(&["derive", "models/planar_2r.toml", "--fold", "--set", "m1=3"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("M22 = 4/25"), "{out}");
}

#[test]
fn directories_and_empty_files_are_not_not_found() {
    let dir = TempDir::created("not-models");
    let empty = dir.join("empty.toml");
    fs::write(&empty, "").expect("write");
    for (model, phrase) in [
        (dir.s().to_owned(), "is a directory"),
        (s(&empty).to_owned(), "is empty"),
        ("/dev/null".to_owned(), "is empty"),
    ] {
        for cmd in ["derive", "simulate"] {
            let out = dir.join("out");
            let (code, _, err) =
                robot_sim(&[cmd, &model, "--out", s(&out)][..if cmd == "derive" { 2 } else { 4 }]);
            assert_eq!(code, 2, "{cmd} {model}: {err}");
            assert!(err.contains(phrase), "{cmd} {model}: {err}");
            assert!(!err.contains("not found"), "{cmd} {model}: {err}");
        }
    }
}

#[test]
fn the_summary_separates_friction_losses_from_drift_and_warns_on_lecture_euler_drift() {
    let dir = TempDir::created("energy");
    let out = dir.join("out");
    let (code, stdout, err) = robot_sim(&["simulate", "--no-plots", "--out", s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("lost to friction"), "{stdout}");
    assert!(stdout.contains("numerical drift"), "{stdout}");
    // The PUMA's default (rk45) keeps the balance; with lecture-euler it gains energy: one
    // warning line that names the fix, and summary.json's verdict says so.
    let (code, _, err) = robot_sim(&[
        "simulate",
        "examples/models/puma560.toml",
        "--duration",
        "3",
        "--no-plots",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("drifts"), "{err}");
    let summary = |out: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
    };
    assert_eq!(summary(&out)["energy"]["verdict"], "ok");
    let (code, _, err) = robot_sim(&[
        "simulate",
        "examples/models/puma560.toml",
        "--integrator",
        "lecture-euler",
        "--duration",
        "3",
        "--no-plots",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let warnings: Vec<&str> = err.lines().filter(|l| l.contains("drifts")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].starts_with("warning: the energy balance drifts"),
        "{err}"
    );
    assert!(warnings[0].contains("--integrator rk45"), "{err}");
    assert_eq!(summary(&out)["energy"]["verdict"], "drift");
    // The lecture's arm with its own scheme runs as in the lecture: a note, no warning.
    let (code, _, err) = robot_sim(&["simulate", "--no-plots", "--out", s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("warning"), "{err}");
    assert!(err.contains("note: the energy balance drifts"), "{err}");
    // rk4 on the lecture's arm: no warning.
    let (code, _, err) = robot_sim(&[
        "simulate",
        "--integrator",
        "rk4",
        "--no-plots",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("drifts"), "{err}");
}

#[test]
fn the_sample_limit_message_is_short_and_suggests_a_shorter_duration() {
    let dir = TempDir::created("samples");
    let out = dir.join("out");
    let (code, _, err) = robot_sim(&["simulate", "--dt", "1e-300", "--out", s(&out)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("shorter duration"), "{err}");
    assert!(err.len() < 300, "{err}");
}

#[test]
fn one_model_file_error_says_error_once() {
    let dir = TempDir::created("once");
    let m = edited(&dir, "bad.toml", "a = \"a1\"", "a = \"a1 +\"");
    let (code, _, err) = robot_sim(&["derive", s(&m)]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.matches("error:").count(), 1, "{err}");
    assert!(err.starts_with("robot-sim: error: "), "{err}");
}

//! The `track` subcommand, run as a user runs it: defaults, outputs and their columns,
//! model mismatch from flags and from a scenario, `--tau g1..` in `simulate`, bad input.

mod common;

use common::{TempDir, robot_sim, run_ok, summary};
use serde_json::Value;
use std::fs;
use std::path::Path;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn max(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

#[test]
fn defaults_move_the_lecture_arm_from_hanging_to_horizontal() {
    let dir = TempDir::new("defaults");
    let out = run_ok("track", &dir, &[]);
    assert!(out.contains("planar_2r (compiled in)"), "{out}");
    assert!(out.contains("computed-torque"), "{out}");
    for f in [
        "trajectory.csv",
        "tracking.png",
        "error.png",
        "torque.png",
        "arm.gif",
        "arm.png",
        "arm.html",
        "summary.json",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing: {out}");
    }
    // PNG and GIF signatures.
    let png = fs::read(dir.join("tracking.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let gif = fs::read(dir.join("arm.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");

    let s = summary(&dir);
    assert_eq!(s["controller"]["law"], "computed-torque");
    assert_eq!(s["profile"]["shape"], "quintic");
    assert_eq!(s["integrator"], "rk4");
    let tr = &s["tracking"];
    for key in ["rms_error", "max_error", "final_error", "max_torque"] {
        assert_eq!(floats(&tr[key]).len(), 2, "{key}: {tr}");
    }
    assert!(max(&floats(&tr["max_error"])) < 1e-6, "{tr}");
    assert!(
        max(&floats(&tr["max_torque"])) > 10.0,
        "holds the arm up: {tr}"
    );
    let q = floats(&s["final"]["q"]);
    assert!(max(&q) < 1e-6, "horizontal: {q:?}");

    // The CSV: simulate's columns, then the desired states and errors.
    let text = fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert_eq!(
        header,
        "t,q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2,kinetic_energy,potential_energy,total_energy,\
         q_des1,q_des2,qd_des1,qd_des2,e1,e2"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3001);
    let first = &rows[0];
    assert_eq!(first[1], -std::f64::consts::FRAC_PI_2);
    assert_eq!(first[12], -std::f64::consts::FRAC_PI_2);
    for r in &rows {
        assert_eq!(r[16], r[12] - r[1]);
        assert_eq!(r[17], r[13] - r[2]);
    }
    let mid = &rows[1000]; // t = 1: half way, top speed
    assert!((mid[12] + std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    assert!(mid[14] > 1.0);
}

#[test]
fn pd_and_feedforward_under_mismatch_and_the_scenario() {
    // Plain PD sags under gravity: the final error is about g/Kp.
    let dir = TempDir::new("pd");
    run_ok("track", &dir, &["--controller", "pd", "--no-plots"]);
    let s = summary(&dir);
    let e = floats(&s["tracking"]["final_error"]);
    assert!(e[0] > 0.1, "{e:?}");
    assert!(!dir.join("tracking.png").exists());

    // Feedforward with 20 % heavier masses in its model: falls off the path.
    let dir = TempDir::new("ff");
    let out = run_ok(
        "track",
        &dir,
        &[
            "--controller",
            "feedforward",
            "--controller-set",
            "m1=2.4",
            "--controller-set",
            "m2=1.2",
            "--no-plots",
        ],
    );
    assert!(
        out.contains("controller's model: m1 = 2.4, m2 = 1.2"),
        "{out}"
    );
    let s = summary(&dir);
    assert_eq!(s["controller"]["parameters"]["m2"], 1.2);
    assert_eq!(s["parameters"]["m2"], 1.0);
    assert!(max(&floats(&s["tracking"]["final_error"])) > 0.2, "{s}");

    // The shipped scenario: computed torque with the same mismatch settles next to the
    // target (the steady-state error of its wrong gravity model, ~0.033 rad).
    let dir = TempDir::new("scenario");
    run_ok(
        "track",
        &dir,
        &["--scenario", "scenarios/track-mismatch.toml", "--no-plots"],
    );
    let s = summary(&dir);
    assert_eq!(s["controller"]["model_changes"]["m1"], 2.4);
    let e = floats(&s["tracking"]["final_error"]);
    assert!(max(&e) > 0.01 && max(&e) < 0.05, "{e:?}");
    assert!(max(&floats(&s["tracking"]["max_error"])) < 0.05);
}

#[test]
fn trapezoid_via_points_saturation_and_a_run_time_model() {
    let dir = TempDir::new("trap");
    run_ok(
        "track",
        &dir,
        &[
            "--profile",
            "trapezoid",
            "--to",
            "0.5,0.8",
            "--vmax",
            "1,2",
            "--amax",
            "3",
            "--tau-max",
            "40,15",
            "--no-plots",
        ],
    );
    let s = summary(&dir);
    // Joint 1 moves pi/2 + 0.5 at <= 1 rad/s: the move stretches beyond 2 s.
    let end = s["profile"]["end_time"].as_f64().unwrap();
    assert!((end - ((std::f64::consts::FRAC_PI_2 + 0.5) / 1.0 + 1.0 / 3.0)).abs() < 1e-9);
    let tmax = floats(&s["tracking"]["max_torque"]);
    assert!(tmax[0] <= 40.0 && tmax[1] <= 15.0, "{tmax:?}");

    let dir = TempDir::new("via");
    run_ok(
        "track",
        &dir,
        &[
            "--via",
            "-0.8,0.9",
            "--move-time",
            "3",
            "--duration",
            "3.5",
            "--derive-at-runtime",
        ],
    );
    let s = summary(&dir);
    assert_eq!(s["dynamics"], "derived at run time");
    assert!(max(&floats(&s["tracking"]["max_error"])) < 1e-5);
    assert!(dir.join("arm.gif").is_file());

    // rk45 runs with stick-slip friction by default (as simulate).
    let dir = TempDir::new("rk45");
    run_ok(
        "track",
        &dir,
        &["--integrator", "rk45", "--controller", "pd", "--no-plots"],
    );
    let s = summary(&dir);
    assert_eq!(s["friction"], "stick-slip");
    assert!(floats(&s["tracking"]["final_error"])[0] > 0.1);

    // A model file (3 joints, derived at run time) with defaults.
    let dir = TempDir::new("3r-file");
    run_ok(
        "track",
        &dir,
        &["models/planar_3r.toml", "--move-time", "1", "--no-plots"],
    );
    let s = summary(&dir);
    assert_eq!(floats(&s["tracking"]["rms_error"]).len(), 3);
}

#[test]
fn bad_input_is_a_clear_error_and_writes_nothing() {
    let cases: &[(&[&str], &str)] = &[
        (&["--to", "0,0,0"], "--to: expected 2"),
        (&["--from", "1"], "--from: expected 2"),
        (&["--kp", "100,-5"], "--kp[2]: must be >= 0, got -5"),
        (&["--kd", "-1"], "--kd[1]: must be >= 0"),
        (&["--move-time", "0"], "--move-time: must be > 0, got 0"),
        (&["--move-time", "-2"], "--move-time: must be > 0"),
        (&["--controller", "lqr"], "unknown controller `lqr`"),
        (&["--profile", "septic"], "unknown profile `septic`"),
        (&["--controller-set", "m9=1"], "--controller-set m9"),
        (&["--controller-set", "m2"], "expected name=value"),
        (&["--tau-max", "0,1"], "--tau-max[1]: must be > 0"),
        (&["--vmax", "1,1"], "give both"),
        (
            &["--vmax", "1,1", "--amax", "1,1"],
            "only with --profile trapezoid",
        ),
        (&["--via", "1"], "--via: expected 2"),
        (&["--integrator", "rk9"], "unknown integrator"),
    ];
    for (args, want) in cases {
        let dir = TempDir::new("bad");
        let mut all = vec!["track"];
        all.extend_from_slice(args);
        all.extend(["--out", dir.s()]);
        let (code, out, err) = robot_sim(&all);
        assert_eq!(code, 2, "{args:?}: {out} {err}");
        assert!(err.contains(want), "{args:?}: want `{want}` in {err}");
        assert!(!Path::new(dir.s()).exists(), "{args:?} wrote {}", dir.s());
    }
}

#[test]
fn simulate_tau_may_use_the_gravity_terms() {
    // Gravity compensation alone: without friction the arm stays where it starts.
    let dir = TempDir::new("tau-g");
    let (code, out, err) = robot_sim(&[
        "simulate",
        "--tau",
        "g1",
        "--tau",
        "g2",
        "--q0",
        "0.3,-0.4",
        "--integrator",
        "rk4",
        "--duration",
        "2",
        "--no-plots",
        "--out",
        dir.s(),
    ]);
    assert_eq!(code, 0, "{out} {err}");
    let s = summary(&dir);
    let q = floats(&s["final"]["q"]);
    assert!(
        (q[0] - 0.3).abs() < 1e-9 && (q[1] + 0.4).abs() < 1e-9,
        "{q:?}"
    );
    // A track scenario is not a simulate scenario.
    let (code, _, err) = robot_sim(&[
        "simulate",
        "--scenario",
        "scenarios/track-mismatch.toml",
        "--out",
        dir.s(),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("a setting of `robot-sim track`") && err.contains("track-mismatch.toml:"),
        "{err}"
    );
    // g3 on a 2-joint arm: bad input.
    let (code, _, err) = robot_sim(&["simulate", "--tau", "g3", "--tau", "0", "--out", dir.s()]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown variable `g3`"), "{err}");
}

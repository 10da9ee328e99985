//! Real arms through the command line with default flags (issue 18): every shipped URDF and
//! the real robots' files in tests/fixtures/urdf run without a word of warning, keep their
//! energy balance, stay within their joint ranges, and answer `eval` at once.

mod common;

use common::{TempDir, robot_sim_within, root};
use serde_json::Value;

/// (URDF, tip, Pinocchio fixture with the file's limits).
const ARMS: &[(&str, Option<&str>, &str)] = &[
    ("examples/urdf/ur5_robot.urdf", None, "ur5_robot"),
    ("examples/urdf/panda.urdf", Some("panda_hand"), "panda"),
    ("examples/urdf/xarm7.urdf", None, "xarm7"),
    (
        "examples/urdf/double_pendulum.urdf",
        None,
        "double_pendulum",
    ),
    ("tests/fixtures/urdf/so100.urdf", None, "so100"),
    ("tests/fixtures/urdf/ur10_robot.urdf", None, "ur10_robot"),
    ("tests/fixtures/urdf/kinova.urdf", None, "kinova"),
    ("tests/fixtures/urdf/z1.urdf", None, "z1"),
    (
        "tests/fixtures/urdf/tiago_pro.urdf",
        Some("arm_left_tool_link"),
        "tiago_pro",
    ),
];

/// A hang guard, far above what any of these takes (a timing is a benchmark's business).
const GUARD_S: u64 = 120;

fn fixture(name: &str) -> Value {
    let path = root().join(format!("tests/fixtures/urdf/{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(path).expect("fixture")).expect("JSON")
}

/// The position range of each joint, as Pinocchio read it from the file (a URDF's
/// `lower = upper` placeholder, as the double pendulum's 0 and 0, is no range).
fn ranges(fix: &Value) -> Vec<(f64, f64)> {
    fix["limits"]
        .as_array()
        .expect("limits")
        .iter()
        .map(|l| {
            let get = |k: &str, d: f64| l.get(k).and_then(Value::as_f64).unwrap_or(d);
            let (lo, hi) = (get("lower", f64::NEG_INFINITY), get("upper", f64::INFINITY));
            if lo < hi {
                (lo, hi)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            }
        })
        .collect()
}

fn args<'a>(file: &'a str, tip: Option<&'a str>) -> Vec<&'a str> {
    let mut a = vec![file];
    if let Some(t) = tip {
        a.extend(["--tip", t]);
    }
    a
}

#[test]
fn default_runs_of_real_arms_keep_their_energy_balance_and_their_ranges() {
    for &(file, tip, name) in ARMS {
        let fix = fixture(name);
        let dir = TempDir::new("out");
        let mut a = vec!["simulate"];
        a.extend(args(file, tip));
        a.extend(["--duration", "2", "--no-plots", "--out", dir.s()]);
        let (code, out, err) = robot_sim_within(&a, GUARD_S);
        assert_eq!(code, 0, "{file}: {err}");
        assert!(
            !err.contains("warning: the energy balance"),
            "{file}: {err}"
        );
        let s: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("summary.json")).expect("summary.json"),
        )
        .expect("JSON");
        assert_eq!(s["integrator"], "rk45", "{file}");
        let e = &s["energy"];
        let f = |k: &str| {
            e[k].as_f64()
                .unwrap_or_else(|| panic!("{file}: energy.{k}"))
        };
        assert_eq!(e["verdict"], "ok", "{file}: {e}");
        assert!(f("relative_drift") <= f("threshold"), "{file}: {e}");
        // The balance closes with the stops' own term.
        let balance = f("input_work") - f("friction_loss") - f("stop_loss") + f("drift");
        assert!(
            (balance - f("change")).abs() <= 1e-9 * (1.0 + f("scale")),
            "{e}"
        );
        assert!(f("stop_loss") >= 0.0 && f("friction_loss") >= 0.0, "{e}");
        let hits = s["limits"]["stop_hits"].as_array().expect("stop_hits");
        let taken: f64 = hits
            .iter()
            .map(|h| h["energy_lost"].as_f64().unwrap())
            .sum();
        assert!(
            (taken - f("stop_loss")).abs() <= 1e-9 * (1.0 + f("stop_loss")),
            "{e}"
        );
        // Every sample within the file's ranges: the stops hold.
        let r = ranges(&fix);
        let has_ranges = r.iter().any(|(lo, hi)| lo.is_finite() || hi.is_finite());
        assert_eq!(
            s["limits"]["mode"],
            if has_ranges { "stop" } else { "report" },
            "{file}"
        );
        let csv = std::fs::read_to_string(dir.join("trajectory.csv")).expect("csv");
        let n = r.len();
        for line in csv.lines().skip(1) {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            for (i, &(lo, hi)) in r.iter().enumerate() {
                let q = v[1 + i];
                assert!(
                    q >= lo && q <= hi,
                    "{file}: q{} = {q} outside [{lo}, {hi}]",
                    i + 1
                );
            }
            assert_eq!(v.len(), 1 + 4 * n + 3, "{file}");
        }
        assert!(out.contains("accurate"), "{file}: {out}");
    }
}

/// The falling Panda (issue 18's repro: joint 6 ended at -1236 degrees): over the default
/// 12 s every joint stays within its range, each impact is listed, and energy leaves only
/// through friction and the stops.
#[test]
fn the_falling_panda_stays_within_its_limits() {
    let dir = TempDir::new("out");
    let a = [
        "simulate",
        "examples/urdf/panda.urdf",
        "--tip",
        "panda_hand",
        "--no-plots",
        "--out",
        dir.s(),
    ];
    let (code, out, err) = robot_sim_within(&a, GUARD_S);
    assert_eq!(code, 0, "{err}");
    // The default start has joint 4 at 0, outside its range [-3.0718, -0.0698]: said.
    assert!(err.contains("panda_joint4 = -0.0698"), "{err}");
    let s: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    assert_eq!(s["q0"][3], -0.0698);
    let final_q = s["final"]["q"].as_array().unwrap();
    for (q, (lo, hi)) in final_q.iter().zip(ranges(&fixture("panda"))) {
        let q = q.as_f64().unwrap();
        assert!(q >= lo && q <= hi, "{q} outside [{lo}, {hi}]");
    }
    let hits = s["limits"]["stop_hits"].as_array().unwrap();
    assert!(!hits.is_empty());
    for h in hits {
        assert!(h["t"].as_f64().unwrap() > 0.0);
        assert!(h["stop"] == "lower" || h["stop"] == "upper");
        assert!(h["joint"].as_str().unwrap().starts_with("panda_joint"));
    }
    assert!(out.contains("joint stops: "), "{out}");
    // --limits report: the run of before, left to fall through its ranges, reported.
    let dir = TempDir::new("report");
    let a = [
        "simulate",
        "examples/urdf/panda.urdf",
        "--tip",
        "panda_hand",
        "--limits",
        "report",
        "--duration",
        "2",
        "--no-plots",
        "--out",
        dir.s(),
    ];
    let (code, out, err) = robot_sim_within(&a, GUARD_S);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("left its position limits"), "{out}");
    assert!(out.contains("--limits report: not enforced"), "{out}");
}

#[test]
fn limits_settings_are_checked() {
    let dir = TempDir::new("out");
    // A start outside a joint's range under stops is an error naming the joint and range.
    let (code, _, err) = robot_sim_within(
        &[
            "simulate",
            "examples/urdf/panda.urdf",
            "--tip",
            "panda_hand",
            "--q0",
            "0,0,0,0,0,0,0",
            "--out",
            dir.s(),
        ],
        GUARD_S,
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--q0: joint panda_joint4 starts at 0"),
        "{err}"
    );
    assert!(err.contains("[-3.0718, -0.0698]"), "{err}");
    assert!(!dir.path().exists());
    // `stop` on a model without position limits, and an unknown mode.
    let (code, _, err) = robot_sim_within(&["simulate", "--limits", "stop"], GUARD_S);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("declares no position limits"), "{err}");
    let (code, _, err) = robot_sim_within(
        &[
            "simulate",
            "examples/urdf/ur5_robot.urdf",
            "--limits",
            "clamp",
        ],
        GUARD_S,
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("unknown limits mode `clamp`; valid: stop, report"),
        "{err}"
    );
    // track: the move's target must lie within the ranges.
    let (code, _, err) = robot_sim_within(
        &[
            "track",
            "examples/urdf/panda.urdf",
            "--tip",
            "panda_hand",
            "--to",
            "0,0,0,0.5,0,1,0",
            "--out",
            dir.s(),
        ],
        GUARD_S,
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--to: joint panda_joint4 at 0.5 is outside"),
        "{err}"
    );
}

/// The lecture's arm keeps the lecture's scheme and has no stops: its default run is the
/// lecture's, with a note on its drift (the lecture's point), not a warning.
#[test]
fn the_lecture_arm_runs_as_the_lecture_ran_it() {
    let dir = TempDir::new("out");
    let (code, _, err) = robot_sim_within(&["simulate", "--no-plots", "--out", dir.s()], GUARD_S);
    assert_eq!(code, 0, "{err}");
    let s: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    assert_eq!(s["integrator"], "lecture-euler");
    assert_eq!(s["friction"], "exact");
    assert_eq!(s["limits"]["mode"], "report");
    assert_eq!(s["limits"]["stop_hits"], serde_json::json!([]));
    assert_eq!(s["energy"]["verdict"], "drift");
    assert!(err.contains("note: the energy balance drifts"), "{err}");
    assert!(!err.contains("warning"), "{err}");
}

#[test]
fn eval_answers_for_every_real_arm() {
    for &(file, tip, name) in ARMS {
        let n = fixture(name)["nq"].as_u64().unwrap() as usize;
        let zeros = vec!["0.1"; n].join(",");
        let mut a = vec!["eval"];
        a.extend(args(file, tip));
        a.extend(["--q", &zeros, "--qd", &zeros, "--tau", &zeros]);
        let (code, out, err) = robot_sim_within(&a, GUARD_S);
        assert_eq!(code, 0, "{file}: {err}");
        let v: Value = serde_json::from_str(&out).expect("JSON");
        assert_eq!(v["qdd"].as_array().map(Vec::len), Some(n), "{file}");
    }
}

//! `simulate --sweep`: a grid of runs, one CSV row each, against single runs of the same
//! settings.

mod common;

use common::{TempDir, robot_sim, run_ok};
use std::fs;

/// The cells of a CSV line: split at commas outside double quotes, quotes kept.
fn cells(line: &str) -> Vec<String> {
    let (mut out, mut cell, mut quoted) = (Vec::new(), String::new(), false);
    for ch in line.chars() {
        match ch {
            '"' => {
                quoted = !quoted;
                cell.push(ch);
            }
            ',' if !quoted => out.push(std::mem::take(&mut cell)),
            _ => cell.push(ch),
        }
    }
    out.push(cell);
    out
}

/// sweep.csv as a header and rows of text cells.
fn read(dir: &TempDir) -> (Vec<String>, Vec<Vec<String>>) {
    let text = fs::read_to_string(dir.join("sweep.csv")).expect("sweep.csv");
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines.map(cells).collect();
    (header, rows)
}

/// The last row of a single run's trajectory.csv, by column name.
fn last_sample(dir: &TempDir) -> std::collections::HashMap<String, f64> {
    let text = fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    header.iter().map(|h| h.to_string()).zip(last).collect()
}

#[test]
fn each_row_is_the_single_run_with_those_values() {
    let dir = TempDir::new("sweep");
    let out = run_ok(
        "simulate",
        &dir,
        &[
            "planar_2r",
            "--duration",
            "0.5",
            "--sweep",
            "q1=-1:1:3",
            "--sweep",
            "m2=1,2.5",
            "--threads",
            "2",
        ],
    );
    assert!(out.contains("swept 6 runs"), "{out}");
    assert!(out.contains("6 ok, 0 failed"), "{out}");
    let mut entries: Vec<_> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    entries.sort();
    assert_eq!(
        entries,
        ["summary.json", "sweep.csv"],
        "a sweep's only outputs"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["sweep"]["runs"], 6);
    assert_eq!(summary["sweep"]["failed"], 0);
    let (header, rows) = read(&dir);
    assert_eq!(
        header,
        [
            "run",
            "q1",
            "m2",
            "status",
            "t_end",
            "q1_end",
            "q2_end",
            "qd1_end",
            "qd2_end",
            "kinetic_end",
            "potential_end",
            "relative_drift",
            "samples"
        ]
    );
    assert_eq!(rows.len(), 6);
    // The last axis varies fastest.
    let grid: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r[1].parse().unwrap(), r[2].parse().unwrap()))
        .collect();
    assert_eq!(
        grid,
        [
            (-1.0, 1.0),
            (-1.0, 2.5),
            (0.0, 1.0),
            (0.0, 2.5),
            (1.0, 1.0),
            (1.0, 2.5)
        ]
    );
    for k in [1, 4] {
        let row = &rows[k];
        assert_eq!(row[3], "\"ok\"");
        let single = TempDir::new("single");
        run_ok(
            "simulate",
            &single,
            &[
                "planar_2r",
                "--duration",
                "0.5",
                "--no-plots",
                "--q0",
                &format!("{},0", row[1]),
                "--set",
                &format!("m2={}", row[2]),
            ],
        );
        let last = last_sample(&single);
        let cell = |name: &str| -> f64 {
            row[header.iter().position(|h| h == name).unwrap()]
                .parse()
                .unwrap()
        };
        assert_eq!(cell("t_end"), last["t"]);
        for (col, name) in [
            ("q1_end", "q1"),
            ("q2_end", "q2"),
            ("qd1_end", "qd1"),
            ("qd2_end", "qd2"),
        ] {
            assert_eq!(cell(col), last[name], "run {k} {col}");
        }
    }
}

#[test]
fn a_second_sweep_replaces_the_first() {
    let dir = TempDir::new("sweep");
    run_ok(
        "simulate",
        &dir,
        &["planar_2r", "--duration", "0.1", "--sweep", "q2=0:1:4"],
    );
    run_ok(
        "simulate",
        &dir,
        &["planar_2r", "--duration", "0.1", "--sweep", "q2=0,1"],
    );
    assert_eq!(read(&dir).1.len(), 2);
}

#[test]
fn a_failing_point_is_a_row_with_its_error() {
    let dir = TempDir::new("sweep");
    // m2 = 0 leaves the 2R's mass matrix singular: forward dynamics has no answer.
    let out = run_ok(
        "simulate",
        &dir,
        &[
            "planar_2r",
            "--duration",
            "0.1",
            "--sweep",
            "m2=0,1",
            "--sweep",
            "m1=0",
        ],
    );
    assert!(
        out.contains("1 ok, 1 failed") || out.contains("0 ok, 2 failed"),
        "{out}"
    );
    let (_, rows) = read(&dir);
    assert!(
        rows[0][3].contains("not positive definite"),
        "{:?}",
        rows[0]
    );
    assert!(
        rows[0][4].is_empty(),
        "no numbers for a failed run: {:?}",
        rows[0]
    );
}

#[test]
fn bad_sweeps_are_refused_before_anything_is_written() {
    let dir = TempDir::new("never");
    for (args, says) in [
        (
            vec!["--sweep", "q3=0:1:2"],
            "neither q1..q2, qd1..qd2 nor a parameter",
        ),
        (vec!["--sweep", "zz=0:1:2"], "`zz` is neither"),
        (vec!["--sweep", "q1=0:1:0"], "COUNT must be at least 1"),
        (vec!["--sweep", "q1=0:1:x"], "is not a whole number"),
        (vec!["--sweep", "q1"], "expected NAME=START:STOP:COUNT"),
        (vec!["--sweep", "q1=0,1", "--sweep", "q1=2"], "swept twice"),
        (
            vec!["--sweep", "q1=0:1:2000", "--sweep", "q2=0:1:2000"],
            "more than",
        ),
        (vec!["--threads", "2"], "applies only to --sweep"),
        (
            vec!["--sweep", "q1=0,1", "--view", "xy"],
            "--view: a sweep writes only sweep.csv and summary.json",
        ),
    ] {
        let mut all = vec!["simulate", "planar_2r", "--out", dir.s()];
        all.extend(args.iter().copied());
        let (code, _, err) = robot_sim(&all);
        assert_eq!(code, 2, "{all:?}: {err}");
        assert!(err.contains(says), "{all:?}: {err}");
        assert!(!dir.path().exists(), "{all:?} wrote {}", dir.s());
    }
}

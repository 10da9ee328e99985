//! Trajectory accessors and CSV output.

// The generated arm in tests/common names the runtime `::robot_sim`.
extern crate robot_runtime as robot_sim;

mod common;

use std::fs;
use std::path::PathBuf;

use common::Planar2R;
use robot_runtime::input::ExprTorque;
use robot_runtime::integrate::{IntegratorKind, SimConfig, simulate};
use robot_runtime::nalgebra::Vector2;
use robot_runtime::trajectory::Trajectory;

fn sample_run() -> Trajectory<2> {
    let arm = Planar2R::lecture(9.81, 0.5, 0.5);
    let input = ExprTorque::<2>::parse(&["0", "0.5*sin(t)"]).unwrap();
    let cfg = SimConfig::new(
        IntegratorKind::Rk4,
        0.01,
        1.0,
        Vector2::new(1e-300, 0.0),
        Vector2::zeros(),
    );
    simulate(&arm, &input, &cfg).unwrap()
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("robot-runtime-test-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn csv_has_the_documented_header_and_round_trips() {
    let traj = sample_run();
    assert_eq!(traj.model_name(), "planar_2r");
    assert_eq!(traj.joint_names(), ["q1", "q2"]);
    assert_eq!(traj.integrator(), IntegratorKind::Rk4);
    let csv = traj.to_csv_string();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2,kinetic_energy,potential_energy,total_energy"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), traj.len());
    for (row, s) in rows.iter().zip(traj.samples()) {
        let mut expect = vec![s.t];
        for v in [&s.q, &s.qd, &s.qdd, &s.tau] {
            expect.extend(v.iter());
        }
        expect.extend([s.kinetic_energy, s.potential_energy, s.total_energy()]);
        assert_eq!(row, &expect, "bit-exact round trip");
    }
    // Tiny numbers are written in scientific notation, not 300 digits.
    assert!(csv.lines().nth(1).unwrap().contains("1e-300"));
}

#[test]
fn write_csv_is_atomic_and_cleans_up() {
    let dir = scratch_dir("csv");
    let path = dir.join("run.csv");
    fs::write(&path, "old").unwrap();
    let traj = sample_run();
    traj.write_csv(&path).unwrap();
    assert_eq!(fs::read_to_string(&path).unwrap(), traj.to_csv_string());
    let names: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        names,
        vec![std::ffi::OsString::from("run.csv")],
        "no temporary left"
    );

    // Missing directory: an error, nothing created.
    assert!(traj.write_csv(dir.join("missing/run.csv")).is_err());
    // A directory in the way of the rename: an error, the temporary is removed.
    fs::create_dir(dir.join("taken")).unwrap();
    fs::write(dir.join("taken/x"), "x").unwrap();
    assert!(traj.write_csv(dir.join("taken")).is_err());
    let mut names: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert_eq!(
        names,
        vec![std::ffi::OsString::from("run.csv"), "taken".into()]
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn series_accessors() {
    let traj = sample_run();
    let n = traj.len();
    assert_eq!(traj.times().len(), n);
    for i in 0..2 {
        assert_eq!(traj.joint_series(i).len(), n);
        assert_eq!(traj.velocity_series(i).len(), n);
        assert_eq!(traj.acceleration_series(i).len(), n);
        assert_eq!(traj.torque_series(i).len(), n);
    }
    assert!(traj.joint_series(2).is_empty());
    assert_eq!(traj.joint_series(1)[5], traj.samples()[5].q[1]);
    let e = traj.total_energy_series();
    let (k, p) = (traj.kinetic_energy_series(), traj.potential_energy_series());
    assert_eq!(e[7], k[7] + p[7]);
    assert_eq!(traj.positions()[3], traj.samples()[3].q);
    assert_eq!(Trajectory::<2>::csv_header().split(',').count(), 12);
}

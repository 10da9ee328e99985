//! `#[robot_sim::model]` on URDF files: the generated dynamics and kinematics of the UR5
//! and of the Panda (tip `panda_hand`) against Pinocchio's figures (tests/fixtures/urdf).

use robot_sim::nalgebra::SVector;
use robot_sim::{Dynamics, Kinematics};
use serde_json::Value;

#[robot_sim::model("examples/urdf/ur5_robot.urdf")]
pub struct Ur5;

#[robot_sim::model("examples/urdf/panda.urdf", tip = "panda_hand", folded)]
pub struct PandaArm;

#[robot_sim::model("tests/fixtures/urdf/axes_test.urdf")]
pub struct AxesTest;

fn fixture(name: &str) -> Value {
    let path = format!(
        "{}/tests/fixtures/urdf/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn vector<const N: usize>(v: &Value) -> SVector<f64, N> {
    let xs: Vec<f64> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    SVector::from_column_slice(&xs)
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

fn close(what: &str, a: f64, b: f64) {
    assert!(
        (a - b).abs() <= 1e-9 * b.abs().max(1.0),
        "{what}: generated {a}, Pinocchio {b}"
    );
}

fn check<const N: usize, A: Dynamics<N> + Kinematics<N>>(arm: &A, name: &str) {
    let fx = fixture(name);
    let damping: SVector<f64, N> = vector(&fx["damping"]);
    let friction: SVector<f64, N> = vector(&fx["friction"]);
    let names: Vec<&str> = fx["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(arm.joint_names().to_vec(), names);
    for (s, st) in fx["states"].as_array().unwrap().iter().enumerate() {
        let at = |what: &str| format!("{name} state {s} {what}");
        let (q, qd): (SVector<f64, N>, SVector<f64, N>) = (vector(&st["q"]), vector(&st["qd"]));
        let (qdd, tau): (SVector<f64, N>, SVector<f64, N>) =
            (vector(&st["qdd"]), vector(&st["tau"]));
        let f = SVector::<f64, N>::from_fn(|i, _| {
            damping[i] * qd[i] + friction[i] * qd[i].signum() * f64::from(qd[i] != 0.0)
        });
        let m = arm.mass_matrix(&q);
        for (r, row) in rows(&st["M"]).iter().enumerate() {
            for (c, x) in row.iter().enumerate() {
                close(&at(&format!("M[{r}][{c}]")), m[(r, c)], *x);
            }
        }
        let (v, g): (SVector<f64, N>, SVector<f64, N>) = (vector(&st["V"]), vector(&st["g"]));
        let id = arm.inverse_dynamics(&q, &qd, &qdd) - f;
        let rnea: SVector<f64, N> = vector(&st["rnea"]);
        let fd = robot_sim::forward_dynamics(arm, &q, &qd, &(tau + f)).unwrap();
        let aba: SVector<f64, N> = vector(&st["aba"]);
        for i in 0..N {
            close(&at(&format!("V[{i}]")), arm.other_effects(&q, &qd)[i], v[i]);
            close(&at(&format!("g[{i}]")), arm.gravity(&q)[i], g[i]);
            close(&at(&format!("rnea[{i}]")), id[i], rnea[i]);
            close(&at(&format!("aba[{i}]")), fd[i], aba[i]);
        }
        let (rot, pos) = arm.end_effector_pose(&q);
        let (r_ref, p_ref) = (rows(&st["ee_rotation"]), vector::<3>(&st["ee_position"]));
        for r in 0..3 {
            close(&at("ee position"), pos[r], p_ref[r]);
            for c in 0..3 {
                close(&at("ee rotation"), rot[(r, c)], r_ref[r][c]);
            }
        }
        let j = arm.jacobian(&q);
        for (r, row) in rows(&st["jacobian"]).iter().enumerate() {
            for (c, x) in row.iter().enumerate() {
                close(&at(&format!("J[{r}][{c}]")), j[(r, c)], *x);
            }
        }
    }
}

#[test]
fn the_generated_ur5_is_pinocchios_ur5() {
    check(&Ur5::default(), "ur5_robot");
}

#[test]
fn the_generated_panda_arm_is_pinocchios_reduced_panda() {
    check(&PandaArm, "panda");
}

#[test]
fn axes_along_x_minus_z_and_a_tilted_slide() {
    check(&AxesTest::default(), "axes_test");
}

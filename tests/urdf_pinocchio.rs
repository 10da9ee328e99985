//! Real robots' URDF files against Pinocchio 4.1's own URDF parser: M, V, g, C, inverse and
//! forward dynamics, the end-effector pose and its Jacobian at 30 states per robot, from
//! the committed fixtures of tests/fixtures/urdf (see its README for how they were made).
//!
//! Pinocchio's rnea and aba know no friction; the URDFs' `<dynamics damping friction>` are
//! added here from the fixture's own copy of them (b qd + c sign(qd)), independently of the
//! model. Both strategies (closed form where it is derived, recursion) are checked.
//!
//! Both sides read the literal files (an rpy angle is the number written), so they compute
//! the same exact expressions and differ by rounding only: the tolerances are tight.

#![cfg(feature = "symbolic")]

use robot_sim::symbolic::ParamMode;
use robot_sim::symbolic::codegen::{Program, Strategy, choose};
use robot_sim::symbolic::model::Model;
use serde_json::Value;
use std::path::Path;

const FIXTURES: &[&str] = &[
    "ur5_robot",
    "panda",
    "double_pendulum",
    "xarm7",
    "lumping",
    "axes_test",
    "so100",
    "ur10_robot",
    "kinova",
    "z1",
    "tiago_pro",
];

/// Bound on `rel` for M, V, g, C, F, rnea, the ee pose and the Jacobian.
const TOL: f64 = 1e-12;
/// Bound on `rel` of qdd divided by cond(M): solving with M amplifies rounding by up to
/// its condition number (2-norm, of Pinocchio's M): up to 4e4 in these fixtures (TIAGo Pro).
const QDD_TOL: f64 = 1e-13;

fn repo(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("not a number: {x}")))
        .collect()
}

fn matf(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().flat_map(vecf).collect()
}

fn run(p: &Program, params: &[f64], q: &[f64], qd: &[f64], u: &[f64]) -> Vec<f64> {
    let t = p.tape();
    let mut inputs = params[..t.params().len()].to_vec();
    inputs.extend_from_slice(q);
    inputs.extend_from_slice(qd);
    if t.uses_u() {
        inputs.extend_from_slice(u);
    }
    let mut out = vec![0.0; t.output_len()];
    let mut scratch = vec![0.0; t.scratch_len()];
    t.eval(&inputs, &mut out, &mut scratch);
    out
}

/// The relative difference of a quantity (a vector, or a matrix as its entries):
/// `max_k |ours_k - theirs_k| / max(1, max_k |theirs_k|)`, and the worst k. The scale is the
/// quantity's largest entry, not each entry's own size, so an entry that is 0 in exact
/// arithmetic (rounding noise on both sides) does not count as a large relative error.
fn rel(ours: &[f64], theirs: &[f64]) -> (f64, usize) {
    assert_eq!(ours.len(), theirs.len(), "lengths");
    let scale = theirs.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
    let (mut worst, mut at) = (0.0_f64, 0);
    for (k, (a, b)) in ours.iter().zip(theirs).enumerate() {
        let err = (a - b).abs() / scale;
        if err > worst {
            (worst, at) = (err, k);
        }
    }
    (worst, at)
}

/// The worst `rel` per quantity over a fixture's states, and the state and entry where it was.
#[derive(Default)]
struct Worst {
    /// The fixture and strategy, for messages.
    fixture: String,
    /// The state being checked.
    state: usize,
    max: Vec<(&'static str, f64, String)>,
}

impl Worst {
    /// Asserts `rel(ours, theirs) <= TOL`.
    fn check(&mut self, what: &'static str, ours: &[f64], theirs: &[f64]) {
        self.record(what, ours, theirs, 1.0, TOL);
    }

    /// Asserts `rel(ours, theirs) / cond <= QDD_TOL`.
    fn check_qdd(&mut self, ours: &[f64], theirs: &[f64], cond: f64) {
        self.record("qdd/cond(M)", ours, theirs, cond, QDD_TOL);
    }

    fn record(&mut self, what: &'static str, ours: &[f64], theirs: &[f64], per: f64, tol: f64) {
        let (err, k) = rel(ours, theirs);
        let err = err / per;
        let at = format!("state {}[{k}]", self.state);
        assert!(
            err <= tol,
            "{} {at} {what}: ours {}, Pinocchio {}, relative difference {err:.2e} > {tol:.0e}",
            self.fixture,
            ours[k],
            theirs[k]
        );
        match self.max.iter_mut().find(|w| w.0 == what) {
            Some(w) if err > w.1 => (w.1, w.2) = (err, at),
            Some(_) => {}
            None => self.max.push((what, err, at)),
        }
    }
}

/// cond(M) in the 2-norm: M is symmetric positive definite.
fn cond(m: &[f64], n: usize) -> f64 {
    let ev = robot_sim::nalgebra::DMatrix::from_row_slice(n, n, m).symmetric_eigenvalues();
    ev.max() / ev.min()
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

fn check(name: &str, strategy: Strategy) {
    let text = std::fs::read_to_string(repo(&format!("tests/fixtures/urdf/{name}.json"))).unwrap();
    let fx: Value = serde_json::from_str(&text).unwrap();
    let urdf = repo(fx["urdf"].as_str().unwrap());
    // Like with like: the chain to the fixture's frame (its `tip`, else its `ee_frame`, the
    // last movable joint's child, which the generator used; robot-sim's default tip may lie
    // past it, at a tool frame such as the xArm7's `link_eef`).
    let tip = fx["tip"].as_str().or(fx["ee_frame"].as_str());
    let model = Model::load_with(Path::new(&urdf), tip)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .model;
    let n = fx["nq"].as_u64().unwrap() as usize;
    assert_eq!(model.joints.len(), n, "{name}: joints");
    let names: Vec<&str> = fx["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(
        model
            .joints
            .iter()
            .map(|j| j.name.as_str())
            .collect::<Vec<_>>(),
        names,
        "{name}"
    );
    let (damping, friction) = (vecf(&fx["damping"]), vecf(&fx["friction"]));
    let choice = choose(&model, &ParamMode::Symbolic, strategy).unwrap();
    let (ps, kin) = (&choice.programs, &choice.kinematics);
    let params: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
    let mut worst = Worst {
        fixture: format!("{name} ({strategy:?})"),
        ..Worst::default()
    };
    for (s, st) in fx["states"].as_array().unwrap().iter().enumerate() {
        worst.state = s;
        let (q, qd, qdd, tau) = (
            vecf(&st["q"]),
            vecf(&st["qd"]),
            vecf(&st["qdd"]),
            vecf(&st["tau"]),
        );
        let fric: Vec<f64> = (0..n)
            .map(|i| damping[i] * qd[i] + friction[i] * sign(qd[i]))
            .collect();
        let r = |p: &Program, u: &[f64]| run(p, &params, &q, &qd, u);
        let m = matf(&st["M"]);
        let mut w = |what, ours: &[f64], theirs: &[f64]| worst.check(what, ours, theirs);
        w("M", &r(&ps.mass_matrix, &[]), &m);
        w("V", &r(&ps.other_effects, &[]), &vecf(&st["V"]));
        w("g", &r(&ps.gravity, &[]), &vecf(&st["g"]));
        w("C", &r(&ps.coriolis_matrix, &[]), &matf(&st["C"]));
        w("F", &r(&ps.friction, &[]), &fric);
        let id: Vec<f64> = r(&ps.inverse_dynamics, &qdd)
            .iter()
            .zip(&fric)
            .map(|(t, f)| t - f)
            .collect();
        w("rnea", &id, &vecf(&st["rnea"]));
        let pose = r(&kin.end_effector_pose, &[]);
        let mut want = matf(&st["ee_rotation"]);
        want.extend(vecf(&st["ee_position"]));
        w("pose", &pose, &want);
        // The dynamics programs' own end-effector pose is the same frame.
        w("pose (dynamics)", &r(&ps.end_effector_pose, &[]), &want);
        w("J", &r(&kin.jacobian, &[]), &matf(&st["jacobian"]));
        let with_friction: Vec<f64> = tau.iter().zip(&fric).map(|(t, f)| t + f).collect();
        let fd = r(&ps.forward_dynamics, &with_friction);
        worst.check_qdd(&fd[..n], &vecf(&st["aba"]), cond(&m, n));
    }
    let summary: Vec<String> = worst
        .max
        .iter()
        .map(|(what, err, at)| format!("{what} {err:.1e} ({at})"))
        .collect();
    eprintln!(
        "{name} ({strategy:?}): worst relative differences {}",
        summary.join(", ")
    );
}

#[test]
fn every_shipped_urdf_agrees_with_pinocchio() {
    for name in FIXTURES {
        check(name, Strategy::Auto);
    }
}

#[test]
fn the_recursion_alone_agrees_with_pinocchio() {
    for name in FIXTURES {
        check(name, Strategy::Recursive);
    }
}

#[test]
fn the_closed_form_agrees_with_pinocchio_on_the_small_arms() {
    for name in ["double_pendulum", "lumping", "axes_test"] {
        check(name, Strategy::ClosedForm);
    }
}

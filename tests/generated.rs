//! Every model in models/, built through the macro, against the symbolic core's evaluation
//! at 1000 random states: parameter-struct and folded variants, default and changed values.

#![cfg(feature = "symbolic")]

use robot_sim::Dynamics;
use robot_sim::nalgebra::SVector;
use robot_sim::symbolic::expr::EvalContext;
use robot_sim::symbolic::model::Model;
use robot_sim::symbolic::{Equations, Expr, Method, ParamMode};
use std::collections::HashMap;

mod arms {
    #[robot_sim::model("models/planar_2r.toml")]
    pub struct Planar2R;
    #[robot_sim::model("models/planar_2r.toml", folded)]
    pub struct Planar2RFolded;
    #[robot_sim::model("models/planar_2r.toml", folded(m1 = 1.25, a2 = 0.7, g = 3.0, c2 = 0))]
    pub struct Planar2RFoldedChanged;
    #[robot_sim::model("models/planar_3r.toml")]
    pub struct Planar3R;
    #[robot_sim::model("models/planar_3r.toml", folded)]
    pub struct Planar3RFolded;
    #[robot_sim::model("models/planar_3r.toml", folded(m3 = 0.4, l2 = 0.55, b1 = 0.0))]
    pub struct Planar3RFoldedChanged;
    #[robot_sim::model("robot-symbolic/tests/fixtures/mixed.toml")]
    pub struct Mixed;
    #[robot_sim::model("robot-symbolic/tests/fixtures/mixed.toml", folded(tw = -0.7))]
    pub struct MixedFolded;
}
use arms::*;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

#[track_caller]
fn assert_close(what: &str, got: f64, e: &Expr, ctx: &EvalContext) {
    let want = e.eval(ctx);
    let scale = e.magnitude(ctx).max(want.abs()).max(f64::MIN_POSITIVE);
    assert!(
        (got - want).abs() <= 1e-12 * scale,
        "{what}: generated {got} != symbolic {want} at q = {:?}, qd = {:?}",
        ctx.q,
        ctx.qd
    );
}

/// Compares every function of `arm` with the symbolic equations of `file` at `values`.
fn check<const N: usize>(
    arm: &impl Dynamics<N>,
    file: &str,
    values: &HashMap<String, f64>,
    seed: u64,
) {
    let model = Model::load(std::path::Path::new(file)).unwrap().model;
    let eq = Equations::derive(&model, &ParamMode::Symbolic, Method::NewtonEuler).unwrap();
    assert_eq!(eq.dof(), N);
    assert_eq!(arm.model_name(), model.name);
    let (params, const_angles) = eq.symbols.values(values).unwrap();
    let mut rng = Rng(seed);
    let (b, c) = arm.friction_coefficients();
    for state in 0..1000 {
        let q = SVector::<f64, N>::from_fn(|_, _| {
            rng.range(-std::f64::consts::PI, std::f64::consts::PI)
        });
        // Every tenth state has joints at rest, where sign(0) = 0 matters.
        let qd = SVector::<f64, N>::from_fn(|_, _| {
            if state % 10 == 0 {
                0.0
            } else {
                rng.range(-3.0, 3.0)
            }
        });
        let ctx = EvalContext {
            params: params.clone(),
            const_angles: const_angles.clone(),
            q: q.iter().copied().collect(),
            qd: qd.iter().copied().collect(),
        };
        let (m, v, g, f) = (
            arm.mass_matrix(&q),
            arm.other_effects(&q, &qd),
            arm.gravity(&q),
            arm.friction(&qd),
        );
        let cm = arm.coriolis_matrix(&q, &qd);
        let terms = arm.terms(&q, &qd);
        let points = arm.joint_positions(&q);
        for i in 0..N {
            for j in 0..N {
                assert_close(
                    &format!("{file} M[{i}][{j}]"),
                    m[(i, j)],
                    &eq.mass_matrix[i][j],
                    &ctx,
                );
                assert_close(
                    &format!("{file} C[{i}][{j}]"),
                    cm[(i, j)],
                    &eq.coriolis[i][j],
                    &ctx,
                );
                assert_close(
                    &format!("{file} terms M[{i}][{j}]"),
                    terms.mass_matrix[(i, j)],
                    &eq.mass_matrix[i][j],
                    &ctx,
                );
            }
            assert_close(&format!("{file} V[{i}]"), v[i], &eq.other_effects[i], &ctx);
            assert_close(&format!("{file} g[{i}]"), g[i], &eq.gravity[i], &ctx);
            assert_close(&format!("{file} F[{i}]"), f[i], &eq.friction[i], &ctx);
            assert_close(
                &format!("{file} terms V[{i}]"),
                terms.other_effects[i],
                &eq.other_effects[i],
                &ctx,
            );
            assert_close(
                &format!("{file} terms g[{i}]"),
                terms.gravity[i],
                &eq.gravity[i],
                &ctx,
            );
            assert_close(
                &format!("{file} terms F[{i}]"),
                terms.friction[i],
                &eq.friction[i],
                &ctx,
            );
            assert_close(&format!("{file} b[{i}]"), b[i], &eq.viscous[i], &ctx);
            assert_close(&format!("{file} c[{i}]"), c[i], &eq.coulomb[i], &ctx);
            for (k, e) in eq.joint_positions[i].iter().enumerate() {
                assert_close(&format!("{file} p{i}[{k}]"), points[i][k], e, &ctx);
            }
        }
        assert_close(
            &format!("{file} T"),
            arm.kinetic_energy(&q, &qd),
            &eq.kinetic_energy,
            &ctx,
        );
        assert_close(
            &format!("{file} P"),
            arm.potential_energy(&q),
            &eq.potential_energy,
            &ctx,
        );
        // V = C qd, and the trait's defaults agree with the generated overrides.
        assert!((cm * qd - v).norm() <= 1e-12 * (1.0 + v.norm()));
        assert_eq!(arm.end_effector_position(&q), points[N - 1]);
    }
}

/// Parameter values scaled by 0.5..1.5.
fn scaled(values: &[f64], rng: &mut Rng) -> Vec<f64> {
    values.iter().map(|v| v * rng.range(0.5, 1.5)).collect()
}

fn by_name(names: &[&str], values: &[f64]) -> HashMap<String, f64> {
    names
        .iter()
        .zip(values)
        .map(|(n, v)| (n.to_string(), *v))
        .collect()
}

fn changed(pairs: &[(&str, f64)]) -> HashMap<String, f64> {
    pairs.iter().map(|(n, v)| (n.to_string(), *v)).collect()
}

/// Runs the checks of one model file; `false` when no type is declared for it.
fn check_model(file: &str) -> bool {
    let path = format!("models/{file}");
    let mut rng = Rng(0x2545_f491_4f6c_dd1d ^ file.len() as u64);
    match file {
        "planar_2r.toml" => {
            check(&Planar2R::default(), &path, &HashMap::new(), 1);
            let names = arms::Planar2RParams::NAMES;
            let values = scaled(&Planar2R::default().params.to_array(), &mut rng);
            let arm = Planar2R::new(arms::Planar2RParams::from_array(
                values.clone().try_into().unwrap(),
            ));
            check(&arm, &path, &by_name(&names, &values), 2);
            check(&Planar2RFolded, &path, &HashMap::new(), 3);
            let folded = changed(&[("m1", 1.25), ("a2", 0.7), ("g", 3.0), ("c2", 0.0)]);
            check(&Planar2RFoldedChanged, &path, &folded, 4);
        }
        "planar_3r.toml" => {
            check(&Planar3R::default(), &path, &HashMap::new(), 5);
            let names = arms::Planar3RParams::NAMES;
            let values = scaled(&Planar3R::default().params.to_array(), &mut rng);
            let arm = Planar3R::new(arms::Planar3RParams::from_array(
                values.clone().try_into().unwrap(),
            ));
            check(&arm, &path, &by_name(&names, &values), 6);
            check(&Planar3RFolded, &path, &HashMap::new(), 7);
            check(
                &Planar3RFoldedChanged,
                &path,
                &changed(&[("m3", 0.4), ("l2", 0.55), ("b1", 0.0)]),
                8,
            );
        }
        _ => return false,
    }
    true
}

#[test]
fn a_mixed_arm_matches_the_symbolic_core() {
    // Modified DH, a prismatic joint, a pi/2 offset, constant angles (twist, gravity tilt)
    // and derived constants (pi, 1/rho, sqrt(2)): code paths the planar models do not reach.
    let path = "robot-symbolic/tests/fixtures/mixed.toml";
    check(&Mixed::default(), path, &HashMap::new(), 9);
    let mut arm = Mixed::default();
    arm.params.rho = 7800.0;
    arm.params.tilt = -0.4;
    check(&arm, path, &changed(&[("rho", 7800.0), ("tilt", -0.4)]), 10);
    check(&MixedFolded, path, &changed(&[("tw", -0.7)]), 11);
}

#[test]
fn every_model_matches_the_symbolic_core() {
    let mut files: Vec<String> = std::fs::read_dir("models")
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|f| f.ends_with(".toml"))
        .collect();
    files.sort();
    assert!(!files.is_empty());
    let missing: Vec<&String> = files.iter().filter(|f| !check_model(f)).collect();
    assert!(
        missing.is_empty(),
        "declare a #[robot_sim::model] type for {missing:?} in tests/generated.rs"
    );
}

#[test]
fn the_lecture_equations() {
    // docs/lecture.md (5)-(8) with the script's parameters.
    let arm = Planar2R::default();
    let (m1, m2, a1, a2, g) = (2.0, 1.0, 0.5, 0.4, 9.81);
    let q = SVector::<f64, 2>::from([0.7, -0.4]);
    let qd = SVector::from([1.3, -0.6]);
    let (c1, c2, s2, c12) = (q[0].cos(), q[1].cos(), q[1].sin(), (q[0] + q[1]).cos());
    let m = arm.mass_matrix(&q);
    let want_m11 = m1 * a1 * a1 + m2 * a1 * a1 + m2 * a2 * a2 + 2.0 * m2 * a1 * a2 * c2;
    assert!((m[(0, 0)] - want_m11).abs() < 1e-12);
    assert!((m[(0, 1)] - (m2 * a2 * a2 + m2 * a1 * a2 * c2)).abs() < 1e-12);
    assert_eq!(m[(0, 1)], m[(1, 0)]);
    let v = arm.other_effects(&q, &qd);
    let h = m2 * a1 * a2 * s2;
    assert!((v[0] - (-h * qd[1] * qd[1] - 2.0 * h * qd[0] * qd[1])).abs() < 1e-12);
    assert!((v[1] - h * qd[0] * qd[0]).abs() < 1e-12);
    let gv = arm.gravity(&q);
    assert!((gv[0] - g * ((m1 * a1 + m2 * a1) * c1 + m2 * a2 * c12)).abs() < 1e-12);
    assert!((gv[1] - g * m2 * a2 * c12).abs() < 1e-12);
    assert_eq!(
        arm.friction(&SVector::from([0.0, -2.0])),
        SVector::from([0.0, 0.5 * -2.0 - 0.5])
    );
    // The folded variant computes the same values.
    let folded = Planar2RFolded;
    assert!((folded.mass_matrix(&q) - m).norm() < 1e-12);
    assert!((folded.gravity(&q) - gv).norm() < 1e-12);
}

#[test]
fn parameters_change_at_run_time() {
    let mut arm = Planar2R::default();
    let q = SVector::from([0.0, 0.0]);
    let before = arm.gravity(&q);
    arm.params.m2 *= 2.0;
    let after = arm.gravity(&q);
    assert!((after[1] - 2.0 * before[1]).abs() < 1e-12);
    assert_eq!(
        arms::Planar2RParams::default(),
        arms::Planar2RParams::DEFAULT
    );
    assert_eq!(arms::Planar2RParams::DEFAULT.m1, 2.0);
}

#[test]
fn associated_constants() {
    assert_eq!(Planar2R::DOF, 2);
    assert_eq!(Planar3R::DOF, 3);
    assert_eq!(Planar2R::NAME, "planar_2r");
    assert_eq!(Planar2R::JOINT_NAMES, ["q1", "q2"]);
    assert_eq!(
        Planar2R::MODEL_SOURCE,
        include_str!("../models/planar_2r.toml")
    );
    assert_eq!(
        arms::Planar2RParams::NAMES,
        ["m1", "m2", "a1", "a2", "g", "b1", "b2", "c1", "c2"]
    );
    assert!(Planar2RFoldedChanged::PARAMS.contains(&("m1", 1.25)));
    assert!(Planar2RFolded::PARAMS.contains(&("m1", 2.0)));
    // The facade's models are the same arms.
    let q = SVector::from([0.2, 0.9]);
    assert_eq!(
        robot_sim::models::Planar2R::default().mass_matrix(&q),
        Planar2R::default().mass_matrix(&q)
    );
}

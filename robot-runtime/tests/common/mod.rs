//! The lecture's planar 2R arm written by hand (spec/lecture-2r.md, equations (5)-(8)),
//! the reference the runtime is tested against until generated arms exist.

// Each test binary uses a different subset of these helpers.
#![allow(dead_code)]

use robot_runtime::nalgebra::{Matrix2, SVector, Vector2, Vector3};
use robot_runtime::{Dynamics, sign};

/// Parameters of the lecture's arm, with the script's values as defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Point mass at the end of link 1, kg. Default 2.
    pub m1: f64,
    /// Point mass at the end of link 2, kg. Default 1.
    pub m2: f64,
    /// Length of link 1 (L1), m. Default 0.5.
    pub a1: f64,
    /// Length of link 2 (L2), m. Default 0.4.
    pub a2: f64,
    /// Gravity in (8): +9.81 means gravity along -y. Default 9.81.
    pub g: f64,
    /// Viscous friction, joint 1. Default 0.5.
    pub b1: f64,
    /// Viscous friction, joint 2. Default 0.5.
    pub b2: f64,
    /// Coulomb friction, joint 1. Default 0 (the script's first version).
    pub c1: f64,
    /// Coulomb friction, joint 2. Default 0.
    pub c2: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            m1: 2.0,
            m2: 1.0,
            a1: 0.5,
            a2: 0.4,
            g: 9.81,
            b1: 0.5,
            b2: 0.5,
            c1: 0.0,
            c2: 0.0,
        }
    }
}

/// The lecture's 2R arm.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Planar2R {
    pub p: Params,
}

impl Planar2R {
    pub fn new(p: Params) -> Self {
        Planar2R { p }
    }

    /// A lecture run: gravity `g`, viscous `b` and Coulomb `c` on both joints.
    pub fn lecture(g: f64, b: f64, c: f64) -> Self {
        Planar2R::new(Params {
            g,
            b1: b,
            b2: b,
            c1: c,
            c2: c,
            ..Params::default()
        })
    }
}

impl Dynamics<2> for Planar2R {
    fn model_name(&self) -> &str {
        "planar_2r"
    }

    fn joint_names(&self) -> [&str; 2] {
        ["theta1", "theta2"]
    }

    // (5)
    fn mass_matrix(&self, q: &SVector<f64, 2>) -> Matrix2<f64> {
        let Params { m1, m2, a1, a2, .. } = self.p;
        let c2 = q[1].cos();
        let m11 = m1 * a1 * a1 + m2 * a1 * a1 + m2 * a2 * a2 + 2.0 * m2 * a1 * a2 * c2;
        let m12 = m2 * a2 * a2 + m2 * a1 * a2 * c2;
        let m22 = m2 * a2 * a2;
        Matrix2::new(m11, m12, m12, m22)
    }

    // (6)
    fn other_effects(&self, q: &SVector<f64, 2>, qd: &SVector<f64, 2>) -> Vector2<f64> {
        let Params { m2, a1, a2, .. } = self.p;
        let h = m2 * a1 * a2 * q[1].sin();
        Vector2::new(
            -h * qd[1] * qd[1] - 2.0 * h * qd[0] * qd[1],
            h * qd[0] * qd[0],
        )
    }

    fn coriolis_matrix(&self, q: &SVector<f64, 2>, qd: &SVector<f64, 2>) -> Matrix2<f64> {
        let Params { m2, a1, a2, .. } = self.p;
        let h = m2 * a1 * a2 * q[1].sin();
        Matrix2::new(-h * qd[1], -h * (qd[0] + qd[1]), h * qd[0], 0.0)
    }

    // (8)
    fn gravity(&self, q: &SVector<f64, 2>) -> Vector2<f64> {
        let Params {
            m1, m2, a1, a2, g, ..
        } = self.p;
        let c12 = (q[0] + q[1]).cos();
        Vector2::new(
            g * ((m1 * a1 + m2 * a1) * q[0].cos() + m2 * a2 * c12),
            g * m2 * a2 * c12,
        )
    }

    fn friction_coefficients(&self) -> (Vector2<f64>, Vector2<f64>) {
        let p = self.p;
        (Vector2::new(p.b1, p.b2), Vector2::new(p.c1, p.c2))
    }

    // (7), written out rather than the trait default, as the script does.
    fn friction(&self, qd: &SVector<f64, 2>) -> Vector2<f64> {
        let p = self.p;
        Vector2::new(
            p.b1 * qd[0] + p.c1 * sign(qd[0]),
            p.b2 * qd[1] + p.c2 * sign(qd[1]),
        )
    }

    fn kinetic_energy(&self, q: &SVector<f64, 2>, qd: &SVector<f64, 2>) -> f64 {
        0.5 * qd.dot(&(self.mass_matrix(q) * qd))
    }

    // P = g (m1 y1 + m2 y2), y up.
    fn potential_energy(&self, q: &SVector<f64, 2>) -> f64 {
        let [p1, p2] = self.joint_positions(q);
        self.p.g * (self.p.m1 * p1.y + self.p.m2 * p2.y)
    }

    fn joint_positions(&self, q: &SVector<f64, 2>) -> [Vector3<f64>; 2] {
        let (a1, a2) = (self.p.a1, self.p.a2);
        let x1 = a1 * q[0].cos();
        let y1 = a1 * q[0].sin();
        let x2 = x1 + a2 * (q[0] + q[1]).cos();
        let y2 = y1 + a2 * (q[0] + q[1]).sin();
        [Vector3::new(x1, y1, 0.0), Vector3::new(x2, y2, 0.0)]
    }
}

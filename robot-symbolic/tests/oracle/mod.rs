//! An independent numeric test oracle for the dynamics of a serial arm: plain `f64`,
//! spatial-vector algorithms in Featherstone's style ("Rigid Body Dynamics Algorithms", 2008),
//! written from the model schema and the project's conventions only (not from the symbolic
//! derivation or the code generator).
//!
//! Include it from an integration test with `mod oracle;` and build a [`NumArm`] from a
//! parsed [`Model`]:
//!
//! ```ignore
//! let model = Model::parse(text, "arm.toml").unwrap().model;
//! let arm = oracle::NumArm::from_model(&model, &HashMap::new());
//! let tau = arm.inverse_dynamics(&q, &qd, &qdd);
//! ```
//!
//! Conventions (those of the project):
//!
//! - standard DH (Spong): T(i-1, i) = Rz(theta) Tz(d) Tx(a) Rx(alpha), joint i moves about /
//!   along z of frame i-1; modified DH (Craig): T(i-1, i) = Rx(alpha) Tx(a) Rz(theta) Tz(d),
//!   joint i moves about / along z of frame i. A revolute joint adds q_i to theta, a
//!   prismatic one adds q_i to d;
//! - link i (mass, centre of mass, inertia about the centre of mass) is rigidly attached to
//!   frame i and given in frame i's coordinates;
//! - gravity is the acceleration vector of gravity in the base frame;
//! - tau = M(q) qdd + V(q, qd) + F(qd) + g(q), F_i = b_i qd_i + c_i sign(qd_i), sign(0) = 0;
//! - C is the Christoffel-symbol Coriolis matrix; P = -sum_i m_i gravity . p_com_i.
//!
//! Spatial vectors: a motion vector is `[omega; v]` (angular velocity, then the velocity of
//! the body-fixed point at the frame's origin), a force vector `[n; f]` (moment about the
//! origin, then force). A spatial inertia is the 6x6 matrix mapping one to the other.
//!
//! The algorithms are deliberately independent of each other: RNEA (inverse dynamics), CRBA
//! (mass matrix, body coordinates), ABA (forward dynamics), and the exact partial derivatives
//! dM/dq_k (base coordinates) from which the Coriolis matrix comes. Kinetic energy is summed
//! from the link velocities with the classical 1/2 m |v_com|^2 + 1/2 w^T I_c w, potential
//! energy from the world positions of the centres of mass.

#![allow(dead_code)]

mod derivatives;
mod numeric;
pub mod random_arm;
mod spatial;

// Each test binary uses some of the helpers.
#[allow(unused_imports)]
pub use numeric::*;
#[allow(unused_imports)]
pub use spatial::*;

use robot_symbolic::model::{DhConvention, JointKind, Model, PExpr, Placement};
use std::collections::HashMap;

// ---------------------------------------------------------------------------------------
// The arm
// ---------------------------------------------------------------------------------------

/// Where a joint sits, numerically.
#[derive(Clone, Debug, PartialEq)]
pub enum NumPlacement {
    /// A DH row: a, alpha, d (the offset for a prismatic joint), theta (the offset for a
    /// revolute joint); modified (Craig) or standard (Spong).
    Dh {
        /// Craig's convention.
        modified: bool,
        /// a.
        a: f64,
        /// alpha.
        alpha: f64,
        /// d.
        d: f64,
        /// theta.
        theta: f64,
    },
    /// URDF-style: the joint frame at `xyz` with roll-pitch-yaw `rpy` (R = Rz Ry Rx), the
    /// joint about or along the unit `axis` of the joint frame (Rodrigues' formula here).
    Frame {
        /// Origin.
        xyz: V3,
        /// Roll, pitch, yaw.
        rpy: V3,
        /// Unit axis.
        axis: V3,
    },
}

/// One joint and its link, numerically.
#[derive(Clone, Debug, PartialEq)]
pub struct NumJoint {
    /// Prismatic (else revolute).
    pub prismatic: bool,
    /// The joint's placement.
    pub placement: NumPlacement,
    /// Link mass.
    pub mass: f64,
    /// Centre of mass in the link frame.
    pub com: V3,
    /// Inertia about the centre of mass, link-frame axes.
    pub inertia: M3,
    /// Viscous friction coefficient.
    pub viscous: f64,
    /// Coulomb friction magnitude.
    pub coulomb: f64,
}

/// A numeric serial arm: DH rows or general frames with the links' inertial parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct NumArm {
    /// Acceleration of gravity in the base frame.
    pub gravity: V3,
    /// Joints from base to tip.
    pub joints: Vec<NumJoint>,
}

/// MATLAB's sign: sign(0) = 0.
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl NumArm {
    /// Evaluates a model at its default parameter values, with `overrides` replacing some.
    ///
    /// Panics when an expression cannot be evaluated (this is a test oracle).
    pub fn from_model(model: &Model, overrides: &HashMap<String, f64>) -> NumArm {
        let mut values = model.parameter_map();
        for (name, value) in overrides {
            assert!(
                values.contains_key(name),
                "override of `{name}`, which model `{}` does not define",
                model.name
            );
            values.insert(name.clone(), *value);
        }
        let lookup = |name: &str| values.get(name).copied();
        let ev = |e: &PExpr| -> f64 {
            e.eval(&lookup)
                .unwrap_or_else(|msg| panic!("model `{}`: `{e}`: {msg}", model.name))
        };
        let joints = model
            .joints
            .iter()
            .map(|j| NumJoint {
                prismatic: j.kind == JointKind::Prismatic,
                placement: match &j.placement {
                    Placement::Dh(row) => NumPlacement::Dh {
                        modified: model.dh == Some(DhConvention::Modified),
                        a: ev(&row.a),
                        alpha: ev(&row.alpha),
                        d: ev(&row.d),
                        theta: ev(&row.theta),
                    },
                    Placement::Frame(f) => {
                        let axis: V3 = std::array::from_fn(|k| ev(&f.axis[k]));
                        let norm = dot3(axis, axis).sqrt();
                        NumPlacement::Frame {
                            xyz: std::array::from_fn(|k| ev(&f.xyz[k])),
                            rpy: std::array::from_fn(|k| ev(&f.rpy[k])),
                            axis: scale3(1.0 / norm, axis),
                        }
                    }
                },
                mass: ev(&j.mass),
                com: std::array::from_fn(|k| ev(&j.com[k])),
                inertia: std::array::from_fn(|r| std::array::from_fn(|c| ev(&j.inertia[r][c]))),
                viscous: ev(&j.viscous),
                coulomb: ev(&j.coulomb),
            })
            .collect();
        NumArm {
            gravity: std::array::from_fn(|k| ev(&model.gravity[k])),
            joints,
        }
    }

    /// Parses a model file's text and evaluates it (panics on an invalid file).
    pub fn from_toml(text: &str, overrides: &HashMap<String, f64>) -> NumArm {
        let model = Model::parse(text, "oracle.toml")
            .unwrap_or_else(|e| panic!("invalid model file: {e:?}\n{text}"))
            .model;
        NumArm::from_model(&model, overrides)
    }

    /// The same arm under another gravity vector.
    pub fn with_gravity(&self, gravity: V3) -> NumArm {
        NumArm {
            gravity,
            ..self.clone()
        }
    }

    /// The same arm without friction.
    pub fn without_friction(&self) -> NumArm {
        let mut arm = self.clone();
        for j in &mut arm.joints {
            j.viscous = 0.0;
            j.coulomb = 0.0;
        }
        arm
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    fn check_len(&self, what: &str, v: &[f64]) {
        assert_eq!(v.len(), self.dof(), "{what} has the wrong length");
    }

    /// The pose of frame i in frame i-1 at joint value `qi` (i is 0-based here).
    pub fn link_pose(&self, i: usize, qi: f64) -> Pose {
        let j = &self.joints[i];
        match j.placement {
            NumPlacement::Dh {
                modified,
                a,
                alpha,
                d,
                theta,
            } => {
                let (theta, d) = if j.prismatic {
                    (theta, d + qi)
                } else {
                    (theta + qi, d)
                };
                if modified {
                    // Craig: Rx(alpha) Tx(a) Rz(theta) Tz(d).
                    Pose::rot_x(alpha)
                        .then(&Pose::trans([a, 0.0, 0.0]))
                        .then(&Pose::rot_z(theta))
                        .then(&Pose::trans([0.0, 0.0, d]))
                } else {
                    // Spong: Rz(theta) Tz(d) Tx(a) Rx(alpha).
                    Pose::rot_z(theta)
                        .then(&Pose::trans([0.0, 0.0, d]))
                        .then(&Pose::trans([a, 0.0, 0.0]))
                        .then(&Pose::rot_x(alpha))
                }
            }
            NumPlacement::Frame { xyz, rpy, axis } => {
                let joint = if j.prismatic {
                    Pose::trans(scale3(qi, axis))
                } else {
                    Pose::axis_angle(axis, qi)
                };
                Pose::trans(xyz).then(&Pose::rpy(rpy)).then(&joint)
            }
        }
    }

    /// The poses of frames 1..N in the base frame.
    pub fn frame_poses(&self, q: &[f64]) -> Vec<Pose> {
        self.check_len("q", q);
        let mut pose = Pose::IDENTITY;
        (0..self.dof())
            .map(|i| {
                pose = pose.then(&self.link_pose(i, q[i]));
                pose
            })
            .collect()
    }

    /// The motion subspace of joint i (0-based) in frame i coordinates: the unit twist of
    /// link i relative to link i-1 per unit joint velocity. Constant in frame i for both
    /// conventions (the joint axis is fixed in both neighbouring links).
    pub fn motion_subspace(&self, i: usize, link_pose: &Pose) -> V6 {
        let j = &self.joints[i];
        if let NumPlacement::Frame { axis, .. } = j.placement {
            // The axis is fixed in frame i and passes through its origin.
            return if j.prismatic {
                sv([0.0; 3], axis)
            } else {
                sv(axis, [0.0; 3])
            };
        }
        if matches!(j.placement, NumPlacement::Dh { modified: true, .. }) {
            // The axis is z of frame i, through its origin.
            if j.prismatic {
                [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
            } else {
                [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
            }
        } else {
            // The axis is z of frame i-1, through frame i-1's origin, seen from frame i.
            let u = mtv3(&link_pose.rot, [0.0, 0.0, 1.0]);
            if j.prismatic {
                sv([0.0; 3], u)
            } else {
                let p = scale3(-1.0, mtv3(&link_pose.rot, link_pose.pos));
                // Rotation with unit rate about u through p: velocity at the origin p x u.
                sv(u, cross(p, u))
            }
        }
    }

    /// Per joint (0-based): ^i X_{i-1}(q_i) and the motion subspace S_i in frame i.
    fn kinematics(&self, q: &[f64]) -> Vec<(Xform, V6)> {
        self.check_len("q", q);
        (0..self.dof())
            .map(|i| {
                let pose = self.link_pose(i, q[i]);
                (pose.to_plucker(), self.motion_subspace(i, &pose))
            })
            .collect()
    }

    /// The spatial inertia of link i about frame i's origin, frame i coordinates.
    pub fn link_inertia(&self, i: usize) -> M6 {
        let j = &self.joints[i];
        spatial_inertia(j.mass, j.com, &j.inertia)
    }

    /// The fictitious base acceleration that stands in for gravity.
    fn base_acceleration(&self) -> V6 {
        sv([0.0; 3], scale3(-1.0, self.gravity))
    }

    /// Link velocities in link coordinates (spatial, `[omega; v_origin]`).
    pub fn link_velocities(&self, q: &[f64], qd: &[f64]) -> Vec<V6> {
        self.check_len("qd", qd);
        let kin = self.kinematics(q);
        let mut v = [0.0; 6];
        kin.iter()
            .zip(qd)
            .map(|((x, s), &qdi)| {
                v = add6(&x.motion(&v), &scale6(qdi, s));
                v
            })
            .collect()
    }

    /// Recursive Newton-Euler: M qdd + V + g, no friction.
    pub fn rnea(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        self.check_len("qd", qd);
        self.check_len("qdd", qdd);
        let n = self.dof();
        let kin = self.kinematics(q);
        let mut v_prev = [0.0; 6];
        let mut a_prev = self.base_acceleration();
        let mut forces = Vec::with_capacity(n);
        for i in 0..n {
            let (x, s) = &kin[i];
            let vj = scale6(qd[i], s);
            let v = add6(&x.motion(&v_prev), &vj);
            let a = add6(&add6(&x.motion(&a_prev), &scale6(qdd[i], s)), &crm(&v, &vj));
            let inertia = self.link_inertia(i);
            let iv = mat6_vec(&inertia, &v);
            forces.push(add6(&mat6_vec(&inertia, &a), &crf(&v, &iv)));
            v_prev = v;
            a_prev = a;
        }
        let mut tau = vec![0.0; n];
        for i in (0..n).rev() {
            let (x, s) = &kin[i];
            tau[i] = dot6(s, &forces[i]);
            if i > 0 {
                let to_parent = x.transpose_force(&forces[i]);
                forces[i - 1] = add6(&forces[i - 1], &to_parent);
            }
        }
        tau
    }

    /// Friction torques b qd + c sign(qd).
    pub fn friction(&self, qd: &[f64]) -> Vec<f64> {
        self.check_len("qd", qd);
        self.joints
            .iter()
            .zip(qd)
            .map(|(j, &v)| j.viscous * v + j.coulomb * sign(v))
            .collect()
    }

    /// Inverse dynamics with friction: M qdd + V + F + g.
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let tau = self.rnea(q, qd, qdd);
        let f = self.friction(qd);
        tau.iter().zip(&f).map(|(t, f)| t + f).collect()
    }

    /// g(q): the torques that hold the arm still.
    pub fn gravity(&self, q: &[f64]) -> Vec<f64> {
        let zero = vec![0.0; self.dof()];
        self.rnea(q, &zero, &zero)
    }

    /// V(q, qd) = C(q, qd) qd, by RNEA without gravity and at qdd = 0.
    pub fn other_effects(&self, q: &[f64], qd: &[f64]) -> Vec<f64> {
        let zero = vec![0.0; self.dof()];
        self.with_gravity([0.0; 3]).rnea(q, qd, &zero)
    }

    /// The mass matrix by the composite-rigid-body algorithm (body coordinates).
    pub fn mass_matrix(&self, q: &[f64]) -> Vec<Vec<f64>> {
        let n = self.dof();
        let kin = self.kinematics(q);
        let mut composite: Vec<M6> = (0..n).map(|i| self.link_inertia(i)).collect();
        for i in (1..n).rev() {
            let up = inertia_to_parent(&kin[i].0, &composite[i]);
            composite[i - 1] = add_mat6(&composite[i - 1], &up);
        }
        let mut m = vec![vec![0.0; n]; n];
        for i in 0..n {
            let mut f = mat6_vec(&composite[i], &kin[i].1);
            m[i][i] = dot6(&kin[i].1, &f);
            let mut j = i;
            while j > 0 {
                f = kin[j].0.transpose_force(&f);
                j -= 1;
                m[i][j] = dot6(&f, &kin[j].1);
                m[j][i] = m[i][j];
            }
        }
        m
    }

    /// Forward dynamics by the articulated-body algorithm, the model's friction included:
    /// qdd with M qdd + V + F + g = tau.
    pub fn forward_dynamics(&self, q: &[f64], qd: &[f64], tau: &[f64]) -> Vec<f64> {
        self.check_len("qd", qd);
        self.check_len("tau", tau);
        let n = self.dof();
        let kin = self.kinematics(q);
        let friction = self.friction(qd);
        let mut bias_acc = Vec::with_capacity(n);
        let mut art_inertia = Vec::with_capacity(n);
        let mut art_bias = Vec::with_capacity(n);
        let mut v_prev = [0.0; 6];
        for i in 0..n {
            let (x, s) = &kin[i];
            let vj = scale6(qd[i], s);
            let v = add6(&x.motion(&v_prev), &vj);
            bias_acc.push(crm(&v, &vj));
            let inertia = self.link_inertia(i);
            let iv = mat6_vec(&inertia, &v);
            art_bias.push(crf(&v, &iv));
            art_inertia.push(inertia);
            v_prev = v;
        }
        let mut u_vec = vec![[0.0; 6]; n];
        let mut d_inv = vec![0.0; n];
        let mut u_scalar = vec![0.0; n];
        for i in (0..n).rev() {
            let (x, s) = &kin[i];
            let u = mat6_vec(&art_inertia[i], s);
            let d = dot6(s, &u);
            let us = tau[i] - friction[i] - dot6(s, &art_bias[i]);
            u_vec[i] = u;
            d_inv[i] = 1.0 / d;
            u_scalar[i] = us;
            if i > 0 {
                let mut ia = art_inertia[i];
                for r in 0..6 {
                    for c in 0..6 {
                        ia[r][c] -= u[r] * u[c] / d;
                    }
                }
                let pa = add6(
                    &add6(&art_bias[i], &mat6_vec(&ia, &bias_acc[i])),
                    &scale6(us / d, &u),
                );
                let up = inertia_to_parent(x, &ia);
                art_inertia[i - 1] = add_mat6(&art_inertia[i - 1], &up);
                art_bias[i - 1] = add6(&art_bias[i - 1], &x.transpose_force(&pa));
            }
        }
        let mut qdd = vec![0.0; n];
        let mut a_prev = self.base_acceleration();
        for i in 0..n {
            let (x, s) = &kin[i];
            let a_pre = add6(&x.motion(&a_prev), &bias_acc[i]);
            qdd[i] = (u_scalar[i] - dot6(&u_vec[i], &a_pre)) * d_inv[i];
            a_prev = add6(&a_pre, &scale6(qdd[i], s));
        }
        qdd
    }

    /// Kinetic energy, summed over the links: 1/2 m |v_com|^2 + 1/2 w^T I_c w.
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        self.link_velocities(q, qd)
            .iter()
            .zip(&self.joints)
            .map(|(v, j)| {
                let w = top(v);
                let v_com = add3(bottom(v), cross(w, j.com));
                0.5 * j.mass * dot3(v_com, v_com) + 0.5 * dot3(w, mv3(&j.inertia, w))
            })
            .sum()
    }

    /// The centres of mass in the base frame.
    pub fn com_positions(&self, q: &[f64]) -> Vec<V3> {
        self.frame_poses(q)
            .iter()
            .zip(&self.joints)
            .map(|(pose, j)| pose.point(j.com))
            .collect()
    }

    /// Potential energy -sum_i m_i gravity . p_com_i (zero at the base origin).
    pub fn potential_energy(&self, q: &[f64]) -> f64 {
        self.com_positions(q)
            .iter()
            .zip(&self.joints)
            .map(|(p, j)| -j.mass * dot3(self.gravity, *p))
            .sum()
    }

    /// Origins of frames 1..N in the base frame.
    pub fn joint_positions(&self, q: &[f64]) -> Vec<V3> {
        self.frame_poses(q).iter().map(|p| p.pos).collect()
    }

    /// Frame N in the base frame: (rotation, origin).
    pub fn end_effector_pose(&self, q: &[f64]) -> (M3, V3) {
        let last = *self.frame_poses(q).last().expect("an arm has joints");
        (last.rot, last.pos)
    }
}

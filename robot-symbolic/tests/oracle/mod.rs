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

pub mod random_arm;

use robot_symbolic::model::{DhConvention, JointKind, Model, PExpr, Placement};
use std::collections::HashMap;

/// A 3-vector.
pub type V3 = [f64; 3];
/// A 3x3 matrix, row-major (`m[row][col]`).
pub type M3 = [[f64; 3]; 3];
/// A spatial (6D) vector, motion `[omega; v]` or force `[n; f]`.
pub type V6 = [f64; 6];
/// A 6x6 matrix, row-major.
pub type M6 = [[f64; 6]; 6];

// ---------------------------------------------------------------------------------------
// 3D helpers
// ---------------------------------------------------------------------------------------

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot3(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn add3(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub3(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale3(s: f64, a: V3) -> V3 {
    [s * a[0], s * a[1], s * a[2]]
}

fn mv3(m: &M3, v: V3) -> V3 {
    [dot3(m[0], v), dot3(m[1], v), dot3(m[2], v)]
}

/// m^T v.
fn mtv3(m: &M3, v: V3) -> V3 {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

fn mm3(a: &M3, b: &M3) -> M3 {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

fn transpose3(a: &M3) -> M3 {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[j][i];
        }
    }
    out
}

/// The cross-product matrix: skew(a) b = a x b.
fn skew(a: V3) -> M3 {
    [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]]
}

const IDENTITY3: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

// ---------------------------------------------------------------------------------------
// Homogeneous poses
// ---------------------------------------------------------------------------------------

/// The pose of a frame B in a frame A: `rot` has B's axes as columns in A coordinates,
/// `pos` is B's origin in A coordinates. A point p_B maps to `rot p_B + pos`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Orientation (columns: B's axes in A).
    pub rot: M3,
    /// Origin of B in A.
    pub pos: V3,
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Pose = Pose {
        rot: IDENTITY3,
        pos: [0.0; 3],
    };

    fn rot_x(angle: f64) -> Pose {
        let (s, c) = angle.sin_cos();
        Pose {
            rot: [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
            pos: [0.0; 3],
        }
    }

    fn rot_z(angle: f64) -> Pose {
        let (s, c) = angle.sin_cos();
        Pose {
            rot: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
            pos: [0.0; 3],
        }
    }

    /// Roll-pitch-yaw as URDF reads it: `Rz(yaw) Ry(pitch) Rx(roll)`.
    fn rpy(rpy: V3) -> Pose {
        let (sy, cy) = rpy[1].sin_cos();
        let ry = Pose {
            rot: [[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]],
            pos: [0.0; 3],
        };
        Pose::rot_z(rpy[2]).then(&ry).then(&Pose::rot_x(rpy[0]))
    }

    /// Rodrigues: a turn by `angle` about the unit `axis`.
    fn axis_angle(axis: V3, angle: f64) -> Pose {
        let (s, c) = angle.sin_cos();
        let k = skew(axis);
        let kk = mm3(&k, &k);
        Pose {
            rot: std::array::from_fn(|r| {
                std::array::from_fn(|col| {
                    IDENTITY3[r][col] + s * k[r][col] + (1.0 - c) * kk[r][col]
                })
            }),
            pos: [0.0; 3],
        }
    }

    fn trans(pos: V3) -> Pose {
        Pose {
            rot: IDENTITY3,
            pos,
        }
    }

    /// `self * other`: the pose of C in A from that of B in A (self) and C in B (other).
    pub fn then(&self, other: &Pose) -> Pose {
        Pose {
            rot: mm3(&self.rot, &other.rot),
            pos: add3(mv3(&self.rot, other.pos), self.pos),
        }
    }

    /// A point given in B, in A coordinates.
    pub fn point(&self, p: V3) -> V3 {
        add3(mv3(&self.rot, p), self.pos)
    }

    /// The Plücker motion transform from A coordinates to B coordinates, ^B X_A.
    pub fn to_plucker(self) -> Xform {
        Xform {
            e: transpose3(&self.rot),
            r: self.pos,
        }
    }
}

// ---------------------------------------------------------------------------------------
// Spatial algebra
// ---------------------------------------------------------------------------------------

fn sv(w: V3, v: V3) -> V6 {
    [w[0], w[1], w[2], v[0], v[1], v[2]]
}

fn top(a: &V6) -> V3 {
    [a[0], a[1], a[2]]
}

fn bottom(a: &V6) -> V3 {
    [a[3], a[4], a[5]]
}

/// Dot product of two 6-vectors (a motion and a force vector: power).
pub fn dot6(a: &V6, b: &V6) -> f64 {
    (0..6).map(|k| a[k] * b[k]).sum()
}

fn add6(a: &V6, b: &V6) -> V6 {
    std::array::from_fn(|k| a[k] + b[k])
}

fn scale6(s: f64, a: &V6) -> V6 {
    std::array::from_fn(|k| s * a[k])
}

/// Motion cross product v x m.
pub fn crm(v: &V6, m: &V6) -> V6 {
    let (w, vo) = (top(v), bottom(v));
    let (mw, mv) = (top(m), bottom(m));
    sv(cross(w, mw), add3(cross(w, mv), cross(vo, mw)))
}

/// Force cross product v x* f.
pub fn crf(v: &V6, f: &V6) -> V6 {
    let (w, vo) = (top(v), bottom(v));
    let (n, fo) = (top(f), bottom(f));
    sv(add3(cross(w, n), cross(vo, fo)), cross(w, fo))
}

fn mat6_vec(m: &M6, v: &V6) -> V6 {
    std::array::from_fn(|r| dot6(&m[r], v))
}

fn mat6_mul(a: &M6, b: &M6) -> M6 {
    let mut out = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            out[i][j] = (0..6).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

fn transpose6(a: &M6) -> M6 {
    let mut out = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            out[i][j] = a[j][i];
        }
    }
    out
}

fn add_mat6(a: &M6, b: &M6) -> M6 {
    let mut out = *a;
    for i in 0..6 {
        for j in 0..6 {
            out[i][j] += b[i][j];
        }
    }
    out
}

/// A Plücker transform ^B X_A from A coordinates to B coordinates: `e` rotates A
/// coordinates into B coordinates, `r` is B's origin relative to A's, in A coordinates.
/// As a matrix (on motion vectors): `[E 0; -E rx E]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xform {
    /// Rotation from A coordinates to B coordinates.
    pub e: M3,
    /// B's origin in A coordinates.
    pub r: V3,
}

impl Xform {
    /// The identity transform.
    pub const IDENTITY: Xform = Xform {
        e: IDENTITY3,
        r: [0.0; 3],
    };

    /// ^B X_A m: a motion vector from A to B coordinates.
    pub fn motion(&self, m: &V6) -> V6 {
        let w = top(m);
        let v = bottom(m);
        sv(mv3(&self.e, w), mv3(&self.e, sub3(v, cross(self.r, w))))
    }

    /// ^B X*_A f: a force vector from A to B coordinates.
    pub fn force(&self, f: &V6) -> V6 {
        let n = top(f);
        let fo = bottom(f);
        sv(mv3(&self.e, sub3(n, cross(self.r, fo))), mv3(&self.e, fo))
    }

    /// (^B X_A)^-1 m = ^A X_B m: a motion vector from B back to A coordinates.
    pub fn inv_motion(&self, m: &V6) -> V6 {
        let w = mtv3(&self.e, top(m));
        let v = add3(mtv3(&self.e, bottom(m)), cross(self.r, w));
        sv(w, v)
    }

    /// (^B X_A)^T f = ^A X*_B f: a force vector from B back to A coordinates.
    pub fn transpose_force(&self, f: &V6) -> V6 {
        let fo = mtv3(&self.e, bottom(f));
        let n = add3(mtv3(&self.e, top(f)), cross(self.r, fo));
        sv(n, fo)
    }

    /// `self * inner` = ^C X_A from self = ^C X_B and inner = ^B X_A.
    pub fn after(&self, inner: &Xform) -> Xform {
        Xform {
            e: mm3(&self.e, &inner.e),
            r: add3(inner.r, mtv3(&inner.e, self.r)),
        }
    }

    /// The 6x6 matrix acting on motion vectors.
    pub fn matrix(&self) -> M6 {
        let mut out = [[0.0; 6]; 6];
        let erx = mm3(&self.e, &skew(self.r));
        for i in 0..3 {
            for j in 0..3 {
                out[i][j] = self.e[i][j];
                out[3 + i][3 + j] = self.e[i][j];
                out[3 + i][j] = -erx[i][j];
            }
        }
        out
    }
}

/// X^T I X: an inertia given in B coordinates (`inertia`), in A coordinates, X = ^B X_A.
fn inertia_to_parent(x: &Xform, inertia: &M6) -> M6 {
    let xm = x.matrix();
    mat6_mul(&transpose6(&xm), &mat6_mul(inertia, &xm))
}

/// The spatial inertia about the frame origin of a body with mass `m`, centre of mass `c`
/// and rotational inertia `ic` about the centre of mass (all in the frame's coordinates):
/// `[Ic + m cx cx^T, m cx; m cx^T, m 1]`.
pub fn spatial_inertia(m: f64, c: V3, ic: &M3) -> M6 {
    let cx = skew(c);
    let cxcxt = mm3(&cx, &transpose3(&cx));
    let mut out = [[0.0; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = ic[i][j] + m * cxcxt[i][j];
            out[i][3 + j] = m * cx[i][j];
            out[3 + i][j] = m * cx[j][i];
        }
        out[3 + i][3 + i] = m;
    }
    out
}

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

    /// Base-frame motion subspaces S_i and link inertias I_i (about the base origin, base
    /// coordinates).
    pub fn world_subspaces_and_inertias(&self, q: &[f64]) -> (Vec<V6>, Vec<M6>) {
        let kin = self.kinematics(q);
        let mut x_from_base = Xform::IDENTITY;
        let mut subspaces = Vec::with_capacity(self.dof());
        let mut inertias = Vec::with_capacity(self.dof());
        for (i, (x, s)) in kin.iter().enumerate() {
            x_from_base = x.after(&x_from_base);
            subspaces.push(x_from_base.inv_motion(s));
            inertias.push(inertia_to_parent(&x_from_base, &self.link_inertia(i)));
        }
        (subspaces, inertias)
    }

    /// The mass matrix in base coordinates, M_ij = S_i^T Ic_max(i,j) S_j with the composite
    /// inertias Ic_k = sum_{l >= k} I_l (a second, independent way to get M).
    pub fn mass_matrix_world(&self, q: &[f64]) -> Vec<Vec<f64>> {
        let n = self.dof();
        let (s, ic) = self.world_composites(q);
        let mut m = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in 0..n {
                m[i][j] = dot6(&s[i], &mat6_vec(&ic[i.max(j)], &s[j]));
            }
        }
        m
    }

    fn world_composites(&self, q: &[f64]) -> (Vec<V6>, Vec<M6>) {
        let (s, inertias) = self.world_subspaces_and_inertias(q);
        let n = self.dof();
        let mut ic = inertias;
        for k in (0..n.saturating_sub(1)).rev() {
            ic[k] = add_mat6(&ic[k], &ic[k + 1]);
        }
        (s, ic)
    }

    /// The exact partial derivatives of the mass matrix: `d[k][i][j]` = dM_ij/dq_k.
    ///
    /// In base coordinates M_ij = S_i^T Ic_max(i,j) S_j. Moving joint k with unit rate moves
    /// links k..N rigidly with the twist S_k, so dS_i/dq_k = S_k x S_i for k <= i (zero for
    /// k > i) and dI_l/dq_k = S_k x* I_l - I_l S_k x for k <= l; hence, with
    /// c = max(i, j) and p = max(c, k),
    ///
    /// dM_ij/dq_k = [k <= i] (S_k x S_i)^T Ic_c S_j + [k <= j] S_i^T Ic_c (S_k x S_j)
    ///            - (S_k x S_i)^T Ic_p S_j - S_i^T Ic_p (S_k x S_j)
    ///
    /// (using (S_k x*)^T = -(S_k x)). For k <= min(i, j) the terms cancel.
    pub fn mass_matrix_partials(&self, q: &[f64]) -> Vec<Vec<Vec<f64>>> {
        let n = self.dof();
        let (s, ic) = self.world_composites(q);
        // cr[k][i] = S_k x S_i.
        let cr: Vec<Vec<V6>> = (0..n)
            .map(|k| (0..n).map(|i| crm(&s[k], &s[i])).collect())
            .collect();
        let mut d = vec![vec![vec![0.0; n]; n]; n];
        for k in 0..n {
            for i in 0..n {
                for j in i..n {
                    let c = i.max(j);
                    let p = c.max(k);
                    let mut val = 0.0;
                    if k <= i {
                        val += dot6(&cr[k][i], &mat6_vec(&ic[c], &s[j]));
                    }
                    if k <= j {
                        val += dot6(&s[i], &mat6_vec(&ic[c], &cr[k][j]));
                    }
                    val -= dot6(&cr[k][i], &mat6_vec(&ic[p], &s[j]));
                    val -= dot6(&s[i], &mat6_vec(&ic[p], &cr[k][j]));
                    d[k][i][j] = val;
                    d[k][j][i] = val;
                }
            }
        }
        d
    }

    /// dM/dt = sum_k dM/dq_k qd_k, exact.
    pub fn mass_matrix_dot(&self, q: &[f64], qd: &[f64]) -> Vec<Vec<f64>> {
        self.check_len("qd", qd);
        let n = self.dof();
        let d = self.mass_matrix_partials(q);
        let mut out = vec![vec![0.0; n]; n];
        for k in 0..n {
            for i in 0..n {
                for j in 0..n {
                    out[i][j] += d[k][i][j] * qd[k];
                }
            }
        }
        out
    }

    /// The Christoffel symbols of the first kind, `gamma[i][j][k]` =
    /// 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i), exact.
    pub fn christoffel(&self, q: &[f64]) -> Vec<Vec<Vec<f64>>> {
        let n = self.dof();
        let d = self.mass_matrix_partials(q);
        let mut g = vec![vec![vec![0.0; n]; n]; n];
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    g[i][j][k] = 0.5 * (d[k][i][j] + d[j][i][k] - d[i][j][k]);
                }
            }
        }
        g
    }

    /// The Christoffel Coriolis matrix C_ij = sum_k gamma_ijk qd_k, from the exact partial
    /// derivatives of M (not by finite differences).
    pub fn coriolis_matrix(&self, q: &[f64], qd: &[f64]) -> Vec<Vec<f64>> {
        self.check_len("qd", qd);
        let n = self.dof();
        let g = self.christoffel(q);
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| (0..n).map(|k| g[i][j][k] * qd[k]).sum())
                    .collect()
            })
            .collect()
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

// ---------------------------------------------------------------------------------------
// Small numeric helpers for the tests
// ---------------------------------------------------------------------------------------

/// Matrix times vector.
pub fn mat_vec(m: &[Vec<f64>], v: &[f64]) -> Vec<f64> {
    m.iter()
        .map(|row| row.iter().zip(v).map(|(a, b)| a * b).sum())
        .collect()
}

/// Solves `m x = b` by Gaussian elimination with partial pivoting (panics if singular).
pub fn solve(m: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut a: Vec<Vec<f64>> = m
        .iter()
        .zip(b)
        .map(|(row, &bi)| {
            let mut r = row.clone();
            r.push(bi);
            r
        })
        .collect();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .expect("nonempty");
        assert!(a[piv][col] != 0.0, "singular matrix");
        a.swap(col, piv);
        for r in col + 1..n {
            let f = a[r][col] / a[col][col];
            if f != 0.0 {
                for c in col..=n {
                    a[r][c] -= f * a[col][c];
                }
            }
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|c| a[r][c] * x[c]).sum();
        x[r] = (a[r][n] - s) / a[r][r];
    }
    x
}

/// The largest magnitude in a vector (0 for an empty one).
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// max |a - b| / max(|b|_inf, floor): a norm-wise relative error.
pub fn rel_err(a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / max_abs(b).max(floor)
}

/// [`rel_err`] of two matrices, row by row flattened.
pub fn rel_err_mat(a: &[Vec<f64>], b: &[Vec<f64>], floor: f64) -> f64 {
    let fa: Vec<f64> = a.iter().flatten().copied().collect();
    let fb: Vec<f64> = b.iter().flatten().copied().collect();
    rel_err(&fa, &fb, floor)
}

/// A sixth-order central finite difference of `f` at 0 with step `h`: Richardson
/// extrapolation of the central differences with steps h, h/2 (truncation O(h^6)).
pub fn derivative<F: FnMut(f64) -> Vec<f64>>(mut f: F, h: f64) -> Vec<f64> {
    let mut central = |h: f64| -> Vec<f64> {
        let p = f(h);
        let m = f(-h);
        p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
    };
    let d1 = central(h);
    let d2 = central(h / 2.0);
    let d4 = central(h / 4.0);
    // Richardson: D(h/2) + (D(h/2) - D(h)) / 3 removes h^2; then the h^4 term.
    let r1: Vec<f64> = d1.iter().zip(&d2).map(|(a, b)| b + (b - a) / 3.0).collect();
    let r2: Vec<f64> = d2.iter().zip(&d4).map(|(a, b)| b + (b - a) / 3.0).collect();
    r1.iter()
        .zip(&r2)
        .map(|(a, b)| b + (b - a) / 15.0)
        .collect()
}

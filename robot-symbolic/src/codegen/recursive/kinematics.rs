//! Kinematics programs: the pose of every link frame, the geometric Jacobian of the end
//! effector and `Jdot qd`, all in the base frame.

use super::Chain;
use super::coriolis::{WorldFrames, mat_vec3};
use super::programs::vector_names;
use super::spatial::{V3, VecOps};
use crate::codegen::ir::{Id, Op, Program};
use crate::derive::Arm;
use crate::model::JointKind;

/// The kinematics programs of an arm (always the recursion: they are cheap).
#[derive(Clone, Debug, PartialEq)]
pub struct KinematicsPrograms {
    /// Rotation (row-major, 9) then origin (3) of every link frame 1..=N (12N).
    pub link_poses: Program,
    /// Rotation (row-major, 9) then origin (3) of the end-effector frame: the model's
    /// `tool` frame on the last link, else the last link's frame.
    pub end_effector_pose: Program,
    /// J(q), 6 x N row-major: linear-velocity rows (of the end-effector origin) first,
    /// then angular, both in base-frame axes (Pinocchio's LOCAL_WORLD_ALIGNED).
    pub jacobian: Program,
    /// `Jdot(q, qd) qd` (6): the end effector's classical acceleration at qdd = 0, linear
    /// then angular, base axes.
    pub jacobian_dot_qd: Program,
}

impl Chain<'_> {
    /// The end-effector frame in the base frame (rotation by columns, origin): the tool
    /// frame on the last link, else the last link's frame.
    pub fn end_effector(&mut self, w: &WorldFrames) -> ([V3; 3], V3) {
        let n = self.dof();
        let (rot, origin) = (w.rot[n - 1], w.origin[n - 1]);
        let Some((p, r)) = self.tool.clone() else {
            return (rot, origin);
        };
        let b = &mut self.low.builder;
        let d = mat_vec3(b, &rot, p);
        let origin = b.add3(origin, d);
        (r.right_of(b, rot), origin)
    }
}

/// Builds the kinematics programs.
pub fn programs(arm: &Arm) -> KinematicsPrograms {
    let n = arm.dof();
    let build = |f: &dyn Fn(&mut Chain<'_>) -> Vec<(String, Id)>| -> Program {
        let mut c = Chain::new(arm);
        let outs = f(&mut c);
        c.finish(outs)
    };
    KinematicsPrograms {
        link_poses: build(&|c| {
            let w = c.world_frames();
            let mut out = Vec::with_capacity(12 * n);
            for i in 0..n {
                for r in 0..3 {
                    for col in 0..3 {
                        out.push((format!("r{}_{}{}", i + 1, r + 1, col + 1), w.rot[i][col][r]));
                    }
                }
                for (k, a) in ["x", "y", "z"].into_iter().enumerate() {
                    out.push((format!("{a}{}", i + 1), w.origin[i][k]));
                }
            }
            out
        }),
        end_effector_pose: build(&|c| {
            let w = c.world_frames();
            let (rot, origin) = c.end_effector(&w);
            let mut out = Vec::with_capacity(12);
            for r in 0..3 {
                for col in 0..3 {
                    out.push((format!("r{}{}", r + 1, col + 1), rot[col][r]));
                }
            }
            for (k, a) in ["x", "y", "z"].into_iter().enumerate() {
                out.push((a.to_owned(), origin[k]));
            }
            out
        }),
        jacobian: build(&|c| {
            let w = c.world_frames();
            let tip = c.end_effector(&w).1;
            let z = c.low.builder.lit(0.0);
            let mut cols = Vec::with_capacity(n);
            for i in 0..n {
                let u = w.axis[i];
                cols.push(match c.links[i].kind {
                    JointKind::Revolute => {
                        let r = c.sub3(tip, w.axis_point[i]);
                        let v = c.cross(u, r);
                        [v[0], v[1], v[2], u[0], u[1], u[2]]
                    }
                    JointKind::Prismatic => [u[0], u[1], u[2], z, z, z],
                });
            }
            let mut out = Vec::with_capacity(6 * n);
            for r in 0..6 {
                for (j, col) in cols.iter().enumerate() {
                    out.push((format!("j{}_{}", r + 1, j + 1), col[r]));
                }
            }
            out
        }),
        jacobian_dot_qd: build(&|c| {
            let qd = c.inputs(Op::Qd);
            let m = c.motions(Some(&qd), None, false);
            let (w_n, dw, mut a) = m[n - 1];
            // The tool point p on the last link: a + dw x p + w x (w x p).
            if let Some((p, _)) = c.tool.clone() {
                let t1 = c.cross(dw, p);
                let wp = c.cross(w_n, p);
                let t2 = c.cross(w_n, wp);
                let t = c.add3(t1, t2);
                a = c.add3(a, t);
            }
            let w = c.world_frames();
            let rot = w.rot[n - 1];
            let b = &mut c.low.builder;
            let to_world = |b: &mut crate::codegen::ir::Builder, x: super::spatial::V3| {
                let t0 = b.scale3(x[0], rot[0]);
                let t1 = b.scale3(x[1], rot[1]);
                let t2 = b.scale3(x[2], rot[2]);
                let s = b.add3(t0, t1);
                b.add3(s, t2)
            };
            let (al, aw) = (to_world(b, a), to_world(b, dw));
            vector_names("jdqd", 6)
                .into_iter()
                .zip(al.into_iter().chain(aw))
                .collect()
        }),
    }
}

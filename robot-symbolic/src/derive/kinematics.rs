//! Link kinematics: each link's transform relative to the previous frame, from a DH row or
//! a general frame.

use crate::expr::Expr;
use crate::expr::vec3::{Mat3, Vec3, add, identity, mat_mul, mat_vec};
use crate::lowering::{LoweredJoint, LoweredPlacement, Turn};
use crate::model::{DhConvention, JointKind};

/// One link's transform from frame i to frame i-1, and where its joint's axis lies.
#[derive(Clone, Debug)]
pub struct LinkFrame {
    /// Rotation R_{i-1,i}: frame-i coordinates to frame-(i-1) coordinates.
    pub rot: Mat3,
    /// Origin of frame i in frame i-1.
    pub pos: Vec3,
    /// Unit joint axis in frame i-1 (constant).
    pub axis: Vec3,
    /// From a point of the joint axis to the origin of frame i, in frame i-1: `pos` in
    /// standard DH (the axis passes through the origin of frame i-1); zero in modified DH
    /// (the axis passes through the origin of frame i itself).
    pub axis_offset: Vec3,
}

/// The product of elementary rotations, left to right (identity when empty).
pub fn turns_matrix(turns: &[Turn]) -> Mat3 {
    turns
        .iter()
        .fold(identity(), |m, t| mat_mul(&m, &t.matrix()))
}

/// The transform of joint `j`.
///
/// Standard DH (Spong): `Rz(theta) Tz(d) Tx(a) Rx(alpha)`; the joint moves about/along
/// z_{i-1}. Modified DH (Craig): `Rx(alpha) Tx(a) Rz(theta) Tz(d)`, `a` and `alpha` being
/// Craig's a_{i-1} and alpha_{i-1} of the same table row; the joint moves about/along z_i.
/// A general frame: `T(xyz) R(rpy)` then the joint's motion about/along its axis, which
/// passes through origin i.
pub fn link_frame(j: &LoweredJoint) -> LinkFrame {
    let z = Expr::zero;
    let (dh, ct, st, ca, sa, a, d) = match &j.placement {
        LoweredPlacement::Dh {
            conv,
            cos_theta,
            sin_theta,
            cos_alpha,
            sin_alpha,
            a,
            d,
        } => (*conv, cos_theta, sin_theta, cos_alpha, sin_alpha, a, d),
        LoweredPlacement::Frame {
            fixed,
            motion,
            origin,
            axis,
        } => {
            let r0 = turns_matrix(fixed);
            return LinkFrame {
                rot: mat_mul(&r0, &turns_matrix(motion)),
                pos: origin.clone(),
                axis: mat_vec(&r0, axis),
                axis_offset: [z(), z(), z()],
            };
        }
    };
    match dh {
        DhConvention::Standard => LinkFrame {
            rot: [
                [ct.clone(), -&st.mul(ca), st.mul(sa)],
                [st.clone(), ct.mul(ca), -&ct.mul(sa)],
                [z(), sa.clone(), ca.clone()],
            ],
            pos: [a.mul(ct), a.mul(st), d.clone()],
            axis: [z(), z(), Expr::int(1)],
            axis_offset: [a.mul(ct), a.mul(st), d.clone()],
        },
        DhConvention::Modified => LinkFrame {
            rot: [
                [ct.clone(), -st, z()],
                [ca.mul(st), ca.mul(ct), -sa],
                [sa.mul(st), sa.mul(ct), ca.clone()],
            ],
            pos: [a.clone(), -&sa.mul(d), ca.mul(d)],
            axis: [z(), -sa, ca.clone()],
            axis_offset: [z(), z(), z()],
        },
    }
}

/// Whether a joint is revolute.
pub fn is_revolute(j: &LoweredJoint) -> bool {
    j.kind == JointKind::Revolute
}

/// Base-frame rotation and origin of every link frame 1..=N.
pub fn forward_chain(frames: &[LinkFrame]) -> Vec<(Mat3, Vec3)> {
    let mut out = Vec::with_capacity(frames.len());
    let (mut r, mut p): (Mat3, Vec3) = (identity(), Default::default());
    for f in frames {
        p = add(&p, &mat_vec(&r, &f.pos));
        r = mat_mul(&r, &f.rot);
        out.push((r.clone(), p.clone()));
    }
    out
}

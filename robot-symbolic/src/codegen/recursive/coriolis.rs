//! World-frame kinematics, and the Coriolis matrix from world-frame spatial quantities.
//!
//! With spatial velocities `v_i` (about the base origin, base axes), joint columns `S_j`,
//! their rates `dS_j = v_j x S_j`, spatial inertias `I_i` and
//! `B_i = 1/2 (v_i x* I_i - I_i v_i x + (I_i v_i) xbar)` (Echeandia and Wensing 2021), the
//! Christoffel-consistent Coriolis matrix of a chain is
//!
//! ```text
//! C_jk = S_j . (Ic_m dS_k + Bc_m S_k),   m = max(j, k),
//! ```
//!
//! with `Ic_m`, `Bc_m` the sums over the links from m to the tip. In world coordinates
//! those sums need no transforms, so each pair costs two 6-vector dot products.

use super::Chain;
use super::LinkForm;
use super::spatial::{V3, VecOps, sym_index};
use crate::codegen::ir::{Builder, Id};
use crate::model::JointKind;

type Mat6 = [[Id; 6]; 6];
type Vec6 = [Id; 6];

/// World pose of every link frame, and each joint's axis and a point on it.
pub struct WorldFrames {
    /// Rotation of frame i (columns).
    pub rot: Vec<[V3; 3]>,
    /// Origin of frame i.
    pub origin: Vec<V3>,
    /// Joint i's unit axis.
    pub axis: Vec<V3>,
    /// A point of joint i's axis.
    pub axis_point: Vec<V3>,
}

pub(crate) fn mat_vec3(b: &mut Builder, cols: &[V3; 3], x: V3) -> V3 {
    let t0 = b.scale3(x[0], cols[0]);
    let t1 = b.scale3(x[1], cols[1]);
    let t2 = b.scale3(x[2], cols[2]);
    let s = b.add3(t0, t1);
    b.add3(s, t2)
}

fn cross_matrix(b: &mut Builder, x: V3) -> [[Id; 3]; 3] {
    let z = b.lit(0.0);
    let n = [0, 1, 2].map(|k| b.neg(x[k]));
    [[z, n[2], x[1]], [x[2], z, n[0]], [n[1], x[0], z]]
}

fn mat6_mul(b: &mut Builder, x: &Mat6, y: &Mat6) -> Mat6 {
    std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            let mut acc = b.lit(0.0);
            for k in 0..6 {
                let p = b.mul(x[r][k], y[k][c]);
                acc = b.add(acc, p);
            }
            acc
        })
    })
}

fn mat6_vec(b: &mut Builder, x: &Mat6, v: Vec6, transpose: bool) -> Vec6 {
    std::array::from_fn(|r| {
        let mut acc = b.lit(0.0);
        for k in 0..6 {
            let e = if transpose { x[k][r] } else { x[r][k] };
            let p = b.mul(e, v[k]);
            acc = b.add(acc, p);
        }
        acc
    })
}

fn dot6(b: &mut Builder, x: Vec6, y: Vec6) -> Id {
    let mut acc = b.lit(0.0);
    for k in 0..6 {
        let p = b.mul(x[k], y[k]);
        acc = b.add(acc, p);
    }
    acc
}

/// Blocks `[[a, b], [c, d]]` of 3x3 matrices as a 6x6 one.
fn blocks(m: [[[[Id; 3]; 3]; 2]; 2]) -> Mat6 {
    std::array::from_fn(|r| std::array::from_fn(|c| m[r / 3][c / 3][r % 3][c % 3]))
}

/// The spatial cross product `v x w` of motion vectors `(w, v)`.
fn motion_cross(b: &mut Builder, v: Vec6, s: Vec6) -> Vec6 {
    let (w, vl) = ([v[0], v[1], v[2]], [v[3], v[4], v[5]]);
    let (a, c) = ([s[0], s[1], s[2]], [s[3], s[4], s[5]]);
    let top = b.cross(w, a);
    let t1 = b.cross(w, c);
    let t2 = b.cross(vl, a);
    let bot = b.add3(t1, t2);
    [top[0], top[1], top[2], bot[0], bot[1], bot[2]]
}

impl Chain<'_> {
    /// Rotation and origin of every link frame in the base frame, and the joint axes.
    pub fn world_frames(&mut self) -> WorldFrames {
        let (z, one) = (self.low.builder.lit(0.0), self.low.builder.lit(1.0));
        let mut rot = [[one, z, z], [z, one, z], [z, z, one]];
        let mut o = [z; 3];
        let mut out = WorldFrames {
            rot: Vec::new(),
            origin: Vec::new(),
            axis: Vec::new(),
            axis_point: Vec::new(),
        };
        for i in 0..self.dof() {
            let l = self.links[i].clone();
            let b = &mut self.low.builder;
            match l.form {
                LinkForm::Distal => {
                    out.axis.push(rot[2]);
                    out.axis_point.push(o);
                    rot = l.rot.right_of(b, rot);
                    let d = mat_vec3(b, &rot, l.offset);
                    o = b.add3(o, d);
                }
                LinkForm::Proximal => {
                    let d = mat_vec3(b, &rot, l.offset);
                    o = b.add3(o, d);
                    rot = l.rot.right_of(b, rot);
                    let u = mat_vec3(b, &rot, l.axis);
                    out.axis.push(u);
                    out.axis_point.push(o);
                }
            }
            out.rot.push(rot);
            out.origin.push(o);
        }
        out
    }

    /// C(q, qd), row-major.
    pub fn coriolis_matrix(&mut self, qd: &[Id]) -> Vec<Vec<Id>> {
        let n = self.dof();
        let frames = self.world_frames();
        let z = self.low.builder.lit(0.0);
        let mut s_cols = Vec::with_capacity(n);
        let mut ds_cols = Vec::with_capacity(n);
        let mut inertias = Vec::with_capacity(n);
        let mut bees = Vec::with_capacity(n);
        let mut v: Vec6 = [z; 6];
        for i in 0..n {
            let l = self.links[i].clone();
            let b = &mut self.low.builder;
            let u = frames.axis[i];
            let s: Vec6 = match l.kind {
                JointKind::Revolute => {
                    let m = b.cross(frames.axis_point[i], u);
                    [u[0], u[1], u[2], m[0], m[1], m[2]]
                }
                JointKind::Prismatic => [z, z, z, u[0], u[1], u[2]],
            };
            for k in 0..6 {
                let t = b.mul(s[k], qd[i]);
                v[k] = b.add(v[k], t);
            }
            let ds = motion_cross(b, v, s);
            // Spatial inertia about the base origin, base axes.
            let rot = &frames.rot[i];
            let h_r = mat_vec3(b, rot, l.h);
            let inertia_r = rotate_sym(b, rot, l.inertia);
            let (h, ibar) = b.shift_inertia(l.mass, h_r, inertia_r, frames.origin[i]);
            let hx = cross_matrix(b, h);
            let neg_hx = hx.map(|row| row.map(|e| b.neg(e)));
            let mi = [[l.mass, z, z], [z, l.mass, z], [z, z, l.mass]];
            let ibar3: [[Id; 3]; 3] =
                std::array::from_fn(|r| std::array::from_fn(|c| ibar[sym_index(r, c)]));
            // I (w, v) = (Ibar w + h x v, m v - h x w).
            let inertia = blocks([[ibar3, hx], [neg_hx, mi]]);
            // 2B = v x* I - I v x + (I v) xbar.
            let (w, vl) = ([v[0], v[1], v[2]], [v[3], v[4], v[5]]);
            let wx = cross_matrix(b, w);
            let vx = cross_matrix(b, vl);
            let zero3 = [[z; 3]; 3];
            let cross_motion = blocks([[wx, zero3], [vx, wx]]);
            let iv = mat6_vec(b, &inertia, v, false);
            let nx = cross_matrix(b, [iv[0], iv[1], iv[2]]);
            let fx = cross_matrix(b, [iv[3], iv[4], iv[5]]);
            let neg = |b: &mut Builder, m: [[Id; 3]; 3]| m.map(|row| row.map(|e| b.neg(e)));
            let (nnx, nfx) = (neg(b, nx), neg(b, fx));
            let xbar = blocks([[nnx, nfx], [nfx, zero3]]);
            // v x* I = -(v x)^T I = -(I v x)^T for a symmetric I: with P = I (v x),
            // 2B = -(P + P^T) + (I v) xbar, one 6x6 product instead of two.
            let p = mat6_mul(b, &inertia, &cross_motion);
            let two_b: Mat6 = std::array::from_fn(|r| {
                std::array::from_fn(|c| {
                    let sym = b.add(p[r][c], p[c][r]);
                    b.sub(xbar[r][c], sym)
                })
            });
            s_cols.push(s);
            ds_cols.push(ds);
            inertias.push(inertia);
            bees.push(two_b);
        }
        // Composites from the tip.
        let b = &mut self.low.builder;
        for i in (0..n.saturating_sub(1)).rev() {
            for r in 0..6 {
                for c in 0..6 {
                    inertias[i][r][c] = b.add(inertias[i][r][c], inertias[i + 1][r][c]);
                    bees[i][r][c] = b.add(bees[i][r][c], bees[i + 1][r][c]);
                }
            }
        }
        let half = b.lit(0.5);
        let mut c = vec![vec![z; n]; n];
        for k in 0..n {
            // F_k = Ic_k dS_k + 1/2 Bc_k S_k: C_jk = S_j . F_k for j <= k.
            let x = mat6_vec(b, &inertias[k], ds_cols[k], false);
            let y = mat6_vec(b, &bees[k], s_cols[k], false);
            let f: Vec6 = std::array::from_fn(|r| {
                let hy = b.mul(half, y[r]);
                b.add(x[r], hy)
            });
            for j in 0..=k {
                c[j][k] = dot6(b, s_cols[j], f);
            }
            // G_k = Ic_k S_k, H_k = 1/2 Bc_k^T S_k: C_kj = G_k . dS_j + H_k . S_j for j < k.
            let g = mat6_vec(b, &inertias[k], s_cols[k], false);
            let h = mat6_vec(b, &bees[k], s_cols[k], true);
            for j in 0..k {
                let x = dot6(b, g, ds_cols[j]);
                let y = dot6(b, h, s_cols[j]);
                let hy = b.mul(half, y);
                c[k][j] = b.add(x, hy);
            }
        }
        c
    }
}

/// `R S R^T` for a rotation given by its columns.
fn rotate_sym(b: &mut Builder, rot: &[V3; 3], s: [Id; 6]) -> [Id; 6] {
    // Columns of R S, then R times each row of it.
    let cols: Vec<V3> = (0..3)
        .map(|c| {
            let col = [s[sym_index(0, c)], s[sym_index(1, c)], s[sym_index(2, c)]];
            mat_vec3(b, rot, col)
        })
        .collect();
    let rows: Vec<V3> = (0..3)
        .map(|r| mat_vec3(b, rot, [cols[0][r], cols[1][r], cols[2][r]]))
        .collect();
    [
        rows[0][0], rows[1][0], rows[2][0], rows[1][1], rows[2][1], rows[2][2],
    ]
}

//! The articulated-body algorithm (Featherstone) in body frames, for forward dynamics.
//!
//! Spatial vectors are in frame-i axes about origin i: motions `(w, v)`, forces `(n, f)`.
//! Each joint's motion subspace S is constant there (standard DH: the axis through origin
//! i-1, `S = (u, u x p*)` for a revolute joint; modified DH: `S = (z, 0)`), so the velocity
//! product is `c = v x (S qd)`. The articulated inertias are symmetric 6x6 matrices of
//! nodes; transforming one to the parent (`X^T Ia X`) is computed column by column from
//! unit motions, and only its upper triangle is kept.

use super::Chain;
use super::spatial::{V3, VecOps};
use crate::codegen::ir::{Builder, Id};
use crate::model::{DhConvention, JointKind};

type Vec6 = [Id; 6];
type Mat6 = [[Id; 6]; 6];

fn split(x: Vec6) -> (V3, V3) {
    ([x[0], x[1], x[2]], [x[3], x[4], x[5]])
}

fn join(a: V3, b: V3) -> Vec6 {
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

fn dot6(b: &mut Builder, x: Vec6, y: Vec6) -> Id {
    let (p, q) = (split(x), split(y));
    let s1 = b.dot3(p.0, q.0);
    let s2 = b.dot3(p.1, q.1);
    b.add(s1, s2)
}

fn mat_vec6(b: &mut Builder, m: &Mat6, x: Vec6) -> Vec6 {
    std::array::from_fn(|r| {
        let mut acc = b.lit(0.0);
        for (k, &xk) in x.iter().enumerate() {
            let p = b.mul(m[r][k], xk);
            acc = b.add(acc, p);
        }
        acc
    })
}

impl Chain<'_> {
    /// Link i's motion subspace (frame i, about origin i).
    fn subspace(&mut self, i: usize) -> Vec6 {
        let l = self.links[i].clone();
        let z = self.low.b.lit(0.0);
        match (self.dh, l.kind) {
            (DhConvention::Standard, JointKind::Revolute) => {
                let v = self.cross(l.axis, l.offset);
                join(l.axis, v)
            }
            (DhConvention::Modified, JointKind::Revolute) => join(l.axis, [z; 3]),
            (_, JointKind::Prismatic) => join([z; 3], l.axis),
        }
    }

    /// A motion of frame i-1 in frame i.
    fn motion_in(&mut self, i: usize, m: Vec6) -> Vec6 {
        let l = self.links[i].clone();
        let (w, v) = split(m);
        let b = &mut self.low.b;
        match self.dh {
            DhConvention::Standard => {
                let wr = l.rot.apply_t(b, w);
                let vr = l.rot.apply_t(b, v);
                let t = self.cross(wr, l.offset);
                join(wr, self.add3(vr, t))
            }
            DhConvention::Modified => {
                let t = self.cross(w, l.offset);
                let v1 = self.add3(v, t);
                let b = &mut self.low.b;
                join(l.rot.apply_t(b, w), l.rot.apply_t(b, v1))
            }
        }
    }

    /// A force of frame i in frame i-1.
    fn force_out(&mut self, i: usize, f: Vec6) -> Vec6 {
        let l = self.links[i].clone();
        let (n, fl) = split(f);
        match self.dh {
            DhConvention::Standard => {
                let t = self.cross(l.offset, fl);
                let m = self.add3(n, t);
                let b = &mut self.low.b;
                join(l.rot.apply(b, m), l.rot.apply(b, fl))
            }
            DhConvention::Modified => {
                let b = &mut self.low.b;
                let (rn, rf) = (l.rot.apply(b, n), l.rot.apply(b, fl));
                let t = self.cross(l.offset, rf);
                join(self.add3(rn, t), rf)
            }
        }
    }

    /// `v x m` for motions.
    fn cross_motion(&mut self, v: Vec6, m: Vec6) -> Vec6 {
        let ((w, vl), (a, c)) = (split(v), split(m));
        let top = self.cross(w, a);
        let t1 = self.cross(w, c);
        let t2 = self.cross(vl, a);
        join(top, self.add3(t1, t2))
    }

    /// `v x* f` for a motion and a force.
    fn cross_force(&mut self, v: Vec6, f: Vec6) -> Vec6 {
        let ((w, vl), (n, fl)) = (split(v), split(f));
        let t1 = self.cross(w, n);
        let t2 = self.cross(vl, fl);
        let bot = self.cross(w, fl);
        join(self.add3(t1, t2), bot)
    }

    /// Link i's spatial inertia as a 6x6 matrix: `I (w, v) = (Io w + h x v, m v - h x w)`.
    fn inertia6(&mut self, i: usize) -> Mat6 {
        let l = self.links[i].clone();
        let b = &mut self.low.b;
        let z = b.lit(0.0);
        let h = l.h;
        let nh = [0, 1, 2].map(|k| b.neg(h[k]));
        // [h]x
        let hx = [[z, nh[2], h[1]], [h[2], z, nh[0]], [nh[1], h[0], z]];
        let io = |r: usize, c: usize| l.inertia[super::spatial::sym_index(r, c)];
        std::array::from_fn(|r| {
            std::array::from_fn(|c| match (r < 3, c < 3) {
                (true, true) => io(r, c),
                (true, false) => hx[r][c - 3],
                // -[h]x = [h]x^T
                (false, true) => hx[c][r - 3],
                (false, false) => {
                    if r == c {
                        l.mass
                    } else {
                        z
                    }
                }
            })
        })
    }

    /// qdd for these torques (friction already subtracted) and the pivots `D_i = S^T IA S`,
    /// positive exactly when M is positive definite.
    pub fn aba(&mut self, qd: &[Id], tau: &[Id]) -> (Vec<Id>, Vec<Id>) {
        let n = self.dof();
        let z = self.low.b.lit(0.0);
        let mut s = Vec::with_capacity(n);
        let mut c = Vec::with_capacity(n);
        let mut ia: Vec<Mat6> = Vec::with_capacity(n);
        let mut pa: Vec<Vec6> = Vec::with_capacity(n);
        let mut v: Vec6 = [z; 6];
        for i in 0..n {
            let si = self.subspace(i);
            let vj = si.map(|x| self.low.b.mul(x, qd[i]));
            let vp = self.motion_in(i, v);
            v = std::array::from_fn(|k| self.low.b.add(vp[k], vj[k]));
            c.push(self.cross_motion(v, vj));
            let inertia = self.inertia6(i);
            let iv = mat_vec6(&mut self.low.b, &inertia, v);
            pa.push(self.cross_force(v, iv));
            ia.push(inertia);
            s.push(si);
        }
        let mut u = vec![z; n];
        let mut d = vec![z; n];
        let mut big_u: Vec<Vec6> = vec![[z; 6]; n];
        for i in (0..n).rev() {
            let b = &mut self.low.b;
            let ui = mat_vec6(b, &ia[i], s[i]);
            d[i] = dot6(b, s[i], ui);
            b.name(d[i], format!("d{}", i + 1));
            let sp = dot6(b, s[i], pa[i]);
            u[i] = b.sub(tau[i], sp);
            big_u[i] = ui;
            if i == 0 {
                continue;
            }
            let one = b.lit(1.0);
            let inv_d = b.push(crate::codegen::ir::Op::Div(one, d[i]));
            let ud: Vec6 = ui.map(|x| b.mul(x, inv_d));
            // Ia = IA - U U^T / D (upper triangle; the lower one mirrors it).
            let mut a: Mat6 = ia[i];
            for r in 0..6 {
                for k in r..6 {
                    let p = b.mul(ud[r], ui[k]);
                    a[r][k] = b.sub(ia[i][r][k], p);
                    a[k][r] = a[r][k];
                }
            }
            // pa = pA + Ia c + U u / D
            let ac = mat_vec6(b, &a, c[i]);
            let uu = b.mul(u[i], inv_d);
            let p: Vec6 = std::array::from_fn(|k| {
                let t = b.add(pa[i][k], ac[k]);
                let w = b.mul(big_u[i][k], uu);
                b.add(t, w)
            });
            // Into the parent: X^T Ia X column by column, and X^T pa.
            let mut cols: Vec<Vec6> = Vec::with_capacity(6);
            for k in 0..6 {
                let one = self.low.b.lit(1.0);
                let e: Vec6 = std::array::from_fn(|r| if r == k { one } else { z });
                let xe = self.motion_in(i, e);
                let f = mat_vec6(&mut self.low.b, &a, xe);
                cols.push(self.force_out(i, f));
            }
            let pp = self.force_out(i, p);
            let b = &mut self.low.b;
            for r in 0..6 {
                for k in r..6 {
                    let e = b.add(ia[i - 1][r][k], cols[k][r]);
                    ia[i - 1][r][k] = e;
                    ia[i - 1][k][r] = e;
                }
                pa[i - 1][r] = b.add(pa[i - 1][r], pp[r]);
            }
        }
        let g = self.gravity;
        let ng = [0, 1, 2].map(|k| self.low.b.neg(g[k]));
        let mut a: Vec6 = join([z; 3], ng);
        let mut qdd = vec![z; n];
        for i in 0..n {
            let ap = self.motion_in(i, a);
            let a1: Vec6 = std::array::from_fn(|k| self.low.b.add(ap[k], c[i][k]));
            let b = &mut self.low.b;
            let ua = dot6(b, big_u[i], a1);
            let num = b.sub(u[i], ua);
            qdd[i] = b.push(crate::codegen::ir::Op::Div(num, d[i]));
            let sq = s[i].map(|x| b.mul(x, qdd[i]));
            a = std::array::from_fn(|k| b.add(a1[k], sq[k]));
        }
        (qdd, d)
    }
}

//! The articulated-body algorithm (Featherstone) in body frames, for forward dynamics.
//!
//! Spatial vectors are in frame-i axes about origin i: motions `(w, v)`, forces `(n, f)`.
//! Each joint's motion subspace S is constant there (standard DH: the axis through origin
//! i-1, `S = (u, u x p*)` for a revolute joint; modified DH: `S = (z, 0)`), so the velocity
//! product is `c = v x (S qd)`. The articulated inertias are symmetric 6x6 matrices of
//! nodes; transforming one to the parent (`X^T Ia X`) is computed column by column from
//! unit motions, and only its upper triangle is kept.

use super::Chain;
use super::LinkForm;
use super::spatial::{Sym3, V3, VecOps, sym_index};
use crate::codegen::ir::{Builder, Id};
use crate::model::JointKind;

type Vec6 = [Id; 6];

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

impl Chain<'_> {
    /// Link i's motion subspace (frame i, about origin i).
    fn subspace(&mut self, i: usize) -> Vec6 {
        let l = self.links[i].clone();
        let z = self.low.builder.lit(0.0);
        match (l.form, l.kind) {
            (LinkForm::Distal, JointKind::Revolute) => {
                let v = self.cross(l.axis, l.offset);
                join(l.axis, v)
            }
            (LinkForm::Proximal, JointKind::Revolute) => join(l.axis, [z; 3]),
            (_, JointKind::Prismatic) => join([z; 3], l.axis),
        }
    }

    /// A motion of frame i-1 in frame i.
    fn motion_in(&mut self, i: usize, m: Vec6) -> Vec6 {
        let l = self.links[i].clone();
        let (w, v) = split(m);
        let b = &mut self.low.builder;
        match l.form {
            LinkForm::Distal => {
                let wr = l.rot.apply_t(b, w);
                let vr = l.rot.apply_t(b, v);
                let t = self.cross(wr, l.offset);
                join(wr, self.add3(vr, t))
            }
            LinkForm::Proximal => {
                let t = self.cross(w, l.offset);
                let v1 = self.add3(v, t);
                let b = &mut self.low.builder;
                join(l.rot.apply_t(b, w), l.rot.apply_t(b, v1))
            }
        }
    }

    /// A force of frame i in frame i-1.
    fn force_out(&mut self, i: usize, f: Vec6) -> Vec6 {
        let l = self.links[i].clone();
        let (n, fl) = split(f);
        match l.form {
            LinkForm::Distal => {
                let t = self.cross(l.offset, fl);
                let m = self.add3(n, t);
                let b = &mut self.low.builder;
                join(l.rot.apply(b, m), l.rot.apply(b, fl))
            }
            LinkForm::Proximal => {
                let b = &mut self.low.builder;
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

    /// qdd for these torques (friction already subtracted) and the pivots `D_i = S^T IA S`,
    /// positive exactly when M is positive definite.
    pub fn aba(&mut self, qd: &[Id], tau: &[Id]) -> (Vec<Id>, Vec<Id>) {
        let n = self.dof();
        let z = self.low.builder.lit(0.0);
        let mut s = Vec::with_capacity(n);
        let mut c = Vec::with_capacity(n);
        let mut ia: Vec<Blocks> = Vec::with_capacity(n);
        let mut pa: Vec<Vec6> = Vec::with_capacity(n);
        let mut v: Vec6 = [z; 6];
        for i in 0..n {
            let si = self.subspace(i);
            let vj = si.map(|x| self.low.builder.mul(x, qd[i]));
            let vp = self.motion_in(i, v);
            v = std::array::from_fn(|k| self.low.builder.add(vp[k], vj[k]));
            c.push(self.cross_motion(v, vj));
            let l = self.links[i].clone();
            let inertia = Blocks::rigid(&mut self.low.builder, l.mass, l.h, l.inertia);
            let iv = inertia.apply(&mut self.low.builder, v);
            pa.push(self.cross_force(v, iv));
            ia.push(inertia);
            s.push(si);
        }
        let mut u = vec![z; n];
        let mut d = vec![z; n];
        let mut big_u: Vec<Vec6> = vec![[z; 6]; n];
        for i in (0..n).rev() {
            let b = &mut self.low.builder;
            let ui = ia[i].apply(b, s[i]);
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
            let a = ia[i].minus_outer(b, ud, ui);
            // pa = pA + Ia c + U u / D
            let ac = a.apply(b, c[i]);
            let uu = b.mul(u[i], inv_d);
            let p: Vec6 = std::array::from_fn(|k| {
                let t = b.add(pa[i][k], ac[k]);
                let w = b.mul(big_u[i][k], uu);
                b.add(t, w)
            });
            let moved = self.inertia_out(i, &a);
            let pp = self.force_out(i, p);
            let b = &mut self.low.builder;
            ia[i - 1] = ia[i - 1].plus(b, &moved);
            for (r, x) in pp.into_iter().enumerate() {
                pa[i - 1][r] = b.add(pa[i - 1][r], x);
            }
        }
        let g = self.gravity;
        let ng = [0, 1, 2].map(|k| self.low.builder.neg(g[k]));
        let mut a: Vec6 = join([z; 3], ng);
        let mut qdd = vec![z; n];
        for i in 0..n {
            let ap = self.motion_in(i, a);
            let a1: Vec6 = std::array::from_fn(|k| self.low.builder.add(ap[k], c[i][k]));
            let b = &mut self.low.builder;
            let ua = dot6(b, big_u[i], a1);
            let num = b.sub(u[i], ua);
            qdd[i] = b.push(crate::codegen::ir::Op::Div(num, d[i]));
            let sq = s[i].map(|x| b.mul(x, qdd[i]));
            a = std::array::from_fn(|k| b.add(a1[k], sq[k]));
        }
        (qdd, d)
    }

    /// An articulated inertia of frame i (about origin i) in frame i-1 (about origin i-1):
    /// `X^T Ia X`, as a rotation of the blocks and a shift of the reference point.
    fn inertia_out(&mut self, i: usize, a: &Blocks) -> Blocks {
        let l = self.links[i].clone();
        let b = &mut self.low.builder;
        match l.form {
            // Origin i = origin i-1 + p* in frame-i axes: shift, then rotate.
            LinkForm::Distal => a.shifted(b, l.offset).rotated(b, &l.rot),
            // Origin i sits at p in frame i-1: rotate, then shift.
            LinkForm::Proximal => a.rotated(b, &l.rot).shifted(b, l.offset),
        }
    }
}

/// A symmetric 6x6 operator from motions `(w, v)` to forces `(n, f)`, by blocks:
/// `n = A w + B v`, `f = B^T w + C v`, with A and C symmetric.
#[derive(Clone, Copy, Debug)]
struct Blocks {
    a: Sym3,
    b: [[Id; 3]; 3],
    c: Sym3,
}

impl Blocks {
    /// A rigid body's spatial inertia: `A = Io`, `B = [h]x`, `C = m 1`.
    fn rigid(bd: &mut Builder, m: Id, h: V3, io: Sym3) -> Blocks {
        let z = bd.lit(0.0);
        let nh = [0, 1, 2].map(|k| bd.neg(h[k]));
        Blocks {
            a: io,
            b: [[z, nh[2], h[1]], [h[2], z, nh[0]], [nh[1], h[0], z]],
            c: [m, z, z, m, z, m],
        }
    }

    fn apply(&self, bd: &mut Builder, x: Vec6) -> Vec6 {
        let (w, v) = split(x);
        let aw = bd.sym_mul(self.a, w);
        let bv = mat3_vec(bd, &self.b, v, false);
        let btw = mat3_vec(bd, &self.b, w, true);
        let cv = bd.sym_mul(self.c, v);
        join(bd.add3(aw, bv), bd.add3(btw, cv))
    }

    /// `self - x y^T` for `x = U / D`, `y = U` (which keeps the symmetry).
    fn minus_outer(&self, bd: &mut Builder, x: Vec6, y: Vec6) -> Blocks {
        let sym = |bd: &mut Builder, m: Sym3, o: usize| -> Sym3 {
            std::array::from_fn(|k| {
                let (r, c) = SYM_RC[k];
                let p = bd.mul(x[o + r], y[o + c]);
                bd.sub(m[k], p)
            })
        };
        let a = sym(bd, self.a, 0);
        let c = sym(bd, self.c, 3);
        let b = std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                let p = bd.mul(x[r], y[3 + c]);
                bd.sub(self.b[r][c], p)
            })
        });
        Blocks { a, b, c }
    }

    fn plus(&self, bd: &mut Builder, o: &Blocks) -> Blocks {
        Blocks {
            a: bd.sym_add(self.a, o.a),
            b: std::array::from_fn(|r| std::array::from_fn(|c| bd.add(self.b[r][c], o.b[r][c]))),
            c: bd.sym_add(self.c, o.c),
        }
    }

    /// In the axes `R` maps to: `R A R^T`, `R B R^T`, `R C R^T`.
    fn rotated(&self, bd: &mut Builder, rot: &super::spatial::Rotation) -> Blocks {
        // R B R^T: columns of R B, then R times each row of it.
        let cols: Vec<V3> = (0..3)
            .map(|c| rot.apply(bd, [self.b[0][c], self.b[1][c], self.b[2][c]]))
            .collect();
        let rows: Vec<V3> = (0..3)
            .map(|r| rot.apply(bd, [cols[0][r], cols[1][r], cols[2][r]]))
            .collect();
        // rows[r] = R (row r of R B)^T = row r of R B R^T.
        Blocks {
            a: rot.apply_sym(bd, self.a),
            b: std::array::from_fn(|r| rows[r]),
            c: rot.apply_sym(bd, self.c),
        }
    }

    /// About a point `-r` away (a force's moment gains `r x f`, a motion's velocity at the
    /// old point is `v - r x w`): `C' = C`, `B' = B + [r] C`,
    /// `A' = A + K + K^T + [r] C [r]^T` with `K = [r] B^T`.
    fn shifted(&self, bd: &mut Builder, r: V3) -> Blocks {
        // [r] M column by column: r x (column of M).
        let rx = |bd: &mut Builder, col: V3| bd.cross(r, col);
        let c3: [[Id; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| self.c[sym_index(i, j)]));
        // [r] C, by columns.
        let rc: Vec<V3> = (0..3)
            .map(|j| rx(bd, [c3[0][j], c3[1][j], c3[2][j]]))
            .collect();
        let b2: [[Id; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| bd.add(self.b[i][j], rc[j][i])));
        // K = [r] B^T: column j of B^T is row j of B.
        let k: Vec<V3> = (0..3).map(|j| rx(bd, self.b[j])).collect();
        // [r] C [r]^T = ([r] (([r] C)^T))^T, symmetric: column j of ([r] C)^T is row j of [r] C.
        let rcr: Vec<V3> = (0..3)
            .map(|j| rx(bd, [rc[0][j], rc[1][j], rc[2][j]]))
            .collect();
        let a = std::array::from_fn(|idx| {
            let (i, j) = SYM_RC[idx];
            // K[i][j] = k[j][i]
            let kk = bd.add(k[j][i], k[i][j]);
            let t = bd.add(self.a[idx], kk);
            bd.add(t, rcr[j][i])
        });
        Blocks {
            a,
            b: b2,
            c: self.c,
        }
    }
}

/// (row, column) of each entry of a [`Sym3`].
const SYM_RC: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

fn mat3_vec(bd: &mut Builder, m: &[[Id; 3]; 3], x: V3, transpose: bool) -> V3 {
    std::array::from_fn(|r| {
        let e = |c: usize| if transpose { m[c][r] } else { m[r][c] };
        let (p, q, s) = (bd.mul(e(0), x[0]), bd.mul(e(1), x[1]), bd.mul(e(2), x[2]));
        let t = bd.add(p, q);
        bd.add(t, s)
    })
}

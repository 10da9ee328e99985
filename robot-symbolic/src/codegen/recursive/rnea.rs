//! Recursive Newton-Euler in body frames (Luh, Walker and Paul), and the energies.
//!
//! Outward, in frame i: angular velocity `w`, angular acceleration `dw` and the linear
//! acceleration `a` of origin i; the link's wrench about its origin,
//! `f = m a + dw x h + w x (w x h)`, `n = I dw + w x (I w) + h x a` (h = m c, I about
//! the origin). Inward: the subtree's wrench, projected on each joint axis. Gravity is a
//! base acceleration of `-gravity`.

use super::Chain;
use super::LinkForm;
use super::spatial::{V3, VecOps};
use crate::codegen::ir::Id;
use crate::model::JointKind;

impl Chain<'_> {
    /// The outward pass: for each link, its angular velocity, angular acceleration and the
    /// linear acceleration of its origin, in its own frame (gravity as a base acceleration
    /// when `gravity`).
    pub fn motions(
        &mut self,
        qd: Option<&[Id]>,
        qdd: Option<&[Id]>,
        gravity: bool,
    ) -> Vec<(V3, V3, V3)> {
        let n = self.dof();
        let z = self.low.builder.lit(0.0);
        let zero = [z; 3];
        let (mut w, mut dw) = (zero, zero);
        let mut a = if gravity {
            let g = self.gravity;
            [0, 1, 2].map(|k| self.low.builder.neg(g[k]))
        } else {
            zero
        };
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let l = self.links[i].clone();
            let qdi = qd.map_or(z, |v| v[i]);
            let qddi = qdd.map_or(z, |v| v[i]);
            let revolute = l.kind == JointKind::Revolute;
            // The joint's own velocity and acceleration along its axis (frame i).
            let uq = self.scale3(qdi, l.axis);
            let uqq = self.scale3(qddi, l.axis);
            let b = &mut self.low.builder;
            match l.form {
                LinkForm::Distal => {
                    let (wr, dwr, ar) = (
                        l.rot.apply_t(b, w),
                        l.rot.apply_t(b, dw),
                        l.rot.apply_t(b, a),
                    );
                    if revolute {
                        w = self.add3(wr, uq);
                        let t = self.cross(wr, uq);
                        let t = self.add3(t, uqq);
                        dw = self.add3(dwr, t);
                    } else {
                        (w, dw) = (wr, dwr);
                    }
                    let p = l.offset;
                    let t1 = self.cross(dw, p);
                    let wp = self.cross(w, p);
                    let t2 = self.cross(w, wp);
                    let t = self.add3(t1, t2);
                    a = self.add3(ar, t);
                    if !revolute {
                        a = self.coriolis_and_slide(a, w, uq, uqq);
                    }
                }
                LinkForm::Proximal => {
                    let p = l.offset;
                    let t1 = self.cross(dw, p);
                    let wp = self.cross(w, p);
                    let t2 = self.cross(w, wp);
                    let t = self.add3(t1, t2);
                    let a1 = self.add3(a, t);
                    let b = &mut self.low.builder;
                    let (wr, dwr) = (l.rot.apply_t(b, w), l.rot.apply_t(b, dw));
                    a = l.rot.apply_t(b, a1);
                    if revolute {
                        w = self.add3(wr, uq);
                        let t = self.cross(wr, uq);
                        let t = self.add3(t, uqq);
                        dw = self.add3(dwr, t);
                    } else {
                        (w, dw) = (wr, dwr);
                        a = self.coriolis_and_slide(a, w, uq, uqq);
                    }
                }
            }
            out.push((w, dw, a));
        }
        out
    }

    /// Joint torques `M qdd + V + g` (without friction) for these velocity and
    /// acceleration nodes (`None`: zero), with or without gravity.
    pub fn rnea(&mut self, qd: Option<&[Id]>, qdd: Option<&[Id]>, gravity: bool) -> Vec<Id> {
        let n = self.dof();
        let z = self.low.builder.lit(0.0);
        let motions = self.motions(qd, qdd, gravity);
        let mut wrenches = Vec::with_capacity(n);
        for (i, &(w, dw, a)) in motions.iter().enumerate() {
            let l = self.links[i].clone();
            let wh = self.cross(w, l.h);
            let t1 = self.cross(dw, l.h);
            let t2 = self.cross(w, wh);
            let ma = self.scale3(l.mass, a);
            let t = self.add3(t1, t2);
            let f = self.add3(ma, t);
            let iw = self.sym_mul(l.inertia, w);
            let idw = self.sym_mul(l.inertia, dw);
            let t1 = self.cross(w, iw);
            let t2 = self.cross(l.h, a);
            let t = self.add3(t1, t2);
            let nn = self.add3(idw, t);
            wrenches.push((f, nn));
        }
        let mut tau = vec![z; n];
        let mut child: Option<(V3, V3)> = None;
        for i in (0..n).rev() {
            let l = self.links[i].clone();
            let (mut f, mut nn) = wrenches[i];
            if let Some((cf, cn)) = child {
                f = self.add3(f, cf);
                nn = self.add3(nn, cn);
            }
            let revolute = l.kind == JointKind::Revolute;
            match l.form {
                LinkForm::Distal => {
                    // Moment about origin i-1, a point of this joint's axis.
                    let pf = self.cross(l.offset, f);
                    let m = self.add3(nn, pf);
                    tau[i] = if revolute {
                        self.dot3(l.axis, m)
                    } else {
                        self.dot3(l.axis, f)
                    };
                    let b = &mut self.low.builder;
                    child = Some((l.rot.apply(b, f), l.rot.apply(b, m)));
                }
                LinkForm::Proximal => {
                    // The axis passes through origin i (z for modified DH: folds to nn[2]).
                    tau[i] = if revolute {
                        self.dot3(l.axis, nn)
                    } else {
                        self.dot3(l.axis, f)
                    };
                    let b = &mut self.low.builder;
                    let (rf, rn) = (l.rot.apply(b, f), l.rot.apply(b, nn));
                    let pf = self.cross(l.offset, rf);
                    child = Some((rf, self.add3(rn, pf)));
                }
            }
        }
        tau
    }

    /// `a + 2 w x (qd u) + qdd u`: the Coriolis and sliding accelerations of a prismatic
    /// joint's origin.
    fn coriolis_and_slide(&mut self, a: V3, w: V3, uq: V3, uqq: V3) -> V3 {
        let c = self.cross(w, uq);
        let a = self.add3(a, c);
        let a = self.add3(a, c);
        self.add3(a, uqq)
    }

    /// Kinetic energy from body-frame velocities: per link
    /// `1/2 (m v.v + 2 v.(w x h) + w.(I w))`, v the velocity of the frame origin.
    pub fn kinetic_energy(&mut self, qd: &[Id]) -> Id {
        let z = self.low.builder.lit(0.0);
        let (mut w, mut v) = ([z; 3], [z; 3]);
        let mut twice = z;
        for i in 0..self.dof() {
            let l = self.links[i].clone();
            let uq = self.scale3(qd[i], l.axis);
            let revolute = l.kind == JointKind::Revolute;
            let b = &mut self.low.builder;
            match l.form {
                LinkForm::Distal => {
                    let (wr, vr) = (l.rot.apply_t(b, w), l.rot.apply_t(b, v));
                    w = if revolute { self.add3(wr, uq) } else { wr };
                    let wp = self.cross(w, l.offset);
                    v = self.add3(vr, wp);
                    if !revolute {
                        v = self.add3(v, uq);
                    }
                }
                LinkForm::Proximal => {
                    let wp = self.cross(w, l.offset);
                    let v1 = self.add3(v, wp);
                    let b = &mut self.low.builder;
                    let (wr, vr) = (l.rot.apply_t(b, w), l.rot.apply_t(b, v1));
                    w = if revolute { self.add3(wr, uq) } else { wr };
                    v = if revolute { vr } else { self.add3(vr, uq) };
                }
            }
            let vv = self.dot3(v, v);
            let mvv = self.low.builder.mul(l.mass, vv);
            let wh = self.cross(w, l.h);
            let vwh = self.dot3(v, wh);
            let iw = self.sym_mul(l.inertia, w);
            let wiw = self.dot3(w, iw);
            let b = &mut self.low.builder;
            let x = b.add(vwh, vwh);
            let y = b.add(mvv, x);
            let y = b.add(y, wiw);
            twice = b.add(twice, y);
        }
        let half = self.low.builder.lit(0.5);
        self.low.builder.mul(half, twice)
    }

    /// Potential energy `-sum m_i gravity . p_ci`, with gravity rotated into each frame:
    /// `gravity . p_ci = gravity . o_i + g_i . h_i`.
    pub fn potential_energy(&mut self) -> Id {
        let z = self.low.builder.lit(0.0);
        let mut g = self.gravity;
        let (mut go, mut total) = (z, z);
        for i in 0..self.dof() {
            let l = self.links[i].clone();
            match l.form {
                LinkForm::Distal => {
                    g = l.rot.apply_t(&mut self.low.builder, g);
                    let d = self.dot3(g, l.offset);
                    go = self.low.builder.add(go, d);
                }
                LinkForm::Proximal => {
                    let d = self.dot3(g, l.offset);
                    go = self.low.builder.add(go, d);
                    g = l.rot.apply_t(&mut self.low.builder, g);
                }
            }
            let gh = self.dot3(g, l.h);
            let b = &mut self.low.builder;
            let mgo = b.mul(l.mass, go);
            let s = b.add(mgo, gh);
            total = b.add(total, s);
        }
        self.low.builder.neg(total)
    }
}

//! The composite-rigid-body algorithm: M(q) from composite inertias in body frames.
//!
//! The composite of link i (itself and everything beyond) is kept as mass, first moment
//! and rotational inertia about a point of joint i's axis (origin i-1 in standard DH,
//! origin i in modified DH), in frame-i axes. The joint's motion there is a pure rotation
//! (or translation) along its axis, so the spatial force of a unit joint rate is simple;
//! it is carried down the chain (rotated, and its moment moved to each lower joint's
//! axis), and each lower joint's entry of the column is its projection.

use super::Chain;
use super::LinkForm;
use super::spatial::{Sym3, V3, VecOps};
use crate::codegen::ir::Id;
use crate::model::JointKind;

/// A body's mass, first moment and inertia about one point.
#[derive(Clone, Copy, Debug)]
struct Composite {
    m: Id,
    h: V3,
    inertia: Sym3,
}

impl Chain<'_> {
    /// M(q), row-major with the lower half sharing the upper half's nodes.
    pub fn mass_matrix(&mut self) -> Vec<Vec<Id>> {
        let n = self.dof();
        let z = self.low.builder.lit(0.0);
        let mut m = vec![vec![z; n]; n];
        // Composite about the point of joint i's axis, frame-i axes.
        let mut inboard: Option<Composite> = None;
        for i in (0..n).rev() {
            let l = self.links[i].clone();
            // Link i's own inertia about origin i, plus its children's (about origin i).
            let mut c = Composite {
                m: l.mass,
                h: l.h,
                inertia: l.inertia,
            };
            if let Some(child) = inboard {
                c.m = self.low.builder.add(c.m, child.m);
                c.h = self.add3(c.h, child.h);
                c.inertia = self.sym_add(c.inertia, child.inertia);
            }
            let c = match l.form {
                // Move the reference point from origin i = origin i-1 + p* to origin i-1.
                LinkForm::Distal => {
                    let (h, inertia) = self.shift_inertia(c.m, c.h, c.inertia, l.offset);
                    Composite { m: c.m, h, inertia }
                }
                LinkForm::Proximal => c,
            };
            // The spatial force (moment about the axis point, force) of a unit joint rate.
            let u = l.axis;
            let (mut nn, mut f) = match l.kind {
                JointKind::Revolute => {
                    let iu = self.sym_mul(c.inertia, u);
                    (iu, self.cross(u, c.h))
                }
                JointKind::Prismatic => (self.cross(c.h, u), self.scale3(c.m, u)),
            };
            m[i][i] = match l.kind {
                JointKind::Revolute => self.dot3(u, nn),
                JointKind::Prismatic => self.dot3(u, f),
            };
            // Down the chain: into frame j (about the axis point of joint j+1), then to
            // joint j's axis point. In frame j, joint j+1's point is origin j (distal link
            // j+1) or origin j+1 = its offset (proximal); joint j's point is origin j-1 =
            // minus its offset (distal link j) or origin j (proximal).
            for j in (0..i).rev() {
                let child = self.links[j + 1].clone();
                let lj = self.links[j].clone();
                let b = &mut self.low.builder;
                let rf = child.rot.apply(b, f);
                let mut rn = child.rot.apply(b, nn);
                if child.form == LinkForm::Proximal {
                    let pf = self.cross(child.offset, rf);
                    rn = self.add3(rn, pf);
                }
                if lj.form == LinkForm::Distal {
                    let pf = self.cross(lj.offset, rf);
                    rn = self.add3(rn, pf);
                }
                (f, nn) = (rf, rn);
                let e = match lj.kind {
                    JointKind::Revolute => self.dot3(lj.axis, nn),
                    JointKind::Prismatic => self.dot3(lj.axis, f),
                };
                m[j][i] = e;
                m[i][j] = e;
            }
            // This composite, as link i-1 sees it: about origin i-1, frame i-1 axes.
            let b = &mut self.low.builder;
            let h = l.rot.apply(b, c.h);
            let inertia = l.rot.apply_sym(b, c.inertia);
            inboard = Some(match l.form {
                // Already about origin i-1.
                LinkForm::Distal => Composite { m: c.m, h, inertia },
                // About origin i, which sits at p in frame i-1.
                LinkForm::Proximal => {
                    let (h, inertia) = self.shift_inertia(c.m, h, inertia, l.offset);
                    Composite { m: c.m, h, inertia }
                }
            });
        }
        m
    }
}

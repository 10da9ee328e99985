//! Recursive dynamics algorithms emitted straight into the SSA program ([`crate::codegen::ir`]),
//! without expanding the equations into canonical sums.
//!
//! Each joint's geometry comes from its exactly lowered DH row ([`crate::derive::Arm`]), so
//! that `alpha = pi/2` gives a cosine node that *is* the literal 0 and a sine that is 1,
//! and a zero length, centre-of-mass component or product of inertia removes the
//! products it enters. The algorithms then run over program nodes, and the [`Builder`]
//! folds what a careful person folds by hand (zeros, ones, signs) and shares what is
//! computed twice (hash-consing):
//!
//! - [`rnea`]: the Luh-Walker-Paul recursive Newton-Euler in body frames, for inverse
//!   dynamics and its specializations V (qdd = 0, no gravity) and g (at rest); the
//!   energies;
//! - [`crba`]: the composite-rigid-body algorithm for M;
//! - [`coriolis`]: the Christoffel-consistent Coriolis matrix in O(n^2) pairs, from world-frame
//!   spatial quantities (composite inertias and the B(v) factor of Echeandia and Wensing
//!   2021), and the world-frame kinematics (joint positions, end-effector pose);
//! - forward dynamics: CRBA plus the bias forces plus the unrolled L D L^T solve of
//!   [`crate::codegen::solve`].
//!
//! Link constants (first moments `m c`, inertias about the frame origin) are expressions
//! of the parameters only: they land in the program's parameter stage, computed once per
//! parameter change by a tape and folded to literals in the `folded` variant.

pub mod aba;
pub mod coriolis;
pub mod crba;
pub mod kinematics;
pub mod programs;
pub mod rnea;
pub mod spatial;

use crate::codegen::ir::{Builder, Id, Op, Output, Program};
use crate::codegen::lower::ProgramLowering;
use crate::derive::Arm;
use crate::expr::Expr;
use crate::expr::vec3::{dot, scale};
use crate::lowering::{LoweredPlacement, Turn};
use crate::model::{DhConvention, JointKind};
use spatial::{Elementary, Rotation, Sym3, V3, VecOps};

/// Where a link's joint axis passes and in which frame its offset is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinkForm {
    /// Standard DH: the joint axis is z_{i-1} through origin i-1, and the joint acts before
    /// the offset to origin i.
    Distal,
    /// Modified DH and general frames: the joint axis passes through origin i, after the
    /// offset from origin i-1.
    Proximal,
}

/// One link's geometry and inertia as program nodes.
#[derive(Clone, Debug)]
pub struct Link {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Where the axis passes and the offset is written.
    pub form: LinkForm,
    /// R_{i-1,i}: frame-i coordinates to frame-(i-1) coordinates.
    pub rot: Rotation,
    /// Distal: from origin i-1 to origin i in frame-i coordinates,
    /// `[a, d sin(alpha), d cos(alpha)]`. Proximal: origin i in frame i-1 (modified DH
    /// `[a, -d sin(alpha), d cos(alpha)]`; a general frame's origin plus its slide).
    pub offset: V3,
    /// The unit joint axis in frame i: `[0, sin(alpha), cos(alpha)]` (standard DH, the axis
    /// is z_{i-1}), `[0, 0, 1]` (modified DH) or the general frame's axis.
    pub axis: V3,
    /// Mass.
    pub mass: Id,
    /// First moment `m c` about origin i, frame-i axes.
    pub h: V3,
    /// Inertia about origin i, frame-i axes.
    pub inertia: Sym3,
    /// Viscous coefficient.
    pub viscous: Id,
    /// Coulomb coefficient.
    pub coulomb: Id,
}

/// An arm's links as nodes of one program under construction.
pub struct Chain<'a> {
    /// Lowers the per-joint expressions and holds the builder.
    pub low: ProgramLowering<'a>,
    /// The links, base to tip.
    pub links: Vec<Link>,
    /// Acceleration of gravity in the base frame.
    pub gravity: V3,
    /// The end-effector frame in the last link's frame: origin, and rotation (`None`: the
    /// last link's frame).
    pub tool: Option<(V3, Rotation)>,
}

impl VecOps for Chain<'_> {
    fn builder(&mut self) -> &mut Builder {
        &mut self.low.builder
    }
}

impl<'a> Chain<'a> {
    /// Lowers the geometry and inertia of every link of `arm` into a fresh builder.
    pub fn new(arm: &'a Arm) -> Chain<'a> {
        let mut low = ProgramLowering::new(&arm.symbols);
        low.builder = std::mem::take(&mut low.builder).with_sign_folding();
        let mut links = Vec::with_capacity(arm.dof());
        for j in &arm.joints {
            let zero = Expr::zero();
            let mut turn = |t: &Turn| Elementary {
                axis: t.axis,
                c: low.expr(&t.cos),
                s: low.expr(&t.sin),
            };
            let (form, offset, axis, rot) = match &j.placement {
                LoweredPlacement::Dh {
                    conv,
                    cos_theta,
                    sin_theta,
                    cos_alpha,
                    sin_alpha,
                    a,
                    d,
                } => {
                    let rz = turn(&Turn {
                        axis: 2,
                        cos: cos_theta.clone(),
                        sin: sin_theta.clone(),
                    });
                    let rx = turn(&Turn {
                        axis: 0,
                        cos: cos_alpha.clone(),
                        sin: sin_alpha.clone(),
                    });
                    match conv {
                        DhConvention::Standard => (
                            LinkForm::Distal,
                            [a.clone(), d.mul(sin_alpha), d.mul(cos_alpha)],
                            [zero.clone(), sin_alpha.clone(), cos_alpha.clone()],
                            vec![rz, rx],
                        ),
                        DhConvention::Modified => (
                            LinkForm::Proximal,
                            [a.clone(), -&d.mul(sin_alpha), d.mul(cos_alpha)],
                            [zero.clone(), zero, Expr::int(1)],
                            vec![rx, rz],
                        ),
                    }
                }
                LoweredPlacement::Frame {
                    fixed,
                    motion,
                    origin,
                    axis,
                } => (
                    LinkForm::Proximal,
                    origin.clone(),
                    axis.clone(),
                    fixed.iter().chain(motion).map(&mut turn).collect(),
                ),
            };
            // Inertia about the frame origin: I_c + m (|c|^2 1 - c c^T), exactly.
            let c = &j.com;
            let h = scale(&j.mass, c);
            let cc = dot(c, c);
            let entries = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
            let inertia: Sym3 = std::array::from_fn(|k| {
                let (r, s) = entries[k];
                let mut e = j.inertia[r][s].clone();
                let mut par = -&c[r].mul(&c[s]);
                if r == s {
                    par = &par + &cc;
                }
                e = &e + &j.mass.mul(&par);
                low.expr(&e)
            });
            links.push(Link {
                kind: j.kind,
                form,
                rot: Rotation(rot),
                offset: offset.map(|e| low.expr(&e)),
                axis: axis.map(|e| low.expr(&e)),
                mass: low.expr(&j.mass),
                h: h.map(|e| low.expr(&e)),
                inertia,
                viscous: low.expr(&j.viscous),
                coulomb: low.expr(&j.coulomb),
            });
        }
        let gravity = arm.gravity.clone().map(|e| low.expr(&e));
        let tool = arm.tool.as_ref().map(|t| {
            let origin = t.origin.clone().map(|e| low.expr(&e));
            let rot = t
                .fixed
                .iter()
                .map(|turn| Elementary {
                    axis: turn.axis,
                    c: low.expr(&turn.cos),
                    s: low.expr(&turn.sin),
                })
                .collect();
            (origin, Rotation(rot))
        });
        Chain {
            low,
            links,
            gravity,
            tool,
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.links.len()
    }

    /// The input nodes `q`, `qd` or `u` of every joint.
    pub fn inputs(&mut self, op: fn(u16) -> Op) -> Vec<Id> {
        (0..self.dof())
            .map(|i| self.low.builder.push(op(i as u16)))
            .collect()
    }

    /// Friction torques `b qd + c sign(qd)`.
    pub fn friction(&mut self, qd: &[Id]) -> Vec<Id> {
        (0..self.dof())
            .map(|i| {
                let (bv, cv) = (self.links[i].viscous, self.links[i].coulomb);
                let b = &mut self.low.builder;
                let s = b.push(Op::Sign(qd[i]));
                b.name(s, format!("sgn{}", i + 1));
                let (x, y) = (b.mul(bv, qd[i]), b.mul(cv, s));
                b.add(x, y)
            })
            .collect()
    }

    /// Finishes the program with these named outputs.
    pub fn finish(self, outputs: Vec<(String, Id)>) -> Program {
        self.low.builder.finish(
            outputs
                .into_iter()
                .map(|(name, node)| Output { name, node })
                .collect(),
        )
    }
}

/// `x + y` elementwise.
pub(crate) fn add_all(b: &mut Builder, x: &[Id], y: &[Id]) -> Vec<Id> {
    x.iter().zip(y).map(|(&p, &q)| b.add(p, q)).collect()
}

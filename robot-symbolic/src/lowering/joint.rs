//! Lowering whole joints: a DH row or a general frame becomes exact canonical geometry, and
//! the link's inertia and friction canonical expressions.

use super::LowerError;
use super::{CanonicalLowering, ParamMode};
use crate::expr::{Angle, Expr, Var, combine_freq};
use crate::model::frame::{quarter_turn_expr, quarter_turns};
use crate::model::{DhConvention, DhRow, Joint, JointFrame, JointKind, Model, PExpr, Placement};
use crate::symbols::Symbols;

/// An elementary rotation about a coordinate axis by an angle with these cosine and sine.
#[derive(Clone, Debug, PartialEq)]
pub struct Turn {
    /// The coordinate axis: 0 = x, 1 = y, 2 = z.
    pub axis: usize,
    /// Cosine of the angle.
    pub cos: Expr,
    /// Sine of the angle.
    pub sin: Expr,
}

impl Turn {
    /// The rotation matrix.
    pub fn matrix(&self) -> [[Expr; 3]; 3] {
        let (i, j) = plane(self.axis);
        let mut m: [[Expr; 3]; 3] = Default::default();
        m[self.axis][self.axis] = Expr::int(1);
        m[i][i] = self.cos.clone();
        m[j][j] = self.cos.clone();
        m[i][j] = -&self.sin;
        m[j][i] = self.sin.clone();
        m
    }

    /// Whether this is the identity (angle 0).
    pub fn is_identity(&self) -> bool {
        self.sin.is_zero() && self.cos.as_constant().is_some_and(|c| c.is_one())
    }
}

/// The plane `(i, j)` a rotation about `axis` turns, oriented so that `R = [[c, -s], [s, c]]`
/// in it: x -> (y, z), y -> (z, x), z -> (x, y).
pub const fn plane(axis: usize) -> (usize, usize) {
    ((axis + 1) % 3, (axis + 2) % 3)
}

/// A joint's geometry, lowered.
#[derive(Clone, Debug)]
pub enum LoweredPlacement {
    /// A DH row; `conv` is the model's convention.
    Dh {
        /// Standard or modified.
        conv: DhConvention,
        /// cos(theta) (theta including the joint angle for a revolute joint).
        cos_theta: Expr,
        /// sin(theta).
        sin_theta: Expr,
        /// cos(alpha).
        cos_alpha: Expr,
        /// sin(alpha).
        sin_alpha: Expr,
        /// DH a.
        a: Expr,
        /// DH d (including the joint position for a prismatic joint).
        d: Expr,
    },
    /// A general frame: `R_{i-1,i} = fixed... motion...` (products of elementary rotations,
    /// left to right), the origin of frame i in frame i-1 `origin` (including the slide of a
    /// prismatic joint), and the joint axis `axis` in frame i (a unit vector; the axis
    /// passes through origin i).
    Frame {
        /// The joint frame's constant rotation (rpy): `Rz(yaw) Ry(pitch) Rx(roll)`, identity
        /// factors dropped.
        fixed: Vec<Turn>,
        /// The joint's rotation about `axis` by q (empty for a prismatic joint).
        motion: Vec<Turn>,
        /// Origin of frame i in frame i-1.
        origin: [Expr; 3],
        /// The unit joint axis in frame i (= in the joint frame).
        axis: [Expr; 3],
    },
}

/// The lowered model: per-joint quantities as canonical expressions.
#[derive(Clone, Debug)]
pub struct LoweredJoint {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The joint's geometry.
    pub placement: LoweredPlacement,
    /// Link mass.
    pub mass: Expr,
    /// Centre of mass in the link frame.
    pub com: [Expr; 3],
    /// Inertia tensor about the COM, link-frame axes.
    pub inertia: [[Expr; 3]; 3],
    /// Viscous friction coefficient.
    pub viscous: Expr,
    /// Coulomb friction coefficient.
    pub coulomb: Expr,
}

/// The end-effector frame in the last link's frame, lowered.
#[derive(Clone, Debug)]
pub struct LoweredTool {
    /// Its rotation relative to the last link's frame.
    pub fixed: Vec<Turn>,
    /// Its origin in the last link's frame.
    pub origin: [Expr; 3],
}

/// A model's lowered joints, gravity and tool.
pub struct LoweredModel {
    /// The symbol table.
    pub symbols: Symbols,
    /// Joints, base to tip.
    pub joints: Vec<LoweredJoint>,
    /// Acceleration of gravity in the base frame.
    pub gravity: [Expr; 3],
    /// The end-effector frame (`None`: the last link's frame).
    pub tool: Option<LoweredTool>,
}

/// Lowers every joint, the gravity vector and the tool of a model.
pub fn lower_model(model: &Model, mode: &ParamMode) -> Result<LoweredModel, LowerError> {
    let mut low = CanonicalLowering::new(model, mode)?;
    let mut joints = Vec::with_capacity(model.joints.len());
    for (i, j) in model.joints.iter().enumerate() {
        let n = i + 1;
        let ctx = |quantity: &'static str, e: LowerError| LowerError::InJoint {
            joint: n,
            name: j.name.clone(),
            quantity,
            source: Box::new(e),
        };
        let placement = match &j.placement {
            Placement::Dh(row) => {
                let conv = model.dh.ok_or_else(|| LowerError::DhRowWithoutConvention {
                    joint: n,
                    name: j.name.clone(),
                })?;
                lower_dh(&mut low, row, conv, j.kind, i).map_err(|(w, e)| ctx(w, e))?
            }
            Placement::Frame(f) => {
                lower_frame(&mut low, f, j.kind, i).map_err(|(w, e)| ctx(w, e))?
            }
        };
        joints.push(lower_body(&mut low, j, placement).map_err(|(w, e)| ctx(w, e))?);
    }
    let mut gravity: [Expr; 3] = Default::default();
    for (k, g) in model.gravity.iter().enumerate() {
        gravity[k] = low
            .scalar(g)
            .map_err(|e| LowerError::InGravity(Box::new(e)))?;
    }
    let tool = match &model.tool {
        None => None,
        Some(t) => {
            let err = |e: LowerError| LowerError::InTool(Box::new(e));
            let fixed = rpy_turns(&mut low, &t.rpy, "tool").map_err(err)?;
            let mut origin: [Expr; 3] = Default::default();
            for k in 0..3 {
                origin[k] = low.scalar(&t.xyz[k]).map_err(err)?;
            }
            Some(LoweredTool { fixed, origin })
        }
    };
    Ok(LoweredModel {
        symbols: low.symbols,
        joints,
        gravity,
        tool,
    })
}

type Failure = (&'static str, LowerError);

fn lower_dh(
    low: &mut CanonicalLowering,
    row: &DhRow,
    conv: DhConvention,
    kind: JointKind,
    i: usize,
) -> Result<LoweredPlacement, Failure> {
    let n = i + 1;
    let (ka, qa) = low
        .angle(&row.alpha, &format!("alpha{n}"))
        .map_err(|e| ("alpha", e))?;
    let (cos_alpha, sin_alpha) = (Expr::cos(ka.clone(), qa), Expr::sin(ka, qa));
    let (kt, qt) = low
        .angle(&row.theta, &format!("theta{n}"))
        .map_err(|e| ("theta", e))?;
    let d0 = low.scalar(&row.d).map_err(|e| ("d", e))?;
    let (cos_theta, sin_theta, d) = match kind {
        JointKind::Revolute => {
            let k = combine_freq(&kt, &vec![(Angle::Joint(i as u16), 1)]);
            (Expr::cos(k.clone(), qt), Expr::sin(k, qt), d0)
        }
        JointKind::Prismatic => {
            let d = &Expr::var(Var::Q(i as u16)) + &d0;
            (Expr::cos(kt.clone(), qt), Expr::sin(kt, qt), d)
        }
    };
    let a = low.scalar(&row.a).map_err(|e| ("a", e))?;
    Ok(LoweredPlacement::Dh {
        conv,
        cos_theta,
        sin_theta,
        cos_alpha,
        sin_alpha,
        a,
        d,
    })
}

/// `Rz(yaw) Ry(pitch) Rx(roll)`, identity factors dropped.
fn rpy_turns(
    low: &mut CanonicalLowering,
    rpy: &[PExpr; 3],
    name: &str,
) -> Result<Vec<Turn>, LowerError> {
    let mut turns = Vec::new();
    for (axis, label) in [(2, "yaw"), (1, "pitch"), (0, "roll")] {
        let (k, q) = low.angle(&rpy[axis], &format!("{name}_{label}"))?;
        let t = Turn {
            axis,
            cos: Expr::cos(k.clone(), q),
            sin: Expr::sin(k, q),
        };
        if !t.is_identity() {
            turns.push(t);
        }
    }
    Ok(turns)
}

fn lower_frame(
    low: &mut CanonicalLowering,
    f: &JointFrame,
    kind: JointKind,
    i: usize,
) -> Result<LoweredPlacement, Failure> {
    let n = i + 1;
    let fixed = rpy_turns(low, &f.rpy, &format!("joint{n}")).map_err(|e| ("origin.rpy", e))?;
    let mut xyz: [Expr; 3] = Default::default();
    for k in 0..3 {
        xyz[k] = low.scalar(&f.xyz[k]).map_err(|e| ("origin.xyz", e))?;
    }
    let mut u = [0.0; 3];
    for k in 0..3 {
        u[k] = f.axis[k]
            .eval(&|_| None)
            .map_err(|m| ("axis", LowerError::AxisNotANumber(m)))?;
    }
    let norm = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(("axis", LowerError::ZeroAxis));
    }
    let u = u.map(|x| x / norm);
    let q = Expr::var(Var::Q(i as u16));
    let joint = || vec![(Angle::Joint(i as u16), 1)];
    // A coordinate axis only when the other two components are exactly zero: an axis a hair
    // off one (1e-12) is kept as written, as Pinocchio and MuJoCo read it.
    let basis = (0..3).find(|&k| (0..3).all(|j| j == k || u[j] == 0.0));
    // The axis as exact expressions, and the joint's rotation about it.
    let (axis, motion) = match basis {
        Some(k) => {
            let sign = if u[k] > 0.0 { 1 } else { -1 };
            let mut axis: [Expr; 3] = Default::default();
            axis[k] = Expr::int(sign);
            // A turn by q about -e_k is a turn by -q about e_k.
            let s = Expr::sin(joint(), 0);
            let motion = vec![Turn {
                axis: k,
                cos: Expr::cos(joint(), 0),
                sin: if sign > 0 { s } else { -&s },
            }];
            (axis, motion)
        }
        None => {
            // u = Rz(azimuth) Ry(polar) e_z; the turn about u is that alignment, a turn
            // about z, and the alignment undone.
            let polar = u[2].clamp(-1.0, 1.0).acos();
            let azimuth = u[1].atan2(u[0]);
            let mut angle = |v: f64, label: &str| -> Result<(Expr, Expr), Failure> {
                let text = PExpr::Num(format!("{}", v.abs()));
                let e = if v < 0.0 {
                    PExpr::Neg(Box::new(text))
                } else {
                    text
                };
                // atan2(0.6, 0) is pi/2 to the last bit: keep such angles exact.
                let e = match quarter_turns(&e) {
                    Some((k, _)) => quarter_turn_expr(k),
                    None => e,
                };
                let (k, q) = low
                    .angle(&e, &format!("axis{n}_{label}"))
                    .map_err(|e| ("axis", e))?;
                Ok((Expr::cos(k.clone(), q), Expr::sin(k, q)))
            };
            let (cp, sp) = angle(polar, "polar")?;
            let (ca, sa) = angle(azimuth, "azimuth")?;
            let axis = [ca.mul(&sp), sa.mul(&sp), cp.clone()];
            let motion = vec![
                Turn {
                    axis: 2,
                    cos: ca.clone(),
                    sin: sa.clone(),
                },
                Turn {
                    axis: 1,
                    cos: cp.clone(),
                    sin: sp.clone(),
                },
                Turn {
                    axis: 2,
                    cos: Expr::cos(joint(), 0),
                    sin: Expr::sin(joint(), 0),
                },
                Turn {
                    axis: 1,
                    cos: cp,
                    sin: -&sp,
                },
                Turn {
                    axis: 2,
                    cos: ca,
                    sin: -&sa,
                },
            ];
            (axis, motion)
        }
    };
    let (motion, origin) = match kind {
        JointKind::Revolute => (motion, xyz),
        JointKind::Prismatic => {
            // The slide q u, in the previous frame: R_fixed u q.
            let mut slide = axis.clone().map(|c| c.mul(&q));
            for t in fixed.iter().rev() {
                slide = crate::expr::vec3::mat_vec(&t.matrix(), &slide);
            }
            let origin = [0, 1, 2].map(|k| &xyz[k] + &slide[k]);
            (Vec::new(), origin)
        }
    };
    Ok(LoweredPlacement::Frame {
        fixed,
        motion,
        origin,
        axis,
    })
}

fn lower_body(
    low: &mut CanonicalLowering,
    j: &Joint,
    placement: LoweredPlacement,
) -> Result<LoweredJoint, Failure> {
    let mass = low.scalar(&j.mass).map_err(|e| ("mass", e))?;
    let mut com: [Expr; 3] = Default::default();
    for k in 0..3 {
        com[k] = low.scalar(&j.com[k]).map_err(|e| ("com", e))?;
    }
    let mut inertia: [[Expr; 3]; 3] = Default::default();
    for (r, row) in j.inertia.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            inertia[r][c] = low.scalar(v).map_err(|e| ("inertia", e))?;
        }
    }
    // The tensor is symmetric by validation; use one triangle so both halves are equal
    // structurally even when the file wrote them differently.
    for (r, c) in [(1, 0), (2, 0), (2, 1)] {
        inertia[r][c] = inertia[c][r].clone();
    }
    let viscous = low.scalar(&j.viscous).map_err(|e| ("viscous", e))?;
    let coulomb = low.scalar(&j.coulomb).map_err(|e| ("coulomb", e))?;
    Ok(LoweredJoint {
        kind: j.kind,
        placement,
        mass,
        com,
        inertia,
        viscous,
        coulomb,
    })
}

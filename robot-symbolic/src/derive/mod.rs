//! Derivation of the equations of motion: model -> [`Equations`].

pub mod kinematics;
pub mod lagrange;
pub mod newton_euler;

use crate::expr::vec3::{self, Mat3, Vec3, add, dot, mat_vec};
use crate::expr::{Expr, Var};
use crate::lowering::LowerError;
use crate::lowering::{LoweredJoint, LoweredModel, LoweredTool, ParamMode, lower_model};
use crate::model::Model;
use crate::rational::Rat;
use crate::symbols::Symbols;
use kinematics::{LinkFrame, forward_chain, link_frame};

/// A model lowered to canonical expressions, ready for a derivation.
#[derive(Clone, Debug)]
pub struct Arm {
    /// Model name.
    pub name: String,
    /// Symbols of the derivation.
    pub symbols: Symbols,
    /// Per-joint quantities.
    pub joints: Vec<LoweredJoint>,
    /// Per-link transforms.
    pub frames: Vec<LinkFrame>,
    /// Acceleration of gravity in the base frame.
    pub gravity: Vec3,
    /// The end-effector frame in the last link's frame (`None`: the last link's frame).
    pub tool: Option<LoweredTool>,
}

impl Arm {
    /// Lowers a model, with parameters symbolic or folded.
    pub fn new(model: &Model, mode: &ParamMode) -> Result<Arm, LowerError> {
        let LoweredModel {
            symbols,
            joints,
            gravity,
            tool,
        } = lower_model(model, mode)?;
        let frames = joints.iter().map(link_frame).collect();
        Ok(Arm {
            name: model.name.clone(),
            symbols,
            joints,
            frames,
            gravity,
            tool,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Base-frame rotation and origin of each link frame.
    pub fn chain(&self) -> Vec<(Mat3, Vec3)> {
        forward_chain(&self.frames)
    }

    /// The end-effector frame's rotation and origin in the base frame, from the link frames
    /// of [`Arm::chain`]: the tool frame on the last link, else the last link's frame.
    pub fn end_effector(&self, chain: &[(Mat3, Vec3)]) -> (Mat3, Vec3) {
        let (rot, origin) = chain
            .last()
            .cloned()
            .unwrap_or_else(|| (vec3::identity(), vec3::zero3()));
        match &self.tool {
            None => (rot, origin),
            Some(t) => (
                vec3::mat_mul(&rot, &kinematics::turns_matrix(&t.fixed)),
                add(&origin, &mat_vec(&rot, &t.origin)),
            ),
        }
    }

    /// Potential energy P = -sum m_i g . p_ci (zero at the base origin).
    pub fn potential_energy(&self) -> Expr {
        let mut p = Expr::zero();
        for ((rot, origin), link) in self.chain().iter().zip(&self.joints) {
            if !link.mass.is_zero() {
                let com = add(origin, &mat_vec(rot, &link.com));
                p -= &link.mass.mul(&dot(&self.gravity, &com));
            }
        }
        p
    }
}

/// The configuration-dependent terms one derivation produces.
#[derive(Clone, Debug, PartialEq)]
pub struct DerivedTerms {
    /// M(q), row-major.
    pub mass_matrix: Vec<Vec<Expr>>,
    /// V(q, qd).
    pub other_effects: Vec<Expr>,
    /// g(q).
    pub gravity: Vec<Expr>,
    /// T(q, qd).
    pub kinetic_energy: Expr,
    /// P(q).
    pub potential_energy: Expr,
}

/// T = 1/2 qd^T M qd.
pub fn kinetic_from_mass_matrix(m: &[Vec<Expr>]) -> Expr {
    // T = 1/2 sum_i M_ii qd_i^2 + sum_{i<j} M_ij qd_i qd_j, built as one linear combination
    // of the entries times qd_j, then times qd_i.
    let half = Rat::new(1, 2).expect("nonzero");
    let rows: Vec<Expr> = m
        .iter()
        .enumerate()
        .map(|(i, row)| {
            Expr::linear_combination(row.iter().enumerate().skip(i).map(|(j, e)| {
                let c = if i == j { half.clone() } else { Rat::ONE };
                (e, c, Some(Var::Qd(j as u16)))
            }))
        })
        .collect();
    Expr::linear_combination(
        rows.iter()
            .enumerate()
            .map(|(i, r)| (r, Rat::ONE, Some(Var::Qd(i as u16)))),
    )
}

/// Coriolis matrix from the Christoffel symbols of M:
/// C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k.
pub fn coriolis_matrix(symbols: &Symbols, m: &[Vec<Expr>]) -> Vec<Vec<Expr>> {
    let n = m.len();
    let half = Rat::new(1, 2).expect("nonzero");
    // dm[k][i][j] = dM_ij / dq_k
    let dm: Vec<Vec<Vec<Expr>>> = (0..n)
        .map(|k| {
            m.iter()
                .map(|row| row.iter().map(|e| symbols.diff_q(e, k)).collect())
                .collect()
        })
        .collect();
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    Expr::linear_combination((0..n).flat_map(|k| {
                        let qd = Some(Var::Qd(k as u16));
                        [
                            (&dm[k][i][j], half.clone(), qd),
                            (&dm[j][i][k], half.clone(), qd),
                            (&dm[i][j][k], -&half, qd),
                        ]
                    }))
                })
                .collect()
        })
        .collect()
}

/// V = C qd.
pub fn coriolis_times_qd(c: &[Vec<Expr>]) -> Vec<Expr> {
    c.iter()
        .map(|row| {
            Expr::linear_combination(
                row.iter()
                    .enumerate()
                    .map(|(j, e)| (e, Rat::ONE, Some(Var::Qd(j as u16)))),
            )
        })
        .collect()
}

/// Which derivation produces M, V and g.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// Recursive Newton-Euler (the default).
    #[default]
    NewtonEuler,
    /// Lagrange's equations from the kinetic and potential energy.
    Lagrange,
}

/// Everything derived from a model file.
#[derive(Clone, Debug, PartialEq)]
pub struct Equations {
    /// Model name.
    pub name: String,
    /// Symbols (parameters, derived constants, constant angles, joints).
    pub symbols: Symbols,
    /// M(q), symmetric.
    pub mass_matrix: Vec<Vec<Expr>>,
    /// V(q, qd) = C(q, qd) qd.
    pub other_effects: Vec<Expr>,
    /// g(q) = dP/dq.
    pub gravity: Vec<Expr>,
    /// F(qd) = b qd + c sign(qd).
    pub friction: Vec<Expr>,
    /// Viscous coefficient of each joint.
    pub viscous: Vec<Expr>,
    /// Coulomb coefficient of each joint.
    pub coulomb: Vec<Expr>,
    /// C(q, qd) from Christoffel symbols.
    pub coriolis: Vec<Vec<Expr>>,
    /// Kinetic energy.
    pub kinetic_energy: Expr,
    /// Potential energy.
    pub potential_energy: Expr,
    /// Origin of each link frame 1..=N in the base frame.
    pub joint_positions: Vec<Vec3>,
    /// Rotation of the end-effector frame in the base frame (the model's tool frame, else
    /// the last link frame).
    pub end_effector_rotation: Mat3,
    /// Origin of the end-effector frame in the base frame.
    pub end_effector_position: Vec3,
}

impl Equations {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.mass_matrix.len()
    }

    /// Derives the equations of a model.
    pub fn derive(
        model: &Model,
        mode: &ParamMode,
        method: Method,
    ) -> Result<Equations, LowerError> {
        let arm = Arm::new(model, mode)?;
        Ok(Equations::from_arm(&arm, method))
    }

    /// Derives the equations of a lowered arm.
    ///
    /// With Newton-Euler, M and g come from the recursion and V = C qd from the Christoffel
    /// symbols of M: the recursion's own V pass multiplies velocity expressions together
    /// and grows much faster with the joint count (tests check that both V agree).
    pub fn from_arm(arm: &Arm, method: Method) -> Equations {
        let (mass_matrix, gravity, kinetic_energy, potential_energy, v) = match method {
            Method::NewtonEuler => {
                let m = newton_euler::mass_matrix(arm);
                let t = kinetic_from_mass_matrix(&m);
                (
                    m,
                    newton_euler::gravity(arm),
                    t,
                    arm.potential_energy(),
                    None,
                )
            }
            Method::Lagrange => {
                let d = lagrange::derive(arm);
                (
                    d.mass_matrix,
                    d.gravity,
                    d.kinetic_energy,
                    d.potential_energy,
                    Some(d.other_effects),
                )
            }
        };
        let coriolis = coriolis_matrix(&arm.symbols, &mass_matrix);
        let other_effects = v.unwrap_or_else(|| coriolis_times_qd(&coriolis));
        let friction = arm
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                &j.viscous.mul(&Expr::var(Var::Qd(i as u16)))
                    + &j.coulomb.mul(&Expr::var(Var::Sgn(i as u16)))
            })
            .collect();
        let chain = arm.chain();
        let (end_effector_rotation, end_effector_position) = arm.end_effector(&chain);
        Equations {
            name: arm.name.clone(),
            symbols: arm.symbols.clone(),
            mass_matrix,
            other_effects,
            gravity,
            friction,
            viscous: arm.joints.iter().map(|j| j.viscous.clone()).collect(),
            coulomb: arm.joints.iter().map(|j| j.coulomb.clone()).collect(),
            coriolis,
            kinetic_energy,
            potential_energy,
            joint_positions: chain.iter().map(|(_, p)| p.clone()).collect(),
            end_effector_rotation,
            end_effector_position,
        }
    }
}

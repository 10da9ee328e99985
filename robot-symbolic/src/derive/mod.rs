//! Derivation of the equations of motion: model -> [`Equations`].

pub mod kinematics;
pub mod lagrange;
pub mod newton_euler;
pub mod vec3;

use crate::expr::{Expr, Var};
use crate::model::{DhConvention, Model};
use crate::rational::Rat;
use crate::symbols::{LowerError, LoweredJoint, ParamMode, Symbols, lower_model};
use kinematics::{LinkFrame, forward_chain, link_frame};
use vec3::{Mat3, Vec3, add, dot, mat_vec};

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
    /// DH convention of the model.
    pub dh: DhConvention,
}

impl Arm {
    /// Lowers a model, with parameters symbolic or folded.
    pub fn new(model: &Model, mode: &ParamMode) -> Result<Arm, LowerError> {
        let (symbols, joints, gravity) = lower_model(model, mode)?;
        let frames = joints.iter().map(|j| link_frame(j, model.dh)).collect();
        Ok(Arm {
            name: model.name.clone(),
            symbols,
            joints,
            frames,
            gravity,
            dh: model.dh,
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
pub struct Dynamics {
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
    let half = Rat::new(1, 2).expect("nonzero");
    let mut t = Expr::zero();
    for (i, row) in m.iter().enumerate() {
        for (j, mij) in row.iter().enumerate() {
            let qq = Expr::var(Var::Qd(i as u16)).mul(&Expr::var(Var::Qd(j as u16)));
            t.add_scaled(&mij.mul(&qq), &half);
        }
    }
    t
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
    let mut c = vec![vec![Expr::zero(); n]; n];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, cij) in row.iter_mut().enumerate() {
            for k in 0..n {
                let g = &(&dm[k][i][j] + &dm[j][i][k]) - &dm[i][j][k];
                if !g.is_zero() {
                    cij.add_scaled(&g.mul(&Expr::var(Var::Qd(k as u16))), &half);
                }
            }
        }
    }
    c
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
    /// Origin of each link frame 1..=N in the base frame; the last one is the end effector.
    pub joint_positions: Vec<Vec3>,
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
    pub fn from_arm(arm: &Arm, method: Method) -> Equations {
        let d = match method {
            Method::NewtonEuler => newton_euler::derive(arm),
            Method::Lagrange => lagrange::derive(arm),
        };
        let coriolis = coriolis_matrix(&arm.symbols, &d.mass_matrix);
        let friction = arm
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                &j.viscous.mul(&Expr::var(Var::Qd(i as u16)))
                    + &j.coulomb.mul(&Expr::var(Var::Sgn(i as u16)))
            })
            .collect();
        Equations {
            name: arm.name.clone(),
            symbols: arm.symbols.clone(),
            mass_matrix: d.mass_matrix,
            other_effects: d.other_effects,
            gravity: d.gravity,
            friction,
            viscous: arm.joints.iter().map(|j| j.viscous.clone()).collect(),
            coulomb: arm.joints.iter().map(|j| j.coulomb.clone()).collect(),
            coriolis,
            kinetic_energy: d.kinetic_energy,
            potential_energy: d.potential_energy,
            joint_positions: arm.chain().into_iter().map(|(_, p)| p).collect(),
        }
    }
}

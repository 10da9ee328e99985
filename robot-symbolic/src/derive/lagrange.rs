//! Lagrange's method: energies from the forward kinematics, then differentiation.
//!
//! Link velocities come from differentiating the base-frame positions and rotations
//! (omega from R^T dR/dt), not from a recursion, so that this derivation is independent of
//! the recursive Newton-Euler one it is checked against.

use super::{Arm, DerivedTerms};
use crate::expr::vec3::{Vec3, add, dot, mat_t_mul, mat_vec};
use crate::expr::{Expr, Var};
use crate::rational::Rat;

/// Derives M, V, g and the energies by Lagrange's equations.
pub fn derive(arm: &Arm) -> DerivedTerms {
    let n = arm.dof();
    let sym = &arm.symbols;
    let half = Rat::new(1, 2).expect("nonzero");
    let chain = arm.chain();
    let mut kinetic = Expr::zero();
    let mut potential = Expr::zero();
    for (i, (rot, origin)) in chain.iter().enumerate() {
        let link = &arm.joints[i];
        let com = add(origin, &mat_vec(rot, &link.com));
        if !link.mass.is_zero() {
            let v: Vec3 = com.clone().map(|x| sym.time_derivative(&x));
            kinetic.add_scaled(&link.mass.mul(&dot(&v, &v)), &half);
            potential -= &link.mass.mul(&dot(&arm.gravity, &com));
        }
        if link.inertia.iter().flatten().any(|e| !e.is_zero()) {
            // Body angular velocity: skew(omega) = R^T dR/dt.
            let rdot = rot.clone().map(|row| row.map(|x| sym.time_derivative(&x)));
            let s = mat_t_mul(rot, &rdot);
            let omega: Vec3 = [s[2][1].clone(), s[0][2].clone(), s[1][0].clone()];
            kinetic.add_scaled(&dot(&omega, &mat_vec(&link.inertia, &omega)), &half);
        }
    }
    let qd = |i: usize| Var::Qd(i as u16);
    let dt_dqd: Vec<Expr> = (0..n).map(|i| kinetic.diff_var(qd(i))).collect();
    let mass_matrix: Vec<Vec<Expr>> = (0..n)
        .map(|i| (0..n).map(|j| dt_dqd[i].diff_var(qd(j))).collect())
        .collect();
    // d/dt (dT/dqd_i) = sum_j M_ij qdd_j + sum_k d(dT/dqd_i)/dq_k qd_k, so
    // V_i = sum_k d(dT/dqd_i)/dq_k qd_k - dT/dq_i.
    let other_effects = (0..n)
        .map(|i| &sym.time_derivative(&dt_dqd[i]) - &sym.diff_q(&kinetic, i))
        .collect();
    let gravity = (0..n).map(|i| sym.diff_q(&potential, i)).collect();
    DerivedTerms {
        mass_matrix,
        other_effects,
        gravity,
        kinetic_energy: kinetic,
        potential_energy: potential,
    }
}

//! The recursive Newton-Euler algorithm, run symbolically.
//!
//! Outward: angular velocity and acceleration and the linear acceleration of each frame
//! origin, in the link's own frame (the expressions stay small there). Inward: forces and
//! moments, projected on each joint axis. M is built column by column (qd = 0, qdd = e_j,
//! no gravity), V with qdd = 0 and no gravity, g at rest with the base accelerated against
//! gravity.

use super::{Arm, DerivedTerms};
use crate::expr::vec3::{Vec3, add, cross, dot, mat_t_vec, mat_vec, scale, zero3};
use crate::expr::{Expr, Var};
use crate::model::JointKind;

/// Joint torques for the given joint velocities, accelerations and base acceleration.
pub fn rnea(arm: &Arm, qd: &[Expr], qdd: &[Expr], base_acc: &Vec3) -> Vec<Expr> {
    let n = arm.dof();
    let sym = &arm.symbols;
    let (mut w, mut dw, mut acc) = (zero3(), zero3(), base_acc.clone());
    let mut force = Vec::with_capacity(n);
    let mut moment = Vec::with_capacity(n);
    for i in 0..n {
        let (link, frame) = (&arm.joints[i], &arm.frames[i]);
        let u = &frame.axis;
        let p = &frame.pos;
        // Motion of the frame origin relative to frame i-1, through the joint variable.
        let dp = p.clone().map(|x| sym.diff_q(&x, i));
        let ddp = dp.clone().map(|x| sym.diff_q(&x, i));
        let p_rel_vel = scale(&qd[i], &dp);
        let p_rel_acc = add(&scale(&qd[i].mul(&qd[i]), &ddp), &scale(&qdd[i], &dp));
        let (w_new, dw_new) = match link.kind {
            JointKind::Revolute => (
                add(&w, &scale(&qd[i], u)),
                add(&add(&dw, &scale(&qdd[i], u)), &cross(&w, &scale(&qd[i], u))),
            ),
            JointKind::Prismatic => (w.clone(), dw.clone()),
        };
        let two = Expr::int(2);
        let a_origin = add(
            &add(&add(&acc, &cross(&dw, p)), &cross(&w, &cross(&w, p))),
            &add(&scale(&two, &cross(&w, &p_rel_vel)), &p_rel_acc),
        );
        w = mat_t_vec(&frame.rot, &w_new);
        dw = mat_t_vec(&frame.rot, &dw_new);
        acc = mat_t_vec(&frame.rot, &a_origin);
        let c = &link.com;
        let a_com = add(&add(&acc, &cross(&dw, c)), &cross(&w, &cross(&w, c)));
        force.push(scale(&link.mass, &a_com));
        let iw = mat_vec(&link.inertia, &w);
        moment.push(add(&mat_vec(&link.inertia, &dw), &cross(&w, &iw)));
    }
    let mut tau = vec![Expr::zero(); n];
    let (mut f_next, mut n_next) = (zero3(), zero3());
    for i in (0..n).rev() {
        let link = &arm.joints[i];
        // Force and moment (about the origin of frame i) on link i from link i-1.
        let (f_child, n_child) = match arm.frames.get(i + 1) {
            Some(next) => (
                mat_vec(&next.rot, &f_next),
                add(
                    &mat_vec(&next.rot, &n_next),
                    &cross(&next.pos, &mat_vec(&next.rot, &f_next)),
                ),
            ),
            None => (zero3(), zero3()),
        };
        let f_i = add(&force[i], &f_child);
        let n_i = add(&add(&moment[i], &n_child), &cross(&link.com, &force[i]));
        let frame = &arm.frames[i];
        let axis = mat_t_vec(&frame.rot, &frame.axis);
        tau[i] = match link.kind {
            JointKind::Revolute => {
                // Moment about a point of the joint axis: the origin of frame i-1
                // (standard DH) or of frame i (modified DH, where frame.axis_offset = 0).
                let r = mat_t_vec(&frame.rot, &frame.axis_offset);
                dot(&add(&n_i, &cross(&r, &f_i)), &axis)
            }
            JointKind::Prismatic => dot(&f_i, &axis),
        };
        f_next = f_i;
        n_next = n_i;
    }
    tau
}

/// M(q) column by column: qd = 0, qdd = e_j, no gravity.
pub fn mass_matrix(arm: &Arm) -> Vec<Vec<Expr>> {
    let n = arm.dof();
    let zeros = vec![Expr::zero(); n];
    let columns: Vec<Vec<Expr>> = (0..n)
        .map(|j| {
            let mut e = zeros.clone();
            e[j] = Expr::int(1);
            rnea(arm, &zeros, &e, &zero3())
        })
        .collect();
    (0..n)
        .map(|i| (0..n).map(|j| columns[j][i].clone()).collect())
        .collect()
}

/// V(q, qd): qdd = 0, no gravity.
pub fn other_effects(arm: &Arm) -> Vec<Expr> {
    let n = arm.dof();
    let qd: Vec<Expr> = (0..n).map(|i| Expr::var(Var::Qd(i as u16))).collect();
    rnea(arm, &qd, &vec![Expr::zero(); n], &zero3())
}

/// g(q): at rest, the base accelerated upwards against gravity.
pub fn gravity(arm: &Arm) -> Vec<Expr> {
    let zeros = vec![Expr::zero(); arm.dof()];
    let up = arm.gravity.clone().map(|g| -&g);
    rnea(arm, &zeros, &zeros, &up)
}

/// M, V, g all by recursive Newton-Euler; energies from M and the link positions.
pub fn derive(arm: &Arm) -> DerivedTerms {
    let mass_matrix = mass_matrix(arm);
    let kinetic_energy = super::kinetic_from_mass_matrix(&mass_matrix);
    DerivedTerms {
        other_effects: other_effects(arm),
        gravity: gravity(arm),
        kinetic_energy,
        potential_energy: arm.potential_energy(),
        mass_matrix,
    }
}

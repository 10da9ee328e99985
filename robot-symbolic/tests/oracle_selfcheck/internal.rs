//! The oracle's internal consistency: its independent algorithms agreeing with each other
//! and with mechanical identities at one state.

use super::*;

/// Checks between the oracle's own algorithms at one state; returns the error ratios.
pub(crate) fn internal_checks(worst: &mut Worst, arm: &NumArm, seed: u64, text: &str) {
    let n = arm.dof();
    let (q, qd, qdd) = random_state(seed, n);
    let m = arm.mass_matrix(&q);
    let scale_m = m.iter().map(|r| max_abs(r)).fold(0.0, f64::max);
    let ctx = || format!("seed {seed}, q = {q:?}, qd = {qd:?}\n{text}");

    // M: symmetric, positive definite, equal to the base-frame formula and to RNEA columns.
    for i in 0..n {
        for j in 0..n {
            assert_eq!(m[i][j], m[j][i]);
        }
    }
    assert!(cholesky_ok(&m), "M not positive definite: {}", ctx());
    let e = rel_err_mat(&m, &arm.mass_matrix_world(&q), 0.0);
    worst.see("CRBA vs base-frame M", e);
    assert!(e < 1e-12, "CRBA vs base-frame M: {e:e}: {}", ctx());
    let no_gravity = arm.with_gravity([0.0; 3]);
    let zero = vec![0.0; n];
    for j in 0..n {
        let mut unit = zero.clone();
        unit[j] = 1.0;
        let col = no_gravity.rnea(&q, &zero, &unit);
        let want: Vec<f64> = (0..n).map(|i| m[i][j]).collect();
        let e = rel_err(&col, &want, scale_m);
        worst.see("CRBA vs RNEA columns", e);
        assert!(e < 1e-12, "CRBA vs RNEA column {j}: {e:e}: {}", ctx());
    }

    // T from link velocities = 1/2 qd^T M qd.
    let t = arm.kinetic_energy(&q, &qd);
    let t_m = 0.5
        * qd.iter()
            .zip(mat_vec(&m, &qd))
            .map(|(a, b)| a * b)
            .sum::<f64>();
    let e = (t - t_m).abs() / t_m.abs().max(f64::MIN_POSITIVE);
    worst.see("T vs 1/2 qd'M qd", e);
    assert!(e < 1e-12, "T {t} vs 1/2 qd'M qd {t_m}: {}", ctx());

    // V = C qd (C from the exact dM/dq, V from RNEA).
    let c = arm.coriolis_matrix(&q, &qd);
    let v = arm.other_effects(&q, &qd);
    let cqd = mat_vec(&c, &qd);
    let v_scale = scale_m * max_abs(&qd).powi(2);
    let e = rel_err(&cqd, &v, v_scale);
    worst.see("C qd vs RNEA V", e);
    assert!(e < 1e-12, "C qd vs V: {e:e}: {}", ctx());

    // ABA inverts RNEA (with friction), and agrees with solving M qdd = tau - V - F - g.
    let tau = arm.inverse_dynamics(&q, &qd, &qdd);
    let back = arm.forward_dynamics(&q, &qd, &tau);
    let e = rel_err(&back, &qdd, 1.0);
    worst.see("ABA(ID(qdd)) vs qdd", e);
    assert!(e < 1e-10, "ABA(ID(qdd)) vs qdd: {e:e}: {}", ctx());
    let (tau2, _, _) = random_state(seed ^ 0xabcd, n);
    let tau2: Vec<f64> = tau2.iter().map(|t| 5.0 * t).collect();
    let g = arm.gravity(&q);
    let f = arm.friction(&qd);
    let rhs: Vec<f64> = (0..n).map(|i| tau2[i] - v[i] - f[i] - g[i]).collect();
    let qdd_solve = solve(&m, &rhs);
    let qdd_aba = arm.forward_dynamics(&q, &qd, &tau2);
    let e = rel_err(&qdd_aba, &qdd_solve, 1.0);
    worst.see("ABA vs CRBA solve", e);
    assert!(e < 1e-10, "ABA vs CRBA solve: {e:e}: {}", ctx());

    // Exact dM/dq_k vs finite differences of the CRBA M, and dM/dt - 2C skew-symmetric.
    let h = 1e-2;
    let partials = arm.mass_matrix_partials(&q);
    let k = (seed as usize) % n;
    let fd_k = derivative(
        |s| {
            let mut qs = q.clone();
            qs[k] += s;
            arm.mass_matrix(&qs).concat()
        },
        h,
    );
    let e = rel_err(&partials[k].concat(), &fd_k, scale_m);
    worst.see("dM/dq_k vs FD", e);
    assert!(e < 1e-8, "dM/dq_{k} vs FD: {e:e}: {}", ctx());
    let mdot_fd = derivative(
        |s| {
            let qs: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + s * b).collect();
            arm.mass_matrix(&qs).concat()
        },
        h,
    );
    let mdot = arm.mass_matrix_dot(&q, &qd).concat();
    let mdot_scale = scale_m * max_abs(&qd);
    let e = rel_err(&mdot, &mdot_fd, mdot_scale);
    worst.see("dM/dt exact vs FD", e);
    assert!(e < 1e-8, "dM/dt exact vs FD: {e:e}: {}", ctx());
    let mut skew_fd = 0.0f64;
    let mut skew_exact = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            let nij = mdot_fd[i * n + j] - 2.0 * c[i][j];
            let nji = mdot_fd[j * n + i] - 2.0 * c[j][i];
            skew_fd = skew_fd.max((nij + nji).abs());
            let nij = mdot[i * n + j] - 2.0 * c[i][j];
            let nji = mdot[j * n + i] - 2.0 * c[j][i];
            skew_exact = skew_exact.max((nij + nji).abs());
        }
    }
    worst.see("Mdot(FD) - 2C skew", skew_fd / mdot_scale);
    worst.see("Mdot(exact) - 2C skew", skew_exact / mdot_scale);
    assert!(skew_fd < 1e-8 * mdot_scale, "Mdot - 2C: {}", ctx());
    assert!(skew_exact < 1e-12 * mdot_scale, "Mdot - 2C: {}", ctx());

    // g = dP/dq.
    let dp: Vec<f64> = (0..n)
        .map(|k| {
            derivative(
                |s| {
                    let mut qs = q.clone();
                    qs[k] += s;
                    vec![arm.potential_energy(&qs)]
                },
                h,
            )[0]
        })
        .collect();
    let g_scale: f64 = arm.joints.iter().map(|j| j.mass).sum::<f64>()
        * max_abs(&arm.gravity)
        * arm
            .joint_positions(&q)
            .iter()
            .map(|p| max_abs(p))
            .fold(1.0, f64::max);
    let e = rel_err(&g, &dp, g_scale);
    worst.see("g vs dP/dq (FD)", e);
    assert!(e < 1e-8, "g vs dP/dq: {e:e}: {}", ctx());

    // Power balance along q(t) = q + t qd + t^2/2 qdd: d(T + P)/dt = qd . (tau - F).
    let rate = derivative(
        |s| {
            let qs: Vec<f64> = (0..n)
                .map(|i| q[i] + s * qd[i] + 0.5 * s * s * qdd[i])
                .collect();
            let qds: Vec<f64> = (0..n).map(|i| qd[i] + s * qdd[i]).collect();
            vec![arm.kinetic_energy(&qs, &qds) + arm.potential_energy(&qs)]
        },
        h,
    )[0];
    let power: f64 = (0..n).map(|i| qd[i] * (tau[i] - f[i])).sum();
    let power_scale: f64 = (0..n).map(|i| (qd[i] * (tau[i] - f[i])).abs()).sum();
    let e = (rate - power).abs() / power_scale.max(1.0);
    worst.see("d(T+P)/dt vs qd.(tau-F)", e);
    assert!(e < 1e-8, "power balance: {rate} vs {power}: {}", ctx());

    // Kinematics: the end-effector pose is frame N, its rotation orthonormal.
    let (rot, pos) = arm.end_effector_pose(&q);
    assert_eq!(pos, *arm.joint_positions(&q).last().unwrap());
    for i in 0..3 {
        for j in 0..3 {
            let d: f64 = (0..3).map(|k| rot[k][i] * rot[k][j]).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((d - want).abs() < 1e-12);
        }
    }
}

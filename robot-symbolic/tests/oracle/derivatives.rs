//! Base-coordinate quantities and the exact partial derivatives of M, from which the
//! Christoffel symbols and the Coriolis matrix come.

use super::*;

impl NumArm {
    /// Base-frame motion subspaces S_i and link inertias I_i (about the base origin, base
    /// coordinates).
    pub fn world_subspaces_and_inertias(&self, q: &[f64]) -> (Vec<V6>, Vec<M6>) {
        let kin = self.kinematics(q);
        let mut x_from_base = Xform::IDENTITY;
        let mut subspaces = Vec::with_capacity(self.dof());
        let mut inertias = Vec::with_capacity(self.dof());
        for (i, (x, s)) in kin.iter().enumerate() {
            x_from_base = x.after(&x_from_base);
            subspaces.push(x_from_base.inv_motion(s));
            inertias.push(inertia_to_parent(&x_from_base, &self.link_inertia(i)));
        }
        (subspaces, inertias)
    }

    /// The mass matrix in base coordinates, M_ij = S_i^T Ic_max(i,j) S_j with the composite
    /// inertias Ic_k = sum_{l >= k} I_l (a second, independent way to get M).
    pub fn mass_matrix_world(&self, q: &[f64]) -> Vec<Vec<f64>> {
        let n = self.dof();
        let (s, ic) = self.world_composites(q);
        let mut m = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in 0..n {
                m[i][j] = dot6(&s[i], &mat6_vec(&ic[i.max(j)], &s[j]));
            }
        }
        m
    }

    fn world_composites(&self, q: &[f64]) -> (Vec<V6>, Vec<M6>) {
        let (s, inertias) = self.world_subspaces_and_inertias(q);
        let n = self.dof();
        let mut ic = inertias;
        for k in (0..n.saturating_sub(1)).rev() {
            ic[k] = add_mat6(&ic[k], &ic[k + 1]);
        }
        (s, ic)
    }

    /// The exact partial derivatives of the mass matrix: `d[k][i][j]` = dM_ij/dq_k.
    ///
    /// In base coordinates M_ij = S_i^T Ic_max(i,j) S_j. Moving joint k with unit rate moves
    /// links k..N rigidly with the twist S_k, so dS_i/dq_k = S_k x S_i for k <= i (zero for
    /// k > i) and dI_l/dq_k = S_k x* I_l - I_l S_k x for k <= l; hence, with
    /// c = max(i, j) and p = max(c, k),
    ///
    /// dM_ij/dq_k = [k <= i] (S_k x S_i)^T Ic_c S_j + [k <= j] S_i^T Ic_c (S_k x S_j)
    ///            - (S_k x S_i)^T Ic_p S_j - S_i^T Ic_p (S_k x S_j)
    ///
    /// (using (S_k x*)^T = -(S_k x)). For k <= min(i, j) the terms cancel.
    pub fn mass_matrix_partials(&self, q: &[f64]) -> Vec<Vec<Vec<f64>>> {
        let n = self.dof();
        let (s, ic) = self.world_composites(q);
        // cr[k][i] = S_k x S_i.
        let cr: Vec<Vec<V6>> = (0..n)
            .map(|k| (0..n).map(|i| crm(&s[k], &s[i])).collect())
            .collect();
        let mut d = vec![vec![vec![0.0; n]; n]; n];
        for k in 0..n {
            for i in 0..n {
                for j in i..n {
                    let c = i.max(j);
                    let p = c.max(k);
                    let mut val = 0.0;
                    if k <= i {
                        val += dot6(&cr[k][i], &mat6_vec(&ic[c], &s[j]));
                    }
                    if k <= j {
                        val += dot6(&s[i], &mat6_vec(&ic[c], &cr[k][j]));
                    }
                    val -= dot6(&cr[k][i], &mat6_vec(&ic[p], &s[j]));
                    val -= dot6(&s[i], &mat6_vec(&ic[p], &cr[k][j]));
                    d[k][i][j] = val;
                    d[k][j][i] = val;
                }
            }
        }
        d
    }

    /// dM/dt = sum_k dM/dq_k qd_k, exact.
    pub fn mass_matrix_dot(&self, q: &[f64], qd: &[f64]) -> Vec<Vec<f64>> {
        self.check_len("qd", qd);
        let n = self.dof();
        let d = self.mass_matrix_partials(q);
        let mut out = vec![vec![0.0; n]; n];
        for k in 0..n {
            for i in 0..n {
                for j in 0..n {
                    out[i][j] += d[k][i][j] * qd[k];
                }
            }
        }
        out
    }

    /// The Christoffel symbols of the first kind, `gamma[i][j][k]` =
    /// 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i), exact.
    pub fn christoffel(&self, q: &[f64]) -> Vec<Vec<Vec<f64>>> {
        let n = self.dof();
        let d = self.mass_matrix_partials(q);
        let mut g = vec![vec![vec![0.0; n]; n]; n];
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    g[i][j][k] = 0.5 * (d[k][i][j] + d[j][i][k] - d[i][j][k]);
                }
            }
        }
        g
    }

    /// The Christoffel Coriolis matrix C_ij = sum_k gamma_ijk qd_k, from the exact partial
    /// derivatives of M (not by finite differences).
    pub fn coriolis_matrix(&self, q: &[f64], qd: &[f64]) -> Vec<Vec<f64>> {
        self.check_len("qd", qd);
        let n = self.dof();
        let g = self.christoffel(q);
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| (0..n).map(|k| g[i][j][k] * qd[k]).sum())
                    .collect()
            })
            .collect()
    }
}

//! [`Dynamics`] and [`Kinematics`] of a [`RuntimeModel`]: each function one program, its
//! outputs read into the fixed-size types (a padded arm's extra joints filled in).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use robot_runtime::{BatchDynamics, Dynamics, DynamicsError, Kinematics, Terms};

use crate::RuntimeModel;

impl<const N: usize> RuntimeModel<N> {
    /// The joints in use of a state vector.
    #[inline]
    fn used<'v>(&self, v: &'v SVector<f64, N>) -> &'v [f64] {
        &v.as_slice()[..self.dof]
    }

    /// An `n x n` row-major output in an `N x N` matrix, `pad` on the padded diagonal.
    #[inline]
    fn matrix(&self, o: &[f64], pad: f64) -> SMatrix<f64, N, N> {
        let n = self.dof;
        SMatrix::from_fn(|i, j| match (i < n && j < n, i == j) {
            (true, _) => o[i * n + j],
            (false, true) => pad,
            (false, false) => 0.0,
        })
    }

    /// An `n`-vector output in an `N`-vector, `pad` (e.g. the input) beyond.
    #[inline]
    fn vector(&self, o: &[f64], pad: &SVector<f64, N>) -> SVector<f64, N> {
        let n = self.dof;
        SVector::from_fn(|i, _| if i < n { o[i] } else { pad[i] })
    }
}

impl<const N: usize> Dynamics<N> for RuntimeModel<N> {
    fn model_name(&self) -> &str {
        &self.name
    }

    fn dof(&self) -> usize {
        self.dof
    }

    fn joint_names(&self) -> [&str; N] {
        std::array::from_fn(|i| self.joint_names.get(i).map_or("pad", String::as_str))
    }

    fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let z = [0.0; N];
        let n = self.dof;
        self.kernels
            .mass_matrix
            .eval::<N, _>(self.used(q), &z[..n], &[], |o| self.matrix(o, 1.0))
    }

    fn other_effects(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let z = SVector::zeros();
        self.kernels
            .other_effects
            .eval::<N, _>(self.used(q), self.used(qd), &[], |o| self.vector(o, &z))
    }

    fn coriolis_matrix(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.kernels
            .coriolis_matrix
            .eval::<N, _>(self.used(q), self.used(qd), &[], |o| self.matrix(o, 0.0))
    }

    fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let z = SVector::zeros();
        self.kernels
            .gravity
            .eval::<N, _>(self.used(q), self.used(&z), &[], |o| self.vector(o, &z))
    }

    fn friction_coefficients(&self) -> (SVector<f64, N>, SVector<f64, N>) {
        self.coefficients
    }

    fn friction(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let z = SVector::zeros();
        self.kernels
            .friction
            .eval::<N, _>(self.used(&z), self.used(qd), &[], |o| self.vector(o, &z))
    }

    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        let pads: f64 = qd.iter().skip(self.dof).map(|v| 0.5 * v * v).sum();
        self.kernels
            .kinetic_energy
            .eval::<N, _>(self.used(q), self.used(qd), &[], |o| o[0])
            + pads
    }

    fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        let z = SVector::zeros();
        self.kernels
            .potential_energy
            .eval::<N, _>(self.used(q), self.used(&z), &[], |o| o[0])
    }

    fn joint_positions(&self, q: &SVector<f64, N>) -> [Vector3<f64>; N] {
        let z = SVector::zeros();
        let n = self.dof;
        self.kernels
            .joint_positions
            .eval::<N, _>(self.used(q), self.used(&z), &[], |o| {
                // Padded joints sit at the end effector: nothing more is drawn.
                std::array::from_fn(|i| {
                    let k = 3 * i.min(n - 1);
                    Vector3::new(o[k], o[k + 1], o[k + 2])
                })
            })
    }

    fn inverse_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.kernels.inverse_dynamics.eval::<N, _>(
            self.used(q),
            self.used(qd),
            self.used(qdd),
            |o| self.vector(o, qdd),
        )
    }

    fn forward_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, DynamicsError> {
        let n = self.dof;
        let (qdd, pivots, diag) = self.kernels.forward_dynamics.eval::<N, _>(
            self.used(q),
            self.used(qd),
            self.used(tau),
            |o| {
                (
                    self.vector(o, tau),
                    std::array::from_fn(|i| if i < n { o[n + i] } else { 1.0 }),
                    std::array::from_fn(|i| if i < n { o[2 * n + i] } else { 1.0 }),
                )
            },
        );
        robot_runtime::forward::checked_accelerations(self, (q, qd, tau), qdd, pivots, diag)
    }

    fn terms(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> Terms<N> {
        let z = SVector::zeros();
        let n = self.dof;
        self.kernels
            .terms
            .eval::<N, _>(self.used(q), self.used(qd), &[], |o| {
                let nn = n * n;
                Terms {
                    mass_matrix: self.matrix(o, 1.0),
                    other_effects: self.vector(&o[nn..], &z),
                    gravity: self.vector(&o[nn + n..], &z),
                    friction: self.vector(&o[nn + 2 * n..], &z),
                }
            })
    }
}

/// Lane by lane through the scalar forward dynamics (machine code or tape): a run-time
/// model's programs are not compiled over lanes (yet), so batching gains nothing here, but
/// the batched API and `robot_runtime::sweep::rk4_final_states` take run-time models too.
impl<const N: usize> BatchDynamics<N> for RuntimeModel<N> {}

impl<const N: usize> Kinematics<N> for RuntimeModel<N> {
    fn link_poses(&self, q: &SVector<f64, N>) -> [(Matrix3<f64>, Vector3<f64>); N] {
        let z = SVector::zeros();
        let n = self.dof;
        self.kernels
            .link_poses
            .eval::<N, _>(self.used(q), self.used(&z), &[], |o| {
                // Padded joints share the end effector's frame.
                std::array::from_fn(|i| {
                    let p = &o[12 * i.min(n - 1)..];
                    (
                        Matrix3::from_row_slice(&p[..9]),
                        Vector3::new(p[9], p[10], p[11]),
                    )
                })
            })
    }

    fn end_effector_pose(&self, q: &SVector<f64, N>) -> (Matrix3<f64>, Vector3<f64>) {
        let z = SVector::zeros();
        self.kernels
            .end_effector_pose
            .eval::<N, _>(self.used(q), self.used(&z), &[], |o| {
                (
                    Matrix3::from_row_slice(&o[..9]),
                    Vector3::new(o[9], o[10], o[11]),
                )
            })
    }

    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, 6, N> {
        let z = SVector::zeros();
        let n = self.dof;
        self.kernels
            .jacobian
            .eval::<N, _>(self.used(q), self.used(&z), &[], |o| {
                SMatrix::from_fn(|r, c| if c < n { o[r * n + c] } else { 0.0 })
            })
    }

    fn jacobian_dot_qd(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, 6> {
        self.kernels
            .jacobian_dot_qd
            .eval::<N, _>(self.used(q), self.used(qd), &[], |o| {
                SVector::from_fn(|i, _| o[i])
            })
    }
}

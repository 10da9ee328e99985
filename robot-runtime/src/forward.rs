//! Forward dynamics: the joint accelerations an arm answers a torque with,
//!
//! ```text
//! qdd = M(q)^-1 (tau - (V(q, qd) + F(qd) + g(q)))
//! ```
//!
//! solved with a Cholesky factorization of M (never an explicit inverse): it is cheaper,
//! more accurate, and it doubles as the check that M is positive definite. A mass matrix
//! that is not (a massless chain, a wrong inertia in a model file) is reported as an error
//! instead of turning into NaN accelerations.

use nalgebra::{Cholesky, SMatrix, SVector};
use thiserror::Error;

use crate::dynamics::{Dynamics, Terms};

/// Which friction law the simulation applies.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum FrictionModel {
    /// The model's own [`Dynamics::friction`]: `b qd + c sign(qd)` with `sign(0) = 0`, as in
    /// the lecture. The default.
    #[default]
    Exact,
    /// `b qd + c tanh(qd / velocity_scale)` with the model's coefficients
    /// ([`Dynamics::friction_coefficients`]): a continuous Coulomb law that removes the
    /// chattering of explicit schemes near rest, at the price of a slow creep under load.
    Smooth {
        /// Joint speed (rad/s or m/s) over which the Coulomb torque ramps up; must be > 0.
        velocity_scale: f64,
    },
}

impl FrictionModel {
    /// Friction torques of `arm` at joint velocities `qd` under this law.
    #[inline]
    pub fn friction<const N: usize, D: Dynamics<N> + ?Sized>(
        &self,
        arm: &D,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        match *self {
            FrictionModel::Exact => arm.friction(qd),
            FrictionModel::Smooth { velocity_scale } => smooth_friction(arm, qd, velocity_scale),
        }
    }
}

#[inline]
fn smooth_friction<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    qd: &SVector<f64, N>,
    velocity_scale: f64,
) -> SVector<f64, N> {
    let (b, c) = arm.friction_coefficients();
    SVector::from_fn(|i, _| b[i] * qd[i] + c[i] * (qd[i] / velocity_scale).tanh())
}

/// Why forward dynamics has no answer.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum DynamicsError {
    /// Cholesky failed (or a pivot is at rounding level): M(q) is singular or indefinite.
    #[error(
        "the mass matrix M(q) is not positive definite at q = {q:?}: the model has a massless \
         (or inertia-free) chain of links, or a wrong mass or inertia; forward dynamics is undefined"
    )]
    NotPositiveDefinite {
        /// The joint positions where it happened.
        q: Vec<f64>,
    },
    /// M(q) differs from its transpose beyond rounding: a bad model.
    #[error(
        "the mass matrix M(q) is not symmetric at q = {q:?} (M[{row}][{col}] = {upper}, \
         M[{col}][{row}] = {lower}): the model is wrong"
    )]
    NotSymmetric {
        /// The joint positions where it happened.
        q: Vec<f64>,
        /// Row of the upper entry (0-based).
        row: usize,
        /// Column of the upper entry (0-based).
        col: usize,
        /// `M[row][col]`.
        upper: f64,
        /// `M[col][row]`.
        lower: f64,
    },
    /// An input or an intermediate quantity is NaN or infinite.
    #[error("non-finite {what} in forward dynamics: {values:?}")]
    NonFinite {
        /// Which quantity: "joint positions q", "torques tau", "accelerations qdd", ...
        what: &'static str,
        /// Its values.
        values: Vec<f64>,
    },
}

fn check_finite<const R: usize, const C: usize>(
    what: &'static str,
    m: &SMatrix<f64, R, C>,
) -> Result<(), DynamicsError> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(DynamicsError::NonFinite {
            what,
            values: m.iter().copied().collect(),
        })
    }
}

/// Joint accelerations `qdd = M^-1 (tau - (V + F + g))` with the model's own friction.
///
/// Errors (never NaN): non-finite `q`, `qd`, `tau` or model output, and a mass matrix that
/// is not symmetric positive definite.
#[inline]
pub fn forward_dynamics<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
) -> Result<SVector<f64, N>, DynamicsError> {
    forward_dynamics_with(arm, q, qd, tau, FrictionModel::Exact)
}

/// [`forward_dynamics`] under a chosen [`FrictionModel`].
#[inline]
pub fn forward_dynamics_with<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    friction: FrictionModel,
) -> Result<SVector<f64, N>, DynamicsError> {
    check_finite("joint positions q", q)?;
    check_finite("joint velocities qd", qd)?;
    check_finite("torques tau", tau)?;
    let mut terms = arm.terms(q, qd);
    if let FrictionModel::Smooth { velocity_scale } = friction {
        terms.friction = smooth_friction(arm, qd, velocity_scale);
    }
    solve_accelerations(&terms, q, tau)
}

/// The accelerations for already evaluated terms: `M^-1 (tau - (V + F + g))` by Cholesky.
///
/// `q` is only used in error messages. Checks that M is finite, symmetric (relative
/// tolerance 1e-10) and positive definite: a pivot below `N * eps * max(M_ii)` counts as
/// singular, since at that level it is rounding noise, not inertia.
pub fn solve_accelerations<const N: usize>(
    terms: &Terms<N>,
    q: &SVector<f64, N>,
    tau: &SVector<f64, N>,
) -> Result<SVector<f64, N>, DynamicsError> {
    let m = terms.mass_matrix;
    check_finite("mass matrix M", &m)?;
    // Same association as the script: tau - (V + F + g).
    let rhs = tau - (terms.other_effects + terms.friction + terms.gravity);
    check_finite("bias torques V + F + g", &rhs)?;

    let scale = m.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
    for row in 0..N {
        for col in row + 1..N {
            let (upper, lower) = (m[(row, col)], m[(col, row)]);
            if (upper - lower).abs() > 1e-10 * scale {
                return Err(DynamicsError::NotSymmetric {
                    q: q.iter().copied().collect(),
                    row,
                    col,
                    upper,
                    lower,
                });
            }
        }
    }

    let not_pd = || DynamicsError::NotPositiveDefinite {
        q: q.iter().copied().collect(),
    };
    let chol = Cholesky::new(m).ok_or_else(not_pd)?;
    let max_diag = (0..N).fold(0.0_f64, |acc, i| acc.max(m[(i, i)]));
    let min_pivot = (0..N).fold(f64::INFINITY, |acc, i| {
        let l = chol.l_dirty()[(i, i)];
        acc.min(l * l)
    });
    if min_pivot <= N as f64 * f64::EPSILON * max_diag {
        return Err(not_pd());
    }

    let qdd = chol.solve(&rhs);
    check_finite("accelerations qdd", &qdd)?;
    Ok(qdd)
}

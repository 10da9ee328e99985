//! Forward dynamics and RK4 steps of `L` states at once: [`BatchDynamics`].
//!
//! A state grid (a parameter study, a sweep of initial states, a sampling-based planner's
//! rollouts) evaluates the same equations at many states. The macro generates each arm's
//! forward dynamics over [`Lanes<L>`] as well as over f64: the same program, so lane `k`
//! equals the scalar [`Dynamics::forward_dynamics`] at state `k` bit for bit, while the
//! CPU computes several lanes per instruction and has `L` independent chains to overlap.
//! Any other [`Dynamics`] gets the trait's default, a loop over the lanes.

use thiserror::Error;

use crate::dynamics::Dynamics;
use crate::forward::DynamicsError;
use crate::lanes::{Lanes, lane};

/// Forward dynamics failed at one lane.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("lane {lane}: {error}")]
pub struct LaneError {
    /// The lane (0-based) whose state failed; the first one if several did.
    pub lane: usize,
    /// What the scalar forward dynamics says at that lane's state.
    pub error: DynamicsError,
}

/// `N` joints' values at `L` states: `x[i][k]` is joint `i` at state `k`.
pub type Batch<const N: usize, const L: usize> = [Lanes<L>; N];

/// Forward dynamics over `L` states at once (see the [module docs](self)).
pub trait BatchDynamics<const N: usize>: Dynamics<N> {
    /// The accelerations at `L` states, lane `k` equal to
    /// `self.forward_dynamics(q_k, qd_k, tau_k)` (bit for bit for a generated arm); the
    /// first lane that fails gives the error the scalar call gives there.
    fn forward_dynamics_lanes<const L: usize>(
        &self,
        q: &Batch<N, L>,
        qd: &Batch<N, L>,
        tau: &Batch<N, L>,
    ) -> Result<Batch<N, L>, LaneError> {
        let mut qdd = [Lanes::<L>::ZERO; N];
        for k in 0..L {
            let a = self
                .forward_dynamics(&lane(q, k), &lane(qd, k), &lane(tau, k))
                .map_err(|error| LaneError { lane: k, error })?;
            for i in 0..N {
                qdd[i][k] = a[i];
            }
        }
        Ok(qdd)
    }
}

/// The check after a generated batched forward dynamics, lane by lane as
/// [`crate::forward::checked_accelerations`] does it for one state: every pivot of the
/// L D L^T solve above `N eps max(M_ii)` and every acceleration finite; the first lane that
/// fails is evaluated by the scalar path for its error.
#[inline]
pub fn checked_lanes<const N: usize, const L: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    (q, qd, tau): (&Batch<N, L>, &Batch<N, L>, &Batch<N, L>),
    qdd: Batch<N, L>,
    pivots: Batch<N, L>,
    diag: Batch<N, L>,
) -> Result<Batch<N, L>, LaneError> {
    let mut ok = true;
    for k in 0..L {
        let max_diag = diag.iter().fold(0.0_f64, |acc, d| acc.max(d[k]));
        let tiny = N as f64 * f64::EPSILON * max_diag;
        ok &= pivots.iter().all(|d| d[k] > tiny) && qdd.iter().all(|x| x[k].is_finite());
    }
    if ok {
        Ok(qdd)
    } else {
        Err(failed_lane(arm, q, qd, tau))
    }
}

#[cold]
fn failed_lane<const N: usize, const L: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &Batch<N, L>,
    qd: &Batch<N, L>,
    tau: &Batch<N, L>,
) -> LaneError {
    for k in 0..L {
        let (qk, qdk) = (lane(q, k), lane(qd, k));
        if let Err(error) = arm.forward_dynamics(&qk, &qdk, &lane(tau, k)) {
            return LaneError { lane: k, error };
        }
    }
    // Rounding put the scalar check on the other side of the threshold: name the first
    // lane whose own check fails.
    LaneError {
        lane: 0,
        error: DynamicsError::NotPositiveDefinite {
            q: lane(q, 0).iter().copied().collect(),
        },
    }
}

/// One classic RK4 step of `L` states, each with its torque `tau` held over the step: lane
/// `k` equals [`crate::integrate::rk4_step`] of state `k` with a constant torque and the
/// model's own friction ([`crate::FrictionModel::Exact`]): same stages, weights and
/// operation order.
#[inline]
pub fn rk4_step_lanes<const N: usize, const L: usize, D: BatchDynamics<N> + ?Sized>(
    arm: &D,
    q: &Batch<N, L>,
    qd: &Batch<N, L>,
    tau: &Batch<N, L>,
    h: f64,
) -> Result<(Batch<N, L>, Batch<N, L>), LaneError> {
    // x + y * s for arrays of lanes.
    let axpy = |x: &Batch<N, L>, y: &Batch<N, L>, s: f64| -> Batch<N, L> {
        std::array::from_fn(|i| x[i] + y[i] * s)
    };
    let a1 = arm.forward_dynamics_lanes(q, qd, tau)?;
    let half = 0.5 * h;
    let (q2, qd2) = (axpy(q, qd, half), axpy(qd, &a1, half));
    let a2 = arm.forward_dynamics_lanes(&q2, &qd2, tau)?;
    let (q3, qd3) = (axpy(q, &qd2, half), axpy(qd, &a2, half));
    let a3 = arm.forward_dynamics_lanes(&q3, &qd3, tau)?;
    let (q4, qd4) = (axpy(q, &qd3, h), axpy(qd, &a3, h));
    let a4 = arm.forward_dynamics_lanes(&q4, &qd4, tau)?;
    let sixth = h / 6.0;
    let q_new = std::array::from_fn(|i| q[i] + (qd[i] + (qd2[i] + qd3[i]) * 2.0 + qd4[i]) * sixth);
    let qd_new = std::array::from_fn(|i| qd[i] + (a1[i] + (a2[i] + a3[i]) * 2.0 + a4[i]) * sixth);
    Ok((q_new, qd_new))
}

/// `steps` RK4 steps of `L` states from `(q, qd)` under constant torques: the final states
/// (the sweep's inner loop; see [`rk4_step_lanes`]).
pub fn rk4_run_lanes<const N: usize, const L: usize, D: BatchDynamics<N> + ?Sized>(
    arm: &D,
    (mut q, mut qd): (Batch<N, L>, Batch<N, L>),
    tau: &Batch<N, L>,
    h: f64,
    steps: usize,
) -> Result<(Batch<N, L>, Batch<N, L>), LaneError> {
    for _ in 0..steps {
        (q, qd) = rk4_step_lanes(arm, &q, &qd, tau, h)?;
    }
    Ok((q, qd))
}

/// Whether the CPU has AVX2 (four f64 an instruction): the generated batched code then runs
/// its AVX2 build (same operations, same bits; std caches the answer).
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn has_avx2() -> bool {
    std::is_x86_feature_detected!("avx2")
}

//! Forward dynamics: the joint accelerations an arm answers a torque with,
//!
//! ```text
//! qdd = M(q)^-1 (tau - (V(q, qd) + F(qd) + g(q)))
//! ```
//!
//! solved with the square-root-free Cholesky factorization M = L D L^T (never an explicit
//! inverse): it is cheaper,
//! more accurate, and it doubles as the check that M is positive definite. A mass matrix
//! that is not (a massless chain, a wrong inertia in a model file) is reported as an error
//! instead of turning into NaN accelerations.

use nalgebra::{SMatrix, SVector};
use thiserror::Error;

use crate::dynamics::{Dynamics, Terms};
use crate::stops::{JointStops, StopSide};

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
    /// Stick-slip (Karnopp-style) Coulomb friction: a sliding joint (`qd != 0`) feels
    /// `b qd + c sign(qd)` as in the exact law; a joint at rest (`qd == 0` exactly) with
    /// `c > 0` *sticks*, its friction being whatever torque keeps it at rest, as long as that
    /// stays within `c`; beyond, it breaks free under `c` in the direction of the push.
    /// Several joints at rest are solved together ([`stick_slip_accelerations`]).
    ///
    /// The integrators make a joint whose velocity crosses zero land on exactly zero (the
    /// fixed-step schemes at the end of the step, rk45 at the located crossing: an event)
    /// when it would stick there, so an arm under a load below its Coulomb level stops and
    /// stays stopped instead of chattering and creeping.
    StickSlip,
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
            // Sticking joints are at rest: their friction does no work, and the sliding ones
            // feel the exact law.
            FrictionModel::Exact | FrictionModel::StickSlip => arm.friction(qd),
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

/// Joint accelerations `qdd = M^-1 (tau - (V + F + g))` with the model's own friction:
/// [`Dynamics::forward_dynamics`] (the generated program of a `#[model]` arm).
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
    arm.forward_dynamics(q, qd, tau)
}

/// [`forward_dynamics`] under a chosen [`FrictionModel`].
#[inline(always)]
pub fn forward_dynamics_with<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    friction: FrictionModel,
) -> Result<SVector<f64, N>, DynamicsError> {
    match friction {
        FrictionModel::StickSlip => {
            let none = JointStops::none();
            constrained_accelerations(arm, q, qd, tau, friction, &none).map(|(a, _)| a)
        }
        _ => unconstrained(arm, q, qd, tau, friction),
    }
}

/// Forward dynamics under a friction law with nothing held: the exact law's program (which
/// stick-slip is while no joint is at rest), or the smooth law traded in.
#[inline(always)]
fn unconstrained<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    friction: FrictionModel,
) -> Result<SVector<f64, N>, DynamicsError> {
    match friction {
        // The arm's program applies its own law; trade it for the smooth one.
        FrictionModel::Smooth { velocity_scale } => {
            let swap = arm.friction(qd) - smooth_friction(arm, qd, velocity_scale);
            arm.forward_dynamics(q, qd, &(tau + swap))
        }
        FrictionModel::Exact | FrictionModel::StickSlip => arm.forward_dynamics(q, qd, tau),
    }
}

/// [`unconstrained`] and the energies at the same state, in one call
/// ([`Dynamics::forward_dynamics_and_energies`]).
#[inline(always)]
pub(crate) fn unconstrained_and_energies<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    friction: FrictionModel,
) -> (Result<SVector<f64, N>, DynamicsError>, (f64, f64)) {
    match friction {
        FrictionModel::Smooth { velocity_scale } => {
            let swap = arm.friction(qd) - smooth_friction(arm, qd, velocity_scale);
            arm.forward_dynamics_and_energies(q, qd, &(tau + swap))
        }
        FrictionModel::Exact | FrictionModel::StickSlip => {
            arm.forward_dynamics_and_energies(q, qd, tau)
        }
    }
}

/// Forward dynamics under [`FrictionModel::StickSlip`]: the accelerations, and which joints
/// stick (are at rest with `c > 0` and held there by a friction torque within `c`).
///
/// With no joint at rest this is the exact law's [`Dynamics::forward_dynamics`]. Otherwise
/// the joints at rest start as stuck: their accelerations are zero and their friction is the
/// constraint torque that holds them, solved with the coupling through M. A stuck joint whose
/// holding torque would exceed its Coulomb level `c` (the one most over, first) is released:
/// its friction becomes `c` opposing the push, and the rest is solved again.
pub fn stick_slip_accelerations<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
) -> Result<(SVector<f64, N>, [bool; N]), DynamicsError> {
    let none = JointStops::none();
    let (qdd, holds) = constrained_accelerations(arm, q, qd, tau, FrictionModel::StickSlip, &none)?;
    Ok((qdd, holds.map(|h| h == Hold::Stuck)))
}

/// What holds a joint at rest in [`constrained_accelerations`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
    /// Nothing: the joint moves as the equations say.
    Free,
    /// Stick-slip friction: at rest with a holding torque within its Coulomb level.
    Stuck,
    /// A joint stop: resting on it, pushed into it (see [`crate::stops`]).
    Stop(StopSide),
}

/// Forward dynamics with joints held at rest: by stick-slip friction ([`FrictionModel::
/// StickSlip`], a joint at rest with `c > 0`) and by joint stops (a joint resting exactly on
/// one, at exactly zero velocity). The accelerations, and what holds each joint.
///
/// Every candidate starts held: its acceleration is zero and the torque that holds it
/// (`hold = tau - V - g - (M qdd)_i`, the joint's friction torque in `M qdd + V + F + g =
/// tau`) is solved with the coupling through M. A hold must be admissible: within `[-c, c]`
/// for friction; for a lower stop, which can only push up, at most `c` (the friction a
/// stick-slip joint also has, else 0), for an upper stop at least `-c`. The joint most
/// beyond its bound (relative to it) is released, with the Coulomb torque `c` opposing its
/// push under stick-slip, and the rest solved again, until every hold is admissible.
pub fn constrained_accelerations<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    friction: FrictionModel,
    stops: &JointStops<N>,
) -> Result<(SVector<f64, N>, [Hold; N]), DynamicsError> {
    held_accelerations(arm, (q, qd, tau), friction, stops, true)
}

/// [`constrained_accelerations`], with the stops' holds kept whatever they come to when
/// `release_stops` is false (inside an adaptive step, whose stages must agree on which
/// joints rest on a stop: a release there is an event of its own).
pub(crate) fn held_accelerations<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    (q, qd, tau): (&SVector<f64, N>, &SVector<f64, N>, &SVector<f64, N>),
    friction: FrictionModel,
    stops: &JointStops<N>,
    release_stops: bool,
) -> Result<(SVector<f64, N>, [Hold; N]), DynamicsError> {
    let (b, c) = arm.friction_coefficients();
    let stick_slip = friction == FrictionModel::StickSlip;
    let mut hold = [Hold::Free; N];
    for i in 0..N {
        hold[i] = match stops.resting(i, q[i], qd[i]) {
            Some(side) => Hold::Stop(side),
            None if stick_slip && qd[i] == 0.0 && c[i] > 0.0 => Hold::Stuck,
            None => Hold::Free,
        };
    }
    if !hold.iter().any(|h| *h != Hold::Free) {
        return unconstrained(arm, q, qd, tau, friction).map(|a| (a, hold));
    }
    let terms = arm.terms(q, qd);
    // Net torque on each joint besides friction and inertia.
    let load = tau - terms.other_effects - terms.gravity;
    // The friction law of a joint that is not held.
    let law = |i: usize| match friction {
        FrictionModel::Smooth { velocity_scale } => {
            b[i] * qd[i] + c[i] * (qd[i] / velocity_scale).tanh()
        }
        _ => b[i] * qd[i] + c[i] * crate::dynamics::sign(qd[i]),
    };
    // Direction of the Coulomb torque of a released joint at rest (stick-slip only).
    let mut push = [0.0_f64; N];
    // Stops put back after a release because the solution pushed the joint into them: they
    // stay held (each joint is released at most once and put back at most once: the loop
    // ends).
    let mut pinned = [false; N];
    loop {
        let mut held = terms;
        for i in 0..N {
            held.friction[i] = if hold[i] != Hold::Free {
                // The row becomes qdd_i = 0: the constraint takes all of the load.
                load[i]
            } else if qd[i] == 0.0 && stick_slip {
                c[i] * push[i]
            } else {
                law(i)
            };
        }
        for i in (0..N).filter(|&i| hold[i] != Hold::Free) {
            let diag = held.mass_matrix[(i, i)];
            for k in 0..N {
                held.mass_matrix[(i, k)] = 0.0;
                held.mass_matrix[(k, i)] = 0.0;
            }
            held.mass_matrix[(i, i)] = diag;
        }
        let mut qdd = solve_accelerations(&held, q, tau)?;
        for i in (0..N).filter(|&i| hold[i] != Hold::Free) {
            qdd[i] = 0.0;
        }
        // The holding torques: what the constraint must supply on the held rows.
        let inertial = terms.mass_matrix * qdd;
        let mut worst: Option<(usize, f64, f64)> = None;
        let candidate = |i: usize| match hold[i] {
            Hold::Free => false,
            Hold::Stuck => true,
            Hold::Stop(_) => release_stops && !pinned[i],
        };
        for i in (0..N).filter(|&i| candidate(i)) {
            let h = load[i] - inertial[i];
            let cap = if stick_slip { c[i] } else { 0.0 };
            // A stop lets go only of a pull beyond rounding: a hold at zero (a joint resting
            // on its stop with nothing on it) is no reason to leave and come straight back.
            let noise = 1e-10 * (load[i].abs() + inertial[i].abs());
            // How far beyond its bound the hold is, relative to the bound (an infinite
            // ratio, ordered by the torque, where the bound is 0).
            let beyond = |excess: f64| {
                if cap > 0.0 {
                    1.0 + excess / cap
                } else if excess > noise {
                    f64::INFINITY
                } else {
                    0.0
                }
            };
            let over = match hold[i] {
                Hold::Stuck => h.abs() / c[i],
                Hold::Stop(StopSide::Lower) => beyond(h - cap),
                Hold::Stop(StopSide::Upper) => beyond(-h - cap),
                Hold::Free => 0.0,
            };
            let more = |(_, o, w): (usize, f64, f64)| over > o || (over == o && h.abs() > w.abs());
            if over > 1.0 + 1e-12 && worst.is_none_or(more) {
                worst = Some((i, over, h));
            }
        }
        if let Some((i, _, h)) = worst {
            hold[i] = Hold::Free;
            push[i] = h.signum();
            continue;
        }
        // A released stop whose joint the others' release turned back into it holds again.
        let back = (0..N).find(|&i| {
            !pinned[i]
                && hold[i] == Hold::Free
                && match stops.resting(i, q[i], qd[i]) {
                    Some(StopSide::Lower) => qdd[i] < 0.0,
                    Some(StopSide::Upper) => qdd[i] > 0.0,
                    None => false,
                }
        });
        match back {
            Some(i) => {
                hold[i] = stops.resting(i, q[i], qd[i]).map_or(Hold::Free, Hold::Stop);
                pinned[i] = true;
            }
            None => return Ok((qdd, hold)),
        }
    }
}

/// Whether joint `i`, at rest, would stick at `(q, qd)` under `tau` (the stick-slip law
/// with `qd_i` set to exactly zero).
pub fn would_stick<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    i: usize,
) -> Result<bool, DynamicsError> {
    would_stick_with(arm, q, qd, tau, i, &JointStops::none())
}

/// [`would_stick`] with joint stops holding the joints that rest on them.
pub fn would_stick_with<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    i: usize,
    stops: &JointStops<N>,
) -> Result<bool, DynamicsError> {
    let mut at_rest = *qd;
    at_rest[i] = 0.0;
    constrained_accelerations(arm, q, &at_rest, tau, FrictionModel::StickSlip, stops)
        .map(|(_, hold)| hold[i] == Hold::Stuck)
}

/// The default of [`Dynamics::forward_dynamics`]: [`Dynamics::terms`], then the L D L^T
/// solve of [`solve_accelerations`].
pub fn generic_forward_dynamics<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
) -> Result<SVector<f64, N>, DynamicsError> {
    let terms = arm.terms(q, qd);
    // Non-finite inputs propagate into the result (or fail the factorisation); only then is
    // it worth finding out which input was at fault.
    solve_accelerations(&terms, q, tau).map_err(|e| {
        check_finite("joint positions q", q)
            .and(check_finite("joint velocities qd", qd))
            .and(check_finite("torques tau", tau))
            .err()
            .unwrap_or(e)
    })
}

/// The result of a generated forward-dynamics program: `qdd` when every pivot of
/// M = L D L^T is above `N eps max(M_ii)` and `qdd` is finite (the checks of
/// [`solve_accelerations`]), else the error the generic path reports.
#[inline]
pub fn checked_accelerations<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    (q, qd, tau): (&SVector<f64, N>, &SVector<f64, N>, &SVector<f64, N>),
    qdd: SVector<f64, N>,
    pivots: [f64; N],
    diag: [f64; N],
) -> Result<SVector<f64, N>, DynamicsError> {
    let max_diag = diag.iter().fold(0.0_f64, |acc, &d| acc.max(d));
    let tiny = N as f64 * f64::EPSILON * max_diag;
    if pivots.iter().all(|&d| d > tiny) && qdd.iter().all(|x| x.is_finite()) {
        Ok(qdd)
    } else {
        Err(failed_accelerations(arm, q, qd, tau))
    }
}

#[cold]
fn failed_accelerations<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
) -> DynamicsError {
    match generic_forward_dynamics(arm, q, qd, tau) {
        Err(e) => e,
        // Rounding put the generic solve on the other side of the threshold.
        Ok(_) => DynamicsError::NotPositiveDefinite {
            q: q.iter().copied().collect(),
        },
    }
}

/// The accelerations for already evaluated terms: `M^-1 (tau - (V + F + g))` by an
/// L D L^T (square-root-free Cholesky) solve.
///
/// `q` is only used in error messages. Checks that M is finite, symmetric (relative
/// tolerance 1e-10) and positive definite: a pivot below `N * eps * max(M_ii)` counts as
/// singular, since at that level it is rounding noise, not inertia.
pub fn solve_accelerations<const N: usize>(
    terms: &Terms<N>,
    q: &SVector<f64, N>,
    tau: &SVector<f64, N>,
) -> Result<SVector<f64, N>, DynamicsError> {
    let m = &terms.mass_matrix;
    let rhs = tau - (terms.other_effects + terms.friction + terms.gravity);
    // M = L D L^T (unit lower L) over fixed-size arrays, unrolled for small N: no square
    // roots and one division per joint, which matters when M itself costs a few ns (the
    // generic nalgebra Cholesky cost more than the generated M of a 2R arm). M is positive
    // definite exactly when every pivot d_j is positive; one at or below N eps max(M_ii)
    // counts as singular, and NaN fails the same test.
    let max_diag = (0..N).fold(0.0_f64, |acc, i| acc.max(m[(i, i)]));
    let tiny = N as f64 * f64::EPSILON * max_diag;
    let mut l = [[0.0_f64; N]; N];
    let mut d_of = [0.0_f64; N];
    let mut inv_d = [0.0_f64; N];
    for j in 0..N {
        // v_k = l_jk d_k
        let mut v = [0.0_f64; N];
        let mut d = m[(j, j)];
        for k in 0..j {
            v[k] = l[j][k] * d_of[k];
            d -= l[j][k] * v[k];
        }
        if d.is_nan() || d <= tiny {
            return Err(diagnose(terms, q, &rhs));
        }
        d_of[j] = d;
        inv_d[j] = 1.0 / d;
        for i in j + 1..N {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= l[i][k] * v[k];
            }
            l[i][j] = s * inv_d[j];
        }
    }
    // L z = rhs, D y = z, L^T qdd = y.
    let mut z = [0.0_f64; N];
    for i in 0..N {
        let mut s = rhs[i];
        for k in 0..i {
            s -= l[i][k] * z[k];
        }
        z[i] = s;
    }
    let mut qdd = SVector::<f64, N>::zeros();
    for i in (0..N).rev() {
        let mut s = z[i] * inv_d[i];
        for k in i + 1..N {
            s -= l[k][i] * qdd[k];
        }
        qdd[i] = s;
    }
    if !qdd.iter().all(|x| x.is_finite()) {
        return Err(diagnose(terms, q, &rhs));
    }
    // The factorisation reads the lower half only: an asymmetric M is a wrong model.
    let scale = max_diag.abs();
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
    Ok(qdd)
}

/// Why a solve failed: a non-finite term, else a mass matrix that is not positive definite.
#[cold]
fn diagnose<const N: usize>(
    terms: &Terms<N>,
    q: &SVector<f64, N>,
    rhs: &SVector<f64, N>,
) -> DynamicsError {
    check_finite("mass matrix M", &terms.mass_matrix)
        .and(check_finite("bias torques V + F + g", rhs))
        .err()
        .unwrap_or_else(|| DynamicsError::NotPositiveDefinite {
            q: q.iter().copied().collect(),
        })
}

//! Why a run failed or stopped.

use std::fmt;

use thiserror::Error;

use super::ConfigError;
use crate::forward::DynamicsError;
use crate::input::InputError;
use crate::trajectory::Trajectory;

/// Why a run stopped as blown up.
#[derive(Clone, Debug, PartialEq)]
pub enum BlowUpReason {
    /// A state component is NaN or infinite (or forward dynamics overflowed).
    NonFinite {
        /// Which quantity.
        what: &'static str,
    },
    /// A joint position beyond [`BlowUpLimits::max_abs_q`](super::BlowUpLimits::max_abs_q).
    Position {
        /// Joint number, from 1.
        joint: usize,
        /// The value.
        value: f64,
        /// The bound.
        bound: f64,
    },
    /// A joint velocity beyond [`BlowUpLimits::max_abs_qd`](super::BlowUpLimits::max_abs_qd).
    Velocity {
        /// Joint number, from 1.
        joint: usize,
        /// The value.
        value: f64,
        /// The bound.
        bound: f64,
    },
    /// The total energy beyond the energy bound.
    Energy {
        /// The total energy, J.
        energy: f64,
        /// The bound, J.
        bound: f64,
    },
}

impl fmt::Display for BlowUpReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BlowUpReason::NonFinite { what } => write!(f, "{what} became NaN or infinite"),
            BlowUpReason::Position {
                joint,
                value,
                bound,
            } => write!(f, "|q{joint}| = {:e} exceeds {bound:e}", value.abs()),
            BlowUpReason::Velocity {
                joint,
                value,
                bound,
            } => write!(f, "|qd{joint}| = {:e} exceeds {bound:e}", value.abs()),
            BlowUpReason::Energy { energy, bound } => {
                write!(f, "total energy {energy:e} J exceeds {bound:e} J")
            }
        }
    }
}

/// Why a simulation failed. Failures during a run keep the samples computed until then.
#[derive(Debug, Error)]
pub enum SimError<const N: usize> {
    /// The configuration is invalid; nothing was run.
    #[error("invalid simulation config: {0}")]
    Config(#[from] ConfigError),
    /// The torque input failed.
    #[error("torque input failed at t = {t} s (step {step}): {source}")]
    Input {
        /// Time at the start of the failing step (the input's error has the stage time).
        t: f64,
        /// Index of the step being taken (or sample being computed).
        step: usize,
        /// The input's error.
        source: InputError,
        /// The samples up to the failure.
        trajectory: Box<Trajectory<N>>,
    },
    /// Forward dynamics has no answer (mass matrix not positive definite, ...).
    #[error("forward dynamics failed at t = {t} s (step {step}): {source}")]
    Dynamics {
        /// Time at the start of the failing step.
        t: f64,
        /// Index of the step being taken (or sample being computed).
        step: usize,
        /// The cause.
        source: DynamicsError,
        /// The samples up to the failure.
        trajectory: Box<Trajectory<N>>,
    },
    /// The numerical solution diverged.
    #[error(
        "simulation blew up at t = {t} s (step {step}): {reason}; try a smaller dt or a \
         better integrator (rk4, or rk45 with error control)"
    )]
    BlowUp {
        /// Time of the first bad state.
        t: f64,
        /// Index of the step (or sample) with the first bad state.
        step: usize,
        /// What was out of bounds.
        reason: BlowUpReason,
        /// The samples before the bad state.
        trajectory: Box<Trajectory<N>>,
    },
    /// rk45 needed more than `max_steps` steps.
    #[error(
        "rk45 gave up at t = {t} s after {steps} steps (the limit, --max-steps); loosen \
         --rtol/--atol or raise --max-steps. If a joint with Coulomb friction sticks there, \
         the exact c sign(qd) law makes any adaptive step size collapse: use \
         --friction stick-slip (FrictionModel::StickSlip; or smooth, FrictionModel::Smooth), \
         or a fixed-step integrator"
    )]
    StepLimit {
        /// Time reached.
        t: f64,
        /// Steps taken.
        steps: usize,
        /// The samples so far.
        trajectory: Box<Trajectory<N>>,
    },
    /// rk45's step size fell to rounding level of t (a singularity or a discontinuity the
    /// tolerances cannot follow).
    #[error(
        "rk45 step size {h:e} s at t = {t} s is below rounding level; the problem is too \
         stiff or singular there for --rtol/--atol (with Coulomb friction, try \
         --friction stick-slip)"
    )]
    StepTooSmall {
        /// Time reached.
        t: f64,
        /// The step size.
        h: f64,
        /// The samples so far.
        trajectory: Box<Trajectory<N>>,
    },
}

impl<const N: usize> SimError<N> {
    /// The samples computed before the failure (`None` for a config error).
    pub fn trajectory(&self) -> Option<&Trajectory<N>> {
        match self {
            SimError::Config(_) => None,
            SimError::Input { trajectory, .. }
            | SimError::Dynamics { trajectory, .. }
            | SimError::BlowUp { trajectory, .. }
            | SimError::StepLimit { trajectory, .. }
            | SimError::StepTooSmall { trajectory, .. } => Some(trajectory),
        }
    }
}

/// A failure of one right-hand side evaluation.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum StepError {
    /// From the torque input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// From forward dynamics.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}

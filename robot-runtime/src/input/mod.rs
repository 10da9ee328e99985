//! Joint torque inputs tau(t, q, qd): closures, constants, zero, and text expressions.
//!
//! Every input implements [`TorqueInput`], one method that gives the torques or the reason
//! there are none ([`InputError`]); the integrators call it at every stage and stop a run
//! on an error instead of integrating a NaN. Plain closures
//! `Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>` are inputs as they are.
//!
//! Text expressions ([`ExprTorque`], in the `text` module: the only part that needs
//! evalexpr, the `text-torques` feature) are parsed once and compiled into a small register
//! program; see its docs.

#[cfg(feature = "text-torques")]
mod text;

use nalgebra::SVector;
use thiserror::Error;

#[cfg(feature = "text-torques")]
pub use text::{ExprTorque, MAX_NESTING, MAX_OPERATORS, MAX_TEXT_LEN, WithArm};

/// A torque law for an `N`-joint arm.
///
/// Implemented for closures `Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>`
/// (which never fail), for a constant [`SVector`] (and [`ConstantTorque`]), for
/// [`ZeroTorque`], for [`ExprTorque`] and for [`ClosedLoop`](crate::ClosedLoop).
///
/// ```
/// use robot_runtime::TorqueInput;
/// use robot_runtime::nalgebra::{SVector, Vector2};
///
/// let damping = |_t: f64, _q: &SVector<f64, 2>, qd: &SVector<f64, 2>| -0.5 * qd;
/// let tau = damping.torque(0.0, &Vector2::zeros(), &Vector2::new(1.0, -2.0));
/// assert_eq!(tau, Ok(Vector2::new(-0.5, 1.0)));
/// ```
pub trait TorqueInput<const N: usize> {
    /// Joint torques at time `t` and state `(q, qd)`, or why the input has none there.
    ///
    /// The integrators call this at every stage and stop the run on an error (a finite
    /// answer is checked too: a NaN or infinite torque stops the run as
    /// [`InputError::NonFinite`]).
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, InputError>;
}

impl<const N: usize, F> TorqueInput<N> for F
where
    F: Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
{
    #[inline]
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, InputError> {
        Ok(self(t, q, qd))
    }
}

impl<const N: usize> TorqueInput<N> for SVector<f64, N> {
    #[inline]
    fn torque(
        &self,
        _t: f64,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, InputError> {
        Ok(*self)
    }
}

/// A torque that does not depend on time or state (the script's step input `tau1 = 0.1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantTorque<const N: usize>(pub SVector<f64, N>);

impl<const N: usize> TorqueInput<N> for ConstantTorque<N> {
    #[inline]
    fn torque(
        &self,
        _t: f64,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, InputError> {
        Ok(self.0)
    }
}

/// No torque on any joint.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ZeroTorque;

impl<const N: usize> TorqueInput<N> for ZeroTorque {
    #[inline]
    fn torque(
        &self,
        _t: f64,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, InputError> {
        Ok(SVector::zeros())
    }
}

/// Why a torque input could not be built or evaluated.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum InputError {
    /// One expression per joint is needed.
    #[error("expected {expected} torque expressions (one per joint), got {got}")]
    WrongCount {
        /// Number of joints.
        expected: usize,
        /// Number of expressions given.
        got: usize,
    },
    /// The text does not parse, or uses something that is not allowed.
    #[error("torque expression for joint {joint} (`{}`): {message}", excerpt(.expression))]
    Invalid {
        /// Joint number, from 1.
        joint: usize,
        /// The expression as written.
        expression: String,
        /// What is wrong.
        message: String,
    },
    /// Evaluation failed during a run.
    #[error(
        "torque expression for joint {joint} (`{}`) failed at t = {t}: {message}",
        excerpt(.expression)
    )]
    Evaluation {
        /// Joint number, from 1.
        joint: usize,
        /// The expression as written.
        expression: String,
        /// Simulation time.
        t: f64,
        /// What went wrong.
        message: String,
    },
    /// A torque is NaN or infinite.
    #[error("non-finite torque on joint {joint} at t = {t}: {value}")]
    NonFinite {
        /// Joint number, from 1.
        joint: usize,
        /// Simulation time.
        t: f64,
        /// The value.
        value: f64,
    },
}

/// The start of a long expression text, for messages.
fn excerpt(text: &str) -> String {
    const SHOWN: usize = 60;
    let count = text.chars().count();
    if count <= SHOWN + 20 {
        return text.to_owned();
    }
    let head: String = text.chars().take(SHOWN).collect();
    format!("{head}... ({count} characters)")
}

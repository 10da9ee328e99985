//! Motion control: desired joint trajectories ([`profile`]), controllers that track them,
//! and the glue that makes a controller a [`TorqueInput`] of the integrators.
//!
//! A [`Controller`] gets the time, the measured state and the controller's *model* of the
//! arm (a [`Dynamics`], which may differ from the simulated plant: model mismatch) and
//! returns joint torques. [`ClosedLoop`] binds a controller to its model and to optional
//! per-joint torque limits; it is what [`crate::simulate`] runs:
//!
//! ```
//! use robot_runtime::control::{ClosedLoop, Gains, Law, Tracker};
//! use robot_runtime::control::profile::{Profile, Shape};
//! use robot_runtime::nalgebra::SVector;
//! # fn run<D: robot_runtime::Dynamics<2>>(arm: &D) {
//! let q0 = SVector::from([-std::f64::consts::FRAC_PI_2, 0.0]);
//! let path = Profile::point_to_point(Shape::Quintic, q0, SVector::zeros(), 0.0, 2.0).unwrap();
//! let ctl = Tracker::new(Law::ComputedTorque, Gains::critically_damped(10.0), path);
//! let input = ClosedLoop::new(&ctl, arm); // the controller's model: here the plant itself
//! let config = robot_runtime::SimConfig::new(robot_runtime::IntegratorKind::Rk4, 1e-3, 3.0,
//!     q0, SVector::zeros());
//! let traj = robot_runtime::simulate(arm, &input, &config).unwrap();
//! # }
//! ```
//!
//! The built-in laws ([`Law`]), with `e = q_des - q`, `e_dot = qd_des - qd`:
//!
//! - `pd`: `tau = Kp e + Kd e_dot`;
//! - `pd-gravity`: `tau = Kp e + Kd e_dot + g(q)`;
//! - `computed-torque`: `tau = M(q) (qdd_des + Kd e_dot + Kp e) + V(q, qd) + g(q) + F(qd)`,
//!   which with an exact model leaves `e'' + Kd e' + Kp e = 0`;
//! - `feedforward`: `tau = M(q_des) qdd_des + V(q_des, qd_des) + g(q_des) + F(qd_des)`,
//!   the inverse dynamics of the trajectory, no feedback at all.

#[cfg(feature = "plots")]
pub mod plots;
pub mod profile;

use std::fmt;
use std::str::FromStr;

use nalgebra::SVector;
use thiserror::Error;

use crate::dynamics::Dynamics;
use crate::input::{InputError, TorqueInput};
use crate::trajectory::Trajectory;
use profile::{Desired, Profile};

/// A feedback (or feedforward) law: joint torques from the time, the measured state and
/// the controller's model of the arm.
///
/// Implemented for closures `Fn(f64, &SVector<f64, N>, &SVector<f64, N>, &dyn Dynamics<N>)
/// -> SVector<f64, N>` and for [`Tracker`].
pub trait Controller<const N: usize> {
    /// Joint torques at time `t` and measured state `(q, qd)`; `model` is the
    /// controller's model of the arm (not necessarily the plant).
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        model: &dyn Dynamics<N>,
    ) -> SVector<f64, N>;

    /// The desired state at `t`, for controllers that track a reference (outputs and
    /// errors); `None` otherwise.
    fn desired(&self, _t: f64) -> Option<Desired<N>> {
        None
    }
}

impl<const N: usize, F> Controller<N> for F
where
    F: Fn(f64, &SVector<f64, N>, &SVector<f64, N>, &dyn Dynamics<N>) -> SVector<f64, N>,
{
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        model: &dyn Dynamics<N>,
    ) -> SVector<f64, N> {
        self(t, q, qd, model)
    }
}

/// The built-in control laws (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Law {
    /// `Kp e + Kd e_dot`.
    Pd,
    /// `Kp e + Kd e_dot + g(q)`.
    PdGravity,
    /// `M(q)(qdd_des + Kd e_dot + Kp e) + V + g + F`.
    ComputedTorque,
    /// Inverse dynamics of the desired trajectory, no feedback.
    Feedforward,
}

impl Law {
    /// Every law, in the order of [`Law::NAMES`].
    pub const ALL: [Law; 4] = [
        Law::ComputedTorque,
        Law::PdGravity,
        Law::Pd,
        Law::Feedforward,
    ];
    /// The names accepted by `FromStr`.
    pub const NAMES: &'static str = "computed-torque, pd-gravity, pd, feedforward";

    /// The law's name.
    pub fn name(self) -> &'static str {
        match self {
            Law::Pd => "pd",
            Law::PdGravity => "pd-gravity",
            Law::ComputedTorque => "computed-torque",
            Law::Feedforward => "feedforward",
        }
    }

    /// Whether the law uses gains.
    pub fn has_feedback(self) -> bool {
        self != Law::Feedforward
    }
}

impl fmt::Display for Law {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A controller name that is not one of [`Law::NAMES`].
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error("unknown controller `{0}`; valid: computed-torque, pd-gravity, pd, feedforward")]
pub struct UnknownLaw(pub String);

impl FromStr for Law {
    type Err = UnknownLaw;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Law::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| UnknownLaw(s.to_owned()))
    }
}

/// Diagonal PD gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains<const N: usize> {
    /// Proportional gains (N m/rad for `pd`; 1/s^2 for computed torque).
    pub kp: SVector<f64, N>,
    /// Derivative gains (N m s/rad for `pd`; 1/s for computed torque).
    pub kd: SVector<f64, N>,
}

impl<const N: usize> Gains<N> {
    /// `Kp = w^2`, `Kd = 2 w` on every joint: the critically damped error dynamics of
    /// computed torque with natural frequency `w` (rad/s).
    pub fn critically_damped(w: f64) -> Self {
        Gains {
            kp: SVector::repeat(w * w),
            kd: SVector::repeat(2.0 * w),
        }
    }

    /// Checks that every gain is finite and >= 0.
    pub fn validate(&self) -> Result<(), String> {
        for (what, g) in [("kp", &self.kp), ("kd", &self.kd)] {
            if let Some(i) = g.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(format!(
                    "{what} of joint {} must be >= 0, got {}",
                    i + 1,
                    g[i]
                ));
            }
        }
        Ok(())
    }
}

/// A built-in law tracking a [`Profile`].
#[derive(Clone, Debug, PartialEq)]
pub struct Tracker<const N: usize> {
    /// The law.
    pub law: Law,
    /// Its gains (unused by `feedforward`).
    pub gains: Gains<N>,
    /// The desired trajectory.
    pub reference: Profile<N>,
}

impl<const N: usize> Tracker<N> {
    /// A controller of `law` with `gains` following `reference`.
    pub fn new(law: Law, gains: Gains<N>, reference: Profile<N>) -> Self {
        Tracker {
            law,
            gains,
            reference,
        }
    }
}

impl<const N: usize> Controller<N> for Tracker<N> {
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        model: &dyn Dynamics<N>,
    ) -> SVector<f64, N> {
        let d = self.reference.at(t);
        let e = d.q - q;
        let ed = d.qd - qd;
        let pd = || self.gains.kp.component_mul(&e) + self.gains.kd.component_mul(&ed);
        match self.law {
            Law::Pd => pd(),
            Law::PdGravity => pd() + model.gravity(q),
            Law::ComputedTorque => {
                let terms = model.terms(q, qd);
                let v = d.qdd + pd();
                terms.mass_matrix * v + terms.other_effects + terms.gravity + terms.friction
            }
            Law::Feedforward => model.inverse_dynamics(&d.q, &d.qd, &d.qdd),
        }
    }

    fn desired(&self, t: f64) -> Option<Desired<N>> {
        Some(self.reference.at(t))
    }
}

/// A controller bound to its model of the arm, with optional per-joint torque limits: a
/// [`TorqueInput`] for the integrators.
pub struct ClosedLoop<'a, const N: usize, C: ?Sized, M: ?Sized> {
    controller: &'a C,
    model: &'a M,
    limits: Option<SVector<f64, N>>,
}

impl<'a, const N: usize, C, M> ClosedLoop<'a, N, C, M>
where
    C: Controller<N> + ?Sized,
    M: Dynamics<N>,
{
    /// `controller` using `model` (the plant itself for an exact model, or a copy with
    /// other parameters).
    pub fn new(controller: &'a C, model: &'a M) -> Self {
        ClosedLoop {
            controller,
            model,
            limits: None,
        }
    }

    /// Clips each joint's torque to `[-limit, limit]` (limits > 0; infinity for none).
    pub fn with_limits(mut self, limits: SVector<f64, N>) -> Self {
        self.limits = Some(limits);
        self
    }

    /// The torque limits, if any.
    pub fn limits(&self) -> Option<&SVector<f64, N>> {
        self.limits.as_ref()
    }
}

impl<const N: usize, C, M> TorqueInput<N> for ClosedLoop<'_, N, C, M>
where
    C: Controller<N> + ?Sized,
    M: Dynamics<N>,
{
    /// The controller's torques, clipped to the limits; a NaN or infinite one is an error.
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, InputError> {
        let tau = self.controller.torque(t, q, qd, self.model);
        let tau = match &self.limits {
            Some(l) => SVector::from_fn(|i, _| tau[i].clamp(-l[i], l[i])),
            None => tau,
        };
        if let Some(i) = tau.iter().position(|x| !x.is_finite()) {
            return Err(InputError::NonFinite {
                joint: i + 1,
                t,
                value: tau[i],
            });
        }
        Ok(tau)
    }
}

/// How well a run followed its reference, per joint (the first `dof` joints).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingStats {
    /// Root mean square of `e = q_des - q` over the samples.
    pub rms_error: Vec<f64>,
    /// Largest `|e|`.
    pub max_error: Vec<f64>,
    /// `e` at the last sample.
    pub final_error: Vec<f64>,
    /// Largest `|tau|`.
    pub max_torque: Vec<f64>,
}

/// The desired states at every sample of `traj`.
pub fn desired_series<const N: usize>(
    traj: &Trajectory<N>,
    reference: &Profile<N>,
) -> Vec<Desired<N>> {
    traj.samples().iter().map(|s| reference.at(s.t)).collect()
}

/// Tracking errors and torques of a run against its reference.
pub fn tracking_stats<const N: usize>(
    traj: &Trajectory<N>,
    reference: &Profile<N>,
) -> TrackingStats {
    let dof = traj.dof();
    let n = traj.len().max(1) as f64;
    let mut sq = vec![0.0; dof];
    let mut max_e = vec![0.0_f64; dof];
    let mut max_t = vec![0.0_f64; dof];
    let mut last = vec![0.0; dof];
    for s in traj.samples() {
        let d = reference.at(s.t);
        for i in 0..dof {
            let e = d.q[i] - s.q[i];
            sq[i] += e * e;
            max_e[i] = max_e[i].max(e.abs());
            max_t[i] = max_t[i].max(s.tau[i].abs());
            last[i] = e;
        }
    }
    TrackingStats {
        rms_error: sq.iter().map(|x| (x / n).sqrt()).collect(),
        max_error: max_e,
        final_error: last,
        max_torque: max_t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn law_names_round_trip() {
        for l in Law::ALL {
            assert_eq!(l.name().parse::<Law>().unwrap(), l);
        }
        let e = "lqr".parse::<Law>().unwrap_err().to_string();
        assert!(e.contains("unknown controller `lqr`"), "{e}");
    }

    #[test]
    fn gains_must_be_non_negative() {
        let mut g = Gains::<2>::critically_damped(5.0);
        assert!(g.validate().is_ok());
        g.kd[1] = -1.0;
        assert!(g.validate().unwrap_err().contains("kd of joint 2"));
    }
}

//! [`System`]: the right-hand side a run integrates (the arm, its torque input, the friction
//! law and the joint stops), its evaluation at a state and the power it reports.

use nalgebra::SVector;

use crate::dynamics::Dynamics;
use crate::forward::{
    DynamicsError, Hold, forward_dynamics_with, held_accelerations, unconstrained_and_energies,
};
use crate::input::{InputError, TorqueInput};
use crate::stops::JointStops;

use super::{FrictionModel, StepError};

/// The right-hand side of a run: an arm, its torque input, the friction law and the joint
/// stops.
#[derive(Debug)]
pub struct System<'a, const N: usize, D: ?Sized, I: ?Sized> {
    /// The arm.
    pub arm: &'a D,
    /// The torque input.
    pub input: &'a I,
    /// The friction law.
    pub friction: FrictionModel,
    /// The joint stops (none by default).
    pub stops: JointStops<N>,
    /// Whether any joint has a stop (checked once, not per evaluation).
    pub(super) stops_active: bool,
    /// The arm's friction coefficients `(b, c)`: parameters only, read once.
    pub(super) coefficients: (SVector<f64, N>, SVector<f64, N>),
}

impl<const N: usize, D: ?Sized, I: ?Sized> Clone for System<'_, N, D, I> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<const N: usize, D: ?Sized, I: ?Sized> Copy for System<'_, N, D, I> {}

/// The power flowing into the arm at one state: `(tau . qd, F(qd) . qd)`, W.
pub(crate) type Power = (f64, f64);

/// The energies `(T, P)` of a state, J.
pub(crate) type Energies = (f64, f64);

/// An evaluation of the right-hand side: `(tau, qdd)`.
pub(super) type Evaluation<const N: usize> = Result<(SVector<f64, N>, SVector<f64, N>), StepError>;

impl<'a, const N: usize, D, I> System<'a, N, D, I>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    /// Bundles the parts (no joint stops).
    pub fn new(arm: &'a D, input: &'a I, friction: FrictionModel) -> Self {
        System {
            arm,
            input,
            friction,
            stops: JointStops::none(),
            stops_active: false,
            coefficients: arm.friction_coefficients(),
        }
    }

    /// The same system with joint stops.
    pub fn with_stops(mut self, stops: JointStops<N>) -> Self {
        self.stops = stops;
        self.stops_active = stops.is_active();
        self
    }

    /// `(tau, qdd)` at time `t` and state `(q, qd)`: the torque law, then forward dynamics
    /// (with the joints resting on a stop held there while it pushes).
    #[inline]
    pub fn evaluate(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>), StepError> {
        self.evaluate_with(t, q, qd, true)
    }

    /// [`System::evaluate`]; with `release_stops` false a joint resting on a stop stays
    /// held whatever the torque holding it comes to (see [`held_accelerations`]).
    #[inline(always)]
    pub(super) fn evaluate_with(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        release_stops: bool,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>), StepError> {
        let tau = self.torque(t, q, qd)?;
        Ok((tau, self.accelerations(q, qd, &tau, release_stops)?))
    }

    /// Forward dynamics under the friction law, with the joints resting on a stop held
    /// there (see [`held_accelerations`]).
    #[inline(always)]
    pub(super) fn accelerations(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
        release_stops: bool,
    ) -> Result<SVector<f64, N>, DynamicsError> {
        if self.resting_on_stops(q, qd) {
            let (stops, friction) = (&self.stops, self.friction);
            Ok(held_accelerations(self.arm, (q, qd, tau), friction, stops, release_stops)?.0)
        } else {
            forward_dynamics_with(self.arm, q, qd, tau, self.friction)
        }
    }

    /// The torque law at `(t, q, qd)`, which must be finite.
    #[inline(always)]
    pub(super) fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, StepError> {
        let tau = self.input.torque(t, q, qd)?;
        // Without branches; which joint only when one is not finite.
        if tau.iter().fold(true, |ok, x| ok & x.is_finite()) {
            return Ok(tau);
        }
        Err(non_finite_torque(t, &tau))
    }

    /// [`System::evaluate_with`] and the energies `(T, P)` at the same state (whatever the
    /// evaluation comes to), as a sample or a blow-up check needs them: where no joint is
    /// held, forward dynamics and the energies in one call
    /// ([`Dynamics::forward_dynamics_and_energies`]), which shares what they have in common.
    /// The values are those of the separate calls.
    #[inline(always)]
    pub(super) fn evaluate_with_energies(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        release_stops: bool,
    ) -> (Evaluation<N>, Energies) {
        let arm = self.arm;
        let apart = || (arm.kinetic_energy(q, qd), arm.potential_energy(q));
        let tau = match self.torque(t, q, qd) {
            Ok(tau) => tau,
            Err(e) => return (Err(e), apart()),
        };
        // A joint held (on a stop, or stuck under stick-slip: the cases where
        // `accelerations` takes the held-joint solver) needs its own path.
        let c = &self.coefficients.1;
        let stuck = |i: usize| qd[i] == 0.0 && c[i] > 0.0;
        let stick_slip = self.friction == FrictionModel::StickSlip;
        if (stick_slip && (0..N).any(stuck)) || self.resting_on_stops(q, qd) {
            let qdd = self.accelerations(q, qd, &tau, release_stops);
            return (qdd.map(|a| (tau, a)).map_err(Into::into), apart());
        }
        let (qdd, energies) = unconstrained_and_energies(arm, q, qd, &tau, self.friction);
        (qdd.map(|a| (tau, a)).map_err(Into::into), energies)
    }

    /// Whether any joint rests on a stop at `(q, qd)`.
    #[inline(always)]
    pub(crate) fn resting_on_stops(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> bool {
        self.stops_active && (0..N).any(|i| self.stops.resting(i, q[i], qd[i]).is_some())
    }

    /// Whether a joint resting on a stop at `(t, q, qd)` would leave it there.
    pub(crate) fn leaves_a_stop(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<bool, StepError> {
        let tau = self.input.torque(t, q, qd)?;
        let (_, hold) =
            held_accelerations(self.arm, (q, qd, &tau), self.friction, &self.stops, true)?;
        Ok((0..N).any(|i| self.stops.resting(i, q[i], qd[i]).is_some() && hold[i] == Hold::Free))
    }

    /// The power of the torques `tau` and of friction at velocities `qd` (held joints are at
    /// rest: neither does work on them).
    #[inline(always)]
    pub(crate) fn power(&self, tau: &SVector<f64, N>, qd: &SVector<f64, N>) -> Power {
        let (b, c) = &self.coefficients;
        let input = sum::<N>(|i| tau[i] * qd[i]);
        // The law chosen once, not per joint: the sums are then straight-line code.
        let friction = match self.friction {
            FrictionModel::Smooth { velocity_scale } => sum::<N>(|i| {
                let v = qd[i];
                (b[i] * v + c[i] * (v / velocity_scale).tanh()) * v
            }),
            FrictionModel::Exact | FrictionModel::StickSlip => sum::<N>(|i| {
                let v = qd[i];
                b[i] * v * v + c[i] * v.abs()
            }),
        };
        (input, friction)
    }

    /// The power at `(t, q, qd)` without forward dynamics (only the torque law).
    #[inline]
    pub(crate) fn power_at(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<Power, StepError> {
        let tau = self.input.torque(t, q, qd)?;
        Ok(self.power(&tau, qd))
    }

    #[inline(always)]
    pub(super) fn accel(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, StepError> {
        self.evaluate(t, q, qd).map(|(_, qdd)| qdd)
    }

    /// The accelerations and the power at `(t, q, qd)`.
    #[inline(always)]
    pub(super) fn accel_power(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, Power), StepError> {
        self.accel_power_with(t, q, qd, true)
    }

    /// [`System::accel_power`], the stops' holds kept unless `release_stops`.
    #[inline(always)]
    pub(super) fn accel_power_with(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        release_stops: bool,
    ) -> Result<(SVector<f64, N>, Power), StepError> {
        let (tau, qdd) = self.evaluate_with(t, q, qd, release_stops)?;
        Ok((qdd, self.power(&tau, qd)))
    }

    /// [`System::accel_power_with`] and the energies at the same state (see
    /// [`System::evaluate_with_energies`]).
    #[inline(always)]
    pub(super) fn accel_power_energies_with(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        release_stops: bool,
    ) -> Result<(SVector<f64, N>, Power, Energies), StepError> {
        let (evaluation, energies) = self.evaluate_with_energies(t, q, qd, release_stops);
        let (tau, qdd) = evaluation?;
        Ok((qdd, self.power(&tau, qd), energies))
    }
}

/// `term(0) + term(1) + ...` over the joints, in that order, from the first term (from
/// `0.0 +` it would differ only in turning a -0.0 into +0.0, which the work's sums, from
/// +0.0, do anyway).
#[inline(always)]
pub(super) fn sum<const N: usize>(term: impl Fn(usize) -> f64) -> f64 {
    (0..N).map(term).reduce(|s, x| s + x).unwrap_or(0.0)
}

/// The error of a torque that is not finite: its first joint that is not.
#[cold]
pub(super) fn non_finite_torque<const N: usize>(t: f64, tau: &SVector<f64, N>) -> StepError {
    let k = tau.iter().position(|x| !x.is_finite()).unwrap_or(0);
    InputError::NonFinite {
        joint: k + 1,
        t,
        value: tau[k],
    }
    .into()
}

//! Integrators: one loop for every arm, from the lecture's Euler to adaptive Dormand-Prince.
//!
//! # Schemes ([`IntegratorKind`])
//!
//! With `a_i = FD(t_i, q_i, qd_i)` (torque evaluated at that time and state, then forward
//! dynamics):
//!
//! - `lecture-euler`, the script's: `qd' = qd + a dt`, `q' = q + qd dt + 1/2 a dt^2`.
//!   First order; without friction it gains energy (the lecture's non-physical swing-up).
//! - `euler`, explicit Euler: `q' = q + qd dt`, `qd' = qd + a dt`.
//! - `semi-implicit`, symplectic Euler: `qd' = qd + a dt`, then `q' = q + qd' dt`. First
//!   order but with bounded energy error for conservative arms.
//! - `rk4`, classic Runge-Kutta, torque evaluated at each stage time and state.
//! - `rk45`, adaptive Dormand-Prince 5(4) with error control (see below).
//!
//! # Time grid
//!
//! Samples are at `t_i = i * dt` (computed, not accumulated, so there is no drift), for
//! `i = 0..=n` with `n = round(duration / dt)` when `duration / dt` is within 1e-9 of an
//! integer, else `n = floor(duration / dt)`: the last sample is then the last grid point
//! before `duration`. Each sample holds the state and `tau`, `qdd` and the energies at that
//! state, so for the fixed-step schemes `qdd_i` is exactly the acceleration the step used.
//!
//! # Adaptive Dormand-Prince 5(4)
//!
//! The fifth-order solution is propagated (local extrapolation), with the embedded
//! fourth-order one for the error estimate, in Hairer's RMS norm
//! `sqrt(mean((err_k / (atol + rtol max(|y_k|, |y'_k|)))^2))` over all `2N` components of
//! `(q, qd)`. A step is accepted when that is <= 1; the next step is
//! `h * clamp(safety err^(-1/5), min_factor, max_factor)` (no growth right after a
//! rejection). The first step is Hairer's automatic guess unless given. Samples are
//! reported by the 4th-order continuous extension of Dormand-Prince (Hairer's `CONTD5`
//! dense output), not by Hermite interpolation, so the sample accuracy matches the step
//! accuracy; the step size is not tied to `dt`. A trial step whose stages produce NaN or
//! infinity is rejected and retried smaller rather than failing.
//!
//! Exact Coulomb friction and rk45 do not mix where a joint *sticks* (the net torque on
//! a resting joint is below its Coulomb level, e.g. the lecture's joint 2 at t ~ 0.27 s):
//! the right-hand side then jumps by `2c` at every crossing of `qd = 0`, the error
//! estimate of every step straddling the jump is of order `h c / M`, and the step size
//! collapses to ~`atol M / c`. The run then stops with [`SimError::StepLimit`] (after
//! `max_steps`, default 10^6) whose message says so; use [`FrictionModel::StickSlip`] (or
//! [`FrictionModel::Smooth`]) with rk45, or a fixed-step scheme.
//!
//! # Stick-slip friction ([`FrictionModel::StickSlip`])
//!
//! A joint at rest sticks while the torque holding it stays within its Coulomb level
//! ([`crate::forward::stick_slip_accelerations`]). The schemes make a joint land at rest:
//! after a fixed step, a joint whose velocity crossed zero and would stick there gets
//! exactly zero velocity; rk45 treats each zero crossing of a sliding joint's velocity as an
//! event (a rejected trial through a crossing aims the next trial at it; an accepted step
//! that crosses is cut at the crossing, located by bisection on the dense output, and the
//! integration restarts there with the joint at rest). A sliding joint slower than
//! [`STICK_BAND`] that would stick is set at rest too. The right-hand side is then smooth
//! between events, so rk45's steps stay large.
//!
//! # Coulomb friction and chattering
//!
//! With `F = c sign(qd)` and `sign(0) = 0` the friction jumps by `2c` as a joint velocity
//! crosses zero. A fixed-step explicit scheme cannot land on `qd = 0`: near rest each step
//! overshoots the zero and the next one pushes back, so the velocity chatters around zero
//! with an amplitude of about `c dt / M` and the arm creeps instead of sticking (most
//! visibly with the lecture's Euler). An adaptive scheme shrinks its steps at each crossing
//! instead. [`FrictionModel::Smooth`] (`c tanh(qd / velocity_scale)`) removes the jump,
//! which makes every scheme smooth and RK4/RK45 accurate, at the price of a slow creep
//! under a load below the Coulomb level. A joint exactly at rest with no net load stays
//! exactly at rest with the exact law, because `sign(0) = 0`.
//!
//! # Blow-up detection ([`BlowUpLimits`])
//!
//! After each step the new state is checked: any NaN or infinity, any `|q_k|` above
//! `max_abs_q` (default 1e6), any `|qd_k|` above `max_abs_qd` (default 1e6), or a total
//! energy whose magnitude exceeds `max(energy_floor, energy_factor * (|T0| + |P0|))`
//! (defaults 1e6 J and 1e3) stops the run with [`SimError::BlowUp`], which keeps the
//! samples computed so far. The energy bound is far above anything a physical arm under
//! moderate torques reaches, yet it catches a numerically unstable run long before overflow.

use std::fmt;
use std::str::FromStr;

use nalgebra::SVector;
use thiserror::Error;

use crate::dynamics::Dynamics;
pub use crate::forward::FrictionModel;
use crate::forward::{DynamicsError, forward_dynamics_with, would_stick};
use crate::input::{InputError, TorqueInput};
use crate::trajectory::{IntegratorStats, Sample, Trajectory};

/// The integration scheme.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum IntegratorKind {
    /// The script's scheme (`lecture-euler`), the default.
    #[default]
    LectureEuler,
    /// Explicit Euler (`euler`).
    Euler,
    /// Semi-implicit (symplectic) Euler (`semi-implicit`).
    SemiImplicit,
    /// Classic fourth-order Runge-Kutta (`rk4`).
    Rk4,
    /// Adaptive Dormand-Prince 5(4) (`rk45`).
    Rk45,
}

impl IntegratorKind {
    /// All schemes, in the order of their names in [`IntegratorKind::NAMES`].
    pub const ALL: [IntegratorKind; 5] = [
        IntegratorKind::LectureEuler,
        IntegratorKind::Euler,
        IntegratorKind::SemiImplicit,
        IntegratorKind::Rk4,
        IntegratorKind::Rk45,
    ];

    /// The names accepted by `FromStr`.
    pub const NAMES: [&'static str; 5] = ["lecture-euler", "euler", "semi-implicit", "rk4", "rk45"];

    /// The scheme's name, as parsed and displayed.
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::LectureEuler => "lecture-euler",
            IntegratorKind::Euler => "euler",
            IntegratorKind::SemiImplicit => "semi-implicit",
            IntegratorKind::Rk4 => "rk4",
            IntegratorKind::Rk45 => "rk45",
        }
    }

    /// True for the scheme with error control.
    pub fn is_adaptive(self) -> bool {
        self == IntegratorKind::Rk45
    }
}

impl fmt::Display for IntegratorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An integrator name that is not one of [`IntegratorKind::NAMES`].
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error("unknown integrator `{name}`; valid: lecture-euler, euler, semi-implicit, rk4, rk45")]
pub struct UnknownIntegrator {
    /// The name given.
    pub name: String,
}

impl FromStr for IntegratorKind {
    type Err = UnknownIntegrator;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        IntegratorKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownIntegrator { name: s.to_owned() })
    }
}

/// Bounds beyond which a run counts as blown up (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlowUpLimits {
    /// Largest allowed |q_k| (rad or m). Default 1e6.
    pub max_abs_q: f64,
    /// Largest allowed |qd_k| (rad/s or m/s). Default 1e6.
    pub max_abs_qd: f64,
    /// Energy bound as a multiple of `|T0| + |P0|`. Default 1e3.
    pub energy_factor: f64,
    /// Energy bound at least this (J). Default 1e6.
    pub energy_floor: f64,
}

impl Default for BlowUpLimits {
    fn default() -> Self {
        BlowUpLimits {
            max_abs_q: 1e6,
            max_abs_qd: 1e6,
            energy_factor: 1e3,
            energy_floor: 1e6,
        }
    }
}

/// Largest number of samples a run may have (memory guard: ~10^7 samples of a 6-joint arm
/// is already several GB).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Everything a run needs besides the arm and the torque input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig<const N: usize> {
    /// The scheme. Default `lecture-euler`.
    pub integrator: IntegratorKind,
    /// Step (fixed-step schemes) and sample interval (all schemes), s; > 0. Default 0.01.
    pub dt: f64,
    /// Simulated time, s; >= dt. Default 10.
    pub duration: f64,
    /// Initial joint positions. Default zero.
    pub q0: SVector<f64, N>,
    /// Initial joint velocities. Default zero.
    pub qd0: SVector<f64, N>,
    /// Friction law. Default the model's (exact Coulomb with sign(0) = 0).
    pub friction: FrictionModel,
    /// rk45: relative tolerance, > 0. Default 1e-6.
    pub rtol: f64,
    /// rk45: absolute tolerance, > 0. Default 1e-9.
    pub atol: f64,
    /// rk45: most steps (accepted + rejected) before giving up. Default 10^6.
    pub max_steps: usize,
    /// rk45: first step, s; `None` for the automatic guess. Default `None`.
    pub initial_step: Option<f64>,
    /// rk45: largest step, s; may be infinite. Default infinite.
    pub max_step: f64,
    /// rk45: safety factor of the step controller, in (0, 1). Default 0.9.
    pub safety: f64,
    /// rk45: smallest step change factor, in (0, 1). Default 0.2.
    pub min_factor: f64,
    /// rk45: largest step change factor, > 1. Default 10.
    pub max_factor: f64,
    /// Blow-up detection.
    pub limits: BlowUpLimits,
}

impl<const N: usize> Default for SimConfig<N> {
    fn default() -> Self {
        SimConfig {
            integrator: IntegratorKind::LectureEuler,
            dt: 0.01,
            duration: 10.0,
            q0: SVector::zeros(),
            qd0: SVector::zeros(),
            friction: FrictionModel::Exact,
            rtol: 1e-6,
            atol: 1e-9,
            max_steps: 1_000_000,
            initial_step: None,
            max_step: f64::INFINITY,
            safety: 0.9,
            min_factor: 0.2,
            max_factor: 10.0,
            limits: BlowUpLimits::default(),
        }
    }
}

/// A configuration that cannot be run.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ConfigError {
    /// A number is NaN or infinite.
    #[error("{field} must be finite, got {value}")]
    NonFinite {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A number is out of its range.
    #[error("{field} must be {expected}, got {value}")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// The allowed range, in words.
        expected: &'static str,
        /// Its value.
        value: f64,
    },
    /// The run would not reach the first step.
    #[error("duration {duration} s is shorter than one step dt = {dt} s")]
    DurationBelowStep {
        /// The duration.
        duration: f64,
        /// The step.
        dt: f64,
    },
    /// The run would need too much memory.
    #[error(
        "duration / dt = {ratio:.3e} samples is more than the limit of {limit}; use a larger dt \
         or a shorter duration"
    )]
    TooManySamples {
        /// duration / dt.
        ratio: f64,
        /// [`MAX_SAMPLES`].
        limit: usize,
    },
}

impl<const N: usize> SimConfig<N> {
    /// A configuration with the defaults for everything else.
    pub fn new(
        integrator: IntegratorKind,
        dt: f64,
        duration: f64,
        q0: SVector<f64, N>,
        qd0: SVector<f64, N>,
    ) -> Self {
        SimConfig {
            integrator,
            dt,
            duration,
            q0,
            qd0,
            ..SimConfig::default()
        }
    }

    /// Checks every field; `simulate` calls this before running.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let finite = |field: &'static str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::NonFinite { field, value })
            }
        };
        let range = |field: &'static str, expected: &'static str, value: f64, ok: bool| {
            if ok {
                Ok(())
            } else {
                Err(ConfigError::OutOfRange {
                    field,
                    expected,
                    value,
                })
            }
        };
        finite("dt", self.dt)?;
        finite("duration", self.duration)?;
        range("dt", "> 0", self.dt, self.dt > 0.0)?;
        range("duration", "> 0", self.duration, self.duration > 0.0)?;
        for v in self.q0.iter() {
            finite("q0", *v)?;
        }
        for v in self.qd0.iter() {
            finite("qd0", *v)?;
        }
        if let FrictionModel::Smooth { velocity_scale } = self.friction {
            finite("friction velocity_scale", velocity_scale)?;
            let ok = velocity_scale > 0.0;
            range("friction velocity_scale", "> 0", velocity_scale, ok)?;
        }
        let l = &self.limits;
        for (field, value) in [
            ("limits.max_abs_q", l.max_abs_q),
            ("limits.max_abs_qd", l.max_abs_qd),
            ("limits.energy_factor", l.energy_factor),
            ("limits.energy_floor", l.energy_floor),
        ] {
            range(field, "> 0 (may be infinite)", value, value > 0.0)?;
        }
        if self.integrator.is_adaptive() {
            finite("rtol", self.rtol)?;
            finite("atol", self.atol)?;
            range("rtol", "> 0", self.rtol, self.rtol > 0.0)?;
            range("atol", "> 0", self.atol, self.atol > 0.0)?;
            if let Some(h0) = self.initial_step {
                finite("initial_step", h0)?;
                range("initial_step", "> 0", h0, h0 > 0.0)?;
            }
            range("max_step", "> 0", self.max_step, self.max_step > 0.0)?;
            range(
                "safety",
                "in (0, 1)",
                self.safety,
                self.safety > 0.0 && self.safety < 1.0,
            )?;
            let ok = self.min_factor > 0.0 && self.min_factor < 1.0;
            range("min_factor", "in (0, 1)", self.min_factor, ok)?;
            let ok = self.max_factor > 1.0 && self.max_factor.is_finite();
            range("max_factor", "finite and > 1", self.max_factor, ok)?;
            let ok = self.max_steps > 0;
            range("max_steps", "> 0", self.max_steps as f64, ok)?;
        }
        let ratio = self.duration / self.dt;
        if ratio > MAX_SAMPLES as f64 {
            return Err(ConfigError::TooManySamples {
                ratio,
                limit: MAX_SAMPLES,
            });
        }
        if self.steps() == 0 {
            return Err(ConfigError::DurationBelowStep {
                duration: self.duration,
                dt: self.dt,
            });
        }
        Ok(())
    }

    /// Number of intervals `n` (samples are `0..=n`): `round(duration / dt)` when that ratio
    /// is within 1e-9 of an integer, else `floor(duration / dt)`. Meaningful only for a
    /// valid configuration.
    pub fn steps(&self) -> usize {
        let ratio = self.duration / self.dt;
        if !ratio.is_finite() || ratio <= 0.0 {
            return 0;
        }
        let nearest = ratio.round();
        let n = if (ratio - nearest).abs() <= 1e-9 {
            nearest
        } else {
            ratio.floor()
        };
        n.min(MAX_SAMPLES as f64) as usize
    }
}

/// Why a run stopped as blown up.
#[derive(Clone, Debug, PartialEq)]
pub enum BlowUpReason {
    /// A state component is NaN or infinite (or forward dynamics overflowed).
    NonFinite {
        /// Which quantity.
        what: &'static str,
    },
    /// A joint position beyond [`BlowUpLimits::max_abs_q`].
    Position {
        /// Joint number, from 1.
        joint: usize,
        /// The value.
        value: f64,
        /// The bound.
        bound: f64,
    },
    /// A joint velocity beyond [`BlowUpLimits::max_abs_qd`].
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

/// The right-hand side of a run: an arm, its torque input and the friction law.
#[derive(Debug)]
pub struct System<'a, const N: usize, D: ?Sized, I: ?Sized> {
    /// The arm.
    pub arm: &'a D,
    /// The torque input.
    pub input: &'a I,
    /// The friction law.
    pub friction: FrictionModel,
}

impl<const N: usize, D: ?Sized, I: ?Sized> Clone for System<'_, N, D, I> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<const N: usize, D: ?Sized, I: ?Sized> Copy for System<'_, N, D, I> {}

impl<'a, const N: usize, D, I> System<'a, N, D, I>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    /// Bundles the parts.
    pub fn new(arm: &'a D, input: &'a I, friction: FrictionModel) -> Self {
        System {
            arm,
            input,
            friction,
        }
    }

    /// `(tau, qdd)` at time `t` and state `(q, qd)`: the torque law, then forward dynamics.
    #[inline]
    pub fn evaluate(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>), StepError> {
        let tau = self.input.try_torque(t, q, qd)?;
        if let Some(k) = tau.iter().position(|x| !x.is_finite()) {
            return Err(InputError::NonFinite {
                joint: k + 1,
                t,
                value: tau[k],
            }
            .into());
        }
        let qdd = forward_dynamics_with(self.arm, q, qd, &tau, self.friction)?;
        Ok((tau, qdd))
    }

    #[inline]
    fn accel(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, StepError> {
        self.evaluate(t, q, qd).map(|(_, qdd)| qdd)
    }
}

/// A state `(q, qd)`: joint positions and velocities.
pub type State<const N: usize> = (SVector<f64, N>, SVector<f64, N>);

/// One step of a fixed-step scheme from `(t, q, qd)` with step `dt`; returns the new
/// `(q, qd)`. For [`IntegratorKind::Rk45`] this is one Dormand-Prince step of size `dt`
/// (fifth-order solution) without error control.
pub fn step<const N: usize, D, I>(
    kind: IntegratorKind,
    system: &System<'_, N, D, I>,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    dt: f64,
) -> Result<State<N>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let a = system.accel(t, q, qd)?;
    fixed_step_from(kind, system, t, q, qd, &a, dt)
}

/// One step of the lecture's Euler (see [`step`]).
#[inline]
pub fn lecture_euler_step<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    dt: f64,
) -> Result<State<N>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let a = system.accel(t, q, qd)?;
    Ok(lecture_euler_update(q, qd, &a, dt))
}

/// One classic RK4 step (see [`step`]).
#[inline]
pub fn rk4_step<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    dt: f64,
) -> Result<State<N>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let a = system.accel(t, q, qd)?;
    rk4_from(system, t, q, qd, &a, dt)
}

#[inline(always)]
fn lecture_euler_update<const N: usize>(
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    a: &SVector<f64, N>,
    dt: f64,
) -> State<N> {
    // Same operation order as the script: q + qd*dt + 1/2*qdd*dt^2.
    let qd_new = qd + a * dt;
    let q_new = q + qd * dt + (a * 0.5) * (dt * dt);
    (q_new, qd_new)
}

/// A fixed step given the acceleration `a` at `(t, q, qd)` (already computed for the sample).
#[inline]
fn fixed_step_from<const N: usize, D, I>(
    kind: IntegratorKind,
    system: &System<'_, N, D, I>,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    a: &SVector<f64, N>,
    dt: f64,
) -> Result<State<N>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    Ok(match kind {
        IntegratorKind::LectureEuler => lecture_euler_update(q, qd, a, dt),
        IntegratorKind::Euler => (q + qd * dt, qd + a * dt),
        IntegratorKind::SemiImplicit => {
            let qd_new = qd + a * dt;
            (q + qd_new * dt, qd_new)
        }
        IntegratorKind::Rk4 => return rk4_from(system, t, q, qd, a, dt),
        IntegratorKind::Rk45 => {
            let k1 = (*qd, *a);
            return dp_stages(system, t, &(*q, *qd), &k1, dt).map(|s| s.y);
        }
    })
}

#[inline]
fn rk4_from<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    a1: &SVector<f64, N>,
    h: f64,
) -> Result<State<N>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let half = 0.5 * h;
    let (q2, qd2) = (q + qd * half, qd + a1 * half);
    let a2 = system.accel(t + half, &q2, &qd2)?;
    let (q3, qd3) = (q + qd2 * half, qd + a2 * half);
    let a3 = system.accel(t + half, &q3, &qd3)?;
    let (q4, qd4) = (q + qd3 * h, qd + a3 * h);
    let a4 = system.accel(t + h, &q4, &qd4)?;
    let sixth = h / 6.0;
    let q_new = q + (qd + (qd2 + qd3) * 2.0 + qd4) * sixth;
    let qd_new = qd + (a1 + (a2 + a3) * 2.0 + a4) * sixth;
    Ok((q_new, qd_new))
}

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Fifth minus fourth order weights, for the error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// One Dormand-Prince trial step: the new state, its derivative (FSAL), the error
/// estimate and the stages the dense output needs.
struct DpStep<const N: usize> {
    y: State<N>,
    k: [State<N>; 7],
    err: State<N>,
}

#[inline]
fn comb<const N: usize>(y: &State<N>, h: f64, terms: &[(f64, &State<N>)]) -> State<N> {
    let mut out = *y;
    for (c, k) in terms {
        out.0 += k.0 * (c * h);
        out.1 += k.1 * (c * h);
    }
    out
}

#[inline]
fn deriv<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    y: &State<N>,
) -> Result<State<N>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    Ok((y.1, system.accel(t, &y.0, &y.1)?))
}

fn dp_stages<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    y: &State<N>,
    k1: &State<N>,
    h: f64,
) -> Result<DpStep<N>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let k2 = deriv(system, t + C2 * h, &comb(y, h, &[(A21, k1)]))?;
    let k3 = deriv(system, t + C3 * h, &comb(y, h, &[(A31, k1), (A32, &k2)]))?;
    let y4 = comb(y, h, &[(A41, k1), (A42, &k2), (A43, &k3)]);
    let k4 = deriv(system, t + C4 * h, &y4)?;
    let y5 = comb(y, h, &[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]);
    let k5 = deriv(system, t + C5 * h, &y5)?;
    let y6 = comb(
        y,
        h,
        &[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
    );
    let k6 = deriv(system, t + h, &y6)?;
    let y_new = comb(
        y,
        h,
        &[(A71, k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
    );
    let k7 = deriv(system, t + h, &y_new)?;
    let zero = (SVector::zeros(), SVector::zeros());
    let err = comb(
        &zero,
        h,
        &[
            (E1, k1),
            (E3, &k3),
            (E4, &k4),
            (E5, &k5),
            (E6, &k6),
            (E7, &k7),
        ],
    );
    Ok(DpStep {
        y: y_new,
        k: [*k1, k2, k3, k4, k5, k6, k7],
        err,
    })
}

/// Hairer's RMS error norm over the `2 dof` components of the joints in use (a padded
/// arm's extra joints are exactly zero and do not count, so padding changes nothing).
fn error_norm<const N: usize>(
    err: &State<N>,
    y0: &State<N>,
    y1: &State<N>,
    (rtol, atol): (f64, f64),
    dof: usize,
) -> f64 {
    let mut sum = 0.0;
    for (e, (a, b)) in [(&err.0, (&y0.0, &y1.0)), (&err.1, (&y0.1, &y1.1))] {
        for i in 0..N {
            let sc = atol + rtol * a[i].abs().max(b[i].abs());
            sum += (e[i] / sc).powi(2);
        }
    }
    (sum / (2 * dof).max(1) as f64).sqrt()
}

/// Dense output coefficients of one accepted step.
struct Dense<const N: usize> {
    r: [State<N>; 5],
}

impl<const N: usize> Dense<N> {
    fn new(y0: &State<N>, s: &DpStep<N>, h: f64) -> Self {
        let [k1, _, k3, k4, k5, k6, k7] = &s.k;
        let r1 = *y0;
        let r2 = (s.y.0 - y0.0, s.y.1 - y0.1);
        let r3 = (k1.0 * h - r2.0, k1.1 * h - r2.1);
        let r4 = (r2.0 - k7.0 * h - r3.0, r2.1 - k7.1 * h - r3.1);
        let zero = (SVector::zeros(), SVector::zeros());
        let r5 = comb(
            &zero,
            h,
            &[(D1, k1), (D3, k3), (D4, k4), (D5, k5), (D6, k6), (D7, k7)],
        );
        Dense {
            r: [r1, r2, r3, r4, r5],
        }
    }

    /// The state at fraction `theta` in [0, 1] of the step.
    fn at(&self, theta: f64) -> State<N> {
        let t1 = 1.0 - theta;
        let [r1, r2, r3, r4, r5] = &self.r;
        let f =
            |a: &SVector<f64, N>,
             b: &SVector<f64, N>,
             c: &SVector<f64, N>,
             d: &SVector<f64, N>,
             e: &SVector<f64, N>| { a + (b + (c + (d + e * t1) * theta) * t1) * theta };
        (
            f(&r1.0, &r2.0, &r3.0, &r4.0, &r5.0),
            f(&r1.1, &r2.1, &r3.1, &r4.1, &r5.1),
        )
    }
}

/// Blow-up checks on one state, and its energies.
struct Guard {
    limits: BlowUpLimits,
    energy_bound: f64,
}

impl Guard {
    fn check<const N: usize, D: Dynamics<N> + ?Sized>(
        &self,
        arm: &D,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<(f64, f64), BlowUpReason> {
        for i in 0..N {
            if !q[i].is_finite() {
                return Err(BlowUpReason::NonFinite {
                    what: "a joint position",
                });
            }
            if !qd[i].is_finite() {
                return Err(BlowUpReason::NonFinite {
                    what: "a joint velocity",
                });
            }
            if q[i].abs() > self.limits.max_abs_q {
                return Err(BlowUpReason::Position {
                    joint: i + 1,
                    value: q[i],
                    bound: self.limits.max_abs_q,
                });
            }
            if qd[i].abs() > self.limits.max_abs_qd {
                return Err(BlowUpReason::Velocity {
                    joint: i + 1,
                    value: qd[i],
                    bound: self.limits.max_abs_qd,
                });
            }
        }
        let (kin, pot) = (arm.kinetic_energy(q, qd), arm.potential_energy(q));
        let e = kin + pot;
        if !e.is_finite() {
            return Err(BlowUpReason::NonFinite {
                what: "the total energy",
            });
        }
        if e.abs() > self.energy_bound {
            return Err(BlowUpReason::Energy {
                energy: e,
                bound: self.energy_bound,
            });
        }
        Ok((kin, pot))
    }
}

/// Runs a simulation of `arm` driven by `input` as `config` says.
///
/// The configuration is validated first. A failure during the run (torque input error,
/// forward dynamics error, blow-up, rk45 step limits) returns an error holding the samples
/// computed until then. No allocation happens per step: the trajectory is reserved up front.
pub fn simulate<const N: usize, D, I>(
    arm: &D,
    input: &I,
    config: &SimConfig<N>,
) -> Result<Trajectory<N>, SimError<N>>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    config.validate()?;
    let n = config.steps();
    let system = System::new(arm, input, config.friction);
    let mut run = Run {
        traj: Trajectory::with_capacity(
            arm.model_name(),
            arm.joint_names(),
            config.integrator,
            n + 1,
        )
        .with_dof(arm.dof()),
        stats: IntegratorStats::default(),
        guard: Guard {
            limits: config.limits,
            energy_bound: f64::INFINITY,
        },
    };
    let (q0, qd0) = (config.q0, config.qd0);
    let (k0, p0) = (arm.kinetic_energy(&q0, &qd0), arm.potential_energy(&q0));
    run.guard.energy_bound = config
        .limits
        .energy_floor
        .max(config.limits.energy_factor * (k0.abs() + p0.abs()));
    if let Err(reason) = run.guard.check(arm, &q0, &qd0) {
        return Err(run.blow_up(0.0, 0, reason));
    }
    if config.integrator.is_adaptive() {
        run_adaptive(&system, config, n, run)
    } else {
        run_fixed(&system, config, n, run)
    }
}

/// The state of a run in progress.
struct Run<const N: usize> {
    traj: Trajectory<N>,
    stats: IntegratorStats,
    guard: Guard,
}

impl<const N: usize> Run<N> {
    fn finish(mut self) -> Trajectory<N> {
        self.traj.set_stats(self.stats);
        self.traj
    }

    fn blow_up(self, t: f64, step: usize, reason: BlowUpReason) -> SimError<N> {
        SimError::BlowUp {
            t,
            step,
            reason,
            trajectory: Box::new(self.finish()),
        }
    }

    fn failed(self, t: f64, step: usize, e: StepError) -> SimError<N> {
        match e {
            StepError::Input(source) => SimError::Input {
                t,
                step,
                source,
                trajectory: Box::new(self.finish()),
            },
            // Finite inputs giving non-finite output: the state has run away.
            StepError::Dynamics(DynamicsError::NonFinite { what, .. }) => {
                self.blow_up(t, step, BlowUpReason::NonFinite { what })
            }
            StepError::Dynamics(source) => SimError::Dynamics {
                t,
                step,
                source,
                trajectory: Box::new(self.finish()),
            },
        }
    }

    /// Evaluates and records the sample `i` at `(t, q, qd)` with known energies; returns qdd.
    #[inline]
    fn record<D, I>(
        &mut self,
        system: &System<'_, N, D, I>,
        t: f64,
        state: &State<N>,
        energies: (f64, f64),
    ) -> Result<SVector<f64, N>, StepError>
    where
        D: Dynamics<N> + ?Sized,
        I: TorqueInput<N> + ?Sized,
    {
        self.stats.function_evaluations += 1;
        let (tau, qdd) = system.evaluate(t, &state.0, &state.1)?;
        self.traj.push(Sample {
            t,
            q: state.0,
            qd: state.1,
            qdd,
            tau,
            kinetic_energy: energies.0,
            potential_energy: energies.1,
        });
        Ok(qdd)
    }
}

fn stages(kind: IntegratorKind) -> usize {
    match kind {
        IntegratorKind::Rk4 => 3,
        IntegratorKind::Rk45 => 6,
        _ => 0,
    }
}

fn run_fixed<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    config: &SimConfig<N>,
    n: usize,
    mut run: Run<N>,
) -> Result<Trajectory<N>, SimError<N>>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let dt = config.dt;
    let arm = system.arm;
    let mut state = (config.q0, config.qd0);
    let mut energies = (
        arm.kinetic_energy(&state.0, &state.1),
        arm.potential_energy(&state.0),
    );
    let extra = stages(config.integrator);
    for i in 0..=n {
        let t = i as f64 * dt;
        let a = match run.record(system, t, &state, energies) {
            Ok(a) => a,
            Err(e) => return Err(run.failed(t, i, e)),
        };
        if i == n {
            break;
        }
        let before = state.1;
        state = match fixed_step_from(config.integrator, system, t, &state.0, &state.1, &a, dt) {
            Ok(s) => s,
            Err(e) => return Err(run.failed(t, i, e)),
        };
        run.stats.accepted_steps += 1;
        run.stats.function_evaluations += extra;
        let t_next = (i + 1) as f64 * dt;
        if system.friction == FrictionModel::StickSlip {
            if let Err(e) = land_sticking(system, t_next, &before, &mut state) {
                return Err(run.failed(t_next, i + 1, e));
            }
        }
        energies = match run.guard.check(arm, &state.0, &state.1) {
            Ok(e) => e,
            Err(reason) => return Err(run.blow_up(t_next, i + 1, reason)),
        };
    }
    Ok(run.finish())
}

/// Joints with Coulomb friction whose velocity went from nonzero to zero or through zero
/// between `before` and `after`.
fn crossings<'a, const N: usize>(
    coulomb: &'a SVector<f64, N>,
    before: &'a SVector<f64, N>,
    after: &'a SVector<f64, N>,
) -> impl Iterator<Item = usize> + 'a {
    (0..N).filter(move |&i| {
        coulomb[i] > 0.0
            && before[i] != 0.0
            && (after[i] == 0.0 || after[i].signum() != before[i].signum())
    })
}

/// Stick-slip after a fixed step: a joint whose velocity crossed zero during the step and
/// that would stick at the new state (its holding torque within its Coulomb level) lands on
/// exactly zero velocity, where the law then holds it.
fn land_sticking<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    before: &SVector<f64, N>,
    state: &mut State<N>,
) -> Result<(), StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let (_, coulomb) = system.arm.friction_coefficients();
    let crossed: Vec<usize> = crossings(&coulomb, before, &state.1).collect();
    for i in crossed {
        let tau = system.input.try_torque(t, &state.0, &state.1)?;
        if would_stick(system.arm, &state.0, &state.1, &tau, i)? {
            state.1[i] = 0.0;
        }
    }
    settle_slow(system, t, state).map(|_| ())
}

/// Speed (rad/s or m/s) below which a sliding joint with Coulomb friction that would stick
/// is taken to be at rest (the band of Karnopp's model).
pub const STICK_BAND: f64 = 1e-6;

/// Sets to zero the velocity of every sliding joint with Coulomb friction slower than
/// [`STICK_BAND`] that would stick at `state`; returns whether any did.
fn settle_slow<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    state: &mut State<N>,
) -> Result<bool, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let (_, coulomb) = system.arm.friction_coefficients();
    let mut settled = false;
    for i in 0..N {
        let v = state.1[i];
        if coulomb[i] > 0.0 && v != 0.0 && v.abs() <= STICK_BAND {
            let tau = system.input.try_torque(t, &state.0, &state.1)?;
            if would_stick(system.arm, &state.0, &state.1, &tau, i)? {
                state.1[i] = 0.0;
                settled = true;
            }
        }
    }
    Ok(settled)
}

/// rk45 under stick-slip: the earliest zero crossing of a sliding joint's velocity within an
/// accepted step (by bisection on the dense output), as a fraction of the step and the
/// joint. A velocity that ends the step within `atol` of zero and shrinking counts as a
/// crossing at the end, so that a step size aimed at the crossing lands there.
fn first_crossing<const N: usize>(
    coulomb: &SVector<f64, N>,
    y0: &State<N>,
    y1: &State<N>,
    dense: &Dense<N>,
    atol: f64,
) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for i in 0..N {
        if coulomb[i] <= 0.0 || y0.1[i] == 0.0 {
            continue;
        }
        let s0 = y0.1[i].signum();
        let crossed = y1.1[i] == 0.0 || y1.1[i].signum() != s0;
        let theta = if crossed {
            let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if dense.at(mid).1[i] * s0 > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            hi
        } else if y1.1[i].abs() <= atol && y1.1[i].abs() < y0.1[i].abs() {
            1.0
        } else {
            continue;
        };
        if best.is_none_or(|(b, _)| theta < b) {
            best = Some((theta, i));
        }
    }
    best
}

/// The linear estimate of where a rejected trial's sliding joint velocities first cross
/// zero, as a fraction of the trial step.
fn crossing_estimate<const N: usize>(
    coulomb: &SVector<f64, N>,
    y0: &SVector<f64, N>,
    y1: &SVector<f64, N>,
) -> Option<f64> {
    crossings(coulomb, y0, y1)
        .map(|i| y0[i] / (y0[i] - y1[i]))
        .fold(None, |acc: Option<f64>, th| {
            Some(acc.map_or(th, |a| a.min(th)))
        })
}

/// Hairer's initial step guess (one extra evaluation).
fn initial_step<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    y0: &State<N>,
    f0: &State<N>,
    config: &SimConfig<N>,
) -> Result<f64, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let zero = (SVector::zeros(), SVector::zeros());
    let tols = (config.rtol, config.atol);
    let dof = system.arm.dof();
    let d0 = error_norm(y0, y0, y0, tols, dof);
    let d1 = error_norm(f0, y0, y0, tols, dof);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let h0 = h0.min(config.duration);
    let y1 = comb(y0, h0, &[(1.0, f0)]);
    let f1 = deriv(system, h0, &y1)?;
    let diff = comb(&zero, 1.0 / h0, &[(1.0, &f1), (-1.0, f0)]);
    let d2 = error_norm(&diff, y0, y0, tols, dof);
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / 5.0)
    };
    Ok((100.0 * h0).min(h1))
}

fn run_adaptive<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    config: &SimConfig<N>,
    n: usize,
    mut run: Run<N>,
) -> Result<Trajectory<N>, SimError<N>>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let arm = system.arm;
    let dt = config.dt;
    let t_end = n as f64 * dt;
    let mut y = (config.q0, config.qd0);
    let e0 = (arm.kinetic_energy(&y.0, &y.1), arm.potential_energy(&y.0));
    let a0 = match run.record(system, 0.0, &y, e0) {
        Ok(a) => a,
        Err(e) => return Err(run.failed(0.0, 0, e)),
    };
    let mut k1 = (y.1, a0);
    let mut h = match config.initial_step {
        Some(h) => h,
        None => {
            run.stats.function_evaluations += 1;
            match initial_step(system, &y, &k1, config) {
                Ok(h) => h,
                Err(e) => return Err(run.failed(0.0, 0, e)),
            }
        }
    };
    let mut t = 0.0_f64;
    let mut next = 1_usize;
    let mut last_rejected = false;
    let mut steps = 0_usize;
    let stick_slip = system.friction == FrictionModel::StickSlip;
    let (_, coulomb) = arm.friction_coefficients();
    while next <= n {
        if steps >= config.max_steps {
            let trajectory = Box::new(run.finish());
            return Err(SimError::StepLimit {
                t,
                steps,
                trajectory,
            });
        }
        steps += 1;
        h = h.min(config.max_step);
        let last = t + h >= t_end;
        if last {
            h = t_end - t;
        }
        if h <= 16.0 * f64::EPSILON * t.abs().max(dt) {
            let trajectory = Box::new(run.finish());
            return Err(SimError::StepTooSmall { t, h, trajectory });
        }
        let t_new = if last { t_end } else { t + h };
        run.stats.function_evaluations += 6;
        let trial = match dp_stages(system, t, &y, &k1, h) {
            Ok(s) => Some(s),
            // A trial step that overflows is rejected and retried smaller.
            Err(StepError::Dynamics(DynamicsError::NonFinite { .. })) => None,
            Err(e) => return Err(run.failed(t, next, e)),
        };
        let err = trial
            .as_ref()
            .map(|s| error_norm(&s.err, &y, &s.y, (config.rtol, config.atol), arm.dof()))
            .unwrap_or(f64::INFINITY);
        let (s, err) = match trial {
            Some(s) if err <= 1.0 => (s, err),
            _ => {
                run.stats.rejected_steps += 1;
                let mut factor = if err.is_finite() {
                    (config.safety * err.powf(-0.2)).max(config.min_factor)
                } else {
                    config.min_factor
                };
                // Stick-slip: a trial through a velocity zero crossing sees the friction
                // jump; aim the next trial at the crossing instead of shrinking blindly.
                if let Some(theta) = trial
                    .as_ref()
                    .filter(|_| stick_slip)
                    .and_then(|s| crossing_estimate(&coulomb, &y.1, &s.y.1))
                {
                    factor = theta.clamp(1e-3, 0.95);
                }
                h *= factor.min(1.0);
                last_rejected = true;
                continue;
            }
        };
        run.stats.accepted_steps += 1;
        if let Err(reason) = run.guard.check(arm, &s.y.0, &s.y.1) {
            return Err(run.blow_up(t_new, next, reason));
        }
        // Only steps that contain a sample (or may hold a stick-slip event) need the dense
        // output coefficients.
        let dense = (stick_slip || next as f64 * dt <= t_new).then(|| Dense::new(&y, &s, h));
        // The step's end, or the first zero crossing of a sliding joint's velocity in it:
        // there the joint's velocity is exactly zero and the step ends (an event).
        let mut end = (t_new, s.y, false);
        if let Some((theta, i)) = dense
            .as_ref()
            .filter(|_| stick_slip)
            .and_then(|d| first_crossing(&coulomb, &y, &s.y, d, config.atol))
        {
            let (te, mut ye) = match &dense {
                Some(d) if theta < 1.0 => (t + theta * h, d.at(theta)),
                _ => (t_new, s.y),
            };
            ye.1[i] = 0.0;
            end = (te, ye, true);
        }
        // A sliding joint barely moving that would stick lands at rest too: the step size
        // need not resolve each of its tiny zero crossings.
        if stick_slip {
            match settle_slow(system, end.0, &mut end.1) {
                Ok(settled) => end.2 |= settled,
                Err(e) => return Err(run.failed(end.0, next, e)),
            }
        }
        if let Some(dense) = dense.as_ref().filter(|_| next as f64 * dt <= end.0) {
            while next <= n {
                let ts = next as f64 * dt;
                if ts > end.0 {
                    break;
                }
                // The step's own end point needs no interpolation.
                let ys = if next == n || ts == end.0 {
                    end.1
                } else {
                    dense.at(((ts - t) / h).clamp(0.0, 1.0))
                };
                let energies = match run.guard.check(arm, &ys.0, &ys.1) {
                    Ok(e) => e,
                    Err(reason) => return Err(run.blow_up(ts, next, reason)),
                };
                if let Err(e) = run.record(system, ts, &ys, energies) {
                    return Err(run.failed(ts, next, e));
                }
                next += 1;
            }
        }
        t = end.0;
        y = end.1;
        k1 = if end.2 {
            run.stats.function_evaluations += 1;
            match deriv(system, t, &y) {
                Ok(k) => k,
                Err(e) => return Err(run.failed(t, next, e)),
            }
        } else {
            s.k[6]
        };
        let grow = if err == 0.0 {
            config.max_factor
        } else {
            (config.safety * err.powf(-0.2)).clamp(config.min_factor, config.max_factor)
        };
        h *= if last_rejected { grow.min(1.0) } else { grow };
        last_rejected = false;
    }
    Ok(run.finish())
}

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
//!
//! # Code
//!
//! This module holds [`simulate`], the right-hand side [`System`] and what every run shares
//! (samples, blow-up checks, failures); `config` the configuration and its checks, `error`
//! the failures, `fixed` the fixed-step schemes and their loop, `dopri` Dormand-Prince with
//! its loop, `stick_slip` the landing at rest and the zero-crossing events. The scheme
//! names ([`IntegratorKind`]) live outside, in a module that the trajectories share.

mod config;
mod dopri;
mod error;
mod fixed;
mod stick_slip;
mod stop_events;
mod system;

use nalgebra::SVector;

use crate::dynamics::Dynamics;
use crate::forward::DynamicsError;
use crate::input::TorqueInput;
use crate::trajectory::{IntegratorStats, Sample, Trajectory, Work};

pub use crate::forward::FrictionModel;
pub use crate::scheme::{IntegratorKind, UnknownIntegrator};
pub use config::{BlowUpLimits, ConfigError, MAX_SAMPLES, SimConfig};
pub use error::{BlowUpReason, SimError, StepError};
pub use fixed::{lecture_euler_step, rk4_step, step};
pub use stick_slip::STICK_BAND;
pub use system::System;
use system::{Energies, Power};

/// A state `(q, qd)`: joint positions and velocities.
pub type State<const N: usize> = (SVector<f64, N>, SVector<f64, N>);

/// Blow-up checks on one state, and its energies.
struct Guard {
    limits: BlowUpLimits,
    energy_bound: f64,
}

impl Guard {
    /// The bounds and the energy of one state: its energies.
    fn check<const N: usize, D: Dynamics<N> + ?Sized>(
        &self,
        arm: &D,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<Energies, BlowUpReason> {
        self.check_bounds(q, qd)?;
        self.check_energy((arm.kinetic_energy(q, qd), arm.potential_energy(q)))
    }

    /// The positions and velocities of one state: finite and within their bounds.
    #[inline(always)]
    fn check_bounds<const N: usize>(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<(), BlowUpReason> {
        // One comparison a number, without branches: false for NaN, and for infinity too
        // since the bounds are taken at most f64::MAX; the reason only when one fails.
        let (max_q, max_qd) = (
            self.limits.max_abs_q.min(f64::MAX),
            self.limits.max_abs_qd.min(f64::MAX),
        );
        let within = (0..N).fold(true, |ok, i| {
            ok & (q[i].abs() <= max_q) & (qd[i].abs() <= max_qd)
        });
        if within {
            Ok(())
        } else {
            Err(self.out_of_bounds(q, qd))
        }
    }

    /// Why [`Guard::check_bounds`] failed: the first joint's first fault.
    #[cold]
    fn out_of_bounds<const N: usize>(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> BlowUpReason {
        for i in 0..N {
            if !q[i].is_finite() {
                return BlowUpReason::NonFinite {
                    what: "a joint position",
                };
            }
            if !qd[i].is_finite() {
                return BlowUpReason::NonFinite {
                    what: "a joint velocity",
                };
            }
            if q[i].abs() > self.limits.max_abs_q {
                return BlowUpReason::Position {
                    joint: i + 1,
                    value: q[i],
                    bound: self.limits.max_abs_q,
                };
            }
            if qd[i].abs() > self.limits.max_abs_qd {
                return BlowUpReason::Velocity {
                    joint: i + 1,
                    value: qd[i],
                    bound: self.limits.max_abs_qd,
                };
            }
        }
        unreachable!("a state out of bounds has a joint out of bounds")
    }

    /// The energies `(T, P)` of a state within its bounds: a finite total within the bound.
    #[inline(always)]
    fn check_energy(&self, (kin, pot): Energies) -> Result<Energies, BlowUpReason> {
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

/// Why a sample could not be recorded.
enum SampleError {
    /// Its state has blown up (its energy).
    BlowUp(BlowUpReason),
    /// Its evaluation failed.
    Step(StepError),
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
    let system = System::new(arm, input, config.friction).with_stops(config.stops);
    let mut run = Run {
        trajectory: Trajectory::with_capacity(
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
        work: Work::default(),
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
    let start = match stop_events::initial(&system, &mut run, &(q0, qd0)) {
        Ok(s) => s,
        Err(e) => return Err(run.failed(0.0, 0, e)),
    };
    if config.integrator.is_adaptive() {
        dopri::run_adaptive(&system, config, start, n, run)
    } else {
        fixed::run_fixed(&system, config, start, n, run)
    }
}

/// The state of a run in progress.
struct Run<const N: usize> {
    trajectory: Trajectory<N>,
    stats: IntegratorStats,
    guard: Guard,
    /// The energy exchanged so far.
    work: Work,
}

impl<const N: usize> Run<N> {
    fn finish(mut self) -> Trajectory<N> {
        self.trajectory.set_stats(self.stats);
        self.trajectory.set_work(self.work);
        self.trajectory
    }

    /// Adds `h` times a weighted power to the work.
    #[inline(always)]
    fn add_work(&mut self, h: f64, (input, friction): Power) {
        self.work.input += h * input;
        self.work.friction += h * friction;
    }

    fn blow_up(self, t: f64, step: usize, reason: BlowUpReason) -> SimError<N> {
        SimError::BlowUp {
            t,
            step,
            reason,
            trajectory: Box::new(self.finish()),
        }
    }

    fn sample_failed(self, t: f64, step: usize, e: SampleError) -> SimError<N> {
        match e {
            SampleError::BlowUp(reason) => self.blow_up(t, step, reason),
            SampleError::Step(e) => self.failed(t, step, e),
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
            StepError::Dynamics(mut source) => {
                // A padded arm's extra joints are no part of the state a user knows.
                let dof = self.trajectory.dof();
                match &mut source {
                    DynamicsError::NotPositiveDefinite { q }
                    | DynamicsError::NotSymmetric { q, .. } => q.truncate(dof),
                    DynamicsError::NonFinite { .. } => {}
                }
                SimError::Dynamics {
                    t,
                    step,
                    source,
                    trajectory: Box::new(self.finish()),
                }
            }
        }
    }

    /// Evaluates and records the sample at `(t, q, qd)`, whose positions and velocities have
    /// passed their checks ([`Guard::check_bounds`]); its energies too, and unless
    /// `first` (the run's start, checked before) whether they have blown up, which comes
    /// before any failure of the evaluation. Returns qdd and the power there.
    #[inline(always)]
    fn sample<D, I>(
        &mut self,
        system: &System<'_, N, D, I>,
        t: f64,
        state: &State<N>,
        first: bool,
    ) -> Result<(SVector<f64, N>, Power), SampleError>
    where
        D: Dynamics<N> + ?Sized,
        I: TorqueInput<N> + ?Sized,
    {
        let (evaluation, energies) = system.evaluate_with_energies(t, &state.0, &state.1, true);
        let energies = if first {
            energies
        } else {
            self.guard
                .check_energy(energies)
                .map_err(SampleError::BlowUp)?
        };
        self.stats.function_evaluations += 1;
        let (tau, qdd) = evaluation.map_err(SampleError::Step)?;
        self.trajectory.push(Sample {
            t,
            q: state.0,
            qd: state.1,
            qdd,
            tau,
            kinetic_energy: energies.0,
            potential_energy: energies.1,
        });
        Ok((qdd, system.power(&tau, &state.1)))
    }
}

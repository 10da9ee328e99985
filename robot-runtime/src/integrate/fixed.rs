//! The fixed-step schemes: the lecture's Euler, explicit and semi-implicit Euler, RK4, and
//! their run loop.

use nalgebra::SVector;

use super::dopri::dp_stages;
use super::stick_slip::land_sticking;
use super::{IntegratorKind, Run, SimConfig, SimError, State, StepError, System};
use crate::dynamics::Dynamics;
use crate::forward::FrictionModel;
use crate::input::TorqueInput;
use crate::trajectory::Trajectory;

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
            return dp_stages(system, t, &(*q, *qd), &k1, dt).map(|s| s.end_state);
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

/// Right-hand side evaluations of one step besides the one at its start (which gives the
/// sample its `tau` and `qdd`).
fn extra_evaluations(kind: IntegratorKind) -> usize {
    match kind {
        IntegratorKind::Rk4 => 3,
        IntegratorKind::Rk45 => 6,
        _ => 0,
    }
}

pub(super) fn run_fixed<const N: usize, D, I>(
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
    let extra = extra_evaluations(config.integrator);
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

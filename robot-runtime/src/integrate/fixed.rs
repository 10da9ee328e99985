//! The fixed-step schemes: the lecture's Euler, explicit and semi-implicit Euler, RK4, and
//! their run loop.

use nalgebra::SVector;

use super::dopri::dp_stages;
use super::stick_slip::land_sticking;
use super::stop_events::{self, fixed_step_contact};
use super::{IntegratorKind, Power, Run, SimConfig, SimError, State, StepError, System};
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
            return dp_stages(system, t, &(*q, *qd), (&k1, (0.0, 0.0)), dt).map(|s| s.end_state);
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
    // The same stages and weights as [`rk4_with_work`], without the power.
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

/// One RK4 step from `(q, qd)` with the acceleration and power `(a1, p1)` there: the new
/// state, and the power integrated over the step with RK4's own weights.
#[inline(always)]
fn rk4_with_work<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    (q, qd): (&SVector<f64, N>, &SVector<f64, N>),
    (a1, p1): (&SVector<f64, N>, Power),
    h: f64,
) -> Result<(State<N>, Power), StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let half = 0.5 * h;
    let (q2, qd2) = (q + qd * half, qd + a1 * half);
    let (a2, p2) = system.accel_power(t + half, &q2, &qd2)?;
    let (q3, qd3) = (q + qd2 * half, qd + a2 * half);
    let (a3, p3) = system.accel_power(t + half, &q3, &qd3)?;
    let (q4, qd4) = (q + qd3 * h, qd + a3 * h);
    let (a4, p4) = system.accel_power(t + h, &q4, &qd4)?;
    let sixth = h / 6.0;
    let q_new = q + (qd + (qd2 + qd3) * 2.0 + qd4) * sixth;
    let qd_new = qd + (a1 + (a2 + a3) * 2.0 + a4) * sixth;
    let work = (
        (p1.0 + 2.0 * (p2.0 + p3.0) + p4.0) * sixth,
        (p1.1 + 2.0 * (p2.1 + p3.1) + p4.1) * sixth,
    );
    Ok(((q_new, qd_new), work))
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

/// Most contacts with joint stops located within one step; past them (a joint a stop keeps
/// pushing off and the dynamics back on, within rounding), the rest of the step is taken
/// whole and any joint beyond its stop is put on it at the end.
const MAX_CONTACTS_PER_STEP: usize = 16;

/// A part of a step: from `(t, state)`, with the acceleration and power there, for `h`.
struct Piece<const N: usize> {
    t: f64,
    state: State<N>,
    accel: SVector<f64, N>,
    power: Power,
    h: f64,
}

pub(super) fn run_fixed<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    config: &SimConfig<N>,
    start: State<N>,
    n: usize,
    run: Run<N>,
) -> Result<Trajectory<N>, SimError<N>>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    // RK4 under the exact friction law without stops, the common case, in a loop of its
    // own: what it does not need is compiled out of it.
    let plain = config.integrator == IntegratorKind::Rk4
        && !system.stops.is_active()
        && system.friction == FrictionModel::Exact;
    if plain {
        fixed_loop::<true, N, D, I>(system, config, start, n, run)
    } else {
        fixed_loop::<false, N, D, I>(system, config, start, n, run)
    }
}

/// The loop of [`run_fixed`]; `PLAIN`: RK4 under the exact friction law without stops.
#[inline(always)]
fn fixed_loop<const PLAIN: bool, const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    config: &SimConfig<N>,
    start: State<N>,
    n: usize,
    mut run: Run<N>,
) -> Result<Trajectory<N>, SimError<N>>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    // Under PLAIN the system's law and stops are constants the compiler folds.
    let plain_system;
    let system = if PLAIN {
        plain_system = System {
            friction: FrictionModel::Exact,
            stops_active: false,
            ..*system
        };
        &plain_system
    } else {
        system
    };
    let dt = config.dt;
    let mut state = start;
    let kind = if PLAIN {
        IntegratorKind::Rk4
    } else {
        config.integrator
    };
    let extra = extra_evaluations(kind);
    let stops = !PLAIN && system.stops.is_active();
    let stick_slip = !PLAIN && system.friction == FrictionModel::StickSlip;
    // First-order schemes integrate the power by the trapezoidal rule over each step: the
    // half at the step's end is added once the end's power is known (the next sample).
    let mut pending_half = 0.0;
    for i in 0..=n {
        let t = i as f64 * dt;
        // The sample's energies are the blow-up check's (the positions and velocities were
        // checked at the end of the step).
        let (a, power) = match run.sample(system, t, &state, i == 0) {
            Ok(x) => x,
            Err(e) => return Err(run.sample_failed(t, i, e)),
        };
        run.add_work(pending_half, power);
        if i == n {
            break;
        }
        let step = if stops {
            let piece = Piece {
                t,
                state,
                accel: a,
                power,
                h: dt,
            };
            advance(system, kind, piece, &mut run)
        } else {
            // Without stops a step is one piece.
            piece_step(system, kind, (t, &state), (&a, power), dt).map(|(end, work, half)| {
                run.add_work(1.0, work);
                (end, state.1, half)
            })
        };
        let (next, before, half) = match step {
            Ok(x) => x,
            Err(e) => return Err(run.failed(t, i, e)),
        };
        state = next;
        pending_half = half;
        run.stats.accepted_steps += 1;
        run.stats.function_evaluations += extra;
        let t_next = (i + 1) as f64 * dt;
        if stick_slip {
            if let Err(e) = land_sticking(system, t_next, &before, &mut state) {
                return Err(run.failed(t_next, i + 1, e));
            }
        }
        if let Err(reason) = run.guard.check_bounds(&state.0, &state.1) {
            return Err(run.blow_up(t_next, i + 1, reason));
        }
    }
    Ok(run.finish())
}

/// One fixed step, cut at each contact with a joint stop: the new state, the velocities at
/// the start of the last piece (for stick-slip's landing), and the half-length of the last
/// piece whose end power the caller adds (first-order schemes; 0 for RK4).
fn advance<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    kind: IntegratorKind,
    mut piece: Piece<N>,
    run: &mut Run<N>,
) -> Result<(State<N>, SVector<f64, N>, f64), StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let stops = system.stops.is_active().then_some(&system.stops);
    let mut contacts = 0;
    loop {
        let start = (piece.t, &piece.state);
        let (end, work, half) =
            piece_step(system, kind, start, (&piece.accel, piece.power), piece.h)?;
        let contact = stops.and_then(|s| fixed_step_contact(s, &piece.state, &end, piece.h));
        let Some((theta, joints)) = contact else {
            run.add_work(1.0, work);
            return Ok((end, piece.state.1, half));
        };
        if contacts >= MAX_CONTACTS_PER_STEP {
            // Put the joints on their stops at the step's end (a projection: energy only
            // falls) rather than cut the step ever finer.
            run.add_work(1.0, work);
            let after = stop_events::hit(system, run, piece.t + piece.h, &end, &joints)?;
            return Ok((after, piece.state.1, half));
        }
        contacts += 1;
        // Step to the contact, hit the stop there, and take the rest of the step from it.
        let h = theta * piece.h;
        let t = piece.t + h;
        let start = (piece.t, &piece.state);
        let (at, work, half) = piece_step(system, kind, start, (&piece.accel, piece.power), h)?;
        run.add_work(1.0, work);
        if half > 0.0 {
            let p_end = system.power_at(t, &at.0, &at.1)?;
            run.add_work(half, p_end);
        }
        let after = stop_events::hit(system, run, t, &at, &joints)?;
        run.stats.function_evaluations += 1;
        let (accel, power) = system.accel_power(t, &after.0, &after.1)?;
        piece = Piece {
            t,
            state: after,
            accel,
            power,
            h: piece.h - h,
        };
        if piece.h <= 0.0 {
            return Ok((after, after.1, 0.0));
        }
    }
}

/// One step of `kind` of length `h` from `(t, state)`, with the acceleration and power
/// there: the new state, the work done so far over it, and for the first-order schemes the
/// half-length whose end power is still to be added (0 for RK4, whose quadrature is
/// complete).
#[inline(always)]
fn piece_step<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    kind: IntegratorKind,
    (t, state): (f64, &State<N>),
    (accel, power): (&SVector<f64, N>, Power),
    h: f64,
) -> Result<(State<N>, Power, f64), StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let (q, qd) = (&state.0, &state.1);
    if kind == IntegratorKind::Rk4 {
        let (state, work) = rk4_with_work(system, t, (q, qd), (accel, power), h)?;
        return Ok((state, work, 0.0));
    }
    let state = fixed_step_from(kind, system, t, q, qd, accel, h)?;
    let half = 0.5 * h;
    Ok((state, (half * power.0, half * power.1), half))
}

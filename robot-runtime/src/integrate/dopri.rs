//! Adaptive Dormand-Prince 5(4): the tableau, one trial step, the error norm, the dense
//! output, the initial step guess and the run loop with error control (and stick-slip
//! events).

use nalgebra::SVector;

use super::stick_slip::{crossing_estimate, first_crossing, settle_slow};
use super::stop_events::{self, dense_contact};
use super::{Energies, Power, Run, SimConfig, SimError, State, StepError, System};
use crate::dynamics::Dynamics;
use crate::forward::{DynamicsError, FrictionModel};
use crate::input::TorqueInput;
use crate::trajectory::Trajectory;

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

/// One Dormand-Prince trial step.
pub(super) struct DpStep<const N: usize> {
    /// The fifth-order state at the end of the step.
    pub(super) end_state: State<N>,
    /// The stage derivatives `k1..k7` (`k7` is the derivative at `end_state`: FSAL); the
    /// dense output needs them.
    stages: [State<N>; 7],
    /// The power at each stage (`p7` at `end_state`).
    powers: [Power; 7],
    /// The energies `(T, P)` at `end_state` (computed with its stage, for the blow-up check).
    end_energies: Energies,
    /// The fifth-order minus the fourth-order solution, the local error estimate.
    error: State<N>,
}

/// `y + h * sum(c_i k_i)` over the `(c_i, k_i)` of `terms`: a stage's state, or (from a
/// zero `y`) a weighted sum of stage derivatives.
#[inline]
fn weighted_sum<const N: usize>(y: &State<N>, h: f64, terms: &[(f64, &State<N>)]) -> State<N> {
    let mut out = *y;
    for (c, k) in terms {
        out.0 += k.0 * (c * h);
        out.1 += k.1 * (c * h);
    }
    out
}

/// The derivative `(qd, qdd)` of the state `y = (q, qd)` at time `t`, and the power there.
#[inline]
fn state_derivative<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    y: &State<N>,
) -> Result<(State<N>, Power), StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let (qdd, power) = system.accel_power(t, &y.0, &y.1)?;
    Ok(((y.1, qdd), power))
}

/// [`state_derivative`] at a stage inside a step: a joint resting on a stop at the step's
/// start stays on it through every stage (its release, if the torque holding it turns
/// within the step, is an event located afterwards), so that the stages agree and no
/// weighted sum of them pushes the joint into its stop.
#[inline]
fn stage_derivative<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    y: &State<N>,
) -> Result<(State<N>, Power), StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let (qdd, power) = system.accel_power_with(t, &y.0, &y.1, false)?;
    Ok(((y.1, qdd), power))
}

/// The fifth-order weights of the stages (`b7 = 0`), for the power integrated over a step.
const B: [f64; 7] = [A71, 0.0, A73, A74, A75, A76, 0.0];

pub(super) fn dp_stages<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    t: f64,
    y: &State<N>,
    (k1, p1): (&State<N>, Power),
    h: f64,
) -> Result<DpStep<N>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let (k2, p2) = stage_derivative(system, t + C2 * h, &weighted_sum(y, h, &[(A21, k1)]))?;
    let (k3, p3) = stage_derivative(
        system,
        t + C3 * h,
        &weighted_sum(y, h, &[(A31, k1), (A32, &k2)]),
    )?;
    let y4 = weighted_sum(y, h, &[(A41, k1), (A42, &k2), (A43, &k3)]);
    let (k4, p4) = stage_derivative(system, t + C4 * h, &y4)?;
    let y5 = weighted_sum(y, h, &[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]);
    let (k5, p5) = stage_derivative(system, t + C5 * h, &y5)?;
    let y6 = weighted_sum(
        y,
        h,
        &[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
    );
    let (k6, p6) = stage_derivative(system, t + h, &y6)?;
    let y_new = weighted_sum(
        y,
        h,
        &[(A71, k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
    );
    let (k7, p7, end_energies) = {
        let (qdd, power, energies) =
            system.accel_power_energies_with(t + h, &y_new.0, &y_new.1, false)?;
        ((y_new.1, qdd), power, energies)
    };
    let zero = (SVector::zeros(), SVector::zeros());
    let error = weighted_sum(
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
        end_state: y_new,
        stages: [*k1, k2, k3, k4, k5, k6, k7],
        powers: [p1, p2, p3, p4, p5, p6, p7],
        end_energies,
        error,
    })
}

impl<const N: usize> DpStep<N> {
    /// The power integrated over the whole step with the fifth-order weights.
    fn work(&self, h: f64) -> Power {
        let mut w = (0.0, 0.0);
        for (b, p) in B.iter().zip(&self.powers) {
            w.0 += b * p.0;
            w.1 += b * p.1;
        }
        (w.0 * h, w.1 * h)
    }
}

/// The power integrated over the first fraction `theta` of a step (one cut at an event) on
/// its dense output, by 3-point Gauss-Legendre (exact for polynomials of degree 5).
fn partial_work<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    dense: &Dense<N>,
    (t, h): (f64, f64),
    theta: f64,
) -> Result<Power, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let r = 0.5 * (0.6_f64).sqrt();
    let mut w = (0.0, 0.0);
    for (x, weight) in [
        (0.5 - r, 5.0 / 18.0),
        (0.5, 8.0 / 18.0),
        (0.5 + r, 5.0 / 18.0),
    ] {
        let th = theta * x;
        let (q, qd) = dense.at(th);
        let p = system.power_at(t + th * h, &q, &qd)?;
        w.0 += weight * p.0;
        w.1 += weight * p.1;
    }
    let len = theta * h;
    Ok((w.0 * len, w.1 * len))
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

/// Dense output of one accepted step: the coefficients `c1..c5` of Hairer's `CONTD5`
/// polynomial, `y(theta) = c1 + theta (c2 + (1 - theta) (c3 + theta (c4 + (1 - theta) c5)))`
/// (`c1` the state at the start, `c2` the step's increment).
pub(super) struct Dense<const N: usize> {
    coefficients: [State<N>; 5],
}

impl<const N: usize> Dense<N> {
    fn new(y0: &State<N>, s: &DpStep<N>, h: f64) -> Self {
        let [k1, _, k3, k4, k5, k6, k7] = &s.stages;
        let c1 = *y0;
        let c2 = (s.end_state.0 - y0.0, s.end_state.1 - y0.1);
        let c3 = (k1.0 * h - c2.0, k1.1 * h - c2.1);
        let c4 = (c2.0 - k7.0 * h - c3.0, c2.1 - k7.1 * h - c3.1);
        let zero = (SVector::zeros(), SVector::zeros());
        let c5 = weighted_sum(
            &zero,
            h,
            &[(D1, k1), (D3, k3), (D4, k4), (D5, k5), (D6, k6), (D7, k7)],
        );
        Dense {
            coefficients: [c1, c2, c3, c4, c5],
        }
    }

    /// The state at fraction `theta` in [0, 1] of the step.
    pub(super) fn at(&self, theta: f64) -> State<N> {
        let t1 = 1.0 - theta;
        let [c1, c2, c3, c4, c5] = &self.coefficients;
        let polynomial =
            |a: &SVector<f64, N>,
             b: &SVector<f64, N>,
             c: &SVector<f64, N>,
             d: &SVector<f64, N>,
             e: &SVector<f64, N>| { a + (b + (c + (d + e * t1) * theta) * t1) * theta };
        (
            polynomial(&c1.0, &c2.0, &c3.0, &c4.0, &c5.0),
            polynomial(&c1.1, &c2.1, &c3.1, &c4.1, &c5.1),
        )
    }
}

/// Where in an accepted step a joint resting on a stop at its start would first leave it:
/// `None` if none would at the step's end; else the fraction of the step, by bisection on
/// the dense output (along which the resting joints stay exactly on their stops).
fn release_within<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    (t, h): (f64, f64),
    dense: &Dense<N>,
) -> Result<Option<f64>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let leaves = |theta: f64| {
        let (q, qd) = dense.at(theta);
        system.leaves_a_stop(t + theta * h, &q, &qd)
    };
    if !leaves(1.0)? {
        return Ok(None);
    }
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if leaves(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(hi))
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
    let y1 = weighted_sum(y0, h0, &[(1.0, f0)]);
    let (f1, _) = state_derivative(system, h0, &y1)?;
    let diff = weighted_sum(&zero, 1.0 / h0, &[(1.0, &f1), (-1.0, f0)]);
    let d2 = error_norm(&diff, y0, y0, tols, dof);
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / 5.0)
    };
    Ok((100.0 * h0).min(h1))
}

pub(super) fn run_adaptive<const N: usize, D, I>(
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
    let arm = system.arm;
    let dt = config.dt;
    let t_end = n as f64 * dt;
    let mut y = start;
    let (a0, mut p1) = match run.sample(system, 0.0, &y, true) {
        Ok(a) => a,
        Err(e) => return Err(run.sample_failed(0.0, 0, e)),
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
    let stops = system.stops.is_active().then_some(&system.stops);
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
        let trial = match dp_stages(system, t, &y, (&k1, p1), h) {
            Ok(s) => Some(s),
            // A trial step that overflows is rejected and retried smaller.
            Err(StepError::Dynamics(DynamicsError::NonFinite { .. })) => None,
            Err(e) => return Err(run.failed(t, next, e)),
        };
        let err = trial
            .as_ref()
            .map(|s| {
                error_norm(
                    &s.error,
                    &y,
                    &s.end_state,
                    (config.rtol, config.atol),
                    arm.dof(),
                )
            })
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
                    .and_then(|s| crossing_estimate(&coulomb, &y.1, &s.end_state.1))
                {
                    factor = theta.clamp(1e-3, 0.95);
                }
                h *= factor.min(1.0);
                last_rejected = true;
                continue;
            }
        };
        run.stats.accepted_steps += 1;
        let guard = &run.guard;
        let end_checked = guard
            .check_bounds(&s.end_state.0, &s.end_state.1)
            .and_then(|()| guard.check_energy(s.end_energies));
        if let Err(reason) = end_checked {
            return Err(run.blow_up(t_new, next, reason));
        }
        // Only steps that contain a sample (or may hold an event) need the dense output.
        let events = stick_slip || stops.is_some();
        let dense = (events || next as f64 * dt <= t_new).then(|| Dense::new(&y, &s, h));
        // The step's end, or the first event in it: a zero crossing of a sliding joint's
        // velocity (the joint's velocity is exactly zero there) or a contact with a joint
        // stop (an impact there); the step ends at it and the integration restarts.
        let mut end = (t_new, s.end_state, false);
        let friction_event = dense
            .as_ref()
            .filter(|_| stick_slip)
            .and_then(|d| first_crossing(&coulomb, &y, &s.end_state, d, config.atol));
        let stop_event = stops
            .zip(dense.as_ref())
            .and_then(|(st, d)| dense_contact(st, d));
        // A joint that rested on a stop through the step and would leave it at the end:
        // where the torque holding it turned (its stages kept it held, see
        // `stage_derivative`).
        let release = match dense
            .as_ref()
            .filter(|_| system.resting_on_stops(&y.0, &y.1))
        {
            Some(d) => match release_within(system, (t, h), d) {
                Ok(r) => r,
                Err(e) => return Err(run.failed(t, next, e)),
            },
            None => None,
        };
        let at = |theta: f64| match &dense {
            Some(d) if theta < 1.0 => (t + theta * h, d.at(theta)),
            _ => (t_new, s.end_state),
        };
        let mut cut = None;
        // The release, if it comes first, ends the step there (the restart releases it).
        let first_other = [
            friction_event.map(|x| x.0),
            stop_event.as_ref().map(|x| x.0),
        ]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min);
        let (friction_event, stop_event) = match release {
            Some(theta) if theta < first_other => {
                let (te, ye) = at(theta);
                end = (te, ye, true);
                cut = Some(theta);
                (None, None)
            }
            _ => (friction_event, stop_event),
        };
        match (friction_event, stop_event) {
            (Some((tf, i)), stop) if stop.as_ref().is_none_or(|(ts, _)| tf < *ts) => {
                let (te, mut ye) = at(tf);
                ye.1[i] = 0.0;
                end = (te, ye, true);
                cut = Some(tf);
            }
            (_, Some((ts, joints))) => {
                let (te, ye) = at(ts);
                match stop_events::hit(system, &mut run, te, &ye, &joints) {
                    Ok(after) => end = (te, after, true),
                    Err(e) => return Err(run.failed(te, next, e)),
                }
                cut = Some(ts);
            }
            _ => {}
        }
        // The power over the part of the step taken.
        let work = match (cut, &dense) {
            (Some(theta), Some(d)) if theta < 1.0 => partial_work(system, d, (t, h), theta),
            _ => Ok(s.work(h)),
        };
        match work {
            Ok(w) => run.add_work(1.0, w),
            Err(e) => return Err(run.failed(t, next, e)),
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
                if let Err(reason) = run.guard.check_bounds(&ys.0, &ys.1) {
                    return Err(run.blow_up(ts, next, reason));
                }
                if let Err(e) = run.sample(system, ts, &ys, false) {
                    return Err(run.sample_failed(ts, next, e));
                }
                next += 1;
            }
        }
        t = end.0;
        y = end.1;
        (k1, p1) = if end.2 {
            run.stats.function_evaluations += 1;
            match state_derivative(system, t, &y) {
                Ok(k) => k,
                Err(e) => return Err(run.failed(t, next, e)),
            }
        } else {
            (s.stages[6], s.powers[6])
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

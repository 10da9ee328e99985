//! Joint stops in the integrators: where a step crosses a stop (the contact event), and the
//! impact there (see [`crate::stops`]).

use nalgebra::SVector;

use super::dopri::Dense;
use super::{Run, State, StepError, System};
use crate::dynamics::Dynamics;
use crate::input::TorqueInput;
use crate::stops::{JointStops, StopHit, StopSide, impact};

/// A contact: the fraction of the step where it happens, and the joints that reach a stop
/// there (each with its side).
pub(super) type Contact = (f64, Vec<(usize, StopSide)>);

/// Points at which a step's path is probed for a crossing before bisecting (a joint can cross
/// and come back within one step; a path that does so between two probes is so brief that
/// its end state is inside anyway).
const PROBES: usize = 8;

/// The earliest crossing of a stop by a path `q(theta)`, theta in [0, 1], that starts within
/// every stop: probes, then bisection to the last bit of theta. Joints reaching their stop
/// within a hair of the earliest one are in the same contact.
fn earliest<const N: usize>(
    stops: &JointStops<N>,
    path: impl Fn(f64) -> SVector<f64, N>,
) -> Option<Contact> {
    let beyond_any = |q: &SVector<f64, N>| (0..N).any(|i| stops.beyond(i, q[i]).is_some());
    let mut lo = 0.0_f64;
    let mut hi = None;
    for k in 1..=PROBES {
        let theta = k as f64 / PROBES as f64;
        if beyond_any(&path(theta)) {
            hi = Some(theta);
            break;
        }
        lo = theta;
    }
    let mut hi = hi?;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if beyond_any(&path(mid)) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let contacts = beyond_all(stops, &path(hi));
    (!contacts.is_empty()).then_some((hi, contacts))
}

/// The contact within a fixed step from `s0` to `s1` of length `h`, on the cubic Hermite
/// path through both states (the fixed-step schemes have no dense output of their own).
pub(super) fn fixed_step_contact<const N: usize>(
    stops: &JointStops<N>,
    s0: &State<N>,
    s1: &State<N>,
    h: f64,
) -> Option<Contact> {
    if !(0..N).any(|i| stops.beyond(i, s1.0[i]).is_some()) {
        return None;
    }
    let hermite = |theta: f64| {
        let (t2, t3) = (theta * theta, theta * theta * theta);
        let (h00, h10) = (2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + theta);
        let (h01, h11) = (-2.0 * t3 + 3.0 * t2, t3 - t2);
        s0.0 * h00 + s0.1 * (h10 * h) + s1.0 * h01 + s1.1 * (h11 * h)
    };
    // The path ends exactly at s1, which is beyond: the probes find it.
    earliest(stops, hermite)
}

/// The contact within an accepted rk45 step, on its dense output.
pub(super) fn dense_contact<const N: usize>(
    stops: &JointStops<N>,
    dense: &Dense<N>,
) -> Option<Contact> {
    earliest(stops, |theta| dense.at(theta).0)
}

/// Every joint beyond its stop at `q`.
fn beyond_all<const N: usize>(
    stops: &JointStops<N>,
    q: &SVector<f64, N>,
) -> Vec<(usize, StopSide)> {
    (0..N)
        .filter_map(|i| stops.beyond(i, q[i]).map(|side| (i, side)))
        .collect()
}

/// The impact of `contacts` at `(t, state)`: each contact joint put exactly on its stop, the
/// velocities after the plastic impact; records each hit and the energy taken.
pub(super) fn hit<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    run: &mut Run<N>,
    t: f64,
    state: &State<N>,
    contacts: &[(usize, StopSide)],
) -> Result<State<N>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let stops = &system.stops;
    let mut q = state.0;
    for &(i, side) in contacts {
        q[i] = stops.limit(i, side);
    }
    let arm = system.arm;
    let before = arm.kinetic_energy(&q, &state.1);
    let qd = impact(arm, stops, &q, &state.1, contacts)?;
    let lost = (before - arm.kinetic_energy(&q, &qd)).max(0.0);
    run.work.stops += lost;
    // The energy goes to the joint whose impact took it; several at once share it evenly
    // (summary figures only: the total is exact).
    let share = lost / contacts.len() as f64;
    for &(joint, side) in contacts {
        run.trajectory.push_stop_hit(StopHit {
            joint,
            side,
            t,
            velocity: state.1[joint],
            energy_lost: share,
        });
    }
    Ok((q, qd))
}

/// At the start of a run: joints on a stop and moving into it hit it at t = 0.
pub(super) fn initial<const N: usize, D, I>(
    system: &System<'_, N, D, I>,
    run: &mut Run<N>,
    state: &State<N>,
) -> Result<State<N>, StepError>
where
    D: Dynamics<N> + ?Sized,
    I: TorqueInput<N> + ?Sized,
{
    let stops = &system.stops;
    let contacts: Vec<(usize, StopSide)> = (0..N)
        .filter_map(|i| {
            let v = state.1[i];
            if state.0[i] == stops.lower[i] && v < 0.0 {
                Some((i, StopSide::Lower))
            } else if state.0[i] == stops.upper[i] && v > 0.0 {
                Some((i, StopSide::Upper))
            } else {
                None
            }
        })
        .collect();
    if contacts.is_empty() {
        return Ok(*state);
    }
    hit(system, run, 0.0, state, &contacts)
}

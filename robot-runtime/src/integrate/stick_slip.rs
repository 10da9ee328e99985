//! Stick-slip friction in the integrators: joints that land at rest after a fixed step,
//! and the zero-crossing events of rk45 (see the module docs of [`crate::integrate`]).

use nalgebra::SVector;

use super::dopri::Dense;
use super::{State, StepError, System};
use crate::dynamics::Dynamics;
use crate::forward::would_stick;
use crate::input::TorqueInput;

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
pub(super) fn land_sticking<const N: usize, D, I>(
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
        let tau = system.input.torque(t, &state.0, &state.1)?;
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
pub(super) fn settle_slow<const N: usize, D, I>(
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
            let tau = system.input.torque(t, &state.0, &state.1)?;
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
pub(super) fn first_crossing<const N: usize>(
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
pub(super) fn crossing_estimate<const N: usize>(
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

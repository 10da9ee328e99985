//! What `simulate` says about a run besides its samples: the energy balance (work of the
//! inputs, friction and joint-stop losses, the integrator's drift), whether the run was
//! accurate, and whether and where the arm came to rest.

use super::plan::Plan;
use crate::cli::args::CliError;
use robot_sim::nalgebra::SVector;
use robot_sim::{Dynamics, IntegratorKind, Sample, Trajectory};

/// How long the arm must stay in the rest band, up to the end, to count as at rest (a slow
/// creep, like the lecture's step on joint 1 at about 0.01 rad/s, leaves it sooner).
pub(super) const REST_SPAN: f64 = 1.0;

/// The energies of a run and where it came to rest.
pub(super) struct Analysis<const N: usize> {
    /// The last sample.
    pub(super) last: Sample<N>,
    /// Total energy at the start, J.
    pub(super) e0: f64,
    /// Largest `|E(t) - E(0)|`, J.
    pub(super) max_dev: f64,
    /// `E(end) - E(0)`, J.
    pub(super) change: f64,
    pub(super) balance: EnergyBalance,
    /// What the energy change does not account for: the integrator's error, J.
    pub(super) drift: f64,
    /// The energy the run moves around, J (see [`energy_scale`]).
    pub(super) scale: f64,
    /// `|drift| / scale`.
    pub(super) relative_drift: f64,
    /// Where the arm came to rest, if it did (and stays slow there).
    pub(super) rest: Option<Rest<N>>,
}

impl<const N: usize> Analysis<N> {
    /// The analysis of `traj`, a run of `arm` under `p`.
    pub(super) fn of<D: Dynamics<N>>(
        _arm: &D,
        traj: &Trajectory<N>,
        p: &Plan,
    ) -> Result<Self, CliError> {
        let first = traj.samples().first().copied();
        let Some((first, last)) = first.zip(traj.last().copied()) else {
            return Err(CliError::input("the run produced no samples"));
        };
        let e0 = first.total_energy();
        let max_dev = traj
            .total_energy_series()
            .iter()
            .map(|e| (e - e0).abs())
            .fold(0.0, f64::max);
        let change = last.total_energy() - e0;
        let work = traj.work();
        let balance = EnergyBalance {
            input_work: work.input,
            friction_loss: work.friction,
            stop_loss: work.stops,
        };
        let drift = change - (balance.input_work - balance.friction_loss - balance.stop_loss);
        let scale = energy_scale(traj, &balance);
        let relative_drift = if scale > 0.0 {
            drift.abs() / scale
        } else {
            0.0
        };
        let rest = rest(traj, p.rest_tol).filter(|r| r.max_speed <= REST_SPEED);
        Ok(Analysis {
            last,
            e0,
            max_dev,
            change,
            balance,
            drift,
            scale,
            relative_drift,
            rest,
        })
    }

    /// Whether the run drifted: its energy balance is off by more than [`DRIFT_THRESHOLD`]
    /// of the energy it moves around (and by more than rounding).
    pub(super) fn drifted(&self) -> bool {
        self.relative_drift > DRIFT_THRESHOLD && self.drift.abs() > DRIFT_FLOOR
    }

    /// One line when the run drifted, saying what to change: a warning, or for the lecture's
    /// arm under the lecture's scheme a note (its drift is what the lecture shows).
    pub(super) fn warn_of_drift(&self, p: &Plan) {
        if !self.drifted() {
            return;
        }
        let c = &p.config;
        let how = format!(
            "{:.4} J, {:.1}% of the energy the run moves ({:.4} J)",
            self.drift,
            100.0 * self.relative_drift,
            self.scale
        );
        if c.integrator == IntegratorKind::LectureEuler && p.target.is_lecture_arm() {
            eprintln!(
                "note: the energy balance drifts by {how}: lecture-euler, the lecture's scheme, \
                 is first order and gains energy, as the lecture shows; --integrator rk45 gives \
                 a physical run"
            );
            return;
        }
        let fix = if c.integrator.is_adaptive() {
            format!(
                "tighten rk45's tolerances (now --rtol {:e} --atol {:e}), e.g. --rtol {:e} --atol {:e}",
                c.rtol,
                c.atol,
                c.rtol / 100.0,
                c.atol / 100.0
            )
        } else {
            format!(
                "{} at dt = {} s is not accurate for this arm: --integrator rk45 (error \
                 control; the default for it), or a smaller --dt",
                c.integrator, c.dt
            )
        };
        eprintln!("warning: the energy balance drifts by {how}: {fix}");
    }
}

/// The energy a run moves around, that its drift is measured against: the largest of the
/// kinetic energy's peak, the potential energy's range, and each term of the balance. A run
/// that does not move has none.
fn energy_scale<const N: usize>(traj: &Trajectory<N>, b: &EnergyBalance) -> f64 {
    let s = traj.samples();
    let peak_t = s.iter().map(|x| x.kinetic_energy).fold(0.0, f64::max);
    let (lo, hi) = s
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x.potential_energy), hi.max(x.potential_energy))
        });
    let p_range = if hi >= lo { hi - lo } else { 0.0 };
    [
        peak_t,
        p_range,
        b.input_work.abs(),
        b.friction_loss.abs(),
        b.stop_loss.abs(),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// Where the arm came to rest: from `since` on, every joint stays within `tol` of its final
/// position, for at least [`REST_SPAN`] (or the whole run, if shorter). Positions, not
/// speeds: with exact Coulomb friction an explicit scheme never makes qd exactly zero, it
/// chatters around it at a few 1e-2 rad/s while the arm visibly stands still.
pub(super) struct Rest<const N: usize> {
    pub(super) since: f64,
    pub(super) q: SVector<f64, N>,
    /// Largest |qd_i| after `since` (the chatter).
    pub(super) max_speed: f64,
}

fn rest<const N: usize>(traj: &Trajectory<N>, tol: f64) -> Option<Rest<N>> {
    let s = traj.samples();
    let (first, last) = (s.first()?, s.last()?);
    let off = |i: usize| (s[i].q - last.q).amax();
    let mut k = s.len();
    while k > 0 && off(k - 1) <= tol {
        k -= 1;
    }
    let since = s.get(k)?.t;
    let needed = REST_SPAN.min(last.t - first.t);
    (last.t - since >= needed - 1e-9).then(|| Rest {
        since,
        q: last.q,
        max_speed: s[k..].iter().map(|x| x.qd.amax()).fold(0.0, f64::max),
    })
}

/// Largest joint speed (rad/s or m/s) after the rest time for "came to rest" (the
/// lecture's Euler chatters at a few 1e-2 rad/s around a resting joint).
const REST_SPEED: f64 = 0.1;

/// The energy drift, as a fraction of the energy a run moves, above which the run counts
/// as inaccurate and says so (rk45 at its default tolerances drifts by about 1e-6 of it on
/// the shipped and example-robot-data arms; the lecture's Euler by 10 % and more).
pub(super) const DRIFT_THRESHOLD: f64 = 0.01;

/// A drift below this (J) is rounding, whatever the scale.
const DRIFT_FLOOR: f64 = 1e-9;

/// The energy exchanged over a run, as the integrator integrated it.
pub(super) struct EnergyBalance {
    /// Work of the input torques, `integral tau . qd dt`, J.
    pub(super) input_work: f64,
    /// Energy dissipated by friction, `integral F(qd) . qd dt`, J (>= 0).
    pub(super) friction_loss: f64,
    /// Kinetic energy taken by the impacts on joint stops, J (>= 0).
    pub(super) stop_loss: f64,
}

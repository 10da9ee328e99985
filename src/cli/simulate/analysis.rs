//! What `simulate` says about a run besides its samples: the energy balance (work of the
//! inputs, friction losses, the integrator's drift) and whether and where the arm came to
//! rest.

use super::plan::Plan;
use crate::cli::args::CliError;
use robot_sim::models::Planar2R;
use robot_sim::nalgebra::SVector;
use robot_sim::{Dynamics, FrictionModel, IntegratorKind, Sample, Trajectory};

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
    /// Where the arm came to rest, if it did (and stays slow there).
    pub(super) rest: Option<Rest<N>>,
}

impl<const N: usize> Analysis<N> {
    /// The analysis of `traj`, a run of `arm` under `p`.
    pub(super) fn of<D: Dynamics<N>>(
        arm: &D,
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
        let balance = energy_balance(arm, traj, p.config.friction);
        let drift = change - (balance.input_work - balance.friction_loss);
        let rest = rest(traj, p.rest_tol).filter(|r| r.max_speed <= REST_SPEED);
        Ok(Analysis {
            last,
            e0,
            max_dev,
            change,
            balance,
            drift,
            rest,
        })
    }

    /// Warns of lecture-euler's drift on any arm but the lecture's own (which runs as the
    /// lecture ran it).
    pub(super) fn warn_of_drift(&self, p: &Plan) {
        if p.config.integrator != IntegratorKind::LectureEuler
            || p.target.model.name == Planar2R::NAME
        {
            return;
        }
        let (balance, drift) = (&self.balance, self.drift);
        let scale = balance.input_work.abs() + balance.friction_loss.abs() + self.max_dev;
        if scale > 0.0 && drift.abs() > DRIFT_WARNING * scale {
            eprintln!(
                "warning: the energy balance drifts by {drift:.4} J ({:.0}% of the energy \
                 exchanged): lecture-euler is first order and not energy-consistent; \
                 --integrator rk4 (or rk45) gives a physical run",
                100.0 * drift.abs() / scale
            );
        }
    }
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

/// lecture-euler's energy drift, as a fraction of the energy exchanged, that earns a warning.
const DRIFT_WARNING: f64 = 0.05;

/// Work done on the arm over a run, by the trapezoidal rule over the samples.
pub(super) struct EnergyBalance {
    /// Work of the input torques, `integral tau . qd dt`, J.
    pub(super) input_work: f64,
    /// Energy dissipated by friction, `integral F(qd) . qd dt`, J (>= 0).
    pub(super) friction_loss: f64,
}

fn energy_balance<const N: usize, D: Dynamics<N>>(
    arm: &D,
    traj: &Trajectory<N>,
    friction: FrictionModel,
) -> EnergyBalance {
    let power =
        |x: &robot_sim::Sample<N>| (x.tau.dot(&x.qd), friction.friction(arm, &x.qd).dot(&x.qd));
    let mut out = EnergyBalance {
        input_work: 0.0,
        friction_loss: 0.0,
    };
    for w in traj.samples().windows(2) {
        let (a, b) = (power(&w[0]), power(&w[1]));
        let h = 0.5 * (w[1].t - w[0].t);
        out.input_work += h * (a.0 + b.0);
        out.friction_loss += h * (a.1 + b.1);
    }
    out
}

//! The run itself: the arm under the controller, with progress, then the desired states
//! and errors at every sample, the outputs and the report.

use super::plan::{Plan, Prepared};
use super::{print, write};
use crate::cli::args::CliError;
use crate::cli::dispatch::Equations;
use crate::cli::interrupt;
use crate::cli::outputs::run_failed;
use crate::cli::progress::{Progress, Reporting};
use robot_sim::control::profile::Desired;
use robot_sim::control::{ClosedLoop, desired_series, tracking_stats};
use robot_sim::{Dynamics, Trajectory, simulate};
use std::time::Instant;

/// The desired states along a run and the errors: trajectory.csv's extra columns.
pub(super) struct Tracked<const N: usize> {
    /// The desired state at every sample.
    pub(super) desired: Vec<Desired<N>>,
    /// The columns' names: `q_des1..N`, `qd_des1..N`, `e1..N`.
    pub(super) names: Vec<String>,
    /// The columns, in that order.
    pub(super) columns: Vec<Vec<f64>>,
}

/// Runs `arm` under the controller (which uses `controller_model`), then writes the
/// outputs and prints the summary.
pub(super) fn execute<const N: usize, D: Dynamics<N> + Clone>(
    arm: &D,
    controller_model: &D,
    prep: Prepared<N>,
    p: &Plan,
    equations: Equations,
) -> Result<(), CliError> {
    let mut closed = ClosedLoop::new(&prep.tracker, controller_model);
    if let Some(l) = prep.limits {
        closed = closed.with_limits(l);
    }
    let progress = Progress::new(p.config.duration);
    let started = Instant::now();
    let input = Reporting {
        inner: &closed,
        progress: &progress,
    };
    interrupt::install();
    let result = simulate(arm, &input, &prep.config);
    let elapsed = started.elapsed();
    progress.done();
    interrupt::check(&p.out)?;
    let traj: Trajectory<N> = result.map_err(|e| run_failed(&e, &p.out))?;
    let reference = &prep.tracker.reference;
    let tracked = tracked(&traj, desired_series(&traj, reference));
    let stats = tracking_stats(&traj, reference);
    let Some(last) = traj.last().copied() else {
        return Err(CliError::input("the run produced no samples"));
    };
    let run = write::Run {
        arm,
        traj: &traj,
        reference,
        tracked: &tracked,
    };
    let written = write::outputs(&run, p, equations, &stats, &last, &progress)?;
    print::report(p, &traj, &last, &stats, elapsed, &written);
    Ok(())
}

/// The columns q_des1..N, qd_des1..N, e1..N of the joints in use.
fn tracked<const N: usize>(traj: &Trajectory<N>, desired: Vec<Desired<N>>) -> Tracked<N> {
    let dof = traj.dof();
    let mut names = Vec::new();
    let mut columns: Vec<Vec<f64>> = Vec::new();
    for prefix in ["q_des", "qd_des", "e"] {
        for i in 0..dof {
            names.push(format!("{prefix}{}", i + 1));
            columns.push(
                desired
                    .iter()
                    .zip(traj.samples())
                    .map(|(d, s)| match prefix {
                        "q_des" => d.q[i],
                        "qd_des" => d.qd[i],
                        _ => d.q[i] - s.q[i],
                    })
                    .collect(),
            );
        }
    }
    Tracked {
        desired,
        names,
        columns,
    }
}

//! The run itself: the simulation on the arm at hand, with progress and interrupts, then
//! its analysis, outputs and report.

use super::analysis::Analysis;
use super::plan::{Plan, Prepared, WithArm};
use super::{print, write};
use crate::cli::args::CliError;
use crate::cli::dispatch::Equations;
use crate::cli::interrupt;
use crate::cli::outputs::run_failed;
use crate::cli::progress::{Progress, Reporting};
use robot_sim::{Dynamics, SimConfig, simulate};
use std::time::Instant;

/// Estimated CSV size (bytes) above which a run says so before it starts.
const LARGE_CSV: f64 = 5e8;

/// Runs the simulation on `arm`, then writes the outputs and prints the summary.
pub(super) fn execute<const N: usize, D: Dynamics<N>>(
    arm: &D,
    prep: Prepared<N>,
    p: &Plan,
    equations: Equations,
) -> Result<(), CliError> {
    let progress = Progress::new(p.config.duration);
    let started = Instant::now();
    let input = Reporting {
        inner: &WithArm {
            torque: &prep.input,
            arm,
        },
        progress: &progress,
    };
    warn_of_a_large_csv(&prep.config, p);
    interrupt::install();
    let result = simulate(arm, &input, &prep.config);
    let elapsed = started.elapsed();
    progress.done();
    interrupt::check(&p.out)?;
    let traj = result.map_err(|e| run_failed(&e, &p.out))?;
    let analysis = Analysis::of(arm, &traj, p)?;
    analysis.warn_of_drift(p);
    let violations = crate::cli::limits::check(&p.target.model, &traj, traj.dof());
    let written = write::outputs(arm, &traj, p, equations, &analysis, &violations, &progress)?;
    print::report(p, &traj, &analysis, &violations, elapsed, &written);
    Ok(())
}

/// A CSV row holds t and q, qd, qdd, tau of every joint, ~22 bytes a number.
fn warn_of_a_large_csv<const N: usize>(config: &SimConfig<N>, p: &Plan) {
    let rows = config.steps() / p.output_every + 2;
    let csv_bytes = rows as f64 * (1 + 4 * p.target.model.joints.len()) as f64 * 22.0;
    if csv_bytes > LARGE_CSV {
        eprintln!(
            "warning: trajectory.csv will be about {:.1} GB ({rows} rows); --output-every N \
             keeps every N-th sample, a larger --dt or a shorter --duration makes it smaller",
            csv_bytes / 1e9,
        );
    }
}

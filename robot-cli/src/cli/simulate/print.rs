//! What `simulate` prints once its outputs are written.

use super::analysis::Analysis;
use super::plan::Plan;
use crate::cli::limits;
use crate::cli::screen::{fmt_vec, units};
use robot_sim::outputs::summary::Violation;
use robot_sim::{FrictionModel, Trajectory};
use std::time::Duration;

/// The run, its final state, energy balance, limits left, rest, and the files written.
pub(super) fn report<const N: usize>(
    p: &Plan,
    traj: &Trajectory<N>,
    a: &Analysis<N>,
    violations: &[Violation],
    elapsed: Duration,
    written: &[String],
) {
    let c = &p.config;
    let (qu, qdu) = units(&p.target.model);
    let dof = traj.dof();
    let last = &a.last;
    let scheme = if c.integrator.is_adaptive() {
        format!(
            "{} (rtol {:e}, atol {:e}), a sample every {} s",
            c.integrator, c.rtol, c.atol, c.dt
        )
    } else {
        format!("{}, dt = {} s", c.integrator, c.dt)
    };
    say!(
        "run: {scheme}, {} s: {} steps, {} samples in {:.1} ms",
        c.duration,
        traj.stats().accepted_steps,
        traj.len(),
        elapsed.as_secs_f64() * 1e3
    );
    say!(
        "final state at t = {:.3} s: q = {} {qu}, qd = {} {qdu}",
        last.t,
        fmt_vec(&last.q, dof),
        fmt_vec(&last.qd, dof)
    );
    let stops = if a.balance.stop_loss > 0.0 || !traj.stop_hits().is_empty() {
        format!(", taken by joint stops {:.4} J", a.balance.stop_loss)
    } else {
        String::new()
    };
    say!(
        "energy: E0 = {:.4} J, E(end) = {:.4} J: work of the inputs {:.4} J, lost to friction \
         {:.4} J{stops}, numerical drift {:.4} J ({:.2e} of the {:.4} J the run moves: {})",
        a.e0,
        last.total_energy(),
        a.balance.input_work,
        a.balance.friction_loss,
        a.drift,
        a.relative_drift,
        a.scale,
        if a.drifted() {
            "inaccurate"
        } else {
            "accurate"
        }
    );
    if let Some(line) = limits::hits_line(&p.target.model, traj) {
        say!("{line}");
    }
    for line in limits::lines(violations) {
        say!("{line}");
    }
    match &a.rest {
        Some(r)
            if r.max_speed > 1e-6
                && c.friction == FrictionModel::Exact
                && !c.integrator.is_adaptive()
                && has_coulomb(&p.target.model) =>
        {
            say!(
                "came to rest at q = {} {qu} (within {:e} from t = {:.2} s; the velocities chatter \
             around zero up to {:.3} {qdu}, the exact Coulomb law under a fixed step: \
             --friction stick-slip holds the arm still)",
                fmt_vec(&r.q, dof),
                p.rest_tol,
                r.since,
                r.max_speed
            )
        }
        // Without Coulomb friction nothing chatters: the arm still swings within the band.
        Some(r)
            if r.max_speed > 1e-6
                && c.friction == FrictionModel::Exact
                && !c.integrator.is_adaptive() =>
        {
            say!(
                "came to rest at q = {} {qu} (within {:e} from t = {:.2} s; still moving within \
             that band, |qd| up to {:.3} {qdu})",
                fmt_vec(&r.q, dof),
                p.rest_tol,
                r.since,
                r.max_speed
            )
        }
        Some(r) => say!(
            "came to rest at q = {} {qu} (within {:e} from t = {:.2} s)",
            fmt_vec(&r.q, dof),
            p.rest_tol,
            r.since
        ),
        None => say!(
            "still moving at the end (max |qd| = {:.3} {qdu})",
            last.qd.amax()
        ),
    }
    let dir = p.out.display().to_string();
    say!("wrote to {dir}/: {}", written.join(", "));
}

/// Whether some joint has Coulomb friction (c > 0 at the run's parameters).
fn has_coulomb(model: &robot_symbolic::model::Model) -> bool {
    let values = model.parameter_values();
    model
        .joints
        .iter()
        .any(|j| j.coulomb.eval(&values).is_ok_and(|c| c > 0.0))
}

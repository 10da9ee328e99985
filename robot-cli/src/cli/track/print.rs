//! What `track` prints: the run it is about to make, and once its outputs are written, the
//! final state, the tracking errors and torques, and the files.

use super::plan::Plan;
use crate::cli::dispatch::Equations;
use crate::cli::limits;
use crate::cli::screen::{fmt_vec, units};
use robot_sim::control::TrackingStats;
use robot_sim::nalgebra::SVector;
use robot_sim::{Sample, Trajectory};
use std::time::Duration;

/// The first lines of output, before any (possibly long) derivation.
pub(super) fn announce(p: &Plan, equations: Equations) {
    say!(
        "model: {} ({}), {}",
        p.target.model.name,
        equations.label(),
        p.target.model_file
    );
    if let Some(d) = &p.description {
        say!("scenario: {d}");
    }
    let mismatch = if p.controller_changes.is_empty() {
        "exact model".to_owned()
    } else {
        let items: Vec<String> = p
            .controller_changes
            .iter()
            .map(|(n, v)| format!("{n} = {v}"))
            .collect();
        format!("controller's model: {}", items.join(", "))
    };
    say!(
        "move: {} over {} s ({}), controller {} ({mismatch})",
        if p.via.is_empty() {
            "point to point".to_owned()
        } else {
            format!("{} via points", p.via.len())
        },
        p.move_time,
        p.profile.name(),
        p.law
    );
    if let Some(note) = &p.default_note {
        say!("{note}");
    }
}

/// The run, its final state against the target, the errors, the torques and the files.
pub(super) fn report<const N: usize>(
    p: &Plan,
    traj: &Trajectory<N>,
    last: &Sample<N>,
    stats: &TrackingStats,
    elapsed: Duration,
    written: &[String],
) {
    let (qu, _) = units(&p.target.model);
    let dof = traj.dof();
    say!(
        "run: {}, dt = {} s, {} s: {} samples in {:.1} ms",
        p.config.integrator,
        p.config.dt,
        p.config.duration,
        traj.len(),
        elapsed.as_secs_f64() * 1e3
    );
    let v = |x: &[f64]| SVector::<f64, N>::from_fn(|i, _| x.get(i).copied().unwrap_or(0.0));
    say!(
        "final state at t = {:.3} s: q = {} {qu} (target {})",
        last.t,
        fmt_vec(&last.q, dof),
        fmt_vec(&v(&p.to), dof)
    );
    let e = |x: &[f64]| {
        let items: Vec<String> = x.iter().map(|v| format!("{v:.3e}")).collect();
        format!("[{}]", items.join(", "))
    };
    say!(
        "tracking error: rms {} {qu}, max {} {qu}, final {} {qu}",
        e(&stats.rms_error),
        e(&stats.max_error),
        e(&stats.final_error)
    );
    say!("max |torque|: {}", fmt_vec(&v(&stats.max_torque), dof));
    if let Some(line) = limits::hits_line(&p.target.model, traj) {
        say!("{line}");
    }
    say!("wrote to {}/: {}", p.out.display(), written.join(", "));
}

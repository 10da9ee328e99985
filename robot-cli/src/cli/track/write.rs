//! `track`'s files: trajectory.csv (with the desired states and errors), tracking.png,
//! error.png, torque.png, arm.gif and arm.png (the desired end-effector path in green),
//! arm.html and summary.json, through a staging folder as `simulate`'s
//! ([`crate::cli::staging`]).

use super::plan::Plan;
use super::run::Tracked;
use crate::cli::args::CliError;
use crate::cli::dispatch::Equations;
use crate::cli::interrupt;
use crate::cli::outputs::{
    self, file_names, final_state, labels, parameters, run_info, with_frames,
};
use crate::cli::progress::Progress;
use crate::cli::screen::units;
use crate::cli::staging::Staging;
use robot_sim::control::TrackingStats;
use robot_sim::control::plots;
use robot_sim::control::profile::Profile;
use robot_sim::nalgebra::SVector;
use robot_sim::outputs::summary::{ControllerInfo, ProfileInfo, ProfileLimits, TrackSummary};
use robot_sim::outputs::{ArmGif, GifInfo, PageInfo};
use robot_sim::{Dynamics, Sample, Trajectory};

/// A finished run and what it was to follow.
pub(super) struct Run<'a, const N: usize, D> {
    /// The simulated arm.
    pub(super) arm: &'a D,
    pub(super) traj: &'a Trajectory<N>,
    /// The desired trajectory.
    pub(super) reference: &'a Profile<N>,
    pub(super) tracked: &'a Tracked<N>,
}

/// The files a run writes, with or without the plots (checked in `--out` before the run).
pub(super) fn files(plots: bool) -> Vec<&'static str> {
    let mut all = vec!["trajectory.csv", "summary.json"];
    if plots {
        all.extend([
            "tracking.png",
            "error.png",
            "torque.png",
            "arm.gif",
            "arm.png",
            "arm.html",
        ]);
    }
    all
}

/// Writes the outputs of the run; returns what was written, as printed.
pub(super) fn outputs<const N: usize, D: Dynamics<N>>(
    run: &Run<'_, N, D>,
    p: &Plan,
    equations: Equations,
    stats: &TrackingStats,
    last: &Sample<N>,
    progress: &Progress,
) -> Result<Vec<String>, CliError> {
    let stage = Staging::new(&p.out)?;
    let mut written = Vec::new();
    let t = run.tracked;
    run.traj
        .write_csv_with_columns(stage.path().join("trajectory.csv"), &t.names, &t.columns)
        .map_err(|e| stage.failed("trajectory.csv", e))?;
    interrupt::check(&p.out)?;
    written.push("trajectory.csv".to_owned());
    let (gif, html) = if p.plots {
        let (gif, html) = plots(run, p, &stage, &mut written, progress)?;
        (Some(gif), Some(html))
    } else {
        (None, None)
    };
    let summary = summary(run, p, equations, stats, last, gif, html, &written);
    outputs::write_summary(&stage, &summary)?;
    written.push("summary.json".to_owned());
    interrupt::check(&p.out)?;
    stage.commit()?;
    Ok(written)
}

/// tracking.png, error.png, torque.png, arm.gif, arm.png and arm.html.
fn plots<const N: usize, D: Dynamics<N>>(
    run: &Run<'_, N, D>,
    p: &Plan,
    stage: &Staging,
    written: &mut Vec<String>,
    progress: &Progress,
) -> Result<(GifInfo, PageInfo), CliError> {
    let (arm, traj, columns) = (run.arm, run.traj, &run.tracked.columns);
    let (out, model) = (stage.path(), &p.target.model);
    let (name, dof) = (&model.name, traj.dof());
    let (qu, _) = units(model);
    let times = traj.times();
    let labels = labels(model);
    let sub = format!("{}, {}, dt = {} s", p.law, p.profile.name(), p.config.dt);
    progress.writing("tracking.png");
    let actual: Vec<Vec<f64>> = (0..dof).map(|i| traj.joint_series(i)).collect();
    plots::tracking_plot(
        &out.join("tracking.png"),
        &format!("{name}: desired and actual ({sub})"),
        &times,
        &labels,
        &columns[..dof],
        &actual,
        qu,
    )
    .map_err(|e| stage.failed("tracking.png", e))?;
    written.push("tracking.png".to_owned());
    interrupt::check(&p.out)?;
    progress.writing("error.png");
    // Tiny errors (computed torque with the exact model) in a readable unit.
    let (scale, unit) = error_unit(&columns[2 * dof..], qu);
    let scaled: Vec<Vec<f64>> = columns[2 * dof..]
        .iter()
        .map(|c| c.iter().map(|x| x * scale).collect())
        .collect();
    let elabels: Vec<String> = labels.iter().map(|l| format!("e ({l})")).collect();
    plots::per_joint_plot(
        &out.join("error.png"),
        &format!("{name}: tracking error q_des - q ({sub})"),
        &format!("error [{unit}]"),
        &times,
        &elabels,
        &scaled,
    )
    .map_err(|e| stage.failed("error.png", e))?;
    written.push("error.png".to_owned());
    interrupt::check(&p.out)?;
    progress.writing("torque.png");
    let torques: Vec<Vec<f64>> = (0..dof).map(|i| traj.torque_series(i)).collect();
    let tlabels: Vec<String> = (1..=dof).map(|i| format!("τ{i}")).collect();
    plots::per_joint_plot(
        &out.join("torque.png"),
        &format!("{name}: joint torques ({sub})"),
        "torque [N m | N]",
        &times,
        &tlabels,
        &torques,
    )
    .map_err(|e| stage.failed("torque.png", e))?;
    written.push("torque.png".to_owned());
    interrupt::check(&p.out)?;

    progress.writing("arm.gif");
    let ee = |q: &SVector<f64, N>| {
        let e = arm.end_effector_position(q);
        [e.x, e.y, e.z]
    };
    let desired = &run.tracked.desired;
    let drawing = ArmGif::of_run(arm, traj, p.view, p.every).with_desired(|i| ee(&desired[i].q));
    let title = format!("{name}: {} ({})", p.law, p.profile.name());
    let mut gif = drawing
        .write(&out.join("arm.gif"), &title)
        .map_err(|e| stage.failed("arm.gif", e))?;
    // track's summary gives no reach (as it never did).
    gif.reach = None;
    // The last frame as a still: the whole desired path and actual trace.
    drawing
        .write_last_frame(&out.join("arm.png"), &title)
        .map_err(|e| stage.failed("arm.png", e))?;
    written.push(with_frames("arm.gif", gif.frames, gif.bytes));
    written.push("arm.png".to_owned());
    interrupt::check(&p.out)?;

    progress.writing("arm.html");
    let desired_at = |t: f64| ee(&run.reference.at(t).q);
    let page = outputs::write_page(arm, traj, model, stage, (&title, &sub), Some(&desired_at))?;
    written.push(with_frames("arm.html", page.frames, page.bytes));
    progress.clear();
    Ok((gif, page))
}

/// A factor and unit for plotting errors: `1e-k unit` when the largest is below 1e-3.
fn error_unit(series: &[Vec<f64>], unit: &str) -> (f64, String) {
    let m = series
        .iter()
        .flatten()
        .map(|x| x.abs())
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    if m == 0.0 || m >= 1e-3 {
        return (1.0, unit.to_owned());
    }
    let k = (m.log10().floor() / 3.0).floor() as i32 * 3;
    (10f64.powi(-k), format!("1e{k} {unit}"))
}

/// summary.json.
#[allow(clippy::too_many_arguments)]
fn summary<const N: usize, D>(
    run: &Run<'_, N, D>,
    p: &Plan,
    equations: Equations,
    stats: &TrackingStats,
    last: &Sample<N>,
    gif: Option<GifInfo>,
    html: Option<PageInfo>,
    written: &[String],
) -> TrackSummary {
    let (c, model) = (&p.config, &p.target.model);
    let mut controller_model = model.clone();
    for (n, v) in &p.controller_changes {
        let _ = controller_model.set_parameter(n, *v);
    }
    let feedback = p.law.has_feedback();
    TrackSummary {
        run: run_info(
            model,
            &p.target.model_file,
            equations,
            &p.scenario,
            &p.description,
        ),
        controller: ControllerInfo {
            law: p.law.name(),
            kp: feedback.then(|| p.kp.clone()),
            kd: feedback.then(|| p.kd.clone()),
            tau_max: p.tau_max.clone(),
            model_changes: p.controller_changes.iter().cloned().collect(),
            parameters: parameters(&controller_model),
        },
        profile: ProfileInfo {
            shape: p.profile.name(),
            from: p.from.clone(),
            to: p.to.clone(),
            via: p.via.clone(),
            move_time: p.move_time,
            end_time: run.reference.end_time(),
            limits: p.limits.as_ref().map(|(v, a)| ProfileLimits {
                vmax: v.clone(),
                amax: a.clone(),
            }),
        },
        integrator: c.integrator.name(),
        friction: c.friction.into(),
        dt: c.dt,
        duration: c.duration,
        samples: run.traj.len(),
        final_state: final_state(last, run.traj.dof()),
        tracking: stats.clone().into(),
        limits: crate::cli::limits::summary(
            model,
            p.stops,
            run.traj,
            &crate::cli::limits::check(model, run.traj, run.traj.dof()),
        ),
        gif,
        html,
        outputs: file_names(written),
    }
}

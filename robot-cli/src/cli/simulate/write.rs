//! `simulate`'s files: trajectory.csv, joints.png, energy.png, arm.gif, arm.html and
//! summary.json, written into a staging folder and moved into `--out` only once all of
//! them are (a failure leaves `--out` as it was: [`crate::cli::staging`]).

use super::analysis::{Analysis, DRIFT_THRESHOLD, REST_SPAN};
use super::plan::Plan;
use crate::cli::args::CliError;
use crate::cli::dispatch::Equations;
use crate::cli::interrupt;
use crate::cli::limits;
use crate::cli::outputs::{
    self, file_names, final_state, labels, run_info, with_frames, write_summary,
};
use crate::cli::progress::Progress;
use crate::cli::staging::Staging;
use robot_sim::outputs::summary::{Energy, Rest, RestSince, SimulateSummary, Violation};
use robot_sim::outputs::{ArmGif, GifInfo, PageInfo, write_csv_every};
use robot_sim::{Dynamics, Trajectory, plot};
use robot_symbolic::model::JointKind;

/// The files a run writes, with or without the plots (checked in `--out` before the run).
pub(super) fn files(plots: bool) -> Vec<&'static str> {
    let mut all = vec!["trajectory.csv", "summary.json"];
    if plots {
        all.extend(["joints.png", "energy.png", "arm.gif", "arm.html"]);
    }
    all
}

/// Writes the outputs of `traj`, a run of `arm`; returns what was written, as printed
/// (`arm.gif (121 frames, 0.11 MB)`, ...).
pub(super) fn outputs<const N: usize, D: Dynamics<N>>(
    arm: &D,
    traj: &Trajectory<N>,
    p: &Plan,
    equations: Equations,
    analysis: &Analysis<N>,
    violations: &[Violation],
    progress: &Progress,
) -> Result<Vec<String>, CliError> {
    let stage = Staging::new(&p.out)?;
    let out = stage.path();
    let mut written = Vec::new();
    write_csv_every(arm, traj, &out.join("trajectory.csv"), p.output_every)
        .map_err(|e| stage.failed("trajectory.csv", e))?;
    interrupt::check(&p.out)?;
    written.push("trajectory.csv".to_owned());
    let (gif, html) = if p.plots {
        let (gif, html) = plots(arm, traj, p, &stage, &mut written, progress)?;
        (Some(gif), Some(html))
    } else {
        (None, None)
    };
    let summary = summary(
        traj, p, equations, analysis, violations, gif, html, &written,
    );
    write_summary(&stage, &summary)?;
    written.push("summary.json".to_owned());
    interrupt::check(&p.out)?;
    stage.commit()?;
    Ok(written)
}

/// joints.png, energy.png, arm.gif and arm.html.
fn plots<const N: usize, D: Dynamics<N>>(
    arm: &D,
    traj: &Trajectory<N>,
    p: &Plan,
    stage: &Staging,
    written: &mut Vec<String>,
    progress: &Progress,
) -> Result<(GifInfo, PageInfo), CliError> {
    let (out, model) = (stage.path(), &p.target.model);
    let name = &model.name;
    let times = traj.times();
    let sub = format!("{}, dt = {} s", p.config.integrator, p.config.dt);
    let check = |file: &str, w: &mut Vec<String>| {
        w.push(file.to_owned());
        interrupt::check(&p.out)
    };

    progress.writing("joints.png");
    let series: Vec<Vec<f64>> = (0..traj.dof()).map(|i| traj.joint_series(i)).collect();
    let labels = labels(model);
    let joints: Vec<plot::Joint<'_>> = model
        .joints
        .iter()
        .zip(labels.iter().zip(&series))
        .map(|(j, (l, s))| match j.kind {
            JointKind::Revolute => plot::Joint::revolute(l, s),
            JointKind::Prismatic => plot::Joint::prismatic(l, s),
        })
        .collect();
    let title = format!("{name}: joint positions ({sub})");
    plot::joints_plot(&out.join("joints.png"), &title, &times, &joints)
        .map_err(|e| stage.failed("joints.png", e))?;
    check("joints.png", written)?;

    progress.writing("energy.png");
    plot::energy_plot(
        &out.join("energy.png"),
        &format!("{name}: energy ({sub})"),
        &times,
        &traj.kinetic_energy_series(),
        &traj.potential_energy_series(),
    )
    .map_err(|e| stage.failed("energy.png", e))?;
    check("energy.png", written)?;

    progress.writing("arm.gif");
    let title = format!("{name} ({})", p.config.integrator);
    let gif = ArmGif::of_run(arm, traj, p.view, p.every)
        .write(&out.join("arm.gif"), &title)
        .map_err(|e| stage.failed("arm.gif", e))?;
    written.push(with_frames("arm.gif", gif.frames, gif.bytes));

    progress.writing("arm.html");
    let page = outputs::write_page(arm, traj, model, stage, (&title, &sub), None)?;
    written.push(with_frames("arm.html", page.frames, page.bytes));
    progress.clear();
    Ok((gif, page))
}

/// summary.json.
#[allow(clippy::too_many_arguments)]
fn summary<const N: usize>(
    traj: &Trajectory<N>,
    p: &Plan,
    equations: Equations,
    a: &Analysis<N>,
    violations: &[Violation],
    gif: Option<GifInfo>,
    html: Option<PageInfo>,
    written: &[String],
) -> SimulateSummary {
    let (c, model, dof) = (&p.config, &p.target.model, traj.dof());
    let adaptive = c.integrator.is_adaptive();
    let scenario = &p.scenario;
    SimulateSummary {
        run: run_info(
            model,
            &p.target.model_file,
            equations,
            scenario,
            &p.description,
        ),
        integrator: c.integrator.name(),
        friction: c.friction.into(),
        dt: c.dt,
        duration: c.duration,
        steps: c.steps(),
        samples: traj.len(),
        output_every: p.output_every,
        stats: traj.stats().into(),
        rtol: adaptive.then_some(c.rtol),
        atol: adaptive.then_some(c.atol),
        tau: p.tau.clone(),
        q0: p.q0.clone(),
        qd0: p.qd0.clone(),
        final_state: final_state(&a.last, dof),
        energy: Energy {
            initial: a.e0,
            final_energy: a.last.total_energy(),
            change: a.change,
            input_work: a.balance.input_work,
            friction_loss: a.balance.friction_loss,
            stop_loss: a.balance.stop_loss,
            drift: a.drift,
            max_abs_deviation: a.max_dev,
            scale: a.scale,
            relative_drift: a.relative_drift,
            threshold: DRIFT_THRESHOLD,
            verdict: if a.drifted() { "drift" } else { "ok" },
        },
        rest: Rest {
            at_rest: a.rest.is_some(),
            since: a.rest.as_ref().map(|r| RestSince {
                q: r.q.as_slice()[..dof].to_vec(),
                since_t: r.since,
                max_abs_qd_since: r.max_speed,
            }),
            tolerance: p.rest_tol,
            min_span: REST_SPAN,
        },
        limits: limits::summary(model, p.limits, traj, violations),
        gif,
        html,
        outputs: file_names(written),
    }
}

//! Writing a run's outputs from the command line: what needs the model file (the joints'
//! legend names and placement, summary.json's account of the run) on top of
//! [`robot_sim::outputs`], and the errors of a run or write that failed. Shared by
//! `simulate` and `track`.

use super::args::CliError;
use super::dispatch::Equations;
use super::staging::Staging;
use robot_sim::html;
use robot_sim::outputs::summary::{self, FinalState, RunInfo};
use robot_sim::outputs::{self, PageInfo, PageSpec};
use robot_sim::{Dynamics, Sample, SimError, Trajectory};
use robot_symbolic::model::{DhConvention, JointKind, Model, PExpr, Placement};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A run that failed while running (blow-up, forward dynamics without an answer, a torque
/// failing at some t, rk45 giving up), not its input: exit code 1, nothing written.
pub fn run_failed<const N: usize>(e: &SimError<N>, out: &Path) -> CliError {
    let kept = match e.trajectory() {
        Some(t) => format!("; {} samples computed before the failure", t.len()),
        None => String::new(),
    };
    CliError::run_failed(format!("{e}{kept}; nothing written to `{}`", out.display()))
}

/// Legend names: θ1.. for revolute joints, d1.. for prismatic ones, unless named.
pub fn labels(model: &Model) -> Vec<String> {
    model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let default = format!("q{}", i + 1);
            match j.kind {
                JointKind::Revolute if j.name == default => format!("θ{}", i + 1),
                JointKind::Prismatic if j.name == default => format!("d{}", i + 1),
                _ => j.name.clone(),
            }
        })
        .collect()
}

/// Writes `arm.html` into the staging folder: the run in 3-D, joint axes from the model's DH table or
/// frames. `desired` (track) gives the desired end-effector position at a time.
pub fn write_page<const N: usize, D: Dynamics<N>>(
    arm: &D,
    traj: &Trajectory<N>,
    model: &Model,
    stage: &Staging,
    (title, subtitle): (&str, &str),
    desired: Option<&dyn Fn(f64) -> [f64; 3]>,
) -> Result<PageInfo, CliError> {
    let rows = joint_rows(model);
    let axis_at = match &rows {
        Some(rows) => html::axis_points(rows),
        None => (0..model.joints.len()).collect(),
    };
    let joints: Vec<html::JointInfo> = model
        .joints
        .iter()
        .zip(axis_at)
        .map(|(j, axis_at)| html::JointInfo {
            name: j.name.clone(),
            prismatic: j.kind == JointKind::Prismatic,
            axis_at,
        })
        .collect();
    let values = model.parameter_values();
    let gravity = model
        .gravity
        .clone()
        .map(|g| g.eval(&values).unwrap_or(0.0));
    let spec = PageSpec {
        title,
        subtitle,
        joints: &joints,
        rows: rows.as_deref(),
        gravity,
        desired,
    };
    outputs::write_page(&stage.path().join("arm.html"), arm, traj, &spec)
        .map_err(|e| stage.failed("arm.html", e))
}

/// The model's joint placements in numbers (`None` if an entry does not evaluate).
fn joint_rows(model: &Model) -> Option<Vec<html::JointRow>> {
    let values = model.parameter_values();
    let ev = |e: &PExpr| e.eval(&values).ok();
    let ev3 = |v: &[PExpr; 3]| Some([ev(&v[0])?, ev(&v[1])?, ev(&v[2])?]);
    model
        .joints
        .iter()
        .map(|j| {
            let mount = match (&j.placement, model.dh) {
                (Placement::Dh(row), Some(conv)) => {
                    let (a, alpha, d, theta) =
                        (ev(&row.a)?, ev(&row.alpha)?, ev(&row.d)?, ev(&row.theta)?);
                    match conv {
                        DhConvention::Standard => html::Mount::Standard { a, alpha, d, theta },
                        DhConvention::Modified => html::Mount::Modified { a, alpha, d, theta },
                    }
                }
                (Placement::Dh(_), None) => return None,
                (Placement::Frame(f), _) => {
                    let axis = ev3(&f.axis)?;
                    let norm = axis.iter().map(|x| x * x).sum::<f64>().sqrt();
                    if !(norm.is_finite() && norm > 0.0) {
                        return None;
                    }
                    html::Mount::Frame {
                        xyz: ev3(&f.xyz)?,
                        rpy: ev3(&f.rpy)?,
                        axis: axis.map(|x| x / norm),
                    }
                }
            };
            Some(html::JointRow {
                mount,
                prismatic: j.kind == JointKind::Prismatic,
            })
        })
        .collect()
}

/// The parameter values of `model`, by name.
pub fn parameters(model: &Model) -> BTreeMap<String, f64> {
    model
        .parameters
        .iter()
        .map(|x| (x.name.clone(), x.value))
        .collect()
}

/// The first entries of summary.json: what was run.
pub fn run_info(
    model: &Model,
    model_file: &str,
    equations: Equations,
    scenario: &Option<PathBuf>,
    description: &Option<String>,
) -> RunInfo {
    RunInfo {
        model: model.name.clone(),
        model_file: model_file.to_owned(),
        dynamics: equations.label(),
        scenario: scenario.as_ref().map(|s| s.display().to_string()),
        description: description.clone(),
        joints: model.joints.iter().map(|j| j.name.clone()).collect(),
        parameters: parameters(model),
    }
}

/// The last sample's state, the first `dof` joints.
pub fn final_state<const N: usize>(last: &Sample<N>, dof: usize) -> FinalState {
    FinalState {
        t: last.t,
        q: last.q.as_slice()[..dof].to_vec(),
        qd: last.qd.as_slice()[..dof].to_vec(),
    }
}

/// A file written, as printed: `arm.gif (121 frames, 0.11 MB)`.
pub fn with_frames(file: &str, frames: usize, bytes: u64) -> String {
    format!("{file} ({frames} frames, {:.2} MB)", bytes as f64 / 1e6)
}

/// The names of the files written (each entry of `written` starts with one), then
/// summary.json.
pub fn file_names(written: &[String]) -> Vec<String> {
    written
        .iter()
        .map(|w| w.split(' ').next().unwrap_or(w).to_owned())
        .chain(["summary.json".to_owned()])
        .collect()
}

/// Writes summary.json into the staging folder.
pub fn write_summary(stage: &Staging, summary: &impl serde::Serialize) -> Result<(), CliError> {
    let path = stage.path().join("summary.json");
    let text = summary::to_text(summary).map_err(|e| CliError::output(e.to_string()))?;
    let fail = |e| stage.failed("summary.json", e);
    robot_sim::atomic::write_atomically(
        &path,
        |w| std::io::Write::write_all(w, text.as_bytes()).map_err(fail),
        fail,
    )
}

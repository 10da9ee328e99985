//! The 3-D page of a run (`arm.html`).

use std::path::Path;

use super::PageInfo;
use crate::html::{self, JointInfo, JointRow};
use crate::plot::PlotError;
use crate::{Dynamics, Trajectory, animate};

/// What a page shows besides the run itself.
#[derive(Clone, Copy)]
pub struct PageSpec<'a> {
    /// The title.
    pub title: &'a str,
    /// The settings, shown under the title before how the frames were picked.
    pub subtitle: &'a str,
    /// The joints in use, base to tip.
    pub joints: &'a [JointInfo],
    /// Where each joint sits, to draw its axis (`None`: no axes).
    pub rows: Option<&'a [JointRow]>,
    /// Acceleration of gravity in the base frame, m/s^2.
    pub gravity: [f64; 3],
    /// A desired end-effector position at a time (base frame), drawn beside the actual
    /// trace.
    pub desired: Option<&'a dyn Fn(f64) -> [f64; 3]>,
}

/// Writes the page of `traj`, a run of `arm`, to `path` (the frames [`html::Frames`]
/// picks; the camera straight at a planar arm's plane).
pub fn write_page<const N: usize, D: Dynamics<N>>(
    path: &Path,
    arm: &D,
    traj: &Trajectory<N>,
    spec: &PageSpec<'_>,
) -> Result<PageInfo, PlotError> {
    let frames = html::Frames::of_run(arm, traj, spec.rows);
    let subtitle = format!("{}; {}", spec.subtitle, frames.describe());
    let mut scene = frames.scene(spec.title, spec.joints);
    scene.subtitle = &subtitle;
    scene.plane = animate::planar_plane(&frames.points);
    scene.gravity = spec.gravity;
    let desired: Option<Vec<[f64; 3]>> = spec
        .desired
        .map(|f| frames.times.iter().map(|t| f(*t)).collect());
    scene.desired = desired.as_deref();
    let stats = html::write_html(path, &scene)?;
    Ok(PageInfo {
        frames: stats.frames,
        every: frames.stride,
        bytes: stats.bytes,
    })
}

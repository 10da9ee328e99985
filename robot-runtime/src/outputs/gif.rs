//! The GIF of a run (`arm.gif`) and its last frame as a still (`arm.png`).

use std::path::Path;

use super::GifInfo;
use crate::animate::{self, Animation, View};
use crate::plot::PlotError;
use crate::{Dynamics, Trajectory};

/// A GIF has at most this many frames (a few MB): its frame stride is raised to keep it so.
pub const MAX_GIF_FRAMES: usize = 600;
/// Longest end-effector trace, in samples, drawn at full resolution: each frame redraws the
/// trace through all samples before it, so a longer run is drawn at every `stride`-th
/// sample only.
pub const MAX_TRACE: usize = 12_000;

/// The drawing of a run in a view: the arm's points projected at every `stride`-th sample,
/// every `every`-th of those a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmGif {
    /// The view drawn.
    pub view: View,
    /// Every this many samples of the run is drawn (1 up to [`MAX_TRACE`] samples).
    pub stride: usize,
    /// Every this many drawn samples is a frame (at most [`MAX_GIF_FRAMES`] frames).
    pub every: usize,
    /// The drawn samples' points in the view: the base, then every link frame's origin.
    pub frames: Vec<Vec<[f64; 2]>>,
    /// The drawn samples' times, s.
    pub times: Vec<f64>,
    /// The axes' half extent less the margin: [`animate::reach_of`] of the frames, or 1 m
    /// when they have none (no links, or links of zero length), as a drawing needs one.
    pub reach: f64,
    /// A desired end-effector path in the view, one point per drawn sample.
    pub desired: Option<Vec<[f64; 2]>>,
    /// Samples of the run.
    samples: usize,
}

impl ArmGif {
    /// The drawing of `traj`, a run of `arm`, in `view` (default: a planar arm's plane, iso
    /// for a spatial arm), a frame every `every` samples (raised to keep at most
    /// [`MAX_GIF_FRAMES`] frames).
    pub fn of_run<const N: usize, D: Dynamics<N>>(
        arm: &D,
        traj: &Trajectory<N>,
        view: Option<View>,
        every: usize,
    ) -> ArmGif {
        let stride = traj.len().div_ceil(MAX_TRACE).max(1);
        let points = arm_points(arm, traj, stride);
        let view = view.unwrap_or_else(|| View::default_for(&points));
        let frames = animate::project_view(&points, view);
        let times: Vec<f64> = traj.times().iter().step_by(stride).copied().collect();
        let every = every
            .div_ceil(stride)
            .max(frames.len().div_ceil(MAX_GIF_FRAMES));
        let reach = animate::reach_of(&frames);
        ArmGif {
            view,
            stride,
            every,
            reach: if reach.is_finite() && reach > 0.0 {
                reach
            } else {
                1.0
            },
            frames,
            times,
            desired: None,
            samples: traj.len(),
        }
    }

    /// With a desired end-effector path drawn beside the actual trace: `at(i)` is the
    /// desired point (base frame) at sample `i` of the run, asked for the drawn samples.
    pub fn with_desired(mut self, at: impl Fn(usize) -> [f64; 3]) -> Self {
        let view = self.view;
        self.desired = Some(
            (0..self.samples)
                .step_by(self.stride)
                .map(|i| view.project(at(i)))
                .collect(),
        );
        self
    }

    /// The animation to write, titled.
    pub fn animation<'a>(&'a self, title: &'a str) -> Animation<'a> {
        let mut anim = Animation::new(title, &self.frames, &self.times, self.reach);
        anim.every = self.every;
        anim.axis_labels = self.view.axis_labels();
        anim.desired = self.desired.as_deref();
        anim
    }

    /// Writes the GIF to `path`.
    pub fn write(&self, path: &Path, title: &str) -> Result<GifInfo, PlotError> {
        let g = animate::write_gif(path, &self.animation(title))?;
        Ok(GifInfo {
            frames: g.frames,
            every: self.every * self.stride,
            width: g.width,
            height: g.height,
            bytes: g.bytes,
            reach: Some(self.reach),
            view: self.view.name(),
        })
    }

    /// Writes the last drawn sample as a PNG: the whole trace (and desired path).
    pub fn write_last_frame(&self, path: &Path, title: &str) -> Result<(), PlotError> {
        let last = self.frames.len().saturating_sub(1);
        animate::write_frame_png(path, &self.animation(title), last)
    }
}

/// The points to draw at every `stride`-th sample: the base origin, then every link
/// frame's origin.
fn arm_points<const N: usize, D: Dynamics<N>>(
    arm: &D,
    traj: &Trajectory<N>,
    stride: usize,
) -> Vec<Vec<[f64; 3]>> {
    traj.samples()
        .iter()
        .step_by(stride)
        .map(|s| {
            let mut pts = Vec::with_capacity(N + 1);
            pts.push([0.0; 3]);
            pts.extend(arm.joint_positions(&s.q).iter().map(|p| [p.x, p.y, p.z]));
            pts
        })
        .collect()
}

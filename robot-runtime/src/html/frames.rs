//! The frames of a run that a page shows: which samples, their joint values, points and
//! joint axes.

use super::geometry::{JointRow, joint_axes};
use super::{FRAME_BUDGET_BYTES, JointInfo, MAX_FRAMES, Scene};
use crate::{Dynamics, Trajectory};

/// The samples (indices) of a run of `samples` samples that become the page's frames, for
/// an arm of `joints` joints: every `stride`-th sample, `stride = ceil(samples / max)`,
/// and the last sample always, where `max` is [`MAX_FRAMES`] or fewer so that the frames
/// take about [`FRAME_BUDGET_BYTES`] (about 50 bytes per joint and frame). A 12 s run at
/// the default 0.01 s keeps every sample (1201 frames) even for 8 joints; a run at 1e-3 s
/// keeps every 5th.
pub fn frame_indices(samples: usize, joints: usize) -> Vec<usize> {
    if samples == 0 {
        return Vec::new();
    }
    let per_frame = 16 + joints.max(1) * 50;
    let max = (FRAME_BUDGET_BYTES / per_frame).clamp(2, MAX_FRAMES);
    let stride = samples.div_ceil(max).max(1);
    let mut idx: Vec<usize> = (0..samples).step_by(stride).collect();
    if idx.last() != Some(&(samples - 1)) {
        idx.push(samples - 1);
    }
    idx
}

/// The frames of a run for a [`Scene`]: the samples [`frame_indices`] picks, with the
/// joint values, the points (base, then `Dynamics::joint_positions` of the joints in use)
/// and, given the arm's DH table, the joint axes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frames {
    /// Samples of the run.
    pub samples: usize,
    /// Every `stride`-th sample is a frame (and the last one).
    pub stride: usize,
    /// Time of each frame, s.
    pub times: Vec<f64>,
    /// Joint values of each frame.
    pub q: Vec<Vec<f64>>,
    /// Base and link frame origins of each frame.
    pub points: Vec<Vec<[f64; 3]>>,
    /// Joint axis directions of each frame, if a DH table was given and its kinematics
    /// agree with the arm's joint positions (to 1e-6 of the arm's size).
    pub axes: Option<Vec<Vec<[f64; 3]>>>,
}

impl Frames {
    /// Picks the frames of `traj` (a run of `arm`) and computes what they show. `rows`
    /// place the arm's joints (one per joint in use), to draw the joint axes from.
    pub fn of_run<const N: usize, D: Dynamics<N>>(
        arm: &D,
        traj: &Trajectory<N>,
        rows: Option<&[JointRow]>,
    ) -> Frames {
        let dof = traj.dof().min(arm.dof()).min(N);
        let samples = traj.samples();
        let idx = frame_indices(samples.len(), dof);
        let mut f = Frames {
            samples: samples.len(),
            stride: if idx.len() > 1 { idx[1] - idx[0] } else { 1 },
            ..Frames::default()
        };
        for &i in &idx {
            let s = &samples[i];
            f.times.push(s.t);
            f.q.push(s.q.as_slice()[..dof].to_vec());
            let mut pts = Vec::with_capacity(dof + 1);
            pts.push([0.0; 3]);
            pts.extend(
                arm.joint_positions(&s.q)
                    .iter()
                    .take(dof)
                    .map(|p| [p.x, p.y, p.z]),
            );
            f.points.push(pts);
        }
        if let Some(rows) = rows.filter(|rows| rows.len() == dof) {
            let size = f
                .points
                .iter()
                .flatten()
                .flat_map(|p| p.iter().map(|x| x.abs()))
                .fold(0.0, f64::max);
            let tol = 1e-6 * (1.0 + size);
            let mut axes = Vec::with_capacity(f.q.len());
            let mut agree = true;
            for (q, pts) in f.q.iter().zip(&f.points) {
                let (origins, dirs) = joint_axes(rows, q);
                agree &= origins
                    .iter()
                    .zip(&pts[1..])
                    .all(|(a, b)| (0..3).all(|k| (a[k] - b[k]).abs() <= tol));
                axes.push(dirs);
            }
            f.axes = agree.then_some(axes);
        }
        f
    }

    /// A scene of these frames (axes included if any), titled, for the joints given
    /// (one per joint in use); set the other fields on the result.
    pub fn scene<'a>(&'a self, title: &'a str, joints: &'a [JointInfo]) -> Scene<'a> {
        let mut s = Scene::new(title, joints, &self.times, &self.q, &self.points);
        s.axes = self.axes.as_deref();
        s.samples = self.samples;
        s
    }

    /// How the frames were picked, for a subtitle: "all 1201 samples" or "every 5th of
    /// 12001 samples".
    pub fn describe(&self) -> String {
        if self.stride <= 1 {
            format!("all {} samples", self.samples)
        } else {
            format!("every {} of {} samples", ordinal(self.stride), self.samples)
        }
    }
}

fn ordinal(k: usize) -> String {
    let suffix = match (k % 10, k % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{k}{suffix}")
}

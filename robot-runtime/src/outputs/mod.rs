//! A run's outputs, the parts that need no model file: the trajectory CSV thinned to every
//! k-th sample ([`write_csv_every`]), the arm's GIF ([`ArmGif`]) and 3-D page
//! ([`write_page`]) of a run (feature `plots`), and the format of `summary.json`
//! ([`summary`], feature `summary`: serde and serde_json).
//!
//! The command line adds what needs the model file (joint names and kinds, where the joints
//! sit, the parameters) and writes every file through its staging folder.

#[cfg(feature = "plots")]
mod gif;
#[cfg(feature = "plots")]
mod page;
#[cfg(feature = "summary")]
pub mod summary;

#[cfg(feature = "plots")]
pub use gif::{ArmGif, MAX_GIF_FRAMES, MAX_TRACE};
#[cfg(feature = "plots")]
pub use page::{PageSpec, write_page};

use std::path::Path;

use crate::{Dynamics, Trajectory};

/// What was written of a run's GIF: summary.json's `gif`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "summary", derive(serde::Serialize))]
pub struct GifInfo {
    /// Frames in the GIF.
    pub frames: usize,
    /// Every this many samples of the run is a frame.
    pub every: usize,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// File size, bytes.
    pub bytes: u64,
    /// Half the drawn extent less the margin, m (see [`crate::animate::reach_of`]);
    /// `simulate`'s summary gives it, `track`'s does not.
    #[cfg_attr(feature = "summary", serde(skip_serializing_if = "Option::is_none"))]
    pub reach: Option<f64>,
    /// The view's name: xy, xz, yz or iso.
    pub view: &'static str,
}

/// What was written of a run's page (`arm.html`): summary.json's `html`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "summary", derive(serde::Serialize))]
pub struct PageInfo {
    /// Frames embedded.
    pub frames: usize,
    /// Every this many samples of the run is a frame (and the last).
    pub every: usize,
    /// File size, bytes.
    pub bytes: u64,
}

/// Writes `traj` (a run of `arm`) as CSV with every `every`-th sample and the last one;
/// every sample for `every <= 1`.
pub fn write_csv_every<const N: usize, D: Dynamics<N>>(
    arm: &D,
    traj: &Trajectory<N>,
    path: &Path,
    every: usize,
) -> std::io::Result<()> {
    if every <= 1 {
        return traj.write_csv(path);
    }
    let mut kept = Trajectory::with_capacity(
        traj.model_name(),
        arm.joint_names(),
        traj.integrator(),
        traj.len() / every + 2,
    )
    .with_dof(traj.dof());
    // Every k-th sample and the last, without a division per sample.
    let samples = traj.samples();
    for s in samples.iter().step_by(every) {
        kept.push(*s);
    }
    if let Some(last) = samples.last().filter(|_| (samples.len() - 1) % every != 0) {
        kept.push(*last);
    }
    kept.set_stats(traj.stats());
    kept.write_csv(path)
}

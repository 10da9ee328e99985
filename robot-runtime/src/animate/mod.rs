//! GIF animations of an arm: the links as a line from the base through every joint to
//! the end effector, round joint markers, the end effector's trace behind it, a time
//! label per frame, square axes of ±(reach + 0.1).
//!
//! Input is plain data: per sample, the points base..tip in the drawing plane (use
//! [`project_planar`] to get them from 3-D points). Frames are drawn with `plotters`
//! (shipped font, see [`crate::plot`]), mapped to a small fixed palette and written
//! with the `gif` crate; after the first frame only the changed rectangle is stored,
//! with unchanged pixels transparent, which keeps files small (a 121-frame 400x400
//! animation is well under a megabyte). Files are written atomically.
//!
//! ```no_run
//! use robot_runtime::animate::{Animation, write_gif};
//! let frames = vec![vec![[0.0, 0.0], [1.0, 0.0], [1.5, 0.5]]; 3];
//! let times = [0.0, 0.01, 0.02];
//! let stats = write_gif(
//!     std::path::Path::new("arm.gif"),
//!     &Animation::new("2R arm", &frames, &times, 1.5),
//! )?;
//! assert_eq!(stats.frames, 1); // every 10th sample
//! # Ok::<(), robot_runtime::plot::PlotError>(())
//! ```

mod encode;
mod frame;
mod view;

pub use encode::write_gif;
pub use frame::write_frame_png;
pub use view::{Plane, View, choose_plane, planar_plane, project_planar, project_view, reach_of};

use std::path::Path;

use crate::plot::{PlotError, check_size};

/// Default side of the square animation in pixels.
pub const DEFAULT_SIZE: u32 = 400;
/// Default sample stride: every 10th sample becomes a frame (as in the lecture).
pub const DEFAULT_EVERY: usize = 10;
/// Margin added to the reach for the axis limits: the axes span ±(reach + `AXIS_MARGIN`).
pub const AXIS_MARGIN: f64 = 0.1;

/// An animation of an arm over a simulated run.
#[derive(Debug, Clone)]
pub struct Animation<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// Per sample, the points from the base to the end effector in the drawing plane:
    /// origin, end of link 1, ..., end effector. Each sample needs at least one point.
    pub frames: &'a [Vec<[f64; 2]>],
    /// Sample times in seconds, one per entry of `frames`.
    pub times: &'a [f64],
    /// Reach of the arm (e.g. the sum of the link lengths, > 0): the axes span
    /// ±(reach + [`AXIS_MARGIN`]) in both directions.
    pub reach: f64,
    /// Draw every `every`-th sample (samples 0, every, 2 every, ...; at least 1).
    pub every: usize,
    /// Side of the square image in pixels.
    pub size: u32,
    /// Delay between frames in milliseconds (GIF resolution: 10 ms); `None`: real
    /// time from the sample spacing (`every` times the mean time step).
    pub frame_delay_ms: Option<u16>,
    /// Labels of the horizontal and vertical axes (see [`Plane::axis_labels`]).
    pub axis_labels: [&'a str; 2],
    /// Whether to draw the trace of the end effector behind the arm.
    pub trace: bool,
    /// A desired end-effector path, one point per sample (same length as `frames`): drawn
    /// whole as a thin green line over the actual trace, with a green ring at the
    /// current sample's desired point. `None` (the default) draws none.
    pub desired: Option<&'a [[f64; 2]]>,
}

impl<'a> Animation<'a> {
    /// An animation with the lecture's defaults: every 10th sample, 400x400 pixels,
    /// real-time delay, axes `x [m]` and `y [m]`, end-effector trace on.
    pub fn new(title: &'a str, frames: &'a [Vec<[f64; 2]>], times: &'a [f64], reach: f64) -> Self {
        Animation {
            title,
            frames,
            times,
            reach,
            every: DEFAULT_EVERY,
            size: DEFAULT_SIZE,
            frame_delay_ms: None,
            axis_labels: Plane::XY.axis_labels(),
            trace: true,
            desired: None,
        }
    }

    /// The sample indices that become frames: 0, every, 2 every, ... (`ceil(n / every)`
    /// of them for `n` samples).
    pub fn frame_samples(&self) -> impl Iterator<Item = usize> + use<> {
        (0..self.frames.len()).step_by(self.every.max(1))
    }

    /// The frame delay in GIF units of 10 ms (at least 2: viewers slow down smaller
    /// delays).
    pub fn delay_centiseconds(&self) -> u16 {
        let cs = match self.frame_delay_ms {
            Some(ms) => (f64::from(ms) / 10.0).round(),
            None => {
                let n = self.times.len();
                let span = if n >= 2 {
                    self.times[n - 1] - self.times[0]
                } else {
                    0.0
                };
                if n >= 2 && span.is_finite() && span > 0.0 {
                    (span / (n - 1) as f64 * self.every.max(1) as f64 * 100.0).round()
                } else {
                    10.0
                }
            }
        };
        cs.clamp(2.0, f64::from(u16::MAX)) as u16
    }
}

/// Summary of a written GIF.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GifStats {
    /// Number of frames.
    pub frames: usize,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// File size in bytes.
    pub bytes: u64,
}

fn validate(path: &Path, anim: &Animation<'_>) -> Result<(), PlotError> {
    check_size(path, anim.size, anim.size)?;
    if anim.frames.is_empty() {
        return Err(PlotError::invalid(path, "no samples to animate"));
    }
    if anim.times.len() != anim.frames.len() {
        return Err(PlotError::invalid(
            path,
            format!(
                "{} times for {} samples",
                anim.times.len(),
                anim.frames.len()
            ),
        ));
    }
    if anim.every == 0 {
        return Err(PlotError::invalid(path, "`every` must be at least 1"));
    }
    if !(anim.reach.is_finite() && anim.reach > 0.0) {
        return Err(PlotError::invalid(
            path,
            format!("reach must be finite and positive, got {}", anim.reach),
        ));
    }
    if let Some(i) = anim.times.iter().position(|t| !t.is_finite()) {
        return Err(PlotError::invalid(
            path,
            format!("time {i} is not finite ({})", anim.times[i]),
        ));
    }
    if let Some(d) = anim.desired {
        if d.len() != anim.frames.len() {
            return Err(PlotError::invalid(
                path,
                format!(
                    "{} desired points for {} samples",
                    d.len(),
                    anim.frames.len()
                ),
            ));
        }
        if let Some(i) = d
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(PlotError::invalid(
                path,
                format!("desired point {i} is not finite ({:?})", d[i]),
            ));
        }
    }
    for (i, f) in anim.frames.iter().enumerate() {
        if f.is_empty() {
            return Err(PlotError::invalid(
                path,
                format!("sample {i} has no points"),
            ));
        }
        if let Some(k) = f
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(PlotError::invalid(
                path,
                format!("sample {i} point {k} is not finite ({:?})", f[k]),
            ));
        }
    }
    Ok(())
}

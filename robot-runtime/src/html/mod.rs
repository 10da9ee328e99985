//! An interactive, self-contained 3-D page of a run (`arm.html`): the arm drawn through
//! its link frames' origins, joint axes, base, world axes, gravity, the end-effector trace
//! (and optionally a desired path beside it), with orbit / pan / zoom, playback, a time
//! slider, speed, the joint values and a synchronized joint plot.
//!
//! The page is one HTML file with the run's frames embedded as JSON
//! (`<script type="application/json" id="run-data">`) and a hand-written canvas renderer
//! (plain JavaScript, no library): nothing loads from anywhere, which a
//! `Content-Security-Policy` of `default-src 'none'` in the page also enforces, so it
//! works from `file://`. `arm.html#t=2.5` opens it paused at the sample nearest to
//! t = 2.5 s.
//!
//! Input is plain data ([`Scene`]): per frame the time, the joint values and the points
//! base, origin of link frame 1, ..., N (as `Dynamics::joint_positions` gives them);
//! optionally each joint's axis direction per frame ([`joint_axes`] computes them from a DH
//! table) and a desired end-effector path. [`frame_indices`] picks the frames of a long
//! run so that the page stays small (see there). Files are written atomically.
//!
//! ```no_run
//! use robot_runtime::html::{JointInfo, Scene, write_html};
//! let joints = [JointInfo::revolute("q1", 0)];
//! let times = [0.0, 0.1];
//! let q = [vec![0.0], vec![0.1]];
//! let points = [
//!     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
//!     vec![[0.0, 0.0, 0.0], [0.995, 0.0998, 0.0]],
//! ];
//! let scene = Scene::new("1R arm", &joints, &times, &q, &points);
//! let stats = write_html(std::path::Path::new("arm.html"), &scene)?;
//! assert_eq!(stats.frames, 2);
//! # Ok::<(), robot_runtime::plot::PlotError>(())
//! ```
//!
//! The module's parts: the page's input types here, the frames of a run ([`Frames`],
//! [`frame_indices`]: `frames`), the joints' placement and axes ([`Mount`], [`JointRow`],
//! [`joint_axes`]: `geometry`), and the page itself ([`render_html`], [`write_html`]:
//! `render`, with the markup and the renderer in `head.html` and `arm.js`).

mod frames;
mod geometry;
mod render;
#[cfg(test)]
mod tests;

pub use frames::{Frames, frame_indices};
pub use geometry::{JointRow, Mount, axis_points, joint_axes};
pub use render::{render_html, write_html};

use crate::animate::Plane;

/// At most this many frames go into a page, whatever the joint count.
pub const MAX_FRAMES: usize = 3000;
/// The embedded frames are kept to about this many bytes (the renderer adds about 30 kB).
pub const FRAME_BUDGET_BYTES: usize = 1_200_000;

/// One joint as the page names and shows it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointInfo {
    /// The joint variable's name.
    pub name: String,
    /// Prismatic joints show metres, revolute ones radians and degrees.
    pub prismatic: bool,
    /// Index into each frame's points (0 = base, k = origin of link frame k) of the point
    /// the joint's axis is drawn through (see [`axis_points`]).
    pub axis_at: usize,
}

impl JointInfo {
    /// A revolute joint whose axis is drawn through point `axis_at`.
    pub fn revolute(name: &str, axis_at: usize) -> Self {
        JointInfo {
            name: name.to_owned(),
            prismatic: false,
            axis_at,
        }
    }

    /// A prismatic joint whose axis is drawn through point `axis_at`.
    pub fn prismatic(name: &str, axis_at: usize) -> Self {
        JointInfo {
            name: name.to_owned(),
            prismatic: true,
            axis_at,
        }
    }
}

/// What the page shows: the frames of one run. All slices with one entry per frame have
/// the same length.
#[derive(Debug, Clone)]
pub struct Scene<'a> {
    /// Title (model and integrator, say).
    pub title: &'a str,
    /// A line under the title (settings, how the frames were picked).
    pub subtitle: &'a str,
    /// The joints, base to tip.
    pub joints: &'a [JointInfo],
    /// Time of each frame, s, non-decreasing.
    pub times: &'a [f64],
    /// Joint values of each frame (one per joint).
    pub q: &'a [Vec<f64>],
    /// Points of each frame in the base frame: the base origin, then the origin of every
    /// link frame 1..=N (`joints.len() + 1` points; the last is the end effector).
    pub points: &'a [Vec<[f64; 3]>],
    /// Per frame, each joint's axis direction (unit vectors, one per joint), drawn through
    /// the point [`JointInfo::axis_at`]; `None`: no axes drawn.
    pub axes: Option<&'a [Vec<[f64; 3]>]>,
    /// `Some(plane)` for a planar arm moving in that coordinate plane (the camera then
    /// looks straight at the plane), `None` for a spatial arm (an isometric-like view).
    pub plane: Option<Plane>,
    /// Acceleration of gravity in the base frame, m/s^2 (its direction is drawn, and its
    /// opposite is "up" on screen).
    pub gravity: [f64; 3],
    /// A desired end-effector path, one point per frame (`track`'s reference), drawn
    /// beside the actual trace.
    pub desired: Option<&'a [[f64; 3]]>,
    /// Number of samples of the run the frames were taken from (shown; 0: as many as
    /// frames).
    pub samples: usize,
}

impl<'a> Scene<'a> {
    /// A scene without axes or desired path, gravity `[0, 0, -9.81]`, spatial, no subtitle.
    pub fn new(
        title: &'a str,
        joints: &'a [JointInfo],
        times: &'a [f64],
        q: &'a [Vec<f64>],
        points: &'a [Vec<[f64; 3]>],
    ) -> Self {
        Scene {
            title,
            subtitle: "",
            joints,
            times,
            q,
            points,
            axes: None,
            plane: None,
            gravity: [0.0, 0.0, -9.81],
            desired: None,
            samples: 0,
        }
    }
}

/// Summary of a written page.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HtmlStats {
    /// Frames embedded.
    pub frames: usize,
    /// File size in bytes.
    pub bytes: u64,
}

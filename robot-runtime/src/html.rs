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
//! optionally each joint's axis direction per frame ([`dh_axes`] computes them from a DH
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

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use nalgebra::{Matrix4, Vector3};

use crate::animate::Plane;
use crate::plot::{PlotError, write_atomically};
use crate::{Dynamics, Trajectory};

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

/// Where a joint sits on the previous link frame, in numbers (as in the model files).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mount {
    /// Spong's DH row: T(i-1, i) = Rz(theta) Tz(d) Tx(a) Rx(alpha); joint i turns about
    /// z_{i-1}.
    Standard {
        /// Link length, m.
        a: f64,
        /// Link twist, rad.
        alpha: f64,
        /// Link offset, m.
        d: f64,
        /// Joint angle offset, rad.
        theta: f64,
    },
    /// Craig's DH row: T(i-1, i) = Rx(alpha) Tx(a) Rz(theta) Tz(d); joint i turns about z_i.
    Modified {
        /// Link length, m.
        a: f64,
        /// Link twist, rad.
        alpha: f64,
        /// Link offset, m.
        d: f64,
        /// Joint angle offset, rad.
        theta: f64,
    },
    /// A general frame: T(xyz) Rz(yaw) Ry(pitch) Rx(roll), then the joint about or along
    /// the unit `axis` of that frame, through its origin.
    Frame {
        /// Origin, m.
        xyz: [f64; 3],
        /// Roll, pitch, yaw, rad.
        rpy: [f64; 3],
        /// Unit axis.
        axis: [f64; 3],
    },
}

/// One joint's placement with numbers: the joint variable is added to `theta` (revolute)
/// or `d` (prismatic) of a DH row, or turns/slides a frame about/along its axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRow {
    /// Where the joint sits.
    pub mount: Mount,
    /// Whether the joint is prismatic.
    pub prismatic: bool,
}

/// Index (into base, o_1, ..., o_N) of the point each joint's axis passes through: in
/// standard DH joint i moves about z_{i-1} through o_{i-1}, in modified DH and general
/// frames about an axis through o_i.
pub fn axis_points(rows: &[JointRow]) -> Vec<usize> {
    rows.iter()
        .enumerate()
        .map(|(j, row)| match row.mount {
            Mount::Standard { .. } => j,
            Mount::Modified { .. } | Mount::Frame { .. } => j + 1,
        })
        .collect()
}

/// Forward kinematics of the joints at `q`: the origin of every link frame 1..=N and
/// every joint's axis direction (unit z of frame i-1 in standard DH, of frame i in
/// modified DH, the frame's axis otherwise), in the base frame.
pub fn joint_axes(rows: &[JointRow], q: &[f64]) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let rot = |axis: Vector3<f64>, t: f64| {
        Matrix4::from(nalgebra::Rotation3::from_axis_angle(
            &nalgebra::Unit::new_normalize(axis),
            t,
        ))
    };
    let rz = |t: f64| rot(Vector3::z(), t);
    let rx = |t: f64| rot(Vector3::x(), t);
    let ry = |t: f64| rot(Vector3::y(), t);
    let shift = |v: Vector3<f64>| Matrix4::new_translation(&v);
    let tz = |d: f64| shift(Vector3::new(0.0, 0.0, d));
    let tx = |a: f64| shift(Vector3::new(a, 0.0, 0.0));
    let col = |t: &Matrix4<f64>, u: [f64; 3]| {
        let v = t.fixed_view::<3, 3>(0, 0) * Vector3::from(u);
        [v.x, v.y, v.z]
    };
    let mut t = Matrix4::<f64>::identity();
    let mut origins = Vec::with_capacity(rows.len());
    let mut axes = Vec::with_capacity(rows.len());
    for (row, &qi) in rows.iter().zip(q) {
        let moved = |theta: f64, d: f64| {
            if row.prismatic {
                (theta, d + qi)
            } else {
                (theta + qi, d)
            }
        };
        match row.mount {
            Mount::Standard { a, alpha, d, theta } => {
                let (theta, d) = moved(theta, d);
                axes.push(col(&t, [0.0, 0.0, 1.0]));
                t = t * rz(theta) * tz(d) * tx(a) * rx(alpha);
            }
            Mount::Modified { a, alpha, d, theta } => {
                let (theta, d) = moved(theta, d);
                t = t * rx(alpha) * tx(a) * rz(theta) * tz(d);
                axes.push(col(&t, [0.0, 0.0, 1.0]));
            }
            Mount::Frame { xyz, rpy, axis } => {
                t = t * shift(Vector3::from(xyz)) * rz(rpy[2]) * ry(rpy[1]) * rx(rpy[0]);
                let u = Vector3::from(axis);
                t *= if row.prismatic {
                    shift(u * qi)
                } else {
                    rot(u, qi)
                };
                axes.push(col(&t, axis));
            }
        }
        origins.push([t[(0, 3)], t[(1, 3)], t[(2, 3)]]);
    }
    (origins, axes)
}

/// Renders the page and writes it to `path` (atomically). Errors, with no file written,
/// on empty or mismatched input, non-finite values, or an I/O failure.
pub fn write_html(path: &Path, scene: &Scene<'_>) -> Result<HtmlStats, PlotError> {
    let page = render_html(scene).map_err(|reason| PlotError::invalid(path, reason))?;
    write_atomically(path, |w| {
        w.write_all(page.as_bytes())
            .map_err(|e| PlotError::io(path, e))
    })?;
    Ok(HtmlStats {
        frames: scene.times.len(),
        bytes: page.len() as u64,
    })
}

/// The page as text; `Err` says what is wrong with the input.
pub fn render_html(scene: &Scene<'_>) -> Result<String, String> {
    validate(scene)?;
    let data = scene_json(scene);
    let title = html_escape(scene.title);
    // The template's placeholders: the title (HTML text, in the head part) and the data.
    let (head, tail) = TEMPLATE
        .split_once("{{DATA}}")
        .ok_or("template lacks {{DATA}}")?;
    let head = head.replace("{{TITLE}}", &title);
    let mut page = String::with_capacity(head.len() + data.len() + tail.len());
    page.push_str(&head);
    page.push_str(&data);
    page.push_str(tail);
    Ok(page)
}

fn validate(s: &Scene<'_>) -> Result<(), String> {
    let n = s.joints.len();
    let frames = s.times.len();
    if n == 0 {
        return Err("no joints".into());
    }
    if frames == 0 {
        return Err("no frames".into());
    }
    let count = |what: &str, len: usize| {
        if len == frames {
            Ok(())
        } else {
            Err(format!("{len} {what} for {frames} frames"))
        }
    };
    count("joint value rows", s.q.len())?;
    count("point rows", s.points.len())?;
    if let Some(a) = s.axes {
        count("axis rows", a.len())?;
    }
    if let Some(d) = s.desired {
        count("desired points", d.len())?;
    }
    if let Some(j) = s.joints.iter().find(|j| j.axis_at > n) {
        return Err(format!(
            "joint `{}`: axis point {} out of range (0..={n})",
            j.name, j.axis_at
        ));
    }
    if let Some(i) = s.times.iter().position(|t| !t.is_finite()) {
        return Err(format!("time of frame {i} is not finite"));
    }
    if let Some(i) = s.times.windows(2).position(|w| w[1] < w[0]) {
        return Err(format!("times decrease at frame {}", i + 1));
    }
    let finite3 = |p: &[f64; 3]| p.iter().all(|x| x.is_finite());
    for i in 0..frames {
        if s.q[i].len() != n || s.q[i].iter().any(|x| !x.is_finite()) {
            return Err(format!(
                "frame {i}: expected {n} finite joint values, got {:?}",
                s.q[i]
            ));
        }
        if s.points[i].len() != n + 1 || !s.points[i].iter().all(finite3) {
            return Err(format!(
                "frame {i}: expected {} finite points (base and {n} link frames), got {}",
                n + 1,
                s.points[i].len()
            ));
        }
        if let Some(a) = s.axes
            && (a[i].len() != n || !a[i].iter().all(finite3))
        {
            return Err(format!("frame {i}: expected {n} finite axis directions"));
        }
        if let Some(d) = s.desired
            && !finite3(&d[i])
        {
            return Err(format!("frame {i}: desired point is not finite"));
        }
    }
    if !s.gravity.iter().all(|x| x.is_finite()) {
        return Err("gravity is not finite".into());
    }
    Ok(())
}

/// Appends `x` with at most `decimals` decimals, trailing zeros dropped (`-0` as `0`).
fn push_num(out: &mut String, x: f64, decimals: usize) {
    let start = out.len();
    let _ = write!(out, "{x:.decimals$}");
    if out[start..].contains('.') {
        let trimmed = out.trim_end_matches('0').trim_end_matches('.').len();
        out.truncate(trimmed);
    }
    if &out[start..] == "-0" {
        out.truncate(start);
        out.push('0');
    }
}

fn push_nums(out: &mut String, xs: impl IntoIterator<Item = f64>, decimals: usize) {
    out.push('[');
    for (k, x) in xs.into_iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        push_num(out, x, decimals);
    }
    out.push(']');
}

/// A JSON string that is also safe inside `<script>`: `<`, `>`, `&` and the JavaScript
/// line separators are escaped too.
fn push_json_str(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 || matches!(c, '<' | '>' | '&' | '\u{2028}' | '\u{2029}') => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

fn html_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Decimals of the embedded numbers: times 1 µs, joint values 1e-4 rad (0.006°) or
/// 0.1 mm, positions 0.1 mm, axis directions 1e-3.
const T_DECIMALS: usize = 6;
const Q_DECIMALS: usize = 4;
const P_DECIMALS: usize = 4;
const AXIS_DECIMALS: usize = 3;

fn scene_json(s: &Scene<'_>) -> String {
    let frames = s.times.len();
    let n = s.joints.len();
    let mut o = String::with_capacity(frames * (16 + 50 * n) + 1024);
    o.push_str("{\"version\":1,\"title\":");
    push_json_str(&mut o, s.title);
    o.push_str(",\"subtitle\":");
    push_json_str(&mut o, s.subtitle);
    let _ = write!(
        o,
        ",\"samples\":{},\"frames\":{frames}",
        if s.samples == 0 { frames } else { s.samples }
    );
    o.push_str(",\"joints\":[");
    for (k, j) in s.joints.iter().enumerate() {
        if k > 0 {
            o.push(',');
        }
        o.push_str("{\"name\":");
        push_json_str(&mut o, &j.name);
        let _ = write!(
            o,
            ",\"prismatic\":{},\"axis_at\":{}}}",
            j.prismatic, j.axis_at
        );
    }
    o.push_str("],\"plane\":");
    o.push_str(match s.plane {
        None => "null",
        Some(Plane::XY) => "\"xy\"",
        Some(Plane::XZ) => "\"xz\"",
        Some(Plane::YZ) => "\"yz\"",
    });
    o.push_str(",\"gravity\":");
    push_nums(&mut o, s.gravity, 6);
    o.push_str(",\n\"t\":");
    push_nums(&mut o, s.times.iter().copied(), T_DECIMALS);
    o.push_str(",\n\"q\":[");
    for (i, q) in s.q.iter().enumerate() {
        if i > 0 {
            o.push(',');
        }
        push_nums(&mut o, q.iter().copied(), Q_DECIMALS);
    }
    o.push_str("],\n\"p\":[");
    for (i, pts) in s.points.iter().enumerate() {
        if i > 0 {
            o.push(',');
        }
        push_nums(&mut o, pts.iter().flatten().copied(), P_DECIMALS);
    }
    o.push_str("],\n\"axes\":");
    match s.axes {
        None => o.push_str("null"),
        Some(axes) => {
            o.push('[');
            for (i, a) in axes.iter().enumerate() {
                if i > 0 {
                    o.push(',');
                }
                push_nums(&mut o, a.iter().flatten().copied(), AXIS_DECIMALS);
            }
            o.push(']');
        }
    }
    o.push_str(",\n\"desired\":");
    match s.desired {
        None => o.push_str("null"),
        Some(d) => {
            o.push('[');
            for (i, p) in d.iter().enumerate() {
                if i > 0 {
                    o.push(',');
                }
                push_nums(&mut o, *p, P_DECIMALS);
            }
            o.push(']');
        }
    }
    o.push('}');
    o
}

/// The page: markup and style, then the renderer (`html/arm.js`) inlined.
const TEMPLATE: &str = concat!(
    include_str!("html/head.html"),
    include_str!("html/arm.js"),
    "</script>\n</body>\n</html>\n"
);

#[cfg(test)]
mod tests {
    use super::*;

    type Run = (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<[f64; 3]>>);

    fn planar_1r(frames: usize) -> Run {
        let times: Vec<f64> = (0..frames).map(|i| i as f64 * 0.1).collect();
        let q: Vec<Vec<f64>> = times.iter().map(|t| vec![-t]).collect();
        let pts = q
            .iter()
            .map(|q| vec![[0.0; 3], [q[0].cos(), q[0].sin(), 0.0]])
            .collect();
        (times, q, pts)
    }

    #[test]
    fn page_embeds_the_frames_and_loads_nothing() {
        let (times, q, pts) = planar_1r(5);
        let joints = [JointInfo::revolute("th<1>", 0)];
        let axes = vec![vec![[0.0, 0.0, 1.0]]; 5];
        let mut scene = Scene::new("1R \"arm\" </script>", &joints, &times, &q, &pts);
        scene.axes = Some(&axes);
        scene.plane = Some(Plane::XY);
        scene.gravity = [0.0, -9.81, 0.0];
        let page = render_html(&scene).expect("renders");
        assert!(page.starts_with("<!DOCTYPE html>"));
        // The title cannot end the script or inject markup.
        assert_eq!(page.matches("</script>").count(), 3, "{}", &page[..2000]);
        assert!(page.contains("<title>1R &quot;arm&quot; &lt;/script&gt;</title>"));
        let start = page.find("id=\"run-data\">").expect("data") + 14;
        let end = start + page[start..].find("</script>").expect("end");
        let data = &page[start..end];
        assert!(data.contains("\"t\":[0,0.1,0.2,0.3,0.4]"), "{data}");
        assert!(
            data.contains("\"q\":[[0],[-0.1],[-0.2],[-0.3],[-0.4]]"),
            "{data}"
        );
        assert!(data.contains("[0,0,0,0.995,-0.0998,0]"), "{data}");
        assert!(data.contains("\"plane\":\"xy\""), "{data}");
        assert!(data.contains("\"name\":\"th\\u003c1\\u003e\""), "{data}");
        assert!(data.contains("\"axes\":[[0,0,1],"), "{data}");
        assert!(data.contains("\"desired\":null"), "{data}");
        let lower = page.to_ascii_lowercase();
        for bad in [
            "://",
            "src=",
            "href=",
            "import",
            "fetch(",
            "url(",
            "xmlhttprequest",
            "websocket",
            "<link",
            "<img",
            "<iframe",
        ] {
            assert!(!lower.contains(bad), "page contains `{bad}`");
        }
        assert!(page.contains("default-src 'none'"));
    }

    #[test]
    fn bad_input_is_refused() {
        let (times, q, pts) = planar_1r(3);
        let joints = [JointInfo::revolute("q1", 0)];
        let ok = Scene::new("x", &joints, &times, &q, &pts);
        assert!(render_html(&ok).is_ok());
        let mut s = ok.clone();
        s.times = &times[..2];
        assert!(
            render_html(&s)
                .unwrap_err()
                .contains("3 joint value rows for 2 frames")
        );
        let bad_pts = vec![vec![[0.0; 3]]; 3];
        let mut s = ok.clone();
        s.points = &bad_pts;
        assert!(
            render_html(&s)
                .unwrap_err()
                .contains("expected 2 finite points")
        );
        let nan = vec![vec![f64::NAN]; 3];
        let mut s = ok.clone();
        s.q = &nan;
        assert!(render_html(&s).is_err());
        let desired = [[0.0; 3]; 2];
        let mut s = ok.clone();
        s.desired = Some(&desired);
        assert!(render_html(&s).unwrap_err().contains("2 desired points"));
        let far = [JointInfo::revolute("q1", 2)];
        let mut s = ok;
        s.joints = &far;
        assert!(render_html(&s).unwrap_err().contains("out of range"));
    }

    #[test]
    fn desired_path_is_embedded() {
        let (times, q, pts) = planar_1r(2);
        let joints = [JointInfo::prismatic("d1", 0)];
        let desired = [[1.0, 0.0, 0.0], [0.5, 0.25, 0.0]];
        let mut s = Scene::new("x", &joints, &times, &q, &pts);
        s.desired = Some(&desired);
        let page = render_html(&s).expect("renders");
        assert!(page.contains("\"desired\":[[1,0,0],[0.5,0.25,0]]"));
        assert!(page.contains("\"prismatic\":true"));
    }

    #[test]
    fn numbers_are_short() {
        let mut s = String::new();
        for (x, d) in [
            (1.0, 4),
            (-0.00001, 4),
            (0.12345678, 4),
            (-2.5, 6),
            (1e-7, 6),
        ] {
            push_num(&mut s, x, d);
            s.push(' ');
        }
        assert_eq!(s, "1 0 0.1235 -2.5 0 ");
    }

    #[test]
    fn frames_are_decimated_to_the_budget_keeping_the_last() {
        assert_eq!(frame_indices(0, 2), Vec::<usize>::new());
        assert_eq!(frame_indices(1, 2), [0]);
        let all = frame_indices(1201, 7);
        assert_eq!(all.len(), 1201);
        let long = frame_indices(12001, 7);
        assert!(long.len() <= MAX_FRAMES + 1, "{}", long.len());
        assert_eq!(long[1], long[2] - long[1]);
        assert_eq!(*long.last().expect("frames"), 12000);
        let wide = frame_indices(12001, 20);
        assert!(wide.len() * (16 + 50 * 20) <= FRAME_BUDGET_BYTES + 2000);
    }

    #[test]
    fn the_gif_views_match_the_page_camera() {
        use crate::animate::{View, planar_plane, project_view};
        // Isometric, like the page's default spatial camera: from (1, 1, 1), z up.
        let iso = |p| View::Iso.project(p);
        let [u, v] = iso([1.0, 1.0, 1.0]);
        assert!(
            u.abs() < 1e-12 && v.abs() < 1e-12,
            "the view direction is a point"
        );
        assert!(iso([0.0, 0.0, 1.0])[1] > 0.0, "z up");
        assert!(iso([1.0, 0.0, 0.0])[0] < 0.0 && iso([0.0, 1.0, 0.0])[0] > 0.0);
        assert_eq!("XZ".parse::<View>(), Ok(View::Plane(Plane::XZ)));
        assert!(
            "top"
                .parse::<View>()
                .unwrap_err()
                .contains("xy, xz, yz, iso")
        );
        let flat = vec![vec![[0.0, 0.0, 0.2], [1.0, 0.5, 0.2]]];
        assert_eq!(planar_plane(&flat), Some(Plane::XY));
        assert_eq!(View::default_for(&flat), View::Plane(Plane::XY));
        let spatial = vec![vec![[0.0; 3], [1.0, 0.5, 0.2]]];
        assert_eq!(planar_plane(&spatial), None);
        assert_eq!(View::default_for(&spatial), View::Iso);
        let [a, b] = project_view(&spatial, View::Plane(Plane::YZ))[0][1];
        assert_eq!((a, b), (0.5, 0.2));
    }

    #[test]
    fn joint_axes_follow_both_conventions_and_frames() {
        // Planar 2R in standard DH: both axes along z, through the base and o_1.
        let std_row = |a: f64, alpha: f64| JointRow {
            mount: Mount::Standard {
                a,
                alpha,
                d: 0.0,
                theta: 0.0,
            },
            prismatic: false,
        };
        let mod_row = |a: f64, alpha: f64| JointRow {
            mount: Mount::Modified {
                a,
                alpha,
                d: 0.0,
                theta: 0.0,
            },
            prismatic: false,
        };
        let rows = [std_row(0.5, 0.0), std_row(0.4, 0.0)];
        let (o, z) = joint_axes(&rows, &[0.0, 1.0]);
        assert!((o[0][0] - 0.5).abs() < 1e-12 && o[0][1].abs() < 1e-12);
        assert!((o[1][0] - (0.5 + 0.4 * 1f64.cos())).abs() < 1e-12);
        assert!((o[1][1] - 0.4 * 1f64.sin()).abs() < 1e-12);
        assert_eq!(z, [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]);
        assert_eq!(axis_points(&rows), [0, 1]);
        // Standard: a twist of pi/2 on joint 1 tilts joint 2's axis (z_1) to -y.
        let (_, z) = joint_axes(
            &[std_row(0.0, std::f64::consts::FRAC_PI_2), std_row(0.3, 0.0)],
            &[0.0, 0.0],
        );
        assert!((z[1][1] + 1.0).abs() < 1e-12, "{z:?}");
        // Modified: the twist of row 2 acts before joint 2, whose axis is z_2 = -y.
        let rows = [
            mod_row(0.0, 0.0),
            mod_row(0.0, -std::f64::consts::FRAC_PI_2),
        ];
        let (o, z) = joint_axes(&rows, &[0.0, 0.3]);
        assert!((z[1][1] - 1.0).abs() < 1e-12, "{z:?}");
        assert!((z[0][2] - 1.0).abs() < 1e-12 && z[0][0].abs() < 1e-12);
        assert!(o[1].iter().all(|x| x.abs() < 1e-12));
        assert_eq!(axis_points(&rows), [1, 2]);
        // A prismatic joint moves its frame along its axis.
        let slide = JointRow {
            mount: Mount::Standard {
                a: 0.0,
                alpha: 0.0,
                d: 0.1,
                theta: 0.0,
            },
            prismatic: true,
        };
        let (o, _) = joint_axes(&[slide], &[0.2]);
        assert!((o[0][2] - 0.3).abs() < 1e-12);
        // A frame: origin 1 m up, rolled by pi/2, turning about its y axis, which the roll
        // has laid along base z; the next frame sits 0.5 m along its x.
        let frame = |xyz: [f64; 3], rpy: [f64; 3], axis: [f64; 3]| JointRow {
            mount: Mount::Frame { xyz, rpy, axis },
            prismatic: false,
        };
        let rows = [
            frame(
                [0.0, 0.0, 1.0],
                [std::f64::consts::FRAC_PI_2, 0.0, 0.0],
                [0.0, 1.0, 0.0],
            ),
            frame([0.5, 0.0, 0.0], [0.0; 3], [1.0, 0.0, 0.0]),
        ];
        let (o, z) = joint_axes(&rows, &[std::f64::consts::FRAC_PI_2, 0.0]);
        assert!((z[0][2] - 1.0).abs() < 1e-12, "{z:?}");
        assert!((o[0][2] - 1.0).abs() < 1e-12, "{o:?}");
        // Turned by pi/2 about base z, frame 1's x points along base y.
        assert!(
            (o[1][1] - 0.5).abs() < 1e-12 && (o[1][2] - 1.0).abs() < 1e-12,
            "{o:?}"
        );
        assert!((z[1][1] - 1.0).abs() < 1e-12, "{z:?}");
        assert_eq!(axis_points(&rows), [1, 2]);
    }
}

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

use std::borrow::Cow;
use std::fs;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::plot::{
    FONT, PlotError, Rgb, check_size, downsample, ensure_font, polyline_chunks, tick_format,
    write_atomically, write_png,
};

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

/// A coordinate plane to draw a spatial arm in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Plane {
    /// Horizontal x, vertical y (drops z): planar arms moving in x-y.
    XY,
    /// Horizontal x, vertical z (drops y).
    XZ,
    /// Horizontal y, vertical z (drops x).
    YZ,
}

impl Plane {
    /// The point's coordinates in this plane (horizontal, vertical).
    pub fn project(self, p: [f64; 3]) -> [f64; 2] {
        match self {
            Plane::XY => [p[0], p[1]],
            Plane::XZ => [p[0], p[2]],
            Plane::YZ => [p[1], p[2]],
        }
    }

    /// Axis labels (horizontal, vertical), e.g. `["x [m]", "y [m]"]`.
    pub fn axis_labels(self) -> [&'static str; 2] {
        match self {
            Plane::XY => ["x [m]", "y [m]"],
            Plane::XZ => ["x [m]", "z [m]"],
            Plane::YZ => ["y [m]", "z [m]"],
        }
    }
}

/// Chooses the drawing plane for a run: the plane orthogonal to the coordinate axis
/// along which all points of all samples vary least (smallest max - min). Ties, and
/// an arm that moves only in x-y, give [`Plane::XY`]; then z is preferred as the
/// vertical axis ([`Plane::XZ`] before [`Plane::YZ`]). Non-finite coordinates are
/// ignored.
pub fn choose_plane(frames: &[Vec<[f64; 3]>]) -> Plane {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in frames.iter().flatten() {
        for a in 0..3 {
            if p[a].is_finite() {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
    }
    let span: Vec<f64> = (0..3)
        .map(|a| if hi[a] >= lo[a] { hi[a] - lo[a] } else { 0.0 })
        .collect();
    let scale = span.iter().cloned().fold(0.0, f64::max);
    let tol = scale * 1e-9;
    if span[2] <= span[0] + tol && span[2] <= span[1] + tol {
        Plane::XY
    } else if span[1] <= span[0] + tol {
        Plane::XZ
    } else {
        Plane::YZ
    }
}

/// Projects 3-D points (per sample: base..end effector) into the plane chosen by
/// [`choose_plane`]; returns the plane (for its axis labels) and the 2-D frames.
pub fn project_planar(frames: &[Vec<[f64; 3]>]) -> (Plane, Vec<Vec<[f64; 2]>>) {
    let plane = choose_plane(frames);
    let out = frames
        .iter()
        .map(|f| f.iter().map(|&p| plane.project(p)).collect())
        .collect();
    (plane, out)
}

/// The coordinate plane that every point of every sample lies in (to within 1e-9 of the
/// largest extent along an axis, and 1e-12 m), or `None` if the points span all three
/// dimensions: a planar arm (moving in x-y, or in parallel planes of constant z, ...)
/// gives its plane, a spatial one `None`. Non-finite coordinates are ignored.
pub fn planar_plane(frames: &[Vec<[f64; 3]>]) -> Option<Plane> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in frames.iter().flatten() {
        for a in 0..3 {
            if p[a].is_finite() {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
    }
    let span = |a: usize| if hi[a] >= lo[a] { hi[a] - lo[a] } else { 0.0 };
    let scale = (0..3).map(span).fold(0.0, f64::max);
    let plane = choose_plane(frames);
    let dropped = match plane {
        Plane::XY => 2,
        Plane::XZ => 1,
        Plane::YZ => 0,
    };
    (span(dropped) <= (scale * 1e-9).max(1e-12)).then_some(plane)
}

/// How the GIF shows the arm: orthogonally projected on a coordinate plane, or in an
/// isometric view (the default for spatial arms, see [`View::default_for`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum View {
    /// Orthogonal projection on a coordinate plane.
    Plane(Plane),
    /// Isometric: seen from the direction (1, 1, 1), z up. Horizontal screen axis
    /// (y - x)/sqrt(2), vertical (2z - x - y)/sqrt(6): x points to the lower left, y to
    /// the lower right, z up, each shortened by the same factor sqrt(2/3).
    Iso,
}

impl View {
    /// The names `--view` takes.
    pub const NAMES: &'static str = "xy, xz, yz, iso";

    /// The view for a run when none is asked for: a planar arm's own plane
    /// ([`planar_plane`]), else [`View::Iso`].
    pub fn default_for(frames: &[Vec<[f64; 3]>]) -> View {
        planar_plane(frames).map_or(View::Iso, View::Plane)
    }

    /// The point's coordinates on screen (horizontal, vertical), in metres.
    pub fn project(self, p: [f64; 3]) -> [f64; 2] {
        match self {
            View::Plane(plane) => plane.project(p),
            View::Iso => [
                (p[1] - p[0]) * std::f64::consts::FRAC_1_SQRT_2,
                (2.0 * p[2] - p[0] - p[1]) / 6f64.sqrt(),
            ],
        }
    }

    /// Axis labels (horizontal, vertical).
    pub fn axis_labels(self) -> [&'static str; 2] {
        match self {
            View::Plane(plane) => plane.axis_labels(),
            View::Iso => ["isometric: (y - x)/√2 [m]", "(2z - x - y)/√6 [m]"],
        }
    }

    /// The lower-case name (`xy`, `xz`, `yz`, `iso`).
    pub fn name(self) -> &'static str {
        match self {
            View::Plane(Plane::XY) => "xy",
            View::Plane(Plane::XZ) => "xz",
            View::Plane(Plane::YZ) => "yz",
            View::Iso => "iso",
        }
    }
}

impl std::str::FromStr for View {
    type Err = String;

    fn from_str(s: &str) -> Result<View, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "xy" => Ok(View::Plane(Plane::XY)),
            "xz" => Ok(View::Plane(Plane::XZ)),
            "yz" => Ok(View::Plane(Plane::YZ)),
            "iso" => Ok(View::Iso),
            _ => Err(format!("unknown view `{s}`; valid: {}", View::NAMES)),
        }
    }
}

/// Projects 3-D points (per sample: base..end effector) for the view.
pub fn project_view(frames: &[Vec<[f64; 3]>], view: View) -> Vec<Vec<[f64; 2]>> {
    frames
        .iter()
        .map(|f| f.iter().map(|&p| view.project(p)).collect())
        .collect()
}

/// The largest distance of any point from the origin, a fallback `reach` when the
/// link lengths are not at hand (0 for no points; non-finite points are ignored).
pub fn reach_of(frames: &[Vec<[f64; 2]>]) -> f64 {
    frames
        .iter()
        .flatten()
        .map(|p| p[0].hypot(p[1]))
        .filter(|r| r.is_finite())
        .fold(0.0, f64::max)
}

/// Renders the animation and writes it as an endlessly looping GIF to `path`
/// (atomically). Errors, with no file written, on empty or mismatched input, NaN or
/// infinite values, `reach <= 0`, `every == 0`, a size outside
/// [`crate::plot::MIN_SIDE`]..=[`crate::plot::MAX_SIDE`], or an I/O failure.
pub fn write_gif(path: &Path, anim: &Animation<'_>) -> Result<GifStats, PlotError> {
    validate(path, anim)?;
    ensure_font(path)?;
    let size = anim.size;
    let side = size as u16; // size <= MAX_SIDE < u16::MAX, checked above
    static PALETTE: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
    let (palette, lut) = PALETTE.get_or_init(palette);
    let delay = anim.delay_centiseconds();
    let layout = Layout::new(size);
    let npx = size as usize * size as usize;
    let mut rgb = vec![255u8; npx * 3];
    let mut prev: Vec<u8> = Vec::new();
    let mut cur = vec![0u8; npx];
    let mut count = 0usize;

    write_atomically(path, |out| {
        let mut enc =
            gif::Encoder::new(out, side, side, palette).map_err(|e| PlotError::encode(path, e))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| PlotError::encode(path, e))?;
        for i in anim.frame_samples() {
            render_frame(path, anim, &layout, i, &mut rgb)?;
            for (k, px) in rgb.chunks_exact(3).enumerate() {
                cur[k] = lut[lut_index(px[0], px[1], px[2])];
            }
            let mut frame = if prev.is_empty() {
                gif::Frame::from_indexed_pixels(side, side, cur.clone(), None)
            } else {
                delta_frame(&prev, &cur, size as usize)
            };
            frame.delay = delay;
            frame.dispose = gif::DisposalMethod::Keep;
            enc.write_frame(&frame)
                .map_err(|e| PlotError::encode(path, e))?;
            std::mem::swap(&mut prev, &mut cur);
            if cur.is_empty() {
                cur = vec![0u8; npx];
            }
            count += 1;
        }
        enc.into_inner().map_err(|e| PlotError::encode(path, e))?;
        Ok(())
    })?;
    let bytes = fs::metadata(path)
        .map_err(|e| PlotError::io(path, e))?
        .len();
    Ok(GifStats {
        frames: count,
        width: size,
        height: size,
        bytes,
    })
}

/// Writes the frame of sample `sample` (trace up to that sample) as a PNG of the
/// animation's size, e.g. for a still in a report. Same checks as [`write_gif`], and
/// `sample` must be below the number of samples.
pub fn write_frame_png(path: &Path, anim: &Animation<'_>, sample: usize) -> Result<(), PlotError> {
    validate(path, anim)?;
    if sample >= anim.frames.len() {
        return Err(PlotError::invalid(
            path,
            format!(
                "sample {sample} out of range: {} samples",
                anim.frames.len()
            ),
        ));
    }
    ensure_font(path)?;
    let layout = Layout::new(anim.size);
    let mut rgb = vec![255u8; anim.size as usize * anim.size as usize * 3];
    render_frame(path, anim, &layout, sample, &mut rgb)?;
    write_png(path, anim.size, anim.size, &rgb)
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

/// Pixel layout of a square frame such that the plotting area is square.
struct Layout {
    size: u32,
    top: u32,
    bottom: u32,
    left: u32,
    right: u32,
    x_area: u32,
    y_area: u32,
    k: f64,
}

impl Layout {
    /// The layout of the supersampled canvas of an image of `size` pixels.
    fn new(size: u32) -> Self {
        let size = size * SUPERSAMPLE;
        let k = size as f64 / DEFAULT_SIZE as f64;
        let px = |v: f64| (v * k).round().max(1.0) as u32;
        let top = px(36.0);
        let bottom = px(8.0);
        let left = px(8.0);
        let x_area = px(46.0);
        let y_area = px(54.0);
        // Plot width = size - left - right - y_area; height = size - top - bottom - x_area.
        let right = (top + bottom + x_area).saturating_sub(left + y_area);
        Layout {
            size,
            top,
            bottom,
            left,
            right,
            x_area,
            y_area,
            k,
        }
    }

    fn px(&self, v: f64) -> u32 {
        (v * self.k).round().max(1.0) as u32
    }

    fn font(&self, v: f64) -> f64 {
        (v * self.k).max(9.0 * SUPERSAMPLE as f64)
    }
}

const BG: RGBColor = RGBColor(255, 255, 255);
const GRID: RGBColor = RGBColor(222, 222, 222);
const AXIS: RGBColor = RGBColor(90, 90, 90);
const TEXT: RGBColor = RGBColor(30, 30, 30);
const LINK: RGBColor = RGBColor(31, 119, 180);
const TRACE: RGBColor = RGBColor(214, 39, 40);
const JOINT_EDGE: RGBColor = RGBColor(30, 30, 30);
/// The desired end-effector path (the palette's green).
const DESIRED: RGBColor = RGBColor(44, 160, 44);

fn render_frame(
    path: &Path,
    anim: &Animation<'_>,
    layout: &Layout,
    sample: usize,
    rgb: &mut [u8],
) -> Result<(), PlotError> {
    let big = layout.size;
    let out = big / SUPERSAMPLE;
    let mut hi = vec![255u8; big as usize * big as usize * 3];
    {
        let backend = BitMapBackend::<plotters::backend::RGBPixel>::with_buffer_and_format(
            &mut hi,
            (big, big),
        )
        .map_err(|e| PlotError::draw(path, e))?;
        let root = backend.into_drawing_area();
        draw_frame(&root, anim, layout, sample).map_err(|e| PlotError::draw(path, e))?;
        root.present().map_err(|e| PlotError::draw(path, e))?;
    }
    let small = downsample(&hi, out, out, SUPERSAMPLE);
    rgb.copy_from_slice(&small);
    Ok(())
}

/// Frames are drawn at this multiple of the size and averaged down (antialiasing).
const SUPERSAMPLE: u32 = 2;

type DrawResult<T> =
    Result<T, DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

fn draw_frame(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    anim: &Animation<'_>,
    l: &Layout,
    sample: usize,
) -> DrawResult<()> {
    root.fill(&BG)?;
    if !anim.title.is_empty() {
        let style = (FONT, l.font(19.0))
            .into_font()
            .color(&TEXT)
            .pos(Pos::new(HPos::Center, VPos::Center));
        root.draw(&Text::new(
            anim.title.to_string(),
            ((l.size / 2) as i32, (l.top / 2) as i32),
            style,
        ))?;
    }
    let area = root.margin(l.top, l.bottom, l.left, l.right);
    let lim = anim.reach + AXIS_MARGIN;
    let mut chart = ChartBuilder::on(&area)
        .x_label_area_size(l.x_area)
        .y_label_area_size(l.y_area)
        .build_cartesian_2d(-lim..lim, -lim..lim)?;
    let fmt = tick_format(2.0 * lim);
    chart
        .configure_mesh()
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .bold_line_style(GRID.stroke_width(1))
        .light_line_style(BG.stroke_width(0))
        .max_light_lines(0)
        .axis_style(AXIS.stroke_width(1))
        .x_labels(7)
        .y_labels(7)
        .label_style((FONT, l.font(13.0)).into_font().color(&TEXT))
        .axis_desc_style((FONT, l.font(14.0)).into_font().color(&TEXT))
        .x_desc(anim.axis_labels[0])
        .y_desc(anim.axis_labels[1])
        .draw()?;

    let pt = |p: &[f64; 2]| (p[0], p[1]);
    if anim.trace && sample > 0 {
        let tip: Vec<(f64, f64)> = anim.frames[..=sample]
            .iter()
            .filter_map(|f| f.last().map(pt))
            .collect();
        let style = TRACE.stroke_width(l.px(2.0));
        chart.draw_series(polyline_chunks(&tip).map(|c| PathElement::new(c.to_vec(), style)))?;
    }
    // The desired path on top of the actual trace, thinner: both stay visible.
    if let Some(d) = anim.desired {
        let path: Vec<(f64, f64)> = d.iter().map(pt).collect();
        let style = DESIRED.stroke_width(l.px(1.0));
        chart.draw_series(polyline_chunks(&path).map(|c| PathElement::new(c.to_vec(), style)))?;
    }
    let points: Vec<(f64, f64)> = anim.frames[sample].iter().map(pt).collect();
    if points.len() >= 2 {
        chart.draw_series(std::iter::once(PathElement::new(
            points.clone(),
            LINK.stroke_width(l.px(4.0)),
        )))?;
    }
    let r = l.px(5.0);
    for (k, &p) in points.iter().enumerate() {
        let fill = if k == 0 { JOINT_EDGE } else { BG };
        chart.draw_series(std::iter::once(Circle::new(p, r, fill.filled())))?;
        chart.draw_series(std::iter::once(Circle::new(
            p,
            r,
            JOINT_EDGE.stroke_width(l.px(2.0)),
        )))?;
    }

    if let Some(d) = anim.desired {
        chart.draw_series(std::iter::once(Circle::new(
            pt(&d[sample]),
            l.px(7.0),
            DESIRED.stroke_width(l.px(2.0)),
        )))?;
    }

    // Time label in the top-left corner of the plotting area, on a white box.
    let plot = chart.plotting_area().strip_coord_spec();
    let font = (FONT, l.font(14.0)).into_font().color(&TEXT);
    let label = format!("t = {:.2} s", anim.times[sample]);
    let (tw, th) = plot.estimate_text_size(&label, &font)?;
    let pad = l.px(5.0) as i32;
    let (x0, y0) = (l.px(6.0) as i32, l.px(6.0) as i32);
    plot.draw(&Rectangle::new(
        [
            (x0, y0),
            (x0 + tw as i32 + 2 * pad, y0 + th as i32 + 2 * pad),
        ],
        BG.filled(),
    ))?;
    plot.draw(&Rectangle::new(
        [
            (x0, y0),
            (x0 + tw as i32 + 2 * pad, y0 + th as i32 + 2 * pad),
        ],
        RGBColor(170, 170, 170).stroke_width(1),
    ))?;
    plot.draw(&Text::new(label, (x0 + pad, y0 + pad), font))?;
    Ok(())
}

/// Palette index of the transparent colour used in delta frames.
const TRANSPARENT: u8 = 127;

/// The global palette (128 RGB entries; the last is the transparent slot) and a
/// 15-bit RGB -> palette index lookup table (nearest entry).
fn palette() -> (Vec<u8>, Vec<u8>) {
    let mut colors: Vec<[u8; 3]> = Vec::new();
    // Greys for text antialiasing, grid and axes.
    for g in 0..=32u32 {
        let v = (g * 255 / 32) as u8;
        colors.push([v, v, v]);
    }
    // Drawing colours and their blends with white and with black.
    let named = [
        LINK,
        TRACE,
        Rgb::GREEN.to_plotters(),
        Rgb::ORANGE.to_plotters(),
    ];
    for c in named {
        for step in 0..8u32 {
            let mix = |v: u8, to: u32| ((u32::from(v) * (8 - step) + to * step) / 8) as u8;
            colors.push([mix(c.0, 255), mix(c.1, 255), mix(c.2, 255)]);
            if step > 0 && step < 6 {
                colors.push([mix(c.0, 0), mix(c.1, 0), mix(c.2, 0)]);
            }
        }
    }
    colors.truncate(TRANSPARENT as usize);
    let mut pal = Vec::with_capacity((TRANSPARENT as usize + 1) * 3);
    for c in &colors {
        pal.extend_from_slice(c);
    }
    // Pad up to 128 entries (the transparent slot is the last), white.
    while pal.len() < (TRANSPARENT as usize + 1) * 3 {
        pal.extend_from_slice(&[255, 255, 255]);
    }
    let mut lut = vec![0u8; 1 << 15];
    for (i, slot) in lut.iter_mut().enumerate() {
        let r = ((i >> 10) & 31) as i32 * 255 / 31;
        let g = ((i >> 5) & 31) as i32 * 255 / 31;
        let b = (i & 31) as i32 * 255 / 31;
        let mut best = 0usize;
        let mut best_d = i32::MAX;
        for (k, c) in colors.iter().enumerate() {
            let dr = r - i32::from(c[0]);
            let dg = g - i32::from(c[1]);
            let db = b - i32::from(c[2]);
            let d = 3 * dr * dr + 4 * dg * dg + 2 * db * db;
            if d < best_d {
                best_d = d;
                best = k;
            }
        }
        *slot = best as u8;
    }
    (pal, lut)
}

fn lut_index(r: u8, g: u8, b: u8) -> usize {
    (usize::from(r >> 3) << 10) | (usize::from(g >> 3) << 5) | usize::from(b >> 3)
}

/// A frame holding only the bounding box of the pixels that changed from `prev` to
/// `cur`, unchanged pixels transparent; a 1x1 transparent frame if nothing changed.
fn delta_frame(prev: &[u8], cur: &[u8], side: usize) -> gif::Frame<'static> {
    let (mut x0, mut y0, mut x1, mut y1) = (side, side, 0usize, 0usize);
    for y in 0..side {
        let row = y * side;
        for x in 0..side {
            if prev[row + x] != cur[row + x] {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if x0 > x1 {
        return gif::Frame {
            width: 1,
            height: 1,
            buffer: Cow::Owned(vec![TRANSPARENT]),
            transparent: Some(TRANSPARENT),
            ..gif::Frame::default()
        };
    }
    let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
    let mut buf = Vec::with_capacity(w * h);
    for y in y0..=y1 {
        let row = y * side;
        for x in x0..=x1 {
            let c = cur[row + x];
            buf.push(if c == prev[row + x] { TRANSPARENT } else { c });
        }
    }
    gif::Frame {
        left: x0 as u16,
        top: y0 as u16,
        width: w as u16,
        height: h as u16,
        buffer: Cow::Owned(buf),
        transparent: Some(TRANSPARENT),
        ..gif::Frame::default()
    }
}

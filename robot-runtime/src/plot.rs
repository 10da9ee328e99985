//! PNG line plots of simulation outputs: joint positions and energies over time.
//!
//! Everything here takes plain data (slices of `f64`), so it does not depend on the
//! rest of the crate. Drawing uses `plotters` on an in-memory RGB buffer with a font
//! shipped in the repository (`assets/fonts/DejaVuSans.ttf`, no system font
//! libraries), and the PNG is encoded with the `png` crate. Files are written
//! atomically: a temporary file in the same directory is renamed over the target, so
//! a failed call never leaves a partial or stray file behind.
//!
//! ```no_run
//! use robot_runtime::plot::{Joint, joints_plot};
//! let t = [0.0, 0.5, 1.0];
//! let q1 = [0.0, 0.3, 0.5];
//! let q2 = [0.0, -0.2, -0.1];
//! joints_plot(
//!     std::path::Path::new("joints.png"),
//!     "2R arm",
//!     &t,
//!     &[Joint::revolute("θ1", &q1), Joint::revolute("θ2", &q2)],
//! )?;
//! # Ok::<(), robot_runtime::plot::PlotError>(())
//! ```

use std::borrow::Cow;
use std::fs::File;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

/// Default width of a line plot in pixels.
pub const DEFAULT_WIDTH: u32 = 1000;
/// Default height of a line plot in pixels.
pub const DEFAULT_HEIGHT: u32 = 600;
/// Smallest accepted image side in pixels.
pub const MIN_SIDE: u32 = 64;
/// Largest accepted image side in pixels.
pub const MAX_SIDE: u32 = 8192;

/// The font family name under which the shipped font is registered.
pub(crate) const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// An error while drawing or writing a plot or animation; every variant names the
/// output file.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The input data or options are unusable (empty, NaN, mismatched lengths, ...).
    #[error("{path}: invalid plot input: {reason}")]
    InvalidInput {
        /// The file that was to be written.
        path: PathBuf,
        /// What is wrong with the input.
        reason: String,
    },
    /// Rendering failed (font or drawing backend).
    #[error("{path}: drawing failed: {reason}")]
    Draw {
        /// The file that was to be written.
        path: PathBuf,
        /// The backend's message.
        reason: String,
    },
    /// Encoding the PNG or GIF failed.
    #[error("{path}: encoding failed: {reason}")]
    Encode {
        /// The file that was to be written.
        path: PathBuf,
        /// The encoder's message.
        reason: String,
    },
    /// Creating, writing or renaming the file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file that was to be written.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: io::Error,
    },
}

impl PlotError {
    /// The output file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            PlotError::InvalidInput { path, .. }
            | PlotError::Draw { path, .. }
            | PlotError::Encode { path, .. }
            | PlotError::Io { path, .. } => path,
        }
    }

    pub(crate) fn invalid(path: &Path, reason: impl Into<String>) -> Self {
        PlotError::InvalidInput {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    pub(crate) fn draw(path: &Path, reason: impl ToString) -> Self {
        PlotError::Draw {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        }
    }

    pub(crate) fn encode(path: &Path, reason: impl ToString) -> Self {
        PlotError::Encode {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        }
    }

    pub(crate) fn io(path: &Path, source: io::Error) -> Self {
        PlotError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// An RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Red (the lecture's theta1).
    pub const RED: Rgb = Rgb(214, 39, 40);
    /// Blue (the lecture's theta2).
    pub const BLUE: Rgb = Rgb(31, 119, 180);
    /// Green.
    pub const GREEN: Rgb = Rgb(44, 160, 44);
    /// Orange.
    pub const ORANGE: Rgb = Rgb(255, 127, 14);
    /// Purple.
    pub const PURPLE: Rgb = Rgb(148, 103, 189);
    /// Brown.
    pub const BROWN: Rgb = Rgb(140, 86, 75);
    /// Magenta.
    pub const MAGENTA: Rgb = Rgb(227, 119, 194);
    /// Olive.
    pub const OLIVE: Rgb = Rgb(188, 189, 34);
    /// Teal.
    pub const TEAL: Rgb = Rgb(23, 190, 207);
    /// Near-black.
    pub const BLACK: Rgb = Rgb(30, 30, 30);

    pub(crate) fn to_plotters(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// How a series' line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LineStyle {
    /// A continuous line.
    Solid,
    /// Long dashes.
    Dashed,
    /// Alternating long dashes and dots.
    DashDot,
    /// Dots.
    Dotted,
}

impl LineStyle {
    /// On/off lengths in pixels for a line of width `w`; `None` for solid.
    fn pattern(self, w: f64) -> Option<Vec<f64>> {
        match self {
            LineStyle::Solid => None,
            LineStyle::Dashed => Some(vec![6.0 * w, 3.5 * w]),
            LineStyle::DashDot => Some(vec![6.0 * w, 2.5 * w, 1.0 * w, 2.5 * w]),
            LineStyle::Dotted => Some(vec![1.0 * w, 2.0 * w]),
        }
    }
}

/// One curve of a [`LinePlot`]: `values[i]` is plotted at `x[i]`.
#[derive(Debug, Clone)]
pub struct Series<'a> {
    /// Legend text.
    pub label: Cow<'a, str>,
    /// Ordinates, as many as the plot's abscissae.
    pub values: &'a [f64],
    /// Stroke pattern.
    pub style: LineStyle,
    /// Line colour.
    pub color: Rgb,
}

/// A line plot: several series over a shared abscissa, with title, axis labels,
/// grid and legend. Axis limits come from the data.
#[derive(Debug, Clone)]
pub struct LinePlot<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// Label of the horizontal axis, e.g. `"time [s]"`.
    pub x_label: &'a str,
    /// Label of the vertical axis, e.g. `"q [rad]"`.
    pub y_label: &'a str,
    /// Abscissae (at least 2, finite).
    pub x: &'a [f64],
    /// The curves (at least 1).
    pub series: Vec<Series<'a>>,
    /// Image width in pixels ([`MIN_SIDE`]..=[`MAX_SIDE`]).
    pub width: u32,
    /// Image height in pixels ([`MIN_SIDE`]..=[`MAX_SIDE`]).
    pub height: u32,
}

impl<'a> LinePlot<'a> {
    /// A plot without series, of the default size [`DEFAULT_WIDTH`] x [`DEFAULT_HEIGHT`].
    pub fn new(title: &'a str, x_label: &'a str, y_label: &'a str, x: &'a [f64]) -> Self {
        LinePlot {
            title,
            x_label,
            y_label,
            x,
            series: Vec::new(),
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
        }
    }

    /// Adds a series (builder style).
    pub fn with_series(
        mut self,
        label: impl Into<Cow<'a, str>>,
        values: &'a [f64],
        style: LineStyle,
        color: Rgb,
    ) -> Self {
        self.series.push(Series {
            label: label.into(),
            values,
            style,
            color,
        });
        self
    }
}

/// The kind of a joint, which fixes the unit of its position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotational joint: position in radians.
    Revolute,
    /// Sliding joint: position in metres.
    Prismatic,
}

impl JointKind {
    /// The unit of the joint position: `"rad"` or `"m"`.
    pub fn unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "rad",
            JointKind::Prismatic => "m",
        }
    }
}

/// The trajectory of one joint position, for [`joints_plot`].
#[derive(Debug, Clone, Copy)]
pub struct Joint<'a> {
    /// Name shown in the legend, e.g. `"θ1"`; empty means `q1`, `q2`, ...
    pub name: &'a str,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Positions, one per time sample.
    pub values: &'a [f64],
}

impl<'a> Joint<'a> {
    /// A revolute joint's trajectory.
    pub fn revolute(name: &'a str, values: &'a [f64]) -> Self {
        Joint {
            name,
            kind: JointKind::Revolute,
            values,
        }
    }

    /// A prismatic joint's trajectory.
    pub fn prismatic(name: &'a str, values: &'a [f64]) -> Self {
        Joint {
            name,
            kind: JointKind::Prismatic,
            values,
        }
    }
}

/// Colour and stroke of joint `i` in [`joints_plot`]: joint 1 red dash-dot, joint 2
/// blue solid (as in the lecture), then other colours and patterns.
pub fn joint_style(i: usize) -> (Rgb, LineStyle) {
    const STYLES: [(Rgb, LineStyle); 8] = [
        (Rgb::RED, LineStyle::DashDot),
        (Rgb::BLUE, LineStyle::Solid),
        (Rgb::GREEN, LineStyle::Dashed),
        (Rgb::ORANGE, LineStyle::Dotted),
        (Rgb::PURPLE, LineStyle::Solid),
        (Rgb::BROWN, LineStyle::DashDot),
        (Rgb::MAGENTA, LineStyle::Dashed),
        (Rgb::TEAL, LineStyle::Solid),
    ];
    STYLES[i % STYLES.len()]
}

/// Writes the lecture's joint plot: every joint position over time, joint 1 red
/// dash-dot, joint 2 blue solid (further joints: see [`joint_style`]), legend, grid,
/// x axis `time [s]`, y axis `q [rad]` (`q [m]` if all joints are prismatic,
/// `q [rad, m]` if mixed; each legend entry carries its unit), limits from the data,
/// default size.
pub fn joints_plot(
    path: &Path,
    title: &str,
    times: &[f64],
    joints: &[Joint<'_>],
) -> Result<(), PlotError> {
    if joints.is_empty() {
        return Err(PlotError::invalid(path, "no joints to plot"));
    }
    let revolute = joints.iter().any(|j| j.kind == JointKind::Revolute);
    let prismatic = joints.iter().any(|j| j.kind == JointKind::Prismatic);
    let y_label = match (revolute, prismatic) {
        (true, true) => "q [rad, m]",
        (false, true) => "q [m]",
        _ => "q [rad]",
    };
    let mut plot = LinePlot::new(title, "time [s]", y_label, times);
    for (i, j) in joints.iter().enumerate() {
        let (color, style) = joint_style(i);
        let name = if j.name.is_empty() {
            format!("q{}", i + 1)
        } else {
            j.name.to_string()
        };
        plot = plot.with_series(
            format!("{name} [{}]", j.kind.unit()),
            j.values,
            style,
            color,
        );
    }
    write_line_plot_png(path, &plot)
}

/// Writes the energies over time: kinetic (red dashed), potential (blue dash-dot) and
/// their sum, the total (black solid), in joules, default size. A conservative run
/// shows a flat total.
pub fn energy_plot(
    path: &Path,
    title: &str,
    times: &[f64],
    kinetic: &[f64],
    potential: &[f64],
) -> Result<(), PlotError> {
    if kinetic.len() != potential.len() {
        return Err(PlotError::invalid(
            path,
            format!(
                "kinetic has {} samples, potential {}",
                kinetic.len(),
                potential.len()
            ),
        ));
    }
    let total: Vec<f64> = kinetic.iter().zip(potential).map(|(t, v)| t + v).collect();
    let plot = LinePlot::new(title, "time [s]", "energy [J]", times)
        .with_series("kinetic", kinetic, LineStyle::Dashed, Rgb::RED)
        .with_series("potential", potential, LineStyle::DashDot, Rgb::BLUE)
        .with_series("total", &total, LineStyle::Solid, Rgb::BLACK);
    write_line_plot_png(path, &plot)
}

/// Renders `plot` and writes it as an RGB PNG to `path` (atomically).
///
/// Errors (and no file written) if there are fewer than 2 abscissae, no series, a
/// series of another length than `x`, a NaN or infinite value, a size outside
/// [`MIN_SIDE`]..=[`MAX_SIDE`], or if the file cannot be written.
pub fn write_line_plot_png(path: &Path, plot: &LinePlot<'_>) -> Result<(), PlotError> {
    let rgb = render_line_plot(path, plot)?;
    write_png(path, plot.width, plot.height, &rgb)
}

/// Renders `plot` into an RGB buffer (`width * height * 3` bytes, row-major).
/// `path` is only used to name errors.
pub fn render_line_plot(path: &Path, plot: &LinePlot<'_>) -> Result<Vec<u8>, PlotError> {
    let (x_range, y_range) = validate(path, plot)?;
    ensure_font(path)?;
    // Render at SUPERSAMPLE times the size, then average down: antialiased lines.
    let (w, h) = (plot.width * SUPERSAMPLE, plot.height * SUPERSAMPLE);
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    {
        let backend =
            BitMapBackend::<plotters::backend::RGBPixel>::with_buffer_and_format(&mut buf, (w, h))
                .map_err(|e| PlotError::draw(path, e))?;
        let root = backend.into_drawing_area();
        draw_line_plot(&root, plot, (w, h), x_range, y_range)
            .map_err(|e| PlotError::draw(path, e))?;
        root.present().map_err(|e| PlotError::draw(path, e))?;
    }
    Ok(downsample(&buf, plot.width, plot.height, SUPERSAMPLE))
}

/// Supersampling factor of [`render_line_plot`].
const SUPERSAMPLE: u32 = 2;

/// Box-filters an RGB image of `(w * f) x (h * f)` pixels down to `w x h`.
pub(crate) fn downsample(src: &[u8], w: u32, h: u32, f: u32) -> Vec<u8> {
    let (w, h, f) = (w as usize, h as usize, f as usize);
    let src_row = w * f * 3;
    let n = (f * f) as u32;
    let mut out = vec![0u8; w * h * 3];
    if f == 2 {
        // The common case, with fewer loop levels (this matters in debug builds).
        let rows = src.chunks_exact(src_row);
        for ((out_row, r0), r1) in out
            .chunks_exact_mut(w * 3)
            .zip(rows.clone().step_by(2))
            .zip(rows.skip(1).step_by(2))
        {
            for ((o, a), b) in out_row
                .chunks_exact_mut(3)
                .zip(r0.chunks_exact(6))
                .zip(r1.chunks_exact(6))
            {
                let avg = |i: usize| {
                    let sum = u16::from(a[i])
                        + u16::from(a[i + 3])
                        + u16::from(b[i])
                        + u16::from(b[i + 3]);
                    ((sum + 2) / 4) as u8
                };
                o[0] = avg(0);
                o[1] = avg(1);
                o[2] = avg(2);
            }
        }
        return out;
    }
    let mut acc = vec![0u32; w * 3];
    for (y, out_row) in out.chunks_exact_mut(w * 3).enumerate() {
        acc.iter_mut().for_each(|a| *a = 0);
        for row in src[y * f * src_row..(y + 1) * f * src_row].chunks_exact(src_row) {
            for (a, px) in acc.chunks_exact_mut(3).zip(row.chunks_exact(3 * f)) {
                for p in px.chunks_exact(3) {
                    a[0] += u32::from(p[0]);
                    a[1] += u32::from(p[1]);
                    a[2] += u32::from(p[2]);
                }
            }
        }
        for (o, a) in out_row.iter_mut().zip(&acc) {
            *o = ((a + n / 2) / n) as u8;
        }
    }
    out
}

type DrawResult<T> =
    Result<T, DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

fn draw_line_plot(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    plot: &LinePlot<'_>,
    (w, h): (u32, u32),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> DrawResult<()> {
    let (w, h) = (w as f64, h as f64);
    let s = (w / DEFAULT_WIDTH as f64)
        .min(h / DEFAULT_HEIGHT as f64)
        .clamp(0.4, 8.0);
    let px = |v: f64| (v * s).round().max(1.0) as u32;
    let fs = |v: f64| (v * s).max(11.0);
    root.fill(&WHITE)?;

    let mut builder = ChartBuilder::on(root);
    builder
        .margin_top(px(14.0))
        .margin_bottom(px(14.0))
        .margin_left(px(18.0))
        .margin_right(px(32.0))
        .x_label_area_size(px(62.0))
        .y_label_area_size(px(92.0));
    if !plot.title.is_empty() {
        builder.caption(plot.title, (FONT, fs(28.0)).into_font().color(&BLACK));
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;

    let text = RGBColor(40, 40, 40);
    let x_fmt = tick_format(x1 - x0);
    let y_fmt = tick_format(y1 - y0);
    chart
        .configure_mesh()
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(RGBColor(215, 215, 215).stroke_width(1))
        .light_line_style(RGBColor(238, 238, 238).stroke_width(1))
        .axis_style(RGBColor(90, 90, 90).stroke_width(1))
        .x_labels(12)
        .y_labels(10)
        .max_light_lines(1)
        .label_style((FONT, fs(17.0)).into_font().color(&text))
        .axis_desc_style((FONT, fs(20.0)).into_font().color(&text))
        .x_desc(plot.x_label)
        .y_desc(plot.y_label)
        .draw()?;

    // Data -> pixel mapping of the plotting area, in floating point, for dashing.
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let sx = pw as f64 / (x1 - x0);
    let sy = ph as f64 / (y1 - y0);
    let to_px = |x: f64, y: f64| ((x - x0) * sx, (y - y0) * sy);
    let to_data = |(u, v): (f64, f64)| (x0 + u / sx, y0 + v / sy);
    let stroke = (2.0 * s).max(1.0);

    for series in &plot.series {
        let style = series
            .color
            .to_plotters()
            .stroke_width(stroke.round() as u32);
        let pts: Vec<(f64, f64)> = plot
            .x
            .iter()
            .zip(series.values)
            .map(|(&x, &y)| to_px(x, y))
            .collect();
        match series.style.pattern(stroke) {
            None => {
                let data: Vec<(f64, f64)> = pts.into_iter().map(to_data).collect();
                chart.draw_series(
                    polyline_chunks(&data).map(|c| PathElement::new(c.to_vec(), style)),
                )?;
            }
            Some(pattern) => {
                let dashes = dash(&pts, &pattern);
                chart.draw_series(dashes.into_iter().map(|d| {
                    PathElement::new(d.into_iter().map(to_data).collect::<Vec<_>>(), style)
                }))?;
            }
        }
    }

    draw_legend(chart.plotting_area(), plot, &to_px, s, stroke)?;
    Ok(())
}

/// Draws the legend box in the corner of the plotting area that covers the fewest
/// data points.
fn draw_legend<CT: plotters::coord::CoordTranslate>(
    area: &DrawingArea<BitMapBackend<'_>, CT>,
    plot: &LinePlot<'_>,
    to_px: &dyn Fn(f64, f64) -> (f64, f64),
    s: f64,
    stroke: f64,
) -> DrawResult<()> {
    let area = area.strip_coord_spec();
    let (pw, ph) = area.dim_in_pixel();
    let font = (FONT, (17.0 * s).max(8.0))
        .into_font()
        .color(&RGBColor(30, 30, 30));
    let pad = 10.0 * s;
    let sample = 42.0 * s;
    let gap = 8.0 * s;
    let mut text_w = 0.0f64;
    let mut text_h = 0.0f64;
    for series in &plot.series {
        let (tw, th) = area.estimate_text_size(&series.label, &font)?;
        text_w = text_w.max(tw as f64);
        text_h = text_h.max(th as f64);
    }
    let row = (text_h + 6.0 * s).max(stroke + 4.0);
    let box_w = pad + sample + gap + text_w + pad;
    let box_h = pad + row * plot.series.len() as f64 + pad - 6.0 * s;
    let inset = 12.0 * s;
    let (pw_f, ph_f) = (pw as f64, ph as f64);
    if box_w + 2.0 * inset > pw_f || box_h + 2.0 * inset > ph_f {
        return Ok(()); // too small to hold a legend
    }

    // Candidate corners (top-left pixel of the box, y downwards), best first on ties.
    let right = pw_f - inset - box_w;
    let bottom = ph_f - inset - box_h;
    let corners = [
        (right, inset),
        (inset, inset),
        (right, bottom),
        (inset, bottom),
    ];
    let mut best = corners[0];
    let mut best_hits = usize::MAX;
    for &(cx, cy) in &corners {
        let mut hits = 0usize;
        for series in &plot.series {
            for (&x, &y) in plot.x.iter().zip(series.values) {
                let (u, v) = to_px(x, y);
                let v = ph_f - v;
                if u >= cx && u <= cx + box_w && v >= cy && v <= cy + box_h {
                    hits += 1;
                }
            }
        }
        if hits < best_hits {
            best_hits = hits;
            best = (cx, cy);
        }
    }

    let (bx, by) = best;
    let r = |v: f64| v.round() as i32;
    area.draw(&Rectangle::new(
        [(r(bx), r(by)), (r(bx + box_w), r(by + box_h))],
        WHITE.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(r(bx), r(by)), (r(bx + box_w), r(by + box_h))],
        RGBColor(170, 170, 170).stroke_width(1),
    ))?;
    for (k, series) in plot.series.iter().enumerate() {
        let cy = by + pad + row * k as f64 + text_h / 2.0;
        let style = series
            .color
            .to_plotters()
            .stroke_width(stroke.round() as u32);
        let line = [(bx + pad, cy), (bx + pad + sample, cy)];
        let pieces = match series.style.pattern(stroke) {
            None => vec![line.to_vec()],
            Some(p) => dash(&line, &p),
        };
        for piece in pieces {
            area.draw(&PathElement::new(
                piece
                    .into_iter()
                    .map(|(u, v)| (r(u), r(v)))
                    .collect::<Vec<_>>(),
                style,
            ))?;
        }
        area.draw(&Text::new(
            series.label.to_string(),
            (r(bx + pad + sample + gap), r(cy - text_h / 2.0)),
            font.clone(),
        ))?;
    }
    Ok(())
}

/// Overlapping pieces of a polyline (each shares its last point with the next).
///
/// plotters fills a thick polyline as one polygon, so where a long path crosses
/// itself the overlap is left unfilled; short pieces avoid that.
pub(crate) fn polyline_chunks<T>(points: &[T]) -> impl Iterator<Item = &[T]> {
    const PIECE: usize = 16;
    let n = points.len();
    (0..n.saturating_sub(1))
        .step_by(PIECE - 1)
        .map(move |start| &points[start..(start + PIECE).min(n)])
}

/// A tick label formatter for an axis spanning `span`: enough decimals for ticks
/// about a tenth of the span apart (plus two for finer steps), trailing zeros
/// removed, no `-0`.
pub(crate) fn tick_format(span: f64) -> impl Fn(&f64) -> String {
    let step = (span / 10.0).abs();
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 12.0) as usize + 2
    } else {
        3
    };
    move |v: &f64| {
        let mut s = format!("{v:.decimals$}");
        if s.contains('.') {
            let trimmed = s.trim_end_matches('0').trim_end_matches('.').len();
            s.truncate(trimmed);
        }
        if s == "-0" {
            s = "0".to_string();
        }
        s
    }
}

/// Whether element `k` of a dash pattern is drawn (even elements are).
fn is_on(k: usize) -> bool {
    k & 1 == 0
}

/// Splits a polyline into the "on" pieces of a dash pattern (lengths in the same
/// units as the points, alternating on/off, starting with on).
pub(crate) fn dash(points: &[(f64, f64)], pattern: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    if points.len() < 2 || pattern.is_empty() || pattern.iter().any(|&p| p <= 0.0 || !p.is_finite())
    {
        if points.len() >= 2 {
            out.push(points.to_vec());
        }
        return out;
    }
    let mut k = 0usize; // pattern index; even = on
    let mut left = pattern[0]; // length left in the current pattern element
    let mut current: Vec<(f64, f64)> = vec![points[0]];
    for seg in points.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut done = 0.0; // distance along this segment already consumed
        while len - done > left {
            done += left;
            let t = done / len;
            let p = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            if is_on(k) {
                current.push(p);
                out.push(std::mem::take(&mut current));
            } else {
                current = vec![p];
            }
            k = (k + 1) % pattern.len();
            left = pattern[k];
        }
        left -= len - done;
        if is_on(k) {
            current.push(b);
        }
    }
    if is_on(k) && current.len() >= 2 {
        out.push(current);
    }
    out
}

/// An axis range (low, high).
type Span = (f64, f64);

/// Checks the plot's inputs; returns the axis ranges.
fn validate(path: &Path, plot: &LinePlot<'_>) -> Result<(Span, Span), PlotError> {
    check_size(path, plot.width, plot.height)?;
    if plot.x.len() < 2 {
        return Err(PlotError::invalid(
            path,
            format!("need at least 2 samples, got {}", plot.x.len()),
        ));
    }
    if plot.series.is_empty() {
        return Err(PlotError::invalid(path, "no series to plot"));
    }
    if let Some(i) = plot.x.iter().position(|v| !v.is_finite()) {
        return Err(PlotError::invalid(
            path,
            format!("abscissa {i} is not finite ({})", plot.x[i]),
        ));
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in &plot.series {
        if s.values.len() != plot.x.len() {
            return Err(PlotError::invalid(
                path,
                format!(
                    "series '{}' has {} values for {} abscissae",
                    s.label,
                    s.values.len(),
                    plot.x.len()
                ),
            ));
        }
        if let Some(i) = s.values.iter().position(|v| !v.is_finite()) {
            return Err(PlotError::invalid(
                path,
                format!(
                    "series '{}' value {i} is not finite ({})",
                    s.label, s.values[i]
                ),
            ));
        }
        for &v in s.values {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let (xlo, xhi) = plot
        .x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let x_range = padded(xlo, xhi, 0.0);
    let y_range = padded(lo, hi, 0.05);
    if !(x_range.1 - x_range.0).is_finite() || !(y_range.1 - y_range.0).is_finite() {
        return Err(PlotError::invalid(path, "data range too large to plot"));
    }
    Ok((x_range, y_range))
}

/// The range `lo..hi` widened by `frac` of its span on each side; a (numerically)
/// empty range is widened around its value instead.
fn padded(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= scale * 1e-9 {
        let mid = 0.5 * (lo + hi);
        let d = if scale > 0.0 { 0.1 * scale } else { 1.0 };
        (mid - d, mid + d)
    } else {
        let d = (hi - lo) * frac;
        (lo - d, hi + d)
    }
}

pub(crate) fn check_size(path: &Path, w: u32, h: u32) -> Result<(), PlotError> {
    let ok = |v: u32| (MIN_SIDE..=MAX_SIDE).contains(&v);
    if ok(w) && ok(h) {
        Ok(())
    } else {
        Err(PlotError::invalid(
            path,
            format!("image size {w}x{h} outside {MIN_SIDE}..={MAX_SIDE} pixels"),
        ))
    }
}

/// Registers the shipped font with plotters (once per process).
pub(crate) fn ensure_font(path: &Path) -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::draw(
            path,
            "the embedded font could not be loaded",
        ))
    }
}

/// Encodes an RGB buffer as PNG and writes it atomically.
pub(crate) fn write_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), PlotError> {
    write_atomically(path, |out| {
        let mut enc = png::Encoder::new(out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Balanced);
        let mut writer = enc.write_header().map_err(|e| PlotError::encode(path, e))?;
        writer
            .write_image_data(rgb)
            .map_err(|e| PlotError::encode(path, e))?;
        writer.finish().map_err(|e| PlotError::encode(path, e))
    })
}

/// [`crate::atomic::write_atomically`] with I/O errors naming `path`.
pub(crate) fn write_atomically<F>(path: &Path, write: F) -> Result<(), PlotError>
where
    F: FnOnce(&mut BufWriter<&File>) -> Result<(), PlotError>,
{
    crate::atomic::write_atomically(path, write, |e| PlotError::io(path, e))
}

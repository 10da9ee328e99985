//! The generic line plot: several series over a shared abscissa, with title, axis labels,
//! grid and a legend placed where it hides the fewest data points.

use std::borrow::Cow;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{DrawResult, dash, polyline_chunks, tick_format};
use super::raster::{check_size, downsample, write_png};
use super::style::{FONT, ensure_font};
use super::{LineStyle, PlotError, Rgb};

/// Default width of a line plot in pixels.
pub const DEFAULT_WIDTH: u32 = 1000;
/// Default height of a line plot in pixels.
pub const DEFAULT_HEIGHT: u32 = 600;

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
    /// Image width in pixels ([`MIN_SIDE`](super::MIN_SIDE)..=[`MAX_SIDE`](super::MAX_SIDE)).
    pub width: u32,
    /// Image height in pixels ([`MIN_SIDE`](super::MIN_SIDE)..=[`MAX_SIDE`](super::MAX_SIDE)).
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

/// Renders `plot` and writes it as an RGB PNG to `path` (atomically).
///
/// Errors (and no file written) if there are fewer than 2 abscissae, no series, a
/// series of another length than `x`, a NaN or infinite value, a size outside
/// [`MIN_SIDE`](super::MIN_SIDE)..=[`MAX_SIDE`](super::MAX_SIDE), or if the file cannot be written.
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

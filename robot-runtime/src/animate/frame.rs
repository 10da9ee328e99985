//! Drawing one frame: the layout of the square image, the arm, its trace, the desired
//! path and the time label, supersampled and averaged down.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{AXIS_MARGIN, Animation, DEFAULT_SIZE, validate};
use crate::plot::{
    DrawResult, FONT, PlotError, downsample, ensure_font, polyline_chunks, tick_format, write_png,
};

/// Writes the frame of sample `sample` (trace up to that sample) as a PNG of the
/// animation's size, e.g. for a still in a report. Same checks as [`write_gif`](super::write_gif), and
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

/// Pixel layout of a square frame such that the plotting area is square.
pub(super) struct Layout {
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
    pub(super) fn new(size: u32) -> Self {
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
pub(super) const LINK: RGBColor = RGBColor(31, 119, 180);
pub(super) const TRACE: RGBColor = RGBColor(214, 39, 40);
const JOINT_EDGE: RGBColor = RGBColor(30, 30, 30);
/// The desired end-effector path (the palette's green).
const DESIRED: RGBColor = RGBColor(44, 160, 44);

pub(super) fn render_frame(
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

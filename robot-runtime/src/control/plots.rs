//! PNG plots of a tracking run: desired against actual joint positions, tracking errors and
//! joint torques over time, in the style of [`crate::plot`].

use std::path::Path;

use crate::plot::{LinePlot, LineStyle, PlotError, joint_style, write_line_plot_png};

/// Desired (dashed) and actual (solid) position of every joint, one colour per joint.
/// `desired[i]` and `actual[i]` are joint `i`'s series; `unit` is `rad`, `m` or `rad, m`.
pub fn tracking_plot(
    path: &Path,
    title: &str,
    times: &[f64],
    labels: &[String],
    desired: &[Vec<f64>],
    actual: &[Vec<f64>],
    unit: &str,
) -> Result<(), PlotError> {
    let y = format!("q [{unit}]");
    let mut plot = LinePlot::new(title, "time [s]", &y, times);
    for (i, l) in labels.iter().enumerate() {
        let (color, _) = joint_style(i);
        plot = plot
            .with_series(
                format!("{l} desired"),
                &desired[i],
                LineStyle::Dashed,
                color,
            )
            .with_series(format!("{l} actual"), &actual[i], LineStyle::Solid, color);
    }
    write_line_plot_png(path, &plot)
}

/// One series per joint (`e_i = q_des,i - q_i`, or torques), in the joint styles.
pub fn per_joint_plot(
    path: &Path,
    title: &str,
    y_label: &str,
    times: &[f64],
    labels: &[String],
    series: &[Vec<f64>],
) -> Result<(), PlotError> {
    let mut plot = LinePlot::new(title, "time [s]", y_label, times);
    for (i, l) in labels.iter().enumerate() {
        let (color, style) = joint_style(i);
        plot = plot.with_series(l.clone(), &series[i], style, color);
    }
    write_line_plot_png(path, &plot)
}

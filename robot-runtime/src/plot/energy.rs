//! The energy plot: kinetic, potential and total energy over time.

use std::path::Path;

use super::{LinePlot, LineStyle, PlotError, Rgb, write_line_plot_png};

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

//! The lecture's joint plot: every joint position over time.

use std::path::Path;

use super::{LinePlot, PlotError, joint_style, write_line_plot_png};

/// The unit of a plotted joint position: radians for a revolute joint, metres for a
/// prismatic one. (The joint's kind in a model file is `robot_symbolic::model::JointKind`.)
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PositionUnit {
    /// Radians: a revolute joint's angle.
    Radian,
    /// Metres: a prismatic joint's displacement.
    Metre,
}

impl PositionUnit {
    /// The unit's symbol: `"rad"` or `"m"`.
    pub fn symbol(self) -> &'static str {
        match self {
            PositionUnit::Radian => "rad",
            PositionUnit::Metre => "m",
        }
    }
}

/// The trajectory of one joint position, for [`joints_plot`].
#[derive(Debug, Clone, Copy)]
pub struct Joint<'a> {
    /// Name shown in the legend, e.g. `"θ1"`; empty means `q1`, `q2`, ...
    pub name: &'a str,
    /// Radians (revolute) or metres (prismatic).
    pub unit: PositionUnit,
    /// Positions, one per time sample.
    pub values: &'a [f64],
}

impl<'a> Joint<'a> {
    /// A revolute joint's trajectory.
    pub fn revolute(name: &'a str, values: &'a [f64]) -> Self {
        Joint {
            name,
            unit: PositionUnit::Radian,
            values,
        }
    }

    /// A prismatic joint's trajectory.
    pub fn prismatic(name: &'a str, values: &'a [f64]) -> Self {
        Joint {
            name,
            unit: PositionUnit::Metre,
            values,
        }
    }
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
    let revolute = joints.iter().any(|j| j.unit == PositionUnit::Radian);
    let prismatic = joints.iter().any(|j| j.unit == PositionUnit::Metre);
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
            format!("{name} [{}]", j.unit.symbol()),
            j.values,
            style,
            color,
        );
    }
    write_line_plot_png(path, &plot)
}

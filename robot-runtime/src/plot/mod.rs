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
//!
//! The pieces: [`LinePlot`] (any series over a shared abscissa) and the plots built on it,
//! [`joints_plot`] and [`energy_plot`] (the tracking plots are in
//! `crate::control::plots`); the look ([`Rgb`], [`LineStyle`], [`joint_style`], the
//! font); the raster helpers that the animations share (size limits, supersampling,
//! PNG encoding, atomic writes); and [`PlotError`].

mod draw;
mod energy;
mod error;
mod joints;
mod line;
mod raster;
mod style;

pub use energy::energy_plot;
pub use error::PlotError;
pub use joints::{Joint, PositionUnit, joints_plot};
pub use line::{
    DEFAULT_HEIGHT, DEFAULT_WIDTH, LinePlot, Series, render_line_plot, write_line_plot_png,
};
pub use raster::{MAX_SIDE, MIN_SIDE};
pub use style::{LineStyle, Rgb, joint_style};

pub(crate) use draw::{DrawResult, polyline_chunks, tick_format};
pub(crate) use raster::{check_size, downsample, write_atomically, write_png};
pub(crate) use style::{FONT, ensure_font};

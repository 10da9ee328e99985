//! The look shared by every plot and animation: colours, stroke patterns, the joints'
//! colours and strokes, and the font shipped in the repository.

use std::path::Path;
use std::sync::OnceLock;

use plotters::style::{FontStyle, RGBColor, register_font};

use super::PlotError;

/// The font family name under which the shipped font is registered.
pub(crate) const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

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
    pub(crate) fn pattern(self, w: f64) -> Option<Vec<f64>> {
        match self {
            LineStyle::Solid => None,
            LineStyle::Dashed => Some(vec![6.0 * w, 3.5 * w]),
            LineStyle::DashDot => Some(vec![6.0 * w, 2.5 * w, 1.0 * w, 2.5 * w]),
            LineStyle::Dotted => Some(vec![1.0 * w, 2.0 * w]),
        }
    }
}

/// Colour and stroke of joint `i` in [`joints_plot`](super::joints_plot): joint 1 red dash-dot, joint 2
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

//! Where the animation looks from: coordinate planes, the isometric view, choosing a
//! planar arm's own plane, and projecting 3-D points onto the screen.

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

/// The arm's reach in the drawing plane, for [`Animation::reach`](super::Animation): the
/// sum over the links (consecutive points of a frame) of each link's longest drawn length
/// over all frames. For revolute joints that is the sum of the link lengths (the lecture's
/// a1 + a2), whatever the poses; a prismatic joint counts with its largest extension. It is
/// never less than any point's distance from the base (the first point). 0 for no frames or
/// one point per frame; a NaN point is skipped, an infinite one makes the reach infinite;
/// frames shorter than the first count with the links they have.
pub fn reach_of(frames: &[Vec<[f64; 2]>]) -> f64 {
    let links = frames.first().map_or(0, |f| f.len().saturating_sub(1));
    (0..links)
        .map(|i| {
            frames
                .iter()
                .filter_map(|f| Some((f.get(i)?, f.get(i + 1)?)))
                .map(|(a, b)| (b[0] - a[0]).hypot(b[1] - a[1]))
                .fold(0.0, f64::max)
        })
        .sum()
}

//! Joint-space trajectories in closed form: point-to-point cubic and quintic polynomials,
//! trapezoidal velocity (LSPB, linear segments with parabolic blends) and sequences of via
//! points.
//!
//! Every profile is a piecewise polynomial in time (degree <= 5 per piece and joint), so
//! `q_des(t)`, `qd_des(t)` and `qdd_des(t)` are exact derivatives of each other. Before the
//! start time the profile holds its first point at rest; after the end, its last point at
//! rest.
//!
//! ```
//! use robot_runtime::control::profile::{Profile, Shape};
//! use robot_runtime::nalgebra::SVector;
//! let p = Profile::point_to_point(
//!     Shape::Quintic,
//!     SVector::from([-std::f64::consts::FRAC_PI_2, 0.0]),
//!     SVector::from([0.0, 0.0]),
//!     0.0,
//!     2.0,
//! )
//! .unwrap();
//! let d = p.at(1.0); // half way: the middle, at top speed, no acceleration
//! assert!((d.q[0] + std::f64::consts::FRAC_PI_4).abs() < 1e-12);
//! assert!(d.qdd[0].abs() < 1e-12);
//! ```

use nalgebra::SVector;
use thiserror::Error;

mod poly;
#[cfg(test)]
mod tests;

pub use poly::lspb_min_time;

use poly::{Coeffs, Piece, cubic, lspb, merge, quintic};

/// The desired state at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Desired<const N: usize> {
    /// q_des(t)
    pub q: SVector<f64, N>,
    /// qd_des(t)
    pub qd: SVector<f64, N>,
    /// qdd_des(t)
    pub qdd: SVector<f64, N>,
}

/// The shape of a point-to-point move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shape {
    /// Cubic polynomial: zero velocity at both ends (acceleration jumps there).
    Cubic,
    /// Quintic polynomial: zero velocity and acceleration at both ends.
    Quintic,
    /// Trapezoidal velocity (LSPB): constant acceleration, cruise, constant deceleration.
    Trapezoid,
}

impl Shape {
    /// Names accepted by `FromStr`.
    pub const NAMES: &'static str = "quintic, cubic, trapezoid";

    /// The shape's name.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Cubic => "cubic",
            Shape::Quintic => "quintic",
            Shape::Trapezoid => "trapezoid",
        }
    }
}

impl std::str::FromStr for Shape {
    type Err = ProfileError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "cubic" => Ok(Shape::Cubic),
            "quintic" => Ok(Shape::Quintic),
            "trapezoid" | "lspb" => Ok(Shape::Trapezoid),
            _ => Err(ProfileError::UnknownShape(s.to_owned())),
        }
    }
}

/// Why a profile cannot be built.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ProfileError {
    /// A number is NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// What it is.
        what: String,
        /// The value.
        value: f64,
    },
    /// A move time that is not positive, or via times that do not increase.
    #[error("{0}")]
    Time(String),
    /// Limits that are not positive.
    #[error("{0}")]
    Limit(String),
    /// An unknown shape name.
    #[error("unknown profile `{0}`; valid: quintic, cubic, trapezoid")]
    UnknownShape(String),
}

/// A joint-space trajectory: pieces of polynomials, continuous in q (and in qd for every
/// profile built here; in qdd too for quintic ones).
#[derive(Clone, Debug, PartialEq)]
pub struct Profile<const N: usize> {
    pieces: Vec<Piece<N>>,
}

fn finite(what: impl Fn() -> String, v: f64) -> Result<(), ProfileError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ProfileError::NonFinite {
            what: what(),
            value: v,
        })
    }
}

fn finite_vec<const N: usize>(what: &str, v: &SVector<f64, N>) -> Result<(), ProfileError> {
    for (i, x) in v.iter().enumerate() {
        finite(|| format!("{what}[{}]", i + 1), *x)?;
    }
    Ok(())
}

impl<const N: usize> Profile<N> {
    /// A move from `q0` (at rest) to `q1` (at rest) starting at `t0` and taking `duration`
    /// (> 0). `Trapezoid` here uses blends of a third of the move on every joint (cruise
    /// speed 1.5 |q1 - q0| / duration); see [`Profile::trapezoid`] for limits.
    pub fn point_to_point(
        shape: Shape,
        q0: SVector<f64, N>,
        q1: SVector<f64, N>,
        t0: f64,
        duration: f64,
    ) -> Result<Self, ProfileError> {
        check_move(&q0, &q1, t0, duration)?;
        let h = duration;
        let per_joint: Vec<Vec<(f64, Coeffs)>> = (0..N)
            .map(|i| match shape {
                Shape::Cubic => vec![(h, cubic(q0[i], 0.0, q1[i], 0.0, h))],
                Shape::Quintic => vec![(h, quintic(q0[i], 0.0, 0.0, q1[i], 0.0, 0.0, h))],
                Shape::Trapezoid => {
                    let a = 4.5 * (q1[i] - q0[i]).abs() / (h * h);
                    lspb(q0[i], q1[i], h, a).to_vec()
                }
            })
            .collect();
        Ok(Profile {
            pieces: merge(t0, &per_joint),
        })
    }

    /// A trapezoidal-velocity move (LSPB) under per-joint velocity and acceleration limits
    /// (> 0): every joint takes the same time, the longer of `min_duration` and the
    /// slowest joint's shortest time under its limits ([`lspb_min_time`]), accelerating at
    /// its limit, cruising at the speed that then fits the time.
    pub fn trapezoid(
        q0: SVector<f64, N>,
        q1: SVector<f64, N>,
        t0: f64,
        min_duration: f64,
        vmax: SVector<f64, N>,
        amax: SVector<f64, N>,
    ) -> Result<Self, ProfileError> {
        check_move(&q0, &q1, t0, min_duration)?;
        for (what, lim) in [("velocity", &vmax), ("acceleration", &amax)] {
            if let Some(i) = lim.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(ProfileError::Limit(format!(
                    "{what} limit of joint {} must be > 0, got {}",
                    i + 1,
                    lim[i]
                )));
            }
        }
        let h = (0..N)
            .map(|i| lspb_min_time(q1[i] - q0[i], vmax[i], amax[i]))
            .fold(min_duration, f64::max);
        let per_joint: Vec<Vec<(f64, Coeffs)>> = (0..N)
            .map(|i| lspb(q0[i], q1[i], h, amax[i]).to_vec())
            .collect();
        Ok(Profile {
            pieces: merge(t0, &per_joint),
        })
    }

    /// Through `points[0]` at `times[0]`, ..., `points[k]` at `times[k]` (increasing),
    /// one cubic or quintic per segment, at rest at both ends. Velocities at the inner
    /// points: the mean of the two neighbouring segments' mean velocities, or zero where
    /// those differ in sign (the joint turns there); accelerations there (quintic): zero.
    /// `Trapezoid` segments are LSPBs from rest to rest.
    pub fn via_points(
        shape: Shape,
        times: &[f64],
        points: &[SVector<f64, N>],
    ) -> Result<Self, ProfileError> {
        if times.len() != points.len() || times.len() < 2 {
            return Err(ProfileError::Time(format!(
                "via points: need as many times as points, at least 2 (got {} times, {} points)",
                times.len(),
                points.len()
            )));
        }
        for (k, p) in points.iter().enumerate() {
            finite_vec(&format!("point {}", k + 1), p)?;
            finite(|| format!("time {}", k + 1), times[k])?;
        }
        if let Some(k) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(ProfileError::Time(format!(
                "via times must increase: {} then {}",
                times[k],
                times[k + 1]
            )));
        }
        let slope =
            |k: usize, i: usize| (points[k + 1][i] - points[k][i]) / (times[k + 1] - times[k]);
        let vel = |k: usize, i: usize| -> f64 {
            if k == 0 || k == points.len() - 1 {
                return 0.0;
            }
            let (a, b) = (slope(k - 1, i), slope(k, i));
            if a.signum() == b.signum() && a != 0.0 && b != 0.0 {
                0.5 * (a + b)
            } else {
                0.0
            }
        };
        let mut pieces = Vec::new();
        for k in 0..points.len() - 1 {
            let h = times[k + 1] - times[k];
            let per_joint: Vec<Vec<(f64, Coeffs)>> = (0..N)
                .map(|i| {
                    let (q0, q1) = (points[k][i], points[k + 1][i]);
                    let (v0, v1) = (vel(k, i), vel(k + 1, i));
                    match shape {
                        Shape::Cubic => vec![(h, cubic(q0, v0, q1, v1, h))],
                        Shape::Quintic => vec![(h, quintic(q0, v0, 0.0, q1, v1, 0.0, h))],
                        Shape::Trapezoid => {
                            lspb(q0, q1, h, 4.5 * (q1 - q0).abs() / (h * h)).to_vec()
                        }
                    }
                })
                .collect();
            pieces.extend(merge(times[k], &per_joint));
        }
        Ok(Profile { pieces })
    }

    /// The desired state at `t`.
    pub fn at(&self, t: f64) -> Desired<N> {
        let first = &self.pieces[0];
        if t <= first.t0 {
            let d = first.eval(first.t0);
            return Desired {
                q: d.q,
                qd: SVector::zeros(),
                qdd: SVector::zeros(),
            };
        }
        let last = &self.pieces[self.pieces.len() - 1];
        if t >= last.t1 {
            let d = last.eval(last.t1);
            return Desired {
                q: d.q,
                qd: SVector::zeros(),
                qdd: SVector::zeros(),
            };
        }
        let k = self.pieces.partition_point(|p| p.t1 <= t);
        self.pieces[k.min(self.pieces.len() - 1)].eval(t)
    }

    /// Start time.
    pub fn start_time(&self) -> f64 {
        self.pieces[0].t0
    }

    /// End time (the arm should be at the last point from then on).
    pub fn end_time(&self) -> f64 {
        self.pieces[self.pieces.len() - 1].t1
    }

    /// The times at which a new piece starts (where a cubic's or trapezoid's acceleration
    /// may jump), start and end included.
    pub fn breaks(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self.pieces.iter().map(|p| p.t0).collect();
        b.push(self.end_time());
        b
    }
}

fn check_move<const N: usize>(
    q0: &SVector<f64, N>,
    q1: &SVector<f64, N>,
    t0: f64,
    duration: f64,
) -> Result<(), ProfileError> {
    finite_vec("start", q0)?;
    finite_vec("target", q1)?;
    finite(|| "start time".into(), t0)?;
    if !(duration.is_finite() && duration > 0.0) {
        return Err(ProfileError::Time(format!(
            "move time must be > 0, got {duration}"
        )));
    }
    Ok(())
}

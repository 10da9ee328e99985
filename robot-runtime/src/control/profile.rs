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

/// One polynomial piece on `[t0, t1]`, per joint `q(t) = sum_k c[k] (t - t0)^k`.
#[derive(Clone, Debug, PartialEq)]
struct Piece<const N: usize> {
    t0: f64,
    t1: f64,
    c: [SVector<f64, N>; 6],
}

impl<const N: usize> Piece<N> {
    fn eval(&self, t: f64) -> Desired<N> {
        let s = t - self.t0;
        let c = &self.c;
        let q = c[0] + (c[1] + (c[2] + (c[3] + (c[4] + c[5] * s) * s) * s) * s) * s;
        let qd = c[1] + (c[2] * 2.0 + (c[3] * 3.0 + (c[4] * 4.0 + c[5] * (5.0 * s)) * s) * s) * s;
        let qdd = c[2] * 2.0 + (c[3] * 6.0 + (c[4] * 12.0 + c[5] * (20.0 * s)) * s) * s;
        Desired { q, qd, qdd }
    }
}

/// A joint-space trajectory: pieces of polynomials, continuous in q (and in qd for every
/// profile built here; in qdd too for quintic ones).
#[derive(Clone, Debug, PartialEq)]
pub struct Profile<const N: usize> {
    pieces: Vec<Piece<N>>,
}

/// Scalar coefficients of one joint on a piece of length `h`, `[c0..c5]`.
type Coeffs = [f64; 6];

/// Cubic from (q0, v0) to (q1, v1) in time h.
fn cubic(q0: f64, v0: f64, q1: f64, v1: f64, h: f64) -> Coeffs {
    let d = q1 - q0;
    [
        q0,
        v0,
        (3.0 * d - (2.0 * v0 + v1) * h) / (h * h),
        (-2.0 * d + (v0 + v1) * h) / (h * h * h),
        0.0,
        0.0,
    ]
}

/// Quintic from (q0, v0, a0) to (q1, v1, a1) in time h.
fn quintic(q0: f64, v0: f64, a0: f64, q1: f64, v1: f64, a1: f64, h: f64) -> Coeffs {
    let (h2, h3) = (h * h, h * h * h);
    let d = q1 - q0 - v0 * h - 0.5 * a0 * h2;
    let dv = v1 - v0 - a0 * h;
    let da = a1 - a0;
    [
        q0,
        v0,
        0.5 * a0,
        (10.0 * d - 4.0 * dv * h + 0.5 * da * h2) / h3,
        (-15.0 * d + 7.0 * dv * h - da * h2) / (h3 * h),
        (6.0 * d - 3.0 * dv * h + 0.5 * da * h2) / (h3 * h2),
    ]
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

/// The three pieces (accelerate, cruise, decelerate) of one joint's LSPB from q0 to q1 in
/// time `h` with acceleration magnitude `a`: blend time `tb = h/2 - sqrt(a^2 h^2 - 4 a |d|)/(2a)`
/// (needs `a h^2 >= 4 |d|`), cruise velocity `a tb`.
fn lspb(q0: f64, q1: f64, h: f64, a: f64) -> [(f64, Coeffs); 3] {
    let d = q1 - q0;
    let s = d.signum();
    let dist = d.abs();
    if dist == 0.0 {
        let hold = [q0, 0.0, 0.0, 0.0, 0.0, 0.0];
        return [(0.0, hold), (0.0, hold), (h, hold)];
    }
    let disc = (a * a * h * h - 4.0 * a * dist).max(0.0);
    let tb = (0.5 * h - disc.sqrt() / (2.0 * a)).clamp(0.0, 0.5 * h);
    let v = a * tb;
    let qb = q0 + s * 0.5 * a * tb * tb;
    let qc = q1 - s * 0.5 * a * tb * tb;
    [
        (tb, [q0, 0.0, s * 0.5 * a, 0.0, 0.0, 0.0]),
        (h - 2.0 * tb, [qb, s * v, 0.0, 0.0, 0.0, 0.0]),
        (tb, [qc, s * v, -s * 0.5 * a, 0.0, 0.0, 0.0]),
    ]
}

/// The shortest time of an LSPB over `dist` with limits `v`, `a` (a triangle if the
/// cruise speed is never reached).
pub fn lspb_min_time(dist: f64, v: f64, a: f64) -> f64 {
    let dist = dist.abs();
    if dist == 0.0 {
        0.0
    } else if dist >= v * v / a {
        dist / v + v / a
    } else {
        2.0 * (dist / a).sqrt()
    }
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

/// Joins per-joint piece lists (each covering the same total time from `t0`) into pieces
/// common to all joints, splitting at every joint's breaks.
fn merge<const N: usize>(t0: f64, per_joint: &[Vec<(f64, Coeffs)>]) -> Vec<Piece<N>> {
    // Break times (relative) of every joint.
    let mut cuts: Vec<f64> = Vec::new();
    let mut total = 0.0_f64;
    for pieces in per_joint {
        let mut s = 0.0;
        for (h, _) in pieces {
            s += h;
            cuts.push(s);
        }
        total = total.max(s);
    }
    cuts.retain(|&c| c > 0.0);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * total.max(1.0));
    let mut out = Vec::with_capacity(cuts.len());
    let mut start = 0.0;
    for &end in &cuts {
        if end - start <= 1e-12 * total.max(1.0) {
            continue;
        }
        let mid = 0.5 * (start + end);
        let mut c = [SVector::<f64, N>::zeros(); 6];
        for (i, pieces) in per_joint.iter().enumerate() {
            // The joint's piece containing `mid`, re-expanded about `start`.
            let mut s0 = 0.0;
            let mut found = pieces.last().map(|p| (s0, p.1));
            for (h, coeffs) in pieces {
                if mid < s0 + h {
                    found = Some((s0, *coeffs));
                    break;
                }
                s0 += h;
            }
            if let Some((s0, coeffs)) = found {
                let shifted = shift(&coeffs, start - s0);
                for k in 0..6 {
                    c[k][i] = shifted[k];
                }
            }
        }
        out.push(Piece {
            t0: t0 + start,
            t1: t0 + end,
            c,
        });
        start = end;
    }
    if let Some(last) = out.last_mut() {
        last.t1 = t0 + total;
    }
    out
}

/// Coefficients of p(s + d) from those of p(s) (Taylor shift).
fn shift(c: &Coeffs, d: f64) -> Coeffs {
    if d == 0.0 {
        return *c;
    }
    let mut out = *c;
    // Repeated synthetic division (Horner's shift).
    for i in 0..6 {
        for j in (i..5).rev() {
            out[j] += d * out[j + 1];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    type V2 = SVector<f64, 2>;

    fn q0() -> V2 {
        V2::from([-std::f64::consts::FRAC_PI_2, 0.3])
    }
    fn q1() -> V2 {
        V2::from([0.0, -0.4])
    }

    /// qd and qdd are the derivatives of q and qd (central differences).
    fn check_derivatives(p: &Profile<2>) {
        let (a, b) = (p.start_time(), p.end_time());
        let h = 1e-6;
        let breaks = p.breaks();
        for k in 1..200 {
            let t = a + (b - a) * k as f64 / 200.0;
            if breaks.iter().any(|x| (x - t).abs() < 10.0 * h) {
                continue;
            }
            let (m, d, pl) = (p.at(t - h), p.at(t), p.at(t + h));
            let qd = (pl.q - m.q) / (2.0 * h);
            let qdd = (pl.qd - m.qd) / (2.0 * h);
            assert!((qd - d.qd).amax() < 1e-6, "qd at {t}: {qd} vs {}", d.qd);
            assert!(
                (qdd - d.qdd).amax() < 1e-5,
                "qdd at {t}: {qdd} vs {}",
                d.qdd
            );
        }
    }

    /// Position and velocity are continuous (across piece boundaries too).
    fn check_continuous(p: &Profile<2>, accel: bool) {
        for t in p.breaks() {
            let (l, r) = (p.at(t - 1e-9), p.at(t + 1e-9));
            assert!((l.q - r.q).amax() < 1e-7, "q jumps at {t}");
            assert!((l.qd - r.qd).amax() < 1e-6, "qd jumps at {t}");
            if accel {
                assert!((l.qdd - r.qdd).amax() < 1e-5, "qdd jumps at {t}");
            }
        }
    }

    #[test]
    fn quintic_boundary_conditions() {
        let p = Profile::point_to_point(Shape::Quintic, q0(), q1(), 0.5, 2.0).unwrap();
        let s = p.at(0.5);
        let e = p.at(2.5);
        assert!((s.q - q0()).amax() < 1e-15 && s.qd.amax() < 1e-15 && s.qdd.amax() < 1e-15);
        let inner = p.pieces[0].eval(2.5);
        assert!((inner.q - q1()).amax() < 1e-12, "{}", inner.q);
        assert!(inner.qd.amax() < 1e-12 && inner.qdd.amax() < 1e-12);
        assert_eq!(e.q, inner.q);
        // Holds before and after.
        assert_eq!(p.at(0.0).q, q0());
        assert!((p.at(9.0).q - q1()).amax() < 1e-12);
        // Symmetric: half way at the middle.
        assert!((p.at(1.5).q - (q0() + q1()) / 2.0).amax() < 1e-12);
        // Peak speed 15/8 d/T.
        assert!((p.at(1.5).qd[0] - 15.0 / 8.0 * (q1()[0] - q0()[0]) / 2.0).abs() < 1e-12);
        check_derivatives(&p);
        check_continuous(&p, true);
    }

    #[test]
    fn cubic_boundary_conditions() {
        let p = Profile::point_to_point(Shape::Cubic, q0(), q1(), 0.0, 1.5).unwrap();
        let inner = p.pieces[0].eval(1.5);
        assert!((inner.q - q1()).amax() < 1e-12 && inner.qd.amax() < 1e-12);
        assert!(p.at(0.0).qd.amax() < 1e-15);
        // Peak speed 3/2 d/T, acceleration +-6 d/T^2 at the ends.
        let d = q1() - q0();
        assert!((p.at(0.75).qd - d * (1.5 / 1.5)).amax() < 1e-12);
        assert!((p.pieces[0].eval(0.0).qdd - d * (6.0 / 2.25)).amax() < 1e-12);
        check_derivatives(&p);
        check_continuous(&p, false);
    }

    #[test]
    fn trapezoid_blends_and_limits() {
        let p = Profile::point_to_point(Shape::Trapezoid, q0(), q1(), 0.0, 3.0).unwrap();
        let d = q1() - q0();
        // Cruise at 1.5 d/T from T/3 to 2T/3, constant acceleration before.
        assert!((p.at(1.5).qd - d * 0.5).amax() < 1e-12);
        assert!((p.at(0.5).qdd - d * (4.5 / 9.0)).amax() < 1e-12);
        assert!((p.at(2.99999).q - q1()).amax() < 1e-8);
        assert!((p.at(3.0).q - q1()).amax() < 1e-12);
        check_derivatives(&p);
        check_continuous(&p, false);

        // Limits: the move stretches to the slowest joint's shortest time.
        let vmax = V2::from([1.0, 1.0]);
        let amax = V2::from([2.0, 10.0]);
        let p = Profile::trapezoid(q0(), q1(), 0.0, 0.1, vmax, amax).unwrap();
        let dist = std::f64::consts::FRAC_PI_2;
        let tmin = dist / 1.0 + 1.0 / 2.0; // pi/2 >= v^2/a: cruise reached
        assert!((p.end_time() - tmin).abs() < 1e-12, "{}", p.end_time());
        let peak: f64 = (0..=1000)
            .map(|k| p.at(tmin * k as f64 / 1000.0).qd[0].abs())
            .fold(0.0, f64::max);
        assert!((peak - 1.0).abs() < 1e-9, "{peak}");
        for k in 0..=1000 {
            let x = p.at(tmin * k as f64 / 1000.0);
            assert!(x.qd[1].abs() <= 1.0 + 1e-12 && x.qdd[0].abs() <= 2.0 + 1e-12);
            assert!(x.qdd[1].abs() <= 10.0 + 1e-12);
        }
        assert!((p.at(tmin).q - q1()).amax() < 1e-12);
        check_derivatives(&p);
        check_continuous(&p, false);
        // Triangle when the cruise speed is out of reach.
        assert!((lspb_min_time(1.0, 10.0, 1.0) - 2.0).abs() < 1e-15);
        assert!(Profile::trapezoid(q0(), q1(), 0.0, 1.0, V2::from([0.0, 1.0]), amax).is_err());
    }

    #[test]
    fn via_points_pass_through() {
        let pts = [q0(), V2::from([-0.5, 0.5]), V2::from([0.2, 0.1]), q1()];
        let times = [0.0, 1.0, 1.8, 3.0];
        for shape in [Shape::Cubic, Shape::Quintic, Shape::Trapezoid] {
            let p = Profile::via_points(shape, &times, &pts).unwrap();
            for (t, q) in times.iter().zip(&pts) {
                assert!((p.at(*t).q - q).amax() < 1e-12, "{shape:?} at {t}");
            }
            assert!(p.at(0.0).qd.amax() < 1e-15);
            assert!(p.pieces.last().unwrap().eval(3.0).qd.amax() < 1e-12);
            // Joint 1 keeps going up through point 2: a non-zero velocity there.
            if shape != Shape::Trapezoid {
                assert!(p.at(1.0).qd[0] > 0.1);
                // Joint 2 turns at point 2: at rest there.
                assert!(p.at(1.0).qd[1].abs() < 1e-12);
            }
            check_derivatives(&p);
            check_continuous(&p, shape == Shape::Quintic);
        }
        assert!(Profile::via_points(Shape::Cubic, &[0.0, 0.0], &pts[..2]).is_err());
    }

    #[test]
    fn bad_input() {
        for t in [0.0, -1.0, f64::NAN] {
            let e = Profile::point_to_point(Shape::Quintic, q0(), q1(), 0.0, t).unwrap_err();
            assert!(e.to_string().contains("move time must be > 0"), "{e}");
        }
        let bad = V2::from([f64::NAN, 0.0]);
        assert!(Profile::point_to_point(Shape::Cubic, q0(), bad, 0.0, 1.0).is_err());
        assert!("bogus".parse::<Shape>().is_err());
        assert_eq!("trapezoid".parse::<Shape>().unwrap(), Shape::Trapezoid);
    }

    #[test]
    fn taylor_shift() {
        let c = [1.0, -2.0, 0.5, 3.0, -1.0, 0.25];
        let p = |s: f64| c.iter().rev().fold(0.0, |acc, k| acc * s + k);
        let d = 0.7;
        let sh = shift(&c, d);
        let ps = |s: f64| sh.iter().rev().fold(0.0, |acc, k| acc * s + k);
        for s in [-1.0, 0.0, 0.3, 2.0] {
            assert!((ps(s) - p(s + d)).abs() < 1e-12);
        }
    }
}

//! Joint stops: position limits that a run keeps every joint within, as a real arm's end
//! stops (and MuJoCo's joint limits, by default) do.
//!
//! # The model
//!
//! A joint reaching a stop hits it in a **plastic impact**: an impulse `p` on the joint,
//! acting through the mass matrix, `qd+ = qd- + M^-1 e_i p`, with `p` chosen so that the
//! joint's velocity into the stop becomes zero. Every other joint's velocity changes too
//! (through the coupling of M: zeroing the one velocity alone would be wrong for a coupled
//! arm), and the kinetic energy never rises: `qd+` is the projection of `qd-`, in the metric
//! of M, onto the velocities that respect the stop. Joints already resting on a stop take
//! part in the impact as constraints as well (a stop pushes, it never pulls: a resting joint
//! that the impulse would pull off its stop leaves it instead).
//!
//! After the impact the joint rests on the stop (exactly at its limit, at exactly zero
//! velocity) while the constraint torque that holds it pushes into the stop, and leaves it as
//! soon as the torque would have to pull ([`crate::forward::constrained_accelerations`]).
//!
//! The integrators locate each contact as an event (a fixed-step scheme by a sub-step to the
//! crossing, rk45 by bisection on its dense output), apply the impact there and go on;
//! every impact is a [`StopHit`] of the trajectory, with the kinetic energy it took.

use nalgebra::{SMatrix, SVector};

use crate::dynamics::Dynamics;
use crate::forward::DynamicsError;

/// The position limits of each joint: `lower[i] <= q[i] <= upper[i]`, infinite where a
/// joint has no stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointStops<const N: usize> {
    /// Lower stops (rad or m); `-inf` for none.
    pub lower: SVector<f64, N>,
    /// Upper stops (rad or m); `+inf` for none.
    pub upper: SVector<f64, N>,
}

impl<const N: usize> Default for JointStops<N> {
    fn default() -> Self {
        Self::none()
    }
}

/// Which stop of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopSide {
    /// The lower stop: it pushes the joint towards positive values.
    Lower,
    /// The upper stop: it pushes the joint towards negative values.
    Upper,
}

impl StopSide {
    /// "lower" or "upper".
    pub fn name(self) -> &'static str {
        match self {
            StopSide::Lower => "lower",
            StopSide::Upper => "upper",
        }
    }

    /// +1 for the lower stop, -1 for the upper one: the direction the stop pushes.
    #[inline]
    fn push(self) -> f64 {
        match self {
            StopSide::Lower => 1.0,
            StopSide::Upper => -1.0,
        }
    }
}

/// One impact of a joint on a stop during a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopHit {
    /// The joint (0-based).
    pub joint: usize,
    /// Which stop.
    pub side: StopSide,
    /// The time of contact, s.
    pub t: f64,
    /// The joint's velocity just before the impact (into the stop), rad/s or m/s.
    pub velocity: f64,
    /// Kinetic energy the impact took (>= 0), J.
    pub energy_lost: f64,
}

impl<const N: usize> JointStops<N> {
    /// No stops at all.
    pub fn none() -> Self {
        JointStops {
            lower: SVector::repeat(f64::NEG_INFINITY),
            upper: SVector::repeat(f64::INFINITY),
        }
    }

    /// Whether any joint has a stop.
    #[inline]
    pub fn is_active(&self) -> bool {
        self.lower.iter().any(|x| x.is_finite()) || self.upper.iter().any(|x| x.is_finite())
    }

    /// The stop joint `i` rests on at `(q_i, qd_i)`: exactly at the limit, exactly at rest.
    #[inline]
    pub fn resting(&self, i: usize, q: f64, qd: f64) -> Option<StopSide> {
        if qd != 0.0 {
            None
        } else if q == self.lower[i] {
            Some(StopSide::Lower)
        } else if q == self.upper[i] {
            Some(StopSide::Upper)
        } else {
            None
        }
    }

    /// The stop joint `i` is beyond at position `q_i`, if any.
    #[inline]
    pub fn beyond(&self, i: usize, q: f64) -> Option<StopSide> {
        if q < self.lower[i] {
            Some(StopSide::Lower)
        } else if q > self.upper[i] {
            Some(StopSide::Upper)
        } else {
            None
        }
    }

    /// The limit of joint `i` on `side`.
    #[inline]
    pub fn limit(&self, i: usize, side: StopSide) -> f64 {
        match side {
            StopSide::Lower => self.lower[i],
            StopSide::Upper => self.upper[i],
        }
    }
}

/// The plastic impact of the joints `contacts` (each on the given stop, at `q`) with the
/// velocities `qd` just before it: the velocities just after. Every joint resting on a stop
/// at `(q, qd)` takes part as a constraint too. Joints in the impact end at exactly zero
/// velocity; a joint whose impulse would have to pull it onto its stop is left out of the
/// impact (it separates).
///
/// Errors if M(q) is not positive definite.
pub fn impact<const N: usize, D: Dynamics<N> + ?Sized>(
    arm: &D,
    stops: &JointStops<N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    contacts: &[(usize, StopSide)],
) -> Result<SVector<f64, N>, DynamicsError> {
    let mut set: Vec<(usize, StopSide)> = contacts.to_vec();
    for i in 0..N {
        if let Some(side) = stops.resting(i, q[i], qd[i])
            && !set.iter().any(|&(j, _)| j == i)
        {
            set.push((i, side));
        }
    }
    let m = arm.mass_matrix(q);
    let Some(chol) = m.cholesky() else {
        return Err(DynamicsError::NotPositiveDefinite {
            q: q.iter().copied().collect(),
        });
    };
    let m_inv = chol.inverse();
    // The velocities after the impulses that stop every joint of `set`, and the impulses:
    // E^T M^-1 E p = -E^T qd-, in the first k rows of an N x N system (the identity beyond:
    // no allocation, any N).
    let solve =
        |set: &[(usize, StopSide)]| -> Result<(SVector<f64, N>, SVector<f64, N>), DynamicsError> {
            let k = set.len();
            let a = SMatrix::<f64, N, N>::from_fn(|r, c| match (r < k, c < k) {
                (true, true) => m_inv[(set[r].0, set[c].0)],
                _ => f64::from(u8::from(r == c)),
            });
            let b = SVector::<f64, N>::from_fn(|r, _| if r < k { -qd[set[r].0] } else { 0.0 });
            // A principal block of M^-1, positive definite when M is.
            let Some(c) = a.cholesky() else {
                return Err(DynamicsError::NotPositiveDefinite {
                    q: q.iter().copied().collect(),
                });
            };
            let p = c.solve(&b);
            let mut out = *qd;
            for (r, &(j, _)) in set.iter().enumerate() {
                for i in 0..N {
                    out[i] += m_inv[(i, j)] * p[r];
                }
            }
            for &(j, _) in set {
                out[j] = 0.0;
            }
            Ok((out, p))
        };
    // Joints kept in the impact although their impulse pulls: they would leave their stop
    // slower than STOP_BAND, and a joint that the others' impacts kick off its stop at a
    // crawl, only to be pushed straight back, would kick them off in turn, forever.
    let mut kept = vec![false; N];
    // Each round drops one joint or keeps one for good: the loop ends.
    loop {
        if set.is_empty() {
            return Ok(*qd);
        }
        let (out, p) = solve(&set)?;
        // A stop pushes: an impulse of the wrong sign means that joint separates.
        let worst = (0..set.len())
            .filter(|&r| !kept[set[r].0])
            .map(|r| (r, -p[r] * set[r].1.push()))
            .filter(|&(_, pull)| pull > 0.0)
            .max_by(|x, y| x.1.total_cmp(&y.1));
        let Some((r, _)) = worst else {
            if !out.iter().all(|x| x.is_finite()) {
                return Err(DynamicsError::NonFinite {
                    what: "velocities after a joint-stop impact",
                    values: out.iter().copied().collect(),
                });
            }
            return Ok(out);
        };
        let dropped = set.swap_remove(r);
        let (without, _) = solve(&set)?;
        if without[dropped.0].abs() <= STOP_BAND {
            kept[dropped.0] = true;
            set.push(dropped);
        }
    }
}

/// Speed (rad/s or m/s) below which a joint an impact would pull off its stop stays on it
/// (the forces then decide whether it leaves, as for any joint resting on a stop).
pub const STOP_BAND: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SMatrix, Vector3};

    /// A fixed, coupled 2x2 mass matrix (an arm frozen at one pose), no gravity.
    struct Frozen;

    const M: [[f64; 2]; 2] = [[3.0, 1.2], [1.2, 1.0]];

    impl Dynamics<2> for Frozen {
        fn model_name(&self) -> &str {
            "frozen"
        }
        fn joint_names(&self) -> [&str; 2] {
            ["a", "b"]
        }
        fn mass_matrix(&self, _: &SVector<f64, 2>) -> SMatrix<f64, 2, 2> {
            SMatrix::from_fn(|i, j| M[i][j])
        }
        fn other_effects(&self, _: &SVector<f64, 2>, _: &SVector<f64, 2>) -> SVector<f64, 2> {
            SVector::zeros()
        }
        fn coriolis_matrix(&self, _: &SVector<f64, 2>, _: &SVector<f64, 2>) -> SMatrix<f64, 2, 2> {
            SMatrix::zeros()
        }
        fn gravity(&self, _: &SVector<f64, 2>) -> SVector<f64, 2> {
            SVector::zeros()
        }
        fn friction_coefficients(&self) -> (SVector<f64, 2>, SVector<f64, 2>) {
            (SVector::zeros(), SVector::zeros())
        }
        fn kinetic_energy(&self, q: &SVector<f64, 2>, qd: &SVector<f64, 2>) -> f64 {
            0.5 * qd.dot(&(self.mass_matrix(q) * qd))
        }
        fn potential_energy(&self, _: &SVector<f64, 2>) -> f64 {
            0.0
        }
        fn joint_positions(&self, _: &SVector<f64, 2>) -> [Vector3<f64>; 2] {
            [Vector3::zeros(); 2]
        }
    }

    fn stops() -> JointStops<2> {
        JointStops {
            lower: SVector::from([-1.0, f64::NEG_INFINITY]),
            upper: SVector::from([1.0, f64::INFINITY]),
        }
    }

    #[test]
    fn one_joint_stops_and_the_other_keeps_the_momentum_the_coupling_allows() {
        let q = SVector::from([-1.0, 0.3]);
        let qd = SVector::from([-2.0, 0.5]);
        let after = impact(&Frozen, &stops(), &q, &qd, &[(0, StopSide::Lower)]).unwrap();
        assert_eq!(after[0], 0.0);
        // By hand: p = 2 / (M^-1)_00, qd1+ = qd1- + (M^-1)_10 p = qd1- + M^-1_10/M^-1_00 * 2
        // with M^-1_10 / M^-1_00 = -M_10 / M_11 = -1.2: 0.5 - 2.4 = -1.9.
        assert!((after[1] - (0.5 - 2.0 * 1.2)).abs() < 1e-14, "{after}");
        // Zeroing qd0 alone would keep qd1 = 0.5: not an impulse through M.
        let (t0, t1) = (
            Frozen.kinetic_energy(&q, &qd),
            Frozen.kinetic_energy(&q, &after),
        );
        assert!(t1 < t0, "{t0} -> {t1}");
        // The momentum of the free joint's row of M qd is kept: (M qd)_1 unchanged.
        let m = Frozen.mass_matrix(&q);
        assert!(((m * qd)[1] - (m * after)[1]).abs() < 1e-14);
    }

    #[test]
    fn a_resting_joint_pulled_off_its_stop_separates() {
        // Joint 0 rests on its lower stop; joint 1 hits nothing. With both joints having
        // stops, an impact of joint 1 that would pull joint 0 off its stop leaves joint 0 free.
        let s = JointStops {
            lower: SVector::from([-1.0, -1.0]),
            upper: SVector::from([1.0, 1.0]),
        };
        let q = SVector::from([-1.0, 1.0]);
        let qd = SVector::from([0.0, 2.0]);
        let after = impact(&Frozen, &s, &q, &qd, &[(1, StopSide::Upper)]).unwrap();
        assert_eq!(after[1], 0.0);
        // Joint 1 alone: qd0+ = (M^-1)_01 p with p = -2 / (M^-1)_11 < 0, so
        // qd0+ = -M_01/M_00 * (-2) = +0.8 > 0: away from the lower stop, so it separates.
        assert!((after[0] - 0.8).abs() < 1e-14, "{after}");
        // The same at a crawl: joint 0 would leave at 0.4 * 1e-7 m/s, below STOP_BAND, so it
        // stays on its stop with joint 1 (the forces decide the rest).
        let qd = SVector::from([0.0, 1e-7]);
        let after = impact(&Frozen, &s, &q, &qd, &[(1, StopSide::Upper)]).unwrap();
        assert_eq!(after, SVector::from([0.0, 0.0]));
        // Pushing it into its stop instead keeps it there.
        let q = SVector::from([-1.0, -1.0]);
        let qd = SVector::from([0.0, -2.0]);
        let after = impact(&Frozen, &s, &q, &qd, &[(1, StopSide::Lower)]).unwrap();
        assert_eq!(after, SVector::from([0.0, 0.0]));
    }
}

//! The format of `summary.json`: what a run of `robot-sim simulate` ([`SimulateSummary`]) or
//! `robot-sim track` ([`TrackSummary`]) was, and what came out of it.
//!
//! [`to_text`] writes one as pretty-printed JSON with the keys of every object in
//! alphabetical order (the fields here are in reading order), `null` for a missing value and
//! for a number that is not finite.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{GifInfo, PageInfo};
use crate::FrictionModel;
use crate::control::TrackingStats;
use crate::trajectory::IntegratorStats;

/// What was run: the keys both summaries begin with.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunInfo {
    /// The model's name.
    pub model: String,
    /// Where the model came from: a built-in model's file, or the path given.
    pub model_file: String,
    /// How the equations were evaluated: "compiled in" or "derived at run time".
    pub dynamics: &'static str,
    /// The scenario file, if one was given.
    pub scenario: Option<String>,
    /// The scenario's description.
    pub description: Option<String>,
    /// The joints' names, base to tip.
    pub joints: Vec<String>,
    /// The simulated arm's parameter values.
    pub parameters: BTreeMap<String, f64>,
}

/// The friction law: `"exact"`, `{"smooth": velocity_scale}` or `"stick-slip"`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Friction {
    /// The model's `b qd + c sign(qd)`.
    Exact,
    /// `b qd + c tanh(qd / scale)`, with the scale, rad/s or m/s.
    Smooth(f64),
    /// Exact while sliding; a joint at rest sticks while the torque on it is within c.
    StickSlip,
}

impl From<FrictionModel> for Friction {
    fn from(f: FrictionModel) -> Self {
        match f {
            FrictionModel::Exact => Friction::Exact,
            FrictionModel::Smooth { velocity_scale } => Friction::Smooth(velocity_scale),
            FrictionModel::StickSlip => Friction::StickSlip,
        }
    }
}

/// The state at the last sample (the joints in use).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FinalState {
    /// Time, s.
    pub t: f64,
    /// Joint positions, rad or m.
    pub q: Vec<f64>,
    /// Joint velocities, rad/s or m/s.
    pub qd: Vec<f64>,
}

/// summary.json of `simulate`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimulateSummary {
    /// What was run.
    #[serde(flatten)]
    pub run: RunInfo,
    /// The integrator's name.
    pub integrator: &'static str,
    /// The friction law.
    pub friction: Friction,
    /// Step and sample interval, s.
    pub dt: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Intervals of the run (`SimConfig::steps`).
    pub steps: usize,
    /// Samples computed.
    pub samples: usize,
    /// trajectory.csv holds every this many samples (and the last).
    pub output_every: usize,
    /// What the integrator did.
    pub stats: Stats,
    /// rk45's relative tolerance (`null` for the fixed-step schemes).
    pub rtol: Option<f64>,
    /// rk45's absolute tolerance (`null` for the fixed-step schemes).
    pub atol: Option<f64>,
    /// The torque expressions, one per joint.
    pub tau: Vec<String>,
    /// Initial joint positions.
    pub q0: Vec<f64>,
    /// Initial joint velocities.
    pub qd0: Vec<f64>,
    /// The state at the end.
    #[serde(rename = "final")]
    pub final_state: FinalState,
    /// The energy balance.
    pub energy: Energy,
    /// Whether and where the arm came to rest.
    pub rest: Rest,
    /// The joint limits and what the run did with them.
    pub limits: Limits,
    /// The GIF, if plots were written.
    pub gif: Option<GifInfo>,
    /// The page, if plots were written.
    pub html: Option<PageInfo>,
    /// The files written, summary.json last.
    pub outputs: Vec<String>,
}

/// What the integrator did (see [`IntegratorStats`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Stats {
    /// Steps taken.
    pub accepted_steps: usize,
    /// Steps rejected by rk45's error control.
    pub rejected_steps: usize,
    /// Right-hand side evaluations.
    pub function_evaluations: usize,
}

impl From<IntegratorStats> for Stats {
    fn from(s: IntegratorStats) -> Self {
        Stats {
            accepted_steps: s.accepted_steps,
            rejected_steps: s.rejected_steps,
            function_evaluations: s.function_evaluations,
        }
    }
}

/// The energy over the run, J, and what it says of the run's accuracy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Energy {
    /// Total energy at the start.
    pub initial: f64,
    /// Total energy at the end.
    #[serde(rename = "final")]
    pub final_energy: f64,
    /// `final - initial`.
    pub change: f64,
    /// Work of the input torques.
    pub input_work: f64,
    /// Dissipated by friction (>= 0).
    pub friction_loss: f64,
    /// Taken by the impacts on joint stops (>= 0).
    pub stop_loss: f64,
    /// What the change does not account for, the integrator's error:
    /// `change - (input_work - friction_loss - stop_loss)`.
    pub drift: f64,
    /// Largest `|E(t) - E(0)|`.
    pub max_abs_deviation: f64,
    /// The energy the run moves around, that the drift is measured against: the largest of
    /// the kinetic energy's peak, the potential energy's range, and each term of the balance.
    pub scale: f64,
    /// `|drift| / scale` (0 when nothing moves).
    pub relative_drift: f64,
    /// The `relative_drift` above which a run counts as inaccurate.
    pub threshold: f64,
    /// `"ok"`, or `"drift"` when `relative_drift` exceeds `threshold` (the run printed a
    /// warning saying what to change).
    pub verdict: &'static str,
}

/// Whether the arm came to rest: every joint within `tolerance` of its final position for
/// the last `min_span` seconds or more.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Rest {
    /// Whether it did.
    pub at_rest: bool,
    /// Where and since when, if it did.
    #[serde(flatten)]
    pub since: Option<RestSince>,
    /// The band, rad or m.
    pub tolerance: f64,
    /// The time it must stay in the band, s.
    pub min_span: f64,
}

/// Where the arm rests.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RestSince {
    /// The final joint positions.
    pub q: Vec<f64>,
    /// From this time on it stays in the band, s.
    pub since_t: f64,
    /// Largest joint speed after `since_t` (the chatter of a fixed step).
    pub max_abs_qd_since: f64,
}

/// The joint limits, what the run did with them (`"stop"`: position limits are joint stops;
/// `"report"`: only reported), the impacts on the stops and the limits left.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Limits {
    /// `"stop"` or `"report"`.
    pub mode: &'static str,
    /// Joints with any limit given.
    pub joints_with_limits: usize,
    /// Whether the run stayed within every limit.
    pub within: bool,
    /// Each limit left, joint by joint (under `"stop"` only speeds and efforts can be).
    pub violations: Vec<Violation>,
    /// Every impact on a joint stop, in time order.
    pub stop_hits: Vec<StopHitInfo>,
}

/// One impact on a joint stop.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StopHitInfo {
    /// The joint's name.
    pub joint: String,
    /// `"lower"` or `"upper"`.
    pub stop: &'static str,
    /// Time of contact, s.
    pub t: f64,
    /// The joint's velocity into the stop just before, rad/s or m/s.
    pub velocity: f64,
    /// Kinetic energy the impact took, J.
    pub energy_lost: f64,
}

/// Which limit a run left.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitKind {
    /// Position below `lower` or above `upper`.
    Position,
    /// Speed above `velocity`.
    Velocity,
    /// Applied torque or force above `effort`.
    Effort,
}

/// One joint leaving one of its limits during a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Violation {
    /// The joint's name.
    pub joint: String,
    /// Which limit.
    pub kind: LimitKind,
    /// The limit: `[lower, upper]` for positions, `[-limit, limit]` for speed and effort.
    pub range: [f64; 2],
    /// The first time it was left.
    pub first_t: f64,
    /// The value farthest outside over the run.
    pub worst: f64,
    /// How many samples were outside.
    pub samples: usize,
}

/// summary.json of `track`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackSummary {
    /// What was run.
    #[serde(flatten)]
    pub run: RunInfo,
    /// The controller.
    pub controller: ControllerInfo,
    /// The desired trajectory.
    pub profile: ProfileInfo,
    /// The integrator's name.
    pub integrator: &'static str,
    /// The arm's friction law.
    pub friction: Friction,
    /// Step and sample interval, s.
    pub dt: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Samples computed.
    pub samples: usize,
    /// The state at the end.
    #[serde(rename = "final")]
    pub final_state: FinalState,
    /// How well the arm followed.
    pub tracking: Tracking,
    /// The joint limits, the impacts on the stops and the limits left.
    pub limits: Limits,
    /// The GIF, if plots were written.
    pub gif: Option<GifInfo>,
    /// The page, if plots were written.
    pub html: Option<PageInfo>,
    /// The files written, summary.json last.
    pub outputs: Vec<String>,
}

/// The controller of a `track` run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerInfo {
    /// The control law's name.
    pub law: &'static str,
    /// Proportional gains (`null` for a law without feedback).
    pub kp: Option<Vec<f64>>,
    /// Derivative gains (`null` for a law without feedback).
    pub kd: Option<Vec<f64>>,
    /// Torque limits, if any.
    pub tau_max: Option<Vec<f64>>,
    /// The parameters the controller's model has other than the arm's.
    pub model_changes: BTreeMap<String, f64>,
    /// The controller's model's parameter values.
    pub parameters: BTreeMap<String, f64>,
}

/// The desired trajectory of a `track` run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProfileInfo {
    /// The profile's name.
    pub shape: &'static str,
    /// Start of the move.
    pub from: Vec<f64>,
    /// Its target.
    pub to: Vec<f64>,
    /// Via points, in order.
    pub via: Vec<Vec<f64>>,
    /// Duration asked for, s.
    pub move_time: f64,
    /// When the move ends, s (later than `move_time` when limits stretch it).
    pub end_time: f64,
    /// A trapezoid's velocity and acceleration limits, if given.
    pub limits: Option<ProfileLimits>,
}

/// A trapezoid's limits, per joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProfileLimits {
    /// Velocity limits.
    pub vmax: Vec<f64>,
    /// Acceleration limits.
    pub amax: Vec<f64>,
}

/// How well a `track` run followed, per joint (see [`TrackingStats`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tracking {
    /// Root mean square of `e = q_des - q`.
    pub rms_error: Vec<f64>,
    /// Largest `|e|`.
    pub max_error: Vec<f64>,
    /// `e` at the last sample.
    pub final_error: Vec<f64>,
    /// Largest `|tau|`.
    pub max_torque: Vec<f64>,
}

impl From<TrackingStats> for Tracking {
    fn from(s: TrackingStats) -> Self {
        Tracking {
            rms_error: s.rms_error,
            max_error: s.max_error,
            final_error: s.final_error,
            max_torque: s.max_torque,
        }
    }
}

/// The text of a summary.json: pretty-printed, keys in alphabetical order, a newline at
/// the end.
pub fn to_text<T: Serialize>(summary: &T) -> Result<String, serde_json::Error> {
    // Through serde_json's Value, whose maps keep their keys sorted (serde_json's
    // `preserve_order` is off; the test below would see it on).
    let value = serde_json::to_value(summary)?;
    Ok(serde_json::to_string_pretty(&value)? + "\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_sorted_and_variants_are_named_as_before() {
        let rest = |since| Rest {
            at_rest: true,
            since,
            tolerance: 5e-3,
            min_span: 1.0,
        };
        let text = to_text(&rest(Some(RestSince {
            q: vec![f64::NAN, 1.0],
            since_t: 2.0,
            max_abs_qd_since: 0.0,
        })))
        .expect("JSON");
        let keys: Vec<&str> = text
            .lines()
            .filter_map(|l| l.trim().strip_prefix('"')?.split('"').next())
            .collect();
        assert_eq!(
            keys,
            [
                "at_rest",
                "max_abs_qd_since",
                "min_span",
                "q",
                "since_t",
                "tolerance"
            ]
        );
        assert!(text.contains("null,"), "{text}");
        assert!(!to_text(&rest(None)).expect("JSON").contains("since_t"));
        let friction = |f| to_text(&Friction::from(f)).expect("JSON");
        assert_eq!(friction(FrictionModel::Exact), "\"exact\"\n");
        assert_eq!(friction(FrictionModel::StickSlip), "\"stick-slip\"\n");
        let smooth = friction(FrictionModel::Smooth {
            velocity_scale: 0.01,
        });
        assert_eq!(smooth, "{\n  \"smooth\": 0.01\n}\n");
        assert_eq!(
            to_text(&LimitKind::Velocity).expect("JSON"),
            "\"velocity\"\n"
        );
    }
}

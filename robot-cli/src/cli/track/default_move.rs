//! `track`'s move when `--from` or `--to` is not given.
//!
//! The built-in planar arms (the lecture's `planar_2r`, and `planar_3r`) move from hanging
//! down (-pi/2 on joint 1, 0 on the others) to horizontal (0 everywhere): the lecture's
//! move. Any other arm starts at its zero configuration, each joint clamped into its
//! position limits (TIAGo's torso lift, prismatic in [0, 0.35] m, starts at 0 m, not at
//! -1.57), and moves each revolute joint by 0.5 rad and each prismatic joint by 0.1 m
//! toward its farther limit, at most half the way there: a modest move within every range.

use crate::cli::models::Builtin;
use robot_symbolic::model::{JointKind, Model};

/// How far a revolute joint turns by default, rad.
const TURN: f64 = 0.5;
/// How far a prismatic joint slides by default, m.
const SLIDE: f64 = 0.1;

/// The default start and target, and whether they are the lecture's hanging-down move.
pub(super) struct DefaultMove {
    pub(super) from: Vec<f64>,
    pub(super) to: Vec<f64>,
    pub(super) lecture: bool,
}

/// The default move of `model` (see the module's documentation).
pub(super) fn default_move(model: &Model) -> DefaultMove {
    let n = model.joints.len();
    if Builtin::by_name(&model.name).is_some() {
        let mut from = vec![0.0; n];
        from[0] = -std::f64::consts::FRAC_PI_2;
        return DefaultMove {
            from,
            to: vec![0.0; n],
            lecture: true,
        };
    }
    let (mut from, mut to) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for j in &model.joints {
        let lo = j.limits.lower.unwrap_or(f64::NEG_INFINITY);
        let hi = j.limits.upper.unwrap_or(f64::INFINITY);
        let start = if lo <= hi { 0.0_f64.clamp(lo, hi) } else { 0.0 };
        let step = match j.kind {
            JointKind::Revolute => TURN,
            JointKind::Prismatic => SLIDE,
        };
        let (up, down) = (hi - start, start - lo);
        let (room, sign) = if up >= down { (up, 1.0) } else { (down, -1.0) };
        let d = step.min(room / 2.0).max(0.0);
        from.push(start);
        to.push(start + sign * d);
    }
    DefaultMove {
        from,
        to,
        lecture: false,
    }
}

/// The one line `track` prints about a default move that is not the lecture's: what it
/// chose (`from_default`, `to_default`: which ends are the default ones).
pub(super) fn describe(from: &[f64], to: &[f64], from_default: bool, to_default: bool) -> String {
    let list = |v: &[f64]| {
        let items: Vec<String> = v
            .iter()
            .map(|x| format!("{:.3}", if x.abs() < 5e-4 { 0.0 } else { *x }))
            .collect();
        format!("[{}]", items.join(", "))
    };
    let which = match (from_default, to_default) {
        (true, true) => "from and to",
        (true, false) => "from",
        _ => "to",
    };
    format!(
        "default move ({which}): {} -> {}: the zero configuration clamped into the joint limits, then {TURN} rad per revolute and {SLIDE} m per prismatic joint toward its farther limit (at most half the way); --from and --to choose",
        list(from),
        list(to)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamped_and_within_limits() {
        let src = r#"name = "t"
dh = "none"
gravity = [0, 0, -9.81]
[[joints]]
type = "prismatic"
origin = { xyz = [0, 0, 0], rpy = [0, 0, 0] }
axis = [0, 0, 1]
mass = 1
limits = { lower = 0.1, upper = 0.35 }
[[joints]]
type = "revolute"
origin = { xyz = [0, 0, 0], rpy = [0, 0, 0] }
axis = [0, 0, 1]
mass = 1
limits = { lower = -0.4, upper = 0.2 }
[[joints]]
type = "revolute"
origin = { xyz = [0, 0, 0], rpy = [0, 0, 0] }
axis = [0, 0, 1]
mass = 1
"#;
        let m = Model::parse(src, "t.toml").unwrap().model;
        let d = default_move(&m);
        assert!(!d.lecture);
        assert_eq!(d.from, [0.1, 0.0, 0.0]);
        // 0.1 m up (room 0.25); 0.2 rad down (room 0.4, half of it); 0.5 rad.
        assert!((d.to[0] - 0.2).abs() < 1e-15 && d.to[1] == -0.2 && d.to[2] == 0.5);
        let lecture = Builtin::by_name("planar_2r").unwrap().model().unwrap();
        let d = default_move(&lecture);
        assert!(d.lecture && d.from == [-std::f64::consts::FRAC_PI_2, 0.0] && d.to == [0.0, 0.0]);
    }
}

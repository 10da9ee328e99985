//! The joint limits of a model (URDF `<limit>`, a model file's `limits`) in a run: position
//! limits as joint stops (`--limits stop`, the default where the model has any: the run keeps
//! every joint within its range) or only reported (`--limits report`); speeds and efforts
//! checked against the run and reported in summary.json and on screen, never enforced.

use super::args::CliError;
use robot_sim::Trajectory;
use robot_sim::outputs::summary::{LimitKind, Limits, StopHitInfo, Violation};
use robot_sim::stops::JointStops;
use robot_symbolic::model::Model;

/// What a run does with the models' position limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// They are joint stops: a plastic impact at contact, then the joint rests on the stop
    /// while pushed into it.
    Stop,
    /// They are only reported (summary.json, screen) when a run leaves them.
    Report,
}

impl Mode {
    /// "stop" or "report".
    pub fn name(self) -> &'static str {
        match self {
            Mode::Stop => "stop",
            Mode::Report => "report",
        }
    }
}

/// The position range of each joint: `(lower, upper)`, infinite where not given.
pub fn ranges(model: &Model) -> Vec<(f64, f64)> {
    model
        .joints
        .iter()
        .map(|j| {
            (
                j.limits.lower.unwrap_or(f64::NEG_INFINITY),
                j.limits.upper.unwrap_or(f64::INFINITY),
            )
        })
        .collect()
}

/// `--limits` (or the scenario's `limits`): `stop` by default when the model has a position
/// limit, else `report`; `stop` on a model without position limits is a mistake.
pub fn mode(flag: Option<(&str, &str)>, model: &Model) -> Result<Mode, CliError> {
    let any = ranges(model)
        .iter()
        .any(|(lo, hi)| lo.is_finite() || hi.is_finite());
    match flag {
        None => Ok(if any { Mode::Stop } else { Mode::Report }),
        Some(("stop", at)) if !any => Err(CliError::input(format!(
            "{at}: `stop`, but the model declares no position limits (`limits = {{ lower, \
             upper }}` of a joint, a URDF's `<limit lower upper>`)"
        ))),
        Some(("stop", _)) => Ok(Mode::Stop),
        Some(("report", _)) => Ok(Mode::Report),
        Some((other, at)) => Err(CliError::input(format!(
            "{at}: unknown limits mode `{other}`; valid: stop, report"
        ))),
    }
}

/// The initial positions of a run under `mode`: those given (`given`), which must lie
/// within each joint's range under `stop`; else 0 put into each joint's range (the nearer
/// end), with a note naming the joints moved. `what` names the setting in messages.
pub fn initial_positions(
    model: &Model,
    mode: Mode,
    q0: Vec<f64>,
    given: bool,
    what: &str,
) -> Result<Vec<f64>, CliError> {
    if mode == Mode::Report {
        return Ok(q0);
    }
    let mut q0 = q0;
    let mut moved = Vec::new();
    for (i, ((lo, hi), q)) in ranges(model).into_iter().zip(q0.iter_mut()).enumerate() {
        if *q >= lo && *q <= hi {
            continue;
        }
        let name = &model.joints[i].name;
        if given {
            return Err(CliError::input(format!(
                "{what}: joint {name} starts at {q}, outside its range [{lo}, {hi}] (the \
                 joints stop at their limits: --limits report lets a run start outside)"
            )));
        }
        *q = q.clamp(lo, hi);
        moved.push(format!("{name} = {q}"));
    }
    if !moved.is_empty() {
        eprintln!(
            "note: the default start (every joint at 0) is outside the joint range of {}: \
             starting at the nearer limit",
            moved.join(", ")
        );
    }
    Ok(q0)
}

/// The joint stops of a run of `N` joints (those beyond the model's have none).
pub fn stops<const N: usize>(model: &Model, mode: Mode) -> JointStops<N> {
    let mut s = JointStops::<N>::none();
    if mode == Mode::Stop {
        for (i, (lo, hi)) in ranges(model).into_iter().enumerate().take(N) {
            s.lower[i] = lo;
            s.upper[i] = hi;
        }
    }
    s
}

/// The stop hits of a run, as summary.json lists them.
pub fn hits<const N: usize>(model: &Model, traj: &Trajectory<N>) -> Vec<StopHitInfo> {
    traj.stop_hits()
        .iter()
        .map(|h| StopHitInfo {
            joint: model
                .joints
                .get(h.joint)
                .map_or_else(|| format!("q{}", h.joint + 1), |j| j.name.clone()),
            stop: h.side.name(),
            t: h.t,
            velocity: h.velocity,
            energy_lost: h.energy_lost,
        })
        .collect()
}

/// One screen line on the stop hits of a run, if there were any.
pub fn hits_line<const N: usize>(model: &Model, traj: &Trajectory<N>) -> Option<String> {
    let all = hits(model, traj);
    let first = all.first()?;
    let mut joints: Vec<&str> = all.iter().map(|h| h.joint.as_str()).collect();
    joints.sort_unstable();
    joints.dedup();
    Some(format!(
        "joint stops: {} impact{} ({}), {:.4} J taken; the first: {} on its {} stop at t = {:.4} s at {:.4}",
        all.len(),
        if all.len() == 1 { "" } else { "s" },
        joints.join(", "),
        traj.work().stops,
        first.joint,
        first.stop,
        first.t,
        first.velocity.abs(),
    ))
}

/// The limits every sample of `traj` (the first `dof` joints) is checked against, and what
/// was left.
pub fn check<const N: usize>(model: &Model, traj: &Trajectory<N>, dof: usize) -> Vec<Violation> {
    let mut out = Vec::new();
    for (i, j) in model.joints.iter().enumerate().take(dof.min(N)) {
        let l = &j.limits;
        let ranges = [
            (
                LimitKind::Position,
                [
                    l.lower.unwrap_or(f64::NEG_INFINITY),
                    l.upper.unwrap_or(f64::INFINITY),
                ],
            ),
            (
                LimitKind::Velocity,
                l.velocity
                    .map_or([f64::NEG_INFINITY, f64::INFINITY], |v| [-v, v]),
            ),
            (
                LimitKind::Effort,
                l.effort
                    .map_or([f64::NEG_INFINITY, f64::INFINITY], |v| [-v, v]),
            ),
        ];
        for (kind, range) in ranges {
            if range[0] == f64::NEG_INFINITY && range[1] == f64::INFINITY {
                continue;
            }
            let mut found: Option<Violation> = None;
            for s in traj.samples() {
                let x = match kind {
                    LimitKind::Position => s.q[i],
                    LimitKind::Velocity => s.qd[i],
                    LimitKind::Effort => s.tau[i],
                };
                // A hair of slack so that a run resting on a limit is not reported.
                let slack = 1e-9 * (1.0 + range[0].abs().max(range[1].abs()).min(1e12));
                let outside = (x - range[1]).max(range[0] - x);
                if outside > slack {
                    let v = found.get_or_insert(Violation {
                        joint: j.name.clone(),
                        kind,
                        range,
                        first_t: s.t,
                        worst: x,
                        samples: 0,
                    });
                    v.samples += 1;
                    let worst_out = (v.worst - range[1]).max(range[0] - v.worst);
                    if outside > worst_out {
                        v.worst = x;
                    }
                }
            }
            out.extend(found);
        }
    }
    out
}

/// The `limits` entry of summary.json.
pub fn summary<const N: usize>(
    model: &Model,
    mode: Mode,
    traj: &Trajectory<N>,
    violations: &[Violation],
) -> Limits {
    let given = model
        .joints
        .iter()
        .take(traj.dof())
        .filter(|j| !j.limits.is_empty())
        .count();
    Limits {
        mode: mode.name(),
        joints_with_limits: given,
        within: violations.is_empty(),
        violations: violations.to_vec(),
        stop_hits: hits(model, traj),
    }
}

/// One screen line per violation ("limits: ..." lines), empty when none.
pub fn lines(violations: &[Violation]) -> Vec<String> {
    violations
        .iter()
        .map(|v| {
            let what = match v.kind {
                LimitKind::Position => {
                    format!("left its position limits [{}, {}]", v.range[0], v.range[1])
                }
                LimitKind::Velocity => format!("exceeded its velocity limit {}", v.range[1]),
                LimitKind::Effort => format!("needed more than its effort limit {}", v.range[1]),
            };
            let how = match v.kind {
                LimitKind::Position => "--limits report: not enforced",
                _ => "not enforced",
            };
            format!(
                "limits: joint {} {what} at t = {:.4} s ({} samples; worst {:.6}); {how}",
                v.joint, v.first_t, v.samples, v.worst
            )
        })
        .collect()
}

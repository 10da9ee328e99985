//! The joint limits of a model (URDF `<limit>`, a model file's `limits`) checked against a
//! run: reported in summary.json and on screen, never enforced (no silent clamping).

use robot_runtime::Trajectory;
use robot_runtime::outputs::summary::{LimitKind, Limits, Violation};
use robot_symbolic::model::Model;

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
pub fn summary(model: &Model, dof: usize, violations: &[Violation]) -> Limits {
    let given = model
        .joints
        .iter()
        .take(dof)
        .filter(|j| !j.limits.is_empty())
        .count();
    Limits {
        joints_with_limits: given,
        within: violations.is_empty(),
        violations: violations.to_vec(),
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
            format!(
                "limits: joint {} {what} at t = {:.4} s ({} samples; worst {:.6}); not enforced",
                v.joint, v.first_t, v.samples, v.worst
            )
        })
        .collect()
}

//! `track`'s settings: flags over the scenario, every one checked before anything runs
//! ([`plan`]), then typed by the joint count ([`prepare`]).

use super::args::TrackArgs;
use super::default_move::{default_move, describe};
use crate::cli::args::{CliError, list, number};
use crate::cli::limits::{self, Mode};
use crate::cli::scenario::Located;
use crate::cli::settings::{self, joint_values, num, pick, positive};
use crate::cli::target::{Target, target};
use robot_sim::animate::View;
use robot_sim::control::profile::{Profile, Shape};
use robot_sim::control::{Gains, Law, Tracker};
use robot_sim::nalgebra::SVector;
use robot_sim::{IntegratorKind, SimConfig};
use std::path::PathBuf;

/// Default duration of the move, s.
const DEFAULT_MOVE_TIME: f64 = 2.0;
/// Default time simulated after the move, s.
const SETTLE: f64 = 1.0;
/// Default step, s.
const DEFAULT_DT: f64 = 1e-3;
/// Default proportional gain, every joint.
const DEFAULT_KP: f64 = 100.0;
/// Default derivative gain, every joint.
const DEFAULT_KD: f64 = 20.0;

/// A validated run.
pub(super) struct Plan {
    /// The simulated arm: its model (parameters set), where it came from, whether
    /// compiled in.
    pub(super) target: Target,
    /// The controller's model: the arm's with these parameters changed.
    pub(super) controller_changes: Vec<(String, f64)>,
    pub(super) scenario: Option<PathBuf>,
    pub(super) description: Option<String>,
    pub(super) from: Vec<f64>,
    pub(super) to: Vec<f64>,
    /// What the default move chose, when it is not the lecture's (printed).
    pub(super) default_note: Option<String>,
    pub(super) via: Vec<Vec<f64>>,
    pub(super) move_time: f64,
    pub(super) profile: Shape,
    pub(super) limits: Option<(Vec<f64>, Vec<f64>)>,
    /// What the joints' position limits are (joint stops or only reported).
    pub(super) stops: Mode,
    pub(super) law: Law,
    pub(super) kp: Vec<f64>,
    pub(super) kd: Vec<f64>,
    pub(super) tau_max: Option<Vec<f64>>,
    /// Integrator, dt, duration, friction law; the arm starts at `from`, at rest, once the
    /// joint count is known ([`prepare`]).
    pub(super) config: SimConfig<0>,
    pub(super) every: usize,
    pub(super) view: Option<View>,
    pub(super) out: PathBuf,
    pub(super) plots: bool,
}

/// `n` values from a flag or the scenario; a single value stands for every joint.
fn per_joint(
    flag: &Option<String>,
    name: &str,
    scen: &Option<Located<Vec<f64>>>,
    n: usize,
    default: Option<f64>,
) -> Result<Option<Vec<f64>>, CliError> {
    let (values, at) = match (flag, scen) {
        (Some(text), _) if !text.contains(',') => (vec![number(text, name)?], name.to_owned()),
        (Some(text), _) => (list(text, n, name)?, name.to_owned()),
        (None, Some(l)) => (l.value.clone(), l.at.clone()),
        (None, None) => return Ok(default.map(|d| vec![d; n])),
    };
    match values.len() {
        1 => Ok(Some(vec![values[0]; n])),
        k if k == n => Ok(Some(values)),
        k => Err(CliError::input(format!(
            "{at}: expected {n} values (one per joint) or 1 (for all), got {k}"
        ))),
    }
}

/// Every value `>= 0` (`strict`: `> 0`).
fn check_sign(values: &[f64], at: &str, strict: bool) -> Result<(), CliError> {
    for (i, v) in values.iter().enumerate() {
        if (strict && *v <= 0.0) || *v < 0.0 {
            let want = if strict { "> 0" } else { ">= 0" };
            return Err(CliError::input(format!(
                "{at}[{}]: must be {want}, got {v}",
                i + 1
            )));
        }
    }
    Ok(())
}

/// `NAME=VALUE` items of `--controller-set`.
fn controller_settings(items: &[String]) -> Result<Vec<(String, f64)>, CliError> {
    let mut out: Vec<(String, f64)> = Vec::new();
    for item in items {
        let Some((name, value)) = item.split_once('=') else {
            return Err(CliError::input(format!(
                "--controller-set `{item}`: expected name=value, e.g. --controller-set m2=1.2"
            )));
        };
        let name = name.trim().to_owned();
        let v = number(value, &format!("--controller-set {name}"))?;
        if out.iter().any(|(n, _)| *n == name) {
            return Err(CliError::input(format!(
                "--controller-set {name}: given twice"
            )));
        }
        out.push((name, v));
    }
    Ok(out)
}

/// Checks every setting and merges flags over the scenario.
pub(super) fn plan(a: &TrackArgs) -> Result<Plan, CliError> {
    let scen = settings::scenario(&a.scenario)?;
    let target = target(
        &a.model,
        a.tip.as_deref(),
        a.derive_at_runtime,
        a.strategy,
        &a.set,
        &scen,
    )?;
    let n = target.model.joints.len();
    // The controller's model: checked here, built with the arm.
    let mut controller_changes: Vec<(String, f64)> = Vec::new();
    let mut check = target.model.clone();
    for (name, l) in &scen.controller_set {
        check
            .set_parameter(name, l.value)
            .map_err(|e| CliError::input(format!("{}: {e}", l.at)))?;
        controller_changes.retain(|(x, _)| x != name);
        controller_changes.push((name.clone(), l.value));
    }
    for (name, v) in controller_settings(&a.controller_set)? {
        check
            .set_parameter(&name, v)
            .map_err(|e| CliError::input(format!("--controller-set {name}: {e}")))?;
        controller_changes.retain(|(x, _)| *x != name);
        controller_changes.push((name, v));
    }

    let law = match pick(a.controller.clone(), "--controller", &scen.controller) {
        Some((name, at)) => name
            .parse::<Law>()
            .map_err(|e| CliError::input(format!("{at}: {e}")))?,
        None => Law::ComputedTorque,
    };
    let profile = match pick(a.profile.clone(), "--profile", &scen.profile) {
        Some((name, at)) => name
            .parse::<Shape>()
            .map_err(|e| CliError::input(format!("{at}: {e}")))?,
        None => Shape::Quintic,
    };
    let move_time = positive(num(
        &a.move_time,
        "--move-time",
        &scen.move_time,
        DEFAULT_MOVE_TIME,
    )?)?;
    let defaults = default_move(&target.model);
    let (from_default, to_default) = (
        a.from.is_none() && scen.from.is_none(),
        a.to.is_none() && scen.to.is_none(),
    );
    let to = if to_default {
        defaults.to
    } else {
        joint_values(&a.to, "--to", &scen.to, n)?
    };
    let from = if from_default {
        defaults.from
    } else {
        joint_values(&a.from, "--from", &scen.from, n)?
    };
    let default_note = (!defaults.lecture && (from_default || to_default))
        .then(|| describe(&from, &to, from_default, to_default));
    let stops_flag = pick(a.limits.clone(), "--limits", &scen.limits);
    let stops = limits::mode(
        stops_flag.as_ref().map(|(v, at)| (v.as_str(), at.as_str())),
        &target.model,
    )?;
    let from = limits::initial_positions(&target.model, stops, from, !from_default, "--from")?;
    let via = if a.via.is_empty() {
        let mut out = Vec::new();
        for l in &scen.via {
            if l.value.len() != n {
                return Err(CliError::input(format!(
                    "{}: expected {n} values (one per joint), got {}",
                    l.at,
                    l.value.len()
                )));
            }
            out.push(l.value.clone());
        }
        out
    } else {
        a.via
            .iter()
            .map(|t| list(t, n, "--via"))
            .collect::<Result<Vec<_>, _>>()?
    };
    if stops == Mode::Stop {
        let points = std::iter::once(("--to", &to)).chain(via.iter().map(|v| ("--via", v)));
        for (what, point) in points {
            within_ranges(&target, point, what)?;
        }
    }
    let kp = per_joint(&a.kp, "--kp", &scen.kp, n, Some(DEFAULT_KP))?.unwrap_or_default();
    let kd = per_joint(&a.kd, "--kd", &scen.kd, n, Some(DEFAULT_KD))?.unwrap_or_default();
    check_sign(&kp, "--kp", false)?;
    check_sign(&kd, "--kd", false)?;
    let tau_max = per_joint(&a.tau_max, "--tau-max", &scen.tau_max, n, None)?;
    if let Some(t) = &tau_max {
        check_sign(t, "--tau-max", true)?;
    }
    let vmax = per_joint(&a.vmax, "--vmax", &None, n, None)?;
    let amax = per_joint(&a.amax, "--amax", &None, n, None)?;
    let limits = match (vmax, amax) {
        (None, None) => None,
        (Some(v), Some(acc)) => {
            if profile != Shape::Trapezoid {
                return Err(CliError::input(
                    "--vmax/--amax: only with --profile trapezoid",
                ));
            }
            if !via.is_empty() {
                return Err(CliError::input("--vmax/--amax: not with --via"));
            }
            check_sign(&v, "--vmax", true)?;
            check_sign(&acc, "--amax", true)?;
            Some((v, acc))
        }
        _ => {
            return Err(CliError::input(
                "--vmax and --amax: give both (a trapezoid needs both limits)",
            ));
        }
    };
    let integrator = settings::integrator(&a.integrator, &scen, IntegratorKind::Rk4)?;
    let dt = positive(num(&a.dt, "--dt", &scen.dt, DEFAULT_DT)?)?;
    let duration = positive(num(
        &a.duration,
        "--duration",
        &scen.duration,
        move_time + SETTLE,
    )?)?;
    let friction = settings::friction(&a.friction, &a.friction_scale, &scen, integrator)?;
    let every = settings::every(a.every, &scen, 40)?;
    let view = settings::view(&a.view)?;
    let out = settings::out_dir(&a.out, &super::write::files(!a.no_plots))?;
    let zero = SVector::<f64, 0>::zeros();
    let mut config = SimConfig::new(integrator, dt, duration, zero, zero);
    config.friction = friction;
    Ok(Plan {
        target,
        controller_changes,
        scenario: a.scenario.clone(),
        description: scen.description.clone(),
        from,
        to,
        default_note,
        via,
        move_time,
        profile,
        limits,
        stops,
        law,
        kp,
        kd,
        tau_max,
        config,
        every,
        view,
        out,
        plots: !a.no_plots,
    })
}

/// A point of the move within every joint's range (under joint stops the arm cannot reach
/// beyond; a desired path there would only push it into its stops).
fn within_ranges(target: &Target, point: &[f64], what: &str) -> Result<(), CliError> {
    let ranges = limits::ranges(&target.model);
    for ((q, (lo, hi)), j) in point.iter().zip(ranges).zip(&target.model.joints) {
        if *q < lo || *q > hi {
            return Err(CliError::input(format!(
                "{what}: joint {} at {q} is outside its range [{lo}, {hi}] (the joints stop at \
                 their limits: --limits report takes no stops)",
                j.name
            )));
        }
    }
    Ok(())
}

/// The settings typed by the joint count.
pub(super) struct Prepared<const N: usize> {
    pub(super) config: SimConfig<N>,
    pub(super) tracker: Tracker<N>,
    pub(super) limits: Option<SVector<f64, N>>,
}

/// Checks the configuration for `N` joints and builds the reference and the controller.
pub(super) fn prepare<const N: usize>(p: &Plan) -> Result<Prepared<N>, CliError> {
    // Joints beyond the model's (a padded run-time model) stay at 0 with no gain.
    let v = |x: &[f64]| SVector::<f64, N>::from_fn(|i, _| x.get(i).copied().unwrap_or(0.0));
    let (from, to) = (v(&p.from), v(&p.to));
    let bad =
        |e: robot_sim::control::profile::ProfileError| CliError::input(format!("profile: {e}"));
    let reference = if !p.via.is_empty() {
        let k = p.via.len() + 1;
        let times: Vec<f64> = (0..=k).map(|i| p.move_time * i as f64 / k as f64).collect();
        let mut points = vec![from];
        points.extend(p.via.iter().map(|x| v(x)));
        points.push(to);
        Profile::via_points(p.profile, &times, &points).map_err(bad)?
    } else if let Some((vmax, amax)) = &p.limits {
        // Padded joints do not move; any positive limit will do.
        let pos = |x: &[f64]| SVector::<f64, N>::from_fn(|i, _| x.get(i).copied().unwrap_or(1.0));
        Profile::trapezoid(from, to, 0.0, p.move_time, pos(vmax), pos(amax)).map_err(bad)?
    } else {
        Profile::point_to_point(p.profile, from, to, 0.0, p.move_time).map_err(bad)?
    };
    let mut config = p.config.with_initial_state(from, SVector::zeros());
    config.stops = limits::stops(&p.target.model, p.stops);
    config
        .validate()
        .map_err(|e| CliError::input(format!("invalid simulation settings: {e}")))?;
    let gains = Gains {
        kp: v(&p.kp),
        kd: v(&p.kd),
    };
    let limits = p
        .tau_max
        .as_ref()
        .map(|t| SVector::<f64, N>::from_fn(|i, _| t.get(i).copied().unwrap_or(f64::INFINITY)));
    Ok(Prepared {
        config,
        tracker: Tracker::new(p.law, gains, reference),
        limits,
    })
}

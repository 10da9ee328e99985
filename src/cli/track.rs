//! `robot-sim track`: move an arm along a joint-space trajectory under a controller, and
//! write how well it followed: the trajectory with the desired states and errors, plots of
//! tracking, error and torque, a GIF with the desired end-effector path beside the actual
//! one, and a summary.
//!
//! Model resolution, the compiled-in and run-time derived arms, progress, the rest of the
//! output conventions are `simulate`'s (shared from [`super::simulate`]); as there, every
//! setting is checked before anything runs or is written (exit code 2), and a run that
//! fails writes nothing (exit code 1).

use super::args::{CliError, list, number, settings};
use super::models::Builtin;
use super::scenario::{self, Located, Scenario};
use super::simulate::{
    COMPILED, DEFAULT_FRICTION_SCALE, MAX_FRAMES, MAX_TRACE, Progress, RUNTIME, Reporting,
    arm_points, deriving_spinner, fmt_vec, joint_values, num, param_array, pick, positive, reach,
    resolve_model, units, write_page,
};
use clap::Args;
use robot_sim::animate::{self, Animation, View};
use robot_sim::control::plots;
use robot_sim::control::profile::{Desired, Profile, Shape};
use robot_sim::control::{ClosedLoop, Gains, Law, Tracker, desired_series, tracking_stats};
use robot_sim::models::{Planar2R, Planar2RParams, Planar3R, Planar3RParams};
use robot_sim::nalgebra::SVector;
use robot_sim::runtime_model::{MAX_DOF, RuntimeModel};
use robot_sim::{Dynamics, FrictionModel, IntegratorKind, SimConfig, Trajectory, simulate};
use robot_symbolic::model::{JointKind, Model};
use serde_json::{Value, json};
use std::path::PathBuf;
use std::time::Instant;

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

const AFTER_HELP: &str = "\
Examples:
  robot-sim track                                     # lecture arm: hanging down -> horizontal
  robot-sim track --controller pd-gravity --kp 200 --kd 30
  robot-sim track --controller feedforward --controller-set m2=1.2   # model mismatch
  robot-sim track planar_2r --from -pi/2,0 --to 0.5,0.8 --profile trapezoid --move-time 1.5
  robot-sim track --via -0.8,0.9 --to 0,0 --move-time 3
  robot-sim track --scenario scenarios/track-mismatch.toml

Controllers (e = q_des - q):
  computed-torque  tau = M(q)(qdd_des + Kd e' + Kp e) + V + g + F   (Kp, Kd in 1/s^2, 1/s)
  pd-gravity       tau = Kp e + Kd e' + g(q)                        (Kp, Kd in N m/rad, N m s/rad)
  pd               tau = Kp e + Kd e'
  feedforward      tau = inverse dynamics of (q_des, qd_des, qdd_des), no feedback
The controller uses the model with --set and then --controller-set applied; the simulated
arm (the plant) only --set.

Outputs in --out: trajectory.csv (simulate's columns, then q_des1.., qd_des1.., e1..),
tracking.png, error.png, torque.png, arm.gif (green: the desired end-effector path) and
its last frame arm.png, arm.html (the run in 3-D, with the desired path),
summary.json (\"tracking\": rms_error, max_error, final_error, max_torque per joint).
Exit codes: 0 done, 2 bad input (nothing written), 1 the run failed (nothing written).";

/// Arguments of `track`.
#[derive(Args, Debug)]
#[command(after_help = AFTER_HELP)]
pub struct TrackArgs {
    /// Model: a built-in name (see `robot-sim models`) or a model file (TOML or URDF).
    /// Default: the scenario's model, else planar_2r.
    pub model: Option<String>,
    /// The chain's last link, where a URDF's tree branches (e.g. a gripper's fingers).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// Scenario file (TOML) holding the settings below; flags given too override it.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Target joint positions, comma-separated [default: 0 on every joint].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Start of the move; the arm starts there at rest [default: -pi/2 on joint 1, 0 on the
    /// others: the planar arms hanging down].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// An intermediate point (repeatable, in order); the move time is split evenly.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub via: Vec<String>,
    /// Duration of the move, s (from t = 0) [default: 2].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub move_time: Option<String>,
    /// Profile: quintic (default), cubic, trapezoid.
    #[arg(long, value_name = "NAME")]
    pub profile: Option<String>,
    /// trapezoid: velocity limits per joint (the move stretches to respect them).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub vmax: Option<String>,
    /// trapezoid: acceleration limits per joint.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub amax: Option<String>,
    /// Controller: computed-torque (default), pd-gravity, pd, feedforward.
    #[arg(long, value_name = "NAME")]
    pub controller: Option<String>,
    /// Proportional gains, one per joint or one for all [default: 100].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub kp: Option<String>,
    /// Derivative gains, one per joint or one for all [default: 20].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub kd: Option<String>,
    /// Torque limits (saturation), one per joint or one for all, N m [default: none].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub tau_max: Option<String>,
    /// A parameter of the controller's model only (repeatable), e.g. `--controller-set m2=1.2`.
    #[arg(
        long = "controller-set",
        value_name = "NAME=VALUE",
        allow_hyphen_values = true
    )]
    pub controller_set: Vec<String>,
    /// Override a model parameter of the arm and the controller (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Integrator: rk4 (default), rk45, semi-implicit, euler, lecture-euler.
    #[arg(long, value_name = "NAME")]
    pub integrator: Option<String>,
    /// Time step and sample interval, s [default: 0.001].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub dt: Option<String>,
    /// Simulated time, s [default: the move time + 1].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Friction law of the arm: exact (b qd + c sign(qd); the default, but stick-slip with
    /// rk45), stick-slip (a joint at rest sticks while the torque on it is within c) or
    /// smooth (c tanh(qd / scale)).
    #[arg(long, value_name = "LAW")]
    pub friction: Option<String>,
    /// Velocity scale of smooth friction [default: 0.01].
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub friction_scale: Option<String>,
    /// Output directory, created if missing.
    #[arg(long, value_name = "DIR", default_value = "out/track")]
    pub out: PathBuf,
    /// Write only trajectory.csv and summary.json.
    #[arg(long)]
    pub no_plots: bool,
    /// GIF: every N-th sample is a frame (raised to keep at most 600 frames) [default: 40].
    #[arg(long, value_name = "N")]
    pub every: Option<usize>,
    /// GIF: the view, xy, xz, yz or iso [default: a planar arm's plane, else iso].
    #[arg(long, value_name = "VIEW")]
    pub view: Option<String>,
    /// Derive the equations at run time even for a built-in model.
    #[arg(long)]
    pub derive_at_runtime: bool,
}

/// A validated run.
struct Plan {
    /// The simulated arm's model (parameters set).
    model: Model,
    /// The controller's model: `model` with `--controller-set` on top.
    controller_changes: Vec<(String, f64)>,
    model_file: String,
    compiled: Option<&'static Builtin>,
    scenario: Option<PathBuf>,
    description: Option<String>,
    from: Vec<f64>,
    to: Vec<f64>,
    via: Vec<Vec<f64>>,
    move_time: f64,
    profile: Shape,
    limits: Option<(Vec<f64>, Vec<f64>)>,
    law: Law,
    kp: Vec<f64>,
    kd: Vec<f64>,
    tau_max: Option<Vec<f64>>,
    integrator: IntegratorKind,
    dt: f64,
    duration: f64,
    friction: FrictionModel,
    every: usize,
    view: Option<View>,
    out: PathBuf,
    plots: bool,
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

fn plan(a: &TrackArgs) -> Result<Plan, CliError> {
    let scen = match &a.scenario {
        Some(p) => scenario::load(p)?,
        None => Scenario::default(),
    };
    let (mut model, model_file, compiled) = resolve_model(&a.model, a.tip.as_deref(), &scen)?;
    let compiled = compiled.filter(|_| !a.derive_at_runtime);
    let n = model.joints.len();
    if compiled.is_none() && n > MAX_DOF {
        return Err(CliError::input(format!(
            "{model_file}: {n} joints; models derived at run time may have 1 to {MAX_DOF} joints"
        )));
    }
    for (name, l) in &scen.set {
        model
            .set_parameter(name, l.value)
            .map_err(|e| CliError::input(format!("{}: {e}", l.at)))?;
    }
    let mut cli_set: Vec<(String, f64)> = settings(&a.set)?.into_iter().collect();
    cli_set.sort_by(|x, y| x.0.cmp(&y.0));
    for (name, v) in cli_set {
        model
            .set_parameter(&name, v)
            .map_err(|e| CliError::input(format!("--set {name}: {e}")))?;
    }
    // The controller's model: checked here, built with the arm.
    let mut controller_changes: Vec<(String, f64)> = Vec::new();
    let mut check = model.clone();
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
    let to = joint_values(&a.to, "--to", &scen.to, n)?;
    let mut hanging = vec![0.0; n];
    hanging[0] = -std::f64::consts::FRAC_PI_2;
    let from = match (&a.from, &scen.from) {
        (None, None) => hanging,
        _ => joint_values(&a.from, "--from", &scen.from, n)?,
    };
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
    let integrator = match pick(a.integrator.clone(), "--integrator", &scen.integrator) {
        Some((name, at)) => name
            .parse::<IntegratorKind>()
            .map_err(|e| CliError::input(format!("{at}: {e}")))?,
        None => IntegratorKind::Rk4,
    };
    let dt = positive(num(&a.dt, "--dt", &scen.dt, DEFAULT_DT)?)?;
    let duration = positive(num(
        &a.duration,
        "--duration",
        &scen.duration,
        move_time + SETTLE,
    )?)?;
    let scale = positive(num(
        &a.friction_scale,
        "--friction-scale",
        &scen.friction_scale,
        DEFAULT_FRICTION_SCALE,
    )?)?;
    let friction = match pick(a.friction.clone(), "--friction", &scen.friction) {
        // As in simulate: the exact law's jumps at qd = 0 stall rk45's step control.
        None if integrator == IntegratorKind::Rk45 => FrictionModel::StickSlip,
        None => FrictionModel::Exact,
        Some((law, _)) if law == "exact" => FrictionModel::Exact,
        Some((law, _)) if law == "smooth" => FrictionModel::Smooth {
            velocity_scale: scale,
        },
        Some((law, _)) if law == "stick-slip" => FrictionModel::StickSlip,
        Some((law, at)) => {
            return Err(CliError::input(format!(
                "{at}: unknown friction law `{law}`; valid: exact, stick-slip, smooth"
            )));
        }
    };
    let every = match pick(a.every, "--every", &scen.every) {
        Some((0, at)) => return Err(CliError::input(format!("{at}: must be at least 1"))),
        Some((k, _)) => k,
        None => 40,
    };
    let view = a
        .view
        .as_deref()
        .map(|v| v.parse::<View>())
        .transpose()
        .map_err(|e| CliError::input(format!("--view: {e}")))?;
    if a.out.exists() && !a.out.is_dir() {
        return Err(CliError::input(format!(
            "--out: `{}` exists and is not a directory",
            a.out.display()
        )));
    }
    Ok(Plan {
        model,
        controller_changes,
        model_file,
        compiled,
        scenario: a.scenario.clone(),
        description: scen.description.clone(),
        from,
        to,
        via,
        move_time,
        profile,
        limits,
        law,
        kp,
        kd,
        tau_max,
        integrator,
        dt,
        duration,
        friction,
        every,
        view,
        out: a.out.clone(),
        plots: !a.no_plots,
    })
}

/// The settings typed by the joint count.
struct Prepared<const N: usize> {
    config: SimConfig<N>,
    tracker: Tracker<N>,
    limits: Option<SVector<f64, N>>,
}

fn prepare<const N: usize>(p: &Plan) -> Result<Prepared<N>, CliError> {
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
    let mut config = SimConfig::new(p.integrator, p.dt, p.duration, from, SVector::zeros());
    config.friction = p.friction;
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

/// Runs `track`.
pub fn run(a: &TrackArgs) -> Result<(), CliError> {
    let p = plan(a)?;
    let n = p.model.joints.len();
    let derived = |e: robot_sim::runtime_model::RuntimeModelError| {
        CliError::input(format!("{}: {e}", p.model_file))
    };
    let mut controller_model = p.model.clone();
    for (name, v) in &p.controller_changes {
        controller_model
            .set_parameter(name, *v)
            .map_err(|e| CliError::input(format!("--controller-set {name}: {e}")))?;
    }
    macro_rules! runtime {
        ($($k:literal)*) => {
            match n {
                $(_ if n <= $k => {
                    let prep = prepare::<$k>(&p)?;
                    announce(&p, RUNTIME);
                    let t0 = Instant::now();
                    let spinner = deriving_spinner();
                    let arm = RuntimeModel::<$k>::padded(&p.model);
                    if let Some(s) = spinner {
                        s.finish_and_clear();
                    }
                    let arm = arm.map_err(derived)?;
                    say!(
                        "equations derived and compiled to tapes in {:.0} ms",
                        t0.elapsed().as_secs_f64() * 1e3
                    );
                    let mut ctl = arm.clone();
                    for (name, v) in &p.controller_changes {
                        ctl.set_parameter(name, *v).map_err(derived)?;
                    }
                    execute(&arm, &ctl, prep, &p, RUNTIME)
                })*
                _ => Err(CliError::input(format!("{}: {n} joints: at most {MAX_DOF} supported", p.model_file))),
            }
        };
    }
    match p.compiled.map(|b| b.name) {
        Some(Planar2R::NAME) => {
            let prep = prepare::<2>(&p)?;
            let plant = Planar2RParams::from_array(param_array(Planar2RParams::NAMES, &p.model)?);
            let ctl =
                Planar2RParams::from_array(param_array(Planar2RParams::NAMES, &controller_model)?);
            announce(&p, COMPILED);
            execute(
                &Planar2R::new(plant),
                &Planar2R::new(ctl),
                prep,
                &p,
                COMPILED,
            )
        }
        Some(Planar3R::NAME) => {
            let prep = prepare::<3>(&p)?;
            let plant = Planar3RParams::from_array(param_array(Planar3RParams::NAMES, &p.model)?);
            let ctl =
                Planar3RParams::from_array(param_array(Planar3RParams::NAMES, &controller_model)?);
            announce(&p, COMPILED);
            execute(
                &Planar3R::new(plant),
                &Planar3R::new(ctl),
                prep,
                &p,
                COMPILED,
            )
        }
        _ => runtime!(1 2 3 4 5 6 7 8 16 32),
    }
}

fn announce(p: &Plan, path: &str) {
    say!("model: {} ({path}), {}", p.model.name, p.model_file);
    if let Some(d) = &p.description {
        say!("scenario: {d}");
    }
    let mismatch = if p.controller_changes.is_empty() {
        "exact model".to_owned()
    } else {
        let items: Vec<String> = p
            .controller_changes
            .iter()
            .map(|(n, v)| format!("{n} = {v}"))
            .collect();
        format!("controller's model: {}", items.join(", "))
    };
    say!(
        "move: {} over {} s ({}), controller {} ({mismatch})",
        if p.via.is_empty() {
            "point to point".to_owned()
        } else {
            format!("{} via points", p.via.len())
        },
        p.move_time,
        p.profile.name(),
        p.law
    );
}

/// A factor and unit for plotting errors: `1e-k unit` when the largest is below 1e-3.
fn error_unit(series: &[Vec<f64>], unit: &str) -> (f64, String) {
    let m = series
        .iter()
        .flatten()
        .map(|x| x.abs())
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    if m == 0.0 || m >= 1e-3 {
        return (1.0, unit.to_owned());
    }
    let k = (m.log10().floor() / 3.0).floor() as i32 * 3;
    (10f64.powi(-k), format!("1e{k} {unit}"))
}

/// Legend names: θ1.. for revolute joints, d1.. for prismatic ones, unless named.
fn labels(model: &Model) -> Vec<String> {
    model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let default = format!("q{}", i + 1);
            match j.kind {
                JointKind::Revolute if j.name == default => format!("θ{}", i + 1),
                JointKind::Prismatic if j.name == default => format!("d{}", i + 1),
                _ => j.name.clone(),
            }
        })
        .collect()
}

fn execute<const N: usize, D: Dynamics<N> + Clone>(
    arm: &D,
    controller_model: &D,
    prep: Prepared<N>,
    p: &Plan,
    path: &str,
) -> Result<(), CliError> {
    let name = p.model.name.clone();
    let mut closed = ClosedLoop::new(&prep.tracker, controller_model);
    if let Some(l) = prep.limits {
        closed = closed.with_limits(l);
    }
    let progress = Progress::new(p.duration);
    let started = Instant::now();
    let input = Reporting {
        inner: &closed,
        progress: &progress,
    };
    let result = simulate(arm, &input, &prep.config);
    let elapsed = started.elapsed();
    progress.done();
    let traj: Trajectory<N> = match result {
        Ok(t) => t,
        Err(e) => {
            let kept = match e.trajectory() {
                Some(t) => format!("; {} samples computed before the failure", t.len()),
                None => String::new(),
            };
            return Err(CliError::run_failed(format!(
                "{e}{kept}; nothing written to `{}`",
                p.out.display()
            )));
        }
    };
    let reference = &prep.tracker.reference;
    let dof = traj.dof();
    let des: Vec<Desired<N>> = desired_series(&traj, reference);
    let stats = tracking_stats(&traj, reference);
    let Some(last) = traj.last().copied() else {
        return Err(CliError::input("the run produced no samples"));
    };
    let (qu, _) = units(&p.model);

    // Columns: q_des1..N, qd_des1..N, e1..N.
    let mut names = Vec::new();
    let mut columns: Vec<Vec<f64>> = Vec::new();
    for prefix in ["q_des", "qd_des", "e"] {
        for i in 0..dof {
            names.push(format!("{prefix}{}", i + 1));
            columns.push(
                des.iter()
                    .zip(traj.samples())
                    .map(|(d, s)| match prefix {
                        "q_des" => d.q[i],
                        "qd_des" => d.qd[i],
                        _ => d.q[i] - s.q[i],
                    })
                    .collect(),
            );
        }
    }
    // Outputs go to a staging folder, swapped in whole at the end (simulate's staging).
    let stage = super::staging::Staging::new(&p.out)?;
    let out = stage.path();
    let mut written = Vec::new();
    let csv = out.join("trajectory.csv");
    traj.write_csv_with_columns(&csv, &names, &columns)
        .map_err(|e| stage.failed("trajectory.csv", e))?;
    written.push("trajectory.csv".to_owned());
    let mut gif_info = Value::Null;
    let mut html_info = Value::Null;
    if p.plots {
        let times = traj.times();
        let labels = labels(&p.model);
        let sub = format!("{}, {}, dt = {} s", p.law, p.profile.name(), p.dt);
        progress.writing("tracking.png");
        let actual: Vec<Vec<f64>> = (0..dof).map(|i| traj.joint_series(i)).collect();
        plots::tracking_plot(
            &out.join("tracking.png"),
            &format!("{name}: desired and actual ({sub})"),
            &times,
            &labels,
            &columns[..dof],
            &actual,
            qu,
        )
        .map_err(|e| stage.failed("tracking.png", e))?;
        written.push("tracking.png".to_owned());
        progress.writing("error.png");
        // Tiny errors (computed torque with the exact model) in a readable unit.
        let (scale, unit) = error_unit(&columns[2 * dof..], qu);
        let scaled: Vec<Vec<f64>> = columns[2 * dof..]
            .iter()
            .map(|c| c.iter().map(|x| x * scale).collect())
            .collect();
        let elabels: Vec<String> = labels.iter().map(|l| format!("e ({l})")).collect();
        plots::per_joint_plot(
            &out.join("error.png"),
            &format!("{name}: tracking error q_des - q ({sub})"),
            &format!("error [{unit}]"),
            &times,
            &elabels,
            &scaled,
        )
        .map_err(|e| stage.failed("error.png", e))?;
        written.push("error.png".to_owned());
        progress.writing("torque.png");
        let torques: Vec<Vec<f64>> = (0..dof).map(|i| traj.torque_series(i)).collect();
        let tlabels: Vec<String> = (1..=dof).map(|i| format!("τ{i}")).collect();
        plots::per_joint_plot(
            &out.join("torque.png"),
            &format!("{name}: joint torques ({sub})"),
            "torque [N m | N]",
            &times,
            &tlabels,
            &torques,
        )
        .map_err(|e| stage.failed("torque.png", e))?;
        written.push("torque.png".to_owned());

        progress.writing("arm.gif");
        let stride = traj.len().div_ceil(MAX_TRACE).max(1);
        let points = arm_points(arm, &traj, stride);
        let view = p.view.unwrap_or_else(|| View::default_for(&points));
        let frames = animate::project_view(&points, view);
        let desired_ee: Vec<[f64; 2]> = des
            .iter()
            .step_by(stride)
            .map(|d| {
                let e = arm.end_effector_position(&d.q);
                view.project([e.x, e.y, e.z])
            })
            .collect();
        let gif_times: Vec<f64> = times.iter().step_by(stride).copied().collect();
        let every = p
            .every
            .div_ceil(stride)
            .max(frames.len().div_ceil(MAX_FRAMES));
        let title = format!("{name}: {} ({})", p.law, p.profile.name());
        let mut anim = Animation::new(&title, &frames, &gif_times, reach(&frames));
        anim.every = every;
        anim.axis_labels = view.axis_labels();
        anim.desired = Some(&desired_ee);
        let gif = out.join("arm.gif");
        let g = animate::write_gif(&gif, &anim).map_err(|e| stage.failed("arm.gif", e))?;
        // The last frame as a still: the whole desired path and actual trace.
        animate::write_frame_png(&out.join("arm.png"), &anim, frames.len() - 1)
            .map_err(|e| stage.failed("arm.png", e))?;
        gif_info = json!({
            "frames": g.frames, "every": every * stride, "width": g.width, "height": g.height,
            "bytes": g.bytes, "view": view.name(),
        });
        written.push(format!(
            "arm.gif ({} frames, {:.2} MB)",
            g.frames,
            g.bytes as f64 / 1e6
        ));
        written.push("arm.png".to_owned());

        progress.writing("arm.html");
        let desired_at = |t: f64| {
            let e = arm.end_effector_position(&reference.at(t).q);
            [e.x, e.y, e.z]
        };
        let page = write_page(arm, &traj, &p.model, out, (&title, &sub), Some(&desired_at))?;
        html_info = json!({ "frames": page.frames, "every": page.every, "bytes": page.bytes });
        written.push(format!(
            "arm.html ({} frames, {:.2} MB)",
            page.frames,
            page.bytes as f64 / 1e6
        ));
        progress.clear();
    }
    let params = |m: &Model| -> serde_json::Map<String, Value> {
        m.parameters
            .iter()
            .map(|x| (x.name.clone(), json!(x.value)))
            .collect()
    };
    let mut ctl_model = p.model.clone();
    for (n, v) in &p.controller_changes {
        let _ = ctl_model.set_parameter(n, *v);
    }
    let summary = json!({
        "model": name,
        "model_file": p.model_file,
        "dynamics": path,
        "scenario": p.scenario.as_ref().map(|s| s.display().to_string()),
        "description": p.description,
        "joints": p.model.joints.iter().map(|j| &j.name).collect::<Vec<_>>(),
        "parameters": params(&p.model),
        "controller": {
            "law": p.law.name(),
            "kp": p.law.has_feedback().then_some(&p.kp),
            "kd": p.law.has_feedback().then_some(&p.kd),
            "tau_max": p.tau_max,
            "model_changes": p.controller_changes.iter().map(|(n, v)| (n.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
            "parameters": params(&ctl_model),
        },
        "profile": {
            "shape": p.profile.name(),
            "from": p.from,
            "to": p.to,
            "via": p.via,
            "move_time": p.move_time,
            "end_time": reference.end_time(),
            "limits": p.limits.as_ref().map(|(v, a)| json!({ "vmax": v, "amax": a })),
        },
        "integrator": p.integrator.name(),
        "friction": match p.friction {
            FrictionModel::Exact => json!("exact"),
            FrictionModel::Smooth { velocity_scale } => json!({ "smooth": velocity_scale }),
            FrictionModel::StickSlip => json!("stick-slip"),
        },
        "dt": p.dt,
        "duration": p.duration,
        "samples": traj.len(),
        "final": { "t": last.t, "q": &last.q.as_slice()[..dof], "qd": &last.qd.as_slice()[..dof] },
        "tracking": {
            "rms_error": stats.rms_error,
            "max_error": stats.max_error,
            "final_error": stats.final_error,
            "max_torque": stats.max_torque,
        },
        "gif": gif_info,
        "html": html_info,
        "outputs": written.iter().map(|w| w.split(' ').next().unwrap_or(w)).chain(["summary.json"]).collect::<Vec<_>>(),
    });
    let spath = out.join("summary.json");
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| CliError::output(e.to_string()))? + "\n";
    let fail = |e| stage.failed("summary.json", e);
    robot_sim::atomic::write_atomically(
        &spath,
        |w| std::io::Write::write_all(w, text.as_bytes()).map_err(fail),
        fail,
    )?;
    written.push("summary.json".to_owned());
    stage.commit()?;

    say!(
        "run: {}, dt = {} s, {} s: {} samples in {:.1} ms",
        p.integrator,
        p.dt,
        p.duration,
        traj.len(),
        elapsed.as_secs_f64() * 1e3
    );
    let v = |x: &[f64]| SVector::<f64, N>::from_fn(|i, _| x.get(i).copied().unwrap_or(0.0));
    say!(
        "final state at t = {:.3} s: q = {} {qu} (target {})",
        last.t,
        fmt_vec(&last.q, dof),
        fmt_vec(&v(&p.to), dof)
    );
    let e = |x: &[f64]| {
        let items: Vec<String> = x.iter().map(|v| format!("{v:.3e}")).collect();
        format!("[{}]", items.join(", "))
    };
    say!(
        "tracking error: rms {} {qu}, max {} {qu}, final {} {qu}",
        e(&stats.rms_error),
        e(&stats.max_error),
        e(&stats.final_error)
    );
    say!("max |torque|: {}", fmt_vec(&v(&stats.max_torque), dof));
    say!("wrote to {}/: {}", p.out.display(), written.join(", "));
    Ok(())
}

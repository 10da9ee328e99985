//! `robot-sim simulate`: run a model, write the trajectory, plots, animation and summary.
//!
//! Every setting is validated before anything runs or is written: bad input is a one-line
//! error naming the flag or the scenario file's line and column (exit code 2), and `--out`
//! is not even created. A run that fails while running (blow-up, forward dynamics without
//! an answer, a torque expression failing at some t, rk45 giving up) writes nothing
//! either: its error, with the time and step, goes to stderr and the exit code is 1.
//!
//! Built-in models (the files compiled in, recognised by name or by identical text) run on
//! the generated code; any other model file is derived when the command runs and evaluated
//! through tapes ([`robot_sim::runtime_model`]). Both give the same trajectory.

use super::args::{CliError, list, number, settings};
use super::models::Builtin;
use super::scenario::{self, Located, Scenario};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use robot_sim::animate::{self, Animation, View};
use robot_sim::html;
use robot_sim::models::{Planar2R, Planar2RParams, Planar3R, Planar3RParams};
use robot_sim::nalgebra::SVector;
use robot_sim::runtime_model::{MAX_DOF, RuntimeModel};
use robot_sim::{
    Dynamics, ExprTorque, FrictionModel, IntegratorKind, SimConfig, TorqueInput, Trajectory, plot,
    simulate,
};
use robot_symbolic::model::{DhConvention, JointKind, Model, PExpr, Placement};
use serde_json::{Value, json};
use std::cell::{Cell, RefCell};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Default simulated time, s (the lecture's later runs).
const DEFAULT_DURATION: f64 = 12.0;
/// Default step, s (the script's).
const DEFAULT_DT: f64 = 0.01;
/// Default band (rad or m) around the final position the arm must stay in to be at rest.
const DEFAULT_REST_TOL: f64 = 5e-3;
/// How long the arm must stay in that band, up to the end, to count as at rest (a slow
/// creep, like the lecture's step on joint 1 at about 0.01 rad/s, leaves it sooner).
const REST_SPAN: f64 = 1.0;
/// Default smooth-friction velocity scale, rad/s or m/s.
pub(super) const DEFAULT_FRICTION_SCALE: f64 = 1e-2;
/// The GIF's frame stride is raised so that it has at most this many frames (a few MB).
pub(super) const MAX_FRAMES: usize = 600;
/// Longest end-effector trace (in samples) the animation draws at full resolution.
pub(super) const MAX_TRACE: usize = 12_000;
/// Runs shorter than this show no progress bar.
const PROGRESS_DELAY: Duration = Duration::from_secs(1);

const AFTER_HELP: &str = "\
Examples:
  robot-sim simulate                                  # the lecture's arm falling, into out/
  robot-sim simulate --scenario scenarios/sine-joint2.toml --out out/sine
  robot-sim simulate planar_2r --integrator rk4 --set c1=0 --set c2=0 --q0 -0.5,1.2
  robot-sim simulate my_arm.toml --tau 0 --tau \"0.5*sin(t)\" --duration 5 --no-plots

Outputs in --out: trajectory.csv, joints.png, energy.png, arm.gif, arm.html (the arm in 3D,
interactive; arm.html#t=2.5 opens it at t = 2.5 s), summary.json.
Exit codes: 0 done, 2 bad input (nothing written), 1 the run failed (nothing written).";

/// Arguments of `simulate`.
#[derive(Args, Debug)]
#[command(after_help = AFTER_HELP)]
pub struct SimulateArgs {
    /// Model: a built-in name (see `robot-sim models`) or a model file (TOML or URDF). Default: the
    /// scenario's model, else planar_2r.
    pub model: Option<String>,
    /// The chain's last link, where a URDF's tree branches (e.g. a gripper's fingers).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// Scenario file (TOML) holding the settings below; flags given too override it.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Integrator: lecture-euler (the script's, default), euler, semi-implicit, rk4, rk45.
    #[arg(long, value_name = "NAME")]
    pub integrator: Option<String>,
    /// Time step (fixed-step schemes) and sample interval, s [default: 0.01].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub dt: Option<String>,
    /// Simulated time, s [default: 12].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Torque of one joint, one flag per joint in joint order: an expression of t, q1..,
    /// qd1.. and the model's gravity torques g1.. (sin, cos, exp, abs, min, ...), e.g.
    /// `--tau 0 --tau "0.5*sin(t)"`, or `--tau g1 --tau g2` to hold the arm up [default: 0].
    #[arg(long, value_name = "EXPR", allow_hyphen_values = true)]
    pub tau: Vec<String>,
    /// Initial joint positions, comma-separated, rad or m (e.g. `--q0 -0.5,1.2`)
    /// [default: 0].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub q0: Option<String>,
    /// Initial joint velocities, comma-separated [default: 0].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub qd0: Option<String>,
    /// Override a model parameter (repeatable), e.g. `--set g=0 --set m2=1.5`.
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Output directory, created if missing.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Write only trajectory.csv and summary.json.
    #[arg(long)]
    pub no_plots: bool,
    /// Friction law: exact (the model's b qd + c sign(qd); the default but for rk45),
    /// stick-slip (the same while sliding; a joint at rest sticks while the torque on it is
    /// within c: no chattering, no creep; any integrator; rk45's default) or smooth
    /// (b qd + c tanh(qd / scale)).
    #[arg(long, value_name = "LAW")]
    pub friction: Option<String>,
    /// Velocity scale of smooth friction [default: 0.01].
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub friction_scale: Option<String>,
    /// rk45 relative tolerance [default: 1e-6].
    #[arg(long, allow_hyphen_values = true)]
    pub rtol: Option<String>,
    /// rk45 absolute tolerance [default: 1e-9].
    #[arg(long, allow_hyphen_values = true)]
    pub atol: Option<String>,
    /// rk45: most steps (accepted and rejected) before giving up [default: 1000000].
    #[arg(long, value_name = "N")]
    pub max_steps: Option<usize>,
    /// trajectory.csv: every N-th sample only (and the last) [default: 1].
    #[arg(long, value_name = "N")]
    pub output_every: Option<usize>,
    /// GIF: every N-th sample is a frame (raised to keep at most 600 frames) [default: 10].
    #[arg(long, value_name = "N")]
    pub every: Option<usize>,
    /// At rest means: every joint within this of its final position (rad or m) for the last
    /// second or more [default: 5e-3].
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub rest_tol: Option<String>,
    /// Derive the equations at run time even for a built-in model (to compare the paths).
    #[arg(long)]
    pub derive_at_runtime: bool,
    /// GIF: the view, xy, xz, yz (a coordinate plane) or iso (isometric) [default: a
    /// planar arm's plane, iso for a spatial arm].
    #[arg(long, value_name = "VIEW")]
    pub view: Option<String>,
}

/// A validated run: everything needed, nothing done yet.
struct Plan {
    /// The model, parameters overridden.
    model: Model,
    /// Where the model came from (a built-in's file, or the path given).
    model_file: String,
    /// The compiled-in model to use, or `None` to derive at run time.
    compiled: Option<&'static Builtin>,
    scenario: Option<PathBuf>,
    description: Option<String>,
    integrator: IntegratorKind,
    dt: f64,
    duration: f64,
    q0: Vec<f64>,
    qd0: Vec<f64>,
    /// Where the torques were given (for errors of their parsing).
    tau_at: String,
    tau: Vec<String>,
    friction: FrictionModel,
    rtol: f64,
    atol: f64,
    max_steps: usize,
    /// trajectory.csv keeps every this many samples.
    output_every: usize,
    every: usize,
    rest_tol: f64,
    out: PathBuf,
    plots: bool,
    /// The GIF's view, if asked for.
    view: Option<View>,
}

/// A flag's value if given, else the scenario's, with the place to name in errors.
pub(super) fn pick<T: Clone>(
    flag: Option<T>,
    name: &str,
    scen: &Option<Located<T>>,
) -> Option<(T, String)> {
    match (flag, scen) {
        (Some(v), _) => Some((v, name.to_owned())),
        (None, Some(l)) => Some((l.value.clone(), l.at.clone())),
        (None, None) => None,
    }
}

/// A number from a flag (parsed here) or the scenario (parsed there), else the default.
pub(super) fn num(
    flag: &Option<String>,
    name: &str,
    scen: &Option<Located<f64>>,
    default: f64,
) -> Result<(f64, String), CliError> {
    match flag {
        Some(text) => Ok((number(text, name)?, name.to_owned())),
        None => Ok(scen
            .as_ref()
            .map_or((default, name.to_owned()), |l| (l.value, l.at.clone()))),
    }
}

pub(super) fn positive(v: (f64, String)) -> Result<f64, CliError> {
    if v.0 > 0.0 {
        Ok(v.0)
    } else {
        Err(CliError::input(format!(
            "{}: must be > 0, got {}",
            v.1, v.0
        )))
    }
}

/// Joint values from a flag (`a,b,c`) or the scenario (an array), exactly `n` of them.
pub(super) fn joint_values(
    flag: &Option<String>,
    name: &str,
    scen: &Option<Located<Vec<f64>>>,
    n: usize,
) -> Result<Vec<f64>, CliError> {
    match (flag, scen) {
        (Some(text), _) => list(text, n, name),
        (None, Some(l)) if l.value.len() != n => Err(CliError::input(format!(
            "{}: expected {n} values (one per joint), got {}",
            l.at,
            l.value.len()
        ))),
        (None, Some(l)) => Ok(l.value.clone()),
        (None, None) => Ok(vec![0.0; n]),
    }
}

/// Finds the model: a built-in name, else a file (relative to the scenario's directory
/// when the scenario names it).
pub(super) fn resolve_model(
    model: &Option<String>,
    tip: Option<&str>,
    scen: &Scenario,
) -> Result<(Model, String, Option<&'static Builtin>), CliError> {
    let (spec, at, base) = match (model, &scen.model) {
        (Some(m), _) => (m.clone(), "MODEL".to_owned(), None),
        (None, Some(l)) => (l.value.clone(), l.at.clone(), Some(scen.dir())),
        (None, None) => (Planar2R::NAME.to_owned(), "MODEL".to_owned(), None),
    };
    let path = match base {
        Some(dir) if Path::new(&spec).is_relative() => dir.join(&spec),
        _ => PathBuf::from(&spec),
    };
    let shown = path.display().to_string();
    // A built-in name, unless a file of that name exists (then the file, with a note).
    if let Some(b) = Builtin::by_name(&spec) {
        if !path.exists() {
            return Ok((b.model()?, b.file.to_owned(), Some(b)));
        }
        eprintln!(
            "note: `{shown}` is a file here: using it, not the built-in model {} ({})",
            b.name, b.file
        );
    }
    if !path.exists() {
        return Err(CliError::input(format!(
            "{at}: model `{spec}` is neither a built-in model ({}) nor a file (`{shown}` not found)",
            Builtin::names()
        )));
    }
    if let Some(why) = super::not_a_model_file(&path) {
        return Err(CliError::input(format!("{at}: {why}")));
    }
    let text = std::fs::read(&path)
        .map_err(|e| CliError::input(format!("{at}: cannot read model file `{shown}`: {e}")))?;
    let loaded = Model::load_with(&path, tip)
        .map_err(|e| CliError::input(e.to_string().trim_end().to_string()))?;
    for w in &loaded.warnings {
        eprintln!("{}", w.report());
    }
    let text = String::from_utf8_lossy(&text);
    Ok((loaded.model, shown, Builtin::by_source(&text)))
}

/// Checks every setting and merges flags over the scenario.
fn plan(a: &SimulateArgs) -> Result<Plan, CliError> {
    let scen = match &a.scenario {
        Some(p) => scenario::load(p)?,
        None => Scenario::default(),
    };
    if let Some(at) = scen.track_setting() {
        return Err(CliError::input(format!(
            "{at}: a setting of `robot-sim track`, not of simulate; run `robot-sim track \
             --scenario {}`",
            scen.path.display()
        )));
    }
    let (mut model, model_file, compiled) = resolve_model(&a.model, a.tip.as_deref(), &scen)?;
    let compiled = compiled.filter(|_| !a.derive_at_runtime);
    let n = model.joints.len();
    if compiled.is_none() && n > MAX_DOF {
        return Err(CliError::input(format!(
            "{model_file}: {n} joints; models derived at run time may have 1 to {MAX_DOF} joints"
        )));
    }
    // Parameters: the scenario's, then --set on top.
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
    if let Some(e) = model.value_errors().first() {
        return Err(CliError::input(format!(
            "{model_file}: with these parameters, {e}"
        )));
    }
    let integrator = match pick(a.integrator.clone(), "--integrator", &scen.integrator) {
        Some((name, at)) => name
            .parse::<IntegratorKind>()
            .map_err(|e| CliError::input(format!("{at}: {e}")))?,
        None => IntegratorKind::LectureEuler,
    };
    let dt = positive(num(&a.dt, "--dt", &scen.dt, DEFAULT_DT)?)?;
    let duration = positive(num(
        &a.duration,
        "--duration",
        &scen.duration,
        DEFAULT_DURATION,
    )?)?;
    let q0 = joint_values(&a.q0, "--q0", &scen.q0, n)?;
    let qd0 = joint_values(&a.qd0, "--qd0", &scen.qd0, n)?;
    let (tau, tau_at) = if !a.tau.is_empty() {
        (a.tau.clone(), "--tau".to_owned())
    } else if let Some(l) = &scen.tau {
        (l.value.clone(), l.at.clone())
    } else {
        (vec!["0".to_owned(); n], "--tau".to_owned())
    };
    if tau.len() != n {
        let how = if tau_at == "--tau" {
            " (one --tau per joint)"
        } else {
            " (one per joint)"
        };
        return Err(CliError::input(format!(
            "{tau_at}: expected {n} torque expressions{how}, got {}",
            tau.len()
        )));
    }
    let scale = positive(num(
        &a.friction_scale,
        "--friction-scale",
        &scen.friction_scale,
        DEFAULT_FRICTION_SCALE,
    )?)?;
    let friction = match pick(a.friction.clone(), "--friction", &scen.friction) {
        // The exact law's jump at qd = 0 collapses an adaptive step size where a joint
        // sticks; rk45 defaults to the stick-slip law (the fixed-step schemes, the
        // lecture's among them, keep the exact law).
        None if integrator.is_adaptive() => FrictionModel::StickSlip,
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
    // Flags that would be silently ignored are mistakes.
    if a.friction_scale.is_some() && !matches!(friction, FrictionModel::Smooth { .. }) {
        return Err(CliError::input(
            "--friction-scale: applies only to --friction smooth",
        ));
    }
    if !integrator.is_adaptive() {
        for (given, flag) in [
            (a.rtol.is_some(), "--rtol"),
            (a.atol.is_some(), "--atol"),
            (a.max_steps.is_some(), "--max-steps"),
        ] {
            if given {
                return Err(CliError::input(format!(
                    "{flag}: applies only to the adaptive integrator (--integrator rk45), not {integrator}"
                )));
            }
        }
    }
    let rtol = positive(num(&a.rtol, "--rtol", &scen.rtol, 1e-6)?)?;
    let atol = positive(num(&a.atol, "--atol", &scen.atol, 1e-9)?)?;
    let output_every = match a.output_every {
        Some(0) => return Err(CliError::input("--output-every: must be at least 1")),
        Some(k) => k,
        None => 1,
    };
    let max_steps = match a.max_steps {
        Some(0) => return Err(CliError::input("--max-steps: must be at least 1")),
        Some(k) => k,
        None => SimConfig::<1>::default().max_steps,
    };
    let every = match pick(a.every, "--every", &scen.every) {
        Some((0, at)) => return Err(CliError::input(format!("{at}: must be at least 1"))),
        Some((k, _)) => k,
        None => animate::DEFAULT_EVERY,
    };
    let rest_tol = positive(num(
        &a.rest_tol,
        "--rest-tol",
        &scen.rest_tol,
        DEFAULT_REST_TOL,
    )?)?;
    if a.out.exists() && !a.out.is_dir() {
        return Err(CliError::input(format!(
            "--out: `{}` exists and is not a directory",
            a.out.display()
        )));
    }
    Ok(Plan {
        model,
        model_file,
        compiled,
        scenario: a.scenario.clone(),
        description: scen.description.clone(),
        integrator,
        dt,
        duration,
        q0,
        qd0,
        tau_at,
        tau,
        friction,
        rtol,
        atol,
        max_steps,
        output_every,
        every,
        rest_tol,
        out: a.out.clone(),
        plots: !a.no_plots,
        view: gif_view(a)?,
    })
}

/// The torque input: constants need no expression evaluation per step.
enum Torque<const N: usize> {
    Constant(SVector<f64, N>),
    Expr(Box<ExprTorque<N>>),
}

/// The torque input with the arm at hand, for the gravity terms `g1..gN` of expressions.
struct WithArm<'a, const N: usize, D> {
    torque: &'a Torque<N>,
    arm: &'a D,
}

impl<const N: usize, D: Dynamics<N>> TorqueInput<N> for WithArm<'_, N, D> {
    #[inline]
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, robot_sim::input::InputError> {
        match self.torque {
            Torque::Constant(c) => Ok(*c),
            Torque::Expr(e) => e.with_arm(self.arm).torque(t, q, qd),
        }
    }
}

/// The settings typed by the joint count: configuration checked, torques parsed.
struct Prepared<const N: usize> {
    config: SimConfig<N>,
    input: Torque<N>,
}

fn prepare<const N: usize>(p: &Plan) -> Result<Prepared<N>, CliError> {
    // Joints beyond the model's (a padded run-time model) start and stay at rest.
    let v = |x: &[f64]| SVector::<f64, N>::from_fn(|i, _| x.get(i).copied().unwrap_or(0.0));
    let mut config = SimConfig::new(p.integrator, p.dt, p.duration, v(&p.q0), v(&p.qd0));
    config.friction = p.friction;
    config.rtol = p.rtol;
    config.atol = p.atol;
    config.max_steps = p.max_steps;
    config
        .validate()
        .map_err(|e| CliError::input(format!("invalid simulation settings: {e}")))?;
    // Parsing checks every expression (syntax, variables, evaluation at t = 0).
    let mut tau = p.tau.clone();
    tau.resize(N, "0".to_owned());
    let expr =
        ExprTorque::<N>::parse(&tau).map_err(|e| CliError::input(format!("{}: {e}", p.tau_at)))?;
    let constants: Option<Vec<f64>> = tau.iter().map(|t| t.trim().parse::<f64>().ok()).collect();
    let input = match constants {
        Some(c) if c.iter().all(|x| x.is_finite()) => Torque::Constant(v(&c)),
        _ => Torque::Expr(Box::new(expr)),
    };
    Ok(Prepared { config, input })
}

/// Parameter values in a generated params struct's field order.
pub(super) fn param_array<const P: usize>(
    names: [&str; P],
    model: &Model,
) -> Result<[f64; P], CliError> {
    let mut out = [0.0; P];
    for (o, name) in out.iter_mut().zip(names) {
        *o = model
            .parameter(name)
            .ok_or_else(|| CliError::input(format!("built-in model lacks parameter `{name}`")))?
            .value;
    }
    Ok(out)
}

/// How the dynamics are evaluated, as printed and in summary.json.
pub(super) const COMPILED: &str = "compiled in";
pub(super) const RUNTIME: &str = "derived at run time";

/// The first lines of output, before any (possibly long) derivation.
fn announce(p: &Plan, path: &str) {
    say!("model: {} ({path}), {}", p.model.name, p.model_file);
    if let Some(d) = &p.description {
        say!("scenario: {d}");
    }
}

/// A spinner while the equations are derived (large arms take seconds), on a terminal.
pub(super) fn deriving_spinner() -> Option<ProgressBar> {
    std::io::stdout().is_terminal().then(|| {
        let s = ProgressBar::new_spinner();
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
            s.set_style(style);
        }
        s.set_message("deriving the equations of motion");
        s.enable_steady_tick(Duration::from_millis(100));
        s
    })
}

/// Runs `simulate`.
pub fn run(a: &SimulateArgs) -> Result<(), CliError> {
    let p = plan(a)?;
    let n = p.model.joints.len();
    let derived = |e: robot_sim::runtime_model::RuntimeModelError| {
        CliError::input(format!("{}: {e}", p.model_file))
    };
    macro_rules! runtime {
        ($($k:literal)*) => {
            // Exact sizes up to 8; larger arms run padded into a size class, so that the
            // pipeline is built once per class, not once per joint count.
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
                    execute(&arm, prep, &p, RUNTIME)
                })*
                _ => Err(CliError::input(format!("{}: {n} joints: at most {MAX_DOF} supported", p.model_file))),
            }
        };
    }
    match p.compiled.map(|b| b.name) {
        Some(Planar2R::NAME) => {
            let prep = prepare::<2>(&p)?;
            let params = Planar2RParams::from_array(param_array(Planar2RParams::NAMES, &p.model)?);
            announce(&p, COMPILED);
            execute(&Planar2R::new(params), prep, &p, COMPILED)
        }
        Some(Planar3R::NAME) => {
            let prep = prepare::<3>(&p)?;
            let params = Planar3RParams::from_array(param_array(Planar3RParams::NAMES, &p.model)?);
            announce(&p, COMPILED);
            execute(&Planar3R::new(params), prep, &p, COMPILED)
        }
        _ => runtime!(1 2 3 4 5 6 7 8 16 32),
    }
}

/// Progress on a terminal, shown only once a run has taken [`PROGRESS_DELAY`]: a bar while
/// simulating, then a spinner naming the file being written.
pub(super) struct Progress {
    bar: Option<ProgressBar>,
    spinner: RefCell<Option<ProgressBar>>,
    start: Instant,
    duration: f64,
    /// Simulated time of the next update (updates every 0.2 % of the run).
    next: Cell<f64>,
    shown: Cell<bool>,
}

impl Progress {
    pub(super) fn new(duration: f64) -> Self {
        let bar = std::io::stdout().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::hidden());
            if let Ok(style) = ProgressStyle::with_template(
                "simulating [{bar:40}] {percent:>3}% ({elapsed}, about {eta} left)",
            ) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar
        });
        Progress {
            bar,
            spinner: RefCell::new(None),
            start: Instant::now(),
            duration,
            next: Cell::new(0.0),
            shown: Cell::new(false),
        }
    }

    /// Whether progress is (now) on screen.
    fn reveal(&self) -> bool {
        let Some(bar) = &self.bar else { return false };
        if !self.shown.get() && self.start.elapsed() >= PROGRESS_DELAY {
            bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown.set(true);
        }
        self.shown.get()
    }

    #[inline]
    fn at(&self, t: f64) {
        if t < self.next.get() {
            return;
        }
        self.next.set(t + self.duration / 500.0);
        if let Some(bar) = self.bar.as_ref().filter(|_| self.reveal()) {
            bar.set_position(((t / self.duration).clamp(0.0, 1.0) * 1000.0) as u64);
        }
    }

    /// The simulation is done: removes its bar.
    pub(super) fn done(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }

    /// Shows (once the whole command has taken long enough) which file is being written.
    pub(super) fn writing(&self, what: &str) {
        if !self.reveal() {
            return;
        }
        let mut spinner = self.spinner.borrow_mut();
        let s = spinner.get_or_insert_with(|| {
            let s = ProgressBar::new_spinner();
            if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
                s.set_style(style);
            }
            s.enable_steady_tick(Duration::from_millis(100));
            s
        });
        s.set_message(format!("writing {what}"));
    }

    pub(super) fn clear(&self) {
        self.done();
        if let Some(s) = self.spinner.borrow_mut().take() {
            s.finish_and_clear();
        }
    }
}

/// The torque input, reporting the simulated time it is asked at (every right-hand side
/// evaluation asks it) to the progress bar: `simulate` itself has no progress hook.
pub(super) struct Reporting<'a, I> {
    pub(super) inner: &'a I,
    pub(super) progress: &'a Progress,
}

impl<const N: usize, I: TorqueInput<N>> TorqueInput<N> for Reporting<'_, I> {
    #[inline]
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, robot_sim::input::InputError> {
        self.progress.at(t);
        if super::interrupt::requested() {
            // Stops the run; `execute` reports the interrupt.
            return Err(robot_sim::input::InputError::NonFinite {
                joint: 1,
                t,
                value: f64::NAN,
            });
        }
        self.inner.torque(t, q, qd)
    }
}

/// Where the arm came to rest: from `since` on, every joint stays within `tol` of its final
/// position, for at least [`REST_SPAN`] (or the whole run, if shorter). Positions, not
/// speeds: with exact Coulomb friction an explicit scheme never makes qd exactly zero, it
/// chatters around it at a few 1e-2 rad/s while the arm visibly stands still.
struct Rest<const N: usize> {
    since: f64,
    q: SVector<f64, N>,
    /// Largest |qd_i| after `since` (the chatter).
    max_speed: f64,
}

fn rest<const N: usize>(traj: &Trajectory<N>, tol: f64) -> Option<Rest<N>> {
    let s = traj.samples();
    let (first, last) = (s.first()?, s.last()?);
    let off = |i: usize| (s[i].q - last.q).amax();
    let mut k = s.len();
    while k > 0 && off(k - 1) <= tol {
        k -= 1;
    }
    let since = s.get(k)?.t;
    let needed = REST_SPAN.min(last.t - first.t);
    (last.t - since >= needed - 1e-9).then(|| Rest {
        since,
        q: last.q,
        max_speed: s[k..].iter().map(|x| x.qd.amax()).fold(0.0, f64::max),
    })
}

/// Estimated CSV size (bytes) above which a run says so before it starts.
const LARGE_CSV: f64 = 5e8;

/// Largest joint speed (rad/s or m/s) after the rest time for "came to rest" (the
/// lecture's Euler chatters at a few 1e-2 rad/s around a resting joint).
const REST_SPEED: f64 = 0.1;

/// lecture-euler's energy drift, as a fraction of the energy exchanged, that earns a warning.
const DRIFT_WARNING: f64 = 0.05;

/// Work done on the arm over a run, by the trapezoidal rule over the samples.
struct EnergyBalance {
    /// Work of the input torques, `integral tau . qd dt`, J.
    input_work: f64,
    /// Energy dissipated by friction, `integral F(qd) . qd dt`, J (>= 0).
    friction_loss: f64,
}

fn energy_balance<const N: usize, D: Dynamics<N>>(
    arm: &D,
    traj: &Trajectory<N>,
    friction: FrictionModel,
) -> EnergyBalance {
    let power =
        |x: &robot_sim::Sample<N>| (x.tau.dot(&x.qd), friction.friction(arm, &x.qd).dot(&x.qd));
    let mut out = EnergyBalance {
        input_work: 0.0,
        friction_loss: 0.0,
    };
    for w in traj.samples().windows(2) {
        let (a, b) = (power(&w[0]), power(&w[1]));
        let h = 0.5 * (w[1].t - w[0].t);
        out.input_work += h * (a.0 + b.0);
        out.friction_loss += h * (a.1 + b.1);
    }
    out
}

/// `[a, b]` with 3 decimals.
pub(super) fn fmt_vec<const N: usize>(v: &SVector<f64, N>, dof: usize) -> String {
    let items: Vec<String> = v
        .iter()
        .take(dof)
        .map(|x| format!("{:.3}", if x.abs() < 5e-4 { 0.0 } else { *x }))
        .collect();
    format!("[{}]", items.join(", "))
}

/// "rad", "m", or "rad|m" for the joint positions of the model.
pub(super) fn units(model: &Model) -> (&'static str, &'static str) {
    let rev = model.joints.iter().any(|j| j.kind == JointKind::Revolute);
    let pri = model.joints.iter().any(|j| j.kind == JointKind::Prismatic);
    match (rev, pri) {
        (true, true) => ("rad|m", "rad/s|m/s"),
        (false, true) => ("m", "m/s"),
        _ => ("rad", "rad/s"),
    }
}

/// An output that could not be written (exit code 1), not the input.
pub(super) fn io_error(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::output(format!("cannot write `{}`: {e}", path.display()))
}

/// The points to draw at every `stride`-th sample: the base origin, then every link
/// frame's origin.
pub(super) fn arm_points<const N: usize, D: Dynamics<N>>(
    arm: &D,
    traj: &Trajectory<N>,
    stride: usize,
) -> Vec<Vec<[f64; 3]>> {
    traj.samples()
        .iter()
        .step_by(stride)
        .map(|s| {
            let mut pts = Vec::with_capacity(N + 1);
            pts.push([0.0; 3]);
            pts.extend(arm.joint_positions(&s.q).iter().map(|p| [p.x, p.y, p.z]));
            pts
        })
        .collect()
}

/// The GIF's reach: [`animate::reach_of`] (the sum of the links' longest drawn lengths), or
/// 1 m when the frames have none (no links, or all of zero length), as a drawing needs one.
pub(super) fn reach(frames: &[Vec<[f64; 2]>]) -> f64 {
    let r = animate::reach_of(frames);
    if r.is_finite() && r > 0.0 { r } else { 1.0 }
}

/// `--view`, checked.
fn gif_view(a: &SimulateArgs) -> Result<Option<View>, CliError> {
    a.view
        .as_deref()
        .map(|v| v.parse::<View>())
        .transpose()
        .map_err(|e| CliError::input(format!("--view: {e}")))
}

/// The model's joint placements in numbers (`None` if an entry does not evaluate).
fn joint_rows(model: &Model) -> Option<Vec<html::JointRow>> {
    let values = model.parameter_values();
    let ev = |e: &PExpr| e.eval(&values).ok();
    let ev3 = |v: &[PExpr; 3]| Some([ev(&v[0])?, ev(&v[1])?, ev(&v[2])?]);
    model
        .joints
        .iter()
        .map(|j| {
            let mount = match (&j.placement, model.dh) {
                (Placement::Dh(row), Some(conv)) => {
                    let (a, alpha, d, theta) =
                        (ev(&row.a)?, ev(&row.alpha)?, ev(&row.d)?, ev(&row.theta)?);
                    match conv {
                        DhConvention::Standard => html::Mount::Standard { a, alpha, d, theta },
                        DhConvention::Modified => html::Mount::Modified { a, alpha, d, theta },
                    }
                }
                (Placement::Dh(_), None) => return None,
                (Placement::Frame(f), _) => {
                    let axis = ev3(&f.axis)?;
                    let norm = axis.iter().map(|x| x * x).sum::<f64>().sqrt();
                    if !(norm.is_finite() && norm > 0.0) {
                        return None;
                    }
                    html::Mount::Frame {
                        xyz: ev3(&f.xyz)?,
                        rpy: ev3(&f.rpy)?,
                        axis: axis.map(|x| x / norm),
                    }
                }
            };
            Some(html::JointRow {
                mount,
                prismatic: j.kind == JointKind::Prismatic,
            })
        })
        .collect()
}

/// What [`write_page`] wrote.
pub(super) struct Page {
    pub(super) frames: usize,
    pub(super) every: usize,
    pub(super) bytes: u64,
}

/// Writes `arm.html`: the run in 3-D, joint axes from the model's DH table.
/// `desired` (track) gives the desired end-effector position at a time.
pub(super) fn write_page<const N: usize, D: Dynamics<N>>(
    arm: &D,
    traj: &Trajectory<N>,
    model: &Model,
    out: &Path,
    (title, sub): (&str, &str),
    desired: Option<&dyn Fn(f64) -> [f64; 3]>,
) -> Result<Page, CliError> {
    let rows = joint_rows(model);
    let frames = html::Frames::of_run(arm, traj, rows.as_deref());
    let axis_at = match &rows {
        Some(rows) => html::axis_points(rows),
        None => (0..model.joints.len()).collect(),
    };
    let joints: Vec<html::JointInfo> = model
        .joints
        .iter()
        .zip(axis_at)
        .map(|(j, axis_at)| html::JointInfo {
            name: j.name.clone(),
            prismatic: j.kind == JointKind::Prismatic,
            axis_at,
        })
        .collect();
    let values = model.parameter_values();
    let gravity = model
        .gravity
        .clone()
        .map(|g| g.eval(&values).unwrap_or(0.0));
    let subtitle = format!("{sub}; {}", frames.describe());
    let mut scene = frames.scene(title, &joints);
    scene.subtitle = &subtitle;
    scene.plane = animate::planar_plane(&frames.points);
    scene.gravity = gravity;
    let desired: Option<Vec<[f64; 3]>> =
        desired.map(|f| frames.times.iter().map(|t| f(*t)).collect());
    scene.desired = desired.as_deref();
    let path = out.join("arm.html");
    let stats = html::write_html(&path, &scene).map_err(|e| io_error(&path, e))?;
    Ok(Page {
        frames: stats.frames,
        every: frames.stride,
        bytes: stats.bytes,
    })
}

/// Runs the simulation on `arm`, then writes the outputs and prints the summary.
fn execute<const N: usize, D: Dynamics<N>>(
    arm: &D,
    prep: Prepared<N>,
    p: &Plan,
    path: &str,
) -> Result<(), CliError> {
    let name = p.model.name.clone();
    let progress = Progress::new(p.duration);
    let started = Instant::now();
    let input = Reporting {
        inner: &WithArm {
            torque: &prep.input,
            arm,
        },
        progress: &progress,
    };
    // A CSV row holds t and q, qd, qdd, tau of every joint, ~22 bytes a number.
    let rows = prep.config.steps() / p.output_every + 2;
    let csv_bytes = rows as f64 * (1 + 4 * p.model.joints.len()) as f64 * 22.0;
    if csv_bytes > LARGE_CSV {
        eprintln!(
            "warning: trajectory.csv will be about {:.1} GB ({rows} rows); --output-every N \
             keeps every N-th sample, a larger --dt or a shorter --duration makes it smaller",
            csv_bytes / 1e9,
        );
    }
    super::interrupt::install();
    let result = simulate(arm, &input, &prep.config);
    let elapsed = started.elapsed();
    progress.done();
    super::interrupt::check(&p.out)?;
    let traj = match result {
        Ok(t) => t,
        Err(e) => {
            // A failure of the run itself, not of the input: exit code 1, nothing written.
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
    let (qu, qdu) = units(&p.model);
    let dof = traj.dof();
    let stats = traj.stats();
    let first = traj.samples().first().copied();
    let Some((first, last)) = first.zip(traj.last().copied()) else {
        return Err(CliError::input("the run produced no samples"));
    };
    let e0 = first.total_energy();
    let max_dev = traj
        .total_energy_series()
        .iter()
        .map(|e| (e - e0).abs())
        .fold(0.0, f64::max);
    let change = last.total_energy() - e0;
    let balance = energy_balance(arm, &traj, p.friction);
    // What the energy change does not account for: the integrator's error.
    let drift = change - (balance.input_work - balance.friction_loss);
    let rest = rest(&traj, p.rest_tol).filter(|r| r.max_speed <= REST_SPEED);
    // The lecture's own arm runs as the lecture ran it; any other arm gets told.
    if p.integrator == IntegratorKind::LectureEuler && p.model.name != Planar2R::NAME {
        let scale = balance.input_work.abs() + balance.friction_loss.abs() + max_dev;
        if scale > 0.0 && drift.abs() > DRIFT_WARNING * scale {
            eprintln!(
                "warning: the energy balance drifts by {drift:.4} J ({:.0}% of the energy \
                 exchanged): lecture-euler is first order and not energy-consistent; \
                 --integrator rk4 (or rk45) gives a physical run",
                100.0 * drift.abs() / scale
            );
        }
    }

    // Outputs.
    // Everything is written into a staging folder and swapped into `--out` at the end: a
    // failure leaves `--out` as it was.
    let stage = super::staging::Staging::new(&p.out)?;
    let out = stage.path();
    let mut written = Vec::new();
    let csv = out.join("trajectory.csv");
    if p.output_every > 1 {
        let mut kept = Trajectory::with_capacity(
            traj.model_name(),
            arm.joint_names(),
            traj.integrator(),
            traj.len() / p.output_every + 2,
        )
        .with_dof(dof);
        let last_index = traj.len() - 1;
        for (i, s) in traj.samples().iter().enumerate() {
            if i % p.output_every == 0 || i == last_index {
                kept.push(*s);
            }
        }
        kept.set_stats(stats);
        kept.write_csv(&csv)
    } else {
        traj.write_csv(&csv)
    }
    .map_err(|e| stage.failed("trajectory.csv", e))?;
    super::interrupt::check(&p.out)?;
    written.push("trajectory.csv".to_owned());
    let mut gif_info = Value::Null;
    let mut html_info = Value::Null;
    if p.plots {
        let times = traj.times();
        let sub = format!("{}, dt = {} s", p.integrator, p.dt);
        progress.writing("joints.png");
        let series: Vec<Vec<f64>> = (0..traj.dof()).map(|i| traj.joint_series(i)).collect();
        let labels: Vec<String> = p
            .model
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
            .collect();
        let joints: Vec<plot::Joint<'_>> = p
            .model
            .joints
            .iter()
            .zip(labels.iter().zip(&series))
            .map(|(j, (l, s))| match j.kind {
                JointKind::Revolute => plot::Joint::revolute(l, s),
                JointKind::Prismatic => plot::Joint::prismatic(l, s),
            })
            .collect();
        let path = out.join("joints.png");
        plot::joints_plot(
            &path,
            &format!("{name}: joint positions ({sub})"),
            &times,
            &joints,
        )
        .map_err(|e| stage.failed("joints.png", e))?;
        written.push("joints.png".to_owned());
        super::interrupt::check(&p.out)?;

        progress.writing("energy.png");
        let path = out.join("energy.png");
        plot::energy_plot(
            &path,
            &format!("{name}: energy ({sub})"),
            &times,
            &traj.kinetic_energy_series(),
            &traj.potential_energy_series(),
        )
        .map_err(|e| stage.failed("energy.png", e))?;
        written.push("energy.png".to_owned());
        super::interrupt::check(&p.out)?;

        progress.writing("arm.gif");
        // Each frame redraws the trace through all samples before it: on long runs the
        // animation gets every `stride`-th sample only (stride 1 up to MAX_TRACE samples).
        let stride = traj.len().div_ceil(MAX_TRACE).max(1);
        let points = arm_points(arm, &traj, stride);
        let view = p.view.unwrap_or_else(|| View::default_for(&points));
        let frames = animate::project_view(&points, view);
        let gif_times: Vec<f64> = times.iter().step_by(stride).copied().collect();
        let every = p
            .every
            .div_ceil(stride)
            .max(frames.len().div_ceil(MAX_FRAMES));
        let title = format!("{name} ({})", p.integrator);
        let mut anim = Animation::new(&title, &frames, &gif_times, reach(&frames));
        anim.every = every;
        anim.axis_labels = view.axis_labels();
        let path = out.join("arm.gif");
        let g = animate::write_gif(&path, &anim).map_err(|e| stage.failed("arm.gif", e))?;
        gif_info = json!({
            "frames": g.frames, "every": every * stride, "width": g.width, "height": g.height,
            "bytes": g.bytes, "reach": anim.reach, "view": view.name(),
        });
        written.push(format!(
            "arm.gif ({} frames, {:.2} MB)",
            g.frames,
            g.bytes as f64 / 1e6
        ));

        progress.writing("arm.html");
        let page = write_page(arm, &traj, &p.model, out, (&title, &sub), None)?;
        html_info = json!({
            "frames": page.frames, "every": page.every, "bytes": page.bytes,
        });
        written.push(format!(
            "arm.html ({} frames, {:.2} MB)",
            page.frames,
            page.bytes as f64 / 1e6
        ));
        progress.clear();
    }
    let params: serde_json::Map<String, Value> = p
        .model
        .parameters
        .iter()
        .map(|x| (x.name.clone(), json!(x.value)))
        .collect();
    let violations = super::limits::check(&p.model, &traj, dof);
    let summary = json!({
        "model": name,
        "model_file": p.model_file,
        "dynamics": path,
        "scenario": p.scenario.as_ref().map(|s| s.display().to_string()),
        "description": p.description,
        "joints": p.model.joints.iter().map(|j| &j.name).collect::<Vec<_>>(),
        "parameters": params,
        "integrator": p.integrator.name(),
        "friction": match p.friction {
            FrictionModel::Exact => json!("exact"),
            FrictionModel::Smooth { velocity_scale } => json!({ "smooth": velocity_scale }),
            FrictionModel::StickSlip => json!("stick-slip"),
        },
        "dt": p.dt,
        "duration": p.duration,
        "steps": prep.config.steps(),
        "samples": traj.len(),
        "output_every": p.output_every,
        "stats": {
            "accepted_steps": stats.accepted_steps,
            "rejected_steps": stats.rejected_steps,
            "function_evaluations": stats.function_evaluations,
        },
        "rtol": p.integrator.is_adaptive().then_some(p.rtol),
        "atol": p.integrator.is_adaptive().then_some(p.atol),
        "tau": p.tau,
        "q0": p.q0,
        "qd0": p.qd0,
        "final": { "t": last.t, "q": &last.q.as_slice()[..dof], "qd": &last.qd.as_slice()[..dof] },
        "energy": {
            "initial": e0,
            "final": last.total_energy(),
            "change": change,
            "input_work": balance.input_work,
            "friction_loss": balance.friction_loss,
            "drift": drift,
            "max_abs_deviation": max_dev,
        },
        "rest": match &rest {
            Some(r) => json!({
                "at_rest": true, "q": &r.q.as_slice()[..dof], "since_t": r.since,
                "max_abs_qd_since": r.max_speed, "tolerance": p.rest_tol, "min_span": REST_SPAN,
            }),
            None => json!({ "at_rest": false, "tolerance": p.rest_tol, "min_span": REST_SPAN }),
        },
        "limits": super::limits::to_json(&p.model, dof, &violations),
        "gif": gif_info,
        "html": html_info,
        "outputs": written.iter().map(|w| w.split(' ').next().unwrap_or(w)).chain(["summary.json"]).collect::<Vec<_>>(),
    });
    let path = out.join("summary.json");
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| CliError::output(e.to_string()))? + "\n";
    let fail = |e| stage.failed("summary.json", e);
    robot_sim::atomic::write_atomically(
        &path,
        |w| std::io::Write::write_all(w, text.as_bytes()).map_err(fail),
        fail,
    )?;
    written.push("summary.json".to_owned());
    super::interrupt::check(&p.out)?;
    stage.commit()?;

    say!(
        "run: {}, dt = {} s, {} s: {} steps, {} samples in {:.1} ms",
        p.integrator,
        p.dt,
        p.duration,
        stats.accepted_steps,
        traj.len(),
        elapsed.as_secs_f64() * 1e3
    );
    say!(
        "final state at t = {:.3} s: q = {} {qu}, qd = {} {qdu}",
        last.t,
        fmt_vec(&last.q, dof),
        fmt_vec(&last.qd, dof)
    );
    say!(
        "energy: E0 = {e0:.4} J, E(end) = {:.4} J: work of the inputs {:.4} J, lost to friction \
         {:.4} J, numerical drift {drift:.4} J",
        last.total_energy(),
        balance.input_work,
        balance.friction_loss
    );
    for line in super::limits::lines(&violations) {
        say!("{line}");
    }
    match &rest {
        Some(r)
            if r.max_speed > 1e-6
                && p.friction == FrictionModel::Exact
                && !p.integrator.is_adaptive() =>
        {
            say!(
                "came to rest at q = {} {qu} (within {:e} from t = {:.2} s; the velocities chatter \
             around zero up to {:.3} {qdu}, the exact Coulomb law under a fixed step: \
             --friction stick-slip holds the arm still)",
                fmt_vec(&r.q, dof),
                p.rest_tol,
                r.since,
                r.max_speed
            )
        }
        Some(r) => say!(
            "came to rest at q = {} {qu} (within {:e} from t = {:.2} s)",
            fmt_vec(&r.q, dof),
            p.rest_tol,
            r.since
        ),
        None => say!(
            "still moving at the end (max |qd| = {:.3} {qdu})",
            last.qd.amax()
        ),
    }
    let dir = p.out.display().to_string();
    say!("wrote to {dir}/: {}", written.join(", "));
    Ok(())
}

//! `simulate`'s settings: flags over the scenario, every one checked before anything runs
//! ([`plan`]), then typed by the joint count ([`prepare`]).

use super::args::SimulateArgs;
use crate::cli::args::CliError;
use crate::cli::limits::{self, Mode};
use crate::cli::settings::{self, joint_values, num, pick, positive};
use crate::cli::target::{Target, target};
use robot_sim::animate::{self, View};
use robot_sim::nalgebra::SVector;
use robot_sim::{Dynamics, ExprTorque, FrictionModel, IntegratorKind, SimConfig, TorqueInput};
use std::path::PathBuf;

/// Default simulated time, s (the lecture's later runs).
const DEFAULT_DURATION: f64 = 12.0;
/// Default step, s (the script's).
const DEFAULT_DT: f64 = 0.01;
/// Default band (rad or m) around the final position the arm must stay in to be at rest.
const DEFAULT_REST_TOL: f64 = 5e-3;

/// A validated run: everything needed, nothing done yet.
pub(super) struct Plan {
    /// The arm: its model (parameters set), where it came from, whether compiled in.
    pub(super) target: Target,
    pub(super) scenario: Option<PathBuf>,
    pub(super) description: Option<String>,
    /// Integrator, dt, duration, friction law, tolerances, most steps; the initial state
    /// (`q0`, `qd0`) goes in once the joint count is known ([`prepare`]).
    pub(super) config: SimConfig<0>,
    pub(super) q0: Vec<f64>,
    pub(super) qd0: Vec<f64>,
    /// What the joints' position limits are.
    pub(super) limits: Mode,
    /// Where the torques were given (for errors of their parsing).
    pub(super) tau_at: String,
    pub(super) tau: Vec<String>,
    /// trajectory.csv keeps every this many samples.
    pub(super) output_every: usize,
    /// The GIF's frame stride, in samples.
    pub(super) every: usize,
    pub(super) rest_tol: f64,
    pub(super) out: PathBuf,
    pub(super) plots: bool,
    /// The GIF's view, if asked for.
    pub(super) view: Option<View>,
    /// The axes of a `--sweep` (none: one run).
    pub(super) sweep: Vec<super::sweep::Axis>,
    /// Threads of a sweep (0: one per core).
    pub(super) threads: usize,
}

/// Checks every setting and merges flags over the scenario.
pub(super) fn plan(a: &SimulateArgs) -> Result<Plan, CliError> {
    let scen = settings::scenario(&a.scenario)?;
    if let Some(at) = scen.track_setting() {
        return Err(CliError::input(format!(
            "{at}: a setting of `robot-sim track`, not of simulate; run `robot-sim track \
             --scenario {}`",
            scen.path.display()
        )));
    }
    let target = target(
        &a.model,
        a.tip.as_deref(),
        a.derive_at_runtime,
        a.strategy,
        &a.set,
        &scen,
    )?;
    let n = target.model.joints.len();
    if let Some(e) = target.model.value_errors().first() {
        return Err(CliError::input(format!(
            "{}: with these parameters, {e}",
            target.model_file
        )));
    }
    // The lecture's arm runs as the lecture ran it; any other arm gets a scheme whose error
    // is controlled (a fixed step that suits the lecture's arm blows up a real arm's wrist).
    let default_integrator = if target.is_lecture_arm() {
        IntegratorKind::LectureEuler
    } else {
        IntegratorKind::Rk45
    };
    let integrator = settings::integrator(&a.integrator, &scen, default_integrator)?;
    let dt = positive(num(&a.dt, "--dt", &scen.dt, DEFAULT_DT)?)?;
    let duration = positive(num(
        &a.duration,
        "--duration",
        &scen.duration,
        DEFAULT_DURATION,
    )?)?;
    let limits_flag = pick(a.limits.clone(), "--limits", &scen.limits);
    let limits = limits::mode(
        limits_flag
            .as_ref()
            .map(|(v, at)| (v.as_str(), at.as_str())),
        &target.model,
    )?;
    let q0_at = if a.q0.is_some() { "--q0" } else { "q0" };
    let q0 = limits::initial_positions(
        &target.model,
        limits,
        joint_values(&a.q0, "--q0", &scen.q0, n)?,
        a.q0.is_some() || scen.q0.is_some(),
        scen.q0
            .as_ref()
            .filter(|_| a.q0.is_none())
            .map_or(q0_at, |l| &l.at),
    )?;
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
    let friction = settings::friction(&a.friction, &a.friction_scale, &scen, integrator)?;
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
    let zero = SVector::<f64, 0>::zeros();
    let mut config = SimConfig::new(integrator, dt, duration, zero, zero);
    config.friction = friction;
    config.rtol = positive(num(&a.rtol, "--rtol", &scen.rtol, 1e-6)?)?;
    config.atol = positive(num(&a.atol, "--atol", &scen.atol, 1e-9)?)?;
    let output_every = match a.output_every {
        Some(0) => return Err(CliError::input("--output-every: must be at least 1")),
        Some(k) => k,
        None => 1,
    };
    config.max_steps = match a.max_steps {
        Some(0) => return Err(CliError::input("--max-steps: must be at least 1")),
        Some(k) => k,
        None => config.max_steps,
    };
    let every = settings::every(a.every, &scen, animate::DEFAULT_EVERY)?;
    let rest_tol = positive(num(
        &a.rest_tol,
        "--rest-tol",
        &scen.rest_tol,
        DEFAULT_REST_TOL,
    )?)?;
    let view = settings::view(&a.view)?;
    let sweep = super::sweep::axes(&a.sweep, &target.model)?;
    if sweep.is_empty() && a.threads.is_some() {
        return Err(CliError::input("--threads: applies only to --sweep"));
    }
    if !sweep.is_empty() {
        for (given, flag) in [
            (a.output_every.is_some(), "--output-every"),
            (a.every.is_some(), "--every"),
            (a.view.is_some(), "--view"),
        ] {
            if given {
                return Err(CliError::input(format!(
                    "{flag}: a sweep writes only sweep.csv and summary.json (no trajectory, no plots)"
                )));
            }
        }
    }
    let files = if sweep.is_empty() {
        super::write::files(!a.no_plots)
    } else {
        vec!["sweep.csv", "summary.json"]
    };
    // Last: the other settings' errors are the user's first concern.
    let out = settings::out_dir(&a.out, &files)?;
    Ok(Plan {
        target,
        scenario: a.scenario.clone(),
        description: scen.description.clone(),
        config,
        q0,
        qd0,
        limits,
        tau_at,
        tau,
        output_every,
        every,
        rest_tol,
        out,
        plots: !a.no_plots,
        view,
        sweep,
        threads: a.threads.unwrap_or(0),
    })
}

/// The torque input: constants need no expression evaluation per step.
pub(super) enum Torque<const N: usize> {
    Constant(SVector<f64, N>),
    Expr(Box<ExprTorque<N>>),
}

/// The torque input with the arm at hand, for the gravity terms `g1..gN` of expressions.
pub(super) struct WithArm<'a, const N: usize, D> {
    pub(super) torque: &'a Torque<N>,
    pub(super) arm: &'a D,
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
pub(super) struct Prepared<const N: usize> {
    pub(super) config: SimConfig<N>,
    pub(super) input: Torque<N>,
}

/// Checks the configuration for `N` joints and parses the torques.
pub(super) fn prepare<const N: usize>(p: &Plan) -> Result<Prepared<N>, CliError> {
    // Joints beyond the model's (a padded run-time model) start and stay at rest.
    let v = |x: &[f64]| SVector::<f64, N>::from_fn(|i, _| x.get(i).copied().unwrap_or(0.0));
    let mut config = p.config.with_initial_state(v(&p.q0), v(&p.qd0));
    config.stops = limits::stops(&p.target.model, p.limits);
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

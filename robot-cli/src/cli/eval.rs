//! `robot-sim eval`: the equations of a model file at one state, as JSON.
//!
//! Evaluated through the same programs the `#[model]` macro compiles (the cheaper of the
//! closed form and the recursion per function, or what `--strategy` asks for),
//! interpreted as tapes over plain slices, so any number of joints works without a
//! compile-time joint count.

use super::args::{CliError, list, settings};
use super::load_model_ee;
use super::strategy::{self, Instead, StrategyArg};
use clap::Args;
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::Program;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `eval`.
#[derive(Args, Debug)]
#[command(after_help = AFTER_HELP)]
pub struct EvalArgs {
    /// Model file (TOML or URDF), or a built-in model's name.
    pub model: PathBuf,
    /// The chain's last link, where a URDF's tree branches (e.g. a gripper's fingers).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// Joint positions, comma-separated (rad or m), e.g. `--q -0.5,1.2`.
    #[arg(long, allow_hyphen_values = true)]
    pub q: String,
    /// Joint velocities, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    pub qd: String,
    /// Joint torques: adds "qdd", the forward dynamics qdd = M^-1 (tau - (V + F + g)).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "qdd")]
    pub tau: Option<String>,
    /// Joint accelerations: adds "tau", the inverse dynamics M qdd + V + F + g.
    #[arg(long, allow_hyphen_values = true)]
    pub qdd: Option<String>,
    /// Override a parameter, NAME=VALUE (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// How the equations are computed: auto (per function the cheaper of the closed form
    /// and the recursion, the closed form only where it is cheap to derive), recursive,
    /// or closed-form (refused where deriving it would take more than ~10 s).
    #[arg(long, value_enum, default_value = "auto")]
    pub strategy: StrategyArg,
}

/// Inputs of every tape: parameter values by name, and the state.
struct State<'a> {
    params: &'a dyn Fn(&str) -> f64,
    q: &'a [f64],
    qd: &'a [f64],
}

impl State<'_> {
    fn run(&self, p: &Program, u: &[f64]) -> Vec<f64> {
        let tape = p.tape();
        let mut inputs: Vec<f64> = tape.params().iter().map(|n| (self.params)(n)).collect();
        inputs.extend_from_slice(self.q);
        inputs.extend_from_slice(self.qd);
        if tape.uses_u() {
            inputs.extend_from_slice(u);
        }
        let mut out = vec![0.0; tape.output_len()];
        let mut scratch = vec![0.0; tape.scratch_len()];
        tape.eval(&inputs, &mut out, &mut scratch);
        out
    }
}

fn rows(v: &[f64], n: usize) -> Vec<Vec<f64>> {
    v.chunks(n).map(<[f64]>::to_vec).collect()
}

/// Runs `eval`.
pub fn run(a: &EvalArgs) -> Result<(), CliError> {
    let (mut model, end_effector) = load_model_ee(&a.model, a.tip.as_deref())?;
    let n = model.joints.len();
    let q = list(&a.q, n, "--q")?;
    let qd = list(&a.qd, n, "--qd")?;
    let tau = a.tau.as_deref().map(|t| list(t, n, "--tau")).transpose()?;
    let qdd = a.qdd.as_deref().map(|t| list(t, n, "--qdd")).transpose()?;
    let mut set: Vec<_> = settings(&a.set)?.into_iter().collect();
    set.sort_by(|x, y| x.0.cmp(&y.0));
    for (name, v) in set {
        model
            .set_parameter(&name, v)
            .map_err(|e| CliError::input(format!("--set {name}: {e}")))?;
    }
    if let Some(e) = model.value_errors().first() {
        return Err(CliError::input(format!(
            "{}: with these parameters, {e}",
            a.model.display()
        )));
    }
    let choice = strategy::choose(
        &model,
        &ParamMode::Symbolic,
        a.strategy,
        false,
        &a.model.display().to_string(),
        Instead::OtherStrategies,
    )?;
    let ps = &choice.programs;
    let values = model.parameter_map();
    let lookup = |name: &str| values.get(name).copied().unwrap_or(f64::NAN);
    let st = State {
        params: &lookup,
        q: &q,
        qd: &qd,
    };
    let pose = st.run(&ps.end_effector_pose, &[]);
    let mut out = json!({
        "model": model.name,
        "q": q,
        "qd": qd,
        "M": rows(&st.run(&ps.mass_matrix, &[]), n),
        "V": st.run(&ps.other_effects, &[]),
        "g": st.run(&ps.gravity, &[]),
        "F": st.run(&ps.friction, &[]),
        "C": rows(&st.run(&ps.coriolis_matrix, &[]), n),
        "kinetic_energy": st.run(&ps.kinetic_energy, &[])[0],
        "potential_energy": st.run(&ps.potential_energy, &[])[0],
        "ee_frame": super::end_effector::frame_name(&model, end_effector.as_ref()),
        "ee_position": &pose[9..12],
        "ee_rotation": rows(&pose[..9], 3),
        "jacobian": rows(&st.run(&choice.kinematics.jacobian, &[]), n),
    });
    if let Some(tau) = tau {
        let o = st.run(&ps.forward_dynamics, &tau);
        let max_diag = o[2 * n..].iter().fold(0.0_f64, |m, &d| m.max(d));
        let tiny = n as f64 * f64::EPSILON * max_diag;
        if !o[n..2 * n].iter().all(|&d| d > tiny) {
            return Err(CliError::input(
                "M(q) is not positive definite at this state: the forward dynamics is undefined (massless chain?)",
            ));
        }
        out["qdd"] = json!(&o[..n]);
    }
    if let Some(qdd) = qdd {
        out["tau"] = json!(st.run(&ps.inverse_dynamics, &qdd));
    }
    // A non-finite number is no answer (serde_json would print it as null).
    if let Some(obj) = out.as_object() {
        for (key, v) in obj {
            if !all_finite(v) {
                return Err(CliError::input(format!(
                    "{}: `{key}` is not finite at this state and these parameters",
                    a.model.display()
                )));
            }
        }
    }
    super::print_stdout(&(serde_json::to_string_pretty(&out).expect("JSON of numbers") + "\n"))
}

/// Whether every number in a JSON value is finite (serde_json turns NaN into null).
fn all_finite(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Null => false,
        serde_json::Value::Number(x) => x.as_f64().is_some_and(f64::is_finite),
        serde_json::Value::Array(xs) => xs.iter().all(all_finite),
        _ => true,
    }
}

/// `robot-sim help eval`: examples, and every key of the JSON with its layout.
const AFTER_HELP: &str = "\
Examples:
  robot-sim eval models/planar_2r.toml --q 0.1,0.2 --qd 0,1 --tau 1,0
  robot-sim eval models/planar_2r.toml --q -0.5,1.2 --qd 0,0 --qdd 0,0 --set m1=3
  robot-sim eval examples/urdf/ur5_robot.urdf --tip tool0 --q 0,0,0,0,0,0 --qd 0,0,0,0,0,0

The JSON (N joints; SI units: rad or m, N m or N, kg m^2/s^2 = J; matrices as lists of
rows, row-major; everything in the base (world) frame: the root link's for a URDF):
  model             the model's name
  q, qd             the state given (N each)
  M                 mass matrix M(q), N x N, symmetric positive definite
  V                 Coriolis and centrifugal terms V(q, qd) = C(q, qd) qd (N)
  g                 gravity terms g(q) (N)
  F                 friction F(qd) = b qd + c sign(qd), viscous b and Coulomb c (N)
  C                 Coriolis matrix C(q, qd), N x N, with C qd = V and Mdot - 2C skew
  kinetic_energy    qd^T M qd / 2 (J)
  potential_energy  P(q), gravity's potential, 0 with every body at the base origin's
                    height (J); g = dP/dq
  ee_frame          which frame is the end effector: a URDF's link (the chain's tip: --tip,
                    or by default the last movable joint's child, or the tool frame at the
                    end of an unbranched chain of fixed joints past it, e.g. the xArm7's
                    link_eef; the UR5's wrist_3_link carries two, ee_link and tool0:
                    --tip tool0 makes that the end effector); for a model file `tool`
                    (its `tool = { xyz, rpy }` frame) or `frame N` (the last link's frame)
  ee_position       the end-effector frame's origin (3)
  ee_rotation       its rotation, 3 x 3: columns are its x, y, z axes in base coordinates
  jacobian          the geometric Jacobian J(q), 6 x N: column i is joint i's
                    contribution; rows 0-2 the linear velocity of the end-effector origin,
                    rows 3-5 the angular velocity, both in base axes (v; w) = J qd
                    (Pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian)
  qdd               with --tau: forward dynamics M^-1 (tau - (V + F + g)) (N)
  tau               with --qdd: inverse dynamics M qdd + V + F + g (N)";

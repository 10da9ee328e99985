//! `robot-sim eval`: the equations of a model file at one state, as JSON.
//!
//! Evaluated through the same programs the `#[model]` macro compiles (the cheaper of the
//! closed form and the recursion per function, or what `--strategy` asks for),
//! interpreted as tapes over plain slices, so any number of joints works without a
//! compile-time joint count.

use super::args::{CliError, list, settings};
use super::load_model_with;
use super::strategy::{self, Instead, StrategyArg};
use clap::Args;
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::Program;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `eval`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  robot-sim eval models/planar_2r.toml --q 0.1,0.2 --qd 0,1 --tau 1,0\n  \
                  robot-sim eval models/planar_2r.toml --q -0.5,1.2 --qd 0,0 --qdd 0,0 --set m1=3"
)]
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
    let mut model = load_model_with(&a.model, a.tip.as_deref())?;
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

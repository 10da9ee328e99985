//! `robot-sim eval`: the derived equations of a model file at one state, as JSON.

use super::args::{CliError, list, settings};
use super::load_model;
use clap::Args;
use nalgebra::{DMatrix, DVector};
use robot_symbolic::expr::{EvalContext, TrigCache};
use robot_symbolic::{Equations, Expr, Method, ParamMode};
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `eval`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  robot-sim eval models/planar_2r.toml --q 0.1,0.2 --qd 0,1 --tau 1,0\n  \
                  robot-sim eval models/planar_2r.toml --q -0.5,1.2 --qd 0,0 --qdd 0,0 --set m1=3"
)]
pub struct EvalArgs {
    /// Model file (TOML).
    pub model: PathBuf,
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
}

/// Runs `eval`.
pub fn run(a: &EvalArgs) -> Result<(), CliError> {
    let model = load_model(&a.model)?;
    let n = model.joints.len();
    let q = list(&a.q, n, "--q")?;
    let qd = list(&a.qd, n, "--qd")?;
    let tau = a.tau.as_deref().map(|t| list(t, n, "--tau")).transpose()?;
    let qdd = a.qdd.as_deref().map(|t| list(t, n, "--qdd")).transpose()?;
    let set = settings(&a.set)?;
    // Exact derivation with the parameter values folded in, then one numeric evaluation.
    let eq = Equations::derive(&model, &ParamMode::Folded(set), Method::NewtonEuler)
        .map_err(|e| CliError::input(format!("{}: {e}", a.model.display())))?;
    let (params, const_angles) = eq
        .symbols
        .values(&Default::default())
        .map_err(|e| CliError::input(format!("{}: {e}", a.model.display())))?;
    let ctx = EvalContext {
        params,
        const_angles,
        q,
        qd,
    };
    let mut cache = TrigCache::default();
    let mut ev = |e: &Expr| e.eval_cached(&ctx, &mut cache);
    let m = DMatrix::from_fn(n, n, |i, j| ev(&eq.mass_matrix[i][j]));
    let v = DVector::from_iterator(n, eq.other_effects.iter().map(&mut ev));
    let g = DVector::from_iterator(n, eq.gravity.iter().map(&mut ev));
    let f = DVector::from_iterator(n, eq.friction.iter().map(&mut ev));
    let c = DMatrix::from_fn(n, n, |i, j| ev(&eq.coriolis[i][j]));
    let rows = |m: &DMatrix<f64>| {
        (0..m.nrows())
            .map(|i| m.row(i).iter().copied().collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    let mut out = json!({
        "model": eq.name,
        "q": ctx.q,
        "qd": ctx.qd,
        "M": rows(&m),
        "V": v.as_slice(),
        "g": g.as_slice(),
        "F": f.as_slice(),
        "C": rows(&c),
        "kinetic_energy": ev(&eq.kinetic_energy),
        "potential_energy": ev(&eq.potential_energy),
    });
    if let Some(tau) = tau {
        let rhs = DVector::from_vec(tau) - (&v + &f + &g);
        let chol = m.clone().cholesky().ok_or_else(|| {
            CliError::input("M(q) is not positive definite at this state: the forward dynamics is undefined (massless chain?)")
        })?;
        out["qdd"] = json!(chol.solve(&rhs).as_slice());
    }
    if let Some(qdd) = qdd {
        let t = &m * DVector::from_vec(qdd) + &v + &f + &g;
        out["tau"] = json!(t.as_slice());
    }
    println!(
        "{}",
        serde_json::to_string_pretty(&out).expect("JSON of numbers")
    );
    Ok(())
}

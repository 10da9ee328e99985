//! Flags over a scenario: each setting from its flag if given, else from the scenario file,
//! else its default, with the place to name in errors (`--dt`, or the scenario file's line
//! and column). Shared by `simulate` and `track`.

use super::args::{CliError, list, number};
use super::scenario::{self, Located, Scenario};
use robot_sim::animate::View;
use robot_sim::{FrictionModel, IntegratorKind};
use std::path::{Path, PathBuf};

/// Default smooth-friction velocity scale, rad/s or m/s.
pub const DEFAULT_FRICTION_SCALE: f64 = 1e-2;

/// The scenario file, or an empty scenario without one.
pub fn scenario(path: &Option<PathBuf>) -> Result<Scenario, CliError> {
    match path {
        Some(p) => scenario::load(p),
        None => Ok(Scenario::default()),
    }
}

/// A flag's value if given, else the scenario's, with the place to name in errors.
pub fn pick<T: Clone>(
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
pub fn num(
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

/// The number of [`num`], which must be `> 0`.
pub fn positive(v: (f64, String)) -> Result<f64, CliError> {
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
pub fn joint_values(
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

/// `--integrator` or the scenario's, else `default`.
pub fn integrator(
    flag: &Option<String>,
    scen: &Scenario,
    default: IntegratorKind,
) -> Result<IntegratorKind, CliError> {
    match pick(flag.clone(), "--integrator", &scen.integrator) {
        Some((name, at)) => name
            .parse::<IntegratorKind>()
            .map_err(|e| CliError::input(format!("{at}: {e}"))),
        None => Ok(default),
    }
}

/// `--friction` (and `--friction-scale`) or the scenario's. By default the model's exact
/// law, but stick-slip for rk45: the exact law's jump at qd = 0 collapses an adaptive step
/// size where a joint sticks (the fixed-step schemes, the lecture's among them, keep the
/// exact law).
pub fn friction(
    law: &Option<String>,
    scale: &Option<String>,
    scen: &Scenario,
    integrator: IntegratorKind,
) -> Result<FrictionModel, CliError> {
    let scale = positive(num(
        scale,
        "--friction-scale",
        &scen.friction_scale,
        DEFAULT_FRICTION_SCALE,
    )?)?;
    Ok(match pick(law.clone(), "--friction", &scen.friction) {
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
    })
}

/// `--every` or the scenario's (at least 1), else `default`.
pub fn every(flag: Option<usize>, scen: &Scenario, default: usize) -> Result<usize, CliError> {
    match pick(flag, "--every", &scen.every) {
        Some((0, at)) => Err(CliError::input(format!("{at}: must be at least 1"))),
        Some((k, _)) => Ok(k),
        None => Ok(default),
    }
}

/// `--view`, checked.
pub fn view(flag: &Option<String>) -> Result<Option<View>, CliError> {
    flag.as_deref()
        .map(|v| v.parse::<View>())
        .transpose()
        .map_err(|e| CliError::input(format!("--view: {e}")))
}

/// `--out`: a folder, or nothing yet, where each of `writes` can be written (checked before
/// the run: [`super::staging::check`]).
pub fn out_dir(out: &Path, writes: &[&str]) -> Result<PathBuf, CliError> {
    if out.exists() && !out.is_dir() {
        return Err(CliError::input(format!(
            "--out: `{}` exists and is not a directory",
            out.display()
        )));
    }
    super::staging::check(out, writes)?;
    Ok(out.to_owned())
}

//! The arm a run is about: its model found (a built-in name or a file), its parameters set
//! (the scenario's, then `--set`), and whether its equations are compiled in. Shared by
//! `simulate` and `track`.

use super::args::{CliError, settings};
use super::models::Builtin;
use super::scenario::Scenario;
use super::strategy::StrategyArg;
use robot_model::MAX_DOF;
use robot_sim::models::Planar2R;
use robot_symbolic::model::Model;
use std::path::{Path, PathBuf};

/// The arm of a run.
pub struct Target {
    /// The model, parameters set.
    pub model: Model,
    /// Where the model came from (a built-in's file, or the path given).
    pub model_file: String,
    /// The compiled-in model to use, or `None` to derive the equations at run time.
    pub compiled: Option<&'static Builtin>,
    /// The built-in model this is (by name, or a file of the same text), whether or not its
    /// compiled code runs.
    pub builtin: Option<&'static Builtin>,
    /// How the equations derived at run time are chosen (`--strategy`).
    pub strategy: StrategyArg,
}

impl Target {
    /// Whether this is the lecture's arm (models/planar_2r.toml, any parameters): the runs
    /// of the lecture are made with its scheme.
    pub fn is_lecture_arm(&self) -> bool {
        self.builtin.is_some_and(|b| b.name == Planar2R::NAME)
    }
}

/// The arm of `MODEL` (else the scenario's, else planar_2r; `tip`: `--tip`), derived at run
/// time if `derive_at_runtime`, if not compiled in, or if `strategy` is not the automatic
/// one the compiled-in code was generated with (with a note saying so), with the
/// scenario's parameters and then `set` (`--set NAME=VALUE`) on top.
pub fn target(
    model: &Option<String>,
    tip: Option<&str>,
    derive_at_runtime: bool,
    strategy: StrategyArg,
    set: &[String],
    scen: &Scenario,
) -> Result<Target, CliError> {
    let (mut model, model_file, builtin) = resolve_model(model, tip, scen)?;
    let compiled = builtin.filter(|_| !derive_at_runtime);
    if let (Some(b), StrategyArg::Recursive | StrategyArg::ClosedForm) = (compiled, strategy) {
        eprintln!(
            "note: {}: the equations of {} are derived at run time with it (its compiled-in code is the automatic strategy's)",
            strategy.flag(),
            b.name
        );
    }
    let compiled = compiled.filter(|_| strategy == StrategyArg::Auto);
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
    let mut cli_set: Vec<(String, f64)> = settings(set)?.into_iter().collect();
    cli_set.sort_by(|x, y| x.0.cmp(&y.0));
    for (name, v) in cli_set {
        model
            .set_parameter(&name, v)
            .map_err(|e| CliError::input(format!("--set {name}: {e}")))?;
    }
    Ok(Target {
        model,
        model_file,
        compiled,
        builtin,
        strategy,
    })
}

/// Finds the model: a built-in name, else a file (relative to the scenario's directory
/// when the scenario names it).
fn resolve_model(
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
    if let Some(e) = &loaded.end_effector {
        eprintln!("note: {}", super::end_effector::describe(e));
    }
    let text = String::from_utf8_lossy(&text);
    Ok((loaded.model, shown, Builtin::by_source(&text)))
}

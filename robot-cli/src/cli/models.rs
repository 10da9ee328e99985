//! `robot-sim models`: the models compiled into the program, and the registry `simulate`
//! uses to pick the compiled code for them.

use super::args::CliError;
use clap::Args;
use robot_sim::models::{Planar2R, Planar3R};
use robot_symbolic::model::{EndEffector, JointKind, Model};
use serde_json::json;
use std::path::Path;

/// A model compiled in with `#[robot_sim::model]`.
#[derive(Debug, Clone, Copy)]
pub struct Builtin {
    /// The model's name (the file's `name`), also accepted as MODEL by `simulate`.
    pub name: &'static str,
    /// The file it was compiled from, relative to the repository root.
    pub file: &'static str,
    /// The file's text, as compiled in.
    pub source: &'static str,
    /// Number of joints.
    pub dof: usize,
}

/// The built-in models.
pub const BUILTINS: [Builtin; 2] = [
    Builtin {
        name: Planar2R::NAME,
        file: "models/planar_2r.toml",
        source: Planar2R::MODEL_SOURCE,
        dof: Planar2R::DOF,
    },
    Builtin {
        name: Planar3R::NAME,
        file: "models/planar_3r.toml",
        source: Planar3R::MODEL_SOURCE,
        dof: Planar3R::DOF,
    },
];

/// A model file shipped in the repository's `examples/` (embedded, so that `models` lists
/// them from anywhere; run them by path).
#[derive(Debug, Clone, Copy)]
pub struct Example {
    /// The file, relative to the repository root.
    pub file: &'static str,
    /// Its text.
    pub source: &'static str,
    /// The `--tip` it needs, where a URDF's tree branches.
    pub tip: Option<&'static str>,
}

/// The example model files: DH tables and real robots' URDF files.
pub const EXAMPLES: [Example; 8] = [
    Example {
        file: "examples/models/puma560.toml",
        source: include_str!("../../../examples/models/puma560.toml"),
        tip: None,
    },
    Example {
        file: "examples/models/panda.toml",
        source: include_str!("../../../examples/models/panda.toml"),
        tip: None,
    },
    Example {
        file: "examples/models/chain12.toml",
        source: include_str!("../../../examples/models/chain12.toml"),
        tip: None,
    },
    Example {
        file: "examples/models/chain20.toml",
        source: include_str!("../../../examples/models/chain20.toml"),
        tip: None,
    },
    Example {
        file: "examples/urdf/ur5_robot.urdf",
        source: include_str!("../../../examples/urdf/ur5_robot.urdf"),
        tip: None,
    },
    Example {
        file: "examples/urdf/panda.urdf",
        source: include_str!("../../../examples/urdf/panda.urdf"),
        tip: Some("panda_hand"),
    },
    Example {
        file: "examples/urdf/xarm7.urdf",
        source: include_str!("../../../examples/urdf/xarm7.urdf"),
        tip: None,
    },
    Example {
        file: "examples/urdf/double_pendulum.urdf",
        source: include_str!("../../../examples/urdf/double_pendulum.urdf"),
        tip: None,
    },
];

impl Example {
    /// The parsed model.
    pub fn model(&self) -> Result<Model, CliError> {
        let loaded = Model::parse_with(self.source, self.file, self.tip);
        loaded
            .map(|l| l.model)
            .map_err(|e| CliError::input(e.to_string().trim_end().to_string()))
    }

    /// How to run it.
    pub fn command(&self) -> String {
        match self.tip {
            Some(t) => format!("{} --tip {t}", self.file),
            None => self.file.to_owned(),
        }
    }
}

impl Builtin {
    /// The built-in model of that name.
    pub fn by_name(name: &str) -> Option<&'static Builtin> {
        BUILTINS.iter().find(|b| b.name == name)
    }

    /// The built-in model compiled from exactly this text (an edited copy is not one).
    pub fn by_source(source: &str) -> Option<&'static Builtin> {
        BUILTINS.iter().find(|b| b.source == source)
    }

    /// The parsed model (the compiled-in text always parses: the macro checked it).
    pub fn model(&self) -> Result<Model, CliError> {
        Model::parse(self.source, self.file)
            .map(|l| l.model)
            .map_err(|e| CliError::input(e.to_string().trim_end().to_string()))
    }

    /// Names of all built-in models, for messages.
    pub fn names() -> String {
        BUILTINS
            .iter()
            .map(|b| b.name)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Arguments of `models`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  robot-sim models\n  robot-sim models planar_2r\n  \
                  robot-sim models examples/urdf/ur5_robot.urdf\n  \
                  robot-sim models examples/urdf/panda.urdf --tip panda_hand\n  robot-sim models --json"
)]
pub struct ModelsArgs {
    /// Show one model's joints and parameters (with their defaults, the values `--set`
    /// changes): a built-in model's name, or a model file (TOML or URDF).
    pub name: Option<String>,
    /// The chain's last link, where a URDF's tree branches (e.g. a gripper's fingers).
    #[arg(long, value_name = "LINK", requires = "name")]
    pub tip: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The example files with their models.
fn examples() -> Result<Vec<(&'static Example, Model)>, CliError> {
    EXAMPLES.iter().map(|e| Ok((e, e.model()?))).collect()
}

/// Runs `models`.
pub fn run(a: &ModelsArgs) -> Result<(), CliError> {
    if let Some(n) = &a.name {
        let path = Path::new(n);
        // A file of that name wins over a built-in model (as everywhere, with a note).
        if path.exists() || Builtin::by_name(n).is_none() || a.tip.is_some() {
            return show_file(a, path);
        }
    }
    let chosen: Vec<&Builtin> = match &a.name {
        None => BUILTINS.iter().collect(),
        Some(n) => vec![Builtin::by_name(n).ok_or_else(|| {
            CliError::input(format!(
                "unknown built-in model `{n}`; built in: {}",
                Builtin::names()
            ))
        })?],
    };
    let mut rows = Vec::new();
    for b in &chosen {
        rows.push((*b, b.model()?));
    }
    if a.json {
        let mut list: Vec<_> = rows
            .iter()
            .map(|(b, m)| {
                json!({
                    "name": b.name,
                    "joints": b.dof,
                    "file": b.file,
                    "builtin": true,
                    "description": m.description,
                    "joint_names": m.joints.iter().map(|j| &j.name).collect::<Vec<_>>(),
                    "parameters": m.parameters.iter().map(|p| json!({
                        "name": p.name, "value": p.value, "doc": p.doc,
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        if a.name.is_none() {
            for (e, m) in examples()? {
                list.push(json!({
                    "name": m.name,
                    "joints": m.joints.len(),
                    "file": e.file,
                    "tip": e.tip,
                    "builtin": false,
                    "description": m.description,
                    "joint_names": m.joints.iter().map(|j| &j.name).collect::<Vec<_>>(),
                }));
            }
        }
        let text =
            serde_json::to_string_pretty(&list).map_err(|e| CliError::output(e.to_string()))?;
        say!("{text}");
        return Ok(());
    }
    if a.name.is_none() {
        let w = rows
            .iter()
            .map(|(b, _)| b.name.len())
            .max()
            .unwrap_or(4)
            .max(4);
        let wf = rows
            .iter()
            .map(|(b, _)| b.file.len())
            .max()
            .unwrap_or(4)
            .max(4);
        say!("{:w$}  joints  {:wf$}  description", "name", "file");
        for (b, m) in &rows {
            let d = m.description.as_deref().unwrap_or("");
            say!("{:w$}  {:>6}  {:wf$}  {d}", b.name, b.dof, b.file);
        }
        say!("");
        say!(
            "example files (run by path, e.g. `robot-sim simulate examples/urdf/ur5_robot.urdf`):"
        );
        let examples = examples()?;
        let we = examples
            .iter()
            .map(|(e, _)| e.command().len())
            .max()
            .unwrap_or(4);
        say!("  {:we$}  joints  name", "file");
        for (e, m) in &examples {
            say!("  {:we$}  {:>6}  {}", e.command(), m.joints.len(), m.name);
        }
        return Ok(());
    }
    for (b, m) in &rows {
        show(m, b.file, None);
    }
    Ok(())
}

/// `models FILE`: a model file's joints and parameters, as for a built-in model.
fn show_file(a: &ModelsArgs, path: &Path) -> Result<(), CliError> {
    let shown = path.display().to_string();
    if !path.exists() && Builtin::by_name(&shown).is_none() {
        return Err(CliError::input(format!(
            "unknown built-in model `{shown}`, and no such file; built in: {}",
            Builtin::names()
        )));
    }
    let (m, ee) = super::load_model_ee(path, a.tip.as_deref())?;
    if a.json {
        let v = json!({
            "name": m.name,
            "joints": m.joints.len(),
            "file": shown,
            "tip": a.tip,
            "ee_frame": super::end_effector::frame_name(&m, ee.as_ref()),
            "builtin": false,
            "description": m.description,
            "joint_names": m.joints.iter().map(|j| &j.name).collect::<Vec<_>>(),
            "parameters": m.parameters.iter().map(|p| json!({
                "name": p.name, "value": p.value, "doc": p.doc,
            })).collect::<Vec<_>>(),
        });
        let text = serde_json::to_string_pretty(&v).map_err(|e| CliError::output(e.to_string()))?;
        say!("{text}");
        return Ok(());
    }
    show(&m, &shown, ee.as_ref());
    Ok(())
}

/// One model: name, joints, parameters with their defaults (and a URDF's end effector).
fn show(m: &Model, file: &str, ee: Option<&EndEffector>) {
    say!("{} ({} joints, {file})", m.name, m.joints.len());
    if let Some(d) = &m.description {
        say!("  {d}");
    }
    if let Some(e) = ee {
        say!("{}", super::end_effector::describe(e));
    }
    say!("joints:");
    for (i, j) in m.joints.iter().enumerate() {
        let kind = match j.kind {
            JointKind::Revolute => "revolute [rad]",
            JointKind::Prismatic => "prismatic [m]",
        };
        say!("  {}  {}  {kind}", i + 1, j.name);
    }
    say!("parameters (change with --set NAME=VALUE):");
    let w = m.parameters.iter().map(|p| p.name.len()).max().unwrap_or(1);
    for p in &m.parameters {
        let doc = p
            .doc
            .as_deref()
            .map(|d| format!("  # {d}"))
            .unwrap_or_default();
        say!("  {:w$} = {}{doc}", p.name, p.value_text);
    }
}

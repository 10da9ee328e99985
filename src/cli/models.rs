//! `robot-sim models`: the models compiled into the program, and the registry `simulate`
//! uses to pick the compiled code for them.

use super::args::CliError;
use clap::Args;
use robot_sim::models::{Planar2R, Planar3R};
use robot_symbolic::model::{JointKind, Model};
use serde_json::json;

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

/// Prints a line to stdout; a closed pipe (`| head`) is not worth a panic.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// Arguments of `models`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  robot-sim models\n  robot-sim models planar_2r\n  robot-sim models --json"
)]
pub struct ModelsArgs {
    /// Show one model's joints and parameters (with their defaults, the values `--set`
    /// changes).
    pub name: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs `models`.
pub fn run(a: &ModelsArgs) -> Result<(), CliError> {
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
        let list: Vec<_> = rows
            .iter()
            .map(|(b, m)| {
                json!({
                    "name": b.name,
                    "joints": b.dof,
                    "file": b.file,
                    "description": m.description,
                    "joint_names": m.joints.iter().map(|j| &j.name).collect::<Vec<_>>(),
                    "parameters": m.parameters.iter().map(|p| json!({
                        "name": p.name, "value": p.value, "doc": p.doc,
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        let text =
            serde_json::to_string_pretty(&list).map_err(|e| CliError::input(e.to_string()))?;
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
        return Ok(());
    }
    for (b, m) in &rows {
        say!("{} ({} joints, {})", b.name, b.dof, b.file);
        if let Some(d) = &m.description {
            say!("  {d}");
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
    Ok(())
}

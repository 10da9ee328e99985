//! `robot-sim derive`: print the derived equations of a model file.

use super::args::CliError;
use super::load_model;
use clap::{Args, ValueEnum};
use robot_symbolic::{Equations, Method, ParamMode, report};
use std::path::PathBuf;

/// Output formats of `derive`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    /// The lecture's notation (C2, S12, qd1, ...).
    Text,
    /// LaTeX `align*` block.
    Latex,
    /// JSON for programs; formulas in a syntax `Expr::parse` reads back.
    Json,
}

/// Arguments of `derive`.
#[derive(Args, Debug)]
#[command(after_help = "Example:\n  robot-sim derive models/planar_2r.toml --format latex")]
pub struct DeriveArgs {
    /// Model file (TOML).
    pub model: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    /// Derivation method (both give identical equations).
    #[arg(long, value_enum, default_value = "newton-euler")]
    pub method: MethodArg,
    /// Fold parameters into numbers (NAME=VALUE, repeatable; `--fold` alone folds all at
    /// their defaults).
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Fold every parameter into its value.
    #[arg(long)]
    pub fold: bool,
}

/// Derivation method.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum MethodArg {
    /// Recursive Newton-Euler.
    NewtonEuler,
    /// Lagrange's equations.
    Lagrange,
}

/// Runs `derive`.
pub fn run(a: &DeriveArgs) -> Result<(), CliError> {
    let model = load_model(&a.model)?;
    let set = super::args::settings(&a.set)?;
    let mode = if a.fold || !set.is_empty() {
        ParamMode::Folded(set)
    } else {
        ParamMode::Symbolic
    };
    let method = match a.method {
        MethodArg::NewtonEuler => Method::NewtonEuler,
        MethodArg::Lagrange => Method::Lagrange,
    };
    let eq = Equations::derive(&model, &mode, method)
        .map_err(|e| CliError::input(format!("{}: {e}", a.model.display())))?;
    let out = match a.format {
        Format::Text => report::text(&eq),
        Format::Latex => report::latex(&eq),
        Format::Json => {
            serde_json::to_string_pretty(&report::json(&eq)).expect("JSON of strings") + "\n"
        }
    };
    print!("{out}");
    Ok(())
}

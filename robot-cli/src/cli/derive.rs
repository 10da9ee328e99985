//! `robot-sim derive`: print the derived equations of a model file.

use super::args::CliError;
use super::load_model_with;
use super::strategy::{self, Instead, StrategyArg};
use clap::{Args, ValueEnum};
use robot_symbolic::codegen::budget::{Budget, Product, closed_form_within};
use robot_symbolic::codegen::listing::listing;
use robot_symbolic::derive::Arm;
use robot_symbolic::{Method, ParamMode, report};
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
    /// The generated programs (closed form or recursion, as compiled) as numbered
    /// assignments, with their operation counts; works for arms of any size.
    Program,
}

/// Arguments of `derive`.
#[derive(Args, Debug)]
#[command(after_help = "Example:\n  robot-sim derive models/planar_2r.toml --format latex")]
pub struct DeriveArgs {
    /// Model file (TOML or URDF), or a built-in model's name.
    pub model: PathBuf,
    /// The chain's last link, where a URDF's tree branches (e.g. a gripper's fingers).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    /// Derivation method (both give identical equations).
    #[arg(long, value_enum, default_value = "newton-euler")]
    pub method: MethodArg,
    /// Substitute a parameter's value (NAME=VALUE, repeatable); the others stay symbols
    /// (with `--fold`, they take their defaults).
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Fold every parameter into its value.
    #[arg(long)]
    pub fold: bool,
    /// Derive the expanded closed form whatever it costs: without it, a closed form that
    /// would take more than ~10 s to derive is refused (text, LaTeX, JSON, and `--format
    /// program --strategy closed-form`).
    #[arg(long)]
    pub expand: bool,
    /// With `--format program`: how the programs are chosen, auto (per function the
    /// cheaper of the closed form and the recursion, the closed form only where it is cheap
    /// to derive), recursive or closed-form. The other formats print the closed form.
    #[arg(long, value_enum, default_value = "auto")]
    pub strategy: StrategyArg,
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
    if a.strategy == StrategyArg::Recursive && !matches!(a.format, Format::Program) {
        return Err(CliError::input(
            "--strategy recursive: the text, LaTeX and JSON formats print the expanded closed form; `--format program` prints the generated recursion",
        ));
    }
    let model = load_model_with(&a.model, a.tip.as_deref())?;
    let set = super::args::settings(&a.set)?;
    // --fold folds every parameter; --set alone substitutes only those it names.
    let mode = if a.fold {
        ParamMode::Folded(set)
    } else if !set.is_empty() {
        ParamMode::Partial(set)
    } else {
        ParamMode::Symbolic
    };
    let method = match a.method {
        MethodArg::NewtonEuler => Method::NewtonEuler,
        MethodArg::Lagrange => Method::Lagrange,
    };
    let shown = a.model.display().to_string();
    if let Format::Program = a.format {
        let choice = strategy::choose(
            &model,
            &mode,
            a.strategy,
            a.expand,
            &shown,
            Instead::OrExpand,
        )?;
        let mut out = String::new();
        for (name, p) in choice.programs.named() {
            let how = if choice.closed_form.contains(&name) {
                "closed form"
            } else {
                "recursive"
            };
            out.push_str(&listing(p, &format!("{name} ({how})")));
            out.push('\n');
        }
        return super::print_stdout(&out);
    }
    let arm = Arm::new(&model, &mode).map_err(|e| CliError::input(format!("{shown}: {e}")))?;
    let budget = (!a.expand).then_some(Budget::EXPLICIT);
    let eq = closed_form_within(&arm, method, Product::Equations, budget)
        .map_err(|why| {
            CliError::input(format!(
                "{shown}: {} joints: too large to print: {why}; `derive --format program` prints the generated programs (the recursion), `--expand` derives the closed form anyway",
                model.joints.len()
            ))
        })?
        .equations;
    let out = match a.format {
        Format::Program => unreachable!("handled above"),
        Format::Text => report::text(&eq),
        Format::Latex => report::latex(&eq),
        Format::Json => {
            serde_json::to_string_pretty(&report::json(&eq)).expect("JSON of strings") + "\n"
        }
    };
    super::print_stdout(&out)
}

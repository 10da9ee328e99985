//! `robot-sim derive`: print the derived equations of a model file.

use super::args::CliError;
use super::load_model_with;
use clap::{Args, ValueEnum};
use robot_symbolic::codegen::listing::listing;
use robot_symbolic::codegen::{Strategy, choose};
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
    /// The generated programs (closed form or recursion, as compiled) as numbered
    /// assignments, with their operation counts; works for arms of any size.
    Program,
}

/// Most joints `derive` expands without `--expand`: a 9-joint spatial arm takes 3 s and
/// 0.4 GB, each further joint about five times more.
pub const DERIVE_MAX_DOF: usize = 9;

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
    /// Derive the expanded closed form even of an arm too large for it (slow).
    #[arg(long)]
    pub expand: bool,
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
    if let Format::Program = a.format {
        let choice = choose(&model, &mode, Strategy::Auto)
            .map_err(|e| CliError::input(format!("{}: {e}", a.model.display())))?;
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
    if model.joints.len() > DERIVE_MAX_DOF && !a.expand {
        return Err(CliError::input(format!(
            "{}: {} joints: the expanded closed form is too large to print (it grows about fivefold per spatial joint: 19 MB of text for 7, 39 MB for 9); \
             `derive --format program` prints the generated recursion, `--expand` derives the closed form anyway",
            a.model.display(),
            model.joints.len()
        )));
    }
    let eq = Equations::derive(&model, &mode, method)
        .map_err(|e| CliError::input(format!("{}: {e}", a.model.display())))?;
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

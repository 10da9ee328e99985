//! The robot-sim command line.

/// Prints a line to stdout; a closed pipe (`| head`) is not worth a panic. Defined before
/// the subcommands' modules, so that every one of them can use it.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

pub mod args;
pub mod derive;
pub mod end_effector;
pub mod eval;
pub mod import;
pub mod interrupt;
pub mod limits;
pub mod models;
pub mod scenario;
pub mod simulate;
pub mod staging;
pub mod strategy;
pub mod track;

// What `simulate` and `track` share: settings over the scenario, the arm, the dispatch
// over joint counts, progress, the outputs that need the model file, screen formats.
pub mod dispatch;
pub mod outputs;
pub mod progress;
pub mod screen;
pub mod settings;
pub mod target;

use args::CliError;
use clap::{Parser, Subcommand};
use robot_symbolic::model::{EndEffector, Model};
use std::path::Path;

/// Model file in, equations of motion and simulations out.
#[derive(Parser, Debug)]
#[command(name = "robot-sim", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Derive the equations of motion of a model file and print them.
    Derive(derive::DeriveArgs),
    /// Evaluate the derived equations at one state (JSON).
    Eval(eval::EvalArgs),
    /// Simulate an arm: trajectory CSV, joint and energy plots, GIF animation, summary.
    Simulate(Box<simulate::SimulateArgs>),
    /// Move an arm along a trajectory under a controller: tracking CSV, plots, GIF, summary.
    Track(Box<track::TrackArgs>),
    /// List the built-in (compiled-in) models and the example files, or show one's joints
    /// and parameters.
    Models(models::ModelsArgs),
    /// Write a URDF file as an equivalent model file (TOML), to edit and vary parameters in.
    Import(import::ImportArgs),
}

/// Why `path` cannot be a model file before reading it (a directory, an empty file), or
/// `None` if it is worth reading.
pub fn not_a_model_file(path: &Path) -> Option<String> {
    let shown = path.display();
    if path.is_dir() {
        return Some(format!("`{shown}` is a directory, not a model file"));
    }
    match std::fs::read(path) {
        Ok(bytes) if bytes.iter().all(u8::is_ascii_whitespace) => {
            Some(format!("`{shown}` is empty, not a model file"))
        }
        _ => None,
    }
}

/// Loads a model file (TOML or URDF; `tip`: the last link of a URDF's chain), or a built-in
/// model by name when no file of that name exists (a file wins, with a note); prints the
/// warnings to stderr.
pub fn load_model_with(path: &Path, tip: Option<&str>) -> Result<Model, CliError> {
    load_model_ee(path, tip).map(|(model, _)| model)
}

/// [`load_model_with`], and a URDF's end effector (`None` for a model file or a built-in).
pub fn load_model_ee(
    path: &Path,
    tip: Option<&str>,
) -> Result<(Model, Option<EndEffector>), CliError> {
    let builtin = path.to_str().and_then(models::Builtin::by_name);
    match (builtin, path.exists()) {
        (Some(_), false) if tip.is_some() => {
            return Err(CliError::input(format!(
                "--tip chooses a link of a URDF file; `{}` is a built-in model",
                path.display()
            )));
        }
        (Some(b), false) => return Ok((b.model()?, None)),
        (Some(b), true) => eprintln!(
            "note: `{}` is a file here: using it, not the built-in model {} ({})",
            path.display(),
            b.name,
            b.file
        ),
        _ => {}
    }
    if let Some(why) = path.exists().then(|| not_a_model_file(path)).flatten() {
        return Err(CliError::input(why));
    }
    match Model::load_with(path, tip) {
        Ok(loaded) => {
            for w in &loaded.warnings {
                eprintln!("{}", w.report());
            }
            Ok((loaded.model, loaded.end_effector))
        }
        Err(errors) => Err(CliError::input(errors.to_string().trim_end().to_string())),
    }
}

/// Writes `text` to stdout. A closed pipe (`robot-sim derive ... | head -1`) ends the output
/// quietly, as other command-line tools do; any other write error fails the run.
pub fn print_stdout(text: &str) -> Result<(), CliError> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::output(format!(
            "cannot write to standard output: {e}"
        ))),
        _ => Ok(()),
    }
}

/// Runs a parsed command line.
pub fn run(cli: &Cli) -> Result<(), CliError> {
    match &cli.command {
        Command::Derive(a) => derive::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Track(a) => track::run(a),
        Command::Models(a) => models::run(a),
        Command::Import(a) => import::run(a),
    }
}

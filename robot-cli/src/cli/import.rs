//! `robot-sim import`: a URDF file as an equivalent model file (TOML), to edit and to vary
//! parameters in.

use super::args::CliError;
use super::{load_model_with, print_stdout};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `import`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  robot-sim import examples/urdf/ur5_robot.urdf -o ur5.toml\n  \
                  robot-sim import examples/urdf/panda.urdf --tip panda_hand > panda.toml"
)]
pub struct ImportArgs {
    /// URDF file to read.
    pub urdf: PathBuf,
    /// The chain's last link, where the URDF's tree branches (e.g. a gripper's fingers).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// Write the model file here instead of to standard output (replaced atomically).
    #[arg(short = 'o', long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Runs `import`.
pub fn run(a: &ImportArgs) -> Result<(), CliError> {
    let model = load_model_with(&a.urdf, a.tip.as_deref())?;
    let text = model.to_toml();
    match &a.output {
        None => print_stdout(&text),
        Some(path) => {
            let fail = |e: std::io::Error| {
                CliError::output(format!("cannot write `{}`: {e}", path.display()))
            };
            robot_sim::atomic::write_atomically(
                path,
                |w| {
                    use std::io::Write as _;
                    w.write_all(text.as_bytes()).map_err(fail)
                },
                fail,
            )?;
            eprintln!(
                "wrote {} ({} joints) from {}",
                path.display(),
                model.joints.len(),
                a.urdf.display()
            );
            Ok(())
        }
    }
}

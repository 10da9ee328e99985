//! The `robot-sim` command line: derive, evaluate and simulate arms from model files.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let parsed = cli::Cli::parse();
    match cli::run(&parsed) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("robot-sim: error: {e}");
            ExitCode::from(e.code)
        }
    }
}

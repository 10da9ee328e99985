//! The `robot-sim` command line: derive, evaluate and simulate arms from model files.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let parsed = cli::Cli::parse();
    match cli::run(&parsed) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // Model-file diagnostics already say `path:line:col: error: ...`: one error is
            // printed without its own severity, several under a header line.
            let text = e.to_string();
            let located = |l: &str| l.contains(": error: ");
            match text.lines().collect::<Vec<_>>().as_slice() {
                [one] if located(one) => {
                    eprintln!("robot-sim: error: {}", one.replacen(": error: ", ": ", 1));
                }
                [first, ..] if located(first) => {
                    let n = text.lines().filter(|l| located(l)).count();
                    eprintln!("robot-sim: error: {n} errors:\n{text}");
                }
                _ => eprintln!("robot-sim: error: {text}"),
            }
            ExitCode::from(e.code())
        }
    }
}

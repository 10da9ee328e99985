//! Parsing of the CLI's value arguments: number lists and `name=value` settings.

use robot_symbolic::model::{PExpr, excerpt};
use std::collections::HashMap;

/// A user-facing error of the CLI, printed as one line.
#[derive(Debug)]
pub struct CliError {
    /// What went wrong and where.
    pub message: String,
    /// Which kind of failure: decides the exit code.
    pub kind: ErrorKind,
}

/// The kinds of failure, each with its exit code ([`ErrorKind::code`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// Bad input: a model file, a number, a flag (exit code 2; nothing was written).
    Input,
    /// The input was valid but the run failed, e.g. blew up (exit code 1).
    Run,
    /// An output could not be written: a file, a folder, standard output (exit code 1).
    Output,
    /// A signal stopped the run (exit code 130, as a shell reports SIGINT).
    Interrupted,
}

impl ErrorKind {
    /// The process exit code.
    pub fn code(self) -> u8 {
        match self {
            ErrorKind::Input => 2,
            ErrorKind::Run | ErrorKind::Output => 1,
            ErrorKind::Interrupted => 130,
        }
    }
}

impl CliError {
    /// An error of this kind.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> CliError {
        CliError {
            message: message.into(),
            kind,
        }
    }

    /// Bad input (exit code 2; nothing was written).
    pub fn input(message: impl Into<String>) -> CliError {
        CliError::new(ErrorKind::Input, message)
    }

    /// The input was valid but the run failed (exit code 1).
    pub fn run_failed(message: impl Into<String>) -> CliError {
        CliError::new(ErrorKind::Run, message)
    }

    /// Writing an output failed (exit code 1).
    pub fn output(message: impl Into<String>) -> CliError {
        CliError::new(ErrorKind::Output, message)
    }

    /// The process exit code.
    pub fn code(&self) -> u8 {
        self.kind.code()
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Parses one number; constant expressions such as `pi/2` or `-1e-3` are accepted.
pub fn number(text: &str, what: &str) -> Result<f64, CliError> {
    let bad = |why: String| {
        let shown = excerpt(text);
        CliError::input(format!("{what}: `{shown}` is not a number ({why})"))
    };
    let e = PExpr::parse(text.trim()).map_err(|e| bad(e.to_string()))?;
    let v = e.eval(&|_| None).map_err(|why| bad(why.to_string()))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad("not finite".into()))
    }
}

/// Parses a comma-separated list of exactly `n` numbers (`--q -0.5,1.2`).
pub fn list(text: &str, n: usize, what: &str) -> Result<Vec<f64>, CliError> {
    let items: Vec<&str> = text.split(',').collect();
    if items.len() != n {
        return Err(CliError::input(format!(
            "{what}: expected {n} comma-separated values (one per joint), got {} in `{text}`",
            items.len()
        )));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, t)| number(t, &format!("{what}[{}]", i + 1)))
        .collect()
}

/// Parses `--set name=value` arguments (validated against the model later).
pub fn settings(items: &[String]) -> Result<HashMap<String, f64>, CliError> {
    let mut out = HashMap::new();
    for item in items {
        let Some((name, value)) = item.split_once('=') else {
            return Err(CliError::input(format!(
                "--set `{item}`: expected name=value, e.g. --set m1=3"
            )));
        };
        let name = name.trim();
        let v = number(value, &format!("--set {name}"))?;
        if out.insert(name.to_string(), v).is_some() {
            return Err(CliError::input(format!("--set {name}: given twice")));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists() {
        assert_eq!(list("-0.5,1.2", 2, "--q").unwrap(), vec![-0.5, 1.2]);
        assert!(
            (list("pi/2, 0", 2, "--q").unwrap()[0] - std::f64::consts::FRAC_PI_2).abs() < 1e-15
        );
        assert!(
            list("1", 2, "--q")
                .unwrap_err()
                .message
                .contains("expected 2")
        );
        assert!(
            list("1,x", 2, "--q")
                .unwrap_err()
                .message
                .contains("--q[2]")
        );
        assert!(settings(&["m1".into()]).is_err());
        assert_eq!(settings(&["m1=3".into()]).unwrap()["m1"], 3.0);
    }

    #[test]
    fn kinds_have_their_exit_codes() {
        assert_eq!(CliError::input("x").code(), 2);
        assert_eq!(CliError::run_failed("x").code(), 1);
        assert_eq!(CliError::output("x").code(), 1);
        assert_eq!(CliError::new(ErrorKind::Interrupted, "x").code(), 130);
        assert_eq!(list("1", 2, "--q").unwrap_err().kind, ErrorKind::Input);
    }
}

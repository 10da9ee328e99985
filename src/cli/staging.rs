//! An output folder holds one whole run, or the previous one untouched.
//!
//! `simulate` writes every output into a hidden staging folder beside `--out`
//! (`.NAME.staging-PID`) and swaps it into place only when all of them are written: after a
//! failure (an I/O error, a full disk, an output path that is a directory) the staging folder
//! is removed and `--out` still holds the previous run. Outputs of an earlier run that this
//! run did not produce (the plots after a `--no-plots` run) do not survive the swap. A
//! folder holding other files than the outputs keeps them: only the output files are
//! replaced there.

use super::args::CliError;
use std::path::{Path, PathBuf};

/// Every file a `simulate` or `track` run may write.
pub const OUTPUTS: &[&str] = &[
    "trajectory.csv",
    "joints.png",
    "energy.png",
    "arm.gif",
    "arm.html",
    "summary.json",
    // track
    "tracking.png",
    "error.png",
    "torque.png",
    "arm.png",
];

/// A staging folder for the outputs of one run; removed on drop unless committed.
pub struct Staging {
    target: PathBuf,
    dir: PathBuf,
    done: bool,
}

impl Staging {
    /// Creates the staging folder beside `target`.
    pub fn new(target: &Path) -> Result<Staging, CliError> {
        let dir = beside(target, "staging");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).map_err(|e| {
            CliError::output(format!(
                "cannot create the staging folder `{}` for `{}`: {e}",
                dir.display(),
                target.display()
            ))
        })?;
        Ok(Staging {
            target: target.to_owned(),
            dir,
            done: false,
        })
    }

    /// Where to write the outputs.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// An I/O failure on output `name`: exit code 1, naming the file as the user knows it.
    pub fn failed(&self, name: &str, e: impl std::fmt::Display) -> CliError {
        CliError::output(format!(
            "cannot write `{}`: {e}; `{}` is left as it was",
            self.target.join(name).display(),
            self.target.display()
        ))
    }

    /// Moves the staged outputs into place.
    pub fn commit(mut self) -> Result<(), CliError> {
        let fail = |what: &str, e: std::io::Error| {
            CliError::output(format!("cannot {what} `{}`: {e}", self.target.display()))
        };
        let only_outputs = match std::fs::read_dir(&self.target) {
            Err(_) => None,
            Ok(entries) => Some(entries.flatten().all(|e| {
                e.file_name()
                    .to_str()
                    .is_some_and(|n| OUTPUTS.contains(&n) || n.starts_with('.'))
            })),
        };
        match only_outputs {
            // No folder yet: the staged one becomes it.
            None => std::fs::rename(&self.dir, &self.target).map_err(|e| fail("create", e))?,
            // A folder of an earlier run: swap the whole folder.
            Some(true) => {
                let old = beside(&self.target, "previous");
                let _ = std::fs::remove_dir_all(&old);
                std::fs::rename(&self.target, &old).map_err(|e| fail("replace", e))?;
                if let Err(e) = std::fs::rename(&self.dir, &self.target) {
                    let _ = std::fs::rename(&old, &self.target);
                    return Err(fail("replace", e));
                }
                let _ = std::fs::remove_dir_all(&old);
            }
            // A folder with other files: replace the outputs only.
            Some(false) => {
                for name in OUTPUTS {
                    let (new, at) = (self.dir.join(name), self.target.join(name));
                    if new.exists() {
                        std::fs::rename(&new, &at).map_err(|e| fail("write into", e))?;
                    } else if at.is_file() {
                        std::fs::remove_file(&at).map_err(|e| fail("clean", e))?;
                    }
                }
                let _ = std::fs::remove_dir_all(&self.dir);
            }
        }
        self.done = true;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// `.NAME.KIND-PID` in the folder holding `target`.
fn beside(target: &Path, kind: &str) -> PathBuf {
    let name = target
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let parent = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    parent.join(format!(".{name}.{kind}-{}", std::process::id()))
}

//! An output folder holds one whole run, or the previous one untouched, and `--out` never
//! deletes or changes anything robot-sim did not write there.
//!
//! What is ours: the files the last run wrote, as the `outputs` list of the summary.json in
//! `--out` names them (only names of [`OUTPUTS`] count, and only if that list names
//! summary.json itself, as every run's does). A file there that no run wrote, a directory,
//! symbolic link or other non-file with an output's name, a dot file, a subfolder: theirs.
//!
//! Before the run, [`check`] looks at the place of every output the run will write: free, or
//! a file of ours. Anything else is an error there and then (exit code 1), naming the file,
//! before anything is simulated, so the user does not wait for a run that cannot be saved.
//!
//! The run writes its outputs into a hidden staging folder inside `--out`,
//! `.robot-sim-staging-PID` (`--out` is created if missing, and removed again if the run
//! fails). [`Staging::commit`] checks every place again, moves our files there aside into the
//! staging folder's `previous/`, then moves the new ones in; a failure at any step moves
//! everything back, so the folder is as it was. Our files this run does not write (the
//! plots after a `--no-plots` run) go with the old ones. The staging folder is removed on
//! every path: success, failure, an interrupt ([`super::interrupt`]); one left by a process
//! that was killed is removed by the next run into the same folder.

use super::args::CliError;
use super::interrupt;
use std::collections::BTreeSet;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// Every file a `simulate` or `track` run may write.
pub const OUTPUTS: &[&str] = &[
    "trajectory.csv",
    "joints.png",
    "energy.png",
    "arm.gif",
    "arm.html",
    "summary.json",
    // simulate --sweep
    "sweep.csv",
    // track
    "tracking.png",
    "error.png",
    "torque.png",
    "arm.png",
];

/// The staging folder's name in `--out`, before the process id.
const STAGING: &str = ".robot-sim-staging-";
/// The last run's files while they are replaced, inside the staging folder (not an output
/// name, so never in the way of one).
const PREVIOUS: &str = "previous";
/// A summary.json larger than this is not one robot-sim wrote (and is not read whole).
const SUMMARY_MAX_BYTES: u64 = 16 << 20;

/// What holds an output's place in `--out`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Place {
    Free,
    /// A regular file the last run wrote.
    Ours,
    /// A regular file no run wrote (as far as the last run's summary.json says).
    Theirs,
    /// Not a regular file: what it is, as said in errors.
    Other(&'static str),
}

/// The files the last run wrote into `out`: its summary.json's `outputs`, if that is ours.
fn last_run(out: &Path) -> BTreeSet<&'static str> {
    let path = out.join("summary.json");
    let is_ours = fs::symlink_metadata(&path)
        .is_ok_and(|m| m.file_type().is_file() && m.len() <= SUMMARY_MAX_BYTES);
    let listed: BTreeSet<&'static str> = is_ours
        .then(|| fs::read_to_string(&path).ok())
        .flatten()
        .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
        .and_then(|v| v.get("outputs").and_then(|o| o.as_array()).cloned())
        .into_iter()
        .flatten()
        .filter_map(|n| OUTPUTS.iter().copied().find(|o| Some(*o) == n.as_str()))
        .collect();
    if listed.contains("summary.json") {
        listed
    } else {
        BTreeSet::new()
    }
}

/// What is at `out/name`.
fn place(out: &Path, name: &str, ours: &BTreeSet<&str>) -> io::Result<Place> {
    let meta = match fs::symlink_metadata(out.join(name)) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Place::Free),
        other => other?,
    };
    let t = meta.file_type();
    Ok(if t.is_file() && ours.contains(name) {
        Place::Ours
    } else if t.is_file() {
        Place::Theirs
    } else if t.is_dir() {
        Place::Other("a directory")
    } else if t.is_symlink() {
        Place::Other("a symbolic link")
    } else {
        Place::Other("not a regular file")
    })
}

/// Why `name` cannot be written at `place`, if it cannot.
fn in_the_way(out: &Path, name: &str, place: Place) -> Option<CliError> {
    let why = match place {
        Place::Free | Place::Ours => return None,
        Place::Theirs => "a file robot-sim did not write is there (the last run's \
                          summary.json does not list it)"
            .to_owned(),
        Place::Other(what) => format!("it is {what} of yours"),
    };
    Some(CliError::output(format!(
        "cannot write `{}`: {why}; move it away or pick another --out; `{}` is left as it was",
        out.join(name).display(),
        out.display()
    )))
}

/// Checks, before a run, that it can write each of `names` into `out`: every place free or
/// a file of ours (nothing to check if `out` is not a folder yet).
pub fn check(out: &Path, names: &[&str]) -> Result<(), CliError> {
    if !out.is_dir() {
        return Ok(());
    }
    let ours = last_run(out);
    for name in names {
        match place(out, name, &ours) {
            Err(e) => return Err(failed(out, name, e)),
            Ok(p) => {
                if let Some(e) = in_the_way(out, name, p) {
                    return Err(e);
                }
            }
        }
    }
    Ok(())
}

/// An I/O failure on output `name` in `out`, naming the file as the user knows it.
fn failed(out: &Path, name: &str, e: impl std::fmt::Display) -> CliError {
    CliError::output(format!(
        "cannot write `{}`: {e}; `{}` is left as it was",
        out.join(name).display(),
        out.display()
    ))
}

/// The staging folder of one run's outputs; removed on drop unless committed, with the
/// folders made for `--out`.
pub struct Staging {
    out: PathBuf,
    dir: PathBuf,
    /// The folders created for `--out` (outermost first), removed again if the run fails.
    created: Vec<PathBuf>,
    /// Set once the staging folder is gone, or must stay (it holds files a failed
    /// roll-back could not put back).
    done: bool,
}

impl Staging {
    /// Creates `out` if missing, and the staging folder in it.
    pub fn new(out: &Path) -> Result<Staging, CliError> {
        let created = create_out(out)?;
        remove_stale(out);
        let dir = out.join(format!("{STAGING}{}", std::process::id()));
        let mut stage = Staging {
            out: out.to_owned(),
            dir,
            created,
            done: false,
        };
        // One of a dead process that had this id: ours too.
        let _ = fs::remove_dir_all(&stage.dir);
        if let Err(e) = fs::create_dir(&stage.dir) {
            stage.done = true;
            stage.remove_created();
            return Err(CliError::output(format!(
                "cannot create the staging folder `{}`: {e}; `{}` is left as it was",
                stage.dir.display(),
                out.display()
            )));
        }
        Ok(stage)
    }

    /// Where to write the outputs.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// An I/O failure on output `name`: exit code 1, naming the file as the user knows it.
    pub fn failed(&self, name: &str, e: impl std::fmt::Display) -> CliError {
        failed(&self.out, name, e)
    }

    /// Moves the staged outputs into `--out`, replacing the last run's (see the module
    /// doc); on failure `--out` is as it was.
    pub fn commit(self) -> Result<(), CliError> {
        self.commit_with(|from, to| fs::rename(from, to))
    }

    /// [`Staging::commit`], moving files with `mv` (tests inject failures through it).
    fn commit_with(mut self, mv: impl Fn(&Path, &Path) -> io::Result<()>) -> Result<(), CliError> {
        // A second signal must not end the process half-way through the swap.
        let _hold = interrupt::hold();
        let new: Vec<&str> = OUTPUTS
            .iter()
            .copied()
            .filter(|n| self.dir.join(n).is_file())
            .collect();
        // Checked again: the folder may have changed while the run ran.
        let ours = last_run(&self.out);
        let mut aside = Vec::new();
        for &name in OUTPUTS {
            match place(&self.out, name, &ours).map_err(|e| self.failed(name, e))? {
                Place::Ours => aside.push(name),
                Place::Free => {}
                p if new.contains(&name) => {
                    return Err(in_the_way(&self.out, name, p)
                        .unwrap_or_else(|| self.failed(name, "its place is taken")));
                }
                // Theirs, and not written by this run: not ours to touch.
                _ => {}
            }
        }
        let previous = self.dir.join(PREVIOUS);
        fs::create_dir(&previous).map_err(|e| {
            CliError::output(format!(
                "cannot create `{}`: {e}; `{}` is left as it was",
                previous.display(),
                self.out.display()
            ))
        })?;
        let (mut moved, mut placed) = (Vec::new(), Vec::new());
        let mut failure = None;
        for &name in &aside {
            match mv(&self.out.join(name), &previous.join(name)) {
                Ok(()) => moved.push(name),
                Err(e) => {
                    failure = Some((name, e));
                    break;
                }
            }
        }
        if failure.is_none() {
            for &name in &new {
                match mv(&self.dir.join(name), &self.out.join(name)) {
                    Ok(()) => placed.push(name),
                    Err(e) => {
                        failure = Some((name, e));
                        break;
                    }
                }
            }
        }
        if let Some((name, e)) = failure {
            return Err(self.roll_back(name, e, &moved, &placed));
        }
        if let Ok(d) = fs::File::open(&self.out) {
            // Best effort: makes the renames durable where a folder can be synced.
            let _ = d.sync_all();
        }
        self.done = true;
        let _ = fs::remove_dir_all(&self.dir);
        Ok(())
    }

    /// Puts back what a failed commit moved: the new files into the staging folder, the
    /// old ones into `--out`. The error of the failure on `name`, or of the roll-back if
    /// it failed too (then the staging folder stays, holding what it could not put back).
    fn roll_back(&mut self, name: &str, e: io::Error, moved: &[&str], placed: &[&str]) -> CliError {
        let previous = self.dir.join(PREVIOUS);
        let mut stuck = Vec::new();
        for n in placed.iter().rev() {
            if fs::rename(self.out.join(n), self.dir.join(n)).is_err() {
                stuck.push(*n);
            }
        }
        for n in moved.iter().rev() {
            if fs::rename(previous.join(n), self.out.join(n)).is_err() {
                stuck.push(*n);
            }
        }
        if stuck.is_empty() {
            return self.failed(name, e);
        }
        self.done = true;
        CliError::output(format!(
            "cannot write `{}`: {e}; and could not put back {}: the last run's files are in \
             `{}`, this run's in `{}`",
            self.out.join(name).display(),
            stuck.join(", "),
            previous.display(),
            self.dir.display()
        ))
    }

    /// Removes the folders made for `--out`, innermost first, if still empty.
    fn remove_created(&self) {
        for d in self.created.iter().rev() {
            let _ = fs::remove_dir(d);
        }
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.done {
            let _ = fs::remove_dir_all(&self.dir);
            self.remove_created();
        }
    }
}

/// Creates `out` and its missing parents; returns those it created, outermost first.
fn create_out(out: &Path) -> Result<Vec<PathBuf>, CliError> {
    let mut missing = Vec::new();
    let mut at = out;
    while fs::symlink_metadata(at).is_err() {
        missing.push(at.to_owned());
        match at.parent() {
            Some(p) if !p.as_os_str().is_empty() => at = p,
            _ => break,
        }
    }
    missing.reverse();
    if let Err(e) = fs::create_dir_all(out) {
        for d in missing.iter().rev() {
            let _ = fs::remove_dir(d);
        }
        return Err(CliError::output(format!(
            "cannot create `{}`: {e}",
            out.display()
        )));
    }
    Ok(missing)
}

/// Removes the staging folders in `out` of processes no longer running (killed, so that
/// they could not clean up).
fn remove_stale(out: &Path) {
    let Ok(entries) = fs::read_dir(out) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let pid = name
            .to_str()
            .and_then(|n| n.strip_prefix(STAGING))
            .and_then(|p| p.parse::<libc::pid_t>().ok())
            .filter(|&p| p > 0 && p as u32 != std::process::id());
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if pid.is_some_and(|p| is_dir && !running(p)) {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

/// Whether process `pid` exists (one of another user counts).
fn running(pid: libc::pid_t) -> bool {
    // SAFETY: signal 0 sends nothing; it only asks whether the process exists (pid > 0).
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

#[cfg(test)]
mod tests;

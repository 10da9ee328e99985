//! Helpers shared by the CLI tests.
// Each test binary uses a part of these helpers.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The repository root (this crate's parent): the model files, examples, scenarios and
/// tests/fixtures the tests name by relative paths are there.
pub fn root() -> PathBuf {
    let here = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent()
        .expect("robot-cli/ is in the repository")
        .to_path_buf()
}

/// Runs the binary from the repository root: (exit code, stdout, stderr).
pub fn robot_sim(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_robot-sim"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("robot-sim runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A fresh directory path, `name` in a folder of its own under the system's temp dir
/// (a `tempfile::TempDir`, unique to the test); removed with that folder on drop.
pub struct TempDir {
    _root: tempfile::TempDir,
    path: std::path::PathBuf,
}

impl TempDir {
    /// The path, not created (so that a command's `--out` starts out missing).
    pub fn new(name: &str) -> TempDir {
        let root = tempfile::Builder::new()
            .prefix(&format!("robot-sim-{}-", env!("CARGO_CRATE_NAME")))
            .tempdir()
            .expect("temp dir");
        let path = root.path().join(name);
        TempDir { _root: root, path }
    }

    /// [`TempDir::new`], created.
    pub fn created(name: &str) -> TempDir {
        let d = TempDir::new(name);
        std::fs::create_dir_all(&d.path).expect("temp dir");
        d
    }

    /// The directory.
    pub fn path(&self) -> &std::path::Path {
        &self.path
    }

    /// A file in it.
    pub fn join(&self, f: &str) -> std::path::PathBuf {
        self.path.join(f)
    }

    /// The path as text, for arguments.
    pub fn s(&self) -> &str {
        self.path.to_str().expect("UTF-8 temp path")
    }
}

/// Runs `command args --out DIR` and expects success; returns stdout.
pub fn run_ok(command: &str, dir: &TempDir, args: &[&str]) -> String {
    let mut all = vec![command];
    all.extend_from_slice(args);
    all.extend(["--out", dir.s()]);
    let (code, out, err) = robot_sim(&all);
    assert_eq!(code, 0, "{all:?}\nstdout: {out}\nstderr: {err}");
    out
}

/// The run's summary.json.
pub fn summary(dir: &TempDir) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary.json"))
        .expect("summary is JSON")
}

/// What is at a path: a file's bytes, a folder, a symbolic link's target.
#[derive(Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Entry {
    File(Vec<u8>),
    Dir,
    Link(std::path::PathBuf),
}

/// Everything under `dir` (hidden entries too), by relative path, sorted: two equal
/// snapshots are the same folder byte for byte.
pub fn snapshot(dir: &std::path::Path) -> Vec<(String, Entry)> {
    fn walk(root: &std::path::Path, at: &std::path::Path, all: &mut Vec<(String, Entry)>) {
        for e in std::fs::read_dir(at).expect("a folder").flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).expect("inside").display().to_string();
            let t = e.file_type().expect("file type");
            if t.is_symlink() {
                all.push((rel, Entry::Link(std::fs::read_link(&p).expect("link"))));
            } else if t.is_dir() {
                all.push((rel, Entry::Dir));
                walk(root, &p, all);
            } else {
                all.push((rel, Entry::File(std::fs::read(&p).expect("read"))));
            }
        }
    }
    let mut all = Vec::new();
    walk(dir, dir, &mut all);
    all.sort();
    all
}

/// [`robot_sim`], killing the process and failing if it runs longer than `secs` (a guard
/// against a hang, not a timing test).
pub fn robot_sim_within(args: &[&str], secs: u64) -> (i32, String, String) {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_robot-sim"))
        .args(args)
        .current_dir(root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("robot-sim runs");
    let (mut out, mut err) = (
        child.stdout.take().expect("out"),
        child.stderr.take().expect("err"),
    );
    // Read both pipes beside the wait, so that a chatty process cannot block on them.
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("waits") {
            break status;
        }
        if start.elapsed() > std::time::Duration::from_secs(secs) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("robot-sim still running after {secs} s: a hang");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    (
        status.code().unwrap_or(-1),
        out.join().expect("stdout"),
        err.join().expect("stderr"),
    )
}

//! Helpers shared by the CLI tests.
// Each test binary uses a part of these helpers.
#![allow(dead_code)]

use std::process::Command;

/// Runs the binary from the repository root: (exit code, stdout, stderr).
pub fn robot_sim(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_robot-sim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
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

/// [`robot_sim`] with a hang guard: the process is killed, and the test fails, if it has not
/// ended after `secs` seconds (a generous bound, not a measurement).
pub fn robot_sim_within(args: &[&str], secs: u64) -> (i32, String, String) {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_robot-sim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("robot-sim runs");
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            r.read_to_end(&mut buf).expect("read a pipe");
            String::from_utf8_lossy(&buf).into_owned()
        })
    };
    let out = drain(Box::new(child.stdout.take().expect("piped")));
    let err = drain(Box::new(child.stderr.take().expect("piped")));
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(secs);
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for robot-sim") {
            break status;
        }
        if std::time::Instant::now() > deadline {
            child.kill().ok();
            child.wait().ok();
            panic!("robot-sim {args:?} still ran after {secs} s: killed");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    (
        status.code().unwrap_or(-1),
        out.join().expect("stdout"),
        err.join().expect("stderr"),
    )
}

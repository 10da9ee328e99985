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

/// A fresh directory path under the system's temp dir, unique to the test binary, the
/// process and `name`; removed on drop.
pub struct TempDir(std::path::PathBuf);

impl TempDir {
    /// The path, not created (and emptied of an earlier run's leftovers).
    pub fn new(name: &str) -> TempDir {
        let p = std::env::temp_dir().join(format!(
            "robot-sim-{}-{}-{name}",
            env!("CARGO_CRATE_NAME"),
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&p);
        TempDir(p)
    }

    /// [`TempDir::new`], created.
    pub fn created(name: &str) -> TempDir {
        let d = TempDir::new(name);
        std::fs::create_dir_all(&d.0).expect("temp dir");
        d
    }

    /// The directory.
    pub fn path(&self) -> &std::path::Path {
        &self.0
    }

    /// A file in it.
    pub fn join(&self, f: &str) -> std::path::PathBuf {
        self.0.join(f)
    }

    /// The path as text, for arguments.
    pub fn s(&self) -> &str {
        self.0.to_str().expect("UTF-8 temp path")
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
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

//! Issue 18: `--out` holds one whole run or the previous one, byte for byte, and never
//! deletes or changes what robot-sim did not write there: the user's files, dot files,
//! folders (even one with an output's name), symbolic links.

mod common;

use common::{Entry, TempDir, robot_sim, robot_sim_within, root, snapshot};
use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// The names in a folder, sorted (hidden ones included).
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .expect("a folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

const SIMULATE_ALL: [&str; 6] = [
    "arm.gif",
    "arm.html",
    "energy.png",
    "joints.png",
    "summary.json",
    "trajectory.csv",
];

/// A run that blows up (exit code 1): the lecture's Euler at a step far too large, without
/// friction.
const BLOWS_UP: &[&str] = &[
    "--integrator",
    "euler",
    "--dt",
    "0.2",
    "--set",
    "c1=0",
    "--set",
    "c2=0",
    "--set",
    "b1=0",
    "--set",
    "b2=0",
    "--duration",
    "200",
];

fn simulate(out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec!["simulate", "--out", s(out)];
    args.extend_from_slice(extra);
    robot_sim_within(&args, 120)
}

/// A folder with a whole run of `simulate` and the user's own things: a file, a dot file, a
/// folder with a file in it.
fn used_folder(dir: &TempDir) -> std::path::PathBuf {
    let out = dir.join("res");
    fs::create_dir_all(out.join("mine")).expect("mkdir");
    fs::write(out.join("mine/data.txt"), "the user's").expect("write");
    fs::write(out.join(".gitignore"), "*.png\n").expect("write");
    fs::write(out.join("notes.txt"), "mine").expect("write");
    let (code, _, err) = simulate(&out, &[]);
    assert_eq!(code, 0, "{err}");
    out
}

#[test]
fn an_output_name_taken_by_a_directory_is_an_error_before_anything_changes() {
    let dir = TempDir::created("taken");
    let out = used_folder(&dir);
    // The repro: a user's file there, and a directory of the user's at an output's place.
    fs::remove_file(out.join("energy.png")).expect("rm");
    fs::create_dir(out.join("energy.png")).expect("mkdir");
    fs::write(out.join("energy.png/keep.txt"), "keep").expect("write");
    let before = snapshot(&out);
    let (code, _, err) = simulate(&out, &[]);
    assert_eq!(code, 1, "{err}");
    let file = out.join("energy.png");
    assert!(
        err.contains(&format!(
            "cannot write `{}`: it is a directory of yours",
            file.display()
        )),
        "{err}"
    );
    assert!(
        err.contains(&format!("`{}` is left as it was", out.display())),
        "{err}"
    );
    assert_eq!(snapshot(&out), before);
    // A run that does not write it leaves it alone, and replaces the rest.
    let (code, _, err) = simulate(&out, &["--no-plots"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        listing(&out),
        [
            ".gitignore",
            "energy.png",
            "mine",
            "notes.txt",
            "summary.json",
            "trajectory.csv"
        ]
    );
    assert_eq!(
        fs::read_to_string(out.join("energy.png/keep.txt")).expect("kept"),
        "keep"
    );
}

#[test]
fn in_a_folder_of_outputs_a_users_directory_with_an_output_name_survives() {
    let dir = TempDir::created("only-outputs");
    let out = dir.join("res");
    let (code, _, err) = simulate(&out, &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(listing(&out), SIMULATE_ALL);
    fs::remove_file(out.join("energy.png")).expect("rm");
    fs::create_dir(out.join("energy.png")).expect("mkdir");
    fs::write(out.join("energy.png/plot-data.csv"), "1,2").expect("write");
    let before = snapshot(&out);
    let (code, _, err) = simulate(&out, &["--set", "g=0"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("energy.png`: it is a directory of yours"),
        "{err}"
    );
    assert_eq!(snapshot(&out), before);
}

#[test]
fn the_check_comes_before_the_simulation() {
    let dir = TempDir::created("before-run");
    let out = dir.join("res");
    fs::create_dir_all(out.join("trajectory.csv")).expect("mkdir");
    // 4,000,001 steps: without the check first the run would take minutes (and say so).
    let (code, _, err) = simulate(&out, &["--no-plots", "--duration", "40000"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("trajectory.csv`: it is a directory of yours"),
        "{err}"
    );
    assert!(
        !err.contains("warning: trajectory.csv will be about"),
        "{err}"
    );
    assert_eq!(listing(&out), ["trajectory.csv"]);
    // track checks its own outputs.
    fs::create_dir_all(out.join("tracking.png")).expect("mkdir");
    fs::remove_dir(out.join("trajectory.csv")).expect("rmdir");
    let (code, _, err) = robot_sim_within(&["track", "--out", s(&out)], 120);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("tracking.png`: it is a directory of yours"),
        "{err}"
    );
    assert_eq!(listing(&out), ["tracking.png"]);
}

#[test]
fn files_and_links_robot_sim_did_not_write_are_not_overwritten() {
    let dir = TempDir::created("theirs");
    let out = dir.join("res");
    fs::create_dir_all(&out).expect("mkdir");
    // The user's own summary.json: no run's (it lists no outputs).
    fs::write(out.join("summary.json"), "{\"mine\": true}").expect("write");
    let before = snapshot(&out);
    let (code, _, err) = simulate(&out, &["--no-plots"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("summary.json`: a file robot-sim did not write is there"),
        "{err}"
    );
    assert_eq!(snapshot(&out), before);
    // A link at an output's place, to a file of the user's elsewhere.
    fs::remove_file(out.join("summary.json")).expect("rm");
    let target = dir.join("elsewhere.html");
    fs::write(&target, "the user's page").expect("write");
    std::os::unix::fs::symlink(&target, out.join("arm.html")).expect("link");
    let before = snapshot(&out);
    let (code, _, err) = simulate(&out, &[]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("arm.html`: it is a symbolic link of yours"),
        "{err}"
    );
    assert_eq!(snapshot(&out), before);
    assert_eq!(
        fs::read_to_string(&target).expect("kept"),
        "the user's page"
    );
}

#[test]
fn the_users_dot_files_and_folders_survive_successful_runs() {
    let dir = TempDir::created("survive");
    let out = used_folder(&dir);
    let mut all = vec![".gitignore", "mine", "notes.txt"];
    all.extend(SIMULATE_ALL);
    all.sort();
    assert_eq!(listing(&out), all);
    // Without plots: the last run's plots go (they were ours), nothing else does.
    let (code, _, err) = simulate(&out, &["--no-plots", "--set", "g=0"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        listing(&out),
        [
            ".gitignore",
            "mine",
            "notes.txt",
            "summary.json",
            "trajectory.csv"
        ]
    );
    let summary = fs::read_to_string(out.join("summary.json")).expect("summary");
    assert!(summary.contains("\"g\": 0"), "{summary}");
    // track into the same folder replaces simulate's files with its own.
    let (code, _, err) = robot_sim_within(&["track", "--out", s(&out)], 120);
    assert_eq!(code, 0, "{err}");
    let mut all = vec![
        ".gitignore",
        "mine",
        "notes.txt",
        "arm.gif",
        "arm.html",
        "arm.png",
        "error.png",
        "summary.json",
        "torque.png",
        "tracking.png",
        "trajectory.csv",
    ];
    all.sort();
    assert_eq!(listing(&out), all);
    let snap = snapshot(&out);
    for (path, bytes) in [
        (".gitignore", &b"*.png\n"[..]),
        ("notes.txt", b"mine"),
        ("mine/data.txt", b"the user's"),
    ] {
        assert!(
            snap.contains(&(path.to_owned(), Entry::File(bytes.to_vec()))),
            "{path}"
        );
    }
    // No staging folder is left, in the folder or beside it.
    assert_eq!(listing(dir.path()), ["res"]);
}

#[test]
fn a_failed_run_leaves_the_folder_byte_for_byte() {
    let dir = TempDir::created("failed");
    let out = used_folder(&dir);
    let before = snapshot(&out);
    let (code, _, err) = simulate(&out, BLOWS_UP);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains(&format!("nothing written to `{}`", out.display())),
        "{err}"
    );
    assert_eq!(snapshot(&out), before);
    // A folder that was not there is not there after a failed run either.
    let fresh = dir.join("new/res");
    let (code, _, err) = simulate(&fresh, BLOWS_UP);
    assert_eq!(code, 1, "{err}");
    assert!(!dir.join("new").exists());
    assert_eq!(listing(dir.path()), ["res"]);
}

#[test]
fn an_interrupted_run_leaves_the_previous_one_and_no_temporary_files() {
    let dir = TempDir::created("sigint");
    let out = used_folder(&dir);
    let before = snapshot(&out);
    // Long runs (track's dt is 1 ms, and it takes at most 10^7 steps).
    for (command, duration, signal) in [
        ("simulate", "40000", libc::SIGINT),
        ("simulate", "40000", libc::SIGTERM),
        ("track", "9000", libc::SIGINT),
    ] {
        let child = Command::new(env!("CARGO_BIN_EXE_robot-sim"))
            .args([
                command,
                "--out",
                s(&out),
                "--no-plots",
                "--duration",
                duration,
            ])
            .current_dir(root())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("robot-sim runs");
        std::thread::sleep(Duration::from_millis(1500));
        // SAFETY: signalling our own child by its id.
        unsafe {
            libc::kill(child.id() as libc::pid_t, signal);
        }
        let done = child.wait_with_output().expect("waits");
        let err = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(130), "{command}: {err}");
        assert!(err.contains("interrupted"), "{err}");
        if command == "simulate" {
            // 4,000,001 samples: the run says how large its CSV would be before it starts.
            assert!(
                err.contains("warning: trajectory.csv will be about"),
                "{err}"
            );
        }
        assert_eq!(snapshot(&out), before, "{command}");
        assert_eq!(listing(dir.path()), ["res"], "temporary files left");
    }
}

#[test]
fn a_run_into_a_new_folder_creates_it_with_the_outputs_only() {
    let dir = TempDir::created("fresh");
    let out = dir.join("a/b/res");
    let (code, _, err) = robot_sim(&["simulate", "--out", s(&out), "--no-plots"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(listing(&out), ["summary.json", "trajectory.csv"]);
}

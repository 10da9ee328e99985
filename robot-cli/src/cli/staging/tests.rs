//! The commit's roll-back, with a failure injected at every move.

use super::*;
use std::cell::Cell;

/// Everything under `dir`: relative paths, with a file's bytes (`None` for a folder).
fn snapshot(dir: &Path) -> Vec<(String, Option<Vec<u8>>)> {
    fn walk(root: &Path, at: &Path, all: &mut Vec<(String, Option<Vec<u8>>)>) {
        for e in fs::read_dir(at).expect("a folder").flatten() {
            let p = e.path();
            let rel = p
                .strip_prefix(root)
                .expect("under root")
                .display()
                .to_string();
            if e.file_type().expect("type").is_dir() {
                all.push((rel, None));
                walk(root, &p, all);
            } else {
                all.push((rel, Some(fs::read(&p).expect("read"))));
            }
        }
    }
    let mut all = Vec::new();
    walk(dir, dir, &mut all);
    all.sort();
    all
}

/// A folder with a run of ours (CSV, plots, summary) and the user's own things.
fn folder() -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::tempdir().expect("temp dir");
    let out = root.path().join("res");
    fs::create_dir_all(out.join("mine")).expect("mkdir");
    fs::write(out.join("mine/data.txt"), "user").expect("write");
    fs::write(out.join(".gitignore"), "*.png").expect("write");
    fs::write(out.join("notes.txt"), "notes").expect("write");
    for f in ["trajectory.csv", "joints.png", "energy.png"] {
        fs::write(out.join(f), format!("old {f}")).expect("write");
    }
    let summary = r#"{"outputs": ["trajectory.csv", "joints.png", "energy.png", "summary.json"]}"#;
    fs::write(out.join("summary.json"), summary).expect("write");
    (root, out)
}

/// Stages a `--no-plots` run: trajectory.csv and summary.json.
fn staged(out: &Path) -> Staging {
    let stage = Staging::new(out).expect("staging");
    fs::write(stage.path().join("trajectory.csv"), "new").expect("write");
    let summary = r#"{"outputs": ["trajectory.csv", "summary.json"]}"#;
    fs::write(stage.path().join("summary.json"), summary).expect("write");
    stage
}

#[test]
fn a_failure_at_any_move_leaves_the_folder_as_it_was() {
    let (_root, out) = folder();
    let before = snapshot(&out);
    // Moves: 4 of ours aside (the plots too: this run does not write them), 2 new in.
    for k in 0..6 {
        let count = Cell::new(0);
        let err = staged(&out)
            .commit_with(|from, to| {
                count.set(count.get() + 1);
                if count.get() > k {
                    Err(io::Error::other("injected"))
                } else {
                    fs::rename(from, to)
                }
            })
            .expect_err("fails");
        assert!(err.message.contains("injected"), "{}", err.message);
        assert!(err.message.contains("is left as it was"), "{}", err.message);
        assert_eq!(snapshot(&out), before, "failure at move {k}");
    }
}

#[test]
fn a_commit_replaces_ours_and_keeps_theirs() {
    let (_root, out) = folder();
    staged(&out).commit().expect("commits");
    let names: Vec<String> = snapshot(&out).into_iter().map(|(n, _)| n).collect();
    assert_eq!(
        names,
        [
            ".gitignore",
            "mine",
            "mine/data.txt",
            "notes.txt",
            "summary.json",
            "trajectory.csv"
        ]
    );
    assert_eq!(fs::read(out.join("trajectory.csv")).expect("csv"), b"new");
}

#[test]
fn what_holds_an_output_place_is_told_apart() {
    let (_root, out) = folder();
    fs::create_dir(out.join("arm.gif")).expect("mkdir");
    std::os::unix::fs::symlink(out.join("notes.txt"), out.join("arm.html")).expect("link");
    fs::write(out.join("arm.png"), "a picture of the user's").expect("write");
    let ours = last_run(&out);
    let at = |n| place(&out, n, &ours).expect("place");
    assert_eq!(at("trajectory.csv"), Place::Ours);
    assert_eq!(at("tracking.png"), Place::Free);
    assert_eq!(at("arm.gif"), Place::Other("a directory"));
    assert_eq!(at("arm.html"), Place::Other("a symbolic link"));
    assert_eq!(at("arm.png"), Place::Theirs);
    // A summary.json that does not list itself is not ours, nor what it lists.
    fs::write(
        out.join("summary.json"),
        r#"{"outputs": ["trajectory.csv"]}"#,
    )
    .expect("write");
    assert!(last_run(&out).is_empty());
    assert!(check(&out, &["trajectory.csv"]).is_err());
}

#[test]
fn a_failed_run_removes_the_folders_it_made() {
    let root = tempfile::tempdir().expect("temp dir");
    let out = root.path().join("a/b");
    drop(Staging::new(&out).expect("staging"));
    assert!(fs::read_dir(root.path()).expect("root").next().is_none());
}

#[test]
fn staging_folders_of_dead_processes_are_removed() {
    let (_root, out) = folder();
    // Beyond any pid_max (at most 2^22 on Linux).
    let dead = out.join(format!("{STAGING}{}", i32::MAX));
    fs::create_dir_all(dead.join(PREVIOUS)).expect("mkdir");
    let stage = Staging::new(&out).expect("staging");
    assert!(!dead.exists());
    drop(stage);
    assert_eq!(snapshot(&out).len(), 8);
}

//! A run killed while it writes leaves no temporary behind: the child (this
//! test binary, re-run on one ignored test) blocks inside an atomic write
//! and a file set; the parent sends it SIGTERM or SIGINT once the
//! temporaries exist and checks that the folder is as it was before.

#![cfg(unix)]

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use msk_formats::atomic::{write_atomic, write_atomic_str, FileSet};

const DIR_VAR: &str = "MSK_SIGNAL_TEST_DIR";

/// Run by the parent only: a staged set with one file written, then a
/// second write that never ends.
#[test]
#[ignore = "the child of killed_runs_leave_no_temporaries"]
fn child_blocks_while_writing() {
    let Ok(dir) = std::env::var(DIR_VAR) else {
        return;
    };
    let dir = Path::new(&dir);
    let mut set = FileSet::new(dir).unwrap();
    write_atomic_str(&set.stage("a.sto"), "staged a").unwrap();
    let _ = write_atomic(&set.stage("b.sto"), |w| {
        w.write_all(b"partial b")?;
        w.flush()?;
        std::fs::write(dir.join("ready"), "").unwrap();
        loop {
            std::thread::sleep(Duration::from_millis(50));
        }
    });
    // Never reached: the parent kills this process inside the write.
    set.commit().unwrap();
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn kill_mid_write(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a.sto"), "the earlier a").unwrap();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "child_blocks_while_writing",
            "--nocapture",
        ])
        .env(DIR_VAR, dir.path())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !dir.path().join("ready").exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the child never got to its write"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::fs::remove_file(dir.path().join("ready")).unwrap();
    // The staging folder holds a.sto and b.sto's temporary now.
    assert_eq!(names(dir.path()).len(), 2, "{:?}", names(dir.path()));
    let status = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let exit = child.wait().unwrap();
    assert_eq!(exit.code(), Some(130), "{signal}: {exit:?}");
    assert_eq!(names(dir.path()), ["a.sto"], "{signal}: temporaries left");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("a.sto")).unwrap(),
        "the earlier a"
    );
}

#[test]
fn killed_runs_leave_no_temporaries() {
    kill_mid_write("-TERM");
    kill_mid_write("-INT");
}

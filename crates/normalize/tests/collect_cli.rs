//! `msk-normalize collect` as the study-3 workflow calls it: one value per
//! file into a subjects x tasks table, files row by row; wrong counts and
//! non-static files refused with exit code 2 and no output.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A one-row JRA-like storage file whose `L1_resultant` is `v`.
fn sto(dir: &Path, name: &str, v: f64) -> PathBuf {
    write(
        dir,
        name,
        &format!(
            "Joint Reaction Loads\nversion=1\nnRows=1\nnColumns=3\ninDegrees=no\nendheader\n\
             time\tL1_fx\tL1_resultant\n0.02\t1.5\t{v}\n"
        ),
    )
}

#[test]
fn files_row_by_row_become_a_subjects_by_tasks_table() {
    let dir = tempfile::tempdir().unwrap();
    // Two subjects (bw 500, 600) x three tasks; value = 1000 * row + task.
    let mut files = Vec::new();
    for r in 0..2 {
        for t in 0..3 {
            files.push(sto(
                dir.path(),
                &format!("r{r}t{t}.sto"),
                (1000 * r + t) as f64 + 0.25,
            ));
        }
    }
    let out = dir.path().join("table.csv");
    Command::cargo_bin("msk-normalize")
        .unwrap()
        .arg("collect")
        .args(&files)
        .args(["--column", "L1_resultant", "--x", "bw", "--rows", "500,600"])
        .args(["--tasks", "Flex0,Flex10,Flex20", "-o"])
        .arg(&out)
        .assert()
        .success();
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        text,
        "bw,Flex0,Flex10,Flex20\n500,0.25,1.25,2.25\n600,1000.25,1001.25,1002.25\n"
    );
}

#[test]
fn wrong_counts_and_moving_files_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let a = sto(dir.path(), "a.sto", 1.0);
    let two = write(
        dir.path(),
        "two.sto",
        "x\nversion=1\nnRows=2\nnColumns=2\ninDegrees=no\nendheader\ntime\tL1_resultant\n0\t1\n0.01\t2\n",
    );
    let out = dir.path().join("t.csv");
    let cases: Vec<(Vec<&Path>, &str, &str)> = vec![
        (vec![&a], "500,600", "files for 2 rows"),
        (vec![&two], "500", "data rows"),
        (vec![&a], "500", "L9"),
    ];
    for (k, (files, rows, message)) in cases.into_iter().enumerate() {
        let column = if k == 2 { "L9" } else { "L1_resultant" };
        Command::cargo_bin("msk-normalize")
            .unwrap()
            .arg("collect")
            .args(files)
            .args(["--column", column, "--rows", rows, "--tasks", "Flex0", "-o"])
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicates::str::contains(message));
        assert!(!out.exists(), "case {k} wrote an output");
    }
}

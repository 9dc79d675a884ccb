//! Bad input: an unknown joint, an unknown frame, a force file whose
//! columns do not match the model's actuators, an unknown decompose joint,
//! a bad apply_on_bodies entry: a clear message, exit code 2, nothing
//! written.

use std::path::Path;

use assert_cmd::Command;
use msk_formats::{write_storage, Table, WriteOptions};
use nalgebra::Vector3;
use predicates::str::contains;

mod common;

fn inputs(dir: &Path) {
    let model = common::motor_pendulum(1.0, Vector3::new(0.0, -9.80665, 0.0));
    msk_model::osim::write(&model, &dir.join("p.osim")).unwrap();
    let mut q = Table::new("q", vec!["theta".into()]);
    let mut good = Table::new("f", vec!["motor".into()]);
    let mut bad = Table::new("f", vec!["motr".into()]);
    for i in 0..6 {
        let t = 0.1 * i as f64;
        q.push_row(t, &[0.1 * t]).unwrap();
        good.push_row(t, &[1.0]).unwrap();
        bad.push_row(t, &[1.0]).unwrap();
    }
    let o = WriteOptions::default();
    write_storage(&dir.join("q.sto"), &q, &o).unwrap();
    write_storage(&dir.join("good.sto"), &good, &o).unwrap();
    write_storage(&dir.join("bad.sto"), &bad, &o).unwrap();
}

fn run(args: &[&str], message: &str) {
    let tmp = tempfile::tempdir().unwrap();
    inputs(tmp.path());
    let out = tmp.path().join("out.sto");
    Command::cargo_bin("msk-jra")
        .unwrap()
        .args(["--model", "p.osim", "--coordinates", "q.sto"])
        .args(args)
        .args(["--out", out.to_str().unwrap()])
        .current_dir(tmp.path())
        .assert()
        .code(2)
        .stderr(contains(message));
    assert!(!out.exists(), "an output was written");
}

#[test]
fn good_input_writes() {
    let tmp = tempfile::tempdir().unwrap();
    inputs(tmp.path());
    Command::cargo_bin("msk-jra")
        .unwrap()
        .args([
            "--model",
            "p.osim",
            "--coordinates",
            "q.sto",
            "--forces",
            "good.sto",
        ])
        .args(["--out", "out.sto"])
        .current_dir(tmp.path())
        .assert()
        .success();
    assert!(tmp.path().join("out.sto").exists());
}

#[test]
fn unknown_joint() {
    run(
        &["--forces", "good.sto", "--joints", "pin,knee"],
        "joint \"knee\" is not a joint",
    );
}

#[test]
fn unknown_frame() {
    run(
        &["--forces", "good.sto", "--in", "femur"],
        "express_in_frame \"femur\" is not a frame",
    );
}

#[test]
fn force_columns_do_not_match_actuators() {
    run(
        &["--forces", "bad.sto"],
        "do not match the model's actuators",
    );
}

#[test]
fn unknown_decompose_joint() {
    run(
        &["--forces", "good.sto", "--decompose", "l5s1:y"],
        "\"l5s1\" is not a joint",
    );
}

#[test]
fn bad_apply_on_bodies() {
    run(
        &["--forces", "good.sto", "--on", "both"],
        "expected child or parent",
    );
}

#[test]
fn wrong_list_length() {
    run(
        &["--joints", "pin,pin", "--in", "ground,pin,ground"],
        "expected 1 or one per joint",
    );
}

/// The exit policy (msk-cli): an output that cannot be written exits 1 and
/// leaves no file. JRA has no computation failure a test can provoke from
/// valid inputs (each frame is a linear solve).
#[test]
fn unwritable_output_exits_1() {
    let tmp = tempfile::tempdir().unwrap();
    inputs(tmp.path());
    std::fs::write(tmp.path().join("blocker"), "a file, not a folder").unwrap();
    Command::cargo_bin("msk-jra")
        .unwrap()
        .args(["--model", "p.osim", "--coordinates", "q.sto"])
        .args(["--forces", "good.sto", "--out", "blocker/out.sto"])
        .current_dir(tmp.path())
        .assert()
        .code(1)
        .stderr(contains("msk-jra: error:"));
    assert!(!tmp.path().join("blocker/out.sto").exists());
}

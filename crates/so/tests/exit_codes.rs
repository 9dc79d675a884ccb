//! The exit policy of `msk-so` (msk-cli): 2 for bad input with nothing
//! written, 1 for infeasible frames (results written, the shared wording),
//! 1 for an output folder that cannot be created.

use std::path::Path;

use assert_cmd::Command;
use msk_test_support::cli::{fixture, unwritable_output};
use predicates::str::contains;

/// Simulation 1 of the trunk fixture; t = 4 is beyond its muscles
/// (scso's twisted_upright test shows it with a Farkas certificate).
fn trunk(out_dir: &Path) -> Command {
    let mut c = Command::cargo_bin("msk-so").unwrap();
    c.arg("--model")
        .arg(fixture("models/trunk_2joint_12muscle.osim"))
        .arg("--coordinates")
        .arg(fixture("scso/sim1_postures.mot"))
        .arg("--external-loads")
        .arg(fixture("scso/sim1_load.xml"))
        .arg("--no-physiology")
        .arg("--out-dir")
        .arg(out_dir);
    c
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("so");
    Command::cargo_bin("msk-so")
        .unwrap()
        .arg("--model")
        .arg(dir.path().join("missing.osim"))
        .arg("--coordinates")
        .arg(fixture("scso/sim1_postures.mot"))
        .arg("--out-dir")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(contains("msk-so: error:"))
        .stderr(contains("missing.osim"));
    assert!(!out.exists());
}

#[test]
fn infeasible_frames_exit_1_with_the_shared_wording_after_writing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("so");
    trunk(&out).assert().code(1).stderr(contains(
        "frame(s) infeasible; least-violating results written",
    ));
    let written = std::fs::read_dir(&out).unwrap().count();
    assert!(written > 0, "the least-violating results are written");
    trunk(&out).arg("--allow-infeasible").assert().success();
}

#[test]
fn unwritable_output_exits_1_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = unwritable_output(dir.path(), "so");
    trunk(&out)
        .arg("--allow-infeasible")
        .assert()
        .code(1)
        .stderr(contains("msk-so: error:"));
    assert!(!out.exists());
}

#[test]
fn msk_so_help_and_version_describe_msk_so() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-so")),
        "msk-so",
        "Static optimization",
    );
}

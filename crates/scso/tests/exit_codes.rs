//! The exit policy of `msk-scso` (msk-cli): 2 for bad input with nothing
//! written, 1 for infeasible frames with the wording `msk-so` uses, 1 for
//! an output folder that cannot be created.

use std::path::Path;

use assert_cmd::Command;
use msk_test_support::cli::{fixture, unwritable_output};
use predicates::str::contains;

fn sim1(out_dir: &Path) -> Command {
    let mut c = Command::cargo_bin("msk-scso").unwrap();
    c.arg("--model")
        .arg(fixture("models/trunk_2joint_12muscle.osim"))
        .arg("--coordinates")
        .arg(fixture("scso/sim1_postures.mot"))
        .arg("--external-loads")
        .arg(fixture("scso/sim1_load.xml"))
        .arg("--static")
        .arg("--no-physiology")
        .arg("--out-dir")
        .arg(out_dir);
    c
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scso");
    sim1(&out)
        .args(["--joints", "no_such_joint"])
        .assert()
        .code(2)
        .stderr(contains("msk-scso: error:"));
    assert!(!out.exists());
}

#[test]
fn infeasible_frames_exit_1_with_the_shared_wording() {
    let dir = tempfile::tempdir().unwrap();
    sim1(dir.path())
        .args(["--q", "1"])
        .assert()
        .code(1)
        .stderr(contains("msk-scso: "))
        .stderr(contains(
            "frame(s) infeasible; least-violating results written",
        ));
}

#[test]
fn unwritable_output_exits_1_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = unwritable_output(dir.path(), "scso");
    sim1(&out)
        .args(["--q", "1", "--allow-infeasible"])
        .assert()
        .code(1)
        .stderr(contains("msk-scso: error:"));
    assert!(!out.exists());
}

#[test]
fn msk_scso_help_and_version_describe_msk_scso() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-scso")),
        "msk-scso",
        "Stability-constrained static optimization",
    );
}

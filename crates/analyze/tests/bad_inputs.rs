//! Bad inputs of `msk-model` that must not cost data: an output that is
//! one of the inputs, or a prefix that leaves the output folder, is refused
//! (exit 2) and every file of the run's folder stays as it was.

use assert_cmd::Command;
use msk_test_support::cli::{copy_fixture, Snapshot};
use predicates::str::contains;

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture("models/lifting_75kg.osim", dir.path(), "model.osim");
    copy_fixture("trials/stoop_natural_coordinates.mot", dir.path(), "c.mot");
    dir
}

fn refused(args: &[&str], message: &str) {
    let dir = setup();
    let before = Snapshot::of_dir(dir.path());
    Command::cargo_bin("msk-model")
        .unwrap()
        .current_dir(dir.path())
        .args(args)
        .args(["--model", "model.osim", "--coordinates", "c.mot"])
        .args(["--time", "0", "0.05"])
        .assert()
        .code(2)
        .stderr(contains(message));
    before.assert_unchanged(dir.path());
}

#[test]
fn markers_out_equal_to_the_coordinates_is_refused() {
    refused(
        &["markers", "--out", "c.mot"],
        "msk-model: error: --out c.mot is also the input --coordinates;",
    );
}

#[test]
fn markers_out_equal_to_the_model_is_refused() {
    refused(
        &["markers", "--out", "model.osim"],
        "--out model.osim is also the input --model",
    );
}

#[test]
fn a_prefix_leaving_the_folder_is_refused() {
    refused(
        &["body-kinematics", "--prefix", "../x", "--out-dir", "out"],
        "expected a file-name prefix without path separators",
    );
}

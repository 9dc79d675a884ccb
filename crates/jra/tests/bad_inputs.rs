//! Bad inputs of `msk-jra` that must not cost data: an output that is one
//! of the inputs is refused (exit 2) before anything is computed, and every
//! file of the run's folder stays as it was.

use assert_cmd::Command;
use msk_test_support::cli::{copy_fixture, Snapshot};
use predicates::str::contains;

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture("models/lifting_75kg.osim", dir.path(), "model.osim");
    copy_fixture("trials/stoop_natural_coordinates.mot", dir.path(), "c.mot");
    // Any storage file: the run is refused before the forces are read.
    copy_fixture("trials/stoop_natural_grf.mot", dir.path(), "forces.sto");
    copy_fixture("trials/stoop_natural_grf.xml", dir.path(), "grf.xml");
    copy_fixture(
        "trials/stoop_natural_grf.mot",
        dir.path(),
        "stoop_natural_grf.mot",
    );
    dir
}

fn refused(args: &[&str], message: &str) {
    let dir = setup();
    let before = Snapshot::of_dir(dir.path());
    Command::cargo_bin("msk-jra")
        .unwrap()
        .current_dir(dir.path())
        .args(["--model", "model.osim", "--coordinates", "c.mot"])
        .args(args)
        .assert()
        .code(2)
        .stderr(contains(message));
    before.assert_unchanged(dir.path());
}

#[test]
fn out_equal_to_the_forces_is_refused() {
    refused(
        &["--forces", "forces.sto", "--out", "forces.sto"],
        "msk-jra: error: --out forces.sto is also the input --forces;",
    );
}

#[test]
fn out_equal_to_the_coordinates_is_refused() {
    refused(
        &["--out", "c.mot"],
        "--out c.mot is also the input --coordinates",
    );
}

#[test]
fn out_equal_to_the_model_is_refused() {
    refused(
        &["--out", "model.osim"],
        "--out model.osim is also the input --model",
    );
}

#[test]
fn out_equal_to_the_loads_data_is_refused() {
    refused(
        &[
            "--external-loads",
            "grf.xml",
            "--out",
            "stoop_natural_grf.mot",
        ],
        "is also the input the external loads' <datafile>",
    );
}

#[test]
fn balance_equal_to_the_forces_is_refused() {
    refused(
        &[
            "--forces",
            "forces.sto",
            "--out",
            "jra.sto",
            "--balance",
            "forces.sto",
        ],
        "--balance forces.sto is also the input --forces",
    );
}

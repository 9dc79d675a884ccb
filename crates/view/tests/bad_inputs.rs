//! Bad inputs of `msk-view` that must not cost data: an output that is one
//! of the inputs is refused (exit 2) and the files stay as they were.

use assert_cmd::Command;
use msk_test_support::cli::{copy_fixture, Snapshot};
use predicates::str::contains;

fn refused(args: &[&str], message: &str) {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture("models/lifting_75kg.osim", dir.path(), "model.osim");
    copy_fixture("trials/stoop_natural_coordinates.mot", dir.path(), "c.mot");
    std::fs::create_dir(dir.path().join("run")).unwrap();
    copy_fixture(
        "trials/stoop_natural_coordinates.mot",
        &dir.path().join("run"),
        "t_ik.mot",
    );
    let before = Snapshot::of_dir(dir.path());
    Command::cargo_bin("msk-view")
        .unwrap()
        .current_dir(dir.path())
        .args(args)
        .assert()
        .code(2)
        .stderr(contains(message));
    before.assert_unchanged(dir.path());
}

#[test]
fn mcap_out_over_the_coordinates_is_refused() {
    refused(
        &[
            "mcap",
            "--model",
            "model.osim",
            "--coordinates",
            "c.mot",
            "--out",
            "c.mot",
        ],
        "--out c.mot is also the input --coordinates",
    );
}

#[test]
fn mcap_out_over_the_model_is_refused() {
    refused(
        &[
            "mcap",
            "--model",
            "model.osim",
            "--coordinates",
            "c.mot",
            "--out",
            "model.osim",
        ],
        "--out model.osim is also the input --model",
    );
}

#[test]
fn report_out_over_a_file_of_the_trial_is_refused() {
    refused(
        &[
            "report",
            "--dir",
            "run",
            "--trial",
            "t",
            "--out",
            "run/t_ik.mot",
        ],
        "--out run/t_ik.mot is also the input a file of --dir",
    );
}

#[test]
fn msk_view_help_and_version_describe_msk_view() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-view")),
        "msk-view",
        "MCAP for Foxglove",
    );
}

//! Bad inputs of `msk-scale` that must not cost data: an output that is
//! one of the inputs is refused (exit 2) and the files stay as they were.

use assert_cmd::Command;
use msk_test_support::cli::{copy_fixture, Snapshot};
use predicates::str::contains;

#[test]
fn mass_scaling_over_the_model_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture("models/lifting_75kg.osim", dir.path(), "model.osim");
    let before = Snapshot::of_dir(dir.path());
    Command::cargo_bin("msk-scale")
        .unwrap()
        .current_dir(dir.path())
        .args([
            "--model",
            "model.osim",
            "--mass",
            "80",
            "--out",
            "model.osim",
        ])
        .assert()
        .code(2)
        .stderr(contains(
            "msk-scale: error: --out model.osim is also the input --model;",
        ));
    before.assert_unchanged(dir.path());
}

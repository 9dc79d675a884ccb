//! The exit policy (msk-cli) of `msk-scale`: 2 for bad input with nothing
//! written, 1 for an output that cannot be written (no partial file).
//! Mass-only scaling has no computation that can fail on valid input.

use std::path::Path;

use assert_cmd::Command;
use msk_test_support::cli::{fixture, unwritable_output};
use predicates::str::contains;

fn scale(model: &Path, out: &Path) -> Command {
    let mut c = Command::cargo_bin("msk-scale").unwrap();
    c.arg("--model")
        .arg(model)
        .args(["--mass", "80"])
        .arg("--out")
        .arg(out);
    c
}

#[test]
fn bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scaled.osim");
    scale(&dir.path().join("missing.osim"), &out)
        .assert()
        .code(2)
        .stderr(contains("msk-scale: error:"))
        .stderr(contains("missing.osim"));
    assert!(!out.exists());
}

#[test]
fn unwritable_output_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = unwritable_output(dir.path(), "scaled.osim");
    scale(&fixture("models/lifting_75kg.osim"), &out)
        .assert()
        .code(1)
        .stderr(contains("msk-scale: error:"));
    assert!(!out.exists());
}

#[test]
fn msk_scale_help_and_version_describe_msk_scale() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-scale")),
        "msk-scale",
        "Scale a model",
    );
}

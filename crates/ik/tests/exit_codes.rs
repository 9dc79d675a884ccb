//! The exit policy (msk-cli) of `msk-ik`: 2 for bad input with nothing
//! written, 1 for an output that cannot be written (no partial file). The
//! computation failure (no frame solved) needs markers no pose fits, which
//! the solver still reaches a least-squares pose for; not provoked here.

use std::path::Path;

use assert_cmd::Command;
use msk_test_support::cli::{fixture, unwritable_output};
use predicates::str::contains;

fn ik(markers: &Path, out: &Path) -> Command {
    let mut c = Command::cargo_bin("msk-ik").unwrap();
    c.arg("--model")
        .arg(fixture("models/lifting_75kg.osim"))
        .arg("--markers")
        .arg(markers)
        .args(["--time", "0", "0.05"])
        .arg("--out")
        .arg(out);
    c
}

#[test]
fn bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ik.mot");
    ik(&dir.path().join("missing.trc"), &out)
        .assert()
        .code(2)
        .stderr(contains("msk-ik: error:"))
        .stderr(contains("missing.trc"));
    assert!(!out.exists());
}

#[test]
fn unwritable_output_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = unwritable_output(dir.path(), "ik.mot");
    ik(&fixture("trials/stoop_natural_markers.trc"), &out)
        .assert()
        .code(1)
        .stderr(contains("msk-ik: error:"));
    assert!(!out.exists());
}

#[test]
fn msk_ik_help_and_version_describe_msk_ik() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-ik")),
        "msk-ik",
        "Inverse kinematics",
    );
}

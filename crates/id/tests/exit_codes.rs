//! The exit policy (msk-cli) of `msk-id` and `msk-filter-loads`: 2 for bad
//! input with nothing written, 1 for an output that cannot be written (no
//! partial file). Neither has a computation failure a test can provoke
//! from valid inputs (inverse dynamics and the filter are direct).

use std::path::Path;

use assert_cmd::Command;
use msk_test_support::cli::{fixture, unwritable_output};
use predicates::str::contains;

fn id(out: &Path, coordinates: &Path) -> Command {
    let mut c = Command::cargo_bin("msk-id").unwrap();
    c.arg("--model")
        .arg(fixture("models/lifting_75kg.osim"))
        .arg("--coordinates")
        .arg(coordinates)
        .args(["--time", "0", "0.1"])
        .arg("--out")
        .arg(out);
    c
}

#[test]
fn id_bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("id.sto");
    id(&out, &dir.path().join("missing.mot"))
        .assert()
        .code(2)
        .stderr(contains("msk-id: error:"))
        .stderr(contains("missing.mot"));
    assert!(!out.exists());
}

#[test]
fn id_unwritable_output_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = unwritable_output(dir.path(), "id.sto");
    id(&out, &fixture("trials/stoop_natural_coordinates.mot"))
        .assert()
        .code(1)
        .stderr(contains("msk-id: error:"));
    assert!(!out.exists());
}

fn filter_loads(xml: &Path, out: &Path) -> Command {
    let mut c = Command::cargo_bin("msk-filter-loads").unwrap();
    c.arg("--external-loads")
        .arg(xml)
        .args(["--lowpass", "6"])
        .arg("--out")
        .arg(out);
    c
}

#[test]
fn filter_loads_bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.xml");
    filter_loads(&dir.path().join("missing.xml"), &out)
        .assert()
        .code(2)
        .stderr(contains("msk-filter-loads: error:"));
    assert!(!out.exists());
}

#[test]
fn filter_loads_unwritable_output_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = unwritable_output(dir.path(), "f.xml");
    filter_loads(&fixture("trials/stoop_natural_grf.xml"), &out)
        .assert()
        .code(1)
        .stderr(contains("msk-filter-loads: error:"));
    assert!(!out.exists());
}

#[test]
fn msk_id_help_and_version_describe_msk_id() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-id")),
        "msk-id",
        "Inverse dynamics",
    );
}

#[test]
fn msk_filter_loads_help_and_version_describe_msk_filter_loads() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-filter-loads")),
        "msk-filter-loads",
        "Low-pass the data of an ExternalLoads file",
    );
}

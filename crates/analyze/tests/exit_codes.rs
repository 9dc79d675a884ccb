//! The exit policy (msk-cli) of `msk-model`: 2 for bad input with nothing
//! written, 1 for an output that cannot be written (no partial file). Its
//! computations (kinematics, analyses) do not fail on valid input.

use std::path::Path;

use assert_cmd::Command;
use msk_test_support::cli::{fixture, unwritable_output};
use predicates::str::contains;

fn markers(coordinates: &Path, out: &Path) -> Command {
    let mut c = Command::cargo_bin("msk-model").unwrap();
    c.args(["markers", "--model"])
        .arg(fixture("models/lifting_75kg.osim"))
        .arg("--coordinates")
        .arg(coordinates)
        .arg("--out")
        .arg(out);
    c
}

#[test]
fn bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.trc");
    markers(&dir.path().join("missing.mot"), &out)
        .assert()
        .code(2)
        .stderr(contains("msk-model: error:"))
        .stderr(contains("missing.mot"));
    assert!(!out.exists());
}

#[test]
fn unwritable_output_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = unwritable_output(dir.path(), "m.trc");
    markers(&fixture("trials/stoop_natural_coordinates.mot"), &out)
        .assert()
        .code(1)
        .stderr(contains("msk-model: error:"));
    assert!(!out.exists());
}

#[test]
fn inspect_into_a_closed_pipe_is_not_an_error() {
    use std::process::{Command as Std, Stdio};
    let mut child = Std::new(assert_cmd::cargo::cargo_bin("msk-model"))
        .args(["inspect", "--json"])
        .arg(fixture("models/lifting_75kg.osim"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn msk_model_help_and_version_describe_msk_model() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-model")),
        "msk-model",
        "Inspect OpenSim models",
    );
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_device_is_a_failure_not_a_panic() {
    // `msk-model inspect --json > /dev/full`: exit 1, the error named.
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_msk-model"))
        .arg("inspect")
        .arg(msk_test_support::cli::fixture("models/lifting_75kg.osim"))
        .arg("--json")
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.starts_with("msk-model: error: "), "{stderr}");
}

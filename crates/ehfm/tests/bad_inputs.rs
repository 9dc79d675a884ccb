//! Bad inputs of `msk-ehfm` that must not cost data or give wrong numbers:
//! an output that is one of the inputs is refused (exit 2), and so are a
//! box mass <= 0 and a `--one-hand` other than r or l; the files stay as
//! they were.

use assert_cmd::Command;
use msk_test_support::cli::{copy_fixture, Snapshot};
use predicates::str::contains;

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture("models/lifting_75kg.osim", dir.path(), "model.osim");
    copy_fixture("trials/stoop_natural_markers.trc", dir.path(), "m.trc");
    copy_fixture("trials/stoop_natural_coordinates.mot", dir.path(), "c.mot");
    copy_fixture("trials/stoop_natural_grf.xml", dir.path(), "grf.xml");
    copy_fixture(
        "trials/stoop_natural_grf.mot",
        dir.path(),
        "stoop_natural_grf.mot",
    );
    dir
}

fn refused(dir: &tempfile::TempDir, args: &[&str], message: &str) {
    let before = Snapshot::of_dir(dir.path());
    Command::cargo_bin("msk-ehfm")
        .unwrap()
        .current_dir(dir.path())
        .args(args)
        .assert()
        .code(2)
        .stderr(contains(message));
    before.assert_unchanged(dir.path());
}

const COMMON: [&str; 4] = ["--model", "model.osim", "--markers", "m.trc"];

#[test]
fn a_negative_box_mass_is_refused() {
    let dir = setup();
    let mut args = vec!["approach1"];
    args.extend(COMMON);
    args.extend(["--out", "a1", "--box-mass=-10"]);
    refused(&dir, &args, "expected a number > 0, found -10");
}

#[test]
fn a_zero_box_mass_is_refused() {
    let dir = setup();
    let mut args = vec!["approach2"];
    args.extend(COMMON);
    args.extend(["--out", "a2", "--box-mass=0"]);
    refused(&dir, &args, "--box-mass");
}

#[test]
fn an_unknown_hand_is_refused() {
    let dir = setup();
    let mut args = vec!["approach1"];
    args.extend(COMMON);
    args.extend(["--out", "a1", "--one-hand", "x"]);
    refused(&dir, &args, "expected r or l, found \"x\"");
}

#[test]
fn approach1_over_the_grf_data_is_refused() {
    // --out . puts external_loads.mot beside the inputs; the force-plate
    // data named external_loads.mot would be replaced.
    let dir = setup();
    std::fs::rename(
        dir.path().join("stoop_natural_grf.mot"),
        dir.path().join("external_loads.mot"),
    )
    .unwrap();
    let xml = std::fs::read_to_string(dir.path().join("grf.xml")).unwrap();
    std::fs::write(
        dir.path().join("grf.xml"),
        xml.replace("stoop_natural_grf.mot", "external_loads.mot"),
    )
    .unwrap();
    let mut args = vec!["approach1"];
    args.extend(COMMON);
    args.extend(["--out", ".", "--grf", "grf.xml"]);
    refused(&dir, &args, "./external_loads.mot is also the input --grf");
}

#[test]
fn approach3_over_the_coordinates_is_refused() {
    let dir = setup();
    std::fs::rename(dir.path().join("c.mot"), dir.path().join("model_ik.osim")).unwrap();
    let mut args = vec!["approach3"];
    args.extend(COMMON);
    args.extend(["--out", ".", "--coordinates", "model_ik.osim"]);
    refused(&dir, &args, "is also the input --coordinates");
}

#[test]
fn compare_over_an_approach_table_is_refused() {
    let dir = setup();
    std::fs::create_dir(dir.path().join("a1")).unwrap();
    copy_fixture(
        "trials/stoop_natural_coordinates.mot",
        &dir.path().join("a1"),
        "jra.sto",
    );
    refused(
        &dir,
        &[
            "compare",
            "--trial",
            "t",
            "--dir",
            ".",
            "--approaches",
            "1",
            "--window",
            "0",
            "1",
            "--out",
            "a1/jra.sto",
        ],
        "--out a1/jra.sto is also the input a file of --dir",
    );
}

#[test]
fn msk_ehfm_help_and_version_describe_msk_ehfm() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-ehfm")),
        "msk-ehfm",
        "hand-load (EHF&M)",
    );
}

#[test]
fn cycle_writes_its_phases_into_out_and_survives_a_closed_pipe() {
    // `msk-ehfm cycle --out DIR` says the folder is created: it holds the
    // phases printed. `| head -1`: the reader gone is no panic.
    let dir = setup();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_msk-ehfm"))
        .current_dir(dir.path())
        .arg("cycle")
        .args(COMMON)
        .args(["--out", "cyc"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let phases = std::fs::read_to_string(dir.path().join("cyc/phases.txt")).unwrap();
    assert!(
        phases.lines().any(|l| l.starts_with("handling ")),
        "{phases}"
    );
}

//! Bad inputs of `msk-scso` that must not cost data: a prefix that leaves
//! the output folder and an output that is one of the inputs are refused
//! (exit 2) before anything is computed, and a failed write leaves the
//! folder's earlier five files as they were.

use assert_cmd::Command;
use msk_test_support::cli::{copy_fixture, Snapshot};
use predicates::str::contains;

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture(
        "models/trunk_2joint_12muscle.osim",
        dir.path(),
        "model.osim",
    );
    copy_fixture("scso/sim1_postures.mot", dir.path(), "q.mot");
    copy_fixture("scso/sim1_load.xml", dir.path(), "load.xml");
    copy_fixture("scso/sim1_load.mot", dir.path(), "sim1_load.mot");
    std::fs::create_dir(dir.path().join("out")).unwrap();
    dir
}

fn scso(dir: &std::path::Path) -> Command {
    let mut c = Command::cargo_bin("msk-scso").unwrap();
    c.current_dir(dir)
        .args(["--model", "model.osim", "--coordinates", "q.mot"])
        .args([
            "--external-loads",
            "load.xml",
            "--static",
            "--no-physiology",
        ])
        .args(["--allow-infeasible", "--out-dir", "out"]);
    c
}

#[test]
fn a_prefix_leaving_the_folder_is_refused() {
    let dir = setup();
    let before = Snapshot::of_dir(dir.path());
    scso(dir.path())
        .args(["--prefix", "../x"])
        .assert()
        .code(2)
        .stderr(contains("msk-scso: error: --prefix \"../x\""));
    before.assert_unchanged(dir.path());
}

#[test]
fn an_output_equal_to_the_loads_data_is_refused() {
    let dir = setup();
    std::fs::rename(
        dir.path().join("sim1_load.mot"),
        dir.path().join("out/p_SCSO_stability.sto"),
    )
    .unwrap();
    let xml = std::fs::read_to_string(dir.path().join("load.xml")).unwrap();
    std::fs::write(
        dir.path().join("load.xml"),
        xml.replace("sim1_load.mot", "out/p_SCSO_stability.sto"),
    )
    .unwrap();
    let before = Snapshot::of_dir(dir.path());
    scso(dir.path())
        .args(["--prefix", "p"])
        .assert()
        .code(2)
        .stderr(contains("is also the input the external loads' <datafile>"));
    before.assert_unchanged(dir.path());
}

#[test]
fn a_failed_write_leaves_the_earlier_set() {
    let dir = setup();
    scso(dir.path()).args(["--prefix", "p"]).assert().code(0);
    let out = dir.path().join("out");
    std::fs::remove_file(out.join("p_SO_activation.sto")).unwrap();
    std::fs::create_dir(out.join("p_SO_activation.sto")).unwrap();
    let before = Snapshot::of_dir(dir.path());
    scso(dir.path())
        .args(["--prefix", "p"])
        .assert()
        .code(1)
        .stderr(contains("p_SO_activation.sto"));
    before.assert_unchanged(dir.path());
}

//! Bad inputs of `msk-so` that must not cost data: a prefix that leaves the
//! output folder and an output that is one of the inputs are refused (exit
//! 2) before anything is computed, and a run that fails while writing
//! leaves the folder's earlier set as it was (the set is written as a
//! unit, msk_formats::atomic::FileSet).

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

fn so(dir: &std::path::Path) -> Command {
    let mut c = Command::cargo_bin("msk-so").unwrap();
    c.current_dir(dir)
        .args(["--model", "model.osim", "--coordinates", "q.mot"])
        .args(["--external-loads", "load.xml", "--no-physiology"])
        .args(["--allow-infeasible", "--out-dir", "out"]);
    c
}

#[test]
fn a_prefix_leaving_the_folder_is_refused() {
    for prefix in ["../x", "a/b", ".."] {
        let dir = setup();
        let before = Snapshot::of_dir(dir.path());
        so(dir.path())
            .args(["--prefix", prefix])
            .assert()
            .code(2)
            .stderr(contains(format!("msk-so: error: --prefix {prefix:?}")));
        before.assert_unchanged(dir.path());
    }
}

#[test]
fn an_output_equal_to_the_coordinates_is_refused() {
    let dir = setup();
    std::fs::rename(
        dir.path().join("q.mot"),
        dir.path().join("out/p_StaticOptimization_force.sto"),
    )
    .unwrap();
    let before = Snapshot::of_dir(dir.path());
    Command::cargo_bin("msk-so")
        .unwrap()
        .current_dir(dir.path())
        .args(["--model", "model.osim"])
        .args(["--coordinates", "out/p_StaticOptimization_force.sto"])
        .args(["--no-physiology", "--out-dir", "out", "--prefix", "p"])
        .assert()
        .code(2)
        .stderr(contains("is also the input --coordinates"));
    before.assert_unchanged(dir.path());
}

#[test]
fn a_failed_write_leaves_the_earlier_set() {
    let dir = setup();
    so(dir.path()).args(["--prefix", "p"]).assert().code(0);
    let out = dir.path().join("out");
    let force = out.join("p_StaticOptimization_force.sto");
    let good = std::fs::read(&force).unwrap();
    // The next run differs (another exponent) and cannot write its
    // diagnostics (a folder is in the way): it must not replace the others.
    std::fs::remove_file(out.join("p_StaticOptimization_diagnostics.sto")).unwrap();
    std::fs::create_dir(out.join("p_StaticOptimization_diagnostics.sto")).unwrap();
    let before = Snapshot::of_dir(dir.path());
    so(dir.path())
        .args(["--prefix", "p", "--exponent", "3"])
        .assert()
        .code(1)
        .stderr(contains("p_StaticOptimization_diagnostics.sto"));
    before.assert_unchanged(dir.path());
    assert_eq!(std::fs::read(&force).unwrap(), good);
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".msk"))
        .collect();
    assert!(leftovers.is_empty(), "temporaries left: {leftovers:?}");
}

//! `msk-so --solver`: the dual active set (the default), the interior
//! point and clarabel give the same activations on arm26's setup (exact
//! optimum; the interior points stop within 1e-6 of it), and an unknown
//! name is a usage error (exit code 2, nothing written).

use assert_cmd::Command;
use msk_formats::read_storage;
use msk_test_support::reference::reference_file;
use predicates::str::contains;

#[test]
fn solvers_agree_and_unknown_name_is_refused() {
    let Some(dir) = reference_file(
        "solvers_agree_and_unknown_name_is_refused",
        "opensim-core/staticopt_arm26",
    ) else {
        return;
    };
    let setup = dir.join("arm26_Setup_StaticOptimization.xml");
    let tmp = tempfile::tempdir().unwrap();
    let run = |solver: &str| {
        let out = tmp.path().join(solver);
        Command::cargo_bin("msk-so")
            .unwrap()
            .arg("--setup")
            .arg(&setup)
            .args(["--solver", solver, "--out-dir"])
            .arg(&out)
            .assert()
            .success();
        let file = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.to_string_lossy().ends_with("_activation.sto"))
            .unwrap();
        read_storage(&file).unwrap()
    };
    let dual = run("dual");
    for other in ["auto", "ipm", "clarabel"] {
        let t = run(other);
        assert_eq!(t.labels, dual.labels);
        assert_eq!(t.nrows(), dual.nrows());
        for i in 0..t.nrows() {
            for (a, b) in t.row(i).iter().zip(dual.row(i)) {
                assert!((a - b).abs() < 1e-6, "{other} row {i}: {a} vs {b}");
            }
        }
    }
    let out = tmp.path().join("bad");
    Command::cargo_bin("msk-so")
        .unwrap()
        .arg("--setup")
        .arg(&setup)
        .args(["--solver", "simplex", "--out-dir"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(contains("simplex"));
    assert!(!out.exists());
}

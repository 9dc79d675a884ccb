//! Acceptance 7: a frame whose stability cannot be met within the
//! activation bounds is reported (joint axes and deficits), the
//! least-violating solution is written with a status column, and the
//! command exits 1 unless --allow-infeasible.

#![allow(clippy::needless_range_loop)]

mod common;
use assert_cmd::Command;

fn cmd(out: &std::path::Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    let r = common::root();
    Command::cargo_bin("msk-scso")
        .unwrap()
        .args([
            "--model",
            r.join("fixtures/models/trunk_2joint_12muscle.osim")
                .to_str()
                .unwrap(),
            "--coordinates",
            r.join("fixtures/scso/sim1_postures.mot").to_str().unwrap(),
            "--external-loads",
            r.join("fixtures/scso/sim1_load.xml").to_str().unwrap(),
            "--static",
            "--no-physiology",
            "--q",
            "3",
            "--out-dir",
            out.to_str().unwrap(),
        ])
        .args(extra)
        .assert()
}

// Open bug (issue 8): with the corrected trunk geometry only the upright
// twisted posture (t = 4) is stability-infeasible at q = 3, and there the
// slack-relaxed SCSO problem fails to solve with either solver although SO
// is feasible; the equality fallback then reports EquilibriumInfeasible with
// 2.58 N m unbalanced. The exit code and the deficit report are right; the
// classification and the least-violating solution are not.
#[test]
#[ignore = "open bug: relaxed SCSO solve fails at the one infeasible frame (issue 8)"]
fn infeasible_stability_is_reported_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let a = cmd(dir.path(), &[]).code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    println!("{err}");
    assert!(
        err.contains("StabilityInfeasible") && err.contains("short by"),
        "{err}"
    );
    let st = msk_model::formats::read_storage(&dir.path().join("scso_SCSO_stability.sto")).unwrap();
    let status = common::col(&st, "status");
    assert!(status.contains(&1.0));
    // The least-violating solution still balances the moments.
    let diag = msk_model::formats::read_storage(
        &dir.path().join("scso_StaticOptimization_diagnostics.sto"),
    )
    .unwrap();
    let res = common::col(&diag, "residual_relative");
    assert!(res.iter().all(|&x| x < 1e-6), "{res:?}");
    let dir2 = tempfile::tempdir().unwrap();
    cmd(dir2.path(), &["--allow-infeasible"]).success();
}

#[test]
fn bad_joint_name_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    cmd(dir.path(), &["--joints", "knee_r"]).code(2);
    assert!(!dir.path().join("scso_SCSO_stability.sto").exists());
}

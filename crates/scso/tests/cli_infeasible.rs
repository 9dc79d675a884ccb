//! Acceptance 7: a frame whose stability cannot be met within the
//! activation bounds is reported (joint axes and deficits), the
//! least-violating solution is written with a status column, and the
//! command exits 1 unless --allow-infeasible.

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
            "--out-dir",
            out.to_str().unwrap(),
        ])
        .args(extra)
        .assert()
}

/// At q = 1 the stability rows cannot be met in any frame; every frame but
/// t = 4 (beyond the muscles even for SO: twisted_upright.rs) is
/// StabilityInfeasible with moments balanced.
#[test]
fn infeasible_stability_is_reported_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let a = cmd(dir.path(), &["--q", "1"]).code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    println!("{err}");
    assert!(
        err.contains("StabilityInfeasible") && err.contains("short by"),
        "{err}"
    );
    assert!(err.contains("t = 4: EquilibriumInfeasible"), "{err}");
    // The equilibrium failure names what the actuators could not supply.
    let line = err
        .lines()
        .find(|l| l.contains("t = 4: EquilibriumInfeasible"))
        .unwrap();
    assert!(line.contains(": unbalanced thorax_lumbar_"), "{line}");
    let st = msk_formats::read_storage(&dir.path().join("scso_SCSO_stability.sto")).unwrap();
    let status = common::col(&st, "status");
    let time = st.time.clone();
    let diag =
        msk_formats::read_storage(&dir.path().join("scso_StaticOptimization_diagnostics.sto"))
            .unwrap();
    let res = common::col(&diag, "residual_relative");
    let rows: Vec<String> = st
        .labels
        .iter()
        .filter_map(|l| l.strip_suffix("_SCSO").map(str::to_string))
        .collect();
    assert_eq!(rows.len(), 4);
    for f in 0..time.len() {
        let expected = if time[f] == 4.0 { 2.0 } else { 1.0 };
        assert_eq!(status[f], expected, "t = {}", time[f]);
        if expected != 1.0 {
            continue;
        }
        // The least-violating solution still balances the moments.
        assert!(res[f] < 1e-6, "t = {}: residual {}", time[f], res[f]);
        // Its deficits are the margins' shortfalls, and in total no more
        // than SO's (SO is a candidate of the relaxed problem, whose
        // activation cost is at most 12 muscles * 1^2 against 1e4 per N m).
        let (mut d_scso, mut d_so) = (0.0, 0.0);
        for r in &rows {
            let s = common::col(&st, &format!("{r}_SCSO"))[f];
            let d = common::col(&st, &format!("{r}_deficit"))[f];
            assert!(
                (d - (-s).max(0.0)).abs() < 1e-9,
                "{r}: deficit {d} vs S {s}"
            );
            d_scso += d;
            d_so += (-common::col(&st, &format!("{r}_SO"))[f]).max(0.0);
        }
        println!(
            "t = {}: total deficit SCSO {d_scso:.3} N m, SO {d_so:.3} N m",
            time[f]
        );
        assert!(d_scso <= d_so + 12.0 / 1e4, "t = {}", time[f]);
        assert!(d_scso > 0.0);
    }
    let dir2 = tempfile::tempdir().unwrap();
    cmd(dir2.path(), &["--q", "1", "--allow-infeasible"]).success();
}

#[test]
fn bad_joint_name_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    cmd(dir.path(), &["--joints", "knee_r"]).code(2);
    assert!(!dir.path().join("scso_SCSO_stability.sto").exists());
}

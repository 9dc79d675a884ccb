//! Which joints msk-scso stabilizes on the lifting model: a named joint
//! that no muscle crosses is refused before solving (exit 2, nothing
//! written), and when the default selection includes joints whose crossing
//! muscles cannot stiffen them (the hips, crossed by the psoas only), the
//! infeasibility report names those rows, their muscles and the `--joints`
//! that leaves them out, and that suggestion is feasible.

mod common;
use assert_cmd::Command;

fn scso(out: &std::path::Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    let r = common::root();
    let path = |p: &str| r.join(p).to_str().unwrap().to_string();
    Command::cargo_bin("msk-scso")
        .unwrap()
        .args(["--model", &path("fixtures/models/lifting_75kg.osim")])
        .args([
            "--coordinates",
            &path("fixtures/trials/stoop_natural_coordinates.mot"),
        ])
        .args([
            "--external-loads",
            &path("fixtures/trials/stoop_natural_grf.xml"),
        ])
        .args([
            "--actuators",
            &path("tools/pipeline/residual_actuators.xml"),
        ])
        .args(["--lowpass", "6", "--time", "1", "1.04"])
        .args(["--out-dir", out.to_str().unwrap()])
        .args(extra)
        .assert()
}

#[test]
fn a_joint_no_muscle_crosses_is_refused_before_solving() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let a = scso(&out, &["--joints", "L5_S1,knee_r"]).code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("msk-scso: error: --joints: no muscle of model \"lifting_75kg\" crosses joint \"knee_r\""),
        "{err}"
    );
    assert!(
        err.contains("\"hip_r\""),
        "the joints muscles cross are listed: {err}"
    );
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn rows_short_in_every_frame_are_named_with_their_muscles_and_a_feasible_selection() {
    let dir = tempfile::tempdir().unwrap();
    let a = scso(&dir.path().join("default"), &[]).code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    let hint = err
        .lines()
        .find(|l| l.contains("short in all"))
        .unwrap_or_else(|| panic!("no hint line in {err}"));
    for row in ["hip_r_x", "hip_r_z", "hip_l_x", "hip_l_z"] {
        assert!(hint.contains(row), "{hint}");
    }
    assert!(hint.contains("hip_r by 5 muscle(s): PS_L1_r"), "{hint}");
    let joints = hint
        .split("--joints ")
        .nth(1)
        .unwrap_or_else(|| panic!("no --joints suggestion in {hint}"));
    assert_eq!(joints, "L5_S1,L4_L5,L3_L4,L2_L3,L1_L2");
    // The suggestion, run as given, solves every frame.
    scso(&dir.path().join("lumbar"), &["--joints", joints]).code(0);
}

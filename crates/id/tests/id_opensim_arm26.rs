//! OpenSim's testID `testArm26`: the arm26 setup (6 Hz filter, muscles
//! excluded) reproduces `std_arm26_InverseDynamics.sto` within 1e-2 RMS per
//! column (OpenSim's tolerance), through the command-line tool.

use assert_cmd::Command;
use msk_formats::compare::compare_column_rms;
use msk_formats::read_storage;
use msk_test_support::reference::reference_file;

#[test]
fn arm26_setup_reproduces_opensim() {
    let test = "arm26_setup_reproduces_opensim";
    let Some(setup) = reference_file(
        test,
        "opensim-core/inversedynamics/arm26_Setup_InverseDynamics.xml",
    ) else {
        return;
    };
    let Some(std_path) = reference_file(
        test,
        "opensim-core/inversedynamics/std_arm26_InverseDynamics.sto",
    ) else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("arm26_InverseDynamics.sto");
    Command::cargo_bin("msk-id")
        .expect("binary")
        .arg("--setup")
        .arg(&setup)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let result = read_storage(&out).expect("result");
    let standard = read_storage(&std_path).expect("standard");
    assert_eq!(
        result.labels,
        ["r_shoulder_elev_moment", "r_elbow_flex_moment"]
    );
    let rms = compare_column_rms(&result, &standard);
    assert_eq!(rms.len(), 2);
    for (label, r) in &rms {
        eprintln!("arm26 {label}: RMS {r:.3e} (tolerance 1e-2)");
        assert!(*r < 1e-2, "{label}: RMS {r}");
    }
    eprintln!(
        "arm26: {} frames from {} to {}",
        result.nrows(),
        result.time[0],
        result.time[result.nrows() - 1]
    );
}

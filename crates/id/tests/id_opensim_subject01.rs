//! OpenSim's testID `testGait`: subject01 with ground reactions (6 Hz
//! filter, muscles excluded) reproduces `std_subject01_InverseDynamics.sto`
//! within 2.0 RMS per column (OpenSim's tolerance). Every column's figure is
//! printed; columns above 0.1 are listed.

use assert_cmd::Command;
use msk_formats::compare::compare_column_rms;
use msk_formats::read_storage;
use msk_test_support::reference::reference_file;

#[test]
fn subject01_setup_reproduces_opensim() {
    let test = "subject01_setup_reproduces_opensim";
    let Some(setup) = reference_file(
        test,
        "opensim-core/inversedynamics/subject01_Setup_InverseDynamics.xml",
    ) else {
        return;
    };
    let Some(std_path) = reference_file(
        test,
        "opensim-core/inversedynamics/std_subject01_InverseDynamics.sto",
    ) else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("subject01_InverseDynamics.sto");
    let residuals = dir.path().join("residuals.sto");
    Command::cargo_bin("msk-id")
        .expect("binary")
        .arg("--setup")
        .arg(&setup)
        .arg("--out")
        .arg(&out)
        .arg("--residuals")
        .arg(&residuals)
        .assert()
        .success();
    let result = read_storage(&out).expect("result");
    let standard = read_storage(&std_path).expect("standard");
    // The standard was written by OpenSim 2.x, which numbered mobilizers in
    // BodySet order; OpenSim 4 numbers them breadth-first from ground
    // (`model.tree_order`, checked by the model crate). Same columns.
    let (mut ours, mut theirs) = (result.labels.clone(), standard.labels.clone());
    ours.sort();
    theirs.sort();
    assert_eq!(ours, theirs);
    let rms = compare_column_rms(&result, &standard);
    assert_eq!(rms.len(), 23);
    let mut above = Vec::new();
    for (label, r) in &rms {
        eprintln!("subject01 {label}: RMS {r:.4}");
        if *r > 0.1 {
            above.push(label.clone());
        }
    }
    eprintln!("subject01: columns above 0.1: {above:?}");
    for (label, r) in &rms {
        assert!(*r < 2.0, "{label}: RMS {r}");
    }
    assert!(residuals.exists());
}

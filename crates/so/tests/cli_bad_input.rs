//! Bad input to `msk-so`: clear error, exit code 2, nothing written.

use assert_cmd::Command;
use msk_test_support::reference::reference_file;
use predicates::prelude::*;
use predicates::str::contains;

fn gait10dof(test: &str) -> Option<std::path::PathBuf> {
    reference_file(test, "opensim-core/staticopt_gait10dof_spring")
}

#[test]
fn actuator_file_naming_a_missing_coordinate() {
    let Some(dir) = gait10dof("actuator_file_naming_a_missing_coordinate") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(dir.join("gait10dof_Actuators_weak.xml")).unwrap();
    let bad = tmp.path().join("acts.xml");
    std::fs::write(
        &bad,
        text.replace("ankle_angle_l</coordinate>", "ankle_l</coordinate>"),
    )
    .unwrap();
    let out = tmp.path().join("out");
    Command::cargo_bin("msk-so")
        .unwrap()
        .args(["--model"])
        .arg(dir.join("subject01_adjusted_spring.osim"))
        .arg("--coordinates")
        .arg(dir.join("walk_subject01_Kinematics_q.sto"))
        .arg("--actuators")
        .arg(&bad)
        .arg("--replace-force-set")
        .arg("--out-dir")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(contains("acts.xml").and(contains("ankle_l")));
    assert!(!out.exists());
}

#[test]
fn motion_missing_a_coordinate_that_muscles_cross() {
    let Some(dir) = gait10dof("motion_missing_a_coordinate_that_muscles_cross") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let mut t = msk_formats::read_storage(&dir.join("walk_subject01_Kinematics_q.sto")).unwrap();
    let k = t.column_index("knee_angle_r").unwrap();
    let nc = t.ncols();
    let data: Vec<f64> = (0..t.nrows())
        .flat_map(|i| (0..nc).filter(|&j| j != k).map(move |j| (i, j)))
        .map(|(i, j)| t.data[i * nc + j])
        .collect();
    t.labels.remove(k);
    t.data = data;
    let mot = tmp.path().join("q.sto");
    msk_formats::write_storage(&mot, &t, &Default::default()).unwrap();
    let out = tmp.path().join("out");
    Command::cargo_bin("msk-so")
        .unwrap()
        .arg("--model")
        .arg(dir.join("subject01_adjusted_spring.osim"))
        .arg("--coordinates")
        .arg(&mot)
        .arg("--out-dir")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(contains("knee_angle_r"));
    assert!(!out.exists());
}

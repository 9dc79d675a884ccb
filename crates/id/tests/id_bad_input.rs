//! Bad input gives a clear error naming the file and what was expected,
//! exit code 2, and no output file.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use msk_test_support::reference::reference_file;
use predicates::str::contains;

fn id_dir(test: &str) -> Option<PathBuf> {
    reference_file(test, "opensim-core/inversedynamics/arm26.osim")
        .map(|p| p.parent().expect("folder").to_path_buf())
}

fn run_fails(args: &[&std::ffi::OsStr], out: &Path, expect: &[&str]) {
    let mut cmd = Command::cargo_bin("msk-id").expect("binary");
    cmd.args(args).arg("--out").arg(out);
    let mut assert = cmd.assert().failure().code(2);
    for e in expect {
        assert = assert.stderr(contains(*e));
    }
    assert!(!out.exists(), "{} was written", out.display());
}

#[test]
fn missing_coordinate_column() {
    let Some(dir) = id_dir("missing_coordinate_column") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("temp");
    let text = std::fs::read_to_string(dir.join("arm26_InverseKinematics.mot")).expect("mot");
    let broken = text.replacen("r_elbow_flex", "r_elbow_flexion", 1);
    let mot = tmp.path().join("broken.mot");
    std::fs::write(&mot, broken).expect("write");
    let out = tmp.path().join("out.sto");
    run_fails(
        &[
            "--model".as_ref(),
            dir.join("arm26.osim").as_os_str(),
            "--coordinates".as_ref(),
            mot.as_os_str(),
        ],
        &out,
        &[
            "broken.mot",
            "r_elbow_flex",
            "expected one column per coordinate",
        ],
    );
}

fn loads_file(dir: &Path, tmp: &Path, body: &str, force_id: &str) -> PathBuf {
    let xml = format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><ExternalLoads name="loads"><objects>
<ExternalForce name="RightForce"><applied_to_body>{body}</applied_to_body>
<force_expressed_in_body>ground</force_expressed_in_body><point_expressed_in_body>ground</point_expressed_in_body>
<force_identifier>{force_id}</force_identifier><point_identifier>ground_force_p</point_identifier>
<torque_identifier>ground_torque</torque_identifier></ExternalForce>
</objects><groups/><datafile>{}</datafile></ExternalLoads></OpenSimDocument>"#,
        dir.join("subject01_walk1_grf.mot").display()
    );
    let path = tmp.join("loads.xml");
    std::fs::write(&path, xml).expect("write");
    path
}

fn subject01_args(dir: &Path, loads: &Path) -> Vec<std::ffi::OsString> {
    vec![
        "--model".into(),
        dir.join("subject01.osim").into(),
        "--coordinates".into(),
        dir.join("subject01_walk1_ik.mot").into(),
        "--external-loads".into(),
        loads.into(),
        "--time".into(),
        "0.5".into(),
        "0.6".into(),
        "--exclude".into(),
        "Muscles".into(),
    ]
}

#[test]
fn external_force_on_unknown_body() {
    let Some(dir) = id_dir("external_force_on_unknown_body") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("temp");
    let loads = loads_file(&dir, tmp.path(), "calcaneus_r", "ground_force_v");
    let args = subject01_args(&dir, &loads);
    let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    run_fails(
        &args,
        &tmp.path().join("out.sto"),
        &["loads.xml", "calcaneus_r", "is not a body"],
    );
}

#[test]
fn external_force_with_missing_data_column() {
    let Some(dir) = id_dir("external_force_with_missing_data_column") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("temp");
    let loads = loads_file(&dir, tmp.path(), "calcn_r", "ground_force_w");
    let args = subject01_args(&dir, &loads);
    let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    run_fails(
        &args,
        &tmp.path().join("out.sto"),
        &[
            "subject01_walk1_grf.mot",
            "ground_force_w",
            "expected exactly 3 columns",
        ],
    );
}

#[test]
fn time_range_outside_the_data() {
    let Some(dir) = id_dir("time_range_outside_the_data") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("temp");
    let out = tmp.path().join("out.sto");
    run_fails(
        &[
            "--setup".as_ref(),
            dir.join("arm26_Setup_InverseDynamics.xml").as_os_str(),
            "--time".as_ref(),
            "5".as_ref(),
            "6".as_ref(),
        ],
        &out,
        &["arm26_InverseKinematics.mot", "outside the data"],
    );
}

#[test]
fn usage_errors_exit_2() {
    Command::cargo_bin("msk-id")
        .expect("binary")
        .arg("--model")
        .arg("m.osim")
        .assert()
        .failure()
        .code(2)
        .stderr(contains("no coordinates"));
    let tmp = tempfile::tempdir().expect("temp");
    let out = tmp.path().join("out.sto");
    run_fails(
        &[
            "--model".as_ref(),
            tmp.path().join("absent.osim").as_os_str(),
            "--coordinates".as_ref(),
            "q.mot".as_ref(),
        ],
        &out,
        &["absent.osim"],
    );
}

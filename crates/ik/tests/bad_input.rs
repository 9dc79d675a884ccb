//! Acceptance 5: bad input through the `msk-ik` binary. No marker in
//! common and a task naming a missing coordinate are usage errors (exit 2,
//! the message names the file and what was expected, nothing written); a
//! frame with every marker missing is a warning and a skipped frame.

use std::path::PathBuf;

use assert_cmd::Command;
use msk_formats::storage::read_storage;
use msk_formats::trc::{read_trc, write_trc};
use msk_test_support::reference::reference_file;
use predicates::str::contains;

fn inputs(test: &str) -> Option<(PathBuf, PathBuf)> {
    let dir = "opensim-core/inversekinematics";
    Some((
        reference_file(test, &format!("{dir}/subject01_simbody.osim"))?,
        reference_file(test, &format!("{dir}/subject01_synthetic_marker_data.trc"))?,
    ))
}

#[test]
fn no_marker_in_common_is_exit_2() {
    let Some((model, trc)) = inputs("no_marker_in_common_is_exit_2") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut table = read_trc(&trc).expect("trc");
    for (i, n) in table.marker_names.iter_mut().enumerate() {
        *n = format!("Other{i}");
    }
    let renamed = tmp.path().join("renamed.trc");
    write_trc(&renamed, &table).expect("written");
    let out = tmp.path().join("out.mot");
    Command::cargo_bin("msk-ik")
        .expect("binary")
        .args(["--model".as_ref(), model.as_os_str()])
        .args(["--markers".as_ref(), renamed.as_os_str()])
        .args(["--out".as_ref(), out.as_os_str()])
        .assert()
        .code(2)
        .stderr(contains("renamed.trc"))
        .stderr(contains("no tracked marker"));
    assert!(!out.exists(), "nothing is written on error");
}

#[test]
fn task_naming_a_missing_coordinate_is_exit_2() {
    let Some((model, trc)) = inputs("task_naming_a_missing_coordinate_is_exit_2") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("temp dir");
    let tasks = tmp.path().join("tasks.xml");
    std::fs::write(
        &tasks,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="30000">
  <IKTaskSet name="t">
    <objects>
      <IKMarkerTask name="Sternum"><apply>true</apply><weight>1</weight></IKMarkerTask>
      <IKCoordinateTask name="no_such_coordinate"><apply>true</apply><weight>10</weight>
        <value_type>default_value</value_type></IKCoordinateTask>
    </objects>
  </IKTaskSet>
</OpenSimDocument>
"#,
    )
    .expect("tasks written");
    let out = tmp.path().join("out.mot");
    Command::cargo_bin("msk-ik")
        .expect("binary")
        .args(["--model".as_ref(), model.as_os_str()])
        .args(["--markers".as_ref(), trc.as_os_str()])
        .args(["--tasks".as_ref(), tasks.as_os_str()])
        .args(["--out".as_ref(), out.as_os_str()])
        .assert()
        .code(2)
        .stderr(contains("tasks.xml"))
        .stderr(contains("no_such_coordinate"));
    assert!(!out.exists(), "nothing is written on error");
}

#[test]
fn frame_with_every_marker_missing_is_skipped_with_a_warning() {
    let Some((model, trc)) = inputs("frame_with_every_marker_missing_is_skipped_with_a_warning")
    else {
        return;
    };
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut table = read_trc(&trc).expect("trc");
    let nm = table.nmarkers();
    let blank = 5;
    for p in &mut table.positions[blank * nm..(blank + 1) * nm] {
        *p = [f64::NAN; 3];
    }
    // Keep 10 frames to stay quick.
    table.time.truncate(10);
    table.frame_numbers.truncate(10);
    table.positions.truncate(10 * nm);
    let holed = tmp.path().join("holed.trc");
    write_trc(&holed, &table).expect("written");
    let out = tmp.path().join("out.mot");
    let errors = tmp.path().join("errors.sto");
    Command::cargo_bin("msk-ik")
        .expect("binary")
        .args(["--model".as_ref(), model.as_os_str()])
        .args(["--markers".as_ref(), holed.as_os_str()])
        .args(["--out".as_ref(), out.as_os_str()])
        .args(["--marker-errors".as_ref(), errors.as_os_str()])
        .assert()
        .success()
        .stderr(contains("frame 6"))
        .stderr(contains("every tracked marker is missing; frame skipped"));
    let motion = read_storage(&out).expect("motion");
    assert_eq!(motion.nrows(), 9);
    assert!(motion
        .time
        .iter()
        .all(|&t| (t - table.time[blank]).abs() > 1e-9));
    let errs = read_storage(&errors).expect("errors");
    assert_eq!(errs.nrows(), 9);
    // Without a task set every marker of the file is tracked (weight 1);
    // the synthetic data fit to well under a millimetre.
    assert!(errs.column(1).all(|rms| rms < 1e-3));
}

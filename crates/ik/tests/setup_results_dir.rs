//! `msk-ik --setup` creates its results directory when it is missing, as
//! OpenSim's InverseKinematicsTool does (issue 18, defect 7): a setup whose
//! `results_directory` and `output_motion_file` name a folder that does not
//! exist yet writes the motion and the marker-error report there.

use std::path::Path;

use assert_cmd::Command;
use msk_formats::storage::read_storage;

fn fixture(relative: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(relative)
        .display()
        .to_string()
}

#[test]
fn setup_results_directory_is_created_when_missing() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let setup = tmp.path().join("setup.xml");
    let xml = format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <InverseKinematicsTool name="stoop">
    <results_directory>Results/ik</results_directory>
    <model_file>{}</model_file>
    <marker_file>{}</marker_file>
    <time_range>0 0.05</time_range>
    <output_motion_file>Results/ik/stoop_ik.mot</output_motion_file>
    <report_errors>true</report_errors>
  </InverseKinematicsTool>
</OpenSimDocument>
"#,
        fixture("models/lifting_75kg.osim"),
        fixture("trials/stoop_natural_markers.trc"),
    );
    std::fs::write(&setup, xml).expect("setup written");
    let results = tmp.path().join("Results/ik");
    assert!(!results.exists());
    let output = Command::cargo_bin("msk-ik")
        .expect("binary")
        .arg("--setup")
        .arg(&setup)
        .output()
        .expect("ran");
    assert!(
        output.status.success(),
        "msk-ik failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let motion = read_storage(&results.join("stoop_ik.mot")).expect("motion written");
    assert_eq!(motion.nrows(), 7, "0 to 0.05 s at 120 Hz");
    let errors = read_storage(&results.join("stoop_ik_marker_errors.sto")).expect("report");
    assert_eq!(errors.nrows(), motion.nrows());
}

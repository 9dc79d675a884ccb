//! Acceptance 5: bad input gives a clear error, exit code 2, and nothing
//! written: a measurement naming a missing marker, a static trial with no
//! usable frames (time range outside the data; markers never present).

use std::path::Path;

use assert_cmd::Command;
use msk_test_support::reference::reference_file;

/// A ScaleTool setup in `dir` using the reference gait2354 model, with
/// one measurement on `pair`, static trial `trc` and `time_range`.
fn write_setup(
    dir: &Path,
    model: &Path,
    trc: &Path,
    pair: &str,
    range: &str,
) -> std::path::PathBuf {
    let text = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000">
  <ScaleTool name="bad">
    <mass>70</mass>
    <GenericModelMaker><model_file>{model}</model_file><marker_set_file>{markers}</marker_set_file></GenericModelMaker>
    <ModelScaler>
      <scaling_order>measurements</scaling_order>
      <MeasurementSet><objects>
        <Measurement name="torso"><apply>true</apply>
          <MarkerPairSet><objects><MarkerPair><markers>{pair}</markers></MarkerPair></objects></MarkerPairSet>
          <BodyScaleSet><objects><BodyScale name="torso"><axes>X Y Z</axes></BodyScale></objects></BodyScaleSet>
        </Measurement>
      </objects></MeasurementSet>
      <marker_file>{trc}</marker_file>
      <time_range>{range}</time_range>
      <preserve_mass_distribution>true</preserve_mass_distribution>
      <output_model_file>scaled.osim</output_model_file>
      <output_scale_file>scales.xml</output_scale_file>
    </ModelScaler>
    <MarkerPlacer>
      <apply>true</apply>
      <marker_file>{trc}</marker_file>
      <time_range>{range}</time_range>
      <output_model_file>placed.osim</output_model_file>
      <output_marker_file>markers.xml</output_marker_file>
    </MarkerPlacer>
  </ScaleTool>
</OpenSimDocument>
"#,
        model = model.display(),
        markers = model
            .with_file_name("gait2354_Scale_MarkerSet.xml")
            .display(),
        trc = trc.display()
    );
    let path = dir.join("setup.xml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Run `msk-scale --setup` and check exit 2, the message, and that the
/// folder holds only what was there before.
fn expect_bad(dir: &Path, setup: &Path, needles: &[&str]) {
    let before: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let out = Command::cargo_bin("msk-scale")
        .unwrap()
        .arg("--setup")
        .arg(setup)
        .arg("--out")
        .arg(dir.join("final.osim"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprintln!("{stderr}");
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "message lacks {n:?}: {stderr}");
    }
    let after: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(before, after, "files were written");
}

fn inputs(name: &str) -> Option<(std::path::PathBuf, std::path::PathBuf)> {
    let model = reference_file(name, "opensim-core/scale_gait2354/gait2354_simbody.osim")?;
    let trc = reference_file(name, "opensim-core/scale_gait2354/subject01_static.trc")?;
    Some((model, trc))
}

#[test]
fn measurement_naming_a_missing_marker_is_an_error() {
    let Some((model, trc)) = inputs("measurement_naming_a_missing_marker_is_an_error") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    // gait2354's own markers do not include "No.Such.Marker".
    let setup = write_setup(tmp.path(), &model, &trc, "V.Sacral No.Such.Marker", "1 2");
    expect_bad(
        tmp.path(),
        &setup,
        &["torso", "No.Such.Marker", "not in model"],
    );
}

#[test]
fn time_range_outside_the_static_trial_is_an_error() {
    let Some((model, trc)) = inputs("time_range_outside_the_static_trial_is_an_error") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let setup = write_setup(tmp.path(), &model, &trc, "R.ASIS L.ASIS", "10 20");
    expect_bad(tmp.path(), &setup, &["no frame", "10 to 20"]);
}

#[test]
fn markers_never_present_is_an_error() {
    let Some((model, _)) = inputs("markers_never_present_is_an_error") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    // Two frames; L.ASIS is missing in both.
    let trc = tmp.path().join("static.trc");
    std::fs::write(
        &trc,
        "PathFileType\t4\t(X/Y/Z)\tstatic.trc\n\
         DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n\
         60\t60\t2\t2\tmm\t60\t1\t2\n\
         Frame#\tTime\tR.ASIS\t\t\tL.ASIS\t\t\n\
         \t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\
         \n\
         1\t0.0\t600\t1000\t150\tnan\tnan\tnan\n\
         2\t0.1\t600\t1000\t150\tnan\tnan\tnan\n",
    )
    .unwrap();
    let setup = write_setup(tmp.path(), &model, &trc, "R.ASIS L.ASIS", "0 0.1");
    expect_bad(tmp.path(), &setup, &["no usable frame", "L.ASIS"]);
}

#[test]
fn mass_mode_rejects_a_non_positive_mass() {
    let Some((model, _)) = inputs("mass_mode_rejects_a_non_positive_mass") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("m.osim");
    Command::cargo_bin("msk-scale")
        .unwrap()
        .args(["--model", model.to_str().unwrap(), "--mass=-5", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicates::str::contains("positive mass"));
    assert!(!out.exists());
}

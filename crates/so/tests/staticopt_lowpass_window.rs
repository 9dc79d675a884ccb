//! `--lowpass` pads the coordinates by half their rows before filtering
//! (as OpenSim's tools do); the padding must not leak into the frames:
//! without `--time` the output covers exactly the motion's own rows.

use assert_cmd::Command;
use msk_formats::read_storage;
use msk_so::{frames, load_model, StateOptions};
use msk_test_support::reference::reference_file;

fn arm26(test: &str) -> Option<std::path::PathBuf> {
    reference_file(test, "opensim-core/staticopt_arm26")
}

/// The frames of a filtered motion are its rows, times unchanged.
#[test]
fn filtered_frames_are_the_data_rows() {
    let Some(dir) = arm26("filtered_frames_are_the_data_rows") else {
        return;
    };
    let mot = dir.join("arm26_InverseKinematics.mot");
    let model = load_model(&dir.join("arm26.osim"), &[], false)
        .unwrap()
        .model;
    let table = read_storage(&mot).unwrap();
    let last = table.time[table.nrows() - 1];
    // This motion's times are rounded, so the filter resamples it on a
    // uniform grid: its rows are the data's within a fraction of a step.
    let close = |a: &[f64], b: &[f64]| {
        assert_eq!(a.len(), b.len(), "frames {a:?} vs data {b:?}");
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-6, "frame at {x} vs data row at {y}");
        }
    };
    let lowpass = |time_range, step_interval| StateOptions {
        lowpass: Some(6.0),
        time_range,
        step_interval,
        ..StateOptions::default()
    };
    let f = frames(&model, &table, &mot, &lowpass(None, 1)).unwrap();
    close(&f.time, &table.time);
    // Kept rows follow the (padded) storage index as OpenSim's
    // Analysis::proceed does, but the first and last are the data's.
    let f = frames(&model, &table, &mot, &lowpass(None, 7)).unwrap();
    close(&[f.time[0], f.time[f.len() - 1]], &[0.0, last]);
    assert!(f.len() < table.nrows() / 5, "{} frames", f.len());
    // An explicit window beyond the data is clamped to the data too.
    let wide = Some([table.time[0] - 1.0, last + 1.0]);
    let f = frames(&model, &table, &mot, &lowpass(wide, 1)).unwrap();
    close(&f.time, &table.time);
}

/// `msk-so --lowpass 6` without `--time` writes one row per motion row.
#[test]
fn cli_lowpass_without_time_writes_the_data_range() {
    let Some(dir) = arm26("cli_lowpass_without_time_writes_the_data_range") else {
        return;
    };
    let mot = dir.join("arm26_InverseKinematics.mot");
    let table = read_storage(&mot).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    Command::cargo_bin("msk-so")
        .unwrap()
        .arg("--model")
        .arg(dir.join("arm26.osim"))
        .arg("--coordinates")
        .arg(&mot)
        .args(["--lowpass", "6", "--prefix", "lp", "--out-dir"])
        .arg(tmp.path())
        .assert()
        .code(0);
    let a = read_storage(&tmp.path().join("lp_StaticOptimization_activation.sto")).unwrap();
    assert_eq!(a.nrows(), table.nrows());
    for (x, y) in a.time.iter().zip(&table.time) {
        assert!((x - y).abs() < 1e-6, "time {x} vs data {y}");
    }
}

//! The kinematics exports of `msk-model` as a user calls them:
//! `markers`, `point-kinematics`, `body-kinematics`.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use msk_formats::storage::{read_storage, Table};
use msk_formats::trc::read_trc;
use msk_test_support::reference::reference_file;
use nalgebra::Vector3;

fn msk_model() -> Command {
    Command::cargo_bin("msk-model").expect("binary built")
}

fn run_ok(cmd: &mut Command) {
    let output = cmd.output().expect("ran");
    assert!(
        output.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

fn column(table: &Table, name: &str) -> Vec<f64> {
    let j = table
        .column_index(name)
        .unwrap_or_else(|| panic!("column {name} missing: {:?}", table.labels));
    table.column(j).collect()
}

/// Issue 2, acceptance 3(b) through the binary: OpenSim's IK solution of the
/// synthetic trial puts the model markers within a millimetre of the data.
#[test]
fn markers_at_opensim_ik_solution_match_the_trial() {
    let Some(model) = reference_file(
        "markers_at_opensim_ik_solution_match_the_trial",
        "opensim-core/inversekinematics/subject01_simbody.osim",
    ) else {
        return;
    };
    let dir = model.parent().expect("folder").to_path_buf();
    let out = tempfile::tempdir().expect("temp dir");
    let trc_out = out.path().join("markers.trc");
    run_ok(
        msk_model()
            .args(["markers", "--model"])
            .arg(&model)
            .arg("--coordinates")
            .arg(dir.join("std_subject01_walk1_ik.mot"))
            .arg("--out")
            .arg(&trc_out),
    );
    let ours = read_trc(&trc_out).expect("our trc reads");
    let data = read_trc(&dir.join("subject01_synthetic_marker_data.trc"))
        .expect("reference trc")
        .to_meters();
    let mut worst_frame_rms: f64 = 0.0;
    let mut compared = 0;
    for (frame, &t) in ours.time.iter().enumerate() {
        let row = data.nearest_row(t).expect("data row");
        let (mut sum, mut n) = (0.0, 0);
        for (k, name) in ours.marker_names.iter().enumerate() {
            let Some(m) = data.marker_index(name) else {
                continue;
            };
            let expected = data.frame(row)[m];
            if !expected.iter().all(|v| v.is_finite()) {
                continue;
            }
            sum += (Vector3::from(ours.frame(frame)[k]) - Vector3::from(expected)).norm_squared();
            n += 1;
        }
        assert!(n > 20, "frame {frame}: only {n} markers compared");
        worst_frame_rms = worst_frame_rms.max((sum / f64::from(n)).sqrt());
        compared += 1;
    }
    assert!(compared > 50);
    eprintln!("markers vs synthetic data: worst frame RMS {worst_frame_rms:.2e} m");
    assert!(
        worst_frame_rms < 1e-3,
        "worst frame RMS {worst_frame_rms} m"
    );

    // The .sto form carries the same numbers.
    let sto_out = out.path().join("markers.sto");
    run_ok(
        msk_model()
            .args(["markers", "--model"])
            .arg(&model)
            .arg("--coordinates")
            .arg(dir.join("std_subject01_walk1_ik.mot"))
            .arg("--out")
            .arg(&sto_out),
    );
    let table = read_storage(&sto_out).expect("sto reads");
    let name = &ours.marker_names[0];
    let tx = column(&table, &format!("{name}_tx"));
    assert!((tx[0] - ours.frame(0)[0][0]).abs() < 1e-7);
}

fn single_pin() -> Option<(PathBuf, PathBuf)> {
    let model = reference_file("single_pin", "opensim-core/jointreaction/SinglePin.osim")?;
    let states = model.with_file_name("SinglePin_states.sto");
    Some((model, states))
}

fn central_difference(t: &[f64], y: &[f64], i: usize) -> f64 {
    (y[i + 1] - y[i - 1]) / (t[i + 1] - t[i - 1])
}

/// A point on a pendulum: velocity and acceleration are the time derivatives
/// of position, and the speed matches the speeds OpenSim stored in the states.
#[test]
fn point_kinematics_of_a_pendulum_is_consistent() {
    let Some((model, states)) = single_pin() else {
        return;
    };
    let out = tempfile::tempdir().expect("temp dir");
    run_ok(
        msk_model()
            .args(["point-kinematics", "--model"])
            .arg(&model)
            .arg("--coordinates")
            .arg(&states)
            .args([
                "--body",
                "rod1",
                "--point",
                "0 -0.5 0",
                "--point-name",
                "tip",
            ])
            .args(["--prefix", "pin", "--out-dir"])
            .arg(out.path()),
    );
    let read = |s: &str| {
        read_storage(&out.path().join(format!("pin_PointKinematics_tip_{s}.sto"))).expect(s)
    };
    let (pos, vel, acc) = (read("pos"), read("vel"), read("acc"));
    let t = pos.time.clone();
    for axis in ["X", "Y", "Z"] {
        let p = column(&pos, &format!("tip_{axis}"));
        let v = column(&vel, &format!("tip_{axis}"));
        let a = column(&acc, &format!("tip_{axis}"));
        let (mut worst_v, mut worst_a, mut scale_v, mut scale_a) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for i in 5..t.len() - 5 {
            worst_v = worst_v.max((central_difference(&t, &p, i) - v[i]).abs());
            worst_a = worst_a.max((central_difference(&t, &v, i) - a[i]).abs());
            scale_v = scale_v.max(v[i].abs());
            scale_a = scale_a.max(a[i].abs());
        }
        assert!(
            worst_v <= 1e-2 * scale_v.max(1e-3),
            "{axis}: v {worst_v} of {scale_v}"
        );
        assert!(
            worst_a <= 2e-2 * scale_a.max(1e-3),
            "{axis}: a {worst_a} of {scale_a}"
        );
    }
    // A rotation about a fixed axis: |v| / |omega| is the constant distance of
    // the tip from the axis. omega is the speed OpenSim stored in the states,
    // v our spline-derived velocity: the two sources must agree.
    let states = read_storage(&states).expect("states");
    let speed = column(&states, "r1_z_u");
    let vx = column(&vel, "tip_X");
    let vy = column(&vel, "tip_Y");
    let vz = column(&vel, "tip_Z");
    let peak = speed.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    let mut ratios = Vec::new();
    for i in 5..t.len() - 5 {
        let k = states
            .time
            .iter()
            .position(|&s| (s - t[i]).abs() < 1e-9)
            .expect("same times");
        if speed[k].abs() > 0.2 * peak {
            let v = (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]).sqrt();
            ratios.push(v / speed[k].abs());
        }
    }
    assert!(ratios.len() > 20);
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    for r in &ratios {
        assert!((r - mean).abs() < 1e-3 * mean, "radius {r} vs mean {mean}");
    }
}

/// Body kinematics: the whole-body centre of mass is the mass-weighted mean
/// of the body centres, and a pin's angle comes back as its body's Oz.
#[test]
fn body_kinematics_of_a_pendulum() {
    let Some((model, states)) = single_pin() else {
        return;
    };
    let out = tempfile::tempdir().expect("temp dir");
    run_ok(
        msk_model()
            .args(["body-kinematics", "--model"])
            .arg(&model)
            .arg("--coordinates")
            .arg(&states)
            .args(["--prefix", "pin", "--out-dir"])
            .arg(out.path()),
    );
    let pos = read_storage(&out.path().join("pin_BodyKinematics_pos_global.sto")).expect("pos");
    assert!(pos.in_degrees);
    let states = read_storage(&states).expect("states");
    let angle = column(&states, "r1_z");
    let oz = column(&pos, "rod1_Oz");
    for (i, &t) in pos.time.iter().enumerate() {
        let k = states
            .time
            .iter()
            .position(|&s| (s - t).abs() < 1e-9)
            .expect("same times");
        let expected = angle[k].to_degrees();
        let diff = (oz[i] - expected + 180.0).rem_euclid(360.0) - 180.0;
        assert!(diff.abs() < 1e-6, "t={t}: Oz {} vs {expected}", oz[i]);
    }
    let com_y = column(&pos, "center_of_mass_Y");
    let rod_y = column(&pos, "rod1_Y");
    // One massive body: the whole-body centre of mass is that body's.
    for (a, b) in com_y.iter().zip(&rod_y) {
        assert!((a - b).abs() < 1e-9);
    }
    for suffix in ["vel_global", "acc_global"] {
        assert!(out
            .path()
            .join(format!("pin_BodyKinematics_{suffix}.sto"))
            .exists());
    }
}

fn bad(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../formats/tests/data/bad")
        .join(name)
}

/// Broken motion files: exit 2, the file named in the message, nothing written.
#[test]
fn bad_motions_exit_2_and_write_nothing() {
    let Some(model) = reference_file(
        "bad_motions_exit_2_and_write_nothing",
        "opensim-models/gait2354/gait2354_simbody.osim",
    ) else {
        return;
    };
    let out = tempfile::tempdir().expect("temp dir");
    for name in [
        "missing_endheader.sto",
        "ragged_rows.sto",
        "non_numeric.sto",
        "nonmonotonic_time.mot",
        "nan_coordinate.mot",
    ] {
        let target = out.path().join(format!("{name}.trc"));
        let output = msk_model()
            .args(["markers", "--model"])
            .arg(&model)
            .arg("--coordinates")
            .arg(bad(name))
            .arg("--out")
            .arg(&target)
            .output()
            .expect("ran");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{name}: {stderr}");
        assert!(
            stderr.contains(name),
            "{name}: message names the file: {stderr}"
        );
        assert!(!target.exists(), "{name}: no output written");
    }
    assert_eq!(
        std::fs::read_dir(out.path()).expect("dir").count(),
        0,
        "no temporary files left behind"
    );
}

#[test]
fn unknown_body_is_bad_input() {
    let Some((model, states)) = single_pin() else {
        return;
    };
    let out = tempfile::tempdir().expect("temp dir");
    let output = msk_model()
        .args(["point-kinematics", "--model"])
        .arg(&model)
        .arg("--coordinates")
        .arg(&states)
        .args(["--body", "no_such_body", "--out-dir"])
        .arg(out.path())
        .output()
        .expect("ran");
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("no_such_body"));
    assert_eq!(std::fs::read_dir(out.path()).expect("dir").count(), 0);
}

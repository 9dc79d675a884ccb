//! Acceptance 6 (run part): `msk-model muscle-analysis` on the cyclist
//! model (520 muscles) and lfb_pose2sim (318 muscles, 20 couplers) along a
//! smooth synthetic motion written as a `.mot` in degrees. Checks the file
//! names and columns OpenSim uses, one row per frame in time order, and
//! that every value equals the library's serial evaluation of the same
//! frame (parallel frames change nothing). Bad input exits with 2.

#[path = "../../muscle/tests/path_support/mod.rs"]
mod path_support;

use std::path::Path;

use assert_cmd::Command;
use msk_formats::{read_storage, write_storage, Precision, WriteOptions};
use msk_mechanics::kinematics::{update_positions, update_velocities, Data};
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_model::coupling::Coupling;
use msk_model::model::MotionType;
use msk_model::osim;
use msk_muscle::path::{evaluate_path, moment_arms, PathSet, PathWorkspace};
use msk_test_support::reference::reference_file;

fn run_on(test: &str, relative: &str, arm_coordinates: &[&str]) {
    let Some(model_path) = reference_file(test, relative) else {
        return;
    };
    let model = osim::read(&model_path).expect("model").model;
    let dir = tempfile::tempdir().expect("tempdir");
    // The motion in degrees, as IK writes it.
    let mut table = path_support::synthetic_table(&model, 8, 0.7);
    let rotational: Vec<usize> = model
        .coordinates
        .iter()
        .enumerate()
        .filter(|(_, c)| c.motion_type == MotionType::Rotational)
        .map(|(k, _)| k)
        .collect();
    table.scale_columns(&rotational, 180.0 / std::f64::consts::PI);
    table.in_degrees = true;
    let mot = dir.path().join("motion.mot");
    let exact = WriteOptions {
        precision: Precision::RoundTrip,
    };
    write_storage(&mot, &table, &exact).expect("write motion");
    let out = dir.path().join("out");
    let started = std::time::Instant::now();
    Command::cargo_bin("msk-model")
        .expect("binary")
        .args(["muscle-analysis", "--model"])
        .arg(&model_path)
        .arg("--coordinates")
        .arg(&mot)
        .arg("--out-dir")
        .arg(&out)
        .args(["--coordinates-for-moment-arms", &arm_coordinates.join(",")])
        .assert()
        .success();
    let elapsed = started.elapsed();

    let paths = PathSet::new(&model).expect("paths");
    let motion = Motion::read(&model, &mot, &MotionOptions::default()).expect("motion");
    let prefix = format!("{}_MuscleAnalysis_", model.name);
    let read = |name: &str| read_storage(&out.join(format!("{prefix}{name}.sto"))).expect(name);
    let length = read("Length");
    for name in [
        "FiberLength",
        "TendonLength",
        "NormalizedFiberLength",
        "PennationAngle",
        "FiberVelocity",
        "NormFiberVelocity",
    ] {
        let t = read(name);
        assert_eq!(t.labels, length.labels, "{name} columns");
        assert_eq!(t.nrows(), motion.len(), "{name} rows");
        assert!(t.data.iter().all(|v| v.is_finite()), "{name} finite");
    }
    let names: Vec<String> = paths.paths.iter().map(|p| p.name.clone()).collect();
    assert_eq!(length.labels, names);
    assert_eq!(length.nrows(), motion.len());
    for (a, b) in length.time.iter().zip(&motion.time) {
        assert!((a - b).abs() < 1e-8, "time {a} vs {b}");
    }

    // Serial evaluation of the same frames.
    let mut coupling = Coupling::new(&model).expect("coupling");
    let mut data = Data::new(&model);
    let mut ws = PathWorkspace::new(&model);
    let mut arms = vec![0.0; model.coordinates.len()];
    let arm_tables: Vec<_> = arm_coordinates
        .iter()
        .map(|c| read(&format!("MomentArm_{c}")))
        .collect();
    let arm_index: Vec<usize> = arm_coordinates
        .iter()
        .map(|c| model.coordinate_index(c).expect("coordinate"))
        .collect();
    let mut worst: f64 = 0.0;
    for f in 0..motion.len() {
        update_positions(&model, &mut data, motion.q(f));
        update_velocities(&model, &mut data, motion.qdot(f));
        coupling.update(motion.q(f));
        for (m, p) in paths.paths.iter().enumerate() {
            let l = evaluate_path(&model, &data, p, &mut ws).length;
            // Files hold 8 decimals.
            worst = worst.max((length.row(f)[m] - l).abs());
            moment_arms(&model, &data, p, &coupling, &mut ws, &mut arms);
            for (t, &k) in arm_tables.iter().zip(&arm_index) {
                worst = worst.max((t.row(f)[m] - arms[k]).abs());
            }
        }
    }
    eprintln!(
        "{}: {} muscles, {} frames, {} moment-arm files in {:.2} s (debug build, incl. load); largest difference from serial evaluation {worst:.1e}",
        model.name,
        names.len(),
        motion.len(),
        arm_coordinates.len(),
        elapsed.as_secs_f64()
    );
    assert!(worst <= 5.1e-9, "parallel output differs by {worst:e}");
}

#[test]
fn muscle_analysis_runs_on_cyclist() {
    run_on(
        "muscle_analysis_runs_on_cyclist",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
        &["L5_S1_FE", "L4_L5_FE", "L3_L4_FE", "L2_L3_FE", "L1_L2_FE"],
    );
}

#[test]
fn muscle_analysis_runs_on_lfb_pose2sim() {
    run_on(
        "muscle_analysis_runs_on_lfb_pose2sim",
        "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
        &["L5_S1_Flex_Ext", "L4_L5_Flex_Ext", "hip_flexion_r"],
    );
}

#[test]
fn muscle_analysis_rejects_unknown_muscle_with_exit_2() {
    let Some(model_path) = reference_file(
        "muscle_analysis_rejects_unknown_muscle_with_exit_2",
        "opensim-core/pathlengths_gait1018/walk_gait1018_subject01.osim",
    ) else {
        return;
    };
    let mot = model_path.with_file_name("walk_gait1018_state_reference.mot");
    let dir = tempfile::tempdir().expect("tempdir");
    Command::cargo_bin("msk-model")
        .expect("binary")
        .args(["muscle-analysis", "--model"])
        .arg(&model_path)
        .arg("--coordinates")
        .arg(&mot)
        .arg("--out-dir")
        .arg(dir.path())
        .args(["--muscles", "soleus_r,no_such_muscle"])
        .assert()
        .code(2)
        .stderr(predicates::str::contains("no_such_muscle"));
    assert!(!Path::new(&dir.path().join("x")).exists());
}

//! Acceptance 1: muscle lengths of gait10dof18musc along OpenSim's state
//! reference match `std_testGeometryPathWrapping_walk_gait1018_muscle_lengths.sto`
//! (OpenSim/Tests/Wrapping/testGeometryPathWrapping.cpp, "Muscle lengths",
//! tolerance 1e-6). Conditional and moving path points, no wrapping.

mod path_support;

use msk_formats::storage::read_storage;
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_model::osim;
use msk_muscle::path::PathSet;
use msk_test_support::reference::reference_file;

#[test]
fn gait1018_lengths_match_opensim() {
    let test = "gait1018_lengths_match_opensim";
    let dir = "opensim-core/pathlengths_gait1018";
    let (Some(model_path), Some(mot), Some(std)) = (
        reference_file(test, &format!("{dir}/walk_gait1018_subject01.osim")),
        reference_file(test, &format!("{dir}/walk_gait1018_state_reference.mot")),
        reference_file(
            test,
            &format!("{dir}/std_testGeometryPathWrapping_walk_gait1018_muscle_lengths.sto"),
        ),
    ) else {
        return;
    };
    let model = osim::read(&model_path).expect("model").model;
    let paths = PathSet::new(&model).expect("paths");
    let motion = Motion::read(&model, &mot, &MotionOptions::default()).expect("motion");
    let std = read_storage(&std).expect("standard");
    let lengths = path_support::lengths_along(&model, &paths, &motion);
    let (max_abs, max_rms, compared) =
        path_support::compare_lengths(&motion, &paths, &lengths, &std, |m| {
            format!("/forceset/{m}|length")
        });
    eprintln!(
        "gait1018: {compared} muscles x {} frames, max |dL| = {max_abs:.3e} m, max column RMS = {max_rms:.3e} m",
        motion.len()
    );
    assert_eq!(compared, 18);
    assert_eq!(std.nrows(), motion.len());
    assert!(max_abs < 1e-6, "max |dL| {max_abs:e}");
    assert!(max_rms < 1e-6, "max RMS {max_rms:e}");
}

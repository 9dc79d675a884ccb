//! Acceptance 2: Rajagopal 2016 armless, 18 muscles with 40 wrap cylinders and
//! two knee couplers, along its coordinates file match
//! (OpenSim/Tests/Wrapping/testGeometryPathWrapping.cpp, "Muscle lengths",
//! tolerance 1e-6).

mod path_support;

use msk_model::formats::storage::read_storage;
use msk_model::motion::{Motion, MotionOptions};
use msk_model::osim;
use msk_model::path::PathSet;
use msk_model::reference::reference_file;

#[test]
fn rajagopal_armless_lengths_match_opensim() {
    let test = "rajagopal_armless_lengths_match_opensim";
    let dir = "opensim-core/pathlengths_rajagopal_armless";
    let (Some(model_path), Some(mot), Some(std)) = (
        reference_file(test, &format!("{dir}/subject_walk_armless_18musc.osim")),
        reference_file(test, &format!("{dir}/subject_walk_armless_coordinates.mot")),
        reference_file(
            test,
            &format!("{dir}/std_testGeometryPathWrapping_subject_walk_armless_muscle_lengths.sto"),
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
        "rajagopal armless: {compared} muscles x {} frames, max |dL| = {max_abs:.3e} m, max column RMS = {max_rms:.3e} m",
        motion.len()
    );
    assert_eq!(compared, 18);
    assert_eq!(std.nrows(), motion.len());
    assert!(max_abs < 1e-6, "max |dL| {max_abs:e}");
    assert!(max_rms < 1e-6, "max RMS {max_rms:e}");
}

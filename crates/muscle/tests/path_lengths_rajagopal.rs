//! Acceptance 2: Rajagopal 2016 armless (18 muscles, 40 wrap cylinders,
//! two patellofemoral couplers) along its coordinates file, against
//! `std_testGeometryPathWrapping_subject_walk_armless_muscle_lengths.sto`
//! (OpenSim/Tests/Wrapping/testGeometryPathWrapping.cpp, "Muscle lengths").
//!
//! OpenSim's check is `SimTK::Test::numericallyEqual(result, std, 18, 1e-6)`:
//! each value within 18 x 1e-6 x max(|a|, |b|, 1). Both that and the
//! regression RMS metric are asserted; the largest absolute difference is
//! printed. The two muscles with two PathWraps (med_gas_r/l) are a
//! separate test: they depend on OpenSim's stale ground positions of
//! tangent points across wrap passes (5.6 mm without it) and on the
//! cylinder's tangent-point adjustment rotating the adjusted r1.

mod path_support;

use msk_formats::storage::read_storage;
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_model::osim;
use msk_muscle::path::PathSet;
use msk_test_support::reference::reference_file;

fn check(test: &str, two_wraps: bool) {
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
    let mut paths = PathSet::new(&model).expect("paths");
    let keep: Vec<bool> = paths
        .paths
        .iter()
        .map(|p| (p.wraps.len() >= 2) == two_wraps)
        .collect();
    let mut i = 0;
    paths.paths.retain(|_| {
        i += 1;
        keep[i - 1]
    });
    let motion = Motion::read(&model, &mot, &MotionOptions::default()).expect("motion");
    let std = read_storage(&std).expect("standard");
    let lengths = path_support::lengths_along(&model, &paths, &motion);
    let label = |m: &str| format!("/forceset/{m}|length");
    let (max_abs, max_rms, compared) =
        path_support::compare_lengths(&motion, &paths, &lengths, &std, label);
    let nm = paths.paths.len();
    let mut opensim_ok = true;
    for (m, p) in paths.paths.iter().enumerate() {
        let j = std.column_index(&label(&p.name)).expect("column");
        for i in 0..motion.len() {
            let (a, b) = (lengths[i * nm + m], std.row(i)[j]);
            if (a - b).abs() >= 18.0 * 1e-6 * a.abs().max(b.abs()).max(1.0) {
                opensim_ok = false;
            }
        }
    }
    eprintln!(
        "rajagopal armless ({}): {compared} muscles x {} frames, max |dL| = {max_abs:.3e} m, max column RMS = {max_rms:.3e} m, OpenSim's numericallyEqual: {opensim_ok}",
        if two_wraps { "two PathWraps" } else { "at most one PathWrap" },
        motion.len()
    );
    assert_eq!(std.nrows(), motion.len());
    assert!(compared > 0);
    assert!(opensim_ok, "numericallyEqual fails; max |dL| {max_abs:e}");
    assert!(max_rms < 1e-6, "max RMS {max_rms:e}");
}

#[test]
fn rajagopal_armless_lengths_match_opensim() {
    check("rajagopal_armless_lengths_match_opensim", false);
}

#[test]
fn rajagopal_armless_two_wrap_lengths_match_opensim() {
    check("rajagopal_armless_two_wrap_lengths_match_opensim", true);
}

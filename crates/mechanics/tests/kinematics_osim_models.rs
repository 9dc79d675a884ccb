//! Finite-difference checks of the kinematics on real OpenSim models read
//! by the osim reader, over a smooth motion within each coordinate's range.

mod kinematics_support;

use kinematics_support::check_finite_differences;
use msk_model::osim;
use msk_test_support::reference::reference_file;

const TIMES: [f64; 4] = [0.0, 0.6, 1.7, 3.2];
const TOL: f64 = 1e-6;

fn check(test: &str, relative: &str, times: &[f64]) {
    let Some(path) = reference_file(test, relative) else {
        return;
    };
    let loaded = match osim::read(&path) {
        Ok(l) => l,
        Err(e) => panic!("{}: {e}", path.display()),
    };
    let model = loaded.model;
    eprintln!(
        "{}: {} bodies, {} joints, {} coordinates",
        model.name,
        model.bodies.len(),
        model.joints.len(),
        model.coordinates.len()
    );
    check_finite_differences(&model, times, TOL);
}

#[test]
fn gait2354_agrees_with_finite_differences() {
    check(
        "gait2354_agrees_with_finite_differences",
        "opensim-models/gait2354/gait2354_simbody.osim",
        &TIMES,
    );
}

#[test]
fn cyclist_agrees_with_finite_differences() {
    check(
        "cyclist_agrees_with_finite_differences",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
        // 171 coordinates: two instants keep the debug-build test short.
        &TIMES[1..3],
    );
}

//! Velocities, accelerations, Jacobians, mass centre and generalized
//! gravity against central differences of positions on hand-built models.

mod kinematics_support;

use kinematics_support::*;

const TIMES: [f64; 5] = [0.0, 0.37, 1.1, 2.45, 3.9];
const TOL: f64 = 1e-6;

#[test]
fn planar_pendulum_agrees_with_finite_differences() {
    check_finite_differences(&planar_pendulum(), &TIMES, TOL);
}

#[test]
fn spatial_pendulum_agrees_with_finite_differences() {
    check_finite_differences(&spatial_pendulum(), &TIMES, TOL);
}

#[test]
fn knee_agrees_with_finite_differences() {
    check_finite_differences(&knee(), &TIMES, TOL);
}

#[test]
fn branching_tree_agrees_with_finite_differences() {
    let model = tree();
    assert_eq!(model.coordinates.len(), 17);
    check_finite_differences(&model, &TIMES, TOL);
}

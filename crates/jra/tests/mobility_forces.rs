//! Simbody's mobilizer reaction includes the generalized forces acting on
//! the joint: a pendulum driven by a CoordinateActuator of 1.5 N m, under
//! forward dynamics, reports that torque as the reaction moment about the
//! pin axis (mz, the residual of the joint's own coordinate being zero),
//! and its accelerations satisfy `I_pivot qddot = tau + m g x`.

use msk_jra::selection::resolve;
use msk_jra::{Accelerations, ActuatorSet, JointReaction};
use msk_mechanics::loads::LoadSet;
use nalgebra::Vector3;

mod common;

#[test]
fn coordinate_actuator_torque_is_in_the_reaction() {
    let model = common::motor_pendulum(2.0, Vector3::new(0.0, -9.81, 0.0));
    let set = ActuatorSet::new(&model).unwrap();
    let keys = resolve(
        &model,
        &["pin".into()],
        &["child".into()],
        &["ground".into()],
    )
    .unwrap();
    let mut w = Vec::new();
    let mut s = JointReaction::new(
        &model,
        set,
        LoadSet::default(),
        Accelerations::ForwardDynamics,
        &mut w,
    );
    let theta = 0.4f64;
    s.solve(0.0, &[theta], &[0.7], &[0.0], Some(&[1.5]))
        .unwrap();
    let r = s.reaction(&keys[0]);
    assert!((r.moment.z - 1.5).abs() < 1e-12, "{}", r.moment.z);
    // I_pivot = I_zz + m d^2; gravity moment about the pivot: m g (c x).
    let i_pivot = 0.1 + 2.0 * 0.25;
    let gravity_moment = -2.0 * 9.81 * 0.5 * theta.sin();
    let qddot = (1.5 + gravity_moment) / i_pivot;
    assert!((s.accelerations()[0] - qddot).abs() < 1e-12);
    // Under kinematic accelerations the joint carries what the motion needs.
    let mut k = JointReaction::new(
        &model,
        ActuatorSet::new(&model).unwrap(),
        LoadSet::default(),
        Accelerations::Kinematics,
        &mut w,
    );
    k.solve(0.0, &[theta], &[0.7], &[0.0], Some(&[1.5]))
        .unwrap();
    assert!((k.reaction(&keys[0]).moment.z + gravity_moment).abs() < 1e-12);
}

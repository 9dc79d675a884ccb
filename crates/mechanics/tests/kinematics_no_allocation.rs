//! The per-frame kinematics functions allocate nothing once `Data` exists.

mod kinematics_support;

use msk_test_support::alloc::{allocations, Counting};

use msk_mechanics::kinematics::{self, Data};
use nalgebra::Vector3;

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn frame_updates_and_queries_do_not_allocate() {
    let model = kinematics_support::tree();
    let n = model.coordinates.len();
    let mut data = Data::new(&model);
    let (q, qd, qdd) = (vec![0.2; n], vec![-0.3; n], vec![0.5; n]);
    let mut jac = vec![0.0; 3 * n];
    let mut frame = vec![0.0; 6 * n];
    let mut gravity = vec![0.0; n];
    let mut second = vec![0.0; n * n];
    let weight = nalgebra::Vector6::new(1.0, -0.5, 0.2, 0.7, 0.1, -0.3);
    let point = Vector3::new(0.1, 0.2, 0.3);
    let before = allocations();
    let mut sink = 0.0;
    for _ in 0..10 {
        kinematics::update(&model, &mut data, &q, &qd, &qdd);
        for b in 0..model.bodies.len() {
            sink += kinematics::station_acceleration(&model, &data, b, &point).x;
            kinematics::station_jacobian(&model, &data, b, &point, &mut jac);
            kinematics::frame_jacobian(&model, &data, b, &point, &mut frame);
            kinematics::frame_jacobian_derivative(&model, &data, b, &point, &weight, &mut second);
        }
        kinematics::generalized_gravity(&model, &mut data, &mut gravity);
        sink += kinematics::mass_center(&model, &data).acceleration.y;
    }
    let after = allocations();
    assert!(sink.is_finite());
    assert_eq!(
        after - before,
        0,
        "kinematics allocated {} times in 10 frames",
        after - before
    );
}

//! The per-frame kinematics functions allocate nothing once `Data` exists.

// A counting global allocator needs `unsafe impl GlobalAlloc`.
#![allow(unsafe_code)]

mod kinematics_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use msk_mechanics::kinematics::{self, Data};
use nalgebra::Vector3;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr came from System.alloc with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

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
    let before = ALLOCATIONS.load(Ordering::Relaxed);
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
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert!(sink.is_finite());
    assert_eq!(
        after - before,
        0,
        "kinematics allocated {} times in 10 frames",
        after - before
    );
}

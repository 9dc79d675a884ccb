//! Shared helpers for the wrap tests: a two-point path over one wrap object
//! fixed in ground, evaluated with the path loop.
#![allow(dead_code)]

use msk_model::model::WrapShape;
use msk_muscle::wrap::{
    body_fixed_xyz_pose, ApplyOptions, PathWrapSpec, Quadrant, WrapMethod, WrapWorkspace,
};
use nalgebra::{Isometry3, Vector3};

pub type V3 = Vector3<f64>;

/// One wrap object in ground, rotated by body-fixed XYZ angles.
pub fn spec<'a>(shape: &'a WrapShape, quadrant: &str, rot: V3) -> PathWrapSpec<'a> {
    PathWrapSpec {
        object: 0,
        shape,
        quadrant: Quadrant::parse(quadrant).expect("quadrant"),
        method: WrapMethod::Hybrid,
        active: true,
        range: [-1, -1],
        body_to_ground: Isometry3::identity(),
        object_in_body: body_fixed_xyz_pose(&rot, &V3::zeros()),
    }
}

/// Length of the path p1-p2 over `spec`, and the workspace.
pub fn two_point_length(ws: &mut WrapWorkspace, spec: &PathWrapSpec, p1: V3, p2: V3) -> f64 {
    two_point_length_with(ws, spec, p1, p2, &ApplyOptions::default())
}

/// [`two_point_length`] with non-default options.
pub fn two_point_length_with(
    ws: &mut WrapWorkspace,
    spec: &PathWrapSpec,
    p1: V3,
    p2: V3,
    options: &ApplyOptions,
) -> f64 {
    ws.apply(
        &[p1, p2],
        &[true, true],
        std::slice::from_ref(spec),
        options,
    )
}

/// OpenSim's `testSingleWrapObjectPerpendicular`
/// (OpenSim/Tests/Wrapping/testGeometryPathWrapping.cpp): origin fixed at
/// (r - 0.1, r, 0) in ground, insertion at (-r, r, 0) on a body pinned at
/// the ground origin about z, rotated by q in [0, pi/2]. Returns the worst
/// error of the length against 2r - 0.1 + r q and of the moment arm
/// (central difference) against r.
pub fn perpendicular_errors(shape: &WrapShape, quadrant: &str, rot: V3, r: f64) -> (f64, f64) {
    let sp = spec(shape, quadrant, rot);
    let mut ws = WrapWorkspace::new();
    let origin = V3::new(r - 0.1, r, 0.0);
    let insertion = |q: f64| {
        let (s, c) = q.sin_cos();
        V3::new(c * -r - s * r, s * -r + c * r, 0.0)
    };
    let nsteps = 1000;
    let (mut worst_len, mut worst_ma) = (0.0f64, 0.0f64);
    for i in 0..=nsteps {
        let q = i as f64 * std::f64::consts::PI / (2.0 * nsteps as f64);
        let len = two_point_length(&mut ws, &sp, origin, insertion(q));
        worst_len = worst_len.max((len - (2.0 * r - 0.1 + r * q)).abs());
        if i % 20 == 10 {
            let h = 1e-6;
            let lp = two_point_length(&mut ws, &sp, origin, insertion(q + h));
            let lm = two_point_length(&mut ws, &sp, origin, insertion(q - h));
            worst_ma = worst_ma.max(((lp - lm) / (2.0 * h) - r).abs());
        }
    }
    (worst_len, worst_ma)
}

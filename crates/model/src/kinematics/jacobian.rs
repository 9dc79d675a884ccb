//! Jacobians of body points and frames with respect to the coordinates.
//!
//! Columns follow the coordinate order of the model; matrices are written
//! column-major into caller-owned slices (so `DMatrix::from_column_slice`
//! or a reused buffer can wrap them), as `u = qdot` here they are both
//! `dp/dq` and the velocity Jacobian.

use nalgebra::Vector3;

use super::data::{Data, Stage};
use crate::model::{BodyIndex, Model};

/// Calls `visit(coordinate, angular, linear)` for every Jacobian column that
/// moves `body`, where `linear` is the velocity per unit rate of the ground
/// point `point_in_ground`. Walks from the body to ground.
fn for_each_column(
    model: &Model,
    data: &Data,
    body: BodyIndex,
    point_in_ground: &Vector3<f64>,
    mut visit: impl FnMut(usize, &Vector3<f64>, Vector3<f64>),
) {
    let mut b = body;
    while let Some(j) = model.bodies[b].joint {
        let origin = data.joint_origin[j];
        for c in data.joint_columns[j].clone() {
            let w = &data.column_angular[c];
            let v = data.column_linear[c] + w.cross(&(point_in_ground - origin));
            visit(data.column_coordinate[c], w, v);
        }
        b = model.joints[j].parent_frame.body;
    }
}

/// `dp/dq` of `point` (in `body`'s frame) in ground: a 3 x n matrix written
/// column-major into `out` (`out[3 * k + row]`), n = number of coordinates.
pub fn station_jacobian(
    model: &Model,
    data: &Data,
    body: BodyIndex,
    point: &Vector3<f64>,
    out: &mut [f64],
) {
    data.require(Stage::Positions, "station_jacobian");
    let n = model.coordinates.len();
    assert_eq!(out.len(), 3 * n, "station_jacobian: out must hold 3 x {n}");
    out.fill(0.0);
    let p = super::station_position(model, data, body, point);
    for_each_column(model, data, body, &p, |k, _, v| {
        for r in 0..3 {
            out[3 * k + r] += v[r];
        }
    });
}

/// Frame Jacobian of `body` at `point` (in the body's frame): a 6 x n matrix,
/// rows angular velocity then velocity of the point, both in ground,
/// written column-major into `out` (`out[6 * k + row]`).
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    body: BodyIndex,
    point: &Vector3<f64>,
    out: &mut [f64],
) {
    data.require(Stage::Positions, "frame_jacobian");
    let n = model.coordinates.len();
    assert_eq!(out.len(), 6 * n, "frame_jacobian: out must hold 6 x {n}");
    out.fill(0.0);
    let p = super::station_position(model, data, body, point);
    for_each_column(model, data, body, &p, |k, w, v| {
        for r in 0..3 {
            out[6 * k + r] += w[r];
            out[6 * k + 3 + r] += v[r];
        }
    });
}

/// Generalized forces of gravity, `sum_b J_com_b^T m_b g` (one per
/// coordinate, N or N m) written into `out`. This is the force gravity
/// applies, `-dV/dq`; Pinocchio's `computeGeneralizedGravity` returns the
/// opposite (the torque that holds the model still).
pub fn generalized_gravity(model: &Model, data: &Data, out: &mut [f64]) {
    data.require(Stage::Positions, "generalized_gravity");
    let n = model.coordinates.len();
    assert_eq!(
        out.len(),
        n,
        "generalized_gravity: out must hold {n} values"
    );
    out.fill(0.0);
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        if body.mass == 0.0 {
            continue;
        }
        let weight = model.gravity * body.mass;
        let com = super::station_position(model, data, b, &body.mass_center);
        for_each_column(model, data, b, &com, |k, _, v| out[k] += v.dot(&weight));
    }
}

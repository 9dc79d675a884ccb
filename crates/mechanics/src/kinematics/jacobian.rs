//! Jacobians of body points and frames with respect to the coordinates.
//!
//! Columns follow the coordinate order of the model; matrices are written
//! column-major into caller-owned slices (so `DMatrix::from_column_slice`
//! or a reused buffer can wrap them), as `u = qdot` here they are both
//! `dp/dq` and the velocity Jacobian.

use nalgebra::{Point3, Vector3};

use super::data::{Data, Stage};
use msk_model::model::{BodyIndex, Model};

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
///
/// One backward pass gathers each subtree's mass and first moment, so a
/// coordinate's entry is `w . ((S - M o) x g) + M g . v` for its column
/// `(w, v)` at the joint origin `o`: linear in the number of bodies rather
/// than bodies times depth.
pub fn generalized_gravity(model: &Model, data: &mut Data, out: &mut [f64]) {
    data.require(Stage::Positions, "generalized_gravity");
    let n = model.coordinates.len();
    assert_eq!(
        out.len(),
        n,
        "generalized_gravity: out must hold {n} values"
    );
    for (b, body) in model.bodies.iter().enumerate() {
        data.subtree_mass[b] = body.mass;
        data.subtree_moment[b] =
            body.mass * (data.body_pose[b] * Point3::from(body.mass_center)).coords;
    }
    for &j in model.tree_order.iter().rev() {
        let joint = &model.joints[j];
        let (parent, child) = (joint.parent_frame.body, joint.child_frame.body);
        data.subtree_mass[parent] += data.subtree_mass[child];
        let moment = data.subtree_moment[child];
        data.subtree_moment[parent] += moment;
    }
    out.fill(0.0);
    let g = model.gravity;
    for (j, joint) in model.joints.iter().enumerate() {
        let child = joint.child_frame.body;
        let mass = data.subtree_mass[child];
        let arm = data.subtree_moment[child] - mass * data.joint_origin[j];
        let torque = arm.cross(&g);
        for c in data.joint_columns[j].clone() {
            let k = data.column_coordinate[c];
            out[k] += data.column_angular[c].dot(&torque) + mass * g.dot(&data.column_linear[c]);
        }
    }
}

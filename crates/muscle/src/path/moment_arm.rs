//! Moment arms from a unit tension (`MomentArmSolver::solve` with
//! `GeometryPath::produceForces`).

use nalgebra::Vector3;

use super::evaluate::local_location;
use super::prepare::{MusclePath, PreparedKind};
use super::PathWorkspace;
use crate::wrap::PathElement;
use msk_mechanics::kinematics::Data;
use msk_model::coupling::Coupling;
use msk_model::model::{BodyIndex, Model};

type V3 = Vector3<f64>;

/// Simbody's `SignificantReal`: coincident points give NaN directions, as
/// in `GeometryPath::directionBetweenPointsInGroundOrNaNIfCoincident`.
const SIGNIFICANT_REAL: f64 = 1.9323902697e-14;

/// Moment arms `r_k = -dL/dq_k` of `path` about every coordinate, written
/// into `out` (one per model coordinate).
///
/// Uses the current path of the last [`evaluate_path`](super::evaluate_path)
/// call on `ws`, which must have been for this `path` at the state in
/// `data`; `coupling` must have been [`Coupling::update`]d at that state.
///
/// A unit tension pulls each point towards its neighbours on other bodies
/// (segments between points on one body exert nothing, as in OpenSim);
/// one deviation from OpenSim: see the MovingPathPoint note in the body;
/// the point forces map to generalized forces through the station
/// Jacobian transposed, a MovingPathPoint adds `(R dp/dq) . F` to its
/// coordinates, and the result is projected with the coupling vector.
pub fn moment_arms(
    model: &Model,
    data: &Data,
    path: &MusclePath,
    coupling: &Coupling,
    ws: &mut PathWorkspace,
    out: &mut [f64],
) {
    let n = model.coordinates.len();
    assert_eq!(out.len(), n, "moment_arms: out must hold {n} values");
    let gen = &mut ws.generalized;
    gen.fill(0.0);
    let points = &ws.current;
    let bodies = &ws.current_body;
    let elements = &ws.wrap.elements;
    for i in 1..points.len() {
        let Some((same_body, dir)) = segment(path, points, bodies, elements, i) else {
            continue;
        };
        if !same_body {
            add_point_force(model, data, bodies[i - 1], &points[i - 1], &dir, gen);
            add_point_force(model, data, bodies[i], &points[i], &-dir, gen);
        }
        // OpenSim's produceForces skips a segment between points on one
        // body altogether, so it drops the term of a MovingPathPoint whose
        // neighbour is on its own body, although that segment's length
        // changes with the point's coordinate; it is kept here so that
        // r = -dL/dq holds (cyclist BICshort about pro_sup: 1.9e-3 m).
        add_moving_terms(data, path, elements[i - 1], bodies[i - 1], &dir, gen);
        add_moving_terms(data, path, elements[i], bodies[i], &-dir, gen);
    }
    for (k, o) in out.iter_mut().enumerate() {
        *o = coupling.project(k, gen);
    }
}

/// Segment `i - 1 -> i` of the current path: whether both ends are on one
/// body, and the unit direction from the first to the second (NaN for
/// coincident points); `None` when the segment carries no generalized
/// force (both ends fixed on one body).
pub(super) fn segment(
    path: &MusclePath,
    points: &[V3],
    bodies: &[BodyIndex],
    elements: &[PathElement],
    i: usize,
) -> Option<(bool, V3)> {
    let same_body = bodies[i - 1] == bodies[i];
    let moving = is_moving(path, elements[i - 1]) || is_moving(path, elements[i]);
    if same_body && !moving {
        return None;
    }
    let r = points[i] - points[i - 1];
    let d = r.norm();
    let dir = if d < SIGNIFICANT_REAL {
        V3::repeat(f64::NAN)
    } else {
        r / d
    };
    Some((same_body, dir))
}

fn is_moving(path: &MusclePath, element: PathElement) -> bool {
    matches!(element, PathElement::Point(k) if matches!(path.points[k].kind, PreparedKind::Moving(_)))
}

/// `J^T F` of a force `force` at the ground point `p` fixed on `body`.
fn add_point_force(
    model: &Model,
    data: &Data,
    body: BodyIndex,
    p: &V3,
    force: &V3,
    gen: &mut [f64],
) {
    let mut b = body;
    while let Some(j) = model.bodies[b].joint {
        let arm = p - data.joint_origin[j];
        for c in data.joint_columns[j].clone() {
            let v = data.column_linear[c] + data.column_angular[c].cross(&arm);
            gen[data.column_coordinate[c]] += v.dot(force);
        }
        b = model.joints[j].parent_frame.body;
    }
}

/// The generalized force of a MovingPathPoint moving in its body.
pub(super) fn add_moving_terms(
    data: &Data,
    path: &MusclePath,
    element: PathElement,
    body: BodyIndex,
    force: &V3,
    gen: &mut [f64],
) {
    let PathElement::Point(k) = element else {
        return;
    };
    let point = &path.points[k];
    let PreparedKind::Moving(axes) = &point.kind else {
        return;
    };
    let (_, d) = local_location(point, &data.q);
    let rotation = data.body_pose[body].rotation.matrix();
    for (a, axis) in axes.iter().enumerate() {
        if let Some(c) = axis.coordinate() {
            gen[c] += d[a] * rotation.column(a).dot(force);
        }
    }
}

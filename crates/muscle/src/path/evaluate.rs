//! Path length, lengthening speed and current path (`GeometryPath::computePath`,
//! `calcLengthAfterPathComputation`, `computeLengtheningSpeed`).

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};

use super::prepare::{MusclePath, PreparedKind, PreparedPoint};
use super::PathWorkspace;
use crate::wrap::{PathElement, PathWrapSpec, Quadrant, WrapMethod};
use msk_mechanics::kinematics::{Data, Stage};
use msk_model::model::{BodyIndex, Model, WrapShape};

type V3 = Vector3<f64>;

/// Paths with at most this many PathWraps are posed without allocating.
const INLINE_WRAPS: usize = 16;

/// OpenSim's `SimTK::Eps`: below this distance `calcSpeedBetween` takes the
/// norm of the relative velocity.
const EPS: f64 = f64::EPSILON;

/// What one evaluation of a path gives.
#[derive(Debug, Clone, Copy)]
pub struct PathState<'w> {
    /// Path length L (m).
    pub length: f64,
    /// dL/dt (m/s); NaN when the kinematics has not reached velocities.
    pub lengthening_speed: f64,
    /// The current path in ground: active points and wrap tangent points,
    /// origin to insertion (OpenSim's `getCurrentPath`).
    pub points: &'w [V3],
    /// The body each of `points` is fixed on (a tangent point is on its
    /// wrap object's body).
    pub bodies: &'w [BodyIndex],
}

/// A point's location in its body and, for a moving point, the derivative
/// of each axis with respect to its coordinate.
pub(crate) fn local_location(point: &PreparedPoint, q: &[f64]) -> (V3, [f64; 3]) {
    match &point.kind {
        PreparedKind::Fixed(l) | PreparedKind::Conditional { location: l, .. } => (*l, [0.0; 3]),
        PreparedKind::Moving(axes) => {
            let mut l = V3::zeros();
            let mut d = [0.0; 3];
            for i in 0..3 {
                let (v, dv) = axes[i].eval(q);
                l[i] = v;
                d[i] = dv;
            }
            (l, d)
        }
    }
}

fn is_active(point: &PreparedPoint, q: &[f64]) -> bool {
    match &point.kind {
        PreparedKind::Conditional {
            coordinate, range, ..
        } => {
            let v = q[*coordinate];
            range[0] <= v && v <= range[1]
        }
        _ => true,
    }
}

fn to_isometry(pose: &nalgebra::IsometryMatrix3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        pose.translation,
        UnitQuaternion::from_rotation_matrix(&pose.rotation),
    )
}

/// The placeholder shape of unused inline wrap slots.
static NO_SHAPE: WrapShape = WrapShape::Sphere { radius: 0.0 };

/// Pose every PathWrap of `path` for the current positions and call `f`
/// with the specs (on the stack for up to [`INLINE_WRAPS`] wraps).
pub(crate) fn with_wrap_specs<R>(
    model: &Model,
    data: &Data,
    path: &MusclePath,
    f: impl FnOnce(&[PathWrapSpec<'_>]) -> R,
) -> R {
    let spec = |k: usize| {
        let w = &path.wraps[k];
        PathWrapSpec {
            object: w.object,
            shape: &model.wrap_objects[w.object].shape,
            quadrant: w.quadrant,
            method: w.method,
            active: w.active,
            range: w.range,
            body_to_ground: to_isometry(&data.body_pose[w.body]),
            object_in_body: w.object_in_body,
        }
    };
    let n = path.wraps.len();
    if n <= INLINE_WRAPS {
        let blank = PathWrapSpec {
            object: usize::MAX,
            shape: &NO_SHAPE,
            quadrant: Quadrant::All,
            method: WrapMethod::Hybrid,
            active: false,
            range: [-1, -1],
            body_to_ground: Isometry3::identity(),
            object_in_body: Isometry3::identity(),
        };
        let mut specs = [blank; INLINE_WRAPS];
        for (k, s) in specs.iter_mut().enumerate().take(n) {
            *s = spec(k);
        }
        f(&specs[..n])
    } else {
        let specs: Vec<_> = (0..n).map(spec).collect();
        f(&specs)
    }
}

/// Velocity in ground of the ground point `p` moving with `body`.
fn body_point_velocity(data: &Data, body: BodyIndex, p: &V3) -> V3 {
    let origin = data.body_pose[body].translation.vector;
    data.body_linear_velocity[body] + data.body_angular_velocity[body].cross(&(p - origin))
}

/// Evaluate `path` at the state held by `data` (positions required;
/// velocities for the lengthening speed). The returned state borrows the
/// workspace.
pub fn evaluate_path<'w>(
    model: &Model,
    data: &Data,
    path: &MusclePath,
    ws: &'w mut PathWorkspace,
) -> PathState<'w> {
    data.require(Stage::Positions, "evaluate_path");
    let q = &data.q;
    ws.ground.clear();
    ws.active.clear();
    for p in &path.points {
        let (l, _) = local_location(p, q);
        ws.ground
            .push((data.body_pose[p.body] * Point3::from(l)).coords);
        ws.active.push(is_active(p, q));
    }
    let (ground, active, wrap) = (&ws.ground, &ws.active, &mut ws.wrap);
    let options = ws.wrap_options;
    let length = with_wrap_specs(model, data, path, |specs| {
        wrap.apply(ground, active, specs, &options)
    });
    ws.current.clear();
    ws.current_body.clear();
    for (e, p) in ws.wrap.elements.iter().zip(&ws.wrap.positions) {
        ws.current.push(*p);
        ws.current_body.push(match *e {
            PathElement::Point(k) => path.points[k].body,
            PathElement::WrapStart(w) | PathElement::WrapEnd(w) => path.wraps[w].body,
        });
    }
    let lengthening_speed = if data.stage >= Stage::Velocities {
        lengthening_speed(data, path, &ws.wrap.elements, &ws.current, &ws.current_body)
    } else {
        f64::NAN
    };
    PathState {
        length,
        lengthening_speed,
        points: &ws.current,
        bodies: &ws.current_body,
    }
}

/// `sum_k Point::calcSpeedBetween(k, k+1)` over the current path.
fn lengthening_speed(
    data: &Data,
    path: &MusclePath,
    elements: &[PathElement],
    points: &[V3],
    bodies: &[BodyIndex],
) -> f64 {
    let velocity = |k: usize| -> V3 {
        let v = body_point_velocity(data, bodies[k], &points[k]);
        match elements[k] {
            PathElement::Point(i) => match &path.points[i].kind {
                PreparedKind::Moving(axes) => {
                    let (_, d) = local_location(&path.points[i], &data.q);
                    let mut local = V3::zeros();
                    for a in 0..3 {
                        if let Some(c) = axes[a].coordinate() {
                            local[a] = d[a] * data.qdot[c];
                        }
                    }
                    v + data.body_pose[bodies[k]].rotation * local
                }
                _ => v,
            },
            _ => v,
        }
    };
    let mut speed = 0.0;
    if points.is_empty() {
        return speed;
    }
    let mut v_prev = velocity(0);
    for k in 1..points.len() {
        let v = velocity(k);
        let r = points[k] - points[k - 1];
        let d = r.norm();
        let dv = v - v_prev;
        speed += if d < EPS { dv.norm() } else { dv.dot(&r) / d };
        v_prev = v;
    }
    speed
}

//! Exact moment arms `r_k = -dL/dq_k`: the derivative of OpenSim's path
//! length function itself, by forward-mode dual numbers through the
//! wrapping loop and the wrap shapes.
//!
//! For each coordinate k the points and wrap poses are seeded with their
//! velocities for a unit rate of k (the members of k's coupler group move
//! with `dq_j/dq_k`, MovingPathPoints add their location's derivative), and
//! the wrapping loop is run once in [`Dual64`]; a coupler group is run once,
//! along its root, its other members scaled by `dq_root/dq_k`. Dual numbers compare by
//! their value, so the run takes exactly the branches, passes and iteration
//! counts of the length evaluation; its derivative part is `dL/dq_k` of the
//! function OpenSim evaluates, wherever that function is differentiable.
//! Coordinates that cannot change the length get 0 without a run: those in
//! no coupler group with a coordinate that drives a MovingPathPoint or a
//! joint between some (not all) of the path's points and wrap objects and
//! ground (a joint between all of them and ground moves the path rigidly).

use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use num_dual::Dual64;

use super::evaluate::local_location;
use super::prepare::{MusclePath, PreparedKind};
use super::PathWorkspace;
use crate::wrap::{PathWrapSpec, Quadrant, WrapMethod};
use msk_mechanics::kinematics::{Data, Stage};
use msk_model::coupling::Coupling;
use msk_model::model::{BodyIndex, Model, WrapShape};

type V3 = Vector3<f64>;
type D3 = Vector3<Dual64>;

/// How moment arms are computed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum MomentArmMethod {
    /// OpenSim's `MomentArmSolver`: the generalized force of a unit tension
    /// applied along the path's straight segments (`J^T F`). This is the
    /// generalized force the muscle's applied forces really produce, so
    /// static optimization (which balances those forces) and joint reaction
    /// analysis (which applies them along the segments) must use it; it is
    /// the default. Where OpenSim's wrap length is not stationary in the
    /// tangent points (cylinders, ellipsoids, stale tangent points with
    /// several wraps) it differs from `-dL/dq`.
    #[default]
    UnitTension,
    /// `-dL/dq` of OpenSim's length function, exactly (dual numbers through
    /// the wrap geometry): the kinematic moment arm.
    LengthDerivative,
}

impl MomentArmMethod {
    /// Parse `unit-tension` or `length-derivative`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "unit-tension" => Some(Self::UnitTension),
            "length-derivative" => Some(Self::LengthDerivative),
            _ => None,
        }
    }
}

/// Moment arms of `path` about every coordinate by `method` (see
/// [`moment_arms`](super::moment_arms) and [`moment_arms_exact`] for what
/// each needs of `ws` and `coupling`).
pub fn moment_arms_with(
    method: MomentArmMethod,
    model: &Model,
    data: &Data,
    path: &MusclePath,
    coupling: &Coupling,
    ws: &mut PathWorkspace,
    out: &mut [f64],
) {
    match method {
        MomentArmMethod::UnitTension => super::moment_arms(model, data, path, coupling, ws, out),
        MomentArmMethod::LengthDerivative => {
            moment_arms_exact(model, data, path, coupling, ws, out)
        }
    }
}

/// Paths with at most this many PathWraps are seeded without allocating.
const INLINE_WRAPS: usize = 16;

/// The placeholder shape of unused inline wrap slots.
static NO_SHAPE: WrapShape = WrapShape::Sphere { radius: 0.0 };

/// `-dL/dq_k` of `path` for every coordinate k, written into `out` (one per
/// model coordinate), by forward-mode differentiation of the length.
///
/// Uses the point activity of the last [`evaluate_path`](super::evaluate_path)
/// call on `ws`, which must have been for this `path` at the state in
/// `data`; `coupling` must have been [`Coupling::update`]d at that state.
pub fn moment_arms_exact(
    model: &Model,
    data: &Data,
    path: &MusclePath,
    coupling: &Coupling,
    ws: &mut PathWorkspace,
    out: &mut [f64],
) {
    data.require(Stage::Positions, "moment_arms_exact");
    let n = model.coordinates.len();
    assert_eq!(out.len(), n, "moment_arms_exact: out must hold {n} values");
    let nw = path.wraps.len();
    let options = ws.wrap_options;
    mark_coordinates(model, data, path, ws);
    for (k, o) in out.iter_mut().enumerate() {
        *o = 0.0;
        // A coupler group moves along one line: the derivative is taken once,
        // along its root, and scaled for the other members below.
        let root = coupling.coupled(k).next().map_or(k, |(r, _)| r);
        if root != k || !coupling.coupled(k).any(|(j, _)| ws.touched[j]) {
            continue;
        }
        for (j, f) in coupling.coupled(k) {
            ws.rate[j] = f;
        }
        seed_points(model, data, path, ws);
        let blank = blank_spec();
        let mut specs = [blank; INLINE_WRAPS];
        let mut heap = Vec::new();
        let specs: &mut [PathWrapSpec<'_, Dual64>] = if nw <= INLINE_WRAPS {
            &mut specs[..nw]
        } else {
            heap.resize(nw, blank);
            &mut heap
        };
        for (s, w) in specs.iter_mut().zip(&path.wraps) {
            let (omega, v_origin) = body_motion(model, data, w.body, &ws.rate);
            *s = PathWrapSpec {
                object: w.object,
                shape: &model.wrap_objects[w.object].shape,
                quadrant: w.quadrant,
                method: w.method,
                active: w.active,
                range: w.range,
                body_to_ground: dual_pose(data, w.body, &omega, &v_origin),
                object_in_body: w.object_in_body.cast::<Dual64>(),
            };
        }
        let length = ws
            .dual_wrap
            .apply(&ws.dual_ground, &ws.active, specs, &options);
        // The replay must have taken the length evaluation's branches; its
        // value may differ in the last bits (dual arithmetic rounds some
        // operations differently from f64's), never more.
        debug_assert!(
            (length.re - ws.wrap.length).abs() <= 1e-12 * ws.wrap.length.abs().max(1.0)
                || (length.re.is_nan() && ws.wrap.length.is_nan()),
            "{}: derivative run length {} vs {}",
            path.name,
            length.re,
            ws.wrap.length
        );
        *o = -length.eps;
        for (j, _) in coupling.coupled(k) {
            ws.rate[j] = 0.0;
        }
    }
    // dL/dq_k = dL/dq_root * dq_root/dq_k.
    for k in 0..n {
        if let Some((root, root_per_k)) = coupling.coupled(k).next() {
            if root != k {
                out[k] = out[root] * root_per_k;
            }
        }
    }
}

/// Mark in `ws.touched` (one per coordinate) the coordinates that can
/// change the length of `path`: a MovingPathPoint's own, and those of the
/// joints between some, but not all, of its points and wrap objects and
/// ground. A coordinate on the chain of every one of them moves the whole
/// path rigidly, which changes no length.
fn mark_coordinates(model: &Model, data: &Data, path: &MusclePath, ws: &mut PathWorkspace) {
    ws.touched.fill(false);
    ws.chains.fill(0);
    ws.last_element.fill(usize::MAX);
    let bodies = path.points.iter().map(|p| p.body);
    let mut count = 0;
    for (e, body) in bodies.chain(path.wraps.iter().map(|w| w.body)).enumerate() {
        count += 1;
        let mut b = body;
        while let Some(j) = model.bodies[b].joint {
            for c in data.joint_columns[j].clone() {
                let k = data.column_coordinate[c];
                // A coordinate may drive several columns of one chain.
                if ws.last_element[k] != e {
                    ws.last_element[k] = e;
                    ws.chains[k] += 1;
                }
            }
            b = model.joints[j].parent_frame.body;
        }
    }
    for (t, &n) in ws.touched.iter_mut().zip(&ws.chains) {
        *t = n > 0 && n < count;
    }
    for p in &path.points {
        if let PreparedKind::Moving(axes) = &p.kind {
            for c in axes.iter().filter_map(|a| a.coordinate()) {
                ws.touched[c] = true;
            }
        }
    }
}

fn blank_spec() -> PathWrapSpec<'static, Dual64> {
    PathWrapSpec {
        object: usize::MAX,
        shape: &NO_SHAPE,
        quadrant: Quadrant::All,
        method: WrapMethod::Hybrid,
        active: false,
        range: [-1, -1],
        body_to_ground: Isometry3::identity(),
        object_in_body: Isometry3::identity(),
    }
}

/// Fill `ws.dual_ground` with every point's ground position and its
/// velocity for the coordinate rates `ws.rate`.
fn seed_points(model: &Model, data: &Data, path: &MusclePath, ws: &mut PathWorkspace) {
    let rate = &ws.rate;
    ws.dual_ground.clear();
    for (p, g) in path.points.iter().zip(&ws.ground) {
        let (omega, v_origin) = body_motion(model, data, p.body, rate);
        let pose = &data.body_pose[p.body];
        let mut v = v_origin + omega.cross(&(g - pose.translation.vector));
        if let PreparedKind::Moving(axes) = &p.kind {
            let (_, d) = local_location(p, &data.q);
            let mut local = V3::zeros();
            for a in 0..3 {
                if let Some(c) = axes[a].coordinate() {
                    local[a] = d[a] * rate[c];
                }
            }
            v += pose.rotation * local;
        }
        ws.dual_ground
            .push(D3::from_fn(|i, _| Dual64::new(g[i], v[i])));
    }
}

/// Angular velocity of `body` and velocity of its origin (ground) for the
/// coordinate rates `rate`.
fn body_motion(model: &Model, data: &Data, body: BodyIndex, rate: &[f64]) -> (V3, V3) {
    let origin = data.body_pose[body].translation.vector;
    let (mut omega, mut v) = (V3::zeros(), V3::zeros());
    let mut b = body;
    while let Some(j) = model.bodies[b].joint {
        let arm = origin - data.joint_origin[j];
        for c in data.joint_columns[j].clone() {
            let u = rate[data.column_coordinate[c]];
            if u != 0.0 {
                omega += data.column_angular[c] * u;
                v += (data.column_linear[c] + data.column_angular[c].cross(&arm)) * u;
            }
        }
        b = model.joints[j].parent_frame.body;
    }
    (omega, v)
}

/// The pose of `body` in ground with its derivative: `dR/dt = [omega]x R`,
/// so the quaternion's derivative is `(0, omega)/2 * q`.
fn dual_pose(data: &Data, body: BodyIndex, omega: &V3, v_origin: &V3) -> Isometry3<Dual64> {
    let pose = &data.body_pose[body];
    let q = UnitQuaternion::from_rotation_matrix(&pose.rotation).into_inner();
    let dq = Quaternion::from_imag(*omega) * q * 0.5;
    let dual = |a: f64, b: f64| Dual64::new(a, b);
    let rotation = Quaternion::new(
        dual(q.w, dq.w),
        dual(q.i, dq.i),
        dual(q.j, dq.j),
        dual(q.k, dq.k),
    );
    let t = pose.translation.vector;
    Isometry3::from_parts(
        Translation3::from(D3::from_fn(|i, _| dual(t[i], v_origin[i]))),
        Unit::new_unchecked(rotation),
    )
}

//! Applying a [`ScaleSet`] to a model: OpenSim's `Model::scale`
//! (`preScale`, `scale`, `Body::scaleInertialProperties`, the target
//! mass, `postScale`).
//!
//! What scales with a body's factors `s` (opensim-core `Model.cpp`,
//! `Body.cpp`, `OffsetFrame.h`, `SpatialTransform.cpp`, `Station.cpp`,
//! `PathPoint.cpp`, `MovingPathPoint.cpp`, `Wrap*.cpp`,
//! `CoordinateCouplerConstraint.cpp`, `ActivationFiberLengthMuscle.cpp`,
//! `Ligament.cpp`): mass centres; offset-frame translations (joint, weld
//! and bushing frames, by the factors of the body they are fixed on);
//! CustomJoint translation functions that are not the identity (wrapped
//! in a MultiplierFunction by `|axis| . s` of the parent body); markers;
//! fixed and conditional path points; the coordinate-driven functions of
//! moving path points; wrap-object translations and sizes; coupler scale
//! factors whose dependent coordinate is a translation; attached-geometry
//! `scale_factors`. Then inertias (and masses unless the distribution is
//! preserved), the optional total mass, and finally muscle optimal fibre
//! and tendon slack lengths and ligament resting lengths by the ratio of
//! the path lengths in the default pose after and before.

use nalgebra::Vector3;

use msk_formats::xml::Element;
use msk_mechanics::kinematics::{self, Data};
use msk_model::coupling::Coupling;
use msk_model::function::Function;
use msk_model::model::{
    Bushing, Constraint, ForceKind, GeometryPath, JointKind, Model, MotionType, NonlinearBushing,
    PathPointKind, WrapShape,
};
use msk_model::rotation::rotation_xyz;
use msk_muscle::path::{evaluate_path, MusclePath, PathWorkspace};

use crate::error::ScaleError;
use crate::scale_set::ScaleSet;

/// `SimTK::SignificantReal` (`Eps^(7/8)`).
pub const SIGNIFICANT_REAL: f64 = 1.9323349832288915e-14;

/// The model's default pose: default coordinate values with coupler
/// constraints satisfied (dependents set from their independents), the
/// state `Model::initSystem` assembles for these models.
pub fn default_pose(model: &Model) -> Result<Vec<f64>, ScaleError> {
    let mut q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
    let coupling = Coupling::new(model)
        .map_err(|e| ScaleError::input(format!("model {:?}", model.name), e.to_string()))?;
    coupling.apply_positions(&mut q);
    Ok(q)
}

/// Lengths in the default pose of every muscle and ligament path, in
/// ForceSet order (`None` for other forces).
pub fn path_lengths(model: &Model) -> Result<Vec<Option<f64>>, ScaleError> {
    let q = default_pose(model)?;
    let mut data = Data::new(model);
    kinematics::update_positions(model, &mut data, &q);
    let mut ws = PathWorkspace::new(model);
    let mut out = Vec::with_capacity(model.forces.len());
    for f in &model.forces {
        let path = match &f.kind {
            ForceKind::Muscle(m) => Some(&m.path),
            ForceKind::Ligament { path, .. } => Some(path),
            _ => None,
        };
        out.push(match path {
            Some(p) => {
                let prepared = MusclePath::new(model, &f.name, p).map_err(|e| {
                    ScaleError::input(format!("model {:?}", model.name), e.to_string())
                })?;
                Some(evaluate_path(model, &data, &prepared, &mut ws).length)
            }
            None => None,
        });
    }
    Ok(out)
}

/// What [`scale_model`] did besides changing the model.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScaleReport {
    /// Total mass before and after.
    pub mass: [f64; 2],
    /// Per force: the path-length ratio applied to its length properties.
    pub length_ratios: Vec<(String, f64)>,
    /// Non-fatal remarks.
    pub warnings: Vec<String>,
}

/// Scale `model` in place by `set` (`Model::scale`). Masses are scaled by
/// `|sx sy sz|` unless `preserve_mass_distribution`; then, if
/// `final_mass > 0`, every mass and inertia is multiplied by
/// `final_mass / total` so that the total is `final_mass`.
pub fn scale_model(
    model: &mut Model,
    set: &ScaleSet,
    preserve_mass_distribution: bool,
    final_mass: f64,
) -> Result<ScaleReport, ScaleError> {
    let mut report = ScaleReport {
        mass: [model.total_mass(), 0.0],
        ..Default::default()
    };
    let before = path_lengths(model)?;
    scale_geometry(model, set)?;
    for b in 1..model.bodies.len() {
        if let Some(s) = set.body_factors(model, b) {
            scale_inertial_properties(&mut model.bodies[b], &s, !preserve_mass_distribution);
        }
    }
    if final_mass > 0.0 {
        set_total_mass(model, final_mass)?;
    }
    let after = path_lengths(model)?;
    for (i, f) in model.forces.iter_mut().enumerate() {
        let (Some(l0), Some(l1)) = (before[i], after[i]) else {
            continue;
        };
        if l0 <= 0.0 {
            continue;
        }
        let ratio = l1 / l0;
        match &mut f.kind {
            ForceKind::Muscle(m) => {
                m.optimal_fiber_length *= ratio;
                m.tendon_slack_length *= ratio;
            }
            ForceKind::Ligament { resting_length, .. } => *resting_length *= ratio,
            _ => continue,
        }
        report.length_ratios.push((f.name.clone(), ratio));
    }
    report.mass[1] = model.total_mass();
    Ok(report)
}

/// Multiply every body mass and inertia by `target / total` (`Body::scaleMass`),
/// checking the result as `Model::scale` does. Unlike OpenSim, the last
/// few ulps of rounding are moved onto the heaviest body so that the total
/// equals `target` exactly.
pub fn set_total_mass(model: &mut Model, target: f64) -> Result<(), ScaleError> {
    let total = model.total_mass();
    if total.is_nan() || total <= 0.0 {
        return Err(ScaleError::input(
            format!("model {:?}", model.name),
            format!("total mass is {total}; cannot scale it to {target} kg"),
        ));
    }
    let factor = target / total;
    for b in model.bodies.iter_mut().skip(1) {
        b.mass *= factor;
        for v in &mut b.inertia {
            *v *= factor;
        }
    }
    // The products leave the sum a few ulps off the target; give the
    // residual to the heaviest body (a relative change of ~1e-16 in its
    // mass) so that the total is the subject mass exactly.
    if let Some(heaviest) = (1..model.bodies.len())
        .max_by(|&a, &b| model.bodies[a].mass.total_cmp(&model.bodies[b].mass))
    {
        for _ in 0..4 {
            let residual = target - model.total_mass();
            if residual == 0.0 {
                break;
            }
            model.bodies[heaviest].mass += residual;
        }
    }
    let new = model.total_mass();
    if (target - new).abs() / target > SIGNIFICANT_REAL {
        return Err(ScaleError::Computation(format!(
            "scaled model mass {new} does not match the subject mass {target}"
        )));
    }
    Ok(())
}

/// Everything but the inertial properties (`ModelComponent::scale` of every component).
fn scale_geometry(model: &mut Model, set: &ScaleSet) -> Result<(), ScaleError> {
    let factors: Vec<Option<Vector3<f64>>> = (0..model.bodies.len())
        .map(|b| set.body_factors(model, b))
        .collect();
    let of = |b: usize| factors.get(b).copied().flatten();

    for (b, body) in model.bodies.iter_mut().enumerate() {
        if let Some(s) = of(b) {
            body.mass_center.component_mul_assign(&s);
            scale_visual(&mut body.visual, &s);
        }
    }
    let motion: Vec<(MotionType, usize)> = model
        .coordinates
        .iter()
        .map(|c| (c.motion_type, c.joint))
        .collect();
    for joint in &mut model.joints {
        for f in [&mut joint.parent_frame, &mut joint.child_frame] {
            if let Some(s) = of(f.body) {
                f.translation.component_mul_assign(&s);
            }
        }
        if joint.kind != JointKind::Custom {
            continue;
        }
        let Some(s) = of(joint.parent_frame.body) else {
            continue;
        };
        for axis in joint.axes.iter_mut().skip(3) {
            if matches!(axis.function, Function::Linear { slope, intercept } if slope == 1.0 && intercept == 0.0)
            {
                continue;
            }
            let factor = axis.axis.abs().dot(&s);
            multiply(&mut axis.function, factor);
        }
    }
    let parent_body: Vec<usize> = model.joints.iter().map(|j| j.parent_frame.body).collect();
    for c in &mut model.constraints {
        match c {
            Constraint::CoordinateCoupler {
                name,
                dependent,
                scale_factor,
                ..
            } => {
                let (mt, joint) = motion[*dependent];
                if mt != MotionType::Translational {
                    continue;
                }
                let Some(s) = of(parent_body[joint]) else {
                    continue;
                };
                if s.x != s.y || s.x != s.z {
                    return Err(ScaleError::input(
                        format!("constraint {name:?}"),
                        format!("non-uniform scaling ({}, {}, {}) of a coupler whose dependent coordinate is a translation is not defined (OpenSim refuses it too)", s.x, s.y, s.z),
                    ));
                }
                *scale_factor *= s.x;
            }
            Constraint::Weld { frame1, frame2, .. } => {
                for f in [frame1, frame2] {
                    if let Some(s) = of(f.body) {
                        f.translation.component_mul_assign(&s);
                    }
                }
            }
            // PointConstraint has no extendScale in OpenSim.
            Constraint::Point { .. } => {}
        }
    }
    for m in &mut model.markers {
        if let Some(s) = of(m.body) {
            m.location.component_mul_assign(&s);
        }
    }
    for f in &mut model.forces {
        match &mut f.kind {
            ForceKind::Muscle(m) => scale_path(&mut m.path, &of),
            ForceKind::Ligament { path, .. } => scale_path(path, &of),
            ForceKind::Bushing(Bushing { frame1, frame2, .. })
            | ForceKind::NonlinearBushing(NonlinearBushing { frame1, frame2, .. }) => {
                for fr in [frame1, frame2] {
                    if let Some(s) = of(fr.body) {
                        fr.translation.component_mul_assign(&s);
                    }
                }
            }
            _ => {}
        }
    }
    for w in &mut model.wrap_objects {
        let Some(s) = of(w.body) else { continue };
        w.translation.component_mul_assign(&s);
        let r = rotation_xyz(&w.xyz_body_rotation);
        let local = |i: usize| r.column(i).component_mul(&s).norm();
        match &mut w.shape {
            WrapShape::Cylinder { radius, length } => {
                *radius *= (local(0) + local(1)) * 0.5;
                *length *= local(2);
            }
            WrapShape::Ellipsoid { dimensions } => {
                for i in 0..3 {
                    dimensions[i] *= local(i);
                }
            }
            WrapShape::Sphere { radius } => *radius *= s.sum() / 3.0,
            WrapShape::Torus {
                inner_radius,
                outer_radius,
            } => {
                let xy = (local(0) + local(1)) * 0.5;
                *inner_radius *= xy;
                *outer_radius *= xy;
            }
        }
        scale_visual(&mut w.visual, &s);
    }
    Ok(())
}

fn scale_path(path: &mut GeometryPath, of: &dyn Fn(usize) -> Option<Vector3<f64>>) {
    for p in &mut path.points {
        let Some(s) = of(p.body) else { continue };
        match &mut p.kind {
            PathPointKind::Fixed | PathPointKind::Conditional { .. } => {
                p.location.component_mul_assign(&s)
            }
            PathPointKind::Moving { x, y, z, .. } => {
                for (i, axis) in [x, y, z].into_iter().enumerate() {
                    if let Some((_, f)) = axis {
                        multiply(f, s[i]);
                    }
                }
            }
        }
    }
}

/// `f <- factor * f`, folding into an existing MultiplierFunction as OpenSim does.
fn multiply(f: &mut Function, factor: f64) {
    if let Function::Multiplier { scale, .. } = f {
        *scale *= factor;
        return;
    }
    let inner = std::mem::replace(f, Function::Constant(0.0));
    *f = Function::Multiplier {
        function: Box::new(inner),
        scale: factor,
    };
}

/// Multiply every `<scale_factors>` in attached-geometry XML by `s`
/// (`Frame::scaleAttachedGeometry`; display only).
fn scale_visual(elements: &mut [Element], s: &Vector3<f64>) {
    for e in elements {
        if e.tag == "scale_factors" {
            let v: Vec<f64> = e
                .text
                .split_whitespace()
                .filter_map(|t| t.parse().ok())
                .collect();
            if let [x, y, z] = v[..] {
                e.text = format!(" {} {} {}", x * s.x, y * s.y, z * s.z);
            }
        }
        scale_visual(&mut e.children, s);
    }
}

/// `SimTK::isNumericallyEqual` with the default tolerance.
fn numerically_equal(a: f64, b: f64) -> bool {
    let scale = a.abs().max(b.abs()).max(1.0);
    (a - b).abs() <= SIGNIFICANT_REAL * scale
}

/// `Body::scaleInertialProperties`: mass by `|sx sy sz|` when `scale_mass`;
/// inertia by `s^2` (and the mass factor) for uniform factors, otherwise
/// through the cylinder approximation about the smallest moment.
pub fn scale_inertial_properties(
    body: &mut msk_model::model::Body,
    s: &Vector3<f64>,
    scale_mass: bool,
) {
    let unscaled_mass = body.mass;
    let mass_factor = (s.x * s.y * s.z).abs();
    if scale_mass {
        body.mass *= mass_factor;
    }
    let mass = body.mass;
    let mut i = body.inertia_matrix();
    if mass <= f64::EPSILON {
        i.fill(0.0);
    } else if numerically_equal(s.x, s.y) && numerically_equal(s.y, s.z) {
        if scale_mass {
            i *= mass_factor;
        }
        i *= s.x * s.x;
    } else {
        let axis = if i[(0, 0)] <= i[(1, 1)] {
            if i[(0, 0)] <= i[(2, 2)] {
                0
            } else {
                2
            }
        } else if i[(1, 1)] <= i[(2, 2)] {
            1
        } else {
            2
        };
        let term = 2.0 * i[(axis, axis)] / unscaled_mass;
        let radius = if term < 0.0 { 0.0 } else { term.sqrt() };
        let oa = if axis == 0 { 1 } else { 0 };
        let term = 12.0 * (i[(oa, oa)] - 0.25 * unscaled_mass * radius * radius) / unscaled_mass;
        let mut length = if term < 0.0 { 0.0 } else { term.sqrt() };
        length *= s[axis];
        let (a, b) = match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let rad_sqr = radius * s[a] * radius * s[b];
        let side = mass * ((length * length / 12.0) + 0.25 * rad_sqr);
        for k in 0..3 {
            i[(k, k)] = if k == axis {
                0.5 * mass * rad_sqr
            } else {
                side
            };
        }
        for (r, c) in [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)] {
            i[(r, c)] *= s[r] * s[c];
            if scale_mass {
                i[(r, c)] *= mass_factor;
            }
        }
    }
    body.set_inertia_matrix(&i);
}

#[cfg(test)]
mod tests {
    use super::*;
    use msk_model::model::Body;

    fn body(mass: f64, inertia: [f64; 6]) -> Body {
        Body {
            name: "b".into(),
            mass,
            mass_center: Vector3::zeros(),
            inertia,
            joint: None,
            visual: Vec::new(),
        }
    }

    #[test]
    fn uniform_scaling_multiplies_inertia_by_mass_factor_and_square() {
        let mut b = body(2.0, [1.0, 2.0, 3.0, 0.1, 0.2, 0.3]);
        scale_inertial_properties(&mut b, &Vector3::repeat(1.5), true);
        assert!((b.mass - 2.0 * 1.5f64.powi(3)).abs() < 1e-14);
        let k = 1.5f64.powi(5);
        for (v, v0) in b.inertia.iter().zip([1.0, 2.0, 3.0, 0.1, 0.2, 0.3]) {
            assert!((v - v0 * k).abs() < 1e-13, "{v} vs {}", v0 * k);
        }
    }

    #[test]
    fn cylinder_approximation_recovers_a_scaled_cylinder() {
        // Solid cylinder along y: m = 3, r = 0.1, l = 0.8.
        let (m, r, l) = (3.0, 0.1, 0.8);
        let ia = 0.5 * m * r * r;
        let it = m * (l * l / 12.0 + r * r / 4.0);
        let mut b = body(m, [it, ia, it, 0.0, 0.0, 0.0]);
        let s = Vector3::new(1.2, 1.5, 1.2);
        scale_inertial_properties(&mut b, &s, false);
        let (r2, l2) = (r * 1.2, l * 1.5);
        assert!((b.inertia[1] - 0.5 * m * r2 * r2).abs() < 1e-15);
        assert!((b.inertia[0] - m * (l2 * l2 / 12.0 + r2 * r2 / 4.0)).abs() < 1e-15);
        assert!((b.inertia[2] - b.inertia[0]).abs() < 1e-15);
    }

    #[test]
    fn massless_body_gets_zero_inertia() {
        let mut b = body(0.0, [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
        scale_inertial_properties(&mut b, &Vector3::new(1.0, 2.0, 3.0), true);
        assert_eq!(b.inertia, [0.0; 6]);
    }
}

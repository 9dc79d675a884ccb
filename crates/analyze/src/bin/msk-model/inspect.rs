//! `msk-model inspect`: what a model contains, as text or JSON.
//!
//! The JSON form reports every property msk reads and uses, under OpenSim's
//! property names ([`properties`] describes the conventions), so that a
//! script can compare it with OpenSim's getters on the same file.

mod properties;

use msk_model::model::{Constraint, ForceKind, Model, MotionType, WrapShape};
use properties::MuscleProperties;
use serde::Serialize;
use serde_json::Value;

/// The summary printed by `inspect`; its JSON form is stable for scripts.
#[derive(Serialize)]
pub struct Summary<'a> {
    name: &'a str,
    opensim_version: u32,
    gravity: [f64; 3],
    total_mass: f64,
    counts: Counts,
    bodies: Vec<BodySummary<'a>>,
    joints: Vec<JointSummary<'a>>,
    coordinates: Vec<CoordinateSummary<'a>>,
    constraints: Vec<Value>,
    markers: Vec<MarkerSummary<'a>>,
    muscles: Vec<MuscleProperties<'a>>,
    other_forces: Vec<Value>,
    wrap_objects: Vec<WrapSummary<'a>>,
    ignored: Vec<IgnoredSummary<'a>>,
    warnings: &'a [String],
}

#[derive(Serialize)]
struct Counts {
    bodies: usize,
    joints: usize,
    coordinates: usize,
    locked_coordinates: usize,
    constraints: usize,
    coupler_constraints: usize,
    markers: usize,
    muscles: usize,
    other_forces: usize,
    wrap_objects: usize,
    ignored: usize,
}

#[derive(Serialize)]
struct BodySummary<'a> {
    name: &'a str,
    mass: f64,
    mass_center: [f64; 3],
    /// `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` about the mass centre, as OpenSim writes it.
    inertia: [f64; 6],
}

#[derive(Serialize)]
struct JointSummary<'a> {
    name: &'a str,
    class: &'static str,
    parent: &'a str,
    child: &'a str,
    parent_frame: Value,
    child_frame: Value,
    coordinates: Vec<&'a str>,
}

#[derive(Serialize)]
struct CoordinateSummary<'a> {
    name: &'a str,
    joint: &'a str,
    motion_type: &'static str,
    range: [f64; 2],
    default_value: f64,
    default_speed_value: f64,
    locked: bool,
    clamped: bool,
    prescribed: bool,
    is_free_to_satisfy_constraints: bool,
}

#[derive(Serialize)]
struct MarkerSummary<'a> {
    name: &'a str,
    body: &'a str,
    location: [f64; 3],
    fixed: bool,
}

#[derive(Serialize)]
struct WrapSummary<'a> {
    name: &'a str,
    body: &'a str,
    shape: &'static str,
    active: bool,
    quadrant: &'a str,
    translation: [f64; 3],
    xyz_body_rotation: [f64; 3],
    #[serde(flatten)]
    dimensions: Value,
}

#[derive(Serialize)]
struct IgnoredSummary<'a> {
    class: &'a str,
    name: &'a str,
    reason: &'a str,
}

fn motion_type_name(m: MotionType) -> &'static str {
    match m {
        MotionType::Rotational => "rotational",
        MotionType::Translational => "translational",
        MotionType::Coupled => "coupled",
    }
}

fn shape_name(s: &WrapShape) -> &'static str {
    match s {
        WrapShape::Cylinder { .. } => "WrapCylinder",
        WrapShape::Sphere { .. } => "WrapSphere",
        WrapShape::Ellipsoid { .. } => "WrapEllipsoid",
        WrapShape::Torus { .. } => "WrapTorus",
    }
}

impl<'a> Summary<'a> {
    /// Summarize `model`; `warnings` are those of loading it.
    pub fn new(model: &'a Model, warnings: &'a [String]) -> Self {
        let body_name = |i: usize| model.bodies[i].name.as_str();
        let muscles: Vec<MuscleProperties<'a>> = model
            .muscles()
            .map(|(f, m)| MuscleProperties::new(model, f, m))
            .collect();
        let other_forces: Vec<Value> = model
            .forces
            .iter()
            .filter(|f| !matches!(f.kind, ForceKind::Muscle(_)))
            .map(|f| properties::other_force(model, f))
            .collect();
        let counts = Counts {
            bodies: model.bodies.len(),
            joints: model.joints.len(),
            coordinates: model.coordinates.len(),
            locked_coordinates: model.coordinates.iter().filter(|c| c.locked).count(),
            constraints: model.constraints.len(),
            coupler_constraints: model
                .constraints
                .iter()
                .filter(|c| matches!(c, Constraint::CoordinateCoupler { .. }))
                .count(),
            markers: model.markers.len(),
            muscles: muscles.len(),
            other_forces: other_forces.len(),
            wrap_objects: model.wrap_objects.len(),
            ignored: model.ignored.len(),
        };
        Self {
            name: &model.name,
            opensim_version: model.source_version,
            gravity: model.gravity.into(),
            total_mass: model.total_mass(),
            counts,
            bodies: model
                .bodies
                .iter()
                .map(|b| BodySummary {
                    name: &b.name,
                    mass: b.mass,
                    mass_center: b.mass_center.into(),
                    inertia: b.inertia,
                })
                .collect(),
            joints: model
                .joints
                .iter()
                .map(|j| JointSummary {
                    name: &j.name,
                    class: j.kind.class_name(),
                    parent: body_name(j.parent_frame.body),
                    child: body_name(j.child_frame.body),
                    parent_frame: properties::frame(model, &j.parent_frame),
                    child_frame: properties::frame(model, &j.child_frame),
                    coordinates: j
                        .coordinates
                        .iter()
                        .map(|&c| model.coordinates[c].name.as_str())
                        .collect(),
                })
                .collect(),
            coordinates: model
                .coordinates
                .iter()
                .map(|c| CoordinateSummary {
                    name: &c.name,
                    joint: &model.joints[c.joint].name,
                    motion_type: motion_type_name(c.motion_type),
                    range: c.range,
                    default_value: c.default_value,
                    default_speed_value: c.default_speed,
                    locked: c.locked,
                    clamped: c.clamped,
                    prescribed: c.prescribed,
                    is_free_to_satisfy_constraints: c.free_to_satisfy_constraints,
                })
                .collect(),
            constraints: model
                .constraints
                .iter()
                .map(|c| properties::constraint(model, c))
                .collect(),
            markers: model
                .markers
                .iter()
                .map(|m| MarkerSummary {
                    name: &m.name,
                    body: body_name(m.body),
                    location: m.location.into(),
                    fixed: m.fixed,
                })
                .collect(),
            muscles,
            other_forces,
            wrap_objects: model
                .wrap_objects
                .iter()
                .map(|w| WrapSummary {
                    name: &w.name,
                    body: body_name(w.body),
                    shape: shape_name(&w.shape),
                    active: w.active,
                    quadrant: &w.quadrant,
                    translation: w.translation.into(),
                    xyz_body_rotation: w.xyz_body_rotation.into(),
                    dimensions: properties::wrap_shape(&w.shape),
                })
                .collect(),
            ignored: model
                .ignored
                .iter()
                .map(|i| IgnoredSummary {
                    class: &i.class,
                    name: &i.name,
                    reason: &i.reason,
                })
                .collect(),
            warnings,
        }
    }

    /// Human-readable report.
    pub fn to_text(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let c = &self.counts;
        let _ = writeln!(
            s,
            "model {} (OpenSim document version {}), total mass {:.3} kg, gravity {:?}",
            self.name, self.opensim_version, self.total_mass, self.gravity
        );
        let _ = writeln!(
            s,
            "{} bodies, {} joints, {} coordinates ({} locked), {} constraints ({} couplers), \
             {} markers, {} muscles, {} other forces, {} wrap objects, {} ignored components",
            c.bodies,
            c.joints,
            c.coordinates,
            c.locked_coordinates,
            c.constraints,
            c.coupler_constraints,
            c.markers,
            c.muscles,
            c.other_forces,
            c.wrap_objects,
            c.ignored
        );
        let _ = writeln!(s, "\njoints:");
        for j in &self.joints {
            let _ = writeln!(
                s,
                "  {:<24} {:<15} {} -> {}  [{}]",
                j.name,
                j.class,
                j.parent,
                j.child,
                j.coordinates.join(", ")
            );
        }
        let _ = writeln!(s, "\ncoordinates:");
        for q in &self.coordinates {
            let mut flags = Vec::new();
            if q.locked {
                flags.push("locked");
            }
            if q.clamped {
                flags.push("clamped");
            }
            if q.prescribed {
                flags.push("prescribed");
            }
            let _ = writeln!(
                s,
                "  {:<24} {:<13} range [{:.6}, {:.6}] default {:.6} {}",
                q.name,
                q.motion_type,
                q.range[0],
                q.range[1],
                q.default_value,
                flags.join(" ")
            );
        }
        for (title, list) in [
            ("constraints", &self.constraints),
            ("other forces", &self.other_forces),
        ] {
            if list.is_empty() {
                continue;
            }
            let _ = writeln!(s, "\n{title}:");
            for item in list {
                let field = |k: &str| item[k].as_str().unwrap_or("");
                let _ = writeln!(s, "  {:<32} {}", field("name"), field("class"));
            }
        }
        if !self.muscles.is_empty() {
            let _ = writeln!(
                s,
                "\nmuscles:                          class                          F0 (N)   l_opt (m)  l_ts (m)  control"
            );
            for m in &self.muscles {
                let _ = writeln!(
                    s,
                    "  {:<32} {:<28} {:>8.1} {:>10.4} {:>9.4}  [{}, {}]",
                    m.name(),
                    m.class(),
                    m.max_isometric_force.0,
                    m.optimal_fiber_length.0,
                    m.tendon_slack_length.0,
                    m.min_control.0,
                    m.max_control.0
                );
            }
        }
        if !self.markers.is_empty() {
            let names: Vec<&str> = self.markers.iter().map(|m| m.name).collect();
            let _ = writeln!(s, "\nmarkers: {}", names.join(", "));
        }
        if !self.wrap_objects.is_empty() {
            let _ = writeln!(s, "\nwrap objects:");
            for w in &self.wrap_objects {
                let _ = writeln!(s, "  {:<24} {:<14} on {}", w.name, w.shape, w.body);
            }
        }
        if !self.ignored.is_empty() {
            let _ = writeln!(s, "\nignored components (not modelled):");
            for i in &self.ignored {
                let _ = writeln!(s, "  {:<24} {:<24} {}", i.class, i.name, i.reason);
            }
        }
        s
    }
}

//! A [`Model`] to an OpenSim 4 (`Version="40000"`) document.

use std::path::Path;

use super::functions::{function_element, num_el, nums_el};
use super::OsimError;
use crate::model::{
    BodyFrame, BushingCurve, Constraint, Coordinate, Force, ForceKind, GeometryPath, Joint,
    JointKind, Model, NonlinearBushing, PathPointKind, Property, WrapObject, WrapShape,
};
use msk_formats::xml::Element;

/// The document text of `model`.
pub fn to_string(model: &Model) -> String {
    document(model).to_document_string()
}

/// Write `model` to `path` atomically (a temporary file in the same
/// directory, renamed over the target).
pub fn write(model: &Model, path: &Path) -> Result<(), OsimError> {
    let text = to_string(model);
    msk_formats::atomic::write_atomic_io(path, |w| w.write_all(text.as_bytes())).map_err(|source| {
        OsimError::Write {
            path: path.to_path_buf(),
            source,
        }
    })
}

fn text(tag: &str, t: impl Into<String>) -> Element {
    Element::new(tag).with_text(t)
}

fn vec3(tag: &str, v: &nalgebra::Vector3<f64>) -> Element {
    nums_el(tag, &[v.x, v.y, v.z])
}

fn boolean(tag: &str, b: bool) -> Element {
    text(tag, b.to_string())
}

fn set(class: &str, name: &str, objects: Vec<Element>) -> Element {
    let mut o = Element::new("objects");
    o.children = objects;
    Element::new(class)
        .with_attr("name", name)
        .with_child(o)
        .with_child(Element::new("groups"))
}

fn body_path(model: &Model, body: usize) -> String {
    if body == 0 {
        "/ground".into()
    } else {
        format!("/bodyset/{}", model.bodies[body].name)
    }
}

fn coordinate_path(model: &Model, c: usize) -> String {
    let coord = &model.coordinates[c];
    format!(
        "/jointset/{}/{}",
        model.joints[coord.joint].name, coord.name
    )
}

fn document(model: &Model) -> Element {
    let mut m = Element::new("Model").with_attr("name", model.name.clone());
    let ground = &model.bodies[0];
    let mut g = Element::new("Ground").with_attr("name", "ground");
    g.children.extend(ground.visual.iter().cloned());
    g.children.push(wrap_set(model, 0));
    m.children.push(g);
    m.children.push(vec3("gravity", &model.gravity));
    m.children.push(text("credits", model.credits.clone()));
    m.children
        .push(text("publications", model.publications.clone()));
    m.children
        .push(text("length_units", model.length_units.clone()));
    m.children
        .push(text("force_units", model.force_units.clone()));
    let bodies = (1..model.bodies.len())
        .map(|i| {
            let b = &model.bodies[i];
            let mut e = Element::new("Body").with_attr("name", b.name.clone());
            e.children.extend(b.visual.iter().cloned());
            e.children.push(wrap_set(model, i));
            e.children.push(num_el("mass", b.mass));
            e.children.push(vec3("mass_center", &b.mass_center));
            e.children.push(nums_el("inertia", &b.inertia));
            e
        })
        .collect();
    m.children.push(set("BodySet", "bodyset", bodies));
    let joints = model.joints.iter().map(|j| joint(model, j)).collect();
    m.children.push(set("JointSet", "jointset", joints));
    let constraints = model
        .constraints
        .iter()
        .map(|c| constraint(model, c))
        .collect();
    m.children
        .push(set("ConstraintSet", "constraintset", constraints));
    let forces = model.forces.iter().map(|f| force(model, f)).collect();
    m.children.push(set("ForceSet", "forceset", forces));
    let markers = model
        .markers
        .iter()
        .map(|mk| {
            Element::new("Marker")
                .with_attr("name", mk.name.clone())
                .with_child(text("socket_parent_frame", body_path(model, mk.body)))
                .with_child(vec3("location", &mk.location))
                .with_child(boolean("fixed", mk.fixed))
        })
        .collect();
    m.children.push(set("MarkerSet", "markerset", markers));
    m.children.extend(model.extra.iter().cloned());
    Element::new("OpenSimDocument")
        .with_attr("Version", "40000")
        .with_child(m)
}

fn wrap_set(model: &Model, body: usize) -> Element {
    let objects = model
        .wrap_objects
        .iter()
        .filter(|w| w.body == body)
        .map(wrap_object)
        .collect();
    set("WrapObjectSet", "wrapobjectset", objects)
}

fn wrap_object(w: &WrapObject) -> Element {
    let class = match w.shape {
        WrapShape::Cylinder { .. } => "WrapCylinder",
        WrapShape::Sphere { .. } => "WrapSphere",
        WrapShape::Ellipsoid { .. } => "WrapEllipsoid",
        WrapShape::Torus { .. } => "WrapTorus",
    };
    let mut e = Element::new(class).with_attr("name", w.name.clone());
    e.children.extend(w.visual.iter().cloned());
    e.children.push(boolean("active", w.active));
    e.children
        .push(vec3("xyz_body_rotation", &w.xyz_body_rotation));
    e.children.push(vec3("translation", &w.translation));
    e.children.push(text("quadrant", w.quadrant.clone()));
    match &w.shape {
        WrapShape::Cylinder { radius, length } => {
            e.children.push(num_el("radius", *radius));
            e.children.push(num_el("length", *length));
        }
        WrapShape::Sphere { radius } => e.children.push(num_el("radius", *radius)),
        WrapShape::Ellipsoid { dimensions } => e.children.push(vec3("dimensions", dimensions)),
        WrapShape::Torus {
            inner_radius,
            outer_radius,
        } => {
            e.children.push(num_el("inner_radius", *inner_radius));
            e.children.push(num_el("outer_radius", *outer_radius));
        }
    }
    e
}

/// The socket text for `frame`, pushing an offset frame into `frames` when
/// the frame is not the body itself.
fn frame_socket(model: &Model, frame: &BodyFrame, frames: &mut Element) -> String {
    let is_body = frame.name == model.bodies[frame.body].name
        && frame.translation == nalgebra::Vector3::zeros()
        && frame.orientation == nalgebra::Vector3::zeros();
    if is_body {
        return body_path(model, frame.body);
    }
    frames.children.push(
        Element::new("PhysicalOffsetFrame")
            .with_attr("name", frame.name.clone())
            .with_child(text("socket_parent", body_path(model, frame.body)))
            .with_child(vec3("translation", &frame.translation))
            .with_child(vec3("orientation", &frame.orientation)),
    );
    frame.name.clone()
}

fn coordinate(c: &Coordinate) -> Element {
    let mut e = Element::new("Coordinate")
        .with_attr("name", c.name.clone())
        .with_child(num_el("default_value", c.default_value))
        .with_child(num_el("default_speed_value", c.default_speed))
        .with_child(nums_el("range", &c.range))
        .with_child(boolean("clamped", c.clamped))
        .with_child(boolean("locked", c.locked));
    if let Some(f) = &c.prescribed_function {
        e.children.push(function_element(f, "prescribed_function"));
    }
    e.children.push(boolean("prescribed", c.prescribed));
    e.children.push(boolean(
        "is_free_to_satisfy_constraints",
        c.free_to_satisfy_constraints,
    ));
    e
}

const AXIS_NAMES: [&str; 6] = [
    "rotation1",
    "rotation2",
    "rotation3",
    "translation1",
    "translation2",
    "translation3",
];

fn joint(model: &Model, j: &Joint) -> Element {
    let mut frames = Element::new("frames");
    let parent = frame_socket(model, &j.parent_frame, &mut frames);
    let child = frame_socket(model, &j.child_frame, &mut frames);
    let mut coords = Element::new("coordinates");
    coords.children = j
        .coordinates
        .iter()
        .map(|&c| coordinate(&model.coordinates[c]))
        .collect();
    let mut e = Element::new(j.kind.class_name())
        .with_attr("name", j.name.clone())
        .with_child(text("socket_parent_frame", parent))
        .with_child(text("socket_child_frame", child))
        .with_child(coords)
        .with_child(frames);
    if j.kind == JointKind::Custom {
        let mut st = Element::new("SpatialTransform");
        for (axis, name) in j.axes.iter().zip(AXIS_NAMES) {
            let names: Vec<&str> = axis
                .coordinates
                .iter()
                .map(|&c| model.coordinates[c].name.as_str())
                .collect();
            st.children.push(
                Element::new("TransformAxis")
                    .with_attr("name", name)
                    .with_child(text("coordinates", names.join(" ")))
                    .with_child(vec3("axis", &axis.axis))
                    .with_child(function_element(&axis.function, "function")),
            );
        }
        e.children.push(st);
    }
    e
}

fn constraint(model: &Model, c: &Constraint) -> Element {
    let e = Element::new(c.class_name()).with_attr("name", c.name().to_string());
    match c {
        Constraint::CoordinateCoupler {
            enforced,
            independent,
            dependent,
            function,
            scale_factor,
            ..
        } => {
            let names: Vec<&str> = independent
                .iter()
                .map(|&i| model.coordinates[i].name.as_str())
                .collect();
            e.with_child(boolean("isEnforced", *enforced))
                .with_child(function_element(function, "coupled_coordinates_function"))
                .with_child(text("independent_coordinate_names", names.join(" ")))
                .with_child(text(
                    "dependent_coordinate_name",
                    model.coordinates[*dependent].name.clone(),
                ))
                .with_child(num_el("scale_factor", *scale_factor))
        }
        Constraint::Weld {
            enforced,
            frame1,
            frame2,
            ..
        } => {
            let mut frames = Element::new("frames");
            let s1 = frame_socket(model, frame1, &mut frames);
            let s2 = frame_socket(model, frame2, &mut frames);
            e.with_child(boolean("isEnforced", *enforced))
                .with_child(text("socket_frame1", s1))
                .with_child(text("socket_frame2", s2))
                .with_child(frames)
        }
        Constraint::Point {
            enforced,
            body1,
            location1,
            body2,
            location2,
            ..
        } => e
            .with_child(boolean("isEnforced", *enforced))
            .with_child(text("socket_body_1", body_path(model, *body1)))
            .with_child(vec3("location_body_1", location1))
            .with_child(text("socket_body_2", body_path(model, *body2)))
            .with_child(vec3("location_body_2", location2)),
    }
}

fn path(model: &Model, p: &GeometryPath) -> Element {
    let points = p
        .points
        .iter()
        .map(|pt| {
            let class = match pt.kind {
                PathPointKind::Fixed => "PathPoint",
                PathPointKind::Conditional { .. } => "ConditionalPathPoint",
                PathPointKind::Moving { .. } => "MovingPathPoint",
            };
            let mut e = Element::new(class)
                .with_attr("name", pt.name.clone())
                .with_child(text("socket_parent_frame", body_path(model, pt.body)))
                .with_child(vec3("location", &pt.location));
            match &pt.kind {
                PathPointKind::Fixed => {}
                PathPointKind::Conditional { coordinate, range } => {
                    e.children.push(nums_el("range", range));
                    e.children.push(text(
                        "socket_coordinate",
                        coordinate_path(model, *coordinate),
                    ));
                }
                PathPointKind::Moving { x, y, z, constant } => {
                    for (i, f) in [x, y, z].into_iter().enumerate() {
                        let a = ["x", "y", "z"][i];
                        let prop = format!("{a}_location");
                        if let Some((q, f)) = f {
                            e.children.push(function_element(f, &prop));
                            e.children.push(text(
                                &format!("socket_{a}_coordinate"),
                                coordinate_path(model, *q),
                            ));
                        } else if let Some(f) = &constant[i] {
                            e.children.push(function_element(f, &prop));
                        }
                    }
                }
            }
            e
        })
        .collect();
    let wraps = p
        .wraps
        .iter()
        .map(|w| {
            Element::new("PathWrap")
                .with_child(text(
                    "wrap_object",
                    model.wrap_objects[w.wrap_object].name.clone(),
                ))
                .with_child(text("method", w.method.clone()))
                .with_child(text("range", format!("{} {}", w.range[0], w.range[1])))
        })
        .collect();
    let mut e = Element::new("GeometryPath").with_attr("name", "path");
    e.children.push(set("PathPointSet", "pathpointset", points));
    e.children.push(set("PathWrapSet", "pathwrapset", wraps));
    e.children.extend(p.visual.iter().cloned());
    e
}

/// Append `props` as the file's elements (bodies by name).
fn properties(c: &mut Vec<Element>, model: &Model, props: &[(&str, Property)]) {
    for &(name, p) in props {
        c.push(match p {
            Property::Number(v) => num_el(name, v),
            Property::Flag(b) => boolean(name, b),
            Property::Vector(v) => vec3(name, v),
            Property::Body(b) => text(name, model.bodies[b].name.clone()),
        });
    }
}

fn control(e: &mut Element, c: &[f64; 2]) {
    e.children.push(num_el("min_control", c[0]));
    e.children.push(num_el("max_control", c[1]));
}

fn force(model: &Model, f: &Force) -> Element {
    if f.kind == ForceKind::Other {
        return f.extra.first().cloned().unwrap_or_else(|| {
            Element::new(f.class.clone())
                .with_attr("name", f.name.clone())
                .with_child(boolean("appliesForce", f.applies_force))
        });
    }
    let mut e = Element::new(f.class.clone())
        .with_attr("name", f.name.clone())
        .with_child(boolean("appliesForce", f.applies_force));
    let c = &mut e.children;
    match &f.kind {
        ForceKind::Muscle(m) => {
            c.push(num_el("min_control", m.control[0]));
            c.push(num_el("max_control", m.control[1]));
            c.push(num_el("max_isometric_force", m.max_isometric_force));
            c.push(num_el("optimal_fiber_length", m.optimal_fiber_length));
            c.push(num_el("tendon_slack_length", m.tendon_slack_length));
            c.push(num_el(
                "pennation_angle_at_optimal",
                m.pennation_angle_at_optimal,
            ));
            c.push(num_el(
                "max_contraction_velocity",
                m.max_contraction_velocity,
            ));
            c.push(boolean(
                "ignore_tendon_compliance",
                m.ignore_tendon_compliance,
            ));
            for (name, v) in &m.parameters {
                c.push(num_el(name, *v));
            }
            c.extend(f.extra.iter().cloned());
            c.push(path(model, &m.path));
            return e;
        }
        ForceKind::CoordinateActuator {
            coordinate,
            optimal_force,
            control: ctl,
        } => {
            c.push(text(
                "coordinate",
                model.coordinates[*coordinate].name.clone(),
            ));
            c.push(num_el("optimal_force", *optimal_force));
            control(&mut e, ctl);
        }
        ForceKind::PointActuator(a) => {
            properties(c, model, &a.properties());
            control(&mut e, &a.control);
        }
        ForceKind::TorqueActuator(a) => {
            properties(c, model, &a.properties());
            control(&mut e, &a.control);
        }
        ForceKind::PointToPointActuator(a) => {
            properties(c, model, &a.properties());
            control(&mut e, &a.control);
        }
        ForceKind::Bushing(bushing) => {
            let mut frames = Element::new("frames");
            let s1 = frame_socket(model, &bushing.frame1, &mut frames);
            let s2 = frame_socket(model, &bushing.frame2, &mut frames);
            c.push(text("socket_frame1", s1));
            c.push(text("socket_frame2", s2));
            c.push(frames);
            properties(c, model, &bushing.properties());
        }
        ForceKind::NonlinearBushing(NonlinearBushing {
            frame1,
            frame2,
            stiffness,
            rotational_damping,
            translational_damping,
        }) => {
            let mut frames = Element::new("frames");
            let s1 = frame_socket(model, frame1, &mut frames);
            let s2 = frame_socket(model, frame2, &mut frames);
            c.push(text("socket_frame1", s1));
            c.push(text("socket_frame2", s2));
            c.push(frames);
            const FUNCTIONS: [&str; 6] = BushingCurve::FUNCTION_PROPERTIES;
            const EXPRESSIONS: [&str; 6] = BushingCurve::EXPRESSION_PROPERTIES;
            for (k, curve) in stiffness.iter().enumerate() {
                match curve {
                    BushingCurve::Function(fun) => c.push(function_element(fun, FUNCTIONS[k])),
                    BushingCurve::Expression(e) => c.push(text(EXPRESSIONS[k], e.text.clone())),
                }
            }
            c.push(vec3("rotational_damping", rotational_damping));
            c.push(vec3("translational_damping", translational_damping));
        }
        ForceKind::CoordinateLimit(limit) => {
            c.push(text(
                "coordinate",
                model.coordinates[limit.coordinate].name.clone(),
            ));
            for (name, value) in limit.properties() {
                c.push(num_el(name, value));
            }
        }
        ForceKind::PointToPointSpring {
            body1,
            point1,
            body2,
            point2,
            stiffness,
            rest_length,
        } => {
            c.push(text("socket_body1", body_path(model, *body1)));
            c.push(text("socket_body2", body_path(model, *body2)));
            c.push(vec3("point1", point1));
            c.push(vec3("point2", point2));
            c.push(num_el("stiffness", *stiffness));
            c.push(num_el("rest_length", *rest_length));
        }
        ForceKind::Ligament {
            path: p,
            resting_length,
            pcsa_force,
            force_length_curve,
        } => {
            c.push(path(model, p));
            c.push(num_el("resting_length", *resting_length));
            c.push(num_el("pcsa_force", *pcsa_force));
            c.push(function_element(force_length_curve, "force_length_curve"));
        }
        ForceKind::Other => {}
    }
    e.children.extend(f.extra.iter().cloned());
    e
}

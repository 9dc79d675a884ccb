//! Every property msk reads and uses, per component, under OpenSim's
//! property names, for `inspect --json`.
//!
//! A script compares these with OpenSim's getters on the same file
//! (`Body::getMass`, `Coordinate::getRangeMin`, `ScalarActuator::getMinControl`,
//! `Object::getPropertyByName(name)` for class-specific parameters).
//! Conventions a script needs:
//! - numbers that are not finite (actuator control bounds) are the strings
//!   `"Inf"`, `"-Inf"` and `"NaN"`, as OpenSim writes them in XML;
//! - a frame (`parent_frame`, `child_frame`, `frame1`, ...) is reported as
//!   the body it is fixed on (`body`) and its `translation` and `orientation`
//!   (body-fixed X-Y-Z, rad) in that body: chains of offset frames are
//!   composed, so this is OpenSim's `findTransformInBaseFrame`;
//! - points (`location`, `point`, `pointA`, path points) are in the body
//!   the component names, after any offset frame was composed;
//! - `parameters` holds the numeric class-specific properties (read, or
//!   filled with OpenSim's class defaults and the document's `<defaults>`);
//!   `properties` the other single-valued ones as written (`true`, `explicit`);
//!   `not_in_class` the single-valued elements the file gives that OpenSim's
//!   class does not have (OpenSim ignores them; msk keeps them for writing).

use std::collections::BTreeMap;

use msk_model::function::Function;
use msk_model::model::{
    BodyFrame, Constraint, Force, ForceKind, Model, Muscle, NonlinearBushing, Property, WrapShape,
};
use msk_model::osim::defaults;
use serde::ser::{Serialize, Serializer};
use serde_json::{json, Map, Value};

/// A number as JSON: finite values as numbers, the others as OpenSim's text.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let v = self.0;
        if v.is_finite() {
            s.serialize_f64(v)
        } else if v.is_nan() {
            s.serialize_str("NaN")
        } else if v > 0.0 {
            s.serialize_str("Inf")
        } else {
            s.serialize_str("-Inf")
        }
    }
}

fn num(v: f64) -> Value {
    serde_json::to_value(Num(v)).unwrap_or(Value::Null)
}

fn vec3(v: &nalgebra::Vector3<f64>) -> Value {
    json!([num(v.x), num(v.y), num(v.z)])
}

/// The OpenSim class of a function.
pub fn function_class(f: &Function) -> &'static str {
    match f {
        Function::Constant(_) => "Constant",
        Function::Linear { .. } => "LinearFunction",
        Function::Polynomial(_) => "PolynomialFunction",
        Function::SimmSpline(_) => "SimmSpline",
        Function::PiecewiseLinear(_) => "PiecewiseLinearFunction",
        Function::PiecewiseConstant(_) => "PiecewiseConstantFunction",
        Function::GcvSpline(_) => "GCVSpline",
        Function::Multiplier { .. } => "MultiplierFunction",
        Function::Step { .. } => "StepFunction",
        Function::Sine { .. } => "Sine",
    }
}

fn body_name(model: &Model, body: usize) -> &str {
    &model.bodies[body].name
}

/// A frame as its body, translation and orientation in that body.
pub fn frame(model: &Model, f: &BodyFrame) -> Value {
    json!({
        "name": f.name,
        "body": body_name(model, f.body),
        "translation": vec3(&f.translation),
        "orientation": vec3(&f.orientation),
    })
}

fn coordinate_name(model: &Model, c: usize) -> &str {
    &model.coordinates[c].name
}

/// A constraint's properties.
pub fn constraint(model: &Model, c: &Constraint) -> Value {
    let mut v = json!({ "name": c.name(), "class": c.class_name() });
    let extra = match c {
        Constraint::CoordinateCoupler {
            enforced,
            independent,
            dependent,
            function,
            scale_factor,
            ..
        } => json!({
            "isEnforced": enforced,
            "independent_coordinate_names": independent
                .iter()
                .map(|&i| coordinate_name(model, i))
                .collect::<Vec<_>>(),
            "dependent_coordinate_name": coordinate_name(model, *dependent),
            "coupled_coordinates_function": function_class(function),
            "scale_factor": num(*scale_factor),
        }),
        Constraint::Weld {
            enforced,
            frame1,
            frame2,
            ..
        } => json!({
            "isEnforced": enforced,
            "frame1": frame(model, frame1),
            "frame2": frame(model, frame2),
        }),
        Constraint::Point {
            enforced,
            body1,
            location1,
            body2,
            location2,
            ..
        } => json!({
            "isEnforced": enforced,
            "body_1": body_name(model, *body1),
            "location_body_1": vec3(location1),
            "body_2": body_name(model, *body2),
            "location_body_2": vec3(location2),
        }),
    };
    merge(&mut v, extra);
    v
}

fn merge(into: &mut Value, from: Value) {
    if let (Value::Object(a), Value::Object(b)) = (into, from) {
        a.extend(b);
    }
}

/// A muscle's properties.
#[derive(serde::Serialize)]
pub struct MuscleProperties<'a> {
    name: &'a str,
    class: &'a str,
    #[serde(rename = "appliesForce")]
    applies_force: bool,
    /// F0 (N).
    pub max_isometric_force: Num,
    /// Optimal fibre length (m).
    pub optimal_fiber_length: Num,
    /// Tendon slack length (m).
    pub tendon_slack_length: Num,
    pennation_angle_at_optimal: Num,
    max_contraction_velocity: Num,
    /// Lower control bound.
    pub min_control: Num,
    /// Upper control bound.
    pub max_control: Num,
    ignore_tendon_compliance: bool,
    parameters: BTreeMap<&'a str, Num>,
    properties: BTreeMap<&'a str, &'a str>,
    not_in_class: Vec<&'a str>,
    path: Value,
}

impl<'a> MuscleProperties<'a> {
    /// The properties of muscle `m` of force `f`.
    pub fn new(model: &'a Model, f: &'a Force, m: &'a Muscle) -> Self {
        Self {
            name: &f.name,
            class: &f.class,
            applies_force: f.applies_force,
            max_isometric_force: Num(m.max_isometric_force),
            optimal_fiber_length: Num(m.optimal_fiber_length),
            tendon_slack_length: Num(m.tendon_slack_length),
            pennation_angle_at_optimal: Num(m.pennation_angle_at_optimal),
            max_contraction_velocity: Num(m.max_contraction_velocity),
            min_control: Num(m.control[0]),
            max_control: Num(m.control[1]),
            ignore_tendon_compliance: m.ignore_tendon_compliance,
            parameters: m
                .parameters
                .iter()
                .map(|(k, v)| (k.as_str(), Num(*v)))
                .collect(),
            properties: simple_properties(f, true),
            not_in_class: simple_properties(f, false).into_keys().collect(),
            path: path(model, &m.path),
        }
    }

    /// Name.
    pub fn name(&self) -> &str {
        self.name
    }

    /// Class.
    pub fn class(&self) -> &str {
        self.class
    }
}

/// Single-valued elements kept as text (flags, modes): those of the
/// muscle's class (`known`), or those the class does not have.
fn simple_properties(f: &Force, known: bool) -> BTreeMap<&str, &str> {
    let class_known = !defaults::muscle_parameters(&f.class).is_empty();
    let in_class = |tag: &str| {
        !class_known || defaults::muscle_text_properties(&f.class).any(|(name, _)| name == tag)
    };
    f.extra
        .iter()
        .filter(|e| e.children.is_empty() && e.attributes.is_empty())
        .filter(|e| in_class(&e.tag) == known)
        .map(|e| (e.tag.as_str(), e.text.trim()))
        .collect()
}

fn path(model: &Model, p: &msk_model::model::GeometryPath) -> Value {
    json!({
        "points": p.points.iter().map(|pt| json!({
            "name": pt.name,
            "body": body_name(model, pt.body),
            "location": vec3(&pt.location),
        })).collect::<Vec<_>>(),
        "wrap_objects": p.wraps.iter()
            .map(|w| model.wrap_objects[w.wrap_object].name.as_str())
            .collect::<Vec<_>>(),
    })
}

/// `props` as JSON values (bodies by name).
fn properties(model: &Model, props: &[(&str, Property)]) -> Map<String, Value> {
    props
        .iter()
        .map(|&(name, p)| {
            let v = match p {
                Property::Number(v) => num(v),
                Property::Flag(b) => json!(b),
                Property::Vector(v) => vec3(v),
                Property::Body(b) => json!(body_name(model, b)),
            };
            (name.to_string(), v)
        })
        .collect()
}

/// An actuator's properties and control bounds.
fn actuator(model: &Model, props: &[(&str, Property)], control: &[f64; 2]) -> Value {
    let mut o = properties(model, props);
    o.insert("min_control".into(), num(control[0]));
    o.insert("max_control".into(), num(control[1]));
    Value::Object(o)
}

/// A force other than a muscle: its class-specific properties.
pub fn other_force(model: &Model, f: &Force) -> Value {
    let mut v = json!({
        "name": f.name,
        "class": f.class,
        "appliesForce": f.applies_force,
    });
    let control = |c: &[f64; 2]| (num(c[0]), num(c[1]));
    let props = match &f.kind {
        ForceKind::CoordinateActuator {
            coordinate,
            optimal_force,
            control: c,
        } => {
            let (lo, hi) = control(c);
            json!({
                "coordinate": coordinate_name(model, *coordinate),
                "optimal_force": num(*optimal_force),
                "min_control": lo, "max_control": hi,
            })
        }
        ForceKind::PointActuator(a) => actuator(model, &a.properties(), &a.control),
        ForceKind::TorqueActuator(a) => actuator(model, &a.properties(), &a.control),
        ForceKind::PointToPointActuator(a) => actuator(model, &a.properties(), &a.control),
        ForceKind::Bushing(b) => {
            let mut o = properties(model, &b.properties());
            o.insert("frame1".into(), frame(model, &b.frame1));
            o.insert("frame2".into(), frame(model, &b.frame2));
            Value::Object(o)
        }
        ForceKind::NonlinearBushing(NonlinearBushing {
            frame1,
            frame2,
            stiffness,
            rotational_damping,
            translational_damping,
        }) => json!({
            "frame1": frame(model, frame1),
            "frame2": frame(model, frame2),
            "stiffness": stiffness.iter().map(|c| match c {
                msk_model::model::BushingCurve::Function(f) => format!("{f:?}"),
                msk_model::model::BushingCurve::Expression(e) => e.text.clone(),
            }).collect::<Vec<_>>(),
            "rotational_damping": vec3(rotational_damping),
            "translational_damping": vec3(translational_damping),
        }),
        ForceKind::CoordinateLimit(limit) => {
            let mut o = serde_json::Map::new();
            o.insert(
                "coordinate".into(),
                json!(coordinate_name(model, limit.coordinate)),
            );
            for (name, value) in limit.properties() {
                o.insert(name.into(), num(value));
            }
            Value::Object(o)
        }
        ForceKind::PointToPointSpring {
            body1,
            point1,
            body2,
            point2,
            stiffness,
            rest_length,
        } => json!({
            "body1": body_name(model, *body1),
            "point1": vec3(point1),
            "body2": body_name(model, *body2),
            "point2": vec3(point2),
            "stiffness": num(*stiffness),
            "rest_length": num(*rest_length),
        }),
        ForceKind::Ligament {
            path: p,
            resting_length,
            pcsa_force,
            force_length_curve,
        } => json!({
            "resting_length": num(*resting_length),
            "pcsa_force": num(*pcsa_force),
            "force_length_curve": function_class(force_length_curve),
            "path": path(model, p),
        }),
        ForceKind::Muscle(_) | ForceKind::Other => Value::Object(Map::new()),
    };
    merge(&mut v, props);
    v
}

/// A wrap object's shape properties.
pub fn wrap_shape(shape: &WrapShape) -> Value {
    match shape {
        WrapShape::Cylinder { radius, length } => {
            json!({ "radius": num(*radius), "length": num(*length) })
        }
        WrapShape::Sphere { radius } => json!({ "radius": num(*radius) }),
        WrapShape::Ellipsoid { dimensions } => json!({ "dimensions": vec3(dimensions) }),
        WrapShape::Torus {
            inner_radius,
            outer_radius,
        } => json!({ "inner_radius": num(*inner_radius), "outer_radius": num(*outer_radius) }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_numbers_are_opensim_text() {
        let text = serde_json::to_string(&[Num(1.5), Num(f64::INFINITY), Num(f64::NEG_INFINITY)])
            .expect("serializes");
        assert_eq!(text, r#"[1.5,"Inf","-Inf"]"#);
    }
}

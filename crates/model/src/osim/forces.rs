//! Forces: muscles of every class, actuators and passive elements.

use super::defaults::{self, LIGAMENT_CURVE};
use super::frames::{vec3_or_zero, FrameTable};
use super::functions::function_property;
use super::paths::read_path;
use super::read::Names;
use crate::model::{
    BodyFrame, BodyIndex, Bushing, BushingCurve, CoordinateLimit, Force, ForceKind, Muscle,
    NonlinearBushing, PointActuator, PointToPointActuator, TorqueActuator,
};
use msk_formats::xml::{parse_f64, Element, Reading, XmlError};

/// What force reading needs from the model built so far.
pub struct ForceContext<'a, 'e> {
    /// Typed accessors.
    pub r: &'a Reading<'a>,
    /// Name lookups.
    pub names: &'a Names,
    /// Frames.
    pub frames: &'a FrameTable<'e>,
}

impl ForceContext<'_, '_> {
    /// `socket_frame1` and `socket_frame2` of a TwoFrameLinker.
    pub fn two_frames(&self, e: &Element, owner: &str) -> Result<(BodyFrame, BodyFrame), XmlError> {
        let f1 = self
            .frames
            .resolve(self.r, self.r.required(e, "socket_frame1")?, owner)?;
        let f2 = self
            .frames
            .resolve(self.r, self.r.required(e, "socket_frame2")?, owner)?;
        Ok((f1, f2))
    }

    fn body(&self, e: &Element, tag: &str, owner: &str) -> Result<BodyIndex, XmlError> {
        let el = self.r.required(e, tag)?;
        let name = el.text.trim();
        let short = name.rsplit('/').next().unwrap_or(name);
        self.names.bodies.get(short).copied().ok_or_else(|| {
            self.r
                .error(el, format!("body '{name}' named by {owner} does not exist"))
        })
    }

    fn coordinate(&self, e: &Element, tag: &str, owner: &str) -> Result<usize, XmlError> {
        let el = self.r.required(e, tag)?;
        self.names.coordinate(&el.text).ok_or_else(|| {
            self.r.error(
                el,
                format!(
                    "coordinate '{}' named by {owner} does not exist",
                    el.text.trim()
                ),
            )
        })
    }
}

/// Properties every muscle class has, typed in [`Muscle`].
const MUSCLE_TYPED: &[&str] = &[
    "max_isometric_force",
    "optimal_fiber_length",
    "tendon_slack_length",
    "pennation_angle_at_optimal",
    "max_contraction_velocity",
    "min_control",
    "max_control",
    "ignore_tendon_compliance",
    "appliesForce",
    "GeometryPath",
];

/// Whether a force class is a muscle.
pub fn is_muscle(class: &str) -> bool {
    class.contains("Muscle") || class == "ActivationFiberLengthMuscle"
}

fn muscle_control(r: &Reading<'_>, f: &Element) -> Result<[f64; 2], XmlError> {
    ordered_controls(
        r,
        f,
        [
            r.child_f64_or(f, "min_control", defaults::muscle_min_control(&f.tag))?,
            r.child_f64_or(f, "max_control", 1.0)?,
        ],
    )
}

/// How a physical parameter is bounded where it is read.
#[derive(Debug, Clone, Copy)]
enum Bound {
    /// Finite and > 0 (OpenSim's MuscleFixedWidthPennationModel refuses an
    /// optimal fibre length <= 0; an actuator of zero strength cannot act).
    Positive,
    /// Finite and >= 0 (OpenSim accepts a zero maximum isometric force, a
    /// disabled muscle, and a zero tendon slack length; a negative value
    /// would reverse the force).
    NonNegative,
}

/// `tag` of force `f` (or `default` when absent), checked against `bound`;
/// the error names the file, the element's line and the force.
fn bounded(
    r: &Reading<'_>,
    f: &Element,
    tag: &str,
    default: f64,
    bound: Bound,
    owner: &str,
) -> Result<f64, XmlError> {
    let v = r.child_f64_or(f, tag, default)?;
    let (ok, expected) = match bound {
        Bound::Positive => (v.is_finite() && v > 0.0, "a finite number > 0"),
        Bound::NonNegative => (v.is_finite() && v >= 0.0, "a finite number >= 0"),
    };
    if ok {
        return Ok(v);
    }
    let at = f.child(tag).unwrap_or(f);
    Err(r.error(at, format!("{owner}: {tag} must be {expected}, found {v}")))
}

/// `[min_control, max_control]`, refused when the range is empty or NaN.
fn ordered_controls(r: &Reading<'_>, f: &Element, c: [f64; 2]) -> Result<[f64; 2], XmlError> {
    if c[0] <= c[1] {
        return Ok(c);
    }
    let at = f.child("min_control").unwrap_or(f);
    Err(r.error(
        at,
        format!(
            "<{}> {}: min_control {} must not exceed max_control {}",
            f.tag,
            f.name(),
            c[0],
            c[1]
        ),
    ))
}

/// Fill the class parameters a muscle element leaves out (numbers into
/// `parameters`, text properties into `extra`) with OpenSim's defaults, as
/// the reader does; models built in code compare equal to their read-back
/// after this.
pub fn fill_muscle_defaults(
    class: &str,
    parameters: &mut Vec<(String, f64)>,
    extra: &mut Vec<Element>,
) {
    let present = |name: &str, parameters: &[(String, f64)], extra: &[Element]| {
        parameters.iter().any(|(n, _)| n == name) || extra.iter().any(|e| e.tag == name)
    };
    for (name, value) in defaults::muscle_parameters(class) {
        if !present(name, parameters, extra) {
            parameters.push(((*name).to_string(), *value));
        }
    }
    for (name, text) in defaults::muscle_text_properties(class) {
        if !present(name, parameters, extra) {
            extra.push(Element::new(name).with_text(text));
        }
    }
}

/// OpenSim's `initSystem` rejects a Thelen muscle whose
/// `minimum_activation` is below 0.01, and a Thelen or Millard muscle whose
/// `min_control` is below its `minimum_activation` (Thelen2003Muscle.cpp,
/// Millard2012EquilibriumMuscle.cpp `extendFinalizeFromProperties`). msk
/// uses such a muscle as given, with these warnings.
fn check_min_control(
    name: &str,
    class: &str,
    control: [f64; 2],
    parameters: &[(String, f64)],
) -> Vec<String> {
    let mut warnings = Vec::new();
    if !matches!(class, "Thelen2003Muscle" | "Millard2012EquilibriumMuscle") {
        return warnings;
    }
    let Some(minimum_activation) = parameters
        .iter()
        .find(|(n, _)| n == "minimum_activation")
        .map(|(_, v)| *v)
    else {
        return warnings;
    };
    if class == "Thelen2003Muscle" && minimum_activation < THELEN_MINIMUM_ACTIVATION {
        warnings.push(format!(
            "muscle {name} ({class}): minimum_activation {minimum_activation} is below \
             {THELEN_MINIMUM_ACTIVATION}, which OpenSim 4.6 refuses (\"Minimum activation cannot be \
             less than 0.01\"): it cannot load this model"
        ));
    }
    if control[0] < minimum_activation {
        warnings.push(format!(
            "muscle {name} ({class}): min_control {} is below minimum_activation {minimum_activation}; \
             OpenSim 4.6 refuses to initialize such a model",
            control[0]
        ));
    }
    warnings
}

/// The smallest `minimum_activation` OpenSim 4.6's Thelen2003Muscle accepts.
const THELEN_MINIMUM_ACTIVATION: f64 = 0.01;

/// The typed properties of a Function- or ExpressionBasedBushingForce
/// whose six curves are `curves`.
const fn nonlinear_bushing_typed(curves: [&'static str; 6]) -> [&'static str; 12] {
    let mut out = [
        "appliesForce",
        "socket_frame1",
        "socket_frame2",
        "frames",
        "",
        "",
        "",
        "",
        "",
        "",
        "rotational_damping",
        "translational_damping",
    ];
    let mut k = 0;
    while k < 6 {
        out[4 + k] = curves[k];
        k += 1;
    }
    out
}

const FUNCTION_BUSHING_TYPED: [&str; 12] =
    nonlinear_bushing_typed(BushingCurve::FUNCTION_PROPERTIES);
const EXPRESSION_BUSHING_TYPED: [&str; 12] =
    nonlinear_bushing_typed(BushingCurve::EXPRESSION_PROPERTIES);

/// Children of `f` other than `typed`, kept verbatim.
fn untyped(f: &Element, typed: &[&str]) -> Vec<Element> {
    f.children
        .iter()
        .filter(|c| !typed.contains(&c.tag.as_str()))
        .cloned()
        .collect()
}

/// OpenSim's ActivationFiberLengthMuscle (Thelen2003Muscle) and the
/// `_Deprecated` muscles throw in `extendAddToSystem` when either flag is
/// true (`ActivationFiberLengthMuscle.cpp`).
fn check_unimplemented_flags(
    r: &Reading<'_>,
    name: &str,
    f: &Element,
) -> Result<Vec<String>, XmlError> {
    let affected = f.tag == "Thelen2003Muscle" || f.tag.ends_with("Muscle_Deprecated");
    let mut out = Vec::new();
    for flag in ["ignore_tendon_compliance", "ignore_activation_dynamics"] {
        if affected && r.child_bool_or(f, flag, false)? {
            out.push(format!(
                "muscle {name} ({}): {flag} true is not implemented for this class in OpenSim 4.6, \
                 which refuses to initialize the model",
                f.tag
            ));
        }
    }
    Ok(out)
}

/// Read one force element; properties it leaves out take OpenSim's class
/// defaults ([`super::defaults`]).
pub fn read_force(
    ctx: &ForceContext<'_, '_>,
    f: &Element,
    warnings: &mut Vec<String>,
) -> Result<Force, XmlError> {
    let r = ctx.r;
    let name = f.name().to_string();
    let owner = format!("<{}> {name}", f.tag);
    let applies_force = r.child_bool_or(f, "appliesForce", true)?;
    let mut extra = Vec::new();
    let kind = if is_muscle(&f.tag) {
        let path_el = f
            .child("GeometryPath")
            .ok_or_else(|| r.error(f, format!("missing <GeometryPath> in muscle {name}")))?;
        let path = read_path(ctx, path_el, &format!("muscle {name}"))?;
        let mut parameters = Vec::new();
        // For a class whose properties are known, a number OpenSim's class
        // does not have (an old Thelen's `Vmax`) stays XML: OpenSim ignores it.
        let known = defaults::muscle_parameters(&f.tag);
        for c in &f.children {
            if MUSCLE_TYPED.contains(&c.tag.as_str()) {
                continue;
            }
            let is_parameter = known.is_empty() || known.iter().any(|(n, _)| *n == c.tag);
            match (c.children.is_empty(), parse_f64(&c.text)) {
                (true, Some(v)) if is_parameter && !c.text.trim().is_empty() => {
                    parameters.push((c.tag.clone(), v))
                }
                _ => extra.push(c.clone()),
            }
        }
        fill_muscle_defaults(&f.tag, &mut parameters, &mut extra);
        let control = muscle_control(r, f)?;
        warnings.extend(check_min_control(&name, &f.tag, control, &parameters));
        warnings.extend(check_unimplemented_flags(r, &name, f)?);
        ForceKind::Muscle(Muscle {
            max_isometric_force: bounded(
                r,
                f,
                "max_isometric_force",
                1000.0,
                Bound::NonNegative,
                &owner,
            )?,
            optimal_fiber_length: bounded(
                r,
                f,
                "optimal_fiber_length",
                0.1,
                Bound::Positive,
                &owner,
            )?,
            tendon_slack_length: bounded(
                r,
                f,
                "tendon_slack_length",
                0.2,
                Bound::NonNegative,
                &owner,
            )?,
            pennation_angle_at_optimal: r.child_f64_or(f, "pennation_angle_at_optimal", 0.0)?,
            max_contraction_velocity: r.child_f64_or(f, "max_contraction_velocity", 10.0)?,
            control,
            ignore_tendon_compliance: r.child_bool_or(f, "ignore_tendon_compliance", false)?,
            parameters,
            path,
        })
    } else {
        let typed: &[&str];
        let kind = match f.tag.as_str() {
            "CoordinateActuator" => {
                typed = &[
                    "appliesForce",
                    "coordinate",
                    "optimal_force",
                    "min_control",
                    "max_control",
                ];
                ForceKind::CoordinateActuator {
                    coordinate: ctx.coordinate(f, "coordinate", &owner)?,
                    optimal_force: bounded(r, f, "optimal_force", 1.0, Bound::Positive, &owner)?,
                    control: actuator_control(r, f)?,
                }
            }
            "PointActuator" => {
                typed = &[
                    "appliesForce",
                    "body",
                    "point",
                    "point_is_global",
                    "direction",
                    "force_is_global",
                    "optimal_force",
                    "min_control",
                    "max_control",
                ];
                ForceKind::PointActuator(PointActuator {
                    body: ctx.body(f, "body", &owner)?,
                    point: vec3_or_zero(r, f, "point")?,
                    point_is_global: r.child_bool_or(f, "point_is_global", false)?,
                    direction: match f.child("direction") {
                        Some(d) => r.f64_n::<3>(d)?.into(),
                        None => nalgebra::Vector3::x(),
                    },
                    force_is_global: r.child_bool_or(f, "force_is_global", false)?,
                    optimal_force: bounded(r, f, "optimal_force", 1.0, Bound::Positive, &owner)?,
                    control: actuator_control(r, f)?,
                })
            }
            "TorqueActuator" => {
                typed = &[
                    "appliesForce",
                    "bodyA",
                    "bodyB",
                    "axis",
                    "torque_is_global",
                    "optimal_force",
                    "min_control",
                    "max_control",
                ];
                ForceKind::TorqueActuator(TorqueActuator {
                    body_a: ctx.body(f, "bodyA", &owner)?,
                    body_b: ctx.body(f, "bodyB", &owner)?,
                    axis: match f.child("axis") {
                        Some(d) => r.f64_n::<3>(d)?.into(),
                        None => nalgebra::Vector3::z(),
                    },
                    torque_is_global: r.child_bool_or(f, "torque_is_global", true)?,
                    optimal_force: bounded(r, f, "optimal_force", 1.0, Bound::Positive, &owner)?,
                    control: actuator_control(r, f)?,
                })
            }
            "PointToPointActuator" => {
                typed = &[
                    "appliesForce",
                    "bodyA",
                    "bodyB",
                    "pointA",
                    "pointB",
                    "points_are_global",
                    "optimal_force",
                    "min_control",
                    "max_control",
                ];
                ForceKind::PointToPointActuator(PointToPointActuator {
                    body_a: ctx.body(f, "bodyA", &owner)?,
                    point_a: vec3_or_zero(r, f, "pointA")?,
                    body_b: ctx.body(f, "bodyB", &owner)?,
                    point_b: vec3_or_zero(r, f, "pointB")?,
                    points_are_global: r.child_bool_or(f, "points_are_global", false)?,
                    optimal_force: bounded(r, f, "optimal_force", 1.0, Bound::Positive, &owner)?,
                    control: actuator_control(r, f)?,
                })
            }
            "BushingForce" => {
                typed = &[
                    "appliesForce",
                    "socket_frame1",
                    "socket_frame2",
                    "frames",
                    "rotational_stiffness",
                    "translational_stiffness",
                    "rotational_damping",
                    "translational_damping",
                ];
                let (frame1, frame2) = ctx.two_frames(f, &format!("/forceset/{name}"))?;
                ForceKind::Bushing(Bushing {
                    frame1,
                    frame2,
                    rotational_stiffness: vec3_or_zero(r, f, "rotational_stiffness")?,
                    translational_stiffness: vec3_or_zero(r, f, "translational_stiffness")?,
                    rotational_damping: vec3_or_zero(r, f, "rotational_damping")?,
                    translational_damping: vec3_or_zero(r, f, "translational_damping")?,
                })
            }
            "FunctionBasedBushingForce" | "ExpressionBasedBushingForce" => {
                const FUNCTIONS: [&str; 6] = BushingCurve::FUNCTION_PROPERTIES;
                const EXPRESSIONS: [&str; 6] = BushingCurve::EXPRESSION_PROPERTIES;
                let expression = f.tag == "ExpressionBasedBushingForce";
                typed = if expression {
                    &EXPRESSION_BUSHING_TYPED
                } else {
                    &FUNCTION_BUSHING_TYPED
                };
                let (frame1, frame2) = ctx.two_frames(f, &format!("/forceset/{name}"))?;
                // Absent curves are zero, as OpenSim constructs them.
                let mut curves: Vec<BushingCurve> = Vec::with_capacity(6);
                for k in 0..6 {
                    let curve = if expression {
                        let text = f.child_text(EXPRESSIONS[k]).unwrap_or("0.0");
                        let e =
                            crate::expression::Expression::parse(text, &BushingCurve::VARIABLES)
                                .map_err(|e| {
                                    r.error(
                                        f.child(EXPRESSIONS[k]).unwrap_or(f),
                                        format!("{owner}: <{}>: {e}", EXPRESSIONS[k]),
                                    )
                                })?;
                        BushingCurve::Expression(e)
                    } else {
                        let context = || format!("<{}> of {owner}", FUNCTIONS[k]);
                        BushingCurve::Function(
                            function_property(r, f, FUNCTIONS[k], &context)?
                                .unwrap_or(crate::Function::Constant(0.0)),
                        )
                    };
                    curves.push(curve);
                }
                let stiffness: [BushingCurve; 6] = curves
                    .try_into()
                    .map_err(|_| r.error(f, format!("{owner}: six curves expected")))?;
                ForceKind::NonlinearBushing(NonlinearBushing {
                    frame1,
                    frame2,
                    stiffness: Box::new(stiffness),
                    rotational_damping: vec3_or_zero(r, f, "rotational_damping")?,
                    translational_damping: vec3_or_zero(r, f, "translational_damping")?,
                })
            }
            "CoordinateLimitForce" => {
                typed = &[
                    "appliesForce",
                    "coordinate",
                    "upper_stiffness",
                    "upper_limit",
                    "lower_stiffness",
                    "lower_limit",
                    "damping",
                    "transition",
                ];
                ForceKind::CoordinateLimit(CoordinateLimit {
                    coordinate: ctx.coordinate(f, "coordinate", &owner)?,
                    upper_stiffness: r.child_f64_or(f, "upper_stiffness", 1.0)?,
                    upper_limit: r.child_f64_or(f, "upper_limit", 0.0)?,
                    lower_stiffness: r.child_f64_or(f, "lower_stiffness", 1.0)?,
                    lower_limit: r.child_f64_or(f, "lower_limit", 0.0)?,
                    damping: r.child_f64_or(f, "damping", 0.001)?,
                    transition: r.child_f64_or(f, "transition", 0.1)?,
                })
            }
            "PointToPointSpring" => {
                let (b1, b2) = if f.child("socket_body1").is_some() {
                    ("socket_body1", "socket_body2")
                } else {
                    ("body1", "body2")
                };
                typed = &[
                    "appliesForce",
                    "socket_body1",
                    "socket_body2",
                    "body1",
                    "body2",
                    "point1",
                    "point2",
                    "stiffness",
                    "rest_length",
                ];
                ForceKind::PointToPointSpring {
                    body1: ctx.body(f, b1, &owner)?,
                    point1: vec3_or_zero(r, f, "point1")?,
                    body2: ctx.body(f, b2, &owner)?,
                    point2: vec3_or_zero(r, f, "point2")?,
                    stiffness: r.child_f64_or(f, "stiffness", 1.0)?,
                    rest_length: r.child_f64_or(f, "rest_length", 0.0)?,
                }
            }
            "Ligament" => {
                typed = &[
                    "appliesForce",
                    "GeometryPath",
                    "resting_length",
                    "pcsa_force",
                ];
                let path_el = f.child("GeometryPath").ok_or_else(|| {
                    r.error(f, format!("missing <GeometryPath> in ligament {name}"))
                })?;
                let context = || format!("<force_length_curve> of ligament {name}");
                let curve = match function_property(r, f, "force_length_curve", &context)? {
                    Some(c) => c,
                    None => ligament_default_curve()
                        .map_err(|e| r.error(f, format!("default force_length_curve: {e}")))?,
                };
                extra = untyped(f, typed)
                    .into_iter()
                    .filter(|c| {
                        c.tag != "force_length_curve"
                            && c.attr("name") != Some("force_length_curve")
                    })
                    .collect();
                ForceKind::Ligament {
                    path: read_path(ctx, path_el, &format!("ligament {name}"))?,
                    resting_length: r.child_f64_or(f, "resting_length", 0.0)?,
                    pcsa_force: r.child_f64_or(f, "pcsa_force", 0.0)?,
                    force_length_curve: curve,
                }
            }
            _ => {
                typed = &[];
                extra = vec![f.clone()];
                ForceKind::Other
            }
        };
        if !matches!(kind, ForceKind::Other | ForceKind::Ligament { .. }) {
            extra = untyped(f, typed);
        }
        kind
    };
    Ok(Force {
        name,
        class: f.tag.clone(),
        applies_force,
        kind,
        extra,
    })
}

fn actuator_control(r: &Reading<'_>, f: &Element) -> Result<[f64; 2], XmlError> {
    ordered_controls(
        r,
        f,
        [
            r.child_f64_or(f, "min_control", f64::NEG_INFINITY)?,
            r.child_f64_or(f, "max_control", f64::INFINITY)?,
        ],
    )
}

fn ligament_default_curve() -> Result<crate::function::Function, crate::function::FunctionError> {
    let (x, y) = LIGAMENT_CURVE;
    crate::function::Function::simm_spline(x.to_vec(), y.to_vec())
}

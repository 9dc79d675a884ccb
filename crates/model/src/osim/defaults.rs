//! Property defaults: the document's `<defaults>` block and OpenSim 4.6's
//! class defaults for the properties a file leaves out.
//!
//! # The `<defaults>` block
//!
//! An `OpenSimDocument` may hold, in its root object (the `<Model>`, or the
//! `<ForceSet>` of an actuator file), a `<defaults>` element with one object
//! per class, e.g. `<Millard2012EquilibriumMuscle name="default">`.
//! `Object::updateDefaultObjectsFromXMLNode` (`OpenSim/Common/Object.cpp`)
//! reads each one over a clone of the class's registered default object and
//! registers the result; every object OpenSim then creates from XML is a
//! clone of its class's registered object (`Object::newInstanceOfType`), over
//! which the object's own elements are read. Hence here, at the XML level:
//! every element of a class named in the block receives the properties of
//! the block's object that it does not have itself. Details that follow
//! OpenSim exactly:
//! - only the first object of a class counts, and only under the concrete
//!   class name (an old name such as `Schutte1993Muscle` is skipped: the
//!   lookup renames the type, then searches the block for the new name);
//! - the block's objects are upgraded at the document's version like any
//!   other object (so a pre-30513 muscle's `<min_control>0` is dropped);
//! - a property is one element: present in the object (by tag, or by the
//!   `name` of an object written in the abbreviated `<Class name="prop">`
//!   form), it replaces the default's whole; absent, the default's is used;
//! - the registry is process-wide and never reset, so an actuator file read
//!   after its model (AnalyzeTool's `force_set_files`) sees the model's
//!   defaults as well as its own ([`DocumentDefaults::overridden_by`]).
//!
//! # Class defaults (OpenSim 4.6, opensim-core @ 0435b081), checked with
//! OpenSim's getters on a model that omits each property
//!
//! | property | class | default | source |
//! |---|---|---|---|
//! | `appliesForce` | Force | true | `Simulation/Model/Force.cpp` |
//! | `min_control`, `max_control` | ScalarActuator (CoordinateActuator, PointActuator, TorqueActuator, PointToPointActuator) | -Inf, Inf | `Simulation/Model/Actuator.cpp` |
//! | `optimal_force` | CoordinateActuator, PointActuator, TorqueActuator, PointToPointActuator, PathActuator | 1 | `Actuators/*.cpp`, `Simulation/Model/PathActuator.cpp` |
//! | `point`, `point_is_global`, `direction`, `force_is_global` | PointActuator | 0, false, (1 0 0), false | `Actuators/PointActuator.cpp` |
//! | `axis`, `torque_is_global` | TorqueActuator | (0 0 1), true | `Actuators/TorqueActuator.cpp` |
//! | `pointA`, `pointB`, `points_are_global` | PointToPointActuator | 0, 0, false | `Actuators/PointToPointActuator.cpp` |
//! | `min_control`, `max_control` | Muscle (DeGrooteFregly2016, RigidTendon, Millard2012Acceleration, the `_Deprecated` classes) | 0, 1 | `Simulation/Model/Muscle.cpp` |
//! | `min_control` | Thelen2003Muscle, Millard2012EquilibriumMuscle | 0.01 | `setMinControl(get_minimum_activation())` in their `constructProperties`, while `minimum_activation` still holds its default 0.01; reading `minimum_activation` later does not change it, so it stays 0.01 whatever `minimum_activation` the file gives |
//! | `max_isometric_force`, `optimal_fiber_length`, `tendon_slack_length`, `pennation_angle_at_optimal`, `max_contraction_velocity`, `ignore_tendon_compliance` | Muscle | 1000, 0.1, 0.2, 0, 10, false | `Simulation/Model/Muscle.cpp` |
//! | class parameters | each muscle class | [`MUSCLE_PARAMETERS`] | `Actuators/<class>.cpp`, `constructProperties` |
//! | `mass` | Body | NaN: a body without one is rejected on load | `Simulation/SimbodyEngine/Body.cpp` |
//! | `mass_center`, `inertia` | Body | 0, 0 | `Simulation/SimbodyEngine/Body.cpp` |
//! | `default_value`, `default_speed_value`, `range`, `clamped`, `locked`, `prescribed`, `is_free_to_satisfy_constraints` | Coordinate | 0, 0, [-10 10], false, false, false, false | `Simulation/SimbodyEngine/Coordinate.cpp` |
//! | `axis` | TransformAxis rotation1..3, translation1..3 | X, Y, Z, X, Y, Z | `Simulation/SimbodyEngine/SpatialTransform.cpp` |
//! | `function` | TransformAxis | Constant 0 (also with coordinates) | `Simulation/SimbodyEngine/TransformAxis.cpp` |
//! | `translation`, `orientation` | PhysicalOffsetFrame | 0, 0 | `Simulation/Model/OffsetFrame.h` |
//! | `location`, `fixed` | Marker | 0, false | `Simulation/Model/Station.cpp`, `Marker.cpp` |
//! | `isEnforced` | Constraint | true | `Simulation/SimbodyEngine/Constraint.cpp` |
//! | `scale_factor` | CoordinateCouplerConstraint | 1 | `Simulation/SimbodyEngine/CoordinateCouplerConstraint.cpp` |
//! | `location_body_1`, `location_body_2` | PointConstraint | 0, 0 | `Simulation/SimbodyEngine/PointConstraint.cpp` |
//! | `*_stiffness`, `*_damping` | BushingForce | 0 | `Simulation/Model/BushingForce.cpp` |
//! | `upper_stiffness`, `upper_limit`, `lower_stiffness`, `lower_limit`, `damping`, `transition` | CoordinateLimitForce | 1, 0, 1, 0, 0.001, 0.1 | `Simulation/Model/CoordinateLimitForce.cpp` |
//! | `point1`, `point2`, `stiffness`, `rest_length` | PointToPointSpring | 0, 0, 1, 0 | `Simulation/Model/PointToPointSpring.cpp` |
//! | `resting_length`, `pcsa_force`, `force_length_curve` | Ligament | 0, 0, a 13-knot SimmSpline ([`LIGAMENT_CURVE`]) | `Simulation/Model/Ligament.cpp` |
//! | `range` | ConditionalPathPoint | [0 0] | `Simulation/Model/ConditionalPathPoint.cpp` |
//! | `method`, `range` | PathWrap | hybrid, [-1 -1] | `Simulation/Wrap/PathWrap.cpp` |
//! | `active`, `quadrant`, `translation`, `xyz_body_rotation` | WrapObject | true, all, 0, 0 | `Simulation/Wrap/WrapObject.cpp` |
//! | `radius`, `length` | WrapCylinder | 1, 1 | `Simulation/Wrap/WrapCylinder.cpp` |
//! | `radius` | WrapSphere | 0.05 | `Simulation/Wrap/WrapSphere.cpp` |
//! | `dimensions` | WrapEllipsoid | (0.05 0.05 0.05) | `Simulation/Wrap/WrapEllipsoid.cpp` |
//! | `inner_radius`, `outer_radius` | WrapTorus | 0.01, 0.05 | `Simulation/Wrap/WrapTorus.cpp` |
//! | `gravity`, `length_units`, `force_units` | Model | (0 -9.80665 0), meters, N | `Simulation/Model/Model.cpp` |

use msk_formats::xml::Element;

/// Thelen2003Muscle's and Millard2012EquilibriumMuscle's `min_control` when
/// absent (see the table above); every other muscle class's is 0.
pub const MIN_CONTROL_OF_MINIMUM_ACTIVATION_CLASSES: f64 = 0.01;

/// The `min_control` a muscle of `class` has when its element omits it.
pub fn muscle_min_control(class: &str) -> f64 {
    match class {
        "Thelen2003Muscle" | "Millard2012EquilibriumMuscle" => {
            MIN_CONTROL_OF_MINIMUM_ACTIVATION_CLASSES
        }
        _ => 0.0,
    }
}

/// acos(0.1): the maximum pennation angle of Thelen and Millard.
const MAX_PENNATION: f64 = 1.470_628_905_633_336_8;

/// Numeric class-specific properties of each muscle class and their
/// defaults, in OpenSim's order (`constructProperties` of the class and of
/// `ActivationFiberLengthMuscle`, plus PathActuator's `optimal_force`).
/// `default_fiber_length` is 0.1 because it is constructed from
/// `getOptimalFiberLength()` while that still holds Muscle's default.
pub const MUSCLE_PARAMETERS: &[(&str, &[(&str, f64)])] = &[
    (
        "Thelen2003Muscle",
        &[
            ("optimal_force", 1.0),
            ("default_activation", 0.05),
            ("default_fiber_length", 0.1),
            ("FmaxTendonStrain", 0.04),
            ("FmaxMuscleStrain", 0.6),
            ("KshapeActive", 0.45),
            ("KshapePassive", 5.0),
            ("Af", 0.25),
            ("Flen", 1.4),
            ("fv_linear_extrap_threshold", 0.95),
            ("maximum_pennation_angle", MAX_PENNATION),
            ("activation_time_constant", 0.015),
            ("deactivation_time_constant", 0.05),
            ("minimum_activation", 0.01),
        ],
    ),
    (
        "Millard2012EquilibriumMuscle",
        &[
            ("optimal_force", 1.0),
            ("fiber_damping", 0.1),
            ("default_activation", 0.05),
            ("default_fiber_length", 0.1),
            ("activation_time_constant", 0.01),
            ("deactivation_time_constant", 0.04),
            ("minimum_activation", 0.01),
            ("maximum_pennation_angle", MAX_PENNATION),
        ],
    ),
    (
        "DeGrooteFregly2016Muscle",
        &[
            ("optimal_force", 1.0),
            ("activation_time_constant", 0.015),
            ("deactivation_time_constant", 0.06),
            ("default_activation", 0.5),
            ("default_normalized_tendon_force", 0.5),
            ("active_force_width_scale", 1.0),
            ("fiber_damping", 0.0),
            ("passive_fiber_strain_at_one_norm_force", 0.6),
            ("tendon_strain_at_one_norm_force", 0.049),
            ("activation_dynamics_smoothing", 0.1),
        ],
    ),
    ("RigidTendonMuscle", &[("optimal_force", 1.0)]),
    (
        "Millard2012AccelerationMuscle",
        &[
            ("optimal_force", 1.0),
            ("default_activation", 0.0),
            ("default_fiber_length", 0.1),
            ("default_fiber_velocity", 0.0),
            ("tendon_force_length_damping", 0.1),
            ("fiber_compressive_force_length_damping", 1.0),
            ("fiber_force_length_damping", 0.01),
            ("fiber_compressive_force_cos_pennation_damping", 1.0),
            ("fiber_damping", 0.01),
            ("mass", 0.1),
        ],
    ),
    (
        "Schutte1993Muscle_Deprecated",
        &[
            ("optimal_force", 1.0),
            ("time_scale", 0.1),
            ("activation1", 7.667),
            ("activation2", 1.459854),
            ("damping", 0.1),
        ],
    ),
    (
        "Delp1990Muscle_Deprecated",
        &[
            ("optimal_force", 1.0),
            ("time_scale", 0.1),
            ("activation1", 7.667),
            ("activation2", 1.459854),
            ("mass", 0.00287),
        ],
    ),
    (
        "Thelen2003Muscle_Deprecated",
        &[
            ("optimal_force", 1.0),
            ("activation_time_constant", 0.01),
            ("deactivation_time_constant", 0.04),
            ("Vmax", 10.0),
            ("Vmax0", 5.0),
            ("FmaxTendonStrain", 0.033),
            ("FmaxMuscleStrain", 0.6),
            ("KshapeActive", 0.5),
            ("KshapePassive", 4.0),
            ("damping", 0.05),
            ("Af", 0.3),
            ("Flen", 1.8),
        ],
    ),
];

/// Single-valued non-numeric properties of muscle classes and their
/// defaults as OpenSim writes them (Muscle's `ignore_activation_dynamics`
/// for every class).
pub const MUSCLE_TEXT_PROPERTIES: &[(&str, &[(&str, &str)])] = &[(
    "DeGrooteFregly2016Muscle",
    &[
        ("ignore_passive_fiber_force", "false"),
        ("tendon_compliance_dynamics_mode", "explicit"),
    ],
)];

/// The numeric class parameters of a muscle class (empty for classes not
/// listed).
pub fn muscle_parameters(class: &str) -> &'static [(&'static str, f64)] {
    MUSCLE_PARAMETERS
        .iter()
        .find(|(c, _)| *c == class)
        .map_or(&[], |(_, p)| p)
}

/// The text-valued class properties of a muscle class, with Muscle's own.
pub fn muscle_text_properties(class: &str) -> impl Iterator<Item = (&'static str, &'static str)> {
    let own = MUSCLE_TEXT_PROPERTIES
        .iter()
        .find(|(c, _)| *c == class)
        .map_or(&[][..], |(_, p)| p);
    std::iter::once(("ignore_activation_dynamics", "false")).chain(own.iter().copied())
}

/// Ligament's default `force_length_curve` knots (`Ligament.cpp`).
pub const LIGAMENT_CURVE: ([f64; 13], [f64; 13]) = (
    [
        -5.0, 0.998, 0.999, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.601, 1.602, 5.0,
    ],
    [
        0.0, 0.0, 0.0, 0.0, 0.035, 0.12, 0.26, 0.55, 1.17, 2.0, 2.0, 2.0, 2.0,
    ],
);

/// The default objects of a document's `<defaults>` block, upgraded, one
/// per concrete class.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DocumentDefaults {
    objects: Vec<Element>,
}

impl DocumentDefaults {
    /// Remove the `<defaults>` block from `root` (the document's root
    /// object) and keep its first object of each class, upgraded by
    /// `upgrade`.
    pub fn take(root: &mut Element, upgrade: impl Fn(&mut Element)) -> Self {
        let Some(at) = root.children.iter().position(|c| c.tag == "defaults") else {
            return Self::default();
        };
        let block = root.children.remove(at);
        let mut objects: Vec<Element> = Vec::new();
        for mut object in block.children {
            if objects.iter().any(|o| o.tag == object.tag) {
                continue;
            }
            upgrade(&mut object);
            objects.push(object);
        }
        Self { objects }
    }

    /// Whether the block named no class.
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// The registry after a later document registers `newer`: its classes
    /// replace these, the others stay.
    pub fn overridden_by(&self, newer: &DocumentDefaults) -> Self {
        let mut objects = newer.objects.clone();
        for o in &self.objects {
            if !objects.iter().any(|n| n.tag == o.tag) {
                objects.push(o.clone());
            }
        }
        Self { objects }
    }

    /// Give `object` the default properties of its class that it lacks.
    pub fn apply_to(&self, object: &mut Element) {
        let Some(default) = self.objects.iter().find(|d| d.tag == object.tag) else {
            return;
        };
        let missing: Vec<Element> = default
            .children
            .iter()
            .filter(|d| !object.children.iter().any(|c| same_property(c, d)))
            .cloned()
            .collect();
        object.children.extend(missing);
    }

    /// [`Self::apply_to`] on `tree` and every element below it.
    pub fn apply_to_tree(&self, tree: &mut Element) {
        if self.is_empty() {
            return;
        }
        self.apply_to(tree);
        for child in &mut tree.children {
            self.apply_to_tree(child);
        }
    }
}

/// The property an element of an object sets: its tag, or for an object
/// written in the abbreviated form `<Class name="property">`, that name.
fn property_name(e: &Element) -> &str {
    let class_like = e.tag.starts_with(|c: char| c.is_ascii_uppercase());
    match e.attr("name") {
        Some(name) if class_like && !name.is_empty() => name,
        _ => &e.tag,
    }
}

fn same_property(a: &Element, b: &Element) -> bool {
    a.tag == b.tag || property_name(a) == property_name(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn el(tag: &str, children: Vec<Element>) -> Element {
        let mut e = Element::new(tag);
        e.children = children;
        e
    }

    fn text(tag: &str, t: &str) -> Element {
        Element::new(tag).with_text(t)
    }

    #[test]
    fn the_first_object_of_a_class_fills_only_missing_properties() {
        let mut root = el(
            "Model",
            vec![el(
                "defaults",
                vec![
                    el(
                        "Thelen2003Muscle",
                        vec![text("min_control", "0.2"), text("KshapeActive", "0.3")],
                    ),
                    el("Thelen2003Muscle", vec![text("min_control", "0.9")]),
                ],
            )],
        );
        let defaults = DocumentDefaults::take(&mut root, |_| {});
        assert!(root.children.is_empty(), "the block is removed");
        let mut muscle = el("Thelen2003Muscle", vec![text("KshapeActive", "0.7")]);
        defaults.apply_to(&mut muscle);
        assert_eq!(muscle.child_text("min_control"), Some("0.2"));
        assert_eq!(muscle.child_text("KshapeActive"), Some("0.7"));
        assert_eq!(muscle.children.len(), 2);
    }

    #[test]
    fn an_abbreviated_object_property_counts_as_present() {
        let defaults = DocumentDefaults {
            objects: vec![el(
                "TransformAxis",
                vec![el("function", vec![el("Constant", vec![])])],
            )],
        };
        let mut axis = el(
            "TransformAxis",
            vec![Element::new("LinearFunction").with_attr("name", "function")],
        );
        defaults.apply_to(&mut axis);
        assert_eq!(axis.children.len(), 1);
    }

    #[test]
    fn a_later_document_overrides_only_its_classes() {
        let model = DocumentDefaults {
            objects: vec![
                el("CoordinateActuator", vec![text("optimal_force", "300")]),
                el("PointActuator", vec![text("optimal_force", "1000")]),
            ],
        };
        let file = DocumentDefaults {
            objects: vec![el("CoordinateActuator", vec![text("optimal_force", "77")])],
        };
        let both = model.overridden_by(&file);
        let mut ca = el("CoordinateActuator", vec![]);
        let mut pa = el("PointActuator", vec![]);
        both.apply_to(&mut ca);
        both.apply_to(&mut pa);
        assert_eq!(ca.child_text("optimal_force"), Some("77"));
        assert_eq!(pa.child_text("optimal_force"), Some("1000"));
    }
}

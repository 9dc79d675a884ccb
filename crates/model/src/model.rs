//! The immutable model: topology and parameters, loaded once.
//!
//! A [`Model`] is what an `.osim` describes, in OpenSim 4 terms, with every
//! cross reference resolved to an index. Algorithms never modify it; every
//! per-frame quantity lives in a [`crate::kinematics::Data`] workspace.
//!
//! Conventions (OpenSim's): ground is body 0; every other body is the child
//! of exactly one joint; coordinates are numbered in the order OpenSim's
//! CoordinateSet lists them (joint order, then each joint's coordinates,
//! CustomJoint coordinates in order of first appearance in the transform).

use nalgebra::{Matrix3, Vector3};

use crate::function::Function;
use msk_formats::xml::Element;

pub use crate::force::{
    Bushing, BushingCurve, CoordinateLimit, Force, ForceKind, NonlinearBushing, PointActuator,
    PointToPointActuator, Property, TorqueActuator,
};

/// `SimTK::SignificantReal` for double (eps^(7/8)).
pub const SIGNIFICANT_REAL: f64 = 1.9323902697e-14;

/// Index of a body in [`Model::bodies`] (0 is ground).
pub type BodyIndex = usize;
/// Index of a joint in [`Model::joints`].
pub type JointIndex = usize;
/// Index of a coordinate in [`Model::coordinates`].
pub type CoordIndex = usize;
/// Index of a wrap object in [`Model::wrap_objects`].
pub type WrapIndex = usize;

/// A whole musculoskeletal model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Model name.
    pub name: String,
    /// `Version` attribute of the `OpenSimDocument` that was read.
    pub source_version: u32,
    /// Gravity in ground (m/s^2).
    pub gravity: Vector3<f64>,
    /// Free-text credits.
    pub credits: String,
    /// Free-text publications.
    pub publications: String,
    /// `length_units` (usually `meters`).
    pub length_units: String,
    /// `force_units` (usually `N`).
    pub force_units: String,
    /// Bodies; index 0 is ground.
    pub bodies: Vec<Body>,
    /// Joints in file order.
    pub joints: Vec<Joint>,
    /// Coordinates in CoordinateSet order.
    pub coordinates: Vec<Coordinate>,
    /// Markers.
    pub markers: Vec<Marker>,
    /// Kinematic constraints.
    pub constraints: Vec<Constraint>,
    /// Force elements (muscles, actuators, passive elements).
    pub forces: Vec<Force>,
    /// Wrap objects of every body.
    pub wrap_objects: Vec<WrapObject>,
    /// Joints ordered so that each joint's parent body is reached before
    /// its child (the multibody tree order, as Simbody numbers mobilizers).
    pub tree_order: Vec<JointIndex>,
    /// Components read but not modelled (class, name, reason).
    pub ignored: Vec<IgnoredComponent>,
    /// Model-level XML that is not modelled (contact geometry, controllers,
    /// probes, generic components), kept verbatim so that writing the model
    /// back preserves it.
    pub extra: Vec<Element>,
}

/// A component that was read but is not modelled by this crate.
#[derive(Debug, Clone, PartialEq)]
pub struct IgnoredComponent {
    /// XML class (tag).
    pub class: String,
    /// Its name.
    pub name: String,
    /// Why it does not matter (or why it might).
    pub reason: String,
}

/// A rigid body (or ground).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name (`ground` for body 0).
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub mass_center: Vector3<f64>,
    /// Inertia about the centre of mass in body axes,
    /// `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` as OpenSim writes it.
    pub inertia: [f64; 6],
    /// The joint whose child this body is (`None` for ground).
    pub joint: Option<JointIndex>,
    /// Attached geometry and other visual-only XML, kept for writing back.
    pub visual: Vec<Element>,
}

impl Body {
    /// The inertia tensor about the centre of mass, in body axes.
    pub fn inertia_matrix(&self) -> Matrix3<f64> {
        let [xx, yy, zz, xy, xz, yz] = self.inertia;
        Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    }

    /// Set the inertia from a tensor about the centre of mass in body axes
    /// (its upper triangle: the tensor is taken as symmetric).
    pub fn set_inertia_matrix(&mut self, i: &Matrix3<f64>) {
        self.inertia = Self::inertia_components(i);
    }

    /// `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` of a symmetric inertia tensor (its
    /// upper triangle), the layout of [`Body::inertia`].
    pub fn inertia_components(i: &Matrix3<f64>) -> [f64; 6] {
        [
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 2)],
        ]
    }
}

/// A frame fixed on a body: `translation` and body-fixed X-Y-Z `orientation`
/// (radians) relative to the body frame, as a PhysicalOffsetFrame holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyFrame {
    /// Name of the offset frame (as written to `<frames>`), or the body's
    /// own name when the frame is the body frame itself.
    pub name: String,
    /// The body the frame is fixed on.
    pub body: BodyIndex,
    /// Position of the frame origin in the body frame.
    pub translation: Vector3<f64>,
    /// Body-fixed X-Y-Z Euler angles of the frame in the body frame.
    pub orientation: Vector3<f64>,
}

/// The class of a joint, as written in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// `CustomJoint` (general SpatialTransform).
    Custom,
    /// `PinJoint`: rotation about the common Z axis.
    Pin,
    /// `SliderJoint`: translation along X.
    Slider,
    /// `WeldJoint`: no mobility.
    Weld,
    /// `BallJoint`: three rotations (body-fixed X-Y-Z Euler angles here).
    Ball,
    /// `FreeJoint`: three rotations then three translations in the parent frame.
    Free,
    /// `UniversalJoint`: rotation about X, then about the new Y.
    Universal,
    /// `GimbalJoint`: body-fixed X-Y-Z rotations.
    Gimbal,
    /// `PlanarJoint`: rotation about Z, translations along X and Y.
    Planar,
}

impl JointKind {
    /// The OpenSim class name.
    pub fn class_name(self) -> &'static str {
        match self {
            Self::Custom => "CustomJoint",
            Self::Pin => "PinJoint",
            Self::Slider => "SliderJoint",
            Self::Weld => "WeldJoint",
            Self::Ball => "BallJoint",
            Self::Free => "FreeJoint",
            Self::Universal => "UniversalJoint",
            Self::Gimbal => "GimbalJoint",
            Self::Planar => "PlanarJoint",
        }
    }
}

/// One of the six axes of a SpatialTransform.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformAxis {
    /// Coordinates the function takes, in order (often one, may be none).
    pub coordinates: Vec<CoordIndex>,
    /// Unit axis in the parent (F) frame.
    pub axis: Vector3<f64>,
    /// The function of the coordinates giving the angle (rad) or distance (m).
    pub function: Function,
}

/// A joint between a parent frame F and a child frame M.
///
/// Every joint class is expressed as a SpatialTransform: three rotations
/// about `axes[0..3]` applied in sequence (each about the axis as carried by
/// the previous rotations, i.e. body-fixed), then a translation
/// `sum axes[3+i].axis * value_i` expressed in F. Pin, Slider, Ball, Free,
/// Universal, Gimbal and Planar joints are built with unit axes and identity
/// linear functions, so the kinematics needs one code path.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint name.
    pub name: String,
    /// Class as written.
    pub kind: JointKind,
    /// Parent frame F (on the parent body).
    pub parent_frame: BodyFrame,
    /// Child frame M (on the child body).
    pub child_frame: BodyFrame,
    /// Coordinates owned by this joint, in order.
    pub coordinates: Vec<CoordIndex>,
    /// The six transform axes (rotation1..3, translation1..3).
    pub axes: [TransformAxis; 6],
}

/// How a coordinate moves its joint (computed from the transform, as OpenSim does).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionType {
    /// An angle: appears on a rotation axis with a linear function of slope +-1.
    Rotational,
    /// A distance: appears on a translation axis with a linear function of slope +-1.
    Translational,
    /// Anything else (drives axes through non-trivial functions).
    Coupled,
}

/// A generalized coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    /// Coordinate name.
    pub name: String,
    /// Owning joint.
    pub joint: JointIndex,
    /// Motion type.
    pub motion_type: MotionType,
    /// Default value (rad or m).
    pub default_value: f64,
    /// Default speed.
    pub default_speed: f64,
    /// `[min, max]` range.
    pub range: [f64; 2],
    /// Whether the value is kept inside the range.
    pub clamped: bool,
    /// Whether the coordinate is locked at its value.
    pub locked: bool,
    /// Whether the coordinate follows `prescribed_function` of time.
    pub prescribed: bool,
    /// The prescribed function of time, if any.
    pub prescribed_function: Option<Function>,
    /// OpenSim's `is_free_to_satisfy_constraints`.
    pub free_to_satisfy_constraints: bool,
}

/// A marker fixed on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Marker name.
    pub name: String,
    /// Body it is attached to.
    pub body: BodyIndex,
    /// Location in the body frame (m).
    pub location: Vector3<f64>,
    /// `fixed`: not moved by marker placement.
    pub fixed: bool,
}

/// A kinematic constraint.
#[derive(Debug, Clone, PartialEq)]
pub enum Constraint {
    /// `CoordinateCouplerConstraint`: `q_dep = scale * f(q_indep...)`.
    CoordinateCoupler {
        /// Name.
        name: String,
        /// Whether it is enforced.
        enforced: bool,
        /// Independent coordinates (the function's arguments).
        independent: Vec<CoordIndex>,
        /// Dependent coordinate.
        dependent: CoordIndex,
        /// The coupling function.
        function: Function,
        /// Scale factor applied to the function.
        scale_factor: f64,
    },
    /// `WeldConstraint`: two body frames held coincident.
    Weld {
        /// Name.
        name: String,
        /// Whether it is enforced.
        enforced: bool,
        /// First frame.
        frame1: BodyFrame,
        /// Second frame.
        frame2: BodyFrame,
    },
    /// `PointConstraint`: two body points held coincident.
    Point {
        /// Name.
        name: String,
        /// Whether it is enforced.
        enforced: bool,
        /// First body.
        body1: BodyIndex,
        /// Point on the first body.
        location1: Vector3<f64>,
        /// Second body.
        body2: BodyIndex,
        /// Point on the second body.
        location2: Vector3<f64>,
    },
}

impl Constraint {
    /// The constraint's name.
    pub fn name(&self) -> &str {
        match self {
            Self::CoordinateCoupler { name, .. }
            | Self::Weld { name, .. }
            | Self::Point { name, .. } => name,
        }
    }

    /// The OpenSim class name.
    pub fn class_name(&self) -> &'static str {
        match self {
            Self::CoordinateCoupler { .. } => "CoordinateCouplerConstraint",
            Self::Weld { .. } => "WeldConstraint",
            Self::Point { .. } => "PointConstraint",
        }
    }
}

/// Properties every muscle class shares, and its path.
#[derive(Debug, Clone, PartialEq)]
pub struct Muscle {
    /// Maximum isometric force F0 (N).
    pub max_isometric_force: f64,
    /// Optimal fibre length (m).
    pub optimal_fiber_length: f64,
    /// Tendon slack length (m).
    pub tendon_slack_length: f64,
    /// Pennation angle at optimal fibre length (rad).
    pub pennation_angle_at_optimal: f64,
    /// Maximum contraction velocity (optimal fibre lengths per second).
    pub max_contraction_velocity: f64,
    /// Control (excitation) bounds.
    pub control: [f64; 2],
    /// `ignore_tendon_compliance`.
    pub ignore_tendon_compliance: bool,
    /// Class-specific numeric parameters by OpenSim property name
    /// (e.g. `KshapeActive`, `FmaxMuscleStrain`), in file order.
    pub parameters: Vec<(String, f64)>,
    /// The muscle's path.
    pub path: GeometryPath,
}

impl Muscle {
    /// A class-specific parameter by name.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.parameters
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }
}

/// A path of points with optional wrapping.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryPath {
    /// Path points in order from origin to insertion.
    pub points: Vec<PathPoint>,
    /// Wrap objects the path may wrap over, in order.
    pub wraps: Vec<PathWrap>,
    /// Display XML (Appearance, default colour), kept for writing back.
    pub visual: Vec<Element>,
}

/// A point of a path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathPoint {
    /// Name.
    pub name: String,
    /// Body the point is fixed on.
    pub body: BodyIndex,
    /// Location in the body frame (for a moving point: unused, kept as read).
    pub location: Vector3<f64>,
    /// Fixed, conditional or moving.
    pub kind: PathPointKind,
}

/// The three kinds of path point.
// A moving point carries three functions inline; path points live once in
// the immutable model and are never moved in a hot loop, so boxing would
// only add an indirection to every evaluation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum PathPointKind {
    /// `PathPoint`: always present at `location`.
    Fixed,
    /// `ConditionalPathPoint`: present while `coordinate` is within `range`.
    Conditional {
        /// Coordinate that switches the point.
        coordinate: CoordIndex,
        /// Range in which the point is active (rad or m).
        range: [f64; 2],
    },
    /// `MovingPathPoint`: each location component is a function of a coordinate.
    Moving {
        /// x location as a function of a coordinate (None: evaluated at 0).
        x: Option<(CoordIndex, Function)>,
        /// y location.
        y: Option<(CoordIndex, Function)>,
        /// z location.
        z: Option<(CoordIndex, Function)>,
        /// Functions without a coordinate socket, evaluated at 0.
        constant: [Option<Function>; 3],
    },
}

/// A reference from a path to a wrap object.
#[derive(Debug, Clone, PartialEq)]
pub struct PathWrap {
    /// Wrap object.
    pub wrap_object: WrapIndex,
    /// `method`: `hybrid`, `midpoint` or `axial`.
    pub method: String,
    /// 1-based range of path points (-1 = whole path).
    pub range: [i32; 2],
}

/// A wrap surface fixed on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct WrapObject {
    /// Name.
    pub name: String,
    /// Body it is fixed on.
    pub body: BodyIndex,
    /// Shape.
    pub shape: WrapShape,
    /// Body-fixed X-Y-Z rotation of the object in the body frame.
    pub xyz_body_rotation: Vector3<f64>,
    /// Translation in the body frame.
    pub translation: Vector3<f64>,
    /// `quadrant` as written (`all`, `+x`, `-y`, ...).
    pub quadrant: String,
    /// Whether the object is active.
    pub active: bool,
    /// Display XML, kept for writing back.
    pub visual: Vec<Element>,
}

/// Wrap surface shapes.
#[derive(Debug, Clone, PartialEq)]
pub enum WrapShape {
    /// `WrapCylinder` (axis along local z).
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length.
        length: f64,
    },
    /// `WrapSphere`.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// `WrapEllipsoid`.
    Ellipsoid {
        /// Semi-axes.
        dimensions: Vector3<f64>,
    },
    /// `WrapTorus`.
    Torus {
        /// Inner radius.
        inner_radius: f64,
        /// Outer radius.
        outer_radius: f64,
    },
}

impl Model {
    /// Index of a body by name.
    pub fn body_index(&self, name: &str) -> Option<BodyIndex> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Index of a joint by name.
    pub fn joint_index(&self, name: &str) -> Option<JointIndex> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index of a coordinate by name; also accepts full state paths such as
    /// `/jointset/hip_r/hip_flexion_r/value`.
    pub fn coordinate_index(&self, name: &str) -> Option<CoordIndex> {
        let short = name
            .strip_suffix("/value")
            .unwrap_or(name)
            .rsplit('/')
            .next()
            .unwrap_or(name);
        self.coordinates.iter().position(|c| c.name == short)
    }

    /// Index of a marker by name.
    pub fn marker_index(&self, name: &str) -> Option<usize> {
        self.markers.iter().position(|m| m.name == name)
    }

    /// Total mass of all bodies.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// The muscles among the forces, with their force entries.
    pub fn muscles(&self) -> impl Iterator<Item = (&Force, &Muscle)> {
        self.forces.iter().filter_map(|f| match &f.kind {
            ForceKind::Muscle(m) => Some((f, m)),
            _ => None,
        })
    }
}

#[cfg(test)]
mod inertia_tests {
    use super::*;

    #[test]
    fn set_inertia_matrix_inverts_inertia_matrix() {
        let mut body = Body {
            name: "b".into(),
            mass: 1.0,
            mass_center: Vector3::zeros(),
            inertia: [1.0, 2.0, 3.0, 0.1, -0.2, 0.3],
            joint: None,
            visual: Vec::new(),
        };
        let i = body.inertia_matrix();
        assert_eq!(i[(1, 0)], 0.1);
        assert_eq!(i[(2, 0)], -0.2);
        assert_eq!(i[(2, 1)], 0.3);
        body.inertia = [0.0; 6];
        body.set_inertia_matrix(&i);
        assert_eq!(body.inertia, [1.0, 2.0, 3.0, 0.1, -0.2, 0.3]);
    }
}

//! Force elements: what each OpenSim force class the model reads is.
//!
//! Each class with more than a coordinate and a gain is its own struct, so
//! that the stages using it (dynamics, static optimization, joint reactions,
//! residual reduction, the writer and `msk-model inspect`) share one
//! description and one way to put its vectors into ground, instead of each
//! destructuring seven fields and repeating the frame logic.

use nalgebra::{IsometryMatrix3, Point3, Rotation3, Vector3};

use crate::function::Function;
use crate::model::{BodyFrame, BodyIndex, CoordIndex, GeometryPath, Muscle};
use msk_formats::xml::Element;

/// A force element.
#[derive(Debug, Clone, PartialEq)]
pub struct Force {
    /// Name.
    pub name: String,
    /// OpenSim class (4.x name, e.g. `Thelen2003Muscle`).
    pub class: String,
    /// `appliesForce`.
    pub applies_force: bool,
    /// What the force is.
    pub kind: ForceKind,
    /// Class-specific properties not modelled as typed fields, kept
    /// verbatim so that writing the model back preserves them.
    pub extra: Vec<Element>,
}

/// The typed part of a force element.
#[derive(Debug, Clone, PartialEq)]
pub enum ForceKind {
    /// Any muscle class (Thelen, Millard, DeGroote, Schutte, Delp, ...).
    Muscle(Muscle),
    /// `CoordinateActuator`.
    CoordinateActuator {
        /// Driven coordinate.
        coordinate: CoordIndex,
        /// Optimal force.
        optimal_force: f64,
        /// Control bounds.
        control: [f64; 2],
    },
    /// `PointActuator`.
    PointActuator(PointActuator),
    /// `TorqueActuator`.
    TorqueActuator(TorqueActuator),
    /// `PointToPointActuator`.
    PointToPointActuator(PointToPointActuator),
    /// `BushingForce`: linear springs and dampers between two frames.
    Bushing(Bushing),
    /// `FunctionBasedBushingForce` and `ExpressionBasedBushingForce`.
    NonlinearBushing(NonlinearBushing),
    /// `CoordinateLimitForce`.
    CoordinateLimit(CoordinateLimit),
    /// `PointToPointSpring`.
    PointToPointSpring {
        /// Body 1.
        body1: BodyIndex,
        /// Point on body 1.
        point1: Vector3<f64>,
        /// Body 2.
        body2: BodyIndex,
        /// Point on body 2.
        point2: Vector3<f64>,
        /// Stiffness.
        stiffness: f64,
        /// Rest length.
        rest_length: f64,
    },
    /// `Ligament`: a path with a force-length curve.
    Ligament {
        /// Path.
        path: GeometryPath,
        /// Resting length.
        resting_length: f64,
        /// Force scale.
        pcsa_force: f64,
        /// Normalized force-length curve.
        force_length_curve: Function,
    },
    /// Any other force class, kept as XML only (see [`Force::extra`]).
    Other,
}

impl ForceKind {
    /// Whether the force element is an OpenSim actuator (muscles and the
    /// coordinate, point, torque and point-to-point actuators): what
    /// `Actuators` selects in a tool's force-set keywords and what static
    /// optimization and joint reaction take controls or forces for.
    pub fn is_actuator(&self) -> bool {
        matches!(
            self,
            Self::Muscle(_)
                | Self::CoordinateActuator { .. }
                | Self::PointActuator(_)
                | Self::TorqueActuator(_)
                | Self::PointToPointActuator(_)
        )
    }

    /// The optimal force and control bounds of a non-muscle actuator.
    pub fn actuator_gain(&self) -> Option<(f64, [f64; 2])> {
        match self {
            Self::CoordinateActuator {
                optimal_force,
                control,
                ..
            } => Some((*optimal_force, *control)),
            Self::PointActuator(a) => Some((a.optimal_force, a.control)),
            Self::TorqueActuator(a) => Some((a.optimal_force, a.control)),
            Self::PointToPointActuator(a) => Some((a.optimal_force, a.control)),
            _ => None,
        }
    }
}

/// A property of a force element as the `.osim` file names and holds it:
/// what the writer writes and `msk-model inspect` reports, listed once per
/// class by its `properties` method, in the file's order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Property<'a> {
    /// A number.
    Number(f64),
    /// A flag.
    Flag(bool),
    /// A vector.
    Vector(&'a Vector3<f64>),
    /// A body, by name.
    Body(BodyIndex),
}

/// `PointActuator`: a force along a direction at a point of one body.
#[derive(Debug, Clone, PartialEq)]
pub struct PointActuator {
    /// Body the force acts on.
    pub body: BodyIndex,
    /// Point of application.
    pub point: Vector3<f64>,
    /// Whether `point` is in ground (else in `body`).
    pub point_is_global: bool,
    /// Direction of the force.
    pub direction: Vector3<f64>,
    /// Whether `direction` is in ground (else in `body`).
    pub force_is_global: bool,
    /// Optimal force.
    pub optimal_force: f64,
    /// Control bounds.
    pub control: [f64; 2],
}

impl PointActuator {
    /// Its properties but the control bounds, in the file's order.
    pub fn properties(&self) -> [(&'static str, Property<'_>); 6] {
        [
            ("body", Property::Body(self.body)),
            ("point", Property::Vector(&self.point)),
            ("point_is_global", Property::Flag(self.point_is_global)),
            ("direction", Property::Vector(&self.direction)),
            ("force_is_global", Property::Flag(self.force_is_global)),
            ("optimal_force", Property::Number(self.optimal_force)),
        ]
    }

    /// The point of application in ground, `pose` being the body's pose.
    pub fn point_in_ground(&self, pose: &IsometryMatrix3<f64>) -> Vector3<f64> {
        if self.point_is_global {
            self.point
        } else {
            (pose * Point3::from(self.point)).coords
        }
    }

    /// The point of application in the body's frame.
    pub fn point_in_body(&self, pose: &IsometryMatrix3<f64>) -> Vector3<f64> {
        if self.point_is_global {
            (pose.inverse() * Point3::from(self.point)).coords
        } else {
            self.point
        }
    }

    /// The force of `magnitude` along the (normalized) direction, in ground;
    /// `rotation` is the body's orientation. OpenSim normalizes the direction
    /// when it applies the force, so a direction of any length gives the
    /// same force; a zero direction gives none.
    pub fn force_in_ground(&self, rotation: &Rotation3<f64>, magnitude: f64) -> Vector3<f64> {
        let f = unit(&self.direction) * magnitude;
        if self.force_is_global {
            f
        } else {
            rotation * f
        }
    }
}

/// `v` normalized, or zero when it has no length.
fn unit(v: &Vector3<f64>) -> Vector3<f64> {
    v.try_normalize(0.0).unwrap_or_else(Vector3::zeros)
}

/// `TorqueActuator`: a torque on body A about an axis, the opposite on B
/// (`TorqueActuator::computeForce`).
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueActuator {
    /// Body A (the torque acts on A, the opposite on B).
    pub body_a: BodyIndex,
    /// Body B.
    pub body_b: BodyIndex,
    /// Axis of the torque.
    pub axis: Vector3<f64>,
    /// Whether `axis` is in ground (else in body A).
    pub torque_is_global: bool,
    /// Optimal force.
    pub optimal_force: f64,
    /// Control bounds.
    pub control: [f64; 2],
}

impl TorqueActuator {
    /// Its properties but the control bounds, in the file's order.
    pub fn properties(&self) -> [(&'static str, Property<'_>); 5] {
        [
            ("bodyA", Property::Body(self.body_a)),
            ("bodyB", Property::Body(self.body_b)),
            ("axis", Property::Vector(&self.axis)),
            ("torque_is_global", Property::Flag(self.torque_is_global)),
            ("optimal_force", Property::Number(self.optimal_force)),
        ]
    }

    /// The torque of `magnitude` about the (normalized) axis, in ground;
    /// `rotation_a` is body A's orientation. A zero axis gives none.
    pub fn torque_in_ground(&self, rotation_a: &Rotation3<f64>, magnitude: f64) -> Vector3<f64> {
        let t = unit(&self.axis) * magnitude;
        if self.torque_is_global {
            t
        } else {
            rotation_a * t
        }
    }
}

/// `PointToPointActuator`: a force along the line between two points.
#[derive(Debug, Clone, PartialEq)]
pub struct PointToPointActuator {
    /// Body A.
    pub body_a: BodyIndex,
    /// Point on A.
    pub point_a: Vector3<f64>,
    /// Body B.
    pub body_b: BodyIndex,
    /// Point on B.
    pub point_b: Vector3<f64>,
    /// Whether the points are in ground.
    pub points_are_global: bool,
    /// Optimal force.
    pub optimal_force: f64,
    /// Control bounds.
    pub control: [f64; 2],
}

impl PointToPointActuator {
    /// Its properties but the control bounds, in the file's order.
    pub fn properties(&self) -> [(&'static str, Property<'_>); 6] {
        [
            ("bodyA", Property::Body(self.body_a)),
            ("bodyB", Property::Body(self.body_b)),
            ("pointA", Property::Vector(&self.point_a)),
            ("pointB", Property::Vector(&self.point_b)),
            ("points_are_global", Property::Flag(self.points_are_global)),
            ("optimal_force", Property::Number(self.optimal_force)),
        ]
    }
}

/// `BushingForce`: linear springs and dampers between two frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Bushing {
    /// First frame.
    pub frame1: BodyFrame,
    /// Second frame.
    pub frame2: BodyFrame,
    /// Rotational stiffness (N m/rad) about x, y, z.
    pub rotational_stiffness: Vector3<f64>,
    /// Translational stiffness (N/m).
    pub translational_stiffness: Vector3<f64>,
    /// Rotational damping.
    pub rotational_damping: Vector3<f64>,
    /// Translational damping.
    pub translational_damping: Vector3<f64>,
}

impl Bushing {
    /// Its properties but the two frames, in the file's order.
    pub fn properties(&self) -> [(&'static str, Property<'_>); 4] {
        [
            (
                "rotational_stiffness",
                Property::Vector(&self.rotational_stiffness),
            ),
            (
                "translational_stiffness",
                Property::Vector(&self.translational_stiffness),
            ),
            (
                "rotational_damping",
                Property::Vector(&self.rotational_damping),
            ),
            (
                "translational_damping",
                Property::Vector(&self.translational_damping),
            ),
        ]
    }
}

/// `FunctionBasedBushingForce` and `ExpressionBasedBushingForce`: each of
/// the three moments and three forces a function of its own deflection
/// (body-fixed X-Y-Z angles of frame 2 in frame 1, then the translation),
/// `f = -(g(q) + c qdot)`, applied as a [`Bushing`].
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearBushing {
    /// First frame.
    pub frame1: BodyFrame,
    /// Second frame.
    pub frame2: BodyFrame,
    /// `m_x(theta_x)`, `m_y(theta_y)`, `m_z(theta_z)`, `f_x(delta_x)`,
    /// `f_y(delta_y)`, `f_z(delta_z)`.
    pub stiffness: Box<[BushingCurve; 6]>,
    /// Rotational damping.
    pub rotational_damping: Vector3<f64>,
    /// Translational damping.
    pub translational_damping: Vector3<f64>,
}

/// One stiffness curve of a [`NonlinearBushing`].
#[derive(Debug, Clone, PartialEq)]
pub enum BushingCurve {
    /// A function of the deflection (`FunctionBasedBushingForce`).
    Function(Function),
    /// A Lepton expression of `theta_x theta_y theta_z delta_x delta_y
    /// delta_z` (`ExpressionBasedBushingForce`; each of its six uses them all).
    Expression(crate::expression::Expression),
}

impl BushingCurve {
    /// The variables of an `ExpressionBasedBushingForce` expression, in the
    /// order of [`BushingCurve::eval`]'s deflections.
    pub const VARIABLES: [&'static str; 6] = [
        "theta_x", "theta_y", "theta_z", "delta_x", "delta_y", "delta_z",
    ];

    /// `FunctionBasedBushingForce`'s six function properties, in order.
    pub const FUNCTION_PROPERTIES: [&'static str; 6] = [
        "m_x_theta_x_function",
        "m_y_theta_y_function",
        "m_z_theta_z_function",
        "f_x_delta_x_function",
        "f_y_delta_y_function",
        "f_z_delta_z_function",
    ];

    /// `ExpressionBasedBushingForce`'s six expression properties, in order.
    pub const EXPRESSION_PROPERTIES: [&'static str; 6] = [
        "Mx_expression",
        "My_expression",
        "Mz_expression",
        "Fx_expression",
        "Fy_expression",
        "Fz_expression",
    ];

    /// The curve's value for component `k` (0..6) of the deflections `dq`.
    pub fn eval(&self, k: usize, dq: &[f64; 6]) -> f64 {
        match self {
            Self::Function(f) => f.eval(dq[k])[0],
            Self::Expression(e) => e.eval(dq),
        }
    }
}

/// `CoordinateLimitForce`: springs beyond a coordinate's limits and damping.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateLimit {
    /// Coordinate limited.
    pub coordinate: CoordIndex,
    /// Stiffness above the upper limit (N m/degree as in OpenSim).
    pub upper_stiffness: f64,
    /// Upper limit (degrees).
    pub upper_limit: f64,
    /// Stiffness below the lower limit.
    pub lower_stiffness: f64,
    /// Lower limit (degrees).
    pub lower_limit: f64,
    /// Damping (N m s/degree).
    pub damping: f64,
    /// Transition region (degrees).
    pub transition: f64,
}

impl CoordinateLimit {
    /// The numeric properties under their OpenSim names, in the file's
    /// order (what the writer writes and `msk-model inspect` reports).
    pub fn properties(&self) -> [(&'static str, f64); 6] {
        [
            ("upper_stiffness", self.upper_stiffness),
            ("upper_limit", self.upper_limit),
            ("lower_stiffness", self.lower_stiffness),
            ("lower_limit", self.lower_limit),
            ("damping", self.damping),
            ("transition", self.transition),
        ]
    }
}

//! # msk-model-builder: models built in code
//!
//! For tests, fixture generators and components built on the fly (the
//! ehfm crate's hand-held box); not part of `msk-model`'s API.
//!
//! [`ModelBuilder`] starts from a model holding only ground; bodies, joints
//! and markers are added by name, coordinates are created by the joints
//! that own them, and [`ModelBuilder::build`] resolves names to indices,
//! orders the tree and computes each coordinate's [`MotionType`] as
//! OpenSim's `CustomJoint::constructCoordinates` does.
//!
//! ```
//! use msk_model_builder::{ModelBuilder, Offset};
//! use nalgebra::Vector3;
//!
//! let mut b = ModelBuilder::new("pendulum");
//! b.add_body("link", 1.0, Vector3::new(0.0, -0.5, 0.0), [0.1, 0.01, 0.1, 0.0, 0.0, 0.0]);
//! b.add_pin_joint("pin", "ground", Offset::identity(), "link", Offset::identity(), "theta");
//! let model = b.build().unwrap();
//! assert_eq!(model.coordinates[0].name, "theta");
//! assert_eq!(model.tree_order, vec![0]);
//! ```

use nalgebra::Vector3;

use msk_model::function::Function;
use msk_model::model::{
    Body, BodyFrame, BodyIndex, Coordinate, Joint, JointKind, Marker, Model, MotionType,
    TransformAxis,
};

/// Why [`ModelBuilder::build`] refused the model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// Two bodies, joints, coordinates or markers share a name.
    #[error("duplicate {kind} name `{name}`")]
    DuplicateName {
        /// `body`, `joint`, `coordinate` or `marker`.
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint or marker names a body that was not added.
    #[error("{owner}: unknown body `{body}`")]
    UnknownBody {
        /// The joint or marker.
        owner: String,
        /// The missing body.
        body: String,
    },
    /// A body is the child of two joints.
    #[error("body `{body}` is the child of both `{first}` and `{second}`")]
    TwoParents {
        /// The body.
        body: String,
        /// First joint.
        first: String,
        /// Second joint.
        second: String,
    },
    /// Ground is the child of a joint.
    #[error("joint `{joint}`: ground cannot be a child")]
    GroundAsChild {
        /// The joint.
        joint: String,
    },
    /// A body has no joint connecting it to the tree.
    #[error("body `{body}` is not the child of any joint")]
    Unattached {
        /// The body.
        body: String,
    },
    /// Joints form a loop, so some bodies never connect to ground.
    #[error("joint `{joint}` is not connected to ground (the joints form a loop)")]
    NotConnected {
        /// A joint that could not be ordered.
        joint: String,
    },
    /// A range or default was set for a coordinate no joint creates.
    #[error("unknown coordinate `{0}`")]
    UnknownCoordinate(String),
    /// Two rotation (or two translation) axes of a joint are collinear.
    #[error("joint `{joint}`: axes {first} and {second} are collinear (|a x b| < 1e-5)")]
    CollinearAxes {
        /// The joint.
        joint: String,
        /// Index of the first axis (0..6).
        first: usize,
        /// Index of the second axis.
        second: usize,
    },
}

/// A frame on a body: translation and body-fixed X-Y-Z orientation (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Offset {
    /// Origin of the frame in the body.
    pub translation: Vector3<f64>,
    /// Body-fixed X-Y-Z Euler angles of the frame in the body.
    pub orientation: Vector3<f64>,
}

impl Offset {
    /// The body frame itself.
    pub fn identity() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// A frame at `translation` with `orientation`.
    pub fn new(translation: Vector3<f64>, orientation: Vector3<f64>) -> Self {
        Self {
            translation,
            orientation,
        }
    }

    /// A frame at `translation`, aligned with the body.
    pub fn at(translation: Vector3<f64>) -> Self {
        Self::new(translation, Vector3::zeros())
    }
}

/// One transform axis of a custom joint, with its coordinate by name.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisSpec {
    /// Coordinate driving the axis (created if new), or `None` for a constant.
    pub coordinate: Option<String>,
    /// Axis direction in F.
    pub axis: Vector3<f64>,
    /// Function of the coordinate.
    pub function: Function,
}

impl AxisSpec {
    /// `axis` driven by `coordinate` through `function`.
    pub fn new(coordinate: &str, axis: Vector3<f64>, function: Function) -> Self {
        Self {
            coordinate: Some(coordinate.to_owned()),
            axis,
            function,
        }
    }

    /// `axis` driven by `coordinate` through the identity.
    pub fn identity(coordinate: &str, axis: Vector3<f64>) -> Self {
        Self::new(coordinate, axis, Function::identity())
    }

    /// `axis` fixed at `value`.
    pub fn constant(axis: Vector3<f64>, value: f64) -> Self {
        Self {
            coordinate: None,
            axis,
            function: Function::Constant(value),
        }
    }

    /// `axis` fixed at zero.
    pub fn zero(axis: Vector3<f64>) -> Self {
        Self::constant(axis, 0.0)
    }
}

struct PendingJoint {
    name: String,
    kind: JointKind,
    parent: String,
    parent_offset: Offset,
    child: String,
    child_offset: Offset,
    axes: [AxisSpec; 6],
}

/// Builds a [`Model`] in code; see the module documentation.
pub struct ModelBuilder {
    name: String,
    gravity: Vector3<f64>,
    bodies: Vec<Body>,
    joints: Vec<PendingJoint>,
    markers: Vec<(String, String, Vector3<f64>)>,
    ranges: Vec<(String, [f64; 2])>,
    defaults: Vec<(String, f64)>,
}

impl ModelBuilder {
    /// A model named `name` holding only `ground`, with gravity -9.80665 y.
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_owned(),
            gravity: Vector3::new(0.0, -9.80665, 0.0),
            bodies: vec![Body {
                name: "ground".to_owned(),
                mass: 0.0,
                mass_center: Vector3::zeros(),
                inertia: [0.0; 6],
                joint: None,
                visual: Vec::new(),
            }],
            joints: Vec::new(),
            markers: Vec::new(),
            ranges: Vec::new(),
            defaults: Vec::new(),
        }
    }

    /// Set gravity (m/s^2, in ground).
    pub fn set_gravity(&mut self, gravity: Vector3<f64>) -> &mut Self {
        self.gravity = gravity;
        self
    }

    /// Add a body; `inertia` is `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` about the
    /// mass centre. Returns its index (ground is 0).
    pub fn add_body(
        &mut self,
        name: &str,
        mass: f64,
        mass_center: Vector3<f64>,
        inertia: [f64; 6],
    ) -> BodyIndex {
        self.bodies.push(Body {
            name: name.to_owned(),
            mass,
            mass_center,
            inertia,
            joint: None,
            visual: Vec::new(),
        });
        self.bodies.len() - 1
    }

    /// Add a joint with six explicit transform axes (an OpenSim CustomJoint).
    /// Coordinates are created in order of first appearance in `axes`.
    pub fn add_custom_joint(
        &mut self,
        name: &str,
        parent: &str,
        parent_offset: Offset,
        child: &str,
        child_offset: Offset,
        axes: [AxisSpec; 6],
    ) -> &mut Self {
        self.push(
            JointKind::Custom,
            name,
            parent,
            parent_offset,
            child,
            child_offset,
            axes,
        )
    }

    /// A PinJoint: rotation `coordinate` about the common Z axis of F and M.
    pub fn add_pin_joint(
        &mut self,
        name: &str,
        parent: &str,
        parent_offset: Offset,
        child: &str,
        child_offset: Offset,
        coordinate: &str,
    ) -> &mut Self {
        let axes = [
            AxisSpec::identity(coordinate, Vector3::z()),
            AxisSpec::zero(Vector3::x()),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::x()),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::z()),
        ];
        self.push(
            JointKind::Pin,
            name,
            parent,
            parent_offset,
            child,
            child_offset,
            axes,
        )
    }

    /// A SliderJoint: translation `coordinate` along the X axis of F.
    pub fn add_slider_joint(
        &mut self,
        name: &str,
        parent: &str,
        parent_offset: Offset,
        child: &str,
        child_offset: Offset,
        coordinate: &str,
    ) -> &mut Self {
        let axes = [
            AxisSpec::zero(Vector3::x()),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::z()),
            AxisSpec::identity(coordinate, Vector3::x()),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::z()),
        ];
        self.push(
            JointKind::Slider,
            name,
            parent,
            parent_offset,
            child,
            child_offset,
            axes,
        )
    }

    /// A FreeJoint: body-fixed X-Y-Z rotations then X, Y, Z translations in
    /// F; `coordinates` are named in that order.
    pub fn add_free_joint(
        &mut self,
        name: &str,
        parent: &str,
        parent_offset: Offset,
        child: &str,
        child_offset: Offset,
        coordinates: [&str; 6],
    ) -> &mut Self {
        let unit = [Vector3::x(), Vector3::y(), Vector3::z()];
        let axes = std::array::from_fn(|i| AxisSpec::identity(coordinates[i], unit[i % 3]));
        self.push(
            JointKind::Free,
            name,
            parent,
            parent_offset,
            child,
            child_offset,
            axes,
        )
    }

    /// A WeldJoint: F and M coincide.
    pub fn add_weld_joint(
        &mut self,
        name: &str,
        parent: &str,
        parent_offset: Offset,
        child: &str,
        child_offset: Offset,
    ) -> &mut Self {
        let unit = [Vector3::x(), Vector3::y(), Vector3::z()];
        let axes = std::array::from_fn(|i| AxisSpec::zero(unit[i % 3]));
        self.push(
            JointKind::Weld,
            name,
            parent,
            parent_offset,
            child,
            child_offset,
            axes,
        )
    }

    /// Add a marker at `location` in `body`.
    pub fn add_marker(&mut self, name: &str, body: &str, location: Vector3<f64>) -> &mut Self {
        self.markers
            .push((name.to_owned(), body.to_owned(), location));
        self
    }

    /// Set a coordinate's range (default `[-pi, pi]` for angles and coupled
    /// coordinates, `[-1, 1]` m for translations). A name no joint creates
    /// makes [`ModelBuilder::build`] fail.
    pub fn set_coordinate_range(&mut self, coordinate: &str, range: [f64; 2]) -> &mut Self {
        self.ranges.push((coordinate.to_owned(), range));
        self
    }

    /// Set a coordinate's default value.
    pub fn set_coordinate_default(&mut self, coordinate: &str, value: f64) -> &mut Self {
        self.defaults.push((coordinate.to_owned(), value));
        self
    }

    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        kind: JointKind,
        name: &str,
        parent: &str,
        parent_offset: Offset,
        child: &str,
        child_offset: Offset,
        axes: [AxisSpec; 6],
    ) -> &mut Self {
        self.joints.push(PendingJoint {
            name: name.to_owned(),
            kind,
            parent: parent.to_owned(),
            parent_offset,
            child: child.to_owned(),
            child_offset,
            axes,
        });
        self
    }
}

impl ModelBuilder {
    /// Resolve names, number coordinates (joint order, then first appearance
    /// in each joint's axes), order the tree and compute motion types.
    pub fn build(self) -> Result<Model, BuildError> {
        let mut bodies = self.bodies;
        for (i, b) in bodies.iter().enumerate() {
            if bodies[..i].iter().any(|o| o.name == b.name) {
                return Err(duplicate("body", &b.name));
            }
        }

        let mut joints = Vec::with_capacity(self.joints.len());
        let mut coordinates: Vec<Coordinate> = Vec::new();
        for (j, pending) in self.joints.iter().enumerate() {
            if self.joints[..j].iter().any(|o| o.name == pending.name) {
                return Err(duplicate("joint", &pending.name));
            }
            let parent = find_body(&bodies, &pending.name, &pending.parent)?;
            let child = find_body(&bodies, &pending.name, &pending.child)?;
            check_axes(&pending.name, &pending.axes)?;
            let mut own = Vec::new();
            let axes = std::array::from_fn(|i| {
                let spec = &pending.axes[i];
                let coordinates = spec
                    .coordinate
                    .as_ref()
                    .map(|name| {
                        let k = match coordinates.iter().position(|c| &c.name == name) {
                            Some(k) => k,
                            None => {
                                coordinates.push(new_coordinate(name, j));
                                coordinates.len() - 1
                            }
                        };
                        if !own.contains(&k) {
                            own.push(k);
                        }
                        vec![k]
                    })
                    .unwrap_or_default();
                TransformAxis {
                    coordinates,
                    axis: spec.axis,
                    function: spec.function.clone(),
                }
            });
            for &k in &own {
                if coordinates[k].joint != j {
                    return Err(duplicate("coordinate", &coordinates[k].name));
                }
            }
            joints.push(Joint {
                name: pending.name.clone(),
                kind: pending.kind,
                parent_frame: frame(&pending.name, "parent", parent, &pending.parent_offset),
                child_frame: frame(&pending.name, "child", child, &pending.child_offset),
                coordinates: own,
                axes,
            });
        }

        for (k, c) in coordinates.iter_mut().enumerate() {
            c.motion_type = motion_type(k, &joints[c.joint].axes);
            if c.motion_type == MotionType::Translational {
                c.range = [-1.0, 1.0];
            }
        }
        for (name, range) in &self.ranges {
            coordinate_mut(&mut coordinates, name)?.range = *range;
        }
        for (name, value) in &self.defaults {
            coordinate_mut(&mut coordinates, name)?.default_value = *value;
        }

        for (j, joint) in joints.iter().enumerate() {
            let child = joint.child_frame.body;
            if child == 0 {
                return Err(BuildError::GroundAsChild {
                    joint: joint.name.clone(),
                });
            }
            if let Some(first) = bodies[child].joint {
                return Err(BuildError::TwoParents {
                    body: bodies[child].name.clone(),
                    first: joints[first].name.clone(),
                    second: joint.name.clone(),
                });
            }
            bodies[child].joint = Some(j);
        }
        if let Some(b) = bodies.iter().skip(1).find(|b| b.joint.is_none()) {
            return Err(BuildError::Unattached {
                body: b.name.clone(),
            });
        }
        let tree_order = tree_order(&joints)?;

        let mut markers = Vec::with_capacity(self.markers.len());
        for (i, (name, body, location)) in self.markers.iter().enumerate() {
            if self.markers[..i].iter().any(|m| &m.0 == name) {
                return Err(duplicate("marker", name));
            }
            markers.push(Marker {
                name: name.clone(),
                body: find_body(&bodies, name, body)?,
                location: *location,
                fixed: false,
            });
        }

        Ok(Model {
            name: self.name,
            source_version: 40000,
            gravity: self.gravity,
            credits: String::new(),
            publications: String::new(),
            length_units: "meters".to_owned(),
            force_units: "N".to_owned(),
            bodies,
            joints,
            coordinates,
            markers,
            constraints: Vec::new(),
            forces: Vec::new(),
            wrap_objects: Vec::new(),
            tree_order,
            ignored: Vec::new(),
            extra: Vec::new(),
        })
    }
}

fn find_body(bodies: &[Body], owner: &str, name: &str) -> Result<BodyIndex, BuildError> {
    bodies
        .iter()
        .position(|b| b.name == name)
        .ok_or_else(|| BuildError::UnknownBody {
            owner: owner.to_owned(),
            body: name.to_owned(),
        })
}

fn duplicate(kind: &'static str, name: &str) -> BuildError {
    BuildError::DuplicateName {
        kind,
        name: name.to_owned(),
    }
}

fn coordinate_mut<'c>(
    coordinates: &'c mut [Coordinate],
    name: &str,
) -> Result<&'c mut Coordinate, BuildError> {
    coordinates
        .iter_mut()
        .find(|c| c.name == name)
        .ok_or_else(|| BuildError::UnknownCoordinate(name.to_owned()))
}

fn new_coordinate(name: &str, joint: usize) -> Coordinate {
    Coordinate {
        name: name.to_owned(),
        joint,
        motion_type: MotionType::Coupled,
        default_value: 0.0,
        default_speed: 0.0,
        range: [-std::f64::consts::PI, std::f64::consts::PI],
        clamped: false,
        locked: false,
        prescribed: false,
        prescribed_function: None,
        free_to_satisfy_constraints: false,
    }
}

fn frame(joint: &str, side: &str, body: BodyIndex, offset: &Offset) -> BodyFrame {
    BodyFrame {
        name: format!("{joint}_{side}_offset"),
        body,
        translation: offset.translation,
        orientation: offset.orientation,
    }
}

/// OpenSim's rule: the first axis that carries the coordinate through a
/// LinearFunction of slope +-1 makes it Rotational (axes 0..3) or
/// Translational (axes 3..6); a coordinate with no such axis is Coupled.
fn motion_type(k: usize, axes: &[TransformAxis; 6]) -> MotionType {
    for (i, axis) in axes.iter().enumerate() {
        if axis.coordinates.first() == Some(&k) && axis.function.is_unit_linear() {
            return if i < 3 {
                MotionType::Rotational
            } else {
                MotionType::Translational
            };
        }
    }
    MotionType::Coupled
}

/// SpatialTransform's check that rotation axes (and translation axes) are
/// pairwise independent.
fn check_axes(joint: &str, axes: &[AxisSpec; 6]) -> Result<(), BuildError> {
    for group in [0, 3] {
        for a in group..group + 3 {
            for b in a + 1..group + 3 {
                let (u, v) = (axes[a].axis, axes[b].axis);
                let (nu, nv) = (u.norm(), v.norm());
                if nu == 0.0 || nv == 0.0 || (u / nu).cross(&(v / nv)).norm() < 1e-5 {
                    return Err(BuildError::CollinearAxes {
                        joint: joint.to_owned(),
                        first: a,
                        second: b,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Joints ordered so each joint's parent body is ground or the child of an
/// earlier joint; ties keep the order the joints were added in.
fn tree_order(joints: &[Joint]) -> Result<Vec<usize>, BuildError> {
    let mut placed = vec![false; joints.len()];
    let mut reached = vec![0usize];
    let mut order = Vec::with_capacity(joints.len());
    while order.len() < joints.len() {
        let before = order.len();
        for (j, joint) in joints.iter().enumerate() {
            if !placed[j] && reached.contains(&joint.parent_frame.body) {
                placed[j] = true;
                reached.push(joint.child_frame.body);
                order.push(j);
            }
        }
        if order.len() == before {
            let j = placed.iter().position(|p| !p).unwrap_or(0);
            return Err(BuildError::NotConnected {
                joint: joints[j].name.clone(),
            });
        }
    }
    Ok(order)
}

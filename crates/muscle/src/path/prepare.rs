//! Load-time preparation and validation of a model's paths.

use nalgebra::{Isometry3, Vector3};

use crate::wrap::{body_fixed_xyz_pose, Quadrant, WrapError, WrapMethod};
use msk_model::function::Function;
use msk_model::model::{
    BodyIndex, CoordIndex, ForceKind, GeometryPath, Model, PathPointKind, WrapIndex,
};

/// Why a path cannot be evaluated; every variant names the path's owner
/// (the muscle or ligament).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// A point is on a body the model does not have.
    #[error(
        "path of {owner:?}: point {point:?} is on body index {body}, the model has {bodies} bodies"
    )]
    PointBody {
        /// Owner of the path.
        owner: String,
        /// Point name.
        point: String,
        /// The bad body index.
        body: BodyIndex,
        /// Number of bodies in the model.
        bodies: usize,
    },
    /// A conditional or moving point names a coordinate the model lacks.
    #[error("path of {owner:?}: point {point:?} depends on coordinate index {coordinate}, the model has {coordinates} coordinates")]
    PointCoordinate {
        /// Owner of the path.
        owner: String,
        /// Point name.
        point: String,
        /// The bad coordinate index.
        coordinate: CoordIndex,
        /// Number of coordinates in the model.
        coordinates: usize,
    },
    /// A PathWrap names a wrap object the model lacks.
    #[error("path of {owner:?}: PathWrap {index} names wrap object index {wrap}, the model has {wraps} wrap objects")]
    WrapObject {
        /// Owner of the path.
        owner: String,
        /// Position of the PathWrap in the PathWrapSet.
        index: usize,
        /// The bad wrap object index.
        wrap: WrapIndex,
        /// Number of wrap objects.
        wraps: usize,
    },
    /// A wrap object is fixed on a body the model does not have.
    #[error("path of {owner:?}: wrap object {wrap:?} is on body index {body}, the model has {bodies} bodies")]
    WrapBody {
        /// Owner of the path.
        owner: String,
        /// Wrap object name.
        wrap: String,
        /// The bad body index.
        body: BodyIndex,
        /// Number of bodies.
        bodies: usize,
    },
    /// A quadrant or method that OpenSim rejects.
    #[error("path of {owner:?}: wrap object {wrap:?}: {source}")]
    WrapProperty {
        /// Owner of the path.
        owner: String,
        /// Wrap object name.
        wrap: String,
        /// The property error.
        #[source]
        source: WrapError,
    },
}

/// A path point ready to evaluate.
#[derive(Debug, Clone)]
pub struct PreparedPoint {
    /// Body the point is fixed on.
    pub body: BodyIndex,
    /// What decides its presence and location.
    pub kind: PreparedKind,
}

/// The three kinds of point, with what evaluation needs.
#[derive(Debug, Clone)]
pub enum PreparedKind {
    /// Always present at `location` (body frame).
    Fixed(Vector3<f64>),
    /// Present while `coordinate` is within `range` widened by 1e-5
    /// (`ConditionalPathPoint::isActive`).
    Conditional {
        /// Location in the body frame.
        location: Vector3<f64>,
        /// Switching coordinate.
        coordinate: CoordIndex,
        /// Active range, widened by OpenSim's 1e-5.
        range: [f64; 2],
    },
    /// Location `(f_x(q_x), f_y(q_y), f_z(q_z))`; an axis with no coordinate
    /// is its function at 0, a constant.
    Moving(Box<[MovingAxis; 3]>),
}

/// One axis of a MovingPathPoint.
#[derive(Debug, Clone)]
pub enum MovingAxis {
    /// A function of a coordinate.
    Driven(CoordIndex, Function),
    /// A constant (the function at 0, or 0 without a function).
    Constant(f64),
}

impl MovingAxis {
    /// Value and derivative at the current coordinates.
    pub fn eval(&self, q: &[f64]) -> (f64, f64) {
        match self {
            Self::Driven(c, f) => {
                let [v, d, _] = f.eval(q[*c]);
                (v, d)
            }
            Self::Constant(v) => (*v, 0.0),
        }
    }

    /// The driving coordinate.
    pub fn coordinate(&self) -> Option<CoordIndex> {
        match self {
            Self::Driven(c, _) => Some(*c),
            Self::Constant(_) => None,
        }
    }
}

/// A PathWrap with its object's shape, pose and flags resolved.
#[derive(Debug, Clone)]
pub struct PreparedWrap {
    /// The wrap object.
    pub object: WrapIndex,
    /// Body the object is fixed on.
    pub body: BodyIndex,
    /// Its quadrant.
    pub quadrant: Quadrant,
    /// The PathWrap's method.
    pub method: WrapMethod,
    /// The PathWrap's 1-based range.
    pub range: [i32; 2],
    /// Pose of the object in its body.
    pub object_in_body: Isometry3<f64>,
    /// Whether the object is active.
    pub active: bool,
}

/// A path checked against its model and ready to evaluate.
#[derive(Debug, Clone)]
pub struct MusclePath {
    /// Owner name (muscle or ligament), for messages and output columns.
    pub name: String,
    /// Points in PathPointSet order.
    pub points: Vec<PreparedPoint>,
    /// PathWraps in order.
    pub wraps: Vec<PreparedWrap>,
}

/// Conditional points are active up to this far outside their range.
const CONDITIONAL_TOLERANCE: f64 = 1e-5;

impl MusclePath {
    /// Check `path` (owned by `owner`) against `model` and prepare it.
    pub fn new(model: &Model, owner: &str, path: &GeometryPath) -> Result<Self, PathError> {
        let nb = model.bodies.len();
        let nc = model.coordinates.len();
        let coord = |point: &str, c: CoordIndex| {
            if c < nc {
                Ok(c)
            } else {
                Err(PathError::PointCoordinate {
                    owner: owner.to_string(),
                    point: point.to_string(),
                    coordinate: c,
                    coordinates: nc,
                })
            }
        };
        let mut points = Vec::with_capacity(path.points.len());
        for p in &path.points {
            if p.body >= nb {
                return Err(PathError::PointBody {
                    owner: owner.to_string(),
                    point: p.name.clone(),
                    body: p.body,
                    bodies: nb,
                });
            }
            let kind = match &p.kind {
                PathPointKind::Fixed => PreparedKind::Fixed(p.location),
                PathPointKind::Conditional { coordinate, range } => PreparedKind::Conditional {
                    location: p.location,
                    coordinate: coord(&p.name, *coordinate)?,
                    range: [
                        range[0] - CONDITIONAL_TOLERANCE,
                        range[1] + CONDITIONAL_TOLERANCE,
                    ],
                },
                PathPointKind::Moving { x, y, z, constant } => {
                    let mut axes = [
                        MovingAxis::Constant(0.0),
                        MovingAxis::Constant(0.0),
                        MovingAxis::Constant(0.0),
                    ];
                    for (i, driven) in [x, y, z].into_iter().enumerate() {
                        axes[i] = match driven {
                            Some((c, f)) => MovingAxis::Driven(coord(&p.name, *c)?, f.clone()),
                            None => MovingAxis::Constant(
                                constant[i].as_ref().map_or(0.0, |f| f.value(0.0)),
                            ),
                        };
                    }
                    PreparedKind::Moving(Box::new(axes))
                }
            };
            points.push(PreparedPoint { body: p.body, kind });
        }
        let mut wraps = Vec::with_capacity(path.wraps.len());
        for (index, w) in path.wraps.iter().enumerate() {
            let Some(obj) = model.wrap_objects.get(w.wrap_object) else {
                return Err(PathError::WrapObject {
                    owner: owner.to_string(),
                    index,
                    wrap: w.wrap_object,
                    wraps: model.wrap_objects.len(),
                });
            };
            if obj.body >= nb {
                return Err(PathError::WrapBody {
                    owner: owner.to_string(),
                    wrap: obj.name.clone(),
                    body: obj.body,
                    bodies: nb,
                });
            }
            let property = |source| PathError::WrapProperty {
                owner: owner.to_string(),
                wrap: obj.name.clone(),
                source,
            };
            wraps.push(PreparedWrap {
                object: w.wrap_object,
                body: obj.body,
                quadrant: Quadrant::parse(obj.quadrant.trim()).map_err(property)?,
                method: WrapMethod::parse(w.method.trim()).map_err(property)?,
                range: w.range,
                object_in_body: body_fixed_xyz_pose(&obj.xyz_body_rotation, &obj.translation),
                active: obj.active,
            });
        }
        Ok(Self {
            name: owner.to_string(),
            points,
            wraps,
        })
    }
}

/// The prepared paths of every muscle of a model, in ForceSet order
/// (OpenSim's muscle order).
#[derive(Debug, Clone)]
pub struct PathSet {
    /// One per muscle.
    pub paths: Vec<MusclePath>,
    /// Index of each muscle's force in [`Model::forces`].
    pub forces: Vec<usize>,
}

impl PathSet {
    /// Prepare every muscle path of `model`; the first invalid path is the
    /// error (naming its muscle).
    pub fn new(model: &Model) -> Result<Self, PathError> {
        let mut paths = Vec::new();
        let mut forces = Vec::new();
        for (i, f) in model.forces.iter().enumerate() {
            if let ForceKind::Muscle(m) = &f.kind {
                paths.push(MusclePath::new(model, &f.name, &m.path)?);
                forces.push(i);
            }
        }
        Ok(Self { paths, forces })
    }

    /// Index of a muscle by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.paths.iter().position(|p| p.name == name)
    }
}

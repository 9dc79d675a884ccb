//! Muscle path geometry: point sequences, lengths, lengthening speeds and
//! moment arms, as OpenSim's `GeometryPath` computes them.
//!
//! Sources (opensim-core @ 0435b081): `OpenSim/Simulation/Model/GeometryPath.cpp`
//! (`computePath`, `computeLengtheningSpeed`, `produceForces`),
//! `ConditionalPathPoint.cpp` (`isActive`), `MovingPathPoint.cpp`
//! (`getLocation`, `getVelocity`, `getdPointdQ`), `Point.cpp`
//! (`calcSpeedBetween`) and `OpenSim/Simulation/MomentArmSolver.cpp`.
//!
//! - [`MusclePath`]: a model path checked and prepared once (load-time
//!   validation: every body, coordinate and wrap object it names exists,
//!   every quadrant and method parses; errors name the owner).
//! - [`PathSet`]: the prepared paths of every muscle of a model.
//! - [`evaluate_path`]: length, lengthening speed and the current path
//!   (active points and wrap tangent points, in ground) from a
//!   [`kinematics::Data`](msk_mechanics::kinematics::Data) brought to positions
//!   (speed needs velocities). Wrapping goes through
//!   [`WrapWorkspace::apply`](crate::wrap::WrapWorkspace::apply).
//! - [`moment_arms`]: OpenSim's moment arms for every coordinate at once,
//!   from a unit tension (`f = J^T F` plus MovingPathPoint terms) and the
//!   coupler-constraint coupling vectors of [`Coupling`](msk_model::coupling::Coupling); `-dL/dq` where
//!   the path does not wrap.
//! - [`moment_arms_exact`]: `r = -dL/dq` exactly, wrapped paths included
//!   (dual numbers through the wrap geometry); [`MomentArmMethod`] names
//!   the choice and says which one SO and JRA need.
//! - [`SparseMomentArms`]: the unit-tension moment arms about chosen
//!   coordinates only (what SO needs).
//!
//! Everything per frame works in a [`PathWorkspace`] sized once per model
//! (one per thread); evaluation does not allocate once the workspace has
//! seen the model's largest wrapped path.
//!
//! What it assumes: a MovingPathPoint's three location functions depend on
//! one coordinate each (OpenSim requires the same one for all three; here
//! each axis's derivative goes to its own coordinate, which is the same
//! when OpenSim accepts the point). Coupler constraints have one
//! independent coordinate; other constraint classes do not couple speeds
//! here (see [`Coupling`](msk_model::coupling::Coupling)).

mod evaluate;
mod exact;
mod moment_arm;
mod moment_arm_sparse;
mod prepare;

pub use evaluate::{evaluate_path, PathState};
pub use exact::{moment_arms_exact, moment_arms_with, MomentArmMethod};
pub use moment_arm::moment_arms;
pub use moment_arm_sparse::SparseMomentArms;
pub use prepare::{
    MovingAxis, MusclePath, PathError, PathSet, PreparedKind, PreparedPoint, PreparedWrap,
};

use nalgebra::Vector3;

use crate::wrap::{ApplyOptions, WrapWorkspace};
use msk_model::model::{BodyIndex, Model};

/// Per-thread workspace for path evaluation and moment arms, sized once per
/// model by [`PathWorkspace::new`].
#[derive(Debug, Clone)]
pub struct PathWorkspace {
    /// Ground positions of every point of the path being evaluated
    /// (active or not), in PathPointSet order.
    pub(crate) ground: Vec<Vector3<f64>>,
    /// Whether each point is active.
    pub(crate) active: Vec<bool>,
    /// The wrapping loop's workspace (its `elements` are the current path).
    pub(crate) wrap: WrapWorkspace,
    /// The current path in ground (active points and tangent points).
    pub(crate) current: Vec<Vector3<f64>>,
    /// The body each current-path point is fixed on.
    pub(crate) current_body: Vec<BodyIndex>,
    /// Generalized force of a unit tension, one per coordinate.
    pub(crate) generalized: Vec<f64>,
    /// Coordinate rates of the direction being differentiated (zero
    /// outside it), one per coordinate.
    pub(crate) rate: Vec<f64>,
    /// Per coordinate: whether it moves the path being differentiated.
    pub(crate) touched: Vec<bool>,
    /// Per coordinate: on how many points' and wraps' chains it lies.
    pub(crate) chains: Vec<u32>,
    /// Per coordinate: the last point or wrap whose chain counted it.
    pub(crate) last_element: Vec<usize>,
    /// Ground positions of every point with their derivatives.
    pub(crate) dual_ground: Vec<Vector3<num_dual::Dual64>>,
    /// The wrapping loop's workspace for the derivative run.
    pub(crate) dual_wrap: WrapWorkspace<num_dual::Dual64>,
    /// Options of the wrapping loop (OpenSim's behaviour by default).
    pub wrap_options: ApplyOptions,
}

impl PathWorkspace {
    /// A workspace for paths of `model` (sized for its longest path).
    pub fn new(model: &Model) -> Self {
        let max_points = model
            .forces
            .iter()
            .filter_map(|f| match &f.kind {
                msk_model::model::ForceKind::Muscle(m) => Some(&m.path),
                msk_model::model::ForceKind::Ligament { path, .. } => Some(path),
                _ => None,
            })
            .map(|p| p.points.len() + 2 * p.wraps.len())
            .max()
            .unwrap_or(0);
        let mut wrap = WrapWorkspace::new();
        wrap.elements.reserve(max_points);
        wrap.positions.reserve(max_points);
        let mut dual_wrap = WrapWorkspace::new();
        dual_wrap.elements.reserve(max_points);
        dual_wrap.positions.reserve(max_points);
        Self {
            ground: Vec::with_capacity(max_points),
            active: Vec::with_capacity(max_points),
            wrap,
            current: Vec::with_capacity(max_points),
            current_body: Vec::with_capacity(max_points),
            generalized: vec![0.0; model.coordinates.len()],
            rate: vec![0.0; model.coordinates.len()],
            touched: vec![false; model.coordinates.len()],
            chains: vec![0; model.coordinates.len()],
            last_element: vec![usize::MAX; model.coordinates.len()],
            dual_ground: Vec::with_capacity(max_points),
            dual_wrap,
            wrap_options: ApplyOptions::default(),
        }
    }

    /// The wrapping loop's workspace of the last evaluation (wrap results
    /// per PathWrap, the current path as [`crate::wrap::PathElement`]s).
    pub fn wrap_workspace(&self) -> &WrapWorkspace {
        &self.wrap
    }
}

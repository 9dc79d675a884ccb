//! Rigid-body dynamics on the model tree: inverse dynamics (recursive
//! Newton-Euler), the joint-space mass matrix (composite rigid bodies) and
//! the applied forces that enter them (gravity, external loads, the
//! model's passive force elements).
//!
//! Built on [`crate::kinematics`]: a [`kinematics::Data`](crate::kinematics::Data)
//! brought to the stage an algorithm needs supplies poses, velocities,
//! accelerations and motion-subspace columns; a [`DynamicsData`] workspace
//! made once per model holds every dynamics quantity, so the per-frame
//! functions allocate nothing.
//!
//! | Function | Needs | Gives |
//! |---|---|---|
//! | [`inverse_dynamics`] | accelerations | `tau = M(q) qddot + C(q, qdot) - G(q) - f_applied` and the per-joint spatial forces |
//! | [`mass_matrix`] | positions | `M(q)` (n x n, column-major) |
//! | [`AppliedForces::add_point_force`], [`AppliedForces::add_torque`] | positions | body spatial forces |
//! | [`add_passive_forces`] | velocities | bushings, springs, coordinate limit forces |
//! | [`InverseDynamicsStep::solve`] | `q`, `qdot`, `qddot`, loads | one frame's `tau`, kinematics updated and forces applied |
//!
//! Conventions:
//! - Generalized forces are conjugate to the coordinate rates `qdot` (the
//!   speeds of [`crate::kinematics`]); they are indexed by model
//!   coordinate, like `q`.
//! - A spatial force is `[moment; force]` in ground. Body forces are kept
//!   with their moment about the **ground origin**, so that forces from
//!   different bodies add without shifting; per-joint forces are reported
//!   about the joint's M-frame origin ([`crate::kinematics::Data::joint_origin`]).
//! - Constraints are ignored, as OpenSim's inverse dynamics ignores them.

mod applied;
mod crba;
mod rnea;
mod step;

pub use applied::{add_passive_forces, treatment, AppliedForces, PassiveForceSupport};
pub use crba::mass_matrix;
pub use rnea::inverse_dynamics;
pub use step::InverseDynamicsStep;

use nalgebra::{Matrix6, Vector6};

use msk_model::model::Model;

/// Per-frame dynamics quantities of a [`Model`], sized once by
/// [`DynamicsData::new`].
#[derive(Debug, Clone)]
pub struct DynamicsData {
    /// Per joint: the spatial force `[moment; force]` the parent body
    /// exerts on the child body through the joint (generalized forces
    /// included), in ground, moment about the joint's M origin. Valid after
    /// [`inverse_dynamics`]; joint reaction analysis reads it.
    pub joint_force: Vec<Vector6<f64>>,
    /// Per body: the net spatial force (inertial minus applied, summed over
    /// the body and everything outboard), moment about the ground origin.
    pub(crate) subtree_force: Vec<Vector6<f64>>,
    /// Per body: spatial inertia about the ground origin, in ground, summed
    /// over the subtree by [`mass_matrix`].
    pub(crate) composite: Vec<Matrix6<f64>>,
    /// Per motion-subspace column: `(angular, velocity of the point at the
    /// ground origin)` per unit rate.
    pub(crate) column_motion: Vec<Vector6<f64>>,
}

impl DynamicsData {
    /// A workspace for `model` (and the [`crate::kinematics::Data`] made for it).
    pub fn new(model: &Model, kin: &crate::kinematics::Data) -> Self {
        let n_bodies = model.bodies.len();
        Self {
            joint_force: vec![Vector6::zeros(); model.joints.len()],
            subtree_force: vec![Vector6::zeros(); n_bodies],
            composite: vec![Matrix6::zeros(); n_bodies],
            column_motion: vec![Vector6::zeros(); kin.motion_subspace.len()],
        }
    }
}

//! One inverse-dynamics step per frame, the one msk-id and msk-so share:
//! kinematics to accelerations, the external loads at the frame's time and
//! the enabled passive forces applied, then [`inverse_dynamics`]. Owns its
//! workspaces, so a step allocates nothing.

use msk_model::model::Model;

use super::{add_passive_forces, inverse_dynamics, AppliedForces, DynamicsData};
use crate::kinematics::{self, Data};
use crate::loads::LoadSet;

/// Workspaces of [`InverseDynamicsStep::solve`], made once per model and
/// thread; after a step they hold that frame's kinematics, applied forces
/// and joint forces.
#[derive(Debug, Clone)]
pub struct InverseDynamicsStep {
    /// Kinematics of the last frame (at accelerations).
    pub kin: Data,
    /// Dynamics workspace (joint forces of the last frame).
    pub dynamics: DynamicsData,
    /// Forces applied in the last frame (loads, then passive elements).
    pub applied: AppliedForces,
}

impl InverseDynamicsStep {
    /// Workspaces for `model`.
    pub fn new(model: &Model) -> Self {
        let kin = Data::new(model);
        let dynamics = DynamicsData::new(model, &kin);
        Self {
            dynamics,
            applied: AppliedForces::new(model),
            kin,
        }
    }

    /// Generalized forces at time `t` (for `loads`) and state
    /// `[q, qdot, qddot]` into `tau` (model coordinate order), with the
    /// passive forces `passive[i]` marks (`i` indexes `model.forces`).
    pub fn solve(
        &mut self,
        model: &Model,
        loads: &LoadSet,
        passive: &[bool],
        t: f64,
        [q, qdot, qddot]: [&[f64]; 3],
        tau: &mut [f64],
    ) {
        kinematics::update(model, &mut self.kin, q, qdot, qddot);
        self.applied.clear();
        loads.apply(t, &self.kin, &mut self.applied);
        add_passive_forces(model, &self.kin, passive, &mut self.applied);
        inverse_dynamics(model, &self.kin, &mut self.dynamics, &self.applied, tau);
    }
}

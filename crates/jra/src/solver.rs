//! The per-frame joint reaction solver.

use msk_mechanics::dense::{cholesky, cholesky_solve};
use msk_mechanics::dynamics::{
    add_passive_forces, inverse_dynamics, mass_matrix, treatment, AppliedForces, DynamicsData,
    PassiveForceSupport,
};
use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::loads::LoadSet;
use msk_model::model::JointIndex;
use msk_model::Model;
use msk_muscle::path::PathWorkspace;
use nalgebra::Vector3;

use crate::actuators::ActuatorSet;
use crate::constrained::Constraints;
use crate::selection::{ExpressFrame, ReactionKey};
use crate::JraError;

/// Where the accelerations come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Accelerations {
    /// The coordinates' spline second derivatives (inverse dynamics): the
    /// reactions then carry whatever the applied forces do not explain.
    #[default]
    Kinematics,
    /// OpenSim's choice: the accelerations the applied forces produce,
    /// `M(q) qddot = tau_applied - C(q, qdot) + G(q)`, with the model's
    /// constraints, locked and prescribed coordinates enforced
    /// ([`crate::constrained`]) and their forces in the reactions.
    ForwardDynamics,
}

/// Which generalized-force share an inverse dynamics pass fills.
#[derive(Debug, Clone, Copy)]
enum Share {
    Required,
    Reserve,
    Unbalanced,
}

/// A reaction as reported: force, moment about the point, and the point of
/// application, all expressed in the key's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reaction {
    /// Force (N).
    pub force: Vector3<f64>,
    /// Moment about the point (N m).
    pub moment: Vector3<f64>,
    /// The joint frame origin on the body, as a station of the frame (m).
    pub point: Vector3<f64>,
}

/// The per-frame solver of one model: workspaces sized once, nothing
/// allocated per frame (beyond the first evaluation of the longest path).
#[derive(Debug, Clone)]
pub struct JointReaction<'m> {
    model: &'m Model,
    /// Kinematics (at accelerations after [`JointReaction::solve`]).
    pub kin: Data,
    /// Dynamics; `joint_force` holds the reactions on the children.
    pub dynamics: DynamicsData,
    /// Forces applied in the last solve (actuators, loads, passive
    /// elements), gravity excluded.
    pub applied: AppliedForces,
    actuators: ActuatorSet,
    path_ws: PathWorkspace,
    passive: Vec<bool>,
    loads: LoadSet,
    mode: Accelerations,
    constraints: Option<Constraints>,
    /// The positions solved (coupled coordinates assembled under forward
    /// dynamics).
    q: Vec<f64>,
    tau: Vec<f64>,
    mass: Vec<f64>,
    qddot: Vec<f64>,
    /// Per coordinate, at the kinematic accelerations: what the motion
    /// needs beyond gravity, passive forces and external loads.
    required: Vec<f64>,
    /// Per coordinate: what the non-muscle actuators (reserves, residuals)
    /// supply.
    reserve: Vec<f64>,
    /// Per coordinate: what no applied force supplies (`required` minus
    /// every actuator's share).
    unbalanced: Vec<f64>,
}

impl<'m> JointReaction<'m> {
    /// A solver for `model` with its `actuators` and external `loads`;
    /// notes about forces that are not computed go to `warnings`.
    pub fn new(
        model: &'m Model,
        actuators: ActuatorSet,
        loads: LoadSet,
        mode: Accelerations,
        warnings: &mut Vec<String>,
    ) -> Self {
        let passive: Vec<bool> = model.forces.iter().map(|f| f.applies_force).collect();
        for f in model.forces.iter().filter(|f| f.applies_force) {
            if let PassiveForceSupport::Unsupported(why) = treatment(f) {
                if !f.kind.is_actuator() {
                    warnings.push(format!(
                        "force {:?} ({}): {why}; it is taken as zero",
                        f.name, f.class
                    ));
                }
            }
        }
        let constraints = match mode {
            Accelerations::Kinematics => None,
            Accelerations::ForwardDynamics => Constraints::new(model).unwrap_or_else(|e| {
                warnings.push(format!("forward dynamics without the constraints: {e}"));
                None
            }),
        };
        let kin = Data::new(model);
        let n = model.coordinates.len();
        Self {
            constraints,
            model,
            dynamics: DynamicsData::new(model, &kin),
            applied: AppliedForces::new(model),
            path_ws: PathWorkspace::new(model),
            kin,
            actuators,
            passive,
            loads,
            mode,
            q: vec![0.0; n],
            tau: vec![0.0; n],
            mass: vec![0.0; n * n],
            qddot: vec![0.0; n],
            required: vec![0.0; n],
            reserve: vec![0.0; n],
            unbalanced: vec![0.0; n],
        }
    }

    /// The model.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// The actuators.
    pub fn actuators(&self) -> &ActuatorSet {
        &self.actuators
    }

    /// The accelerations used by the last solve.
    pub fn accelerations(&self) -> &[f64] {
        &self.qddot
    }

    /// Per coordinate, at the kinematic accelerations of the last solve:
    /// the generalized force the motion needs beyond gravity, the passive
    /// forces and the external loads (inverse dynamics, `M qddot + C - G -
    /// f_passive - f_external`).
    pub fn required(&self) -> &[f64] {
        &self.required
    }

    /// Per coordinate: the generalized force the non-muscle actuators
    /// (reserve and residual actuators) applied in the last solve.
    pub fn reserve(&self) -> &[f64] {
        &self.reserve
    }

    /// Per coordinate, at the kinematic accelerations: what the applied
    /// forces leave unbalanced (`required` minus every actuator's
    /// generalized force; zero when the forces produce the motion).
    pub fn unbalanced(&self) -> &[f64] {
        &self.unbalanced
    }

    /// Solve one frame at time `t`: `q`, `qdot`, the kinematic `qddot` and
    /// one actuation per actuator (`None`: actuators apply nothing). The
    /// reactions are at the kinematic accelerations or at those of forward
    /// dynamics (the mode); [`JointReaction::unbalanced`] is always at the
    /// kinematic ones.
    pub fn solve(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        qddot: &[f64],
        actuation: Option<&[f64]>,
    ) -> Result<(), JraError> {
        let model = self.model;
        self.q.copy_from_slice(q);
        if let Some(c) = &self.constraints {
            c.assemble_positions(&mut self.q);
        }
        kinematics::update_positions(model, &mut self.kin, &self.q);
        kinematics::update_velocities(model, &mut self.kin, qdot);
        kinematics::update_accelerations(model, &mut self.kin, qddot);
        self.applied.clear();
        add_passive_forces(model, &self.kin, &self.passive, &mut self.applied);
        self.loads.apply(t, &self.kin, &mut self.applied);
        // Inverse dynamics is affine in the applied forces: adding the
        // actuators in two groups separates the reserves' share.
        self.inverse_dynamics_into(Share::Required);
        if let Some(values) = actuation {
            self.apply_actuators(values, false);
            self.inverse_dynamics_into(Share::Reserve);
            self.apply_actuators(values, true);
        } else {
            self.reserve.fill(0.0);
        }
        self.inverse_dynamics_into(Share::Unbalanced);
        match self.mode {
            Accelerations::Kinematics => self.qddot.copy_from_slice(qddot),
            Accelerations::ForwardDynamics => {
                self.forward_dynamics(t)?;
                kinematics::update_accelerations(model, &mut self.kin, &self.qddot);
                inverse_dynamics(
                    model,
                    &self.kin,
                    &mut self.dynamics,
                    &self.applied,
                    &mut self.tau,
                );
            }
        }
        Ok(())
    }

    /// Add the forces of the muscles (`muscles`) or of the other actuators.
    fn apply_actuators(&mut self, values: &[f64], muscles: bool) {
        for (a, &v) in values.iter().enumerate() {
            if self.actuators.is_muscle(self.model, a) == muscles {
                self.actuators.apply(
                    self.model,
                    &self.kin,
                    a,
                    v,
                    &mut self.path_ws,
                    &mut self.applied,
                );
            }
        }
    }

    /// Inverse dynamics under the forces applied so far, into one share.
    fn inverse_dynamics_into(&mut self, share: Share) {
        inverse_dynamics(
            self.model,
            &self.kin,
            &mut self.dynamics,
            &self.applied,
            &mut self.tau,
        );
        match share {
            Share::Required => self.required.copy_from_slice(&self.tau),
            Share::Reserve => {
                for ((r, q), t) in self.reserve.iter_mut().zip(&self.required).zip(&self.tau) {
                    *r = q - t;
                }
            }
            Share::Unbalanced => self.unbalanced.copy_from_slice(&self.tau),
        }
    }

    /// `qddot = M^-1 (-tau(qddot = 0))`, by an in-place Cholesky factor,
    /// then corrected for the constraints (whose forces join `applied`).
    fn forward_dynamics(&mut self, t: f64) -> Result<(), JraError> {
        let model = self.model;
        let n = model.coordinates.len();
        self.qddot.fill(0.0);
        kinematics::update_accelerations(model, &mut self.kin, &self.qddot);
        inverse_dynamics(
            model,
            &self.kin,
            &mut self.dynamics,
            &self.applied,
            &mut self.tau,
        );
        mass_matrix(model, &self.kin, &mut self.dynamics, &mut self.mass);
        // The mass matrix is symmetric, so its storage order does not matter.
        if !cholesky(&mut self.mass, n) {
            return Err(JraError::Computation(format!(
                "forward dynamics at t = {t}: the mass matrix of {} coordinates is not \
                 positive definite",
                n
            )));
        }
        for (xi, ti) in self.qddot.iter_mut().zip(&self.tau) {
            *xi = -ti;
        }
        cholesky_solve(&self.mass, n, &mut self.qddot);
        if let Some(c) = self.constraints.as_mut() {
            // `kin` is still at qddot = 0: its accelerations are the
            // velocity-product terms the constraint rows need.
            c.correct(
                model,
                &self.kin,
                t,
                &self.mass,
                &mut self.qddot,
                &mut self.applied,
            )?;
        }
        Ok(())
    }

    /// The reaction on the child of joint `j`: `(moment about M, force)`
    /// in ground, M = the child frame origin.
    pub fn on_child(&self, j: JointIndex) -> (Vector3<f64>, Vector3<f64>) {
        let w = &self.dynamics.joint_force[j];
        (
            Vector3::new(w[0], w[1], w[2]),
            Vector3::new(w[3], w[4], w[5]),
        )
    }

    /// The reaction on the parent of joint `j`: `(moment about F, force)`
    /// in ground, F = the parent frame origin.
    pub fn on_parent(&self, j: JointIndex) -> (Vector3<f64>, Vector3<f64>) {
        let (m, f) = self.on_child(j);
        let shift = self.kin.joint_origin[j] - self.kin.x_gf[j].translation.vector;
        (-m - shift.cross(&f), -f)
    }

    /// The reaction `key` asks for, after [`JointReaction::solve`].
    pub fn reaction(&self, key: &ReactionKey) -> Reaction {
        let j = key.joint;
        let (moment, force, point) = if key.on_child {
            let (m, f) = self.on_child(j);
            (m, f, self.kin.joint_origin[j])
        } else {
            let (m, f) = self.on_parent(j);
            (m, f, self.kin.x_gf[j].translation.vector)
        };
        let frame: &ExpressFrame = &key.frame;
        Reaction {
            force: frame.express(&self.kin, &force),
            moment: frame.express(&self.kin, &moment),
            point: frame.station(&self.kin, &point),
        }
    }
}

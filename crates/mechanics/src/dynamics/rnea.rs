//! Recursive Newton-Euler inverse dynamics in O(bodies).
//!
//! The forward pass is [`crate::kinematics::update`]: it leaves each body's
//! angular velocity and acceleration and its origin's acceleration in
//! ground, including the joints' `d2f/dq2 qdot^2` and axis-rotation terms.
//! The backward pass here forms each body's net spatial force
//!
//! ```text
//! f_b = m_b a_c - m_b g - F_applied
//! n_b = I_c alpha + omega x I_c omega + c x m_b (a_c - g) - N_applied   (about O)
//! ```
//!
//! accumulates it from the leaves to the root, and projects the force a
//! joint transmits on its motion subspace: `tau_k = S_k^T f_joint`, then
//! subtracts the applied generalized (mobility) forces. This is Simbody's
//! `calcResidualForceIgnoringConstraints`, which OpenSim's ID tool calls.

use nalgebra::{Point3, Vector3, Vector6};

use super::{AppliedForces, DynamicsData};
use crate::kinematics::{Data, Stage};
use msk_model::model::Model;

fn spatial(moment: Vector3<f64>, force: Vector3<f64>) -> Vector6<f64> {
    Vector6::new(moment.x, moment.y, moment.z, force.x, force.y, force.z)
}

/// Generalized forces `tau` (one per coordinate, N m or N) that produce the
/// accelerations in `kin` under gravity and `applied`:
/// `tau = M(q) qddot + C(q, qdot) - G(q) - f_applied`.
///
/// `kin` must be at [`Stage::Accelerations`]. Also fills
/// [`DynamicsData::joint_force`]. Allocates nothing.
pub fn inverse_dynamics(
    model: &Model,
    kin: &Data,
    dynamics: &mut DynamicsData,
    applied: &AppliedForces,
    tau: &mut [f64],
) {
    kin.require(Stage::Accelerations, "inverse_dynamics");
    let n = model.coordinates.len();
    assert_eq!(tau.len(), n, "inverse_dynamics: tau must hold {n} values");
    let g = model.gravity;
    dynamics.subtree_force[0] = Vector6::zeros();
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        let pose = &kin.body_pose[b];
        let r = pose.rotation;
        let c = (pose * Point3::from(body.mass_center)).coords;
        let omega = kin.body_angular_velocity[b];
        let alpha = kin.body_angular_acceleration[b];
        let rc = r * body.mass_center;
        let a_c =
            kin.body_linear_acceleration[b] + alpha.cross(&rc) + omega.cross(&omega.cross(&rc));
        let inertia = r * body.inertia_matrix() * r.transpose();
        let force = body.mass * (a_c - g);
        let moment = inertia * alpha + omega.cross(&(inertia * omega)) + c.cross(&force);
        dynamics.subtree_force[b] = spatial(moment, force) - applied.body[b];
    }
    tau.fill(0.0);
    for &j in model.tree_order.iter().rev() {
        let joint = &model.joints[j];
        let (parent, child) = (joint.parent_frame.body, joint.child_frame.body);
        let w = dynamics.subtree_force[child];
        dynamics.subtree_force[parent] += w;
        let force = Vector3::new(w[3], w[4], w[5]);
        let o = kin.joint_origin[j];
        let moment = Vector3::new(w[0], w[1], w[2]) - o.cross(&force);
        dynamics.joint_force[j] = spatial(moment, force);
        for c in kin.joint_columns[j].clone() {
            let k = kin.column_coordinate[c];
            tau[k] += kin.column_angular[c].dot(&moment) + kin.column_linear[c].dot(&force);
        }
    }
    for (t, f) in tau.iter_mut().zip(&applied.mobility) {
        *t -= f;
    }
}

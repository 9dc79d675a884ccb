//! The joint-space mass matrix by composite rigid bodies.
//!
//! Each body's spatial inertia about the ground origin, in ground,
//!
//! ```text
//! I_O = [ I_c - m [c]x [c]x   m [c]x ]
//!       [ -m [c]x              m 1   ]
//! ```
//!
//! (momentum `[L_O; p] = I_O [omega; v_O]`), is summed over each subtree in
//! one backward pass; then `M_kl = S_l^T I_subtree(j) S_k` for every column
//! `k` of joint `j` and every column `l` of `j` or a joint inboard of it.
//! An independent route from [`super::inverse_dynamics`]: no accelerations,
//! no backward force recursion.

use nalgebra::{Matrix3, Matrix6, Point3, Vector3, Vector6};

use super::DynamicsData;
use crate::kinematics::{Data, Stage};
use msk_model::model::Model;

fn cross_matrix(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `M(q)`, n x n (n coordinates), written column-major into `out`
/// (`out[k * n + l]` = `out[l * n + k]`). `kin` must be at
/// [`Stage::Positions`]. Allocates nothing.
pub fn mass_matrix(model: &Model, kin: &Data, dynamics: &mut DynamicsData, out: &mut [f64]) {
    kin.require(Stage::Positions, "mass_matrix");
    let n = model.coordinates.len();
    assert_eq!(out.len(), n * n, "mass_matrix: out must hold {n} x {n}");
    for (b, body) in model.bodies.iter().enumerate() {
        let pose = &kin.body_pose[b];
        let r = pose.rotation;
        let c = (pose * Point3::from(body.mass_center)).coords;
        let cx = cross_matrix(&c);
        let m = body.mass;
        let ic = r * body.inertia_matrix() * r.transpose();
        let mut i = Matrix6::zeros();
        i.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(ic - m * cx * cx));
        i.fixed_view_mut::<3, 3>(0, 3).copy_from(&(m * cx));
        i.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-m * cx));
        i.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(m * Matrix3::identity()));
        dynamics.composite[b] = i;
    }
    for &j in model.tree_order.iter().rev() {
        let joint = &model.joints[j];
        let child = dynamics.composite[joint.child_frame.body];
        dynamics.composite[joint.parent_frame.body] += child;
    }
    for (j, range) in kin.joint_columns.iter().enumerate() {
        let o = kin.joint_origin[j];
        for c in range.clone() {
            let w = kin.column_angular[c];
            let v = kin.column_linear[c] - w.cross(&o);
            dynamics.column_motion[c] = Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z);
        }
    }
    out.fill(0.0);
    for (j, joint) in model.joints.iter().enumerate() {
        let inertia = &dynamics.composite[joint.child_frame.body];
        for c in kin.joint_columns[j].clone() {
            let k = kin.column_coordinate[c];
            let s = dynamics.column_motion[c];
            // Momentum [L_O; p] of the subtree moving with column c alone.
            let h = inertia * s;
            let mut i = j;
            loop {
                for d in kin.joint_columns[i].clone() {
                    let l = kin.column_coordinate[d];
                    let m = dynamics.column_motion[d].dot(&h);
                    out[l * n + k] += m;
                    if i != j {
                        out[k * n + l] += m;
                    }
                }
                match model.bodies[model.joints[i].parent_frame.body].joint {
                    Some(p) => i = p,
                    None => break,
                }
            }
        }
    }
}

//! Forward kinematics: poses, velocities and accelerations of every body.
//!
//! One pass over `model.tree_order` per stage (parents before children).
//! Joint formulas are those of Simbody's `MobilizedBody::FunctionBased`
//! (`Simbody/src/MobilizedBodyImpl.h`, `FunctionBasedImpl`):
//!
//! ```text
//! s_i   = f_i(q)                          (angle or distance of axis i)
//! R_FM  = R(a0, s0) R(a1, s1) R(a2, s2)   (each axis rotated by the ones before)
//! p_FM  = s3 t0 + s4 t1 + s5 t2           (in F, not rotated)
//! W     = [a0, R(a0,s0) a1, R(a0,s0) R(a1,s1) a2]
//! w_FM  = sum_i W_i s_i'       v_FM = sum_i t_i s_{3+i}'
//! ```
//!
//! The acceleration bias is exact: `W_1' = (W_0 s0') x W_1` and
//! `W_2' = (W_0 s0' + W_1 s1') x W_2`. Simbody's `buildHdot` approximates
//! `s0'` by the part of the angular velocity due to the joint's *first*
//! mobility only (and `s0' + s1'` by the first two), which is the same
//! whenever coordinate k drives only rotation axes k and later — true of
//! Pin, Universal, Gimbal, Ball and most CustomJoints — and differs for a
//! coordinate that drives an earlier rotation axis than a lower-numbered one.

use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Unit, Vector3, Vector6};

use super::data::{Data, Stage};
use msk_model::model::Model;

fn angular(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

fn linear(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[3], v[4], v[5])
}

fn motion(angular: Vector3<f64>, linear: Vector3<f64>) -> Vector6<f64> {
    Vector6::new(
        angular.x, angular.y, angular.z, linear.x, linear.y, linear.z,
    )
}

/// Rotation by `angle` about the unit `axis`; most joints leave some
/// rotation axes at a constant zero, which needs no trigonometry.
fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> Rotation3<f64> {
    if angle == 0.0 {
        Rotation3::identity()
    } else {
        Rotation3::from_axis_angle(&Unit::new_unchecked(*axis), angle)
    }
}

fn check_len(what: &str, len: usize, model: &Model) {
    assert_eq!(
        len,
        model.coordinates.len(),
        "kinematics: {what} has {len} values but the model has {} coordinates",
        model.coordinates.len()
    );
}

/// Poses of every joint frame and body, and the Jacobian columns, for
/// coordinates `q` (one per model coordinate, in radians or metres).
pub fn update_positions(model: &Model, data: &mut Data, q: &[f64]) {
    check_len("q", q.len(), model);
    data.q.copy_from_slice(q);
    for &j in &model.tree_order {
        let joint = &model.joints[j];
        let axes = data.unit_axes[j];
        let mut eval = [[0.0; 3]; 6];
        for (i, axis) in joint.axes.iter().enumerate() {
            // A function of no coordinate is a constant; Simbody calls it
            // with an empty argument, which our constant ignores.
            let x = axis.coordinates.first().map_or(0.0, |&c| q[c]);
            eval[i] = axis.function.eval(x);
        }
        data.axis_eval[j] = eval;

        let r0 = axis_rotation(&axes[0], eval[0][0]);
        let r1 = axis_rotation(&axes[1], eval[1][0]);
        let r2 = axis_rotation(&axes[2], eval[2][0]);
        let r01 = r0 * r1;
        let w = [axes[0], r0 * axes[1], r01 * axes[2]];
        data.axis_w[j] = w;
        let p_fm = axes[3] * eval[3][0] + axes[4] * eval[4][0] + axes[5] * eval[5][0];
        let x_fm = IsometryMatrix3::from_parts(Translation3::from(p_fm), r01 * r2);
        data.x_fm[j] = x_fm;

        let columns = data.joint_columns[j].clone();
        for c in columns.clone() {
            data.motion_subspace[c] = Vector6::zeros();
        }
        for (i, column) in data.axis_column[j].iter().enumerate() {
            if let Some(c) = *column {
                let d1 = eval[i][1];
                let s = &mut data.motion_subspace[c];
                let contribution = if i < 3 {
                    motion(w[i] * d1, Vector3::zeros())
                } else {
                    motion(Vector3::zeros(), axes[i] * d1)
                };
                *s += contribution;
            }
        }

        let parent = joint.parent_frame.body;
        let child = joint.child_frame.body;
        let x_gf = data.body_pose[parent] * data.x_pf[j];
        let x_gm = x_gf * x_fm;
        data.x_gf[j] = x_gf;
        data.body_pose[child] = x_gm * data.x_mb[j];
        data.joint_origin[j] = x_gm.translation.vector;
        let r_gf = x_gf.rotation;
        for c in columns {
            let s = data.motion_subspace[c];
            data.column_angular[c] = r_gf * angular(&s);
            data.column_linear[c] = r_gf * linear(&s);
        }
    }
    data.stage = Stage::Positions;
}

/// Velocities of every body for coordinate rates `qdot`, after
/// [`update_positions`]. Also computes the joints' acceleration bias.
pub fn update_velocities(model: &Model, data: &mut Data, qdot: &[f64]) {
    check_len("qdot", qdot.len(), model);
    data.require(Stage::Positions, "update_velocities");
    data.qdot.copy_from_slice(qdot);
    for &j in &model.tree_order {
        let joint = &model.joints[j];
        let mut v = Vector6::zeros();
        for c in data.joint_columns[j].clone() {
            v += data.motion_subspace[c] * qdot[data.column_coordinate[c]];
        }
        data.v_fm[j] = v;

        // Axis rates s_i' and the bias s_i'' at zero qddot (d2f/dq2 qdot^2).
        let eval = &data.axis_eval[j];
        let mut rate = [0.0; 6];
        let mut bias = [0.0; 6];
        for (i, column) in data.axis_column[j].iter().enumerate() {
            if let Some(c) = *column {
                let qd = qdot[data.column_coordinate[c]];
                rate[i] = eval[i][1] * qd;
                bias[i] = eval[i][2] * qd * qd;
            }
        }
        let w = &data.axis_w[j];
        let axes = &data.unit_axes[j];
        let w0 = w[0] * rate[0];
        let w01 = w0 + w[1] * rate[1];
        let alpha = w[0] * bias[0]
            + w[1] * bias[1]
            + w[2] * bias[2]
            + w0.cross(&w[1]) * rate[1]
            + w01.cross(&w[2]) * rate[2];
        let acc = axes[3] * bias[3] + axes[4] * bias[4] + axes[5] * bias[5];
        data.a_fm_bias[j] = motion(alpha, acc);

        let parent = joint.parent_frame.body;
        let child = joint.child_frame.body;
        let omega_p = data.body_angular_velocity[parent];
        let v_p = data.body_linear_velocity[parent];
        let o_p = data.body_pose[parent].translation.vector;
        let x_gf = &data.x_gf[j];
        let o_f = x_gf.translation.vector;
        let o_m = data.joint_origin[j];
        let o_b = data.body_pose[child].translation.vector;
        let v_f = v_p + omega_p.cross(&(o_f - o_p));
        let v_m = v_f + omega_p.cross(&(o_m - o_f)) + x_gf.rotation * linear(&v);
        let omega_b = omega_p + x_gf.rotation * angular(&v);
        data.body_angular_velocity[child] = omega_b;
        data.body_linear_velocity[child] = v_m + omega_b.cross(&(o_b - o_m));
    }
    data.stage = Stage::Velocities;
}

/// Accelerations of every body for coordinate accelerations `qddot`, after
/// [`update_velocities`].
pub fn update_accelerations(model: &Model, data: &mut Data, qddot: &[f64]) {
    check_len("qddot", qddot.len(), model);
    data.require(Stage::Velocities, "update_accelerations");
    data.qddot.copy_from_slice(qddot);
    for &j in &model.tree_order {
        let joint = &model.joints[j];
        let mut a = data.a_fm_bias[j];
        for c in data.joint_columns[j].clone() {
            a += data.motion_subspace[c] * qddot[data.column_coordinate[c]];
        }
        data.a_fm[j] = a;

        let parent = joint.parent_frame.body;
        let child = joint.child_frame.body;
        let omega_p = data.body_angular_velocity[parent];
        let alpha_p = data.body_angular_acceleration[parent];
        let a_p = data.body_linear_acceleration[parent];
        let o_p = data.body_pose[parent].translation.vector;
        let x_gf = &data.x_gf[j];
        let r_gf = x_gf.rotation;
        let o_f = x_gf.translation.vector;
        let o_m = data.joint_origin[j];
        let o_b = data.body_pose[child].translation.vector;
        let v = &data.v_fm[j];

        let r_pf = o_f - o_p;
        let a_f = a_p + alpha_p.cross(&r_pf) + omega_p.cross(&omega_p.cross(&r_pf));
        // p_FM seen from ground: r = R_GF p_FM, rotating with the parent.
        let r_fm = o_m - o_f;
        let v_rel = r_gf * linear(v);
        let a_m = a_f
            + alpha_p.cross(&r_fm)
            + omega_p.cross(&omega_p.cross(&r_fm))
            + 2.0 * omega_p.cross(&v_rel)
            + r_gf * linear(&a);
        let omega_b = data.body_angular_velocity[child];
        let alpha_b = alpha_p + omega_p.cross(&(r_gf * angular(v))) + r_gf * angular(&a);
        let r_mb = o_b - o_m;
        data.body_angular_acceleration[child] = alpha_b;
        data.body_linear_acceleration[child] =
            a_m + alpha_b.cross(&r_mb) + omega_b.cross(&omega_b.cross(&r_mb));
    }
    data.stage = Stage::Accelerations;
}

/// All three stages in order.
pub fn update(model: &Model, data: &mut Data, q: &[f64], qdot: &[f64], qddot: &[f64]) {
    update_positions(model, data, q);
    update_velocities(model, data, qdot);
    update_accelerations(model, data, qddot);
}

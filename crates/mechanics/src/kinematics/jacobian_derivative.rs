//! Derivatives of the frame Jacobian with respect to the coordinates,
//! contracted with a row weight: the second derivatives a Lagrangian
//! Hessian needs (`sum_r nu_r d2c_r/dq2` for constraints built from frame
//! Jacobians), from one pass over the body's path to ground.
//!
//! Column `c` of [`frame_jacobian`](super::frame_jacobian) (joint `j`,
//! coordinate `k`) is `(w_c, v_c(p))` with `w_c = R_GF S_w` and `v_c(p) =
//! R_GF S_v + w_c x (p - o_j)` (`S` the motion-subspace column in F, `o_j`
//! the origin of M). Moving coordinate `l` through column `c'` (joint `j'`,
//! `(w', v'(p))` its Jacobian column) changes it by:
//!
//! - `j'` inboard of `j`: the whole column turns with the subtree,
//!   `(w' x w_c, w' x v_c(p))` (the Jacobi identity folds the turn of
//!   `p - o_j` into the second);
//! - `j'` outboard of `j` (between `j` and the body): only `p` moves,
//!   `(0, w_c x v'(p))`;
//! - `j' = j`: the joint's own axes and functions. With the rotation axes
//!   `W_i` as carried by the rotations before them (`W_1 = R(a0, s0) a1`,
//!   `W_2 = R(a0, s0) R(a1, s1) a2`), `dW_1 = (W_0 ds0) x W_1` and `dW_2 =
//!   (W_0 ds0 + W_1 ds1) x W_2`, and each axis function adds its second
//!   derivative when `l = k`; then `dw_c = R_GF dS_w` and `dv_c = R_GF dS_v
//!   + dw_c x (p - o_j) + w_c x (w' x (p - o_j))`.
//!
//! Every joint type is a SpatialTransform here, so this covers them all.
//! The angular rows are `d(w_c)/dq_l`, not the Hessian of an orientation
//! error: that is not symmetric in `k, l` (`w' x w_c` one way, 0 the
//! other), its symmetric part is the Hessian of the rotation vector where
//! the two frames coincide.

use nalgebra::{Vector3, Vector6};

use super::data::{Data, Stage};
use msk_model::model::{BodyIndex, JointIndex, Model};

/// Add `sum_r weight_r d J[r, k] / d q_l` into `out[k * n + l]` (row-major
/// `n x n`, n coordinates), where `J` is the frame Jacobian of `body` at
/// `point` (in the body's frame; rows angular velocity then velocity of
/// the point, in ground, as [`frame_jacobian`](super::frame_jacobian)).
/// Needs the positions stage; allocates nothing.
pub fn frame_jacobian_derivative(
    model: &Model,
    data: &Data,
    body: BodyIndex,
    point: &Vector3<f64>,
    weight: &Vector6<f64>,
    out: &mut [f64],
) {
    data.require(Stage::Positions, "frame_jacobian_derivative");
    let n = model.coordinates.len();
    assert_eq!(
        out.len(),
        n * n,
        "frame_jacobian_derivative: out must hold {n} x {n}"
    );
    let p = super::station_position(model, data, body, point);
    let a = weight.fixed_rows::<3>(0).into_owned();
    let b = weight.fixed_rows::<3>(3).into_owned();
    let column = |c: usize, j: JointIndex| -> (Vector3<f64>, Vector3<f64>) {
        let w = data.column_angular[c];
        (
            w,
            data.column_linear[c] + w.cross(&(p - data.joint_origin[j])),
        )
    };
    // Outer walk: the differentiated column c (joint j); inner walk: the
    // joints j' from j's child side to ground, in path order.
    let mut outer = Some(body);
    while let Some(j) = outer.and_then(|b| model.bodies[b].joint) {
        for c in data.joint_columns[j].clone() {
            let (w, v) = column(c, j);
            let k = data.column_coordinate[c];
            let row = &mut out[k * n..(k + 1) * n];
            let mut inboard = false;
            let mut inner = Some(body);
            while let Some(jj) = inner.and_then(|b| model.bodies[b].joint) {
                if jj == j {
                    joint_own(data, j, c, &p, &a, &b, row);
                    inboard = true;
                } else {
                    for cc in data.joint_columns[jj].clone() {
                        let (w2, v2) = column(cc, jj);
                        let l = data.column_coordinate[cc];
                        row[l] += if inboard {
                            a.dot(&w2.cross(&w)) + b.dot(&w2.cross(&v))
                        } else {
                            b.dot(&w.cross(&v2))
                        };
                    }
                }
                inner = Some(model.joints[jj].parent_frame.body);
            }
        }
        outer = Some(model.joints[j].parent_frame.body);
    }
}

/// The `j' = j` terms of column `c` of joint `j` into `row` (indexed by
/// coordinate), for the point `p` in ground and row weights `a`, `b`.
fn joint_own(
    data: &Data,
    j: JointIndex,
    c: usize,
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    row: &mut [f64],
) {
    let eval = &data.axis_eval[j];
    let axis_w = &data.axis_w[j];
    let axes = &data.unit_axes[j];
    let drives = &data.axis_column[j];
    let r_gf = data.x_gf[j].rotation;
    let arm = p - data.joint_origin[j];
    let w = data.column_angular[c];
    for cc in data.joint_columns[j].clone() {
        // Rates of the three rotation angles per unit of cc's coordinate.
        let ds: [f64; 3] = std::array::from_fn(|i| {
            if drives[i] == Some(cc) {
                eval[i][1]
            } else {
                0.0
            }
        });
        let dw_axis = [
            Vector3::zeros(),
            (axis_w[0] * ds[0]).cross(&axis_w[1]),
            (axis_w[0] * ds[0] + axis_w[1] * ds[1]).cross(&axis_w[2]),
        ];
        let (mut ds_w, mut ds_v) = (Vector3::zeros(), Vector3::zeros());
        for i in 0..6 {
            if drives[i] != Some(c) {
                continue;
            }
            let second = if cc == c { eval[i][2] } else { 0.0 };
            if i < 3 {
                ds_w += dw_axis[i] * eval[i][1] + axis_w[i] * second;
            } else {
                ds_v += axes[i] * second;
            }
        }
        let dw = r_gf * ds_w;
        let w2 = data.column_angular[cc];
        let dv = r_gf * ds_v + dw.cross(&arm) + w.cross(&w2.cross(&arm));
        row[data.column_coordinate[cc]] += a.dot(&dw) + b.dot(&dv);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{frame_jacobian, update_positions};
    use msk_model::function::Function;
    use msk_model_builder::{AxisSpec, ModelBuilder, Offset};

    /// A chain with a free joint, a custom joint whose axes are driven by
    /// non-linear functions (one coordinate driving two rotations and a
    /// translation), three rotations as a ball joint and a weld, checked
    /// against central differences of the frame Jacobian at a random pose.
    #[test]
    fn matches_central_differences_of_the_frame_jacobian() {
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        let inertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0];
        let mut b = ModelBuilder::new("chain");
        b.add_body("a", 1.0, Vector3::zeros(), inertia);
        b.add_free_joint(
            "free",
            "ground",
            Offset::at(Vector3::new(0.1, 0.2, -0.1)),
            "a",
            Offset::identity(),
            ["r1", "r2", "r3", "t1", "t2", "t3"],
        );
        b.add_body("b", 1.0, Vector3::zeros(), inertia);
        let poly = |c: &[f64]| Function::Polynomial(c.to_vec());
        b.add_custom_joint(
            "custom",
            "a",
            Offset::at(Vector3::new(0.0, -0.3, 0.05)),
            "b",
            Offset::new(Vector3::new(0.02, 0.1, 0.0), Vector3::new(0.1, -0.2, 0.3)),
            [
                AxisSpec::new("flex", z, poly(&[0.2, 1.0, 0.0])),
                AxisSpec::new("flex", x, poly(&[-0.4, 0.3, 0.1])),
                AxisSpec::identity("twist", y),
                AxisSpec::zero(x),
                AxisSpec::new("flex", y, poly(&[0.05, 0.02, 0.01])),
                AxisSpec::zero(z),
            ],
        );
        b.add_body("c", 1.0, Vector3::zeros(), inertia);
        b.add_custom_joint(
            "ball",
            "b",
            Offset::at(Vector3::new(0.0, -0.25, 0.0)),
            "c",
            Offset::identity(),
            [
                AxisSpec::identity("b1", x),
                AxisSpec::identity("b2", y),
                AxisSpec::identity("b3", z),
                AxisSpec::zero(x),
                AxisSpec::zero(y),
                AxisSpec::zero(z),
            ],
        );
        b.add_body("d", 1.0, Vector3::zeros(), inertia);
        b.add_weld_joint(
            "grip",
            "c",
            Offset::new(Vector3::new(0.0, -0.08, 0.02), Vector3::new(0.3, 0.1, -0.2)),
            "d",
            Offset::identity(),
        );
        let model = b.build().expect("chain builds");
        let n = model.coordinates.len();
        let q: Vec<f64> = (0..n).map(|i| 0.3 * (1.7 * i as f64 + 0.4).sin()).collect();
        let body = model.body_index("d").expect("d");
        let point = Vector3::new(0.03, -0.1, 0.07);
        let weight = Vector6::new(0.7, -1.1, 0.4, 1.3, 0.2, -0.9);
        let mut data = Data::new(&model);
        update_positions(&model, &mut data, &q);
        let mut analytic = vec![0.0; n * n];
        frame_jacobian_derivative(&model, &data, body, &point, &weight, &mut analytic);
        let contracted = |data: &mut Data, q: &[f64]| -> Vec<f64> {
            update_positions(&model, data, q);
            let mut jac = vec![0.0; 6 * n];
            frame_jacobian(&model, data, body, &point, &mut jac);
            (0..n)
                .map(|k| (0..6).map(|r| weight[r] * jac[6 * k + r]).sum())
                .collect()
        };
        let h = 1e-6;
        let (mut worst, mut largest) = (0.0f64, 0.0f64);
        for l in 0..n {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[l] += h;
            qm[l] -= h;
            let (jp, jm) = (contracted(&mut data, &qp), contracted(&mut data, &qm));
            for k in 0..n {
                let fd = (jp[k] - jm[k]) / (2.0 * h);
                worst = worst.max((fd - analytic[k * n + l]).abs());
                largest = largest.max(fd.abs());
            }
        }
        eprintln!("dJ/dq contracted: worst difference {worst:.2e} (largest entry {largest:.2e})");
        assert!(largest > 0.1);
        assert!(worst < 1e-8 * largest.max(1.0), "{worst}");
    }
}

//! Kinematics against hand-derived closed forms (double pendulums, a
//! CustomJoint knee with spline translations and a coupled rotation).

mod kinematics_support;

use kinematics_support::*;
use msk_mechanics::kinematics::{self, Data};
use nalgebra::{Matrix3, Rotation3, Vector3};

const TOL: f64 = 1e-12;

fn close(what: &str, got: Vector3<f64>, want: Vector3<f64>) {
    let err = (got - want).norm();
    assert!(
        err <= TOL * (1.0 + want.norm()),
        "{what}: got {got:?}, want {want:?} (error {err:e})"
    );
}

fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// States: (q, qdot, qddot) for two coordinates.
const STATES: [([f64; 2], [f64; 2], [f64; 2]); 4] = [
    ([0.0, 0.0], [0.0, 0.0], [0.0, 0.0]),
    ([0.3, -0.8], [1.2, 0.4], [-0.5, 2.0]),
    ([-1.1, 2.3], [-0.7, 3.1], [4.0, -1.5]),
    ([2.9, 0.05], [0.0, -2.2], [0.3, 0.0]),
];

#[test]
fn planar_double_pendulum_matches_closed_form() {
    let model = planar_pendulum();
    let mut data = Data::new(&model);
    let link2 = model.body_index("link2").unwrap();
    let tip = model.markers[0].location;
    for (q, qd, qdd) in STATES {
        kinematics::update(&model, &mut data, &q, &qd, &qdd);
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let w1 = qd[0];
        let w12 = qd[0] + qd[1];
        let a12 = qdd[0] + qdd[1];
        let p = Vector3::new(L1 * s1 + L2 * s12, -L1 * c1 - L2 * c12, 0.0);
        let v = Vector3::new(
            L1 * c1 * w1 + L2 * c12 * w12,
            L1 * s1 * w1 + L2 * s12 * w12,
            0.0,
        );
        let a = Vector3::new(
            L1 * (c1 * qdd[0] - s1 * w1 * w1) + L2 * (c12 * a12 - s12 * w12 * w12),
            L1 * (s1 * qdd[0] + c1 * w1 * w1) + L2 * (s12 * a12 + c12 * w12 * w12),
            0.0,
        );
        close(
            "tip position",
            kinematics::station_position(&model, &data, link2, &tip),
            p,
        );
        close(
            "tip velocity",
            kinematics::station_velocity(&model, &data, link2, &tip),
            v,
        );
        close(
            "tip acceleration",
            kinematics::station_acceleration(&model, &data, link2, &tip),
            a,
        );
        // Body 2 origin lies M_OFFSET below the joint along the link.
        let joint2 = Vector3::new(L1 * s1, -L1 * c1, 0.0);
        let up = Vector3::new(-s12, c12, 0.0);
        close(
            "link2 origin",
            data.body_pose[link2].translation.vector,
            joint2 - M_OFFSET * up,
        );
        close(
            "link2 angular velocity",
            data.body_angular_velocity[link2],
            Vector3::new(0.0, 0.0, w12),
        );
        close(
            "link2 angular acceleration",
            data.body_angular_acceleration[link2],
            Vector3::new(0.0, 0.0, a12),
        );
        let r = data.body_pose[link2].rotation.matrix() - rot_z(q[0] + q[1]);
        assert!(r.norm() < TOL, "link2 rotation off by {:e}", r.norm());
    }
}

#[test]
fn spatial_double_pendulum_matches_closed_form() {
    let model = spatial_pendulum();
    let mut data = Data::new(&model);
    let link2 = model.body_index("link2").unwrap();
    let tip = model.markers[0].location;
    for (q, qd, qdd) in STATES {
        kinematics::update(&model, &mut data, &q, &qd, &qdd);
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        // p = Rz(q1) (0, -A, -L2 s2), A = L1 + L2 c2.
        let big_a = L1 + L2 * c2;
        let da = -L2 * s2 * qd[1];
        let dda = -L2 * (c2 * qd[1] * qd[1] + s2 * qdd[1]);
        let z = -L2 * s2;
        let dz = -L2 * c2 * qd[1];
        let ddz = L2 * (s2 * qd[1] * qd[1] - c2 * qdd[1]);
        let p = Vector3::new(s1 * big_a, -c1 * big_a, z);
        let v = Vector3::new(
            c1 * qd[0] * big_a + s1 * da,
            s1 * qd[0] * big_a - c1 * da,
            dz,
        );
        let a = Vector3::new(
            (c1 * qdd[0] - s1 * qd[0] * qd[0]) * big_a + 2.0 * c1 * qd[0] * da + s1 * dda,
            (s1 * qdd[0] + c1 * qd[0] * qd[0]) * big_a + 2.0 * s1 * qd[0] * da - c1 * dda,
            ddz,
        );
        close(
            "tip position",
            kinematics::station_position(&model, &data, link2, &tip),
            p,
        );
        close(
            "tip velocity",
            kinematics::station_velocity(&model, &data, link2, &tip),
            v,
        );
        close(
            "tip acceleration",
            kinematics::station_acceleration(&model, &data, link2, &tip),
            a,
        );
        let omega = Vector3::new(qd[1] * c1, qd[1] * s1, qd[0]);
        let alpha = Vector3::new(
            qdd[1] * c1 - qd[1] * s1 * qd[0],
            qdd[1] * s1 + qd[1] * c1 * qd[0],
            qdd[0],
        );
        close(
            "link2 angular velocity",
            data.body_angular_velocity[link2],
            omega,
        );
        close(
            "link2 angular acceleration",
            data.body_angular_acceleration[link2],
            alpha,
        );
        let r = data.body_pose[link2].rotation.matrix() - rot_z(q[0]) * rot_x(q[1]);
        assert!(r.norm() < TOL, "link2 rotation off by {:e}", r.norm());
    }
}

#[test]
fn spline_knee_matches_closed_form() {
    let model = knee();
    let mut data = Data::new(&model);
    let tibia = model.body_index("tibia").unwrap();
    let ankle = model.markers[0].location;
    let (fx, fy) = knee_splines();
    let k = KNEE_COUPLING;
    for (theta, w, dw) in [
        (0.0, 0.0, 0.0),
        (-0.4, 1.5, -3.0),
        (-1.9, -2.5, 7.0),
        (0.1, 0.8, 0.2),
        (-1.2, 0.0, 1.0),
    ] {
        kinematics::update(&model, &mut data, &[theta], &[w], &[dw]);
        let [x, dx, ddx] = fx.eval(theta);
        let [y, dy, ddy] = fy.eval(theta);
        // Translation in F (= femur = ground axes) and its derivatives.
        let t = Vector3::new(x, y, 0.0);
        let dt = Vector3::new(dx, dy, 0.0) * w;
        let ddt = Vector3::new(ddx, ddy, 0.0) * w * w + Vector3::new(dx, dy, 0.0) * dw;
        let rz = rot_z(theta);
        let rot = rz * rot_x(k * theta);
        // omega = w z + k w Rz x; alpha = dw z + k dw Rz x + k w (w z x Rz x).
        let ez = Vector3::z();
        let ex_carried = rz * Vector3::x();
        let omega = ez * w + ex_carried * (k * w);
        let alpha = ez * dw + ex_carried * (k * dw) + (ez * w).cross(&ex_carried) * (k * w);
        let r = rot * ankle;
        let p = FEMUR_AT + t + r;
        let v = dt + omega.cross(&r);
        let a = ddt + alpha.cross(&r) + omega.cross(&omega.cross(&r));
        close(
            "ankle position",
            kinematics::station_position(&model, &data, tibia, &ankle),
            p,
        );
        close(
            "ankle velocity",
            kinematics::station_velocity(&model, &data, tibia, &ankle),
            v,
        );
        close(
            "ankle acceleration",
            kinematics::station_acceleration(&model, &data, tibia, &ankle),
            a,
        );
        close(
            "tibia angular velocity",
            data.body_angular_velocity[tibia],
            omega,
        );
        close(
            "tibia angular acceleration",
            data.body_angular_acceleration[tibia],
            alpha,
        );
        let expected = Rotation3::from_matrix_unchecked(rot);
        let err = (data.body_pose[tibia].rotation.matrix() - expected.matrix()).norm();
        assert!(err < TOL, "tibia rotation off by {err:e}");
        close(
            "X_FM translation",
            data.x_fm[model.joint_index("knee").unwrap()]
                .translation
                .vector,
            t,
        );
    }
}

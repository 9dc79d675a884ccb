//! Hand-built models and smooth motions shared by the kinematics tests.
#![allow(dead_code)]

use msk_model::model::MotionType;
use msk_model::{Function, Model};
use msk_model_builder::{AxisSpec, ModelBuilder, Offset};
use nalgebra::Vector3;

/// Link lengths of the pendulums.
pub const L1: f64 = 0.7;
/// Second link length.
pub const L2: f64 = 0.45;
/// Height of the second joint's M frame above body 2's origin.
pub const M_OFFSET: f64 = 0.3;

fn inertia(m: f64) -> [f64; 6] {
    [0.1 * m, 0.05 * m, 0.08 * m, 0.01 * m, -0.005 * m, 0.002 * m]
}

/// Planar double pendulum about ground Z. Body 1 hangs from the ground
/// origin; the second pin is at (0, -L1, 0) on body 1; body 2's origin is
/// M_OFFSET *below* the second joint (the child frame sits at +M_OFFSET y in
/// body 2), so the tip (L2 below the joint) is at (0, M_OFFSET - L2, 0) in body 2.
pub fn planar_pendulum() -> Model {
    let mut b = ModelBuilder::new("planar");
    b.add_body(
        "link1",
        2.0,
        Vector3::new(0.0, -L1 / 2.0, 0.0),
        inertia(2.0),
    );
    b.add_body(
        "link2",
        1.5,
        Vector3::new(0.01, M_OFFSET - L2 / 2.0, 0.02),
        inertia(1.5),
    );
    b.add_pin_joint(
        "j1",
        "ground",
        Offset::identity(),
        "link1",
        Offset::identity(),
        "q1",
    );
    b.add_pin_joint(
        "j2",
        "link1",
        Offset::at(Vector3::new(0.0, -L1, 0.0)),
        "link2",
        Offset::at(Vector3::new(0.0, M_OFFSET, 0.0)),
        "q2",
    );
    b.add_marker("tip", "link2", Vector3::new(0.0, M_OFFSET - L2, 0.0));
    b.build().expect("planar pendulum builds")
}

/// 3-D double pendulum: pin about ground Z, then a pin whose F and M frames
/// are turned by +90 deg about y, so it rotates about body 1's x axis.
pub fn spatial_pendulum() -> Model {
    let turn = Vector3::new(0.0, std::f64::consts::FRAC_PI_2, 0.0);
    let mut b = ModelBuilder::new("spatial");
    b.add_body(
        "link1",
        2.0,
        Vector3::new(0.0, -L1 / 2.0, 0.0),
        inertia(2.0),
    );
    b.add_body(
        "link2",
        1.5,
        Vector3::new(0.0, -L2 / 2.0, 0.03),
        inertia(1.5),
    );
    b.add_pin_joint(
        "j1",
        "ground",
        Offset::identity(),
        "link1",
        Offset::identity(),
        "q1",
    );
    b.add_pin_joint(
        "j2",
        "link1",
        Offset::new(Vector3::new(0.0, -L1, 0.0), turn),
        "link2",
        Offset::new(Vector3::zeros(), turn),
        "q2",
    );
    b.add_marker("tip", "link2", Vector3::new(0.0, -L2, 0.0));
    b.build().expect("spatial pendulum builds")
}

/// Knee translation splines (x and y of the tibia origin in F) over the knee angle.
pub fn knee_splines() -> (Function, Function) {
    let angles = vec![
        -2.0944,
        -1.74533,
        -1.39626,
        -std::f64::consts::FRAC_PI_3,
        -0.698132,
        -0.349066,
        -0.174533,
        0.197344,
        0.337395,
        0.490178,
        1.52146,
        2.0944,
    ];
    let tx = vec![
        -0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005435,
        -0.005574, -0.005435, -0.00525,
    ];
    let ty = vec![
        -0.4226, -0.4082, -0.399, -0.3976, -0.3966, -0.3971, -0.3982, -0.40004, -0.4006, -0.4012,
        -0.4102, -0.4226,
    ];
    (
        Function::simm_spline(angles.clone(), tx).expect("knee x spline"),
        Function::simm_spline(angles, ty).expect("knee y spline"),
    )
}

/// Slope of the coupled knee ab-adduction (rotation about the new x) per knee radian.
pub const KNEE_COUPLING: f64 = 0.3;

/// A femur welded to ground at FEMUR_AT, and a tibia on a CustomJoint: rotation
/// about Z by the knee angle, then about the carried X by KNEE_COUPLING * angle,
/// and a translation (x, y splines of the angle) in F.
pub fn knee() -> Model {
    let (tx, ty) = knee_splines();
    let mut b = ModelBuilder::new("knee");
    b.add_body("femur", 8.0, Vector3::new(0.0, 0.17, 0.0), inertia(8.0));
    b.add_body("tibia", 3.5, Vector3::new(0.0, -0.18, 0.0), inertia(3.5));
    b.add_weld_joint(
        "hip",
        "ground",
        Offset::at(FEMUR_AT),
        "femur",
        Offset::identity(),
    );
    b.add_custom_joint(
        "knee",
        "femur",
        Offset::identity(),
        "tibia",
        Offset::identity(),
        [
            AxisSpec::identity("knee_angle", Vector3::z()),
            AxisSpec::new(
                "knee_angle",
                Vector3::x(),
                Function::Linear {
                    slope: KNEE_COUPLING,
                    intercept: 0.0,
                },
            ),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::new("knee_angle", Vector3::x(), tx),
            AxisSpec::new("knee_angle", Vector3::y(), ty),
            AxisSpec::zero(Vector3::z()),
        ],
    );
    b.set_coordinate_range("knee_angle", [-2.0944, 0.17]);
    b.add_marker("ankle", "tibia", Vector3::new(0.01, -0.38, 0.02));
    b.build().expect("knee builds")
}

/// Where the femur is welded in ground.
pub const FEMUR_AT: Vector3<f64> = Vector3::new(0.1, 0.9, -0.05);

/// A branching 3-D tree of every joint kind: a free-floating pelvis, two
/// legs (a coupled custom hip whose second coordinate drives the *first*
/// rotation axis, a pin knee with tilted frames, a slider), and a welded
/// trunk with a ball-like gimbal neck. Nine bodies (with ground), seventeen coordinates.
pub fn tree() -> Model {
    let mut b = ModelBuilder::new("tree");
    let i = |m: f64| inertia(m);
    b.add_body("pelvis", 10.0, Vector3::new(-0.05, 0.0, 0.0), i(10.0));
    b.add_body("thigh_r", 7.0, Vector3::new(0.0, -0.2, 0.01), i(7.0));
    b.add_body("shank_r", 3.0, Vector3::new(0.0, -0.18, 0.0), i(3.0));
    b.add_body("thigh_l", 7.0, Vector3::new(0.0, -0.2, -0.01), i(7.0));
    b.add_body("foot_l", 1.0, Vector3::new(0.05, -0.02, 0.0), i(1.0));
    b.add_body("trunk", 25.0, Vector3::new(0.0, 0.3, 0.0), i(25.0));
    b.add_body("head", 5.0, Vector3::new(0.0, 0.1, 0.0), i(5.0));
    b.add_body("sled", 0.5, Vector3::new(0.02, 0.0, 0.0), i(0.5));
    b.add_free_joint(
        "ground_pelvis",
        "ground",
        Offset::new(Vector3::new(0.0, 0.05, 0.0), Vector3::new(0.1, -0.2, 0.3)),
        "pelvis",
        Offset::new(
            Vector3::new(0.01, -0.02, 0.03),
            Vector3::new(-0.2, 0.1, 0.05),
        ),
        ["tilt", "list", "rotation", "tx", "ty", "tz"],
    );
    let (tx, ty) = knee_splines();
    b.add_custom_joint(
        "hip_r",
        "pelvis",
        Offset::new(
            Vector3::new(-0.07, -0.07, 0.08),
            Vector3::new(0.0, 0.3, 0.0),
        ),
        "thigh_r",
        Offset::identity(),
        [
            // The second coordinate drives the first axis (and the first
            // coordinate the second and, coupled, the third).
            AxisSpec::new(
                "hip_add_r",
                Vector3::new(1.0, 0.2, 0.0),
                Function::Linear {
                    slope: -1.0,
                    intercept: 0.1,
                },
            ),
            AxisSpec::identity("hip_flex_r", Vector3::new(0.1, 0.0, 1.0)),
            AxisSpec::new(
                "hip_flex_r",
                Vector3::y(),
                Function::Polynomial(vec![0.2, -0.1, 0.05]),
            ),
            AxisSpec::new("hip_flex_r", Vector3::x(), tx),
            AxisSpec::new(
                "hip_add_r",
                Vector3::new(0.0, 1.0, 0.3),
                Function::Sine {
                    amplitude: 0.02,
                    omega: 2.0,
                    phase: 0.3,
                    offset: 0.0,
                },
            ),
            AxisSpec::constant(Vector3::z(), 0.01),
        ],
    );
    b.add_pin_joint(
        "knee_r",
        "thigh_r",
        Offset::new(Vector3::new(0.0, -0.4, 0.0), Vector3::new(0.2, -0.1, 0.0)),
        "shank_r",
        Offset::new(Vector3::new(0.0, 0.02, 0.0), Vector3::new(0.1, 0.0, -0.3)),
        "knee_r",
    );
    b.add_custom_joint(
        "hip_l",
        "pelvis",
        Offset::at(Vector3::new(-0.07, -0.07, -0.08)),
        "thigh_l",
        Offset::identity(),
        [
            AxisSpec::identity("hip_flex_l", Vector3::z()),
            AxisSpec::identity("hip_add_l", Vector3::x()),
            AxisSpec::identity("hip_rot_l", Vector3::y()),
            AxisSpec::new("hip_flex_l", Vector3::x(), ty),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::z()),
        ],
    );
    b.add_custom_joint(
        "ankle_l",
        "thigh_l",
        Offset::at(Vector3::new(0.0, -0.8, 0.0)),
        "foot_l",
        Offset::at(Vector3::new(-0.03, 0.04, 0.0)),
        [
            AxisSpec::identity("ankle_l", Vector3::new(-0.1, -0.17, 0.98)),
            AxisSpec::zero(Vector3::x()),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::x()),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::z()),
        ],
    );
    b.add_weld_joint(
        "back",
        "pelvis",
        Offset::new(Vector3::new(-0.1, 0.08, 0.0), Vector3::new(0.0, 0.0, -0.1)),
        "trunk",
        Offset::identity(),
    );
    b.add_custom_joint(
        "neck",
        "trunk",
        Offset::at(Vector3::new(0.0, 0.5, 0.0)),
        "head",
        Offset::identity(),
        [
            AxisSpec::identity("neck_x", Vector3::x()),
            AxisSpec::identity("neck_y", Vector3::y()),
            AxisSpec::identity("neck_z", Vector3::z()),
            AxisSpec::zero(Vector3::x()),
            AxisSpec::zero(Vector3::y()),
            AxisSpec::zero(Vector3::z()),
        ],
    );
    b.add_slider_joint(
        "rail",
        "trunk",
        Offset::new(Vector3::new(0.2, 0.1, 0.0), Vector3::new(0.0, 0.4, 0.2)),
        "sled",
        Offset::identity(),
        "slide",
    );
    b.add_marker("toe", "foot_l", Vector3::new(0.15, -0.05, 0.01));
    b.add_marker("heel_r", "shank_r", Vector3::new(-0.03, -0.42, 0.0));
    b.add_marker("nose", "head", Vector3::new(0.1, 0.1, 0.0));
    b.build().expect("tree builds")
}

/// A smooth motion: q_k(t) = mid_k + amp_k sin(w_k t + phi_k), with
/// analytic rates and accelerations. Each coordinate stays inside its range.
pub struct Motion {
    mid: Vec<f64>,
    amp: Vec<f64>,
    omega: Vec<f64>,
    phase: Vec<f64>,
}

impl Motion {
    /// Sinusoids inside each coordinate's range (40% of the half range).
    pub fn within_ranges(model: &Model) -> Self {
        let n = model.coordinates.len();
        let mut m = Self {
            mid: vec![0.0; n],
            amp: vec![0.0; n],
            omega: vec![0.0; n],
            phase: vec![0.0; n],
        };
        for (k, c) in model.coordinates.iter().enumerate() {
            // Some models write "unbounded" as +-99999: keep angles within
            // one turn and distances within a metre of the range's centre.
            let cap = match c.motion_type {
                MotionType::Translational => 1.0,
                _ => std::f64::consts::PI,
            };
            let [lo, hi] = c.range;
            let (lo, hi) = if lo.is_finite() && hi.is_finite() && hi > lo {
                (lo, hi)
            } else {
                (-cap, cap)
            };
            let centre = 0.5 * (lo + hi);
            let half = (0.5 * (hi - lo)).min(cap);
            let (lo, hi) = (centre - half, centre + half);
            let kf = k as f64;
            m.mid[k] = 0.5 * (lo + hi);
            m.amp[k] = 0.4 * (hi - lo) * 0.5;
            m.omega[k] = 0.8 + 0.15 * (k % 8) as f64;
            m.phase[k] = 0.7 * kf + 0.2;
        }
        m
    }

    /// q, qdot, qddot at time t, written into the slices.
    pub fn at(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        for k in 0..self.mid.len() {
            let (a, w, p) = (self.amp[k], self.omega[k], self.phase[k]);
            let arg = w * t + p;
            q[k] = self.mid[k] + a * arg.sin();
            qd[k] = a * w * arg.cos();
            qdd[k] = -a * w * w * arg.sin();
        }
    }
}

use msk_mechanics::kinematics::{self, Data};
use nalgebra::{Matrix3, Vector3 as V3};

/// Largest relative errors seen by [`check_finite_differences`].
#[derive(Debug, Default, Clone, Copy)]
pub struct Worst {
    /// Velocities vs central differences of positions.
    pub velocity: f64,
    /// Accelerations vs central differences.
    pub acceleration: f64,
    /// Jacobians vs central differences in q.
    pub jacobian: f64,
    /// Mass centre derivatives.
    pub mass_center: f64,
    /// Generalized gravity vs -dV/dq.
    pub gravity: f64,
}

/// Relative error with a floor of 1 on the scale (units of m, rad, s).
fn rel(got: f64, want: f64) -> f64 {
    nan_is_infinite((got - want).abs() / want.abs().max(1.0))
}

fn rel3(got: &V3<f64>, want: &V3<f64>) -> f64 {
    nan_is_infinite((got - want).norm() / want.norm().max(1.0))
}

/// `f64::max` drops NaN, so a NaN error must become infinite to fail.
fn nan_is_infinite(e: f64) -> f64 {
    if e.is_nan() {
        f64::INFINITY
    } else {
        e
    }
}

fn vee(m: &Matrix3<f64>) -> V3<f64> {
    V3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) * 0.5
}

/// Points checked on each body: origin, mass centre, and the markers.
fn points(model: &Model) -> Vec<(usize, V3<f64>)> {
    let mut p = Vec::new();
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        p.push((b, V3::zeros()));
        p.push((b, body.mass_center));
    }
    p.extend(model.markers.iter().map(|m| (m.body, m.location)));
    p
}

/// Positions of the points and body rotations at q.
fn snapshot(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    pts: &[(usize, V3<f64>)],
) -> (Vec<V3<f64>>, Vec<Matrix3<f64>>) {
    kinematics::update_positions(model, data, q);
    let p = pts
        .iter()
        .map(|(b, x)| kinematics::station_position(model, data, *b, x))
        .collect();
    let r = data
        .body_pose
        .iter()
        .map(|x| *x.rotation.matrix())
        .collect();
    (p, r)
}

/// Check velocities, accelerations, Jacobians, the mass centre and the
/// generalized gravity of `model` against central differences along the
/// motion of [`Motion::within_ranges`], at `times`; fail above `tol`.
pub fn check_finite_differences(model: &Model, times: &[f64], tol: f64) -> Worst {
    let n = model.coordinates.len();
    let motion = Motion::within_ranges(model);
    let mut data = Data::new(model);
    let pts = points(model);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut qa, mut qb) = (vec![0.0; n], vec![0.0; n]);
    let mut scratch = (vec![0.0; n], vec![0.0; n]);
    let mut worst = Worst::default();
    let h = 1e-4;
    let mut jac = vec![0.0; 3 * n];
    let mut frame = vec![0.0; 6 * n];
    let mut gravity = vec![0.0; n];
    for &t in times {
        // Positions at t - h, t + h, and velocities there for angular acceleration.
        motion.at(t - h, &mut qa, &mut scratch.0, &mut scratch.1);
        kinematics::update_positions(model, &mut data, &qa);
        kinematics::update_velocities(model, &mut data, &scratch.0);
        let omega_a = data.body_angular_velocity.clone();
        let com_a = kinematics::mass_center_position(model, &data);
        let (pa, ra) = snapshot(model, &mut data, &qa, &pts);
        motion.at(t + h, &mut qb, &mut scratch.0, &mut scratch.1);
        kinematics::update_positions(model, &mut data, &qb);
        kinematics::update_velocities(model, &mut data, &scratch.0);
        let omega_b = data.body_angular_velocity.clone();
        let com_b = kinematics::mass_center_position(model, &data);
        let (pb, rb) = snapshot(model, &mut data, &qb, &pts);
        motion.at(t, &mut q, &mut qd, &mut qdd);
        let (p0, r0) = snapshot(model, &mut data, &q, &pts);
        kinematics::update(model, &mut data, &q, &qd, &qdd);

        for (i, (b, x)) in pts.iter().enumerate() {
            let v_fd = (pb[i] - pa[i]) / (2.0 * h);
            let a_fd = (pb[i] - 2.0 * p0[i] + pa[i]) / (h * h);
            let v = kinematics::station_velocity(model, &data, *b, x);
            let a = kinematics::station_acceleration(model, &data, *b, x);
            worst.velocity = worst.velocity.max(rel3(&v, &v_fd));
            worst.acceleration = worst.acceleration.max(rel3(&a, &a_fd));
            // dp/dq times qdot is the velocity (u = qdot).
            kinematics::station_jacobian(model, &data, *b, x, &mut jac);
            let jv = (0..3).map(|r| (0..n).map(|k| jac[3 * k + r] * qd[k]).sum::<f64>());
            let jv = V3::from_iterator(jv);
            worst.jacobian = worst.jacobian.max(rel3(&jv, &v));
        }
        for b in 1..model.bodies.len() {
            let w_fd = vee(&((rb[b] - ra[b]) / (2.0 * h) * r0[b].transpose()));
            worst.velocity = worst
                .velocity
                .max(rel3(&data.body_angular_velocity[b], &w_fd));
            let al_fd = (omega_b[b] - omega_a[b]) / (2.0 * h);
            worst.acceleration = worst
                .acceleration
                .max(rel3(&data.body_angular_acceleration[b], &al_fd));
        }
        let com = kinematics::mass_center(model, &data);
        let com0 = kinematics::mass_center_position(model, &data);
        worst.mass_center = worst
            .mass_center
            .max(rel3(&com.velocity, &((com_b - com_a) / (2.0 * h))));
        worst.mass_center = worst.mass_center.max(rel3(&com.position, &com0));

        // Jacobians against differences in each coordinate.
        let hq = 1e-6;
        kinematics::generalized_gravity(model, &mut data, &mut gravity);
        let saved_jac: Vec<Vec<f64>> = pts
            .iter()
            .map(|(b, x)| {
                kinematics::station_jacobian(model, &data, *b, x, &mut jac);
                jac.clone()
            })
            .collect();
        let saved_frame: Vec<Vec<f64>> = (1..model.bodies.len())
            .map(|b| {
                kinematics::frame_jacobian(model, &data, b, &V3::zeros(), &mut frame);
                frame.clone()
            })
            .collect();
        let weight = model.total_mass() * model.gravity;
        for k in 0..n {
            qa.copy_from_slice(&q);
            qb.copy_from_slice(&q);
            qa[k] -= hq;
            qb[k] += hq;
            let (pa, ra) = snapshot(model, &mut data, &qa, &pts);
            let va = -weight.dot(&kinematics::mass_center_position(model, &data));
            let (pb, rb) = snapshot(model, &mut data, &qb, &pts);
            let vb = -weight.dot(&kinematics::mass_center_position(model, &data));
            for i in 0..pts.len() {
                let d = (pb[i] - pa[i]) / (2.0 * hq);
                let col = V3::new(
                    saved_jac[i][3 * k],
                    saved_jac[i][3 * k + 1],
                    saved_jac[i][3 * k + 2],
                );
                worst.jacobian = worst.jacobian.max(rel3(&col, &d));
            }
            for b in 1..model.bodies.len() {
                let w = vee(&((rb[b] - ra[b]) / (2.0 * hq) * r0[b].transpose()));
                let f = &saved_frame[b - 1];
                let col_w = V3::new(f[6 * k], f[6 * k + 1], f[6 * k + 2]);
                let col_v = V3::new(f[6 * k + 3], f[6 * k + 4], f[6 * k + 5]);
                worst.jacobian = worst.jacobian.max(rel3(&col_w, &w));
                // The origin is the first point listed for each body.
                let origin = 2 * (b - 1);
                let d = (pb[origin] - pa[origin]) / (2.0 * hq);
                worst.jacobian = worst.jacobian.max(rel3(&col_v, &d));
            }
            // Generalized gravity is -dV/dq with V = -M g . com.
            worst.gravity = worst.gravity.max(rel(gravity[k], -(vb - va) / (2.0 * hq)));
        }
        // Mass-centre acceleration by a second difference in time.
        motion.at(t - h, &mut qa, &mut scratch.0, &mut scratch.1);
        kinematics::update_positions(model, &mut data, &qa);
        let ca = kinematics::mass_center_position(model, &data);
        motion.at(t + h, &mut qb, &mut scratch.0, &mut scratch.1);
        kinematics::update_positions(model, &mut data, &qb);
        let cb = kinematics::mass_center_position(model, &data);
        worst.mass_center = worst
            .mass_center
            .max(rel3(&com.acceleration, &((cb - 2.0 * com0 + ca) / (h * h))));
    }
    eprintln!("{}: worst relative errors {worst:?}", model.name);
    assert!(worst.velocity < tol, "velocity error {:e}", worst.velocity);
    assert!(
        worst.acceleration < tol,
        "acceleration error {:e}",
        worst.acceleration
    );
    assert!(worst.jacobian < tol, "Jacobian error {:e}", worst.jacobian);
    assert!(
        worst.mass_center < tol,
        "mass centre error {:e}",
        worst.mass_center
    );
    assert!(worst.gravity < tol, "gravity error {:e}", worst.gravity);
    worst
}

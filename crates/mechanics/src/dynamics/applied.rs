//! Applied forces: body spatial forces and generalized (mobility) forces.
//!
//! [`AppliedForces`] collects what acts on the model besides gravity (which
//! [`super::inverse_dynamics`] adds from `model.gravity`): external loads as
//! point forces and torques on bodies, and the model's passive elements
//! through [`add_passive_forces`]:
//!
//! - `CoordinateLimitForce`: a mobility force, `CoordinateLimitForce.cpp`
//!   (`calcLimitForce`), with Simbody's quintic `Function::Step`.
//! - `BushingForce`: Simbody's `Force::LinearBushing` (the frame-2 pose in
//!   frame 1 as body-fixed X-Y-Z angles and a translation; `f = -(k q + c
//!   qdot)`; the rotational part mapped to a moment by `N^T`).
//! - `FunctionBasedBushingForce`, `ExpressionBasedBushingForce`: the same
//!   deflections and mapping (OpenSim's `TwoFrameLinker`), each component's
//!   elastic part a function or Lepton expression: `f = -(g(q) + c qdot)`.
//! - `PointToPointSpring`: `k (l - l0)` along the line between the points.
//!
//! Actuators apply nothing without controls (ID gives them none) and
//! muscles and ligaments need path geometry; [`treatment`] says which is which.

use nalgebra::{Matrix3, Point3, Vector3, Vector6};

use crate::kinematics::{body_frame_transform, Data, Stage};
use msk_model::model::{
    BodyFrame, BodyIndex, CoordIndex, CoordinateLimit, Force, ForceKind, Model, MotionType,
};
use msk_model::rotation::xyz_angles;

/// Forces applied to the model in one frame, besides gravity.
#[derive(Debug, Clone)]
pub struct AppliedForces {
    /// Per body: `[moment about the ground origin; force]`, in ground.
    pub body: Vec<Vector6<f64>>,
    /// Per coordinate: generalized force (N m or N).
    pub mobility: Vec<f64>,
}

impl AppliedForces {
    /// No forces, sized for `model`.
    pub fn new(model: &Model) -> Self {
        Self {
            body: vec![Vector6::zeros(); model.bodies.len()],
            mobility: vec![0.0; model.coordinates.len()],
        }
    }

    /// Remove every force (keeps the storage).
    pub fn clear(&mut self) {
        self.body.fill(Vector6::zeros());
        self.mobility.fill(0.0);
    }

    /// A force `force` (in ground) through the ground point `point` on `body`.
    pub fn add_force_at(&mut self, body: BodyIndex, point: &Vector3<f64>, force: &Vector3<f64>) {
        let m = point.cross(force);
        self.body[body] += Vector6::new(m.x, m.y, m.z, force.x, force.y, force.z);
    }

    /// A force (in ground) at `station` (in `body`'s frame); `kin` at positions.
    pub fn add_point_force(
        &mut self,
        kin: &Data,
        body: BodyIndex,
        station: &Vector3<f64>,
        force: &Vector3<f64>,
    ) {
        kin.require(Stage::Positions, "add_point_force");
        let p = (kin.body_pose[body] * Point3::from(*station)).coords;
        self.add_force_at(body, &p, force);
    }

    /// A pure torque (in ground) on `body`.
    pub fn add_torque(&mut self, body: BodyIndex, torque: &Vector3<f64>) {
        self.body[body] += Vector6::new(torque.x, torque.y, torque.z, 0.0, 0.0, 0.0);
    }

    /// A generalized force on coordinate `k`.
    pub fn add_mobility(&mut self, k: CoordIndex, force: f64) {
        self.mobility[k] += force;
    }
}

/// How inverse dynamics treats a force element of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PassiveForceSupport {
    /// Applied by [`add_passive_forces`].
    Applied,
    /// An actuator: applies nothing without a control signal.
    NoControl,
    /// Not computed here (the reason); a caller should exclude it or warn.
    Unsupported(&'static str),
}

/// How [`add_passive_forces`] treats `force`.
pub fn treatment(force: &Force) -> PassiveForceSupport {
    match &force.kind {
        ForceKind::CoordinateLimit(_)
        | ForceKind::Bushing(_)
        | ForceKind::NonlinearBushing(_)
        | ForceKind::PointToPointSpring { .. } => PassiveForceSupport::Applied,
        ForceKind::CoordinateActuator { .. }
        | ForceKind::PointActuator(_)
        | ForceKind::TorqueActuator(_)
        | ForceKind::PointToPointActuator(_) => PassiveForceSupport::NoControl,
        ForceKind::Muscle(_) => {
            PassiveForceSupport::Unsupported("muscle forces need a muscle state")
        }
        ForceKind::Ligament { .. } => {
            PassiveForceSupport::Unsupported("ligament forces need path lengths")
        }
        ForceKind::Other => PassiveForceSupport::Unsupported("force class not modelled"),
    }
}

/// Simbody's `stepUp`: 0 at 0, 1 at 1, quintic with zero first and second
/// derivatives at both ends.
fn step_up(x: f64) -> f64 {
    x * x * x * (10.0 + x * (6.0 * x - 15.0))
}

/// Simbody's `Function::Step(y0, y1, x0, x1)` at `x`.
fn step(y0: f64, y1: f64, x0: f64, x1: f64, x: f64) -> f64 {
    if x <= x0 {
        y0
    } else if x >= x1 {
        y1
    } else {
        y0 + (y1 - y0) * step_up((x - x0) / (x1 - x0))
    }
}

/// `CoordinateLimitForce::calcLimitForce` for coordinate value `q`, rate
/// `qdot`; `rotational` says whether the limits and stiffnesses are per degree.
pub(crate) fn coordinate_limit_force(
    limit: &CoordinateLimit,
    rotational: bool,
    q: f64,
    qdot: f64,
) -> f64 {
    let w = if rotational { 1.0f64.to_radians() } else { 1.0 };
    let (qup, qlow) = (w * limit.upper_limit, w * limit.lower_limit);
    let (kup, klow, damp) = (
        limit.upper_stiffness / w,
        limit.lower_stiffness / w,
        limit.damping / w,
    );
    let k_up = step(0.0, kup, qup, qup + w * limit.transition, q);
    let k_low = step(klow, 0.0, qlow - w * limit.transition, qlow, q);
    // OpenSim divides by the stiffness to get the transition shape; a zero
    // stiffness there gives NaN, here no damping on that side.
    let shape = |k: f64, kmax: f64| if kmax != 0.0 { k / kmax } else { 0.0 };
    let f_damp = -damp * (shape(k_up, kup) + shape(k_low, klow)) * qdot;
    -k_up * (q - qup) + k_low * (qlow - q) + f_damp
}

/// Simbody `calcNForBodyXYZInBodyFrame`: `qdot = N w_M`.
fn n_body_xyz(q: &Vector3<f64>) -> Matrix3<f64> {
    let (s1, c1) = q.y.sin_cos();
    let (s2, c2) = q.z.sin_cos();
    let (s2oc1, c2oc1) = (s2 / c1, c2 / c1);
    Matrix3::new(
        c2oc1,
        -s2oc1,
        0.0,
        s2,
        c2,
        0.0,
        -s1 * c2oc1,
        s1 * s2oc1,
        1.0,
    )
}

/// A bushing between two frames (`BushingForce`, and the function- and
/// expression-based ones): adds its body forces to `out`. `stiffness`
/// maps the deflections (X-Y-Z angles, then the translation) to the
/// elastic generalized forces `g(q)`; the bushing applies `-(g(q) + c qdot)`.
fn bushing(
    kin: &Data,
    (frame1, frame2): (&BodyFrame, &BodyFrame),
    stiffness: impl Fn(&[f64; 6]) -> [f64; 6],
    (c_rot, c_trans): (&Vector3<f64>, &Vector3<f64>),
    out: &mut AppliedForces,
) {
    let (b1, b2) = (frame1.body, frame2.body);
    let x_gf = kin.body_pose[b1] * body_frame_transform(frame1);
    let x_gm = kin.body_pose[b2] * body_frame_transform(frame2);
    let x_fm = x_gf.inverse() * x_gm;
    let r_fm = x_fm.rotation.matrix();
    let q_rot = xyz_angles(r_fm);
    let p_fm = x_fm.translation.vector;
    let (o_f, o_m) = (x_gf.translation.vector, x_gm.translation.vector);
    // Velocities of the frame origins, in ground.
    let (w1, w2) = (kin.body_angular_velocity[b1], kin.body_angular_velocity[b2]);
    let v_f =
        kin.body_linear_velocity[b1] + w1.cross(&(o_f - kin.body_pose[b1].translation.vector));
    let v_m =
        kin.body_linear_velocity[b2] + w2.cross(&(o_m - kin.body_pose[b2].translation.vector));
    let r_gf = x_gf.rotation;
    let p_fm_g = o_m - o_f;
    // Relative velocity of M in F, differentiated in F, expressed in F.
    let w_fm = r_gf.inverse() * (w2 - w1);
    let v_fm = r_gf.inverse() * (v_m - v_f - w1.cross(&p_fm_g));
    let w_fm_m = r_fm.transpose() * w_fm;
    let n = n_body_xyz(&q_rot);
    let qdot_rot = n * w_fm_m;
    let g = stiffness(&[q_rot.x, q_rot.y, q_rot.z, p_fm.x, p_fm.y, p_fm.z]);
    let f_rot = -(Vector3::new(g[0], g[1], g[2]) + c_rot.component_mul(&qdot_rot));
    let f_trans = -(Vector3::new(g[3], g[4], g[5]) + c_trans.component_mul(&v_fm));
    let m2 = x_gm.rotation * (n.transpose() * f_rot);
    let f2 = r_gf * f_trans;
    // On body 2 at M: (m2, f2); on body 1 the opposite, at the same point.
    out.add_torque(b2, &m2);
    out.add_force_at(b2, &o_m, &f2);
    out.add_torque(b1, &(-m2));
    out.add_force_at(b1, &o_m, &(-f2));
}

/// Add the forces of the model's passive elements for which `enabled[i]`
/// is true (`i` indexes `model.forces`) and [`treatment`] is
/// [`PassiveForceSupport::Applied`]. `kin` must be at velocities.
pub fn add_passive_forces(model: &Model, kin: &Data, enabled: &[bool], out: &mut AppliedForces) {
    kin.require(Stage::Velocities, "add_passive_forces");
    for (force, _) in model
        .forces
        .iter()
        .zip(enabled)
        .filter(|(f, &on)| on && f.applies_force)
    {
        match &force.kind {
            ForceKind::CoordinateLimit(limit) => {
                let k = limit.coordinate;
                let rotational = model.coordinates[k].motion_type == MotionType::Rotational;
                let f = coordinate_limit_force(limit, rotational, kin.q[k], kin.qdot[k]);
                out.add_mobility(k, f);
            }
            ForceKind::Bushing(b) => {
                let (kr, kt) = (&b.rotational_stiffness, &b.translational_stiffness);
                let linear = |q: &[f64; 6]| {
                    [
                        kr.x * q[0],
                        kr.y * q[1],
                        kr.z * q[2],
                        kt.x * q[3],
                        kt.y * q[4],
                        kt.z * q[5],
                    ]
                };
                let damping = (&b.rotational_damping, &b.translational_damping);
                bushing(kin, (&b.frame1, &b.frame2), linear, damping, out)
            }
            ForceKind::NonlinearBushing(b) => {
                let curves = |q: &[f64; 6]| std::array::from_fn(|k| b.stiffness[k].eval(k, q));
                let damping = (&b.rotational_damping, &b.translational_damping);
                bushing(kin, (&b.frame1, &b.frame2), curves, damping, out)
            }
            ForceKind::PointToPointSpring {
                body1,
                point1,
                body2,
                point2,
                stiffness,
                rest_length,
            } => {
                let p1 = (kin.body_pose[*body1] * Point3::from(*point1)).coords;
                let p2 = (kin.body_pose[*body2] * Point3::from(*point2)).coords;
                let d = p2 - p1;
                let length = d.norm();
                if length > 0.0 {
                    // Tension pulls the points together.
                    let f = d * (stiffness * (length - rest_length) / length);
                    out.add_force_at(*body1, &p1, &f);
                    out.add_force_at(*body2, &p2, &(-f));
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    #[test]
    fn body_xyz_inverts_the_rotation() {
        let q = Vector3::new(0.3, -0.4, 1.1);
        let r = Rotation3::from_axis_angle(&Vector3::x_axis(), q.x)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), q.y)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), q.z);
        assert!((xyz_angles(r.matrix()) - q).norm() < 1e-14);
    }

    #[test]
    fn n_maps_body_angular_velocity_to_angle_rates() {
        // Finite difference of the angles of R(t) = R(q) exp(w_M t).
        let q = Vector3::new(0.3, -0.4, 1.1);
        let w_m = Vector3::new(0.7, -0.2, 0.5);
        let r = |q: &Vector3<f64>| {
            Rotation3::from_axis_angle(&Vector3::x_axis(), q.x)
                * Rotation3::from_axis_angle(&Vector3::y_axis(), q.y)
                * Rotation3::from_axis_angle(&Vector3::z_axis(), q.z)
        };
        let h = 1e-6;
        let rp = r(&q) * Rotation3::new(w_m * h);
        let rm = r(&q) * Rotation3::new(-w_m * h);
        let fd = (xyz_angles(rp.matrix()) - xyz_angles(rm.matrix())) / (2.0 * h);
        assert!((n_body_xyz(&q) * w_m - fd).norm() < 1e-8);
    }

    #[test]
    fn coordinate_limit_force_is_linear_beyond_the_transition() {
        // 10 N m/deg above 30 deg with a 5 deg transition: at 40 deg,
        // -10 * (40 - 30) N m; inside the limits, no force.
        let limit =
            |upper_stiffness, upper_limit, lower_stiffness, lower_limit, damping, transition| {
                CoordinateLimit {
                    coordinate: 0,
                    upper_stiffness,
                    upper_limit,
                    lower_stiffness,
                    lower_limit,
                    damping,
                    transition,
                }
            };
        let rotational = limit(10.0, 30.0, 10.0, -30.0, 0.0, 5.0);
        let f = coordinate_limit_force(&rotational, true, 40f64.to_radians(), 0.0);
        assert!((f + 100.0).abs() < 1e-9, "{f}");
        let damped = limit(10.0, 30.0, 10.0, -30.0, 0.1, 5.0);
        assert_eq!(coordinate_limit_force(&damped, true, 0.0, 3.0), 0.0);
        let translational = limit(100.0, 0.1, 200.0, -0.1, 0.0, 0.01);
        let fl = coordinate_limit_force(&translational, false, -0.2, 0.0);
        assert!((fl - 200.0 * 0.1).abs() < 1e-12, "{fl}");
    }
}

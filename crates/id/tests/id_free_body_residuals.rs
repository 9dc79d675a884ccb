//! A free body under gravity: the residuals at its mass centre must be
//! `m (a - g)` and `dH/dt = I alpha + omega x I omega` (Newton-Euler), and
//! its translational generalized forces `m (a - g)`.

use msk_id::residuals::{free_base, Residuals};
use msk_id::tool::InverseDynamics;
use msk_mechanics::kinematics::body_mass_center;
use msk_mechanics::loads::LoadSet;
use msk_model_builder::{ModelBuilder, Offset};
use nalgebra::Vector3;

const MASS: f64 = 7.5;

fn free_body(com: Vector3<f64>) -> msk_model::Model {
    let mut b = ModelBuilder::new("free body");
    b.set_gravity(Vector3::new(0.0, -9.80665, 0.0));
    b.add_body("block", MASS, com, [0.3, 0.2, 0.25, 0.01, -0.02, 0.03]);
    b.add_free_joint(
        "free",
        "ground",
        Offset::identity(),
        "block",
        Offset::identity(),
        ["rx", "ry", "rz", "tx", "ty", "tz"],
    );
    b.build().expect("free body builds")
}

fn state(t: f64, spin: bool) -> ([f64; 6], [f64; 6], [f64; 6]) {
    let mut q = [0.0; 6];
    let mut qd = [0.0; 6];
    let mut qdd = [0.0; 6];
    for k in 0..6 {
        let (a, w, p) = (0.3 + 0.1 * k as f64, 1.0 + 0.4 * k as f64, 0.5 * k as f64);
        let s = if k < 3 && !spin { 0.0 } else { 1.0 };
        q[k] = 0.2 * k as f64 + s * a * (w * t + p).sin();
        qd[k] = s * a * w * (w * t + p).cos();
        qdd[k] = -s * a * w * w * (w * t + p).sin();
    }
    (q, qd, qdd)
}

#[test]
fn translating_free_body_needs_m_times_a_minus_g() {
    let model = free_body(Vector3::zeros());
    let base = free_base(&model).expect("free base");
    let mut warnings = Vec::new();
    let mut solver = InverseDynamics::new(&model, LoadSet::default(), &[], &mut warnings);
    let mut residuals = Residuals::new(&model, base);
    let mut tau = [0.0; 6];
    let g = model.gravity;
    for i in 0..10 {
        let t = 0.3 * i as f64;
        let (q, qd, qdd) = state(t, false);
        solver.solve(t, &q, &qd, &qdd, &mut tau);
        residuals.record(&model, &solver, t, &tau).expect("row");
        let a = Vector3::new(qdd[3], qdd[4], qdd[5]);
        let want = MASS * (a - g);
        for k in 0..3 {
            assert!(
                (tau[3 + k] - want[k]).abs() < 1e-12,
                "{t}: {tau:?} vs {want:?}"
            );
            assert!(tau[k].abs() < 1e-12, "rotational residual {tau:?}");
        }
        let row = residuals.table.row(i);
        for k in 0..3 {
            assert!((row[6 + k] - want[k]).abs() < 1e-12);
            assert!(row[9 + k].abs() < 1e-12);
        }
    }
    residuals.finish();
    assert_eq!(residuals.rms.len(), 12);
}

#[test]
fn spinning_free_body_satisfies_newton_euler_at_its_mass_centre() {
    let model = free_body(Vector3::new(0.05, -0.1, 0.02));
    let base = free_base(&model).expect("free base");
    let mut warnings = Vec::new();
    let mut solver = InverseDynamics::new(&model, LoadSet::default(), &[], &mut warnings);
    let mut residuals = Residuals::new(&model, base);
    let mut tau = [0.0; 6];
    let mut worst: f64 = 0.0;
    for i in 0..10 {
        let t = 0.3 * i as f64;
        let (q, qd, qdd) = state(t, true);
        solver.solve(t, &q, &qd, &qdd, &mut tau);
        residuals.record(&model, &solver, t, &tau).expect("row");
        let kin = &solver.step.kin;
        let a = body_mass_center(&model, kin, 1).acceleration;
        let r = kin.body_pose[1].rotation;
        let inertia = r * model.bodies[1].inertia_matrix() * r.transpose();
        let (w, alpha) = (
            kin.body_angular_velocity[1],
            kin.body_angular_acceleration[1],
        );
        let force = MASS * (a - model.gravity);
        let moment = inertia * alpha + w.cross(&(inertia * w));
        let row = residuals.table.row(i);
        for k in 0..3 {
            worst = worst.max((row[6 + k] - force[k]).abs());
            worst = worst.max((row[9 + k] - moment[k]).abs());
        }
    }
    eprintln!("free body: largest residual error at the mass centre {worst:e}");
    assert!(worst < 1e-11, "{worst:e}");
}

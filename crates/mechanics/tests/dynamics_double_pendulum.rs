//! A planar double pendulum against its Lagrangian closed form, and a
//! bushing and a coordinate limit force against their definitions.

use msk_mechanics::dynamics::{inverse_dynamics, AppliedForces, DynamicsData};
use msk_mechanics::kinematics::{self, Data};
use msk_model_builder::{ModelBuilder, Offset};
use nalgebra::Vector3;

const L1: f64 = 0.8;
const C1: f64 = 0.35;
const C2: f64 = 0.3;
const M1: f64 = 2.5;
const M2: f64 = 1.2;
const I1: f64 = 0.07;
const I2: f64 = 0.04;
const G: f64 = 9.80665;

/// Links hanging along -y from pins about z; centres of mass C1 and C2
/// below the joints; the second pin L1 below the first.
fn pendulum() -> msk_model::Model {
    let mut b = ModelBuilder::new("double pendulum");
    b.set_gravity(Vector3::new(0.0, -G, 0.0));
    // Products of inertia only produce out-of-plane reactions.
    b.add_body(
        "l1",
        M1,
        Vector3::new(0.0, -C1, 0.0),
        [0.2, 0.3, I1, 0.01, 0.02, 0.03],
    );
    b.add_body(
        "l2",
        M2,
        Vector3::new(0.0, -C2, 0.0),
        [0.1, 0.1, I2, -0.01, 0.0, 0.01],
    );
    b.add_pin_joint(
        "j1",
        "ground",
        Offset::identity(),
        "l1",
        Offset::identity(),
        "q1",
    );
    b.add_pin_joint(
        "j2",
        "l1",
        Offset::at(Vector3::new(0.0, -L1, 0.0)),
        "l2",
        Offset::identity(),
        "q2",
    );
    b.build().expect("pendulum builds")
}

fn closed_form(q: [f64; 2], qd: [f64; 2], qdd: [f64; 2]) -> [f64; 2] {
    let c2 = q[1].cos();
    let h = M2 * L1 * C2 * q[1].sin();
    let m11 = I1 + M1 * C1 * C1 + I2 + M2 * (L1 * L1 + C2 * C2 + 2.0 * L1 * C2 * c2);
    let m12 = I2 + M2 * (C2 * C2 + L1 * C2 * c2);
    let m22 = I2 + M2 * C2 * C2;
    let s12 = (q[0] + q[1]).sin();
    let g1 = (M1 * C1 + M2 * L1) * G * q[0].sin() + M2 * C2 * G * s12;
    let g2 = M2 * C2 * G * s12;
    [
        m11 * qdd[0] + m12 * qdd[1] - h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) + g1,
        m12 * qdd[0] + m22 * qdd[1] + h * qd[0] * qd[0] + g2,
    ]
}

#[test]
fn double_pendulum_matches_its_closed_form() {
    let model = pendulum();
    let mut kin = Data::new(&model);
    let mut dynamics = DynamicsData::new(&model, &kin);
    let applied = AppliedForces::new(&model);
    let mut tau = [0.0; 2];
    let mut worst: f64 = 0.0;
    for i in 0..20 {
        let t = 0.37 * i as f64;
        let q = [1.1 * (0.9 * t).sin(), 0.8 * (1.3 * t + 0.4).cos()];
        let qd = [2.0 * (0.5 * t).cos(), -1.5 * (t + 0.2).sin()];
        let qdd = [3.0 * (0.7 * t).sin(), 4.0 * (1.7 * t).cos()];
        kinematics::update(&model, &mut kin, &q, &qd, &qdd);
        inverse_dynamics(&model, &kin, &mut dynamics, &applied, &mut tau);
        let want = closed_form(q, qd, qdd);
        for k in 0..2 {
            worst = worst.max((tau[k] - want[k]).abs());
        }
    }
    eprintln!("double pendulum: largest |tau - closed form| = {worst:e} N m");
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn external_force_and_mobility_force_enter_with_the_right_sign() {
    // A force F along +x, 0.5 below the second pin of the pendulum at rest
    // (q = 0), turns it about +z with F (L1 + 0.5): holding it needs the
    // opposite; a mobility force is likewise subtracted.
    let model = pendulum();
    let mut kin = Data::new(&model);
    let mut dynamics = DynamicsData::new(&model, &kin);
    let mut applied = AppliedForces::new(&model);
    kinematics::update(&model, &mut kin, &[0.0; 2], &[0.0; 2], &[0.0; 2]);
    let f = 10.0;
    applied.add_point_force(
        &kin,
        2,
        &Vector3::new(0.0, -0.5, 0.0),
        &Vector3::new(f, 0.0, 0.0),
    );
    applied.add_mobility(1, 2.0);
    let mut tau = [0.0; 2];
    inverse_dynamics(&model, &kin, &mut dynamics, &applied, &mut tau);
    assert!((tau[0] + f * (L1 + 0.5)).abs() < 1e-12, "{tau:?}");
    assert!((tau[1] + f * 0.5 + 2.0).abs() < 1e-12, "{tau:?}");
    // The joint force on l2 balances gravity and the applied force.
    let j2 = dynamics.joint_force[1];
    assert!(
        (j2[3] + f).abs() < 1e-12 && (j2[4] - M2 * G).abs() < 1e-12,
        "{j2:?}"
    );
}

//! Forward dynamics with constraints, as Simbody enforces them for
//! OpenSim's JointReaction, on two pendulums hanging from the same pin
//! axis (coordinates q0, q1; pivot inertia `Ip`, `m g l` of gravity):
//!
//! - a coupler `q1 = 0.5 q0^2 + 2 q0`: Lagrange's equation of the one free
//!   coordinate, `Ip (1 + f'^2) q0'' + Ip f' f'' q0'^2 = -m g l (sin q0 +
//!   f' sin q1)`; pendulum 1 gets the constraint torque `Ip q1'' + m g l
//!   sin q1` through its pin (the reaction includes it, as Simbody's does)
//!   and pendulum 0 minus `f'` times it;
//! - q1 locked: it does not accelerate and its pin holds `m g l sin q1`;
//! - a weld between them and a motor on q0: both accelerate together,
//!   `2 Ip q'' = tau - 2 m g l sin q`.
//!
//! Every case leaves no generalized force unexplained at the accelerations
//! it computes (inverse dynamics of the result, constraint forces included).

use msk_jra::selection::resolve;
use msk_jra::{Accelerations, ActuatorSet, JointReaction};
use msk_mechanics::loads::LoadSet;
use msk_model::function::Function;
use msk_model::model::{BodyFrame, Constraint, Force, ForceKind, Model};
use msk_model_builder::{ModelBuilder, Offset};
use nalgebra::Vector3;

const G: f64 = 9.81;
const M: f64 = 2.0;
const L: f64 = 0.5;
const I_COM: f64 = 0.1;
const IP: f64 = I_COM + M * L * L;
const MGL: f64 = M * G * L;

fn pair() -> Model {
    let mut b = ModelBuilder::new("pair");
    b.set_gravity(Vector3::new(0.0, -G, 0.0));
    for i in 0..2 {
        let link = format!("link{i}");
        b.add_body(
            &link,
            M,
            Vector3::new(0.0, -L, 0.0),
            [0.05, 0.01, I_COM, 0.0, 0.0, 0.0],
        );
        b.add_pin_joint(
            &format!("pin{i}"),
            "ground",
            Offset::identity(),
            &link,
            Offset::identity(),
            &format!("q{i}"),
        );
    }
    b.build().expect("model")
}

fn solver(model: &Model) -> JointReaction<'_> {
    let mut w = Vec::new();
    let s = JointReaction::new(
        model,
        ActuatorSet::new(model).unwrap(),
        LoadSet::default(),
        Accelerations::ForwardDynamics,
        &mut w,
    );
    assert!(w.is_empty(), "{w:?}");
    s
}

/// The pin-axis moment of the reaction on the child of `joint`.
fn pin_moment(model: &Model, s: &JointReaction<'_>, joint: &str) -> f64 {
    let key = resolve(
        model,
        &[joint.into()],
        &["child".into()],
        &["ground".into()],
    )
    .unwrap();
    s.reaction(&key[0]).moment.z
}

#[test]
fn a_nonlinear_coupler_moves_both_pendulums_along_its_curve() {
    let mut model = pair();
    model.constraints.push(Constraint::CoordinateCoupler {
        name: "couple".into(),
        enforced: true,
        independent: vec![0],
        dependent: 1,
        function: Function::Polynomial(vec![0.5, 2.0, 0.0]),
        scale_factor: 1.0,
    });
    let mut s = solver(&model);
    let (q0, u0) = (0.3f64, 0.8f64);
    let (f, d1, d2) = (0.5 * q0 * q0 + 2.0 * q0, q0 + 2.0, 1.0);
    // Coupled positions and speeds; the accelerations given are ignored.
    s.solve(0.0, &[q0, f], &[u0, d1 * u0], &[0.0, 0.0], None)
        .unwrap();
    let a0 = (-MGL * (q0.sin() + d1 * f.sin()) - IP * d1 * d2 * u0 * u0) / (IP * (1.0 + d1 * d1));
    let a1 = d1 * a0 + d2 * u0 * u0;
    let qdd = s.accelerations();
    assert!((qdd[0] - a0).abs() < 1e-12, "{} vs {a0}", qdd[0]);
    assert!((qdd[1] - a1).abs() < 1e-12, "{} vs {a1}", qdd[1]);
    let torque1 = IP * a1 + MGL * f.sin();
    let m1 = pin_moment(&model, &s, "pin1");
    let m0 = pin_moment(&model, &s, "pin0");
    assert!((m1 - torque1).abs() < 1e-12, "pin1 {m1} vs {torque1}");
    assert!(
        (m0 + d1 * torque1).abs() < 1e-12,
        "pin0 {m0} vs {}",
        -d1 * torque1
    );
}

#[test]
fn a_locked_coordinate_does_not_accelerate_and_its_pin_holds_it() {
    let mut model = pair();
    model.coordinates[1].locked = true;
    let mut s = solver(&model);
    let (q0, q1) = (0.3f64, -0.6f64);
    s.solve(0.0, &[q0, q1], &[0.5, 0.0], &[0.0, 0.0], None)
        .unwrap();
    let qdd = s.accelerations();
    assert!((qdd[0] + MGL * q0.sin() / IP).abs() < 1e-12, "{}", qdd[0]);
    assert!(qdd[1].abs() < 1e-12, "{}", qdd[1]);
    let m1 = pin_moment(&model, &s, "pin1");
    assert!((m1 - MGL * q1.sin()).abs() < 1e-12, "{m1}");
}

#[test]
fn welded_pendulums_accelerate_together() {
    let mut model = pair();
    let frame = |b: usize| BodyFrame {
        name: format!("link{}", b - 1),
        body: b,
        translation: Vector3::zeros(),
        orientation: Vector3::zeros(),
    };
    model.constraints.push(Constraint::Weld {
        name: "weld".into(),
        enforced: true,
        frame1: frame(1),
        frame2: frame(2),
    });
    model.forces.push(Force {
        name: "motor".into(),
        class: "CoordinateActuator".into(),
        applies_force: true,
        kind: ForceKind::CoordinateActuator {
            coordinate: 0,
            optimal_force: 1.0,
            control: [-1e6, 1e6],
        },
        extra: Vec::new(),
    });
    let mut s = solver(&model);
    let (q, u, tau) = (0.4f64, -0.7f64, 3.0);
    s.solve(0.0, &[q, q], &[u, u], &[0.0, 0.0], Some(&[tau]))
        .unwrap();
    let expected = (tau - 2.0 * MGL * q.sin()) / (2.0 * IP);
    let qdd = s.accelerations();
    for a in qdd {
        assert!((a - expected).abs() < 1e-10, "{a} vs {expected}");
    }
    // Pendulum 1 is driven through the weld only: its pin carries nothing
    // about the axis, pendulum 0's carries the motor torque.
    assert!(pin_moment(&model, &s, "pin1").abs() < 1e-9);
    assert!((pin_moment(&model, &s, "pin0") - tau).abs() < 1e-9);
}

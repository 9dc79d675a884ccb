//! Newton-Euler consistency on gait2392 (the SO/JRA tutorial model, its
//! muscles and actuators, its walking trial and ground reactions): for every body and
//! frame, the reactions at its joints (on it as child and as parent), the
//! muscle and actuator forces, the external loads and gravity on it equal
//! its mass times its mass-centre acceleration, and the moments about the
//! mass centre equal `I alpha + omega x I omega`, to 1e-8 relative. Any
//! actuator forces must satisfy it; constant ones are used. Both
//! acceleration sources are checked.

mod common;

use msk_jra::selection::resolve;
use msk_jra::{Accelerations, ActuatorSet, JointReaction};
use msk_mechanics::kinematics::body_mass_center;
use msk_mechanics::loads::LoadSet;
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_test_support::reference::reference_file;
use nalgebra::Vector3;

#[test]
fn every_body_balances() {
    let started = std::time::Instant::now();
    let Some(model_path) = reference_file(
        "every_body_balances",
        "opensim-models/gait2392_so_jra/subject01_simbody_adjusted.osim",
    ) else {
        return;
    };
    let dir = model_path.parent().expect("folder");
    let model = msk_model::osim::read(&model_path).expect("model").model;
    let motion = Motion::read(
        &model,
        &dir.join("subject01_walk1_Kinematics.sto"),
        &MotionOptions::default(),
    )
    .expect("motion");
    let loads = LoadSet::read(&model, &dir.join("foot_floor_loads.xml")).expect("loads");
    let set = ActuatorSet::new(&model).expect("actuators");
    let forces = common::constant_forces(&model, &set, 0.2);
    let all = vec!["all".to_string()];
    let ground = vec!["ground".to_string()];
    let child = resolve(&model, &all, &["child".into()], &ground).expect("keys");
    let parent = resolve(&model, &all, &["parent".into()], &ground).expect("keys");
    let mut worst = (0.0f64, String::new());
    for mode in [Accelerations::Kinematics, Accelerations::ForwardDynamics] {
        let mut warnings = Vec::new();
        let mut solver =
            JointReaction::new(&model, set.clone(), loads.clone(), mode, &mut warnings);
        for f in (0..motion.len()).step_by(25) {
            let t = motion.time[f];
            solver
                .solve(
                    t,
                    motion.q(f),
                    motion.qdot(f),
                    motion.qddot(f),
                    Some(&forces),
                )
                .expect("solve");
            let kin = &solver.kin;
            for (b, body) in model.bodies.iter().enumerate().skip(1) {
                let mc = body_mass_center(&model, kin, b);
                let c = mc.position;
                let mut force = body.mass * model.gravity;
                let mut moment = Vector3::zeros();
                let mut scale = force.norm();
                let mut add = |f: Vector3<f64>, m_about_c: Vector3<f64>| {
                    force += f;
                    moment += m_about_c;
                    scale += f.norm() + m_about_c.norm();
                };
                let a = solver.applied.body[b];
                let (m_o, f_a) = (
                    Vector3::new(a[0], a[1], a[2]),
                    Vector3::new(a[3], a[4], a[5]),
                );
                add(f_a, m_o - c.cross(&f_a));
                for (keys, is_child) in [(&child, true), (&parent, false)] {
                    for key in keys.iter() {
                        let joint = &model.joints[key.joint];
                        let body_of = if is_child {
                            joint.child_frame.body
                        } else {
                            joint.parent_frame.body
                        };
                        if body_of != b {
                            continue;
                        }
                        let r = solver.reaction(key);
                        add(r.force, r.moment + (r.point - c).cross(&r.force));
                    }
                }
                let rot = kin.body_pose[b].rotation;
                let inertia = rot * body.inertia_matrix() * rot.transpose();
                let (w, alpha) = (
                    kin.body_angular_velocity[b],
                    kin.body_angular_acceleration[b],
                );
                let m_a = body.mass * mc.acceleration;
                let h_dot = inertia * alpha + w.cross(&(inertia * w));
                let scale = scale + m_a.norm() + h_dot.norm();
                let err = ((force - m_a).norm() + (moment - h_dot).norm()) / scale;
                if err > worst.0 {
                    worst = (err, format!("{mode:?} t={t} body {}", body.name));
                }
            }
        }
    }
    println!("{} s", started.elapsed().as_secs_f64());
    println!(
        "worst relative Newton-Euler residual {:.3e} ({})",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-8, "{worst:?}");
}

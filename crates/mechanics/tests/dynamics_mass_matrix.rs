//! RNEA against an independent route: `tau = M(q) qddot + b(q, qdot)` with
//! `M` from the composite-rigid-body algorithm and `b` from RNEA at zero
//! `qddot`; gravity against `kinematics::generalized_gravity`; and
//! `M` against the kinetic energy summed body by body.

mod kinematics_support;

use kinematics_support::{knee, tree, Motion};
use msk_mechanics::dynamics::{inverse_dynamics, mass_matrix, AppliedForces, DynamicsData};
use msk_mechanics::kinematics::{self, body_mass_center, Data};
use msk_model::osim;
use msk_model::Model;
use msk_test_support::reference::reference_file;

const TIMES: [f64; 3] = [0.1, 0.9, 2.3];

/// Largest absolute residuals of the three identities.
#[derive(Debug, Default)]
struct Worst {
    rnea_vs_crba: f64,
    scale: f64,
    gravity: f64,
    energy: f64,
    asymmetry: f64,
}

fn check(model: &Model) -> Worst {
    let n = model.coordinates.len();
    let motion = Motion::within_ranges(model);
    let mut kin = Data::new(model);
    let mut dynamics = DynamicsData::new(model, &kin);
    let applied = AppliedForces::new(model);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let zeros = vec![0.0; n];
    let (mut tau, mut bias, mut grav, mut g) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut m = vec![0.0; n * n];
    let mut worst = Worst::default();
    for &t in &TIMES {
        motion.at(t, &mut q, &mut qd, &mut qdd);
        kinematics::update(model, &mut kin, &q, &qd, &qdd);
        inverse_dynamics(model, &kin, &mut dynamics, &applied, &mut tau);
        kinematics::update(model, &mut kin, &q, &qd, &zeros);
        inverse_dynamics(model, &kin, &mut dynamics, &applied, &mut bias);
        mass_matrix(model, &kin, &mut dynamics, &mut m);
        for k in 0..n {
            let mq: f64 = (0..n).map(|l| m[l * n + k] * qdd[l]).sum();
            worst.rnea_vs_crba = worst.rnea_vs_crba.max((tau[k] - mq - bias[k]).abs());
            worst.scale = worst.scale.max(tau[k].abs());
            for l in 0..n {
                worst.asymmetry = worst.asymmetry.max((m[l * n + k] - m[k * n + l]).abs());
            }
        }
        // Kinetic energy: 1/2 qdot^T M qdot against the sum over bodies.
        let mut t_bodies = 0.0;
        for (b, body) in model.bodies.iter().enumerate().skip(1) {
            let v = body_mass_center(model, &kin, b).velocity;
            let w = kin.body_angular_velocity[b];
            let r = kin.body_pose[b].rotation;
            let i = r * body.inertia_matrix() * r.transpose();
            t_bodies += 0.5 * (body.mass * v.norm_squared() + w.dot(&(i * w)));
        }
        let t_matrix: f64 = 0.5
            * (0..n)
                .map(|k| (0..n).map(|l| qd[k] * m[l * n + k] * qd[l]).sum::<f64>())
                .sum::<f64>();
        worst.energy = worst
            .energy
            .max((t_matrix - t_bodies).abs() / t_bodies.max(1.0));
        // Static: RNEA at rest is minus the generalized gravity.
        kinematics::update(model, &mut kin, &q, &zeros, &zeros);
        inverse_dynamics(model, &kin, &mut dynamics, &applied, &mut grav);
        kinematics::generalized_gravity(model, &mut kin, &mut g);
        for k in 0..n {
            worst.gravity = worst.gravity.max((grav[k] + g[k]).abs());
        }
    }
    eprintln!("{}: {n} coordinates: {worst:?}", model.name);
    worst
}

fn assert_worst(w: &Worst) {
    assert!(
        w.rnea_vs_crba < 1e-9,
        "RNEA - (M qddot + b) = {:e}",
        w.rnea_vs_crba
    );
    assert!(w.gravity < 1e-9, "RNEA(q, 0, 0) + G = {:e}", w.gravity);
    assert!(w.asymmetry < 1e-12, "M asymmetry {:e}", w.asymmetry);
    assert!(w.energy < 1e-12, "kinetic energy mismatch {:e}", w.energy);
}

fn load(test: &str, relative: &str) -> Option<Model> {
    let path = reference_file(test, relative)?;
    match osim::read(&path) {
        Ok(l) => Some(l.model),
        Err(e) => panic!("{}: {e}", path.display()),
    }
}

#[test]
fn built_models_satisfy_the_identities() {
    assert_worst(&check(&tree()));
    assert_worst(&check(&knee()));
}

#[test]
fn gait2354_rnea_equals_crba_plus_bias() {
    let Some(model) = load(
        "gait2354_rnea_equals_crba_plus_bias",
        "opensim-models/gait2354/gait2354_simbody.osim",
    ) else {
        return;
    };
    assert_worst(&check(&model));
}

#[test]
fn cyclist_rnea_equals_crba_plus_bias() {
    let Some(model) = load(
        "cyclist_rnea_equals_crba_plus_bias",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    ) else {
        return;
    };
    assert_worst(&check(&model));
}

//! The nonlinear bushings (`FunctionBasedBushingForce`,
//! `ExpressionBasedBushingForce`) against OpenSim 4.6: the generalized
//! forces of each bushing of tests/data/bushings.osim at 20 random states
//! (coordinates and speeds; reference tests/data/bushings_opensim.csv from
//! tools/bushing/opensim_reference.py) agree to 1e-6 relative.
//!
//! The model's bushings have offset, rotated frames, damping, and curves of
//! every kind the reader takes: polynomial, linear, SimmSpline, piecewise
//! linear and constant functions, and Lepton expressions coupling the
//! deflections.

use msk_mechanics::dynamics::{add_passive_forces, inverse_dynamics, AppliedForces, DynamicsData};
use msk_mechanics::kinematics::{self, Data};
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// `tau` with the forces `enabled` applied, at zero accelerations.
fn tau(
    model: &msk_model::Model,
    kin: &Data,
    dynamics: &mut DynamicsData,
    enabled: &[bool],
) -> Vec<f64> {
    let mut applied = AppliedForces::new(model);
    add_passive_forces(model, kin, enabled, &mut applied);
    let mut tau = vec![0.0; model.coordinates.len()];
    inverse_dynamics(model, kin, dynamics, &applied, &mut tau);
    tau
}

#[test]
fn generalized_forces_agree_with_opensim_at_20_states() {
    let loaded = msk_model::osim::read(&data("bushings.osim")).expect("model");
    let model = loaded.model;
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    let n = names.len();
    let text = std::fs::read_to_string(data("bushings_opensim.csv")).expect("reference");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let forces: Vec<&str> = header[2 * n..]
        .chunks(n)
        .map(|c| c[0].split(':').next().unwrap())
        .collect();
    assert_eq!(&header[..n], names.as_slice(), "coordinate order");
    assert_eq!(forces, ["function_bushing", "expression_bushing"]);
    let index: Vec<usize> = forces
        .iter()
        .map(|f| {
            model
                .forces
                .iter()
                .position(|m| m.name == *f)
                .expect("force in model")
        })
        .collect();
    let mut kin = Data::new(&model);
    let mut dynamics = DynamicsData::new(&model, &kin);
    let mut rows = 0;
    let mut worst: f64 = 0.0;
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (q, qdot) = (&v[..n], &v[n..2 * n]);
        kinematics::update(&model, &mut kin, q, qdot, &vec![0.0; n]);
        let off = tau(
            &model,
            &kin,
            &mut dynamics,
            &vec![false; model.forces.len()],
        );
        for (k, &fi) in index.iter().enumerate() {
            let mut enabled = vec![false; model.forces.len()];
            enabled[fi] = true;
            let on = tau(&model, &kin, &mut dynamics, &enabled);
            let reference = &v[2 * n + k * n..2 * n + (k + 1) * n];
            let scale = reference.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            assert!(
                scale > 1.0,
                "row {rows}: {} applies almost nothing",
                forces[k]
            );
            for c in 0..n {
                let ours = off[c] - on[c];
                let err = (ours - reference[c]).abs() / scale;
                worst = worst.max(err);
                assert!(
                    err < 1e-6,
                    "state {rows}, {} on {}: msk {ours}, OpenSim {} (relative {err:e})",
                    forces[k],
                    names[c],
                    reference[c]
                );
            }
        }
        rows += 1;
    }
    assert_eq!(rows, 20);
    eprintln!("worst relative difference {worst:e}");
}

#[test]
fn the_model_round_trips_through_the_writer() {
    let model = msk_model::osim::read(&data("bushings.osim"))
        .expect("model")
        .model;
    let text = msk_model::osim::to_string(&model);
    let again = msk_model::osim::parse(&text, std::path::Path::new("copy.osim"))
        .expect("read back")
        .model;
    assert_eq!(model.forces, again.forces);
}

#[test]
fn a_bad_expression_is_refused_with_its_line() {
    let text = std::fs::read_to_string(data("bushings.osim")).expect("model");
    let bad = text.replace("25*theta_x +", "25*theta_q +");
    assert_ne!(bad, text);
    let err = msk_model::osim::parse(&bad, std::path::Path::new("bad.osim"))
        .expect_err("unknown variable accepted")
        .to_string();
    assert!(
        err.contains("bad.osim:") && err.contains("Mx_expression"),
        "{err}"
    );
    assert!(err.contains("unknown variable 'theta_q'"), "{err}");
}

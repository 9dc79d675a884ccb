//! Acceptance 2: the toy ligament model (testScale.cpp
//! `scaleModelWithLigament`) reproduces `std_toyLigamentModelScaled.osim`.

mod common;

use msk_model::model::ForceKind;
use msk_scale::tool::{run_setup_file, ToolOptions};
use msk_test_support::reference::reference_file;

#[test]
fn toy_ligament_model_matches_opensim() {
    let name = "toy_ligament_model_matches_opensim";
    let dir = "opensim-core/scale_gait2354";
    let Some(setup) = reference_file(name, &format!("{dir}/toyLigamentModel_Setup_Scale.xml"))
    else {
        return;
    };
    let Some(std_path) = reference_file(name, &format!("{dir}/std_toyLigamentModelScaled.osim"))
    else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("scaled.osim");
    let options = ToolOptions {
        out: Some(out.clone()),
        ..Default::default()
    };
    let run = run_setup_file(&setup, &options).unwrap();
    assert!(
        run.placement.is_none(),
        "the MarkerPlacer is off in this setup"
    );
    let written = run.write().unwrap();
    assert_eq!(written, vec![out.clone()]);

    let ours = msk_model::osim::read(&out).unwrap().model;
    let std = msk_model::osim::read(&std_path).unwrap().model;
    let d = common::compare(&ours, &std);
    eprintln!("{d:#?}");
    assert!(d.missing.is_empty(), "{:?}", d.missing);
    assert!(d.markers.0 <= 1e-6 && d.path_points.0 <= 1e-6 && d.joint_frames.0 <= 1e-6);
    assert!(
        d.mass_centers.0 <= 1e-12 && d.masses.0 <= 1e-12,
        "{:?} {:?}",
        d.mass_centers,
        d.masses
    );
    assert!(d.lengths.0 <= 1e-9, "resting lengths {:?}", d.lengths);
    // Inertias, every body.
    for b in &std.bodies[1..] {
        let o = &ours.bodies[ours.body_index(&b.name).unwrap()];
        for (x, y) in o.inertia.iter().zip(&b.inertia) {
            assert!(
                (x - y).abs() <= 1e-12,
                "{}: inertia {:?} vs {:?}",
                b.name,
                o.inertia,
                b.inertia
            );
        }
    }
    // The ligaments' resting lengths did change (the test can fail).
    let generic = msk_model::osim::read(&setup.parent().unwrap().join("toyLigamentModel.osim"))
        .unwrap()
        .model;
    let rest = |m: &msk_model::model::Model| -> Vec<f64> {
        m.forces
            .iter()
            .filter_map(|f| match f.kind {
                ForceKind::Ligament { resting_length, .. } => Some(resting_length),
                _ => None,
            })
            .collect()
    };
    let (r0, r1, rs) = (rest(&generic), rest(&ours), rest(&std));
    eprintln!("resting lengths: generic {r0:?}, ours {r1:?}, OpenSim {rs:?}");
    assert_eq!(r1.len(), 4);
    assert!(r0.iter().zip(&r1).any(|(a, b)| (a - b).abs() > 1e-6));
    assert!((ours.total_mass() - 2.0).abs() < 1e-14);
}

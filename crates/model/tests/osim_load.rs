//! Every `.osim` of the reference folder loads, with the component counts
//! OpenSim reports for the well-known models.

use std::path::{Path, PathBuf};

use msk_model::model::{ForceKind, MotionType};
use msk_model::osim;
use msk_test_support::reference::{reference_dir, reference_file};

fn osim_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let p = entry.path();
        if p.is_dir() {
            osim_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "osim") {
            out.push(p);
        }
    }
}

#[test]
fn every_reference_model_loads() {
    let Some(dir) = reference_dir("every_reference_model_loads") else {
        return;
    };
    let mut files = Vec::new();
    osim_files(&dir, &mut files);
    files.sort();
    assert!(files.len() >= 27, "found only {} models", files.len());
    let mut failures = Vec::new();
    for f in &files {
        match osim::read(f) {
            Ok(loaded) => {
                let m = &loaded.model;
                assert_eq!(m.tree_order.len(), m.joints.len(), "{}", f.display());
                eprintln!(
                    "{} v{}: {} bodies, {} joints, {} coords, {} muscles, {} warnings",
                    f.strip_prefix(&dir).unwrap_or(f).display(),
                    m.source_version,
                    m.bodies.len(),
                    m.joints.len(),
                    m.coordinates.len(),
                    m.muscles().count(),
                    loaded.warnings.len()
                );
            }
            Err(e) => failures.push(e.to_string()),
        }
    }
    assert!(failures.is_empty(), "failed:\n{}", failures.join("\n"));
}

fn load(test: &str, rel: &str) -> Option<msk_model::Model> {
    let path = reference_file(test, rel)?;
    Some(osim::read(&path).unwrap_or_else(|e| panic!("{e}")).model)
}

#[test]
fn counts_of_known_models() {
    let cases: &[(&str, usize, usize)] = &[
        ("opensim-models/gait2354/gait2354_simbody.osim", 23, 54),
        ("opensim-models/arm26/arm26.osim", 2, 6),
        ("opensim-models/rajagopal/Rajagopal2016.osim", 39, 80),
        (
            "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
            171,
            520,
        ),
        (
            "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
            62,
            318,
        ),
    ];
    for (rel, coords, muscles) in cases {
        let Some(m) = load("counts_of_known_models", rel) else {
            return;
        };
        assert_eq!(m.coordinates.len(), *coords, "{rel} coordinates");
        assert_eq!(m.muscles().count(), *muscles, "{rel} muscles");
    }
    let Some(cyclist) = load(
        "counts_of_known_models",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    ) else {
        return;
    };
    assert_eq!(cyclist.coordinates.iter().filter(|c| c.locked).count(), 54);
    let Some(lfb) = load(
        "counts_of_known_models",
        "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
    ) else {
        return;
    };
    assert_eq!(lfb.constraints.len(), 20);
}

#[test]
fn old_arm26_is_upgraded() {
    // Version 10901: joints nested in bodies, MusclePoint, MuscleWrap, pennation_angle.
    let Some(m) = load(
        "old_arm26_is_upgraded",
        "opensim-core/inversedynamics/arm26.osim",
    ) else {
        return;
    };
    assert_eq!(m.source_version, 10901);
    assert_eq!(m.bodies[0].name, "ground");
    assert_eq!(m.coordinates.len(), 2);
    let (_, tri) = m.muscles().next().unwrap();
    assert_eq!(tri.path.points.len(), 5);
    assert_eq!(tri.path.wraps.len(), 3);
    assert!((tri.pennation_angle_at_optimal - 0.20943951).abs() < 1e-12);
    // r_shoulder: location_in_parent -0.017545 -0.007 0.17 on ground.
    let j = &m.joints[m.joint_index("r_shoulder").unwrap()];
    assert_eq!(j.parent_frame.body, 0);
    assert_eq!(j.parent_frame.name, "ground_offset");
    assert!(
        (j.parent_frame.translation - nalgebra::Vector3::new(-0.017545, -0.007, 0.17)).norm()
            < 1e-12
    );
}

#[test]
fn single_pin_1x_layout() {
    // Version 10902: <function> before <coordinates>, explicit Constant axes.
    let Some(m) = load(
        "single_pin_1x_layout",
        "opensim-core/jointreaction/SinglePin.osim",
    ) else {
        return;
    };
    assert_eq!(m.joints.len(), 1);
    let j = &m.joints[0];
    assert_eq!(j.axes[0].coordinates, vec![0]);
    assert_eq!(j.axes[0].axis, nalgebra::Vector3::z());
    assert_eq!(m.coordinates[0].motion_type, MotionType::Rotational);
    assert!(m.coordinates[0].clamped);
    assert_eq!(m.coordinates[0].range, [-9.0, 9.0]);
    assert!((j.child_frame.translation.y - 0.5).abs() < 1e-15);
}

#[test]
fn rajagopal_details() {
    let Some(m) = load(
        "rajagopal_details",
        "opensim-models/rajagopal/Rajagopal2016.osim",
    ) else {
        return;
    };
    // knee_angle_r drives a rotation with slope 1 and translations through
    // splines: the pure axis decides (CustomJoint::constructCoordinates).
    let knee = m.coordinate_index("knee_angle_r").unwrap();
    assert_eq!(m.coordinates[knee].motion_type, MotionType::Rotational);
    let millard = m
        .forces
        .iter()
        .find(|f| f.class == "Millard2012EquilibriumMuscle")
        .unwrap();
    assert!(millard
        .extra
        .iter()
        .any(|e| e.tag == "ActiveForceLengthCurve"));
    let ForceKind::Muscle(mu) = &millard.kind else {
        panic!()
    };
    assert!(mu.parameter("fiber_damping").is_some());
}

#[test]
fn gait2354_moving_and_conditional_points() {
    let Some(m) = load(
        "gait2354_moving_and_conditional_points",
        "opensim-models/gait2354/gait2354_simbody.osim",
    ) else {
        return;
    };
    let count = |f: &dyn Fn(&msk_model::model::PathPointKind) -> bool| {
        m.muscles()
            .flat_map(|(_, mu)| mu.path.points.iter())
            .filter(|p| f(&p.kind))
            .count()
    };
    use msk_model::model::PathPointKind as K;
    assert_eq!(count(&|k| matches!(k, K::Moving { .. })), 4);
    assert!(count(&|k| matches!(k, K::Conditional { .. })) > 0);
    // The moving points of the knee extensors follow knee_angle_r/l.
    let knee = m.coordinate_index("knee_angle_r").unwrap();
    assert!(m
        .muscles()
        .flat_map(|(_, mu)| mu.path.points.iter())
        .any(|p| matches!(&p.kind, K::Moving { x: Some((q, _)), .. } if *q == knee)));
}

#[test]
fn cyclist_loads_quickly() {
    // 3.2 MB, 520 muscles: name lookups go through hash maps and line
    // numbers are counted incrementally, so loading is linear in the size.
    let Some(path) = reference_file(
        "cyclist_loads_quickly",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    ) else {
        return;
    };
    let text = std::fs::read_to_string(&path).unwrap();
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = std::time::Instant::now();
        let loaded = osim::parse(&text, &path).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
        assert_eq!(loaded.model.muscles().count(), 520);
    }
    // Printed for the record; the load time is measured by the kinematics
    // bench (wall-clock times are never asserted in tests).
    eprintln!("cyclist parse + build: {:.1} ms (best of 5)", best * 1e3);
}

//! Actuators as static optimization sees them: force-set order, actuator
//! files appended or replacing, bad references reported with file and line,
//! and F_opt with and without muscle physiology.

use std::path::PathBuf;

use msk_so::{actuators, load_model, ActuatorKind};
use msk_test_support::reference::reference_file;

#[test]
fn gait10dof_actuators_match_the_standard_columns() {
    let Some(dir) = reference_file(
        "gait10dof_actuators_match_the_standard_columns",
        "opensim-core/staticopt_gait10dof_spring",
    ) else {
        return;
    };
    let loaded = load_model(
        &dir.join("subject01_adjusted_spring.osim"),
        &[dir.join("gait10dof_Actuators_weak.xml")],
        false,
    )
    .unwrap();
    let acts = actuators(&loaded.model).unwrap();
    let std = msk_formats::read_storage(
        &dir.join("std_walk_subject01_ankle_spring_StaticOptimization_activation.sto"),
    )
    .unwrap();
    let names: Vec<&str> = acts.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(
        names,
        std.labels.iter().map(String::as_str).collect::<Vec<_>>()
    );
    let fx = acts.iter().find(|a| a.name == "FX").unwrap();
    assert!(matches!(fx.kind, ActuatorKind::Body));
    assert_eq!(fx.bounds, [f64::NEG_INFINITY, f64::INFINITY]);
    let knee = acts
        .iter()
        .find(|a| a.name == "knee_angle_r_reserve")
        .unwrap();
    let ActuatorKind::Coordinate(c) = knee.kind else {
        panic!("not a coordinate actuator");
    };
    assert_eq!(loaded.model.coordinates[c].name, "knee_angle_r");

    // replace_force_set: only the file's actuators remain.
    let replaced = load_model(
        &dir.join("subject01_adjusted_spring.osim"),
        &[dir.join("gait10dof_Actuators_weak.xml")],
        true,
    )
    .unwrap();
    assert_eq!(actuators(&replaced.model).unwrap().len(), 10);
    assert_eq!(replaced.model.muscles().count(), 0);
}

#[test]
fn actuator_naming_a_missing_coordinate_is_an_error_with_its_line() {
    let Some(dir) = reference_file(
        "actuator_naming_a_missing_coordinate_is_an_error_with_its_line",
        "opensim-core/staticopt_gait10dof_spring",
    ) else {
        return;
    };
    let text = std::fs::read_to_string(dir.join("gait10dof_Actuators_weak.xml")).unwrap();
    let bad = text.replacen(
        "<coordinate>knee_angle_r</coordinate>",
        "<coordinate>knee_angle_x</coordinate>",
        1,
    );
    let line = bad
        .lines()
        .position(|l| l.contains("knee_angle_x"))
        .unwrap()
        + 1;
    let tmp = tempfile::tempdir().unwrap();
    let file: PathBuf = tmp.path().join("bad_actuators.xml");
    std::fs::write(&file, bad).unwrap();
    let err = load_model(&dir.join("subject01_adjusted_spring.osim"), &[file], true)
        .unwrap_err()
        .to_string();
    assert!(err.contains("bad_actuators.xml"), "{err}");
    assert!(err.contains(&format!("bad_actuators.xml:{line}")), "{err}");
    assert!(err.contains("knee_angle_x"), "{err}");
}

#[test]
fn optimal_force_is_f0_without_physiology_and_f0_cos_alpha_at_optimal_length() {
    let Some(dir) = reference_file(
        "optimal_force_is_f0_without_physiology_and_f0_cos_alpha_at_optimal_length",
        "opensim-core/staticopt_arm26",
    ) else {
        return;
    };
    let model = load_model(&dir.join("arm26.osim"), &[], false)
        .unwrap()
        .model;
    let acts = actuators(&model).unwrap();
    assert_eq!(acts.len(), 6);
    for a in &acts {
        let ActuatorKind::Muscle(m) = &a.kind else {
            panic!("{} is not a muscle", a.name);
        };
        let g = *m.geometry();
        // Rigid tendon at slack length with the fibre at optimal length,
        // not shortening: f_L = f_V = 1, so F_opt = F0 cos(alpha_opt).
        let lmt =
            g.tendon_slack_length + g.optimal_fiber_length * g.pennation_angle_at_optimal.cos();
        assert_eq!(a.optimal_force(lmt, 0.0, false).unwrap(), a.nominal_force);
        let f = a.optimal_force(lmt, 0.0, true).unwrap();
        let want = a.nominal_force * g.pennation_angle_at_optimal.cos();
        assert!((f - want).abs() < 1e-9 * want, "{}: {f} vs {want}", a.name);
        // Shortening lowers the force, lengthening raises it.
        let v = 0.1 * g.optimal_fiber_length * g.max_contraction_velocity;
        assert!(a.optimal_force(lmt, -v, true).unwrap() < f);
        assert!(a.optimal_force(lmt, v, true).unwrap() > f);
    }
}

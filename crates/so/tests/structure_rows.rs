//! Rows and structural moment-arm patterns on a real model.

use msk_so::{actuators, load_model, structure};
use msk_test_support::reference::reference_file;

#[test]
fn gait10dof_muscles_span_the_joints_they_cross() {
    let Some(dir) = reference_file(
        "gait10dof_muscles_span_the_joints_they_cross",
        "opensim-core/staticopt_gait10dof_spring",
    ) else {
        return;
    };
    let model = load_model(&dir.join("subject01_adjusted_spring.osim"), &[], false)
        .unwrap()
        .model;
    let acts = actuators(&model).unwrap();
    let st = structure(&model, &acts);
    let rows_of = |name: &str| -> Vec<String> {
        let i = acts.iter().position(|a| a.name == name).unwrap();
        st.actuator_rows[i]
            .iter()
            .map(|&r| model.coordinates[st.rows[r]].name.clone())
            .collect()
    };
    // Biarticular hamstrings: hip and knee; soleus: ankle only; the knee
    // reserve: the knee only.
    let ham = rows_of("hamstrings_r");
    assert!(
        ham.contains(&"hip_flexion_r".to_string()) && ham.contains(&"knee_angle_r".to_string()),
        "{ham:?}"
    );
    assert!(!ham.iter().any(|c| c.ends_with("_l")), "{ham:?}");
    assert_eq!(rows_of("soleus_r"), ["ankle_angle_r"]);
    assert_eq!(rows_of("knee_angle_r_reserve"), ["knee_angle_r"]);
    // The pelvis residual FX acts on the pelvis' own coordinates.
    assert!(rows_of("FX").iter().all(|c| c.starts_with("pelvis")));
}

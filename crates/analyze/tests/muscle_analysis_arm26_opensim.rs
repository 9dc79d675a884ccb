//! MuscleAnalysis of arm26 (six elastic-tendon Thelen2003Muscles) from an
//! AnalyzeTool setup, against OpenSim 4.6 on the same setup.
//!
//! Inputs from `../shared/reference`: `opensim-models/arm26/arm26.osim` and
//! the IK motion `opensim-core/staticopt_arm26/arm26_InverseKinematics.mot`;
//! the setup (written by the test) low-passes at 6 Hz, analyses 0 to 1 s
//! with step_interval 10, moments about r_elbow_flex. OpenSim has no
//! MuscleAnalysis standard for it: the expected values were printed by
//! OpenSim 4.6's AnalyzeTool (Python API, `opensim.AnalyzeTool(setup).run()`)
//! on this setup, at t = 0.4166663 s (the resampled grid's row), 8 decimals.
//! With `solve_for_equilibrium_for_auxiliary_states` the fibre lengths are
//! Thelen's equilibrium at the default activation 0.05; without it they
//! stay at the default fibre length (0.1 m) and the tendon forces are what
//! that state gives, as in OpenSim.

use assert_cmd::Command;
use msk_formats::read_storage;
use msk_test_support::reference::reference_file;

/// (file, [TRIlong, BIClong, BRA]) at t = 0.4166663, with equilibrium.
const EQUILIBRIUM: [(&str, [f64; 3]); 7] = [
    ("TendonForce", [73.33510228, 45.11832909, 30.44632128]),
    ("FiberLength", [0.14912505, 0.13812852, 0.08535433]),
    ("ActiveFiberForce", [57.92941875, 14.35316433, 30.44632128]),
    ("PassiveFiberForce", [16.72000877, 30.76516475, 0.0]),
    ("FiberVelocity", [0.05572881, -0.06324462, -0.03092923]),
    ("Moment_r_elbow_flex", [-1.75373442, 1.27771102, 0.39216777]),
    ("TendonPower", [-0.06157380, 0.21841458, 0.00005229]),
];

/// The same without equilibrium.
const DEFAULT_STATE: [(&str, [f64; 3]); 2] = [
    ("TendonForce", [14558.99526249, 4446.92888949, 0.0]),
    ("FiberLength", [0.1, 0.1, 0.1]),
];

fn check(test: &str, equilibrate: bool, expected: &[(&str, [f64; 3])]) {
    let (Some(model), Some(motion)) = (
        reference_file(test, "opensim-models/arm26/arm26.osim"),
        reference_file(
            test,
            "opensim-core/staticopt_arm26/arm26_InverseKinematics.mot",
        ),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let setup = dir.path().join("setup.xml");
    let xml = format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><AnalyzeTool name="arm26">
  <model_file>{}</model_file><coordinates_file>{}</coordinates_file>
  <results_directory>Results</results_directory>
  <initial_time>0</initial_time><final_time>1</final_time>
  <solve_for_equilibrium_for_auxiliary_states>{equilibrate}</solve_for_equilibrium_for_auxiliary_states>
  <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
  <AnalysisSet name="Analyses"><objects>
    <MuscleAnalysis name="MuscleAnalysis"><step_interval>10</step_interval>
      <muscle_list>all</muscle_list><moment_arm_coordinate_list>r_elbow_flex</moment_arm_coordinate_list>
      <compute_moments>true</compute_moments></MuscleAnalysis>
  </objects></AnalysisSet>
</AnalyzeTool></OpenSimDocument>"#,
        model.display(),
        motion.display()
    );
    std::fs::write(&setup, xml).expect("setup");
    Command::cargo_bin("msk-model")
        .expect("binary")
        .args(["analyze", "--setup"])
        .arg(&setup)
        .assert()
        .success();
    let mut worst = 0.0f64;
    for (name, values) in expected {
        let path = dir
            .path()
            .join(format!("Results/arm26_MuscleAnalysis_{name}.sto"));
        let table = read_storage(&path).expect(name);
        assert_eq!(table.nrows(), 13, "{name}: 121 rows at step 10");
        let row = table
            .time
            .iter()
            .position(|&t| (t - 0.4166663).abs() < 1e-6)
            .expect("the row at 0.4166663 s");
        for (muscle, want) in ["TRIlong", "BIClong", "BRA"].iter().zip(values) {
            let j = table.column_index(muscle).expect("column");
            let got = table.row(row)[j];
            let error = (got - want).abs();
            worst = worst.max(error / want.abs().max(1.0));
            assert!(
                error <= 1e-8 + 1e-7 * want.abs(),
                "{name} {muscle}: {got} vs OpenSim {want}"
            );
        }
    }
    eprintln!("arm26 MuscleAnalysis (equilibrium {equilibrate}): worst relative difference from OpenSim 4.6 {worst:.1e}");
}

#[test]
fn arm26_equilibrium_forces_match_opensim() {
    check("arm26_equilibrium_forces_match_opensim", true, &EQUILIBRIUM);
}

#[test]
fn arm26_default_fiber_state_forces_match_opensim() {
    check(
        "arm26_default_fiber_state_forces_match_opensim",
        false,
        &DEFAULT_STATE,
    );
}

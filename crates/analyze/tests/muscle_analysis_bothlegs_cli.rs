//! Acceptance 3 through the binary: `msk-model muscle-analysis --setup
//! PlotterTool.xml` (OpenSim's testAnalyzeTool "testTutorialOne": states
//! file, solve_for_equilibrium_for_auxiliary_states, MuscleAnalysis of RF
//! and VASINT, Schutte1993Muscle_Deprecated) writes fibre lengths within
//! 1e-4 m of `std_BothLegs_fiberLength.sto`, OpenSim's tolerance.

use assert_cmd::Command;
use msk_formats::read_storage;
use msk_test_support::reference::reference_file;

#[test]
fn bothlegs_setup_fiber_lengths_match_opensim() {
    let test = "bothlegs_setup_fiber_lengths_match_opensim";
    let dir = "opensim-core/muscleanalysis_bothlegs";
    let (Some(setup), Some(std)) = (
        reference_file(test, &format!("{dir}/PlotterTool.xml")),
        reference_file(test, &format!("{dir}/std_BothLegs_fiberLength.sto")),
    ) else {
        return;
    };
    let out = tempfile::tempdir().expect("tempdir");
    Command::cargo_bin("msk-model")
        .expect("binary")
        .args(["muscle-analysis", "--setup"])
        .arg(&setup)
        .arg("--out-dir")
        .arg(out.path())
        .assert()
        .success();
    let result =
        read_storage(&out.path().join("BothLegs_MuscleAnalysis_FiberLength.sto")).expect("result");
    let std = read_storage(&std).expect("standard");
    let mut worst = 0.0f64;
    let mut compared = 0;
    for name in ["RF", "VASINT"] {
        let j = result.column_index(name).expect("result column");
        let k = std.column_index(name).expect("std column");
        for i in 0..std.nrows() {
            let r = result
                .time
                .iter()
                .position(|&t| (t - std.time[i]).abs() < 1e-9)
                .expect("result row at the standard's time");
            worst = worst.max((result.row(r)[j] - std.row(i)[k]).abs());
            compared += 1;
        }
    }
    eprintln!(
        "BothLegs muscle-analysis fibre lengths: {compared} values, max |d lf| = {worst:.3e} m"
    );
    assert_eq!(compared, 2 * std.nrows());
    assert!(worst < 1e-4, "max |d lf| {worst:e}");
}

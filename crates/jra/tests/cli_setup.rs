//! `msk-jra --setup`: the SinglePin FrameKeyword AnalyzeTool setup run from
//! another folder (paths relative to the setup), output to a temporary
//! results directory under OpenSim's file name.
//!
//! - With no `--accelerations`, the accelerations are OpenSim's (forward
//!   dynamics under the applied forces): the standard is met to its own
//!   digits, 1e-8 (it was missed by 8e-3 with the spline accelerations);
//!   `--accelerations kinematics` still chooses those.
//! - The setup's `output_precision` 20 gives OpenSim's width-28 fields.
//! - The results directory is created when it does not exist, whether the
//!   setup names it or `--results-dir` does, as OpenSim's AnalyzeTool does.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use msk_formats::compare::compare_column_rms;
use msk_formats::read_storage;
use msk_test_support::reference::reference_file;

const SETUP: &str = "opensim-core/jointreaction/SinglePin_Setup_JointReaction_FrameKeyword.xml";
const STANDARD: &str = "std_SinglePin_JointReaction_ReactionLoads_FrameKeyword.sto";
const OUTPUT: &str = "SinglePin_FrameKeyword_JointReaction_ReactionLoads.sto";

/// The worst column RMS of `out` against the standard next to `setup`.
fn worst_against_standard(setup: &Path, out: &Path) -> f64 {
    let r = read_storage(out).unwrap();
    let std = read_storage(&setup.parent().unwrap().join(STANDARD)).unwrap();
    let rms = compare_column_rms(&r, &std);
    assert_eq!(rms.len(), 18);
    rms.iter().map(|(_, v)| *v).fold(0.0, f64::max)
}

fn run_setup(setup: &Path, cwd: &Path, extra: &[&str]) {
    Command::cargo_bin("msk-jra")
        .unwrap()
        .args(["--setup", setup.to_str().unwrap()])
        .args(extra)
        .current_dir(cwd)
        .assert()
        .success();
}

#[test]
fn setup_writes_opensim_file_with_opensim_accelerations() {
    let Some(setup) = reference_file(
        "setup_writes_opensim_file_with_opensim_accelerations",
        SETUP,
    ) else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let results = tmp.path().join("results");
    run_setup(
        &setup,
        tmp.path(),
        &["--results-dir", results.to_str().unwrap()],
    );
    let out = results.join(OUTPUT);
    let text = std::fs::read_to_string(&out).unwrap();
    let first = text.lines().nth(12).unwrap();
    assert_eq!(first.split('\t').next().unwrap().len(), 28, "{first}");
    assert!(text.starts_with("Joint Reaction Loads\nversion=1\nnRows=302\nnColumns=19\n"));
    let worst = worst_against_standard(&setup, &out);
    assert!(
        worst < 1e-8,
        "forward dynamics by default: worst column RMS {worst}"
    );

    run_setup(
        &setup,
        tmp.path(),
        &[
            "--results-dir",
            results.to_str().unwrap(),
            "--accelerations",
            "kinematics",
        ],
    );
    let worst = worst_against_standard(&setup, &out);
    assert!(
        worst > 1e-3,
        "the flag chooses the spline accelerations: {worst}"
    );
}

/// A copy of the SinglePin setup with absolute input paths and
/// `results_directory` set to `results`.
fn setup_with_results_directory(reference: &Path, dir: &Path, results: &str) -> PathBuf {
    let folder = reference.parent().unwrap();
    let text = std::fs::read_to_string(reference).unwrap();
    let absolute = |name: &str| folder.join(name).display().to_string();
    let text = text
        .replace(
            "<model_file> SinglePin.osim </model_file>",
            &format!("<model_file>{}</model_file>", absolute("SinglePin.osim")),
        )
        .replace(
            "<states_file> SinglePin_states.sto </states_file>",
            &format!(
                "<states_file>{}</states_file>",
                absolute("SinglePin_states.sto")
            ),
        )
        .replace(
            "<results_directory>  </results_directory>",
            &format!("<results_directory>{results}</results_directory>"),
        );
    assert!(text.contains(results) && !text.contains("> SinglePin.osim <"));
    let path = dir.join("setup.xml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn missing_results_directories_are_created() {
    let Some(reference) = reference_file("missing_results_directories_are_created", SETUP) else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let setup = setup_with_results_directory(&reference, tmp.path(), "results/nested");
    // Relative to the setup's folder, not the working directory.
    let elsewhere = tmp.path().join("cwd");
    std::fs::create_dir(&elsewhere).unwrap();
    run_setup(&setup, &elsewhere, &[]);
    let out = tmp.path().join("results/nested").join(OUTPUT);
    assert!(out.is_file(), "{} not written", out.display());
    assert!(worst_against_standard(&reference, &out) < 1e-8);

    let given = tmp.path().join("given/deeper");
    run_setup(
        &setup,
        &elsewhere,
        &["--results-dir", given.to_str().unwrap()],
    );
    assert!(given.join(OUTPUT).is_file());
}

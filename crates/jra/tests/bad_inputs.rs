//! Bad inputs of `msk-jra` that must not cost data: an output that is one
//! of the inputs is refused (exit 2) before anything is computed, and every
//! file of the run's folder stays as it was.

use assert_cmd::Command;
use msk_test_support::cli::{copy_fixture, Snapshot};
use predicates::str::contains;

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture("models/lifting_75kg.osim", dir.path(), "model.osim");
    copy_fixture("trials/stoop_natural_coordinates.mot", dir.path(), "c.mot");
    // Any storage file: the run is refused before the forces are read.
    copy_fixture("trials/stoop_natural_grf.mot", dir.path(), "forces.sto");
    copy_fixture("trials/stoop_natural_grf.xml", dir.path(), "grf.xml");
    copy_fixture(
        "trials/stoop_natural_grf.mot",
        dir.path(),
        "stoop_natural_grf.mot",
    );
    dir
}

fn refused(args: &[&str], message: &str) {
    let dir = setup();
    let before = Snapshot::of_dir(dir.path());
    Command::cargo_bin("msk-jra")
        .unwrap()
        .current_dir(dir.path())
        .args(["--model", "model.osim", "--coordinates", "c.mot"])
        .args(args)
        .assert()
        .code(2)
        .stderr(contains(message));
    before.assert_unchanged(dir.path());
}

#[test]
fn out_equal_to_the_forces_is_refused() {
    refused(
        &["--forces", "forces.sto", "--out", "forces.sto"],
        "msk-jra: error: --out forces.sto is also the input --forces;",
    );
}

#[test]
fn out_equal_to_the_coordinates_is_refused() {
    refused(
        &["--out", "c.mot"],
        "--out c.mot is also the input --coordinates",
    );
}

#[test]
fn out_equal_to_the_model_is_refused() {
    refused(
        &["--out", "model.osim"],
        "--out model.osim is also the input --model",
    );
}

#[test]
fn out_equal_to_the_loads_data_is_refused() {
    refused(
        &[
            "--external-loads",
            "grf.xml",
            "--out",
            "stoop_natural_grf.mot",
        ],
        "is also the input the external loads' <datafile>",
    );
}

#[test]
fn balance_equal_to_the_forces_is_refused() {
    refused(
        &[
            "--forces",
            "forces.sto",
            "--out",
            "jra.sto",
            "--balance",
            "forces.sto",
        ],
        "--balance forces.sto is also the input --forces",
    );
}

/// The 12-muscle trunk: a coordinates file of `rows` frames at 100 Hz
/// (upright) and a forces file of `force_rows` rows at the same times.
fn trunk_trial(rows: usize, force_rows: usize) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture(
        "models/trunk_2joint_12muscle.osim",
        dir.path(),
        "trunk.osim",
    );
    let coords = [
        "lumbar_pelvis_FE",
        "lumbar_pelvis_LB",
        "lumbar_pelvis_AR",
        "thorax_lumbar_FE",
        "thorax_lumbar_LB",
        "thorax_lumbar_AR",
    ];
    let muscles = ["RA", "EO", "IO", "ES1", "ES2", "ES3"];
    let muscles: Vec<String> = ["R", "L"]
        .iter()
        .flat_map(|s| muscles.iter().map(move |m| format!("{m}_{s}")))
        .collect();
    let table = |name: &str, labels: &[String], n: usize, value: f64| {
        let mut s = format!(
            "{name}\nversion=1\nnRows={n}\nnColumns={}\ninDegrees=yes\nendheader\ntime\t{}\n",
            labels.len() + 1,
            labels.join("\t")
        );
        for i in 0..n {
            s.push_str(&format!("{}", i as f64 / 100.0));
            for _ in labels {
                s.push_str(&format!("\t{value}"));
            }
            s.push('\n');
        }
        s
    };
    let coords: Vec<String> = coords.iter().map(|c| c.to_string()).collect();
    std::fs::write(dir.path().join("c.mot"), table("c", &coords, rows, 0.0)).unwrap();
    std::fs::write(
        dir.path().join("forces.sto"),
        table("f", &muscles, force_rows, 100.0),
    )
    .unwrap();
    dir
}

fn trunk_jra(dir: &std::path::Path) -> Command {
    let mut c = Command::cargo_bin("msk-jra").unwrap();
    c.current_dir(dir)
        .args(["--model", "trunk.osim", "--coordinates", "c.mot"])
        .args(["--forces", "forces.sto", "--out", "jra.sto"]);
    c
}

#[test]
fn forces_ending_before_the_coordinates_are_refused_naming_both_spans() {
    // The forces stop at 0.19 s, the frames run to 0.39 s: held-constant
    // forces would give wrong reactions without a word.
    let dir = trunk_trial(40, 20);
    let before = Snapshot::of_dir(dir.path());
    trunk_jra(dir.path()).assert().code(2).stderr(contains(
        "msk-jra: error: forces.sto: the forces span 0 to 0.19 s but the frames of c.mot span 0 to 0.39 s",
    ));
    before.assert_unchanged(dir.path());
    // Inside the forces' span the same files run.
    trunk_jra(dir.path())
        .args(["--time", "0", "0.19"])
        .assert()
        .success();
    assert!(dir.path().join("jra.sto").exists());
}

#[test]
fn a_time_window_past_the_data_is_named() {
    let dir = trunk_trial(40, 40);
    trunk_jra(dir.path())
        .args(["--time", "0.1", "2"])
        .assert()
        .success()
        .stderr(contains(
            "c.mot: time range 0.1 to 2 reaches past the data (0 to 0.39); 0.1 to 0.39 used",
        ));
}

#[test]
fn msk_jra_help_and_version_describe_msk_jra() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-jra")),
        "msk-jra",
        "Joint reaction",
    );
}

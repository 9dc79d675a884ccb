//! Bad inputs of `msk-id` and `msk-filter-loads` that must not cost data:
//! an output that is one of the inputs (also the ExternalLoads' data file)
//! is refused (exit 2) before anything is computed, and every file of the
//! run's folder stays as it was.

use assert_cmd::Command;
use msk_test_support::cli::{copy_fixture, Snapshot};
use predicates::str::contains;

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture("models/lifting_75kg.osim", dir.path(), "model.osim");
    copy_fixture("trials/stoop_natural_coordinates.mot", dir.path(), "c.mot");
    copy_fixture("trials/stoop_natural_grf.xml", dir.path(), "grf.xml");
    copy_fixture(
        "trials/stoop_natural_grf.mot",
        dir.path(),
        "stoop_natural_grf.mot",
    );
    dir
}

fn id(dir: &std::path::Path) -> Command {
    let mut c = Command::cargo_bin("msk-id").unwrap();
    c.current_dir(dir)
        .args(["--model", "model.osim", "--coordinates", "c.mot"])
        .args(["--time", "0", "0.1"]);
    c
}

fn refused(mut c: Command, dir: &std::path::Path, message: &str) {
    let before = Snapshot::of_dir(dir);
    c.assert().code(2).stderr(contains(message));
    before.assert_unchanged(dir);
}

#[test]
fn id_out_equal_to_the_coordinates_is_refused() {
    let dir = setup();
    let mut c = id(dir.path());
    c.args(["--out", "c.mot"]);
    refused(
        c,
        dir.path(),
        "msk-id: error: --out c.mot is also the input --coordinates;",
    );
}

#[test]
fn id_out_equal_to_the_model_is_refused() {
    let dir = setup();
    let mut c = id(dir.path());
    c.args(["--out", "model.osim"]);
    refused(c, dir.path(), "--out model.osim is also the input --model");
}

#[test]
fn id_out_equal_to_the_loads_data_file_is_refused() {
    let dir = setup();
    let mut c = id(dir.path());
    c.args([
        "--external-loads",
        "grf.xml",
        "--out",
        "stoop_natural_grf.mot",
    ]);
    refused(
        c,
        dir.path(),
        "is also the input the external loads' <datafile>",
    );
}

#[test]
fn id_residuals_equal_to_the_loads_file_is_refused() {
    let dir = setup();
    let mut c = id(dir.path());
    c.args(["--external-loads", "grf.xml", "--out", "id.sto"])
        .args(["--residuals", "grf.xml"]);
    refused(
        c,
        dir.path(),
        "--residuals grf.xml is also the input --external-loads",
    );
}

fn filter_loads(dir: &std::path::Path) -> Command {
    let mut c = Command::cargo_bin("msk-filter-loads").unwrap();
    c.current_dir(dir)
        .args(["--external-loads", "grf.xml", "--lowpass", "6"]);
    c
}

#[test]
fn filter_loads_out_equal_to_its_input_is_refused() {
    let dir = setup();
    let mut c = filter_loads(dir.path());
    c.args(["--out", "grf.xml"]);
    refused(
        c,
        dir.path(),
        "msk-filter-loads: error: --out grf.xml is also the input --external-loads;",
    );
}

#[test]
fn filter_loads_data_equal_to_the_input_data_is_refused() {
    let dir = setup();
    let mut c = filter_loads(dir.path());
    c.args(["--out", "filtered.xml", "--data", "stoop_natural_grf.mot"]);
    refused(
        c,
        dir.path(),
        "--data stoop_natural_grf.mot is also the input the external loads' <datafile>",
    );
}

#[test]
fn filter_loads_default_data_over_the_input_data_is_refused() {
    // --out stoop_natural_grf.xml puts the data file (same name, .mot) over
    // the input's data.
    let dir = setup();
    let mut c = filter_loads(dir.path());
    c.args(["--out", "stoop_natural_grf.xml"]);
    refused(
        c,
        dir.path(),
        "is also the input the external loads' <datafile>",
    );
}

#[test]
fn filter_loads_cutoff_above_nyquist_is_lowered_with_msk_ids_warning_and_the_summary_names_it() {
    let dir = setup();
    let out = Command::cargo_bin("msk-filter-loads")
        .unwrap()
        .current_dir(dir.path())
        .args(["--external-loads", "grf.xml", "--lowpass", "100000"])
        .args(["--out", "filtered.xml"])
        .assert()
        .code(0)
        .get_output()
        .clone();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cutoff 100000 Hz is not below half the sampling rate;")
            && stderr.contains("Hz used, as OpenSim does"),
        "msk-id's wording: {stderr}"
    );
    let used = stderr
        .split("; ")
        .nth(1)
        .and_then(|s| s.split(" Hz used").next())
        .unwrap_or_else(|| panic!("no cutoff-used warning in {stderr}"));
    let used: f64 = used.parse().unwrap();
    assert!(used > 0.0 && used < 100000.0, "{stderr}");
    assert!(
        stderr.contains(&format!("columns filtered at {used} Hz")),
        "the summary should name the {used} Hz applied: {stderr}"
    );
    assert!(!stderr.contains("filtered at 100000 Hz"), "{stderr}");
}

#[test]
fn forces_taken_as_zero_are_summarised_per_class() {
    let dir = setup();
    let out = id(dir.path())
        .args(["--out", "id.sto"])
        .assert()
        .code(0)
        .get_output()
        .clone();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("taken as zero"))
        .collect();
    assert!(!lines.is_empty(), "{stderr}");
    assert!(lines.len() <= 3, "one line per class expected: {stderr}");
    assert!(
        lines.iter().any(|l| l.contains("forces of class")),
        "{stderr}"
    );
}

#[test]
fn degrees_labelled_as_radians_are_refused() {
    let dir = setup();
    let c = dir.path().join("c.mot");
    let text = std::fs::read_to_string(&c).unwrap();
    std::fs::write(&c, text.replacen("inDegrees=yes", "inDegrees=no", 1)).unwrap();
    let mut cmd = id(dir.path());
    cmd.args(["--out", "id.sto"]);
    refused(
        cmd,
        dir.path(),
        "the values look like degrees (set inDegrees=yes)",
    );
}

#[test]
fn a_time_window_past_the_data_is_named() {
    let dir = setup();
    Command::cargo_bin("msk-id")
        .unwrap()
        .current_dir(dir.path())
        .args(["--model", "model.osim", "--coordinates", "c.mot"])
        .args(["--time", "5.7", "100", "--out", "id.sto"])
        .assert()
        .code(0)
        .stderr(contains(
            "c.mot: time range 5.7 to 100 reaches past the data (0 to",
        ));
}

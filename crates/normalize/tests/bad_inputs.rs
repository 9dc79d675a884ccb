//! Bad inputs of `msk-normalize` that must not cost data: an output (table,
//! report or plot) that is one of the inputs is refused (exit 2) and the
//! files stay as they were.

use assert_cmd::Command;
use msk_test_support::cli::Snapshot;
use predicates::str::contains;

fn refused(files: &[&str], args: &[&str], message: &str) {
    let dir = tempfile::tempdir().unwrap();
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    for f in files {
        std::fs::copy(data.join(f), dir.path().join(f)).unwrap();
    }
    let before = Snapshot::of_dir(dir.path());
    Command::cargo_bin("msk-normalize")
        .unwrap()
        .current_dir(dir.path())
        .args(args)
        .assert()
        .code(2)
        .stderr(contains(message));
    before.assert_unchanged(dir.path());
}

#[test]
fn timenorm_output_over_its_input_is_refused() {
    refused(
        &["timenorm.csv"],
        &["timenorm", "timenorm.csv", "-o", "timenorm.csv"],
        "msk-normalize: error: --output timenorm.csv is also the input file;",
    );
}

#[test]
fn a_report_over_the_input_is_refused() {
    refused(
        &["icc.csv"],
        &["icc", "icc.csv", "--report", "icc.csv"],
        "--report icc.csv is also the input",
    );
}

#[test]
fn a_plot_over_the_input_is_refused() {
    refused(
        &["timenorm.csv"],
        &["timenorm", "timenorm.csv", "--plot", "timenorm.csv"],
        "--plot timenorm.csv is also the input",
    );
}

#[test]
fn trend_output_over_its_input_is_refused() {
    refused(
        &["trend.csv"],
        &["trend", "trend.csv", "--x", "approach2", "-o", "trend.csv"],
        "--output trend.csv is also the input",
    );
}

#[test]
fn msk_normalize_help_and_version_describe_msk_normalize() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-normalize")),
        "msk-normalize",
        "body-weight normalization",
    );
}

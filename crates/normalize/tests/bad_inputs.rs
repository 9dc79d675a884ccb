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

#[test]
fn a_closed_pipe_is_no_panic() {
    // `msk-normalize timenorm ... | head -1`: the reader is gone before the
    // table is written (closed here before the child reads its input).
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_msk-normalize"))
        .arg("timenorm")
        .arg(msk_test_support::cli::fixture(
            "trials/stoop_natural_coordinates.mot",
        ))
        .args(["-n", "2000"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}

fn run_in(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::cargo_bin("msk-normalize")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn csv_field(text: &str, row: &str, column: &str) -> f64 {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let j = header.iter().position(|h| *h == column).unwrap();
    let r: Vec<&str> = lines
        .find(|l| l.starts_with(&format!("{row},")))
        .unwrap()
        .split(',')
        .collect();
    r[j].parse().unwrap()
}

#[test]
fn peaks_report_the_signed_minimum_of_a_negative_shear() {
    // L5/S1 shear_x: a small positive start, a -859 N dip.
    let dir = tempfile::tempdir().unwrap();
    let mut s = String::from("time,L5_S1_shear_x\n");
    for i in 0..=100 {
        let v = if i == 70 {
            -859.0
        } else if i == 0 {
            39.5
        } else {
            -100.0
        };
        s.push_str(&format!("{i},{v}\n"));
    }
    std::fs::write(dir.path().join("c.csv"), s).unwrap();
    let out = run_in(dir.path(), &["peaks", "c.csv"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(csv_field(&text, "L5_S1_shear_x", "max"), 39.5, "{text}");
    assert_eq!(csv_field(&text, "L5_S1_shear_x", "min"), -859.0, "{text}");
    assert_eq!(csv_field(&text, "L5_S1_shear_x", "min_at_percent"), 70.0);
    assert_eq!(csv_field(&text, "L5_S1_shear_x", "lowering_min"), -859.0);
}

/// `msk-ehfm compare --curves`'s layout: the percent axis, then one
/// column per approach.
const CURVES: &str = "percent_handling,approach1_L5_S1_compression,approach2_L5_S1_compression\n0,2000,2100\n50,2400,2300\n100,2000,2100\n";

#[test]
fn dtw_mean_and_trend_do_not_take_the_percent_axis_as_a_trial() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("curves.csv"), CURVES).unwrap();
    let out = run_in(dir.path(), &["dtw-mean", "curves.csv"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Two trials between 2000 and 2400 N: a mean there, not pulled
    // towards the 0-100 percent column.
    let means: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(means.iter().all(|&m| m >= 2000.0), "{text}");
    let out = run_in(
        dir.path(),
        &["trend", "curves.csv", "--x", "approach2_L5_S1_compression"],
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(out.status.success());
    assert!(!text.contains("percent_handling"), "{text}");
    assert!(text.contains("approach1_L5_S1_compression"), "{text}");
}

fn flexion_trial(dir: &std::path::Path) {
    // A body-kinematics torso orientation: forward flexion negative.
    std::fs::write(
        dir.join("trial.csv"),
        "time,torso_oz,L1L2\n0,-5,500\n0.1,-44,1500\n0.2,-68,1900\n",
    )
    .unwrap();
}

const BWON: [&str; 9] = [
    "apply",
    "trial.csv",
    "--method",
    "bwon",
    "--bw",
    "700",
    "--table",
    "d1",
    "--flexion-column",
];

#[test]
fn a_negative_flexion_column_is_refused_unless_negated() {
    let dir = tempfile::tempdir().unwrap();
    flexion_trial(dir.path());
    let before = Snapshot::of_dir(dir.path());
    let mut args = BWON.to_vec();
    args.extend(["torso_oz", "--clamp", "-o", "n.csv"]);
    let out = run_in(dir.path(), &args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("trial.csv: column 'torso_oz'")
            && stderr.contains("3 of 3 flexion angles are negative")
            && stderr.contains("--flexion-negate"),
        "{stderr}"
    );
    before.assert_unchanged(dir.path());
    args.push("--flexion-negate");
    let out = run_in(dir.path(), &args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let n = std::fs::read_to_string(dir.path().join("n.csv")).unwrap();
    // 44 deg: b = -334.4 + (-414.1 + 334.4) * 0.4 = -366.28 (table D.1).
    let g = csv_field(&n, "0.1", "L1L2");
    assert!((g - (1500.0 + 366.28) / 700.0).abs() < 1e-12, "{n}");
}

#[test]
fn clamping_reports_how_many_angles_it_held() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("trial.csv"),
        "time,flexion,L1L2\n0,-3,500\n0.1,44,1500\n0.2,130,1500\n",
    )
    .unwrap();
    let mut args = BWON.to_vec();
    args.extend(["flexion", "--clamp"]);
    let out = run_in(dir.path(), &args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("2 of 3 angles outside the table (0 to 120 deg) held at the table's ends"),
        "{stderr}"
    );
}

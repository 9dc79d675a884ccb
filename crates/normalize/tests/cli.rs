//! The binary as a user calls it: outputs, reports, plots, exit codes.

use assert_cmd::Command;
use predicates::prelude::*;
use std::path::{Path, PathBuf};

fn bin() -> Command {
    Command::cargo_bin("msk-normalize").unwrap()
}

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn every_subcommand_help_names_the_thesis_term() {
    for (cmd, term) in [
        ("timenorm", "101"),
        ("peaks", "Eq. 4.11"),
        ("fit", "BWPCN"),
        ("apply", "D.1"),
        ("test", "p >= 0.05"),
        ("icc", "ICC(A,1)"),
        ("xcorr", "xcorr"),
        ("dtw-mean", "dynamic time warping"),
        ("trend", "D-SI.7"),
    ] {
        bin()
            .args([cmd, "--help"])
            .assert()
            .success()
            .stdout(predicate::str::contains(term));
    }
}

#[test]
fn test_writes_table_report_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let (out, md, svg) = (
        dir.path().join("t.csv"),
        dir.path().join("t.md"),
        dir.path().join("t.svg"),
    );
    bin()
        .arg("test")
        .arg(data("bodyweight.csv"))
        .args(["--standing", "standing", "--y", "linear,standing"])
        .arg("-o")
        .arg(&out)
        .arg("--report")
        .arg(&md)
        .arg("--plot")
        .arg(&svg)
        .assert()
        .success();
    let rows = csv_rows(&out);
    let find = |col: &str, m: &str| {
        rows.iter()
            .find(|r| r[0] == col && r[1] == m)
            .unwrap()
            .clone()
    };
    assert_eq!(find("linear", "BWDN")[5], "no");
    assert_eq!(find("linear", "SDN")[5], "no");
    assert_eq!(find("linear", "BWON")[5], "yes");
    assert_eq!(find("linear", "BWPCN")[5], "yes");
    assert_eq!(find("standing", "SDN")[3], "N/A");
    assert!(std::fs::read_to_string(&md)
        .unwrap()
        .contains("tables C.1 to C.5"));
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
}

#[test]
fn apply_bwon_with_table_d1_on_a_flexion_series() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "trial.csv",
        "time,flexion,L1L2\n0,0,500\n0.1,44,1500\n0.2,68,1900\n0.3,120,1700\n",
    );
    let out = dir.path().join("n.csv");
    bin()
        .arg("apply")
        .arg(&input)
        .args([
            "--method",
            "bwon",
            "--bw",
            "700",
            "--table",
            "d1",
            "--flexion-column",
            "flexion",
        ])
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let rows = csv_rows(&out);
    assert_eq!(rows[0], vec!["time", "L1L2"]);
    let by_hand = [
        (500.0 - 4.4) / 700.0,
        (1500.0 + 366.28) / 700.0,
        (1900.0 + 513.04) / 700.0,
        (1700.0 + 591.0) / 700.0,
    ];
    for (r, w) in rows[1..].iter().zip(by_hand) {
        let g: f64 = r[1].parse().unwrap();
        assert!((g - w).abs() < 1e-12, "{g} vs {w}");
    }
}

#[test]
fn angle_outside_the_table_is_bad_input_unless_clamped() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "trial.csv",
        "time,flexion,L1L2\n0,-3,500\n0.1,44,1500\n",
    );
    let out = dir.path().join("n.csv");
    bin()
        .arg("apply")
        .arg(&input)
        .args([
            "--method",
            "bwon",
            "--bw",
            "700",
            "--table",
            "d1",
            "--flexion-column",
            "flexion",
        ])
        .arg("-o")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("outside the table"));
    assert!(!out.exists(), "no partial output on error");
    bin()
        .arg("apply")
        .arg(&input)
        .args([
            "--method",
            "bwon",
            "--bw",
            "700",
            "--table",
            "d1",
            "--flexion-column",
            "flexion",
            "--clamp",
        ])
        .assert()
        .success();
}

#[test]
fn mismatched_lengths_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(dir.path(), "a.csv", "f\n1\n2\n3\n4\n");
    let b = write(dir.path(), "b.csv", "g\n1\n2\n3\n");
    bin()
        .arg("xcorr")
        .arg(&a)
        .args(["--x", "f", "--y", "g", "--y-file"])
        .arg(&b)
        .assert()
        .code(2)
        .stderr(
            predicate::str::starts_with("msk-normalize: error: ")
                .and(predicate::str::contains("lengths differ (4 vs 3)")),
        );
}

#[test]
fn fewer_than_three_points_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(dir.path(), "two.csv", "bw,f\n600,1000\n700,1200\n");
    bin().arg("test").arg(&a).assert().code(2).stderr(
        predicate::str::contains("needs at least 3 points, got 2")
            .and(predicate::str::contains("two.csv")),
    );
}

#[test]
fn non_positive_body_weight_for_a_power_fit_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(dir.path(), "bw.csv", "bw,f\n0,1000\n700,1200\n800,1300\n");
    let out = dir.path().join("fit.csv");
    bin()
        .arg("fit")
        .arg(&a)
        .args(["--model", "power"])
        .arg("-o")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("must be positive").and(predicate::str::contains("bw.csv")),
        );
    assert!(!out.exists());
}

#[test]
fn missing_file_and_unknown_column_exit_2() {
    bin()
        .args(["icc", "/nonexistent/ratings.csv"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("/nonexistent/ratings.csv"));
    bin()
        .arg("trend")
        .arg(data("trend.csv"))
        .args(["--x", "approach9"])
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("no column named 'approach9'")
                .and(predicate::str::contains("approach2, approach4")),
        );
    bin().arg("bogus").assert().code(2);
}

#[test]
fn trend_reports_the_uncertainty_limit() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(
        dir.path(),
        "t.csv",
        "a2,a4\n1000,1080\n2000,2160\n1500,1620\n",
    );
    bin()
        .arg("trend")
        .arg(&a)
        .args(["--x", "a2", "--threshold", "3400"])
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "uncertainty_limit,3148.1481481481",
        ));
}

#[test]
fn timenorm_peaks_and_dtw_mean_chain() {
    let dir = tempfile::tempdir().unwrap();
    // Two subjects, trials of different durations: time-normalize each, then average.
    let mut files = Vec::new();
    for (s, shifts) in [("s1", [0.02, -0.02]), ("s2", [0.0, 0.01])] {
        let mut text = String::from("time,trial1,trial2\n");
        for i in 0..=150 {
            let t = i as f64 / 100.0;
            let f = |c: f64| 800.0 + 1200.0 * (-((t / 1.5 - 0.5 - c) / 0.14).powi(2)).exp();
            text.push_str(&format!("{t},{},{}\n", f(shifts[0]), f(shifts[1])));
        }
        let raw = write(dir.path(), &format!("{s}.csv"), &text);
        let norm = dir.path().join(format!("{s}_n.csv"));
        bin()
            .arg("timenorm")
            .arg(&raw)
            .args(["-n", "101"])
            .arg("-o")
            .arg(&norm)
            .assert()
            .success();
        files.push(norm);
    }
    let rows = csv_rows(&files[0]);
    assert_eq!(rows.len(), 102);
    assert_eq!(rows[101][0], "100");
    let mean = dir.path().join("mean.csv");
    let svg = dir.path().join("mean.svg");
    bin()
        .arg("dtw-mean")
        .args(&files)
        .arg("-o")
        .arg(&mean)
        .arg("--plot")
        .arg(&svg)
        .assert()
        .success();
    let peaks = dir.path().join("peaks.csv");
    bin()
        .arg("peaks")
        .arg(&mean)
        .arg("-o")
        .arg(&peaks)
        .assert()
        .success();
    let p = csv_rows(&peaks);
    let max: f64 = p[1][1].parse().unwrap();
    assert!((max - 2000.0).abs() < 15.0, "DTW mean peak {max}");
    assert!(svg.exists());
}

#[test]
fn peaks_relative_difference_against_a_reference() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("time,approach1,approach2\n");
    for i in 0..=100 {
        let (a, b) = if i < 50 {
            (1000.0 + i as f64, 1100.0 + i as f64)
        } else {
            (900.0, 990.0)
        };
        text.push_str(&format!("{i},{a},{b}\n"));
    }
    let f = write(dir.path(), "c.csv", &text);
    let out = bin()
        .arg("peaks")
        .arg(&f)
        .args(["--reference", "approach1"])
        .assert()
        .success();
    let s = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let row: Vec<&str> = s
        .lines()
        .find(|l| l.starts_with("approach2"))
        .unwrap()
        .split(',')
        .collect();
    // Lifting maxima 1149 vs 1049; lowering 990 vs 900 (Eq. 4.11).
    assert!((row[7].parse::<f64>().unwrap() - 100.0 * 100.0 / 1049.0).abs() < 1e-9);
    assert!((row[8].parse::<f64>().unwrap() - 10.0).abs() < 1e-9);
}

/// The exit policy (msk-cli): an output that cannot be written exits 1 and
/// leaves no file (bad input exits 2: above; a non-converging fit is the
/// computation failure, which these data do not provoke).
#[test]
fn unwritable_output_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = write(dir.path(), "blocker", "a file, not a folder");
    let out = blocker.join("t.csv");
    bin()
        .arg("test")
        .arg(data("bodyweight.csv"))
        .args(["--standing", "standing", "--y", "linear,standing"])
        .arg("-o")
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicate::str::starts_with("msk-normalize: error: "));
    assert!(!out.exists());
}

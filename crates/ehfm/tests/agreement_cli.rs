//! `msk-ehfm agreement` end to end on generated JRA-like files whose
//! approaches are known multiples of approach 2, and its bad input: a
//! missing approach file, mismatched times, a single task, a missing
//! column exit 2 naming the file and write nothing.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use msk_formats::{write_storage, Precision, Table, WriteOptions};
use msk_normalize::icc::icc_a1;
use predicates::str::contains;

const TRIALS: [&str; 3] = ["t1", "t2", "t3"];
const DT: f64 = 0.01;
const FRAMES: usize = 101;

/// Task `task`'s approach-2 L5/S1 compression at time t (N).
fn base(task: usize, t: f64) -> f64 {
    let a = [900.0, 1300.0, 1700.0][task];
    a * (1.2 + (std::f64::consts::PI * t).sin()) + 150.0 * (3.0 * t).cos()
}

/// Approach k's compression over approach 2's: constant, except approach
/// 5, 1.08 while lifting (t < 0.5) and 1.02 while lowering.
fn scale(approach: u8, t: f64) -> f64 {
    match approach {
        1 => 0.9,
        2 => 1.0,
        3 | 4 => 1.03,
        _ if t < 0.5 => 1.08,
        _ => 1.02,
    }
}

fn compression(task: usize, approach: u8, t: f64) -> f64 {
    scale(approach, t) * base(task, t)
}

/// The resultant is not proportional to the compression, so the ICC of
/// the resultant is not the compression's.
fn resultant(task: usize, approach: u8, t: f64) -> f64 {
    1.1 * compression(task, approach, t) + 40.0 * approach as f64
}

fn time(i: usize) -> f64 {
    i as f64 * DT
}

fn write_jra(path: &Path, task: usize, approach: u8, shift: f64) {
    let mut table = Table::new(
        "Joint Reaction Loads",
        [
            "L5_S1_on_sacrum_in_sacrum_fx",
            "L5_S1_on_sacrum_in_sacrum_resultant",
            "L4_L5_on_lumbar5_in_lumbar5_resultant",
            "L5_S1_compression",
            "L5_S1_shear_x",
            "L4_L5_compression",
        ]
        .map(String::from)
        .to_vec(),
    );
    for i in 0..FRAMES {
        let t = time(i);
        let c = compression(task, approach, t);
        let r = resultant(task, approach, t);
        table
            .push_row(t + shift, &[-0.3 * c, r, 0.9 * r, c, 0.2 * c, 0.9 * c])
            .unwrap();
    }
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let options = WriteOptions {
        precision: Precision::RoundTrip,
    };
    write_storage(path, &table, &options).unwrap();
}

fn jra_path(dir: &Path, trial: &str, approach: u8) -> PathBuf {
    dir.join(trial).join(format!("a{approach}")).join("jra.sto")
}

fn generate(dir: &Path) {
    for (task, trial) in TRIALS.iter().enumerate() {
        for approach in 1..=5 {
            write_jra(&jra_path(dir, trial, approach), task, approach, 0.0);
        }
    }
}

fn command(dir: &Path, out: &Path, trials: &str) -> Command {
    let mut c = Command::cargo_bin("msk-ehfm").unwrap();
    c.args(["agreement", "--trials", trials])
        .arg("--dir")
        .arg(dir)
        .arg("--out")
        .arg(out.join("trends.csv"))
        .arg("--icc")
        .arg(out.join("icc.csv"))
        .arg("--limits")
        .arg(out.join("limits.csv"))
        .arg("--markdown")
        .arg(out.join("agreement.md"));
    c
}

/// A CSV as rows of header -> value.
fn rows(path: &Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap()
}

fn find<'a>(
    rows: &'a [HashMap<String, String>],
    keys: &[(&str, &str)],
) -> &'a HashMap<String, String> {
    let mut hits = rows
        .iter()
        .filter(|r| keys.iter().all(|(k, v)| r[*k] == *v));
    let hit = hits.next().unwrap_or_else(|| panic!("no row {keys:?}"));
    assert!(hits.next().is_none(), "several rows {keys:?}");
    hit
}

#[test]
fn slopes_icc_and_safe_limits_of_generated_tasks() {
    let dir = tempfile::tempdir().unwrap();
    generate(dir.path());
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    command(dir.path(), &out, "t1,t2,t3")
        .assert()
        .success()
        .stdout(contains("Table D.2"));

    // Trend lines: exact slopes on the halves; on the whole cycle
    // approach 5's is Σ s x² / Σ x².
    let trends = rows(&out.join("trends.csv"));
    // 3 tasks x 2 joints x 3 segments x 4 y approaches.
    assert_eq!(trends.len(), 72);
    for r in &trends {
        assert_eq!(
            (r["x_approach"].as_str(), r["quantity"].as_str()),
            ("2", "compression")
        );
        let y: u8 = r["y_approach"].parse().unwrap();
        let segment = r["segment"].as_str();
        let slope = num(r, "slope");
        if y == 5 && segment == "cycle" {
            assert!(num(r, "r_squared_uncentred") < 1.0 - 1e-5);
            continue;
        }
        let t = if segment == "lowering" { 0.9 } else { 0.1 };
        assert!((slope - scale(y, t)).abs() < 1e-12, "{r:?}");
        assert!((num(r, "r_squared_uncentred") - 1.0).abs() < 1e-12, "{r:?}");
        assert!(num(r, "slope_ci_high") - num(r, "slope_ci_low") < 1e-9);
        assert_eq!(r["differs_from_1"], "true");
        // The frame at the midpoint (t = 0.5) is in neither half.
        let n = match segment {
            "cycle" => FRAMES,
            _ => FRAMES / 2,
        };
        assert_eq!(r["n"], n.to_string());
    }
    for (task, trial) in TRIALS.iter().enumerate() {
        let (mut sxx, mut sxy) = (0.0, 0.0);
        for i in 0..FRAMES {
            let x = base(task, time(i));
            sxx += x * x;
            sxy += x * compression(task, 5, time(i));
        }
        let r = find(
            &trends,
            &[
                ("trial", trial),
                ("joint", "L4_L5"),
                ("segment", "cycle"),
                ("y_approach", "5"),
            ],
        );
        assert!((num(r, "slope") - sxy / sxx).abs() < 1e-12, "{r:?}");
        let ci = [num(r, "slope_ci_low"), num(r, "slope_ci_high")];
        assert!(ci[0] < sxy / sxx && sxy / sxx < ci[1]);
    }

    // Table D.2: approach 5 lifting (1.08), approaches 3 and 4 lowering
    // (1.03, the first of the tie), for every task and over all tasks.
    let limits = rows(&out.join("limits.csv"));
    assert_eq!(limits.len(), 4 * 2 * 3);
    for trial in TRIALS.iter().copied().chain(["all"]) {
        for joint in ["L5_S1", "L4_L5"] {
            let key = |s| [("trial", trial), ("joint", joint), ("segment", s)];
            let lift = find(&limits, &key("lifting"));
            assert_eq!(lift["approach"], "5");
            assert!((num(lift, "max_slope") - 1.08).abs() < 1e-12);
            assert!((num(lift, "adjusted_limit_N") - 3400.0 / 1.08).abs() < 1e-9);
            let lower = find(&limits, &key("lowering"));
            assert_eq!(lower["approach"], "3");
            assert!((num(lower, "adjusted_limit_N") - 3400.0 / 1.03).abs() < 1e-9);
        }
    }

    // ICC(A,1) of the resultant's frame maximum and mean, tasks x approaches.
    let icc = rows(&out.join("icc.csv"));
    assert_eq!(icc.len(), 4);
    for (statistic, summary) in [
        (
            "max",
            (|v: &[f64]| v.iter().copied().fold(f64::MIN, f64::max)) as fn(&[f64]) -> f64,
        ),
        ("mean", |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64),
    ] {
        let raters: Vec<Vec<f64>> = (1..=5u8)
            .map(|a| {
                (0..3)
                    .map(|task| {
                        let v: Vec<f64> =
                            (0..FRAMES).map(|i| resultant(task, a, time(i))).collect();
                        summary(&v)
                    })
                    .collect()
            })
            .collect();
        let want = icc_a1(&raters, 0.05).unwrap();
        let r = find(&icc, &[("joint", "L5_S1"), ("statistic", statistic)]);
        assert_eq!(r["quantity"], "resultant");
        assert!(
            (num(r, "icc_a1") - want.icc).abs() < 1e-12,
            "{r:?} vs {want:?}"
        );
        assert!((num(r, "ci_low") - want.ci_low).abs() < 1e-12);
        assert!((num(r, "ci_high") - want.ci_high).abs() < 1e-12);
        assert!(want.icc > 0.5 && want.icc < 1.0, "{want:?}");
        assert_eq!((r["tasks"].as_str(), r["approaches"].as_str()), ("3", "5"));
        // The per-task values it came from.
        assert!((num(r, "value_t2_a4") - raters[3][1]).abs() < 1e-9);
        // Consistency ignores approach 1's 10 % offset: above ICC(A,1).
        assert!(num(r, "icc_c1") > want.icc);
    }
    let md = std::fs::read_to_string(out.join("agreement.md")).unwrap();
    assert!(md.contains("1.080 (a5) 3148"), "{md}");
}

#[test]
fn another_reference_approach_and_joint_selection() {
    let dir = tempfile::tempdir().unwrap();
    generate(dir.path());
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    command(dir.path(), &out, "t1,t3")
        .args(["--reference-approach", "1", "--limit-approaches", "5"])
        .args(["--joint", "L5_S1", "--limit", "3000"])
        .assert()
        .success();
    let trends = rows(&out.join("trends.csv"));
    // 2 tasks x 1 joint x 3 segments x 4 y approaches, all on approach 1.
    assert_eq!(trends.len(), 24);
    assert!(trends
        .iter()
        .all(|r| r["x_approach"] == "1" && r["joint"] == "L5_S1"));
    let limits = rows(&out.join("limits.csv"));
    let lift = find(&limits, &[("trial", "all"), ("segment", "lifting")]);
    // Approach 5 lifting over approach 1: 1.08 / 0.9.
    assert_eq!(lift["approach"], "5");
    assert!((num(lift, "max_slope") - 1.2).abs() < 1e-12);
    assert!((num(lift, "adjusted_limit_N") - 2500.0).abs() < 1e-9);
}

#[test]
fn bad_input_exits_2_naming_the_file_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    generate(dir.path());
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let nothing_written = || {
        assert_eq!(
            std::fs::read_dir(&out).unwrap().count(),
            0,
            "nothing written"
        );
    };

    // Fewer than 2 tasks for the ICC.
    command(dir.path(), &out, "t1")
        .assert()
        .code(2)
        .stderr(contains("needs at least 2 tasks, got 1 (`t1`)"));
    nothing_written();

    // A joint the files lack.
    command(dir.path(), &out, "t1,t2")
        .args(["--joint", "L1_L2"])
        .assert()
        .code(2)
        .stderr(contains("t1/a1/jra.sto"))
        .stderr(contains("L1_L2"));
    nothing_written();

    // Mismatched times: t3's approach 5 sampled 3 ms later.
    write_jra(&jra_path(dir.path(), "t3", 5), 2, 5, 0.003);
    command(dir.path(), &out, "t1,t2,t3")
        .assert()
        .code(2)
        .stderr(contains("t3/a5/jra.sto"))
        .stderr(contains("must share their time samples"));
    nothing_written();

    // A missing approach file.
    std::fs::remove_file(jra_path(dir.path(), "t2", 4)).unwrap();
    command(dir.path(), &out, "t1,t2")
        .assert()
        .code(2)
        .stderr(contains("t2/a4/jra.sto"))
        .stderr(contains("approach 4 on task `t2`"));
    nothing_written();

    // D.2 approaches that were not run.
    command(dir.path(), &out, "t1,t3")
        .args(["--approaches", "1,2", "--limit-approaches", "3"])
        .assert()
        .code(2)
        .stderr(contains(
            "table D.2's approach 3 is not among the approaches",
        ));
    nothing_written();
}

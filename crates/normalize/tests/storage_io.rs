//! `.sto`/`.mot` in and out through the model crate's storage module.

use assert_cmd::Command;
use msk_normalize::io::{read_table, write_table};
use std::path::Path;

const JRA: &str = "JointReaction\nversion=1\nnRows=5\nnColumns=3\ninDegrees=no\nendheader\n\
time\tL1_L2_on_L1_in_L1_fx\tL1_L2_on_L1_in_L1_fy\n\
0.0\t10\t-500\n0.1\t12\t-900\n0.2\t15\t-1400\n0.3\t11\t-1000\n0.4\t9\t-600\n";

#[test]
fn storage_table_reads_with_time_first_and_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("jra.sto");
    std::fs::write(&p, JRA).unwrap();
    let t = read_table(&p).unwrap();
    assert_eq!(
        t.labels,
        ["time", "L1_L2_on_L1_in_L1_fx", "L1_L2_on_L1_in_L1_fy"]
    );
    assert_eq!(
        t.column("L1_L2_on_L1_in_L1_fy").unwrap(),
        [-500.0, -900.0, -1400.0, -1000.0, -600.0]
    );
    let q = dir.path().join("copy.sto");
    write_table(&q, &t).unwrap();
    let back = read_table(&q).unwrap();
    assert_eq!(back.columns, t.columns);
}

#[test]
fn timenorm_reads_and_writes_sto() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("jra.sto");
    std::fs::write(&p, JRA).unwrap();
    let out = dir.path().join("norm.sto");
    Command::cargo_bin("msk-normalize")
        .unwrap()
        .arg("timenorm")
        .arg(&p)
        .args(["-n", "9", "--columns", "L1_L2_on_L1_in_L1_fy"])
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let t = read_table(&out).unwrap();
    assert_eq!(t.rows(), 9);
    assert_eq!(t.column("time").unwrap()[8], 100.0);
    // Halfway between 0.1 s (-900) and 0.2 s (-1400) at 37.5 %.
    assert!((t.column("L1_L2_on_L1_in_L1_fy").unwrap()[3] + 1150.0).abs() < 1e-9);
}

#[test]
fn malformed_sto_is_bad_input_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.sto");
    std::fs::write(&p, JRA.replace("-1400", "oops")).unwrap();
    Command::cargo_bin("msk-normalize")
        .unwrap()
        .arg("peaks")
        .arg(&p)
        .assert()
        .code(2)
        .stderr(predicates::str::contains("bad.sto:"));
    assert!(!Path::new(&dir.path().join("out.csv")).exists());
}

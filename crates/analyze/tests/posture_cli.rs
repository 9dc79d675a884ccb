//! `msk-model posture` as the study-3 workflow calls it: a static motion of
//! every coordinate, the split on stdout; bad input refused with exit code
//! 2 and no output file.

use assert_cmd::Command;
use msk_test_support::cli::fixture;

#[test]
fn writes_a_static_motion_of_every_coordinate() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("flex60.mot");
    let model = fixture("models/lifting_75kg.osim");
    let run = Command::cargo_bin("msk-model")
        .unwrap()
        .args(["posture", "--flexion", "60", "--model"])
        .arg(&model)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let stdout = String::from_utf8_lossy(&run.get_output().stdout).to_string();
    assert!(
        stdout.starts_with("flexion 60 deg: ratio 1.839450"),
        "{stdout}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("inDegrees=yes"), "{text}");
    let header = text
        .lines()
        .skip_while(|l| *l != "endheader")
        .nth(1)
        .unwrap();
    let labels: Vec<&str> = header.split('\t').collect();
    assert_eq!(labels.len(), 1 + 41, "time and the model's 41 coordinates");
    let rows: Vec<&str> = text
        .lines()
        .skip_while(|l| *l != "endheader")
        .skip(2)
        .collect();
    assert_eq!(rows.len(), 6);
    let values = |r: &str| -> Vec<f64> {
        r.split('\t')
            .skip(1)
            .map(|v| v.trim().parse().unwrap())
            .collect()
    };
    assert!(
        rows.iter().all(|r| values(r) == values(rows[0])),
        "static rows"
    );
    let col = |name: &str| labels.iter().position(|l| *l == name).unwrap() - 1;
    let v = values(rows[0]);
    // Pelvis flexion is negative pelvis_tilt; the hips follow it.
    assert!(
        (v[col("pelvis_tilt")] + 21.130856).abs() < 1e-6,
        "{}",
        v[col("pelvis_tilt")]
    );
    assert!((v[col("hip_flexion_r")] - 21.130856).abs() < 1e-6);
    // The coupled levels as the couplers say: L1/L2 = 2.04 L5/S1.
    assert!((v[col("L1_L2_FE")] - 2.04 * v[col("L5_S1_FE")]).abs() < 1e-8);
}

#[test]
fn bad_input_is_refused_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.mot");
    let model = fixture("models/lifting_75kg.osim");
    for args in [
        vec!["--flexion", "NaN"],
        vec!["--flexion", "400"],
        vec!["--flexion", "30", "--frames", "0"],
    ] {
        Command::cargo_bin("msk-model")
            .unwrap()
            .arg("posture")
            .args(&args)
            .arg("--model")
            .arg(&model)
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2);
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    Command::cargo_bin("msk-model")
        .unwrap()
        .args(["posture", "--flexion", "30", "--model"])
        .arg(dir.path().join("missing.osim"))
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
}

//! Acceptance 7 and the happy path of the command line: bad input names
//! what is missing, exits 2 and writes nothing; approach 1 writes merged
//! ExternalLoads that read back.

mod support;

use assert_cmd::Command;
use msk_formats::{read_external_loads, read_storage, read_trc, write_trc};
use predicates::str::contains;

fn base(sub: &str, model: &str, markers: &std::path::Path, out: &std::path::Path) -> Command {
    let f = support::fixtures();
    let mut c = Command::cargo_bin("msk-ehfm").unwrap();
    c.arg(sub)
        .arg("--model")
        .arg(f.join(format!("models/{model}")))
        .arg("--markers")
        .arg(markers)
        .arg("--out")
        .arg(out);
    c
}

#[test]
fn bad_input_exits_2_naming_what_is_missing_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let trc = support::fixtures().join("trials/stoop_natural_markers.trc");
    // Box marker missing.
    let mut t = read_trc(&trc).unwrap();
    let k = t.marker_index("BOX_FTR").unwrap();
    let n = t.nmarkers();
    t.positions = t
        .positions
        .chunks(n)
        .flat_map(|f| {
            f.iter()
                .enumerate()
                .filter(|(j, _)| *j != k)
                .map(|(_, p)| *p)
        })
        .collect();
    t.marker_names.remove(k);
    let short = dir.path().join("short.trc");
    write_trc(&short, &t).unwrap();
    base("approach5", "lifting_75kg.osim", &short, &out)
        .assert()
        .code(2)
        .stderr(contains("BOX_FTR"));
    // The welded approaches need every box marker too.
    base("approach3", "lifting_75kg.osim", &short, &out)
        .arg("--coordinates")
        .arg(support::fixtures().join("trials/stoop_natural_coordinates.mot"))
        .assert()
        .code(2)
        .stderr(contains("box marker(s) BOX_FTR not in the marker file"));
    // Hands not in the model.
    base("approach1", "trunk_2joint_12muscle.osim", &trc, &out)
        .assert()
        .code(2)
        .stderr(contains("hand body `hand_r` not found"));
    // Threshold never crossed.
    base("cycle", "lifting_75kg.osim", &trc, &out)
        .args(["--threshold", "1000"])
        .assert()
        .code(2)
        .stderr(contains("never crosses the threshold 1000"));
    assert!(!out.exists(), "nothing written");
    // compare: an approach that was not run.
    let table = dir.path().join("compare.csv");
    Command::cargo_bin("msk-ehfm")
        .unwrap()
        .args([
            "compare",
            "--trial",
            "x",
            "--approaches",
            "1,3",
            "--window",
            "1",
            "2",
        ])
        .arg("--dir")
        .arg(dir.path())
        .arg("--out")
        .arg(&table)
        .assert()
        .code(2)
        .stderr(contains("a1/jra.sto"));
    assert!(!table.exists(), "nothing written");
}

#[test]
fn approach1_writes_merged_loads_with_half_the_weight_per_hand() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a1");
    let f = support::fixtures();
    base(
        "approach1",
        "lifting_75kg.osim",
        &f.join("trials/stoop_natural_markers.trc"),
        &out,
    )
    .arg("--grf")
    .arg(f.join("trials/stoop_natural_grf.xml"))
    .assert()
    .success()
    .stdout(contains("handling"));
    let loads = read_external_loads(&out.join("external_loads.xml")).unwrap();
    assert_eq!(loads.forces.len(), 4);
    let table = read_storage(&loads.datafile).unwrap();
    let fy = table.column_index("hand_r_force_vy").unwrap();
    let grf = table.column_index("r_ground_force_vy").unwrap();
    let e = support::events("stoop_natural");
    let on = e["hand_threshold_crossings_s"]["lift"][0].as_f64().unwrap();
    let off = e["hand_threshold_crossings_s"]["lowering"][1]
        .as_f64()
        .unwrap();
    for i in 0..table.nrows() {
        let t = table.time[i];
        let v = table.row(i)[fy];
        if t > on + 0.02 && t < off - 0.02 {
            assert!((v + 5.0 * 9.80665).abs() < 1e-9, "t {t}: {v}");
        } else if t < on - 0.02 || t > off + 0.02 {
            assert_eq!(v, 0.0, "t {t}");
        }
        assert!(table.row(i)[grf] > 0.0);
    }
}

/// The exit policy (msk-cli): an output folder that cannot be created exits
/// 1 and leaves nothing; bad input exits 2 (above). A computation failure
/// needs a solver that does not converge on valid input, which the fixture
/// trials do not provoke.
#[test]
fn unwritable_output_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = msk_test_support::cli::unwritable_output(dir.path(), "a1");
    let f = support::fixtures();
    base(
        "approach1",
        "lifting_75kg.osim",
        &f.join("trials/stoop_natural_markers.trc"),
        &out,
    )
    .arg("--grf")
    .arg(f.join("trials/stoop_natural_grf.xml"))
    .assert()
    .code(1)
    .stderr(contains("msk-ehfm: error:"));
    assert!(!out.exists());
}

//! Exit codes of `msk-uncertainty` on bad input (2, nothing written).

use std::path::{Path, PathBuf};

use assert_cmd::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn base(out: &Path) -> Command {
    with_model(&root().join("fixtures/models/lifting_75kg.osim"), out)
}

fn with_model(model: &Path, out: &Path) -> Command {
    let r = root();
    let mut c = Command::cargo_bin("msk-uncertainty").unwrap();
    c.arg("--model")
        .arg(model)
        .arg("--markers")
        .arg(r.join("fixtures/trials/stoop_natural_markers.trc"))
        .arg("--grf")
        .arg(r.join("fixtures/trials/stoop_natural_grf.xml"))
        .arg("--actuators")
        .arg(r.join("tools/pipeline/residual_actuators.xml"))
        .arg("--out-dir")
        .arg(out);
    c
}

fn assert_bad_input(mut c: Command, out: &Path, words: &str) {
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(err.starts_with("msk-uncertainty: error: "), "{err}");
    assert!(err.contains(words), "{err}");
    assert!(
        !out.exists() || std::fs::read_dir(out).unwrap().next().is_none(),
        "something was written"
    );
}

#[test]
fn an_unknown_source_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut c = base(&out);
    c.args(["--sources", "markers,weather"]);
    assert_bad_input(c, &out, "unknown source \"weather\"");
}

#[test]
fn a_malformed_spread_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut c = base(&out);
    c.args(["--spread", "cutoff_hz=8:4"]);
    assert_bad_input(c, &out, "LO above HI");
}

#[test]
fn a_missing_model_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let c = with_model(&tmp.path().join("absent.osim"), &out);
    assert_bad_input(c, &out, "absent.osim");
}

#[test]
fn an_approach_that_does_not_exist_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut c = base(&out);
    c.args(["--approach", "6"]);
    assert_bad_input(c, &out, "--approach");
}

#[test]
fn a_q_range_reaching_zero_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut c = base(&out);
    c.args(["--spread", "scso_q=0:5"]);
    assert_bad_input(c, &out, "q must be > 0");
}

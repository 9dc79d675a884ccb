//! Bad inputs of `msk-ik` that must not cost data: an output that is one of
//! the inputs is refused (exit 2) before anything is computed, and every
//! file of the run's folder stays as it was.

use assert_cmd::Command;
use msk_test_support::cli::{copy_fixture, Snapshot};
use predicates::str::contains;

fn ik(dir: &std::path::Path) -> Command {
    let mut c = Command::cargo_bin("msk-ik").unwrap();
    c.current_dir(dir)
        .args(["--model", "model.osim", "--markers", "in.trc"])
        .args(["--time", "0", "0.05"]);
    c
}

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture("models/lifting_75kg.osim", dir.path(), "model.osim");
    copy_fixture("trials/stoop_natural_markers.trc", dir.path(), "in.trc");
    dir
}

#[test]
fn out_equal_to_the_markers_is_refused() {
    let dir = setup();
    let before = Snapshot::of_dir(dir.path());
    ik(dir.path())
        .args(["--out", "in.trc"])
        .assert()
        .code(2)
        .stderr(contains(
            "msk-ik: error: --out in.trc is also the input --markers;",
        ));
    before.assert_unchanged(dir.path());
}

#[test]
fn out_naming_the_markers_by_another_path_is_refused() {
    let dir = setup();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let before = Snapshot::of_dir(dir.path());
    ik(dir.path())
        .args(["--out", "sub/../in.trc"])
        .assert()
        .code(2)
        .stderr(contains("is also the input --markers"));
    before.assert_unchanged(dir.path());
}

#[cfg(unix)]
#[test]
fn out_through_a_symlink_to_the_markers_is_refused() {
    let dir = setup();
    std::os::unix::fs::symlink(dir.path().join("in.trc"), dir.path().join("link.mot")).unwrap();
    let before = Snapshot::of_dir(dir.path());
    ik(dir.path())
        .args(["--out", "link.mot"])
        .assert()
        .code(2)
        .stderr(contains("--out link.mot is also the input --markers"));
    before.assert_unchanged(dir.path());
}

#[test]
fn a_report_equal_to_the_model_is_refused() {
    let dir = setup();
    let before = Snapshot::of_dir(dir.path());
    ik(dir.path())
        .args(["--out", "ik.mot", "--marker-errors", "model.osim"])
        .assert()
        .code(2)
        .stderr(contains(
            "--marker-errors model.osim is also the input --model",
        ));
    before.assert_unchanged(dir.path());
}

#[test]
fn two_outputs_on_one_file_are_refused() {
    let dir = setup();
    let before = Snapshot::of_dir(dir.path());
    ik(dir.path())
        .args(["--out", "ik.mot", "--marker-locations", "ik.mot"])
        .assert()
        .code(2)
        .stderr(contains("are the same file"));
    before.assert_unchanged(dir.path());
}

#[test]
fn too_few_markers_for_the_coordinates_are_named() {
    let dir = setup();
    std::fs::write(
        dir.path().join("tasks.xml"),
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<IKTaskSet name="two">
		<objects>
			<IKMarkerTask name="C7"><apply>true</apply><weight>1</weight></IKMarkerTask>
			<IKMarkerTask name="T10"><apply>true</apply><weight>1</weight></IKMarkerTask>
		</objects>
	</IKTaskSet>
</OpenSimDocument>
"#,
    )
    .unwrap();
    ik(dir.path())
        .args(["--tasks", "tasks.xml", "--out", "ik.mot"])
        .assert()
        .stderr(contains(
            "in.trc: 2 marker task(s) and 0 coordinate task(s) fix at most 6",
        ));
}

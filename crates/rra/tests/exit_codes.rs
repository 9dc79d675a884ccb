//! msk-rra's exit policy: 2 for bad input (nothing written), 1 for a run
//! that fails (a diverging tracking: the error names time and
//! coordinate, nothing written) or an output that cannot be written, 0
//! for success.

use std::path::Path;

use assert_cmd::Command;
use msk_test_support::cli::unwritable_output;
use predicates::prelude::*;
use predicates::str::contains;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const MODEL: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="slider">
    <gravity>0 -9.80665 0</gravity>
    <BodySet><objects>
      <Body name="block"><mass>2</mass><mass_center>0 0 0</mass_center><inertia>0.1 0.1 0.1 0 0 0</inertia></Body>
    </objects></BodySet>
    <JointSet><objects>
      <SliderJoint name="slide">
        <socket_parent_frame>ground_offset</socket_parent_frame>
        <socket_child_frame>block_offset</socket_child_frame>
        <coordinates><Coordinate name="x"><default_value>0</default_value></Coordinate></coordinates>
        <frames>
          <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent><translation>0 0 0</translation><orientation>0 0 1.5707963267949</orientation></PhysicalOffsetFrame>
          <PhysicalOffsetFrame name="block_offset"><socket_parent>/bodyset/block</socket_parent><translation>0 0 0</translation><orientation>0 0 1.5707963267949</orientation></PhysicalOffsetFrame>
        </frames>
      </SliderJoint>
    </objects></JointSet>
    <ForceSet><objects>
      <CoordinateActuator name="push"><coordinate>x</coordinate><optimal_force>10</optimal_force><min_control>-1000</min_control><max_control>1000</max_control></CoordinateActuator>
    </objects></ForceSet>
  </Model>
</OpenSimDocument>
"#;

const TASKS: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="30000"><CMC_TaskSet name="t"><objects>
  <CMC_Joint name="x"><on>true</on><weight>1</weight><active>true false false</active><kp>100</kp><kv>20</kv><coordinate>x</coordinate></CMC_Joint>
</objects></CMC_TaskSet></OpenSimDocument>
"#;

fn kinematics(dir: &Path) -> std::path::PathBuf {
    let mut s = String::from(
        "motion\nversion=1\nnRows=101\nnColumns=2\ninDegrees=no\nendheader\ntime\tx\n",
    );
    for i in 0..=100 {
        let t = i as f64 * 0.01;
        s.push_str(&format!("{t}\t{}\n", 0.1 * (3.0 * t).sin()));
    }
    write(dir, "q.mot", &s)
}

fn cmd(dir: &Path, extra: &[&str]) -> Command {
    cmd_to(dir, &dir.join("out"), extra)
}

fn cmd_to(dir: &Path, results: &Path, extra: &[&str]) -> Command {
    let mut c = Command::cargo_bin("msk-rra").unwrap();
    c.arg("--model")
        .arg(dir.join("m.osim"))
        .arg("--kinematics")
        .arg(dir.join("q.mot"))
        .arg("--tasks")
        .arg(dir.join("tasks.xml"))
        .arg("--results")
        .arg(results)
        .arg("--time")
        .arg("0.1")
        .arg("0.9")
        .args(extra);
    c
}

#[test]
fn success_bad_input_and_failure() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "m.osim", MODEL);
    write(d, "tasks.xml", TASKS);
    kinematics(d);
    cmd(d, &[]).assert().success();
    for f in ["q", "u", "dudt"] {
        assert!(d.join(format!("out/rra_Kinematics_{f}.sto")).exists());
    }
    assert!(d.join("out/rra_pErr.sto").exists() && d.join("out/rra_avgResiduals.txt").exists());
    std::fs::remove_dir_all(d.join("out")).unwrap();
    // Bad input: an unknown body to adjust.
    cmd(d, &["--adjust-com-body", "nope"])
        .assert()
        .code(2)
        .stderr(contains("msk-rra: error:").and(contains("nope")));
    assert!(!d.join("out").exists());
    // An output that cannot be written: exit 1, nothing left behind.
    let blocked = unwritable_output(d, "out");
    cmd_to(d, &blocked, &[])
        .assert()
        .code(1)
        .stderr(contains("msk-rra: error:"));
    assert!(!blocked.exists());
    // A missing file.
    Command::cargo_bin("msk-rra")
        .unwrap()
        .args([
            "--model",
            "missing.osim",
            "--kinematics",
            "q.mot",
            "--tasks",
            "t.xml",
        ])
        .assert()
        .code(2);
    // A failed run: the actuator is bounded far below what gravity needs
    // (a constraints file), the block falls and the tracking diverges.
    write(
        d,
        "c.xml",
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="20302"><ControlSet name="c"><objects>
  <ControlLinear name="push.excitation"><default_min>-0.01</default_min><default_max>0.01</default_max></ControlLinear>
</objects></ControlSet></OpenSimDocument>
"#,
    );
    cmd(d, &["--constraints", d.join("c.xml").to_str().unwrap()])
        .assert()
        .code(1)
        .stderr(contains("msk-rra: error: time").and(contains("coordinate x")));
    assert!(!d.join("out").exists());
}

#[test]
fn msk_rra_help_and_version_describe_msk_rra() {
    msk_test_support::cli::assert_help_and_version(
        std::path::Path::new(env!("CARGO_BIN_EXE_msk-rra")),
        "msk-rra",
        "Residual reduction",
    );
}

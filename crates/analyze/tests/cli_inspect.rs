//! `msk-model inspect` as a user calls it: counts of the reference models
//! through `--json`, and bad models rejected with exit code 2.

use assert_cmd::Command;
use msk_test_support::reference::reference_file;
use serde_json::Value;

fn inspect_json(path: &std::path::Path) -> Value {
    let output = Command::cargo_bin("msk-model")
        .expect("binary built")
        .args(["inspect", "--json"])
        .arg(path)
        .output()
        .expect("ran");
    assert!(
        output.status.success(),
        "inspect {} failed: {}",
        path.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("valid JSON")
}

fn count(summary: &Value, key: &str) -> u64 {
    summary["counts"][key]
        .as_u64()
        .unwrap_or_else(|| panic!("counts.{key} missing in {summary}"))
}

#[test]
fn reference_model_counts() {
    // (model, coordinates, locked, muscles, couplers) from issue 2's acceptance.
    let cases = [
        (
            "opensim-models/gait2354/gait2354_simbody.osim",
            23,
            None,
            54,
            None,
        ),
        ("opensim-models/arm26/arm26.osim", 2, None, 6, None),
        (
            "opensim-models/rajagopal/Rajagopal2016.osim",
            39,
            None,
            80,
            None,
        ),
        (
            "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
            171,
            Some(54),
            520,
            None,
        ),
        (
            "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
            62,
            None,
            318,
            Some(20),
        ),
    ];
    for (relative, coordinates, locked, muscles, couplers) in cases {
        let Some(path) = reference_file("reference_model_counts", relative) else {
            return;
        };
        let summary = inspect_json(&path);
        assert_eq!(count(&summary, "coordinates"), coordinates, "{relative}");
        assert_eq!(count(&summary, "muscles"), muscles, "{relative}");
        if let Some(locked) = locked {
            assert_eq!(count(&summary, "locked_coordinates"), locked, "{relative}");
        }
        if let Some(couplers) = couplers {
            assert_eq!(
                count(&summary, "coupler_constraints"),
                couplers,
                "{relative}"
            );
        }
        assert_eq!(
            summary["coordinates"].as_array().map(Vec::len),
            Some(coordinates as usize)
        );
        assert!(summary["opensim_version"]
            .as_u64()
            .is_some_and(|v| v >= 10900));
    }
}

#[test]
fn every_reference_model_inspects() {
    let Some(dir) = msk_test_support::reference::reference_dir("every_reference_model_inspects")
    else {
        return;
    };
    let mut stack = vec![dir];
    let mut seen = 0;
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("readable folder") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "osim") {
                let summary = inspect_json(&path);
                assert!(count(&summary, "bodies") >= 1, "{}", path.display());
                seen += 1;
            }
        }
    }
    assert!(seen >= 28, "only {seen} models found");
}

#[test]
fn text_report_names_joint_classes() {
    let Some(path) = reference_file(
        "text_report_names_joint_classes",
        "opensim-models/arm26/arm26.osim",
    ) else {
        return;
    };
    let output = Command::cargo_bin("msk-model")
        .expect("binary built")
        .arg("inspect")
        .arg(&path)
        .output()
        .expect("ran");
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.contains("2 coordinates"), "{text}");
    assert!(text.contains("r_shoulder_elev"), "{text}");
    assert!(
        text.contains("CustomJoint") || text.contains("PinJoint"),
        "{text}"
    );
}

#[test]
fn broken_models_exit_2_naming_file_and_line() {
    let bad = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../formats/tests/data/bad");
    let mut checked = 0;
    for entry in std::fs::read_dir(&bad).expect("bad corpus present") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "osim") {
            continue;
        }
        let output = Command::cargo_bin("msk-model")
            .expect("binary built")
            .arg("inspect")
            .arg(&path)
            .output()
            .expect("ran");
        assert_eq!(output.status.code(), Some(2), "{}", path.display());
        let stderr = String::from_utf8_lossy(&output.stderr);
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        assert!(
            stderr.starts_with("msk-model: error: ") && stderr.contains(&format!("{name}:")),
            "{}: {stderr}",
            path.display()
        );
        assert!(
            output.stdout.is_empty(),
            "nothing on stdout for a bad model"
        );
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} broken models");
}

#[test]
fn usage_errors_exit_2() {
    Command::cargo_bin("msk-model")
        .expect("binary built")
        .args(["inspect"])
        .assert()
        .code(2);
    Command::cargo_bin("msk-model")
        .expect("binary built")
        .args(["no-such-command"])
        .assert()
        .code(2);
    Command::cargo_bin("msk-model")
        .expect("binary built")
        .args(["inspect", "/no/such/model.osim"])
        .assert()
        .code(2);
}

#[test]
fn json_reports_every_property_under_opensims_names() {
    let dir = tempfile::tempdir().expect("temp dir");
    let model = dir.path().join("m.osim");
    std::fs::write(
        &model,
        r#"<OpenSimDocument Version="40000"><Model name="m">
<defaults><CoordinateActuator name="default"><optimal_force>300</optimal_force></CoordinateActuator></defaults>
<BodySet><objects><Body name="b"><mass>2</mass><mass_center>0 0.1 0</mass_center><inertia>0.1 0.2 0.3 0.01 0.02 0.03</inertia></Body></objects></BodySet>
<JointSet><objects><PinJoint name="j"><socket_parent_frame>g_offset</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>
<coordinates><Coordinate name="q"><default_speed_value>0.5</default_speed_value></Coordinate></coordinates>
<frames><PhysicalOffsetFrame name="g_offset"><socket_parent>/ground</socket_parent><translation>0 1 0</translation></PhysicalOffsetFrame></frames>
</PinJoint></objects></JointSet>
<ForceSet><objects>
<Thelen2003Muscle name="t"><KshapeActive>0.5</KshapeActive><GeometryPath name="path"><PathPointSet><objects>
<PathPoint name="p1"><socket_parent_frame>/ground</socket_parent_frame></PathPoint>
<PathPoint name="p2"><socket_parent_frame>/bodyset/b</socket_parent_frame></PathPoint>
</objects></PathPointSet></GeometryPath></Thelen2003Muscle>
<CoordinateActuator name="ca"><coordinate>q</coordinate></CoordinateActuator>
</objects></ForceSet></Model></OpenSimDocument>"#,
    )
    .expect("write");
    let summary = inspect_json(&model);
    let body = &summary["bodies"][1];
    assert_eq!(
        body["inertia"],
        serde_json::json!([0.1, 0.2, 0.3, 0.01, 0.02, 0.03])
    );
    let joint = &summary["joints"][0];
    assert_eq!(joint["parent_frame"]["body"], "ground");
    assert_eq!(
        joint["parent_frame"]["translation"],
        serde_json::json!([0.0, 1.0, 0.0])
    );
    assert_eq!(summary["coordinates"][0]["default_speed_value"], 0.5);
    let muscle = &summary["muscles"][0];
    assert_eq!(muscle["class"], "Thelen2003Muscle");
    assert_eq!(muscle["min_control"], 0.01);
    assert_eq!(muscle["max_control"], 1.0);
    assert_eq!(muscle["max_isometric_force"], 1000.0);
    assert_eq!(muscle["parameters"]["KshapeActive"], 0.5);
    assert_eq!(muscle["parameters"]["KshapePassive"], 5.0);
    assert_eq!(muscle["parameters"]["activation_time_constant"], 0.015);
    assert_eq!(muscle["properties"]["ignore_activation_dynamics"], "false");
    assert_eq!(muscle["path"]["points"][1]["body"], "b");
    let actuator = &summary["other_forces"][0];
    assert_eq!(actuator["optimal_force"], 300.0, "from <defaults>");
    assert_eq!(actuator["min_control"], "-Inf");
    assert_eq!(actuator["max_control"], "Inf");
    assert_eq!(actuator["coordinate"], "q");
}

//! Every file msk-scso writes records the run's settings as msk-so does
//! (`msk_*` header keys, which msk-jra compares with its own), and its force
//! file has msk-so's (OpenSim's) columns: the actuators, then each external
//! force's record values.

mod common;
use assert_cmd::Command;

#[test]
fn every_output_records_the_settings_and_the_force_file_has_opensims_columns() {
    let r = common::root();
    let dir = tempfile::tempdir().unwrap();
    let model = r.join("fixtures/models/trunk_2joint_12muscle.osim");
    let coordinates = r.join("fixtures/scso/sim1_postures.mot");
    let loads = r.join("fixtures/scso/sim1_load.xml");
    let a = Command::cargo_bin("msk-scso")
        .unwrap()
        .args([
            "--model",
            model.to_str().unwrap(),
            "--coordinates",
            coordinates.to_str().unwrap(),
            "--external-loads",
            loads.to_str().unwrap(),
            "--static",
            "--no-physiology",
            "--allow-infeasible",
            "--out-dir",
            dir.path().to_str().unwrap(),
        ])
        .assert()
        .success();
    let stderr = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    let abs = |p: &std::path::Path| std::path::absolute(p).unwrap().display().to_string();
    let mut files = 0;
    for entry in std::fs::read_dir(dir.path()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "sto") {
            continue;
        }
        files += 1;
        let t = msk_formats::read_storage(&path).unwrap();
        let get = |k: &str| {
            t.metadata
                .iter()
                .find(|(key, _)| key == k)
                .map(|(_, v)| v.clone())
                .unwrap_or_else(|| panic!("{}: no {k}", path.display()))
        };
        assert_eq!(get("msk_coordinates_file"), abs(&coordinates));
        assert_eq!(
            get("msk_lowpass_hz"),
            "-1",
            "static postures are not filtered"
        );
        let range = format!("{} {}", t.time[0], t.time[t.nrows() - 1]);
        assert_eq!(get("msk_time_range"), range);
        assert_eq!(get("msk_external_loads_file"), abs(&loads));
        assert_eq!(get("msk_model_file"), abs(&model));
    }
    assert_eq!(
        files, 5,
        "activation, force, diagnostics, stability, SO activation; {stderr}"
    );
    let force =
        msk_formats::read_storage(&dir.path().join("scso_StaticOptimization_force.sto")).unwrap();
    let activation =
        msk_formats::read_storage(&dir.path().join("scso_StaticOptimization_activation.sto"))
            .unwrap();
    assert_eq!(force.name, "ModelForces");
    let load: Vec<String> = ["Fx", "Fy", "Fz", "px", "py", "pz"]
        .iter()
        .map(|s| format!("thorax_load_{s}"))
        .collect();
    let n = activation.labels.len();
    assert_eq!(force.labels[..n], activation.labels[..], "actuators first");
    assert_eq!(force.labels[n..], load[..], "then the external force");
}

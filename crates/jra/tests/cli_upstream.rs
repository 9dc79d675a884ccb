//! `msk-jra` reads the settings msk-so records in its force file's header
//! (`msk_coordinates_file`, `msk_lowpass_hz`, `msk_time_range`,
//! `msk_external_loads_file`, `msk_model_file`; a hand-written file here)
//! and warns, naming both values, when its own differ; it says nothing
//! when they match. The motor's torque is exactly what the swing needs,
//! so the balance check stays quiet and only the settings are at issue.

use std::f64::consts::PI;
use std::path::Path;

use assert_cmd::Command;
use msk_formats::{read_storage, write_storage, Precision, Table, WriteOptions};
use msk_model::model::{Force, ForceKind};
use msk_model_builder::{ModelBuilder, Offset};
use nalgebra::Vector3;

const G: f64 = 9.80665;

fn swing(t: f64) -> [f64; 3] {
    let (a, w) = (30f64.to_radians(), 2.0 * PI * 0.5);
    [
        a * (w * t).sin(),
        a * w * (w * t).cos(),
        -a * w * w * (w * t).sin(),
    ]
}

/// Model, coordinates (0 to 2 s at 240 Hz) and a force file whose header
/// records `lowpass` and the coordinates' absolute path.
fn write_inputs(dir: &Path, lowpass: &str) {
    let mut b = ModelBuilder::new("pendulum");
    b.set_gravity(Vector3::new(0.0, -G, 0.0));
    b.add_body(
        "link",
        2.0,
        Vector3::new(0.0, -0.5, 0.0),
        [0.1, 0.01, 0.1, 0.0, 0.0, 0.0],
    );
    b.add_pin_joint(
        "pin",
        "ground",
        Offset::identity(),
        "link",
        Offset::identity(),
        "theta",
    );
    let mut model = b.build().unwrap();
    model.forces.push(Force {
        name: "motor".into(),
        class: "CoordinateActuator".into(),
        applies_force: true,
        kind: ForceKind::CoordinateActuator {
            coordinate: 0,
            optimal_force: 1.0,
            control: [-1e6, 1e6],
        },
        extra: Vec::new(),
    });
    msk_model::osim::write(&model, &dir.join("pendulum.osim")).unwrap();
    let mut q = Table::new("swing", vec!["theta".into()]);
    let mut f = Table::new("forces", vec!["motor".into()]);
    for i in 0..481 {
        let t = i as f64 / 240.0;
        let [a, _, add] = swing(t);
        q.push_row(t, &[a]).unwrap();
        f.push_row(t, &[0.6 * add + 2.0 * G * 0.5 * a.sin()])
            .unwrap();
    }
    let abs = |name: &str| dir.join(name).display().to_string();
    f.metadata = vec![
        ("msk_coordinates_file".into(), abs("swing.mot")),
        ("msk_lowpass_hz".into(), lowpass.into()),
        ("msk_time_range".into(), "0 2".into()),
        ("msk_external_loads_file".into(), String::new()),
        ("msk_model_file".into(), abs("pendulum.osim")),
    ];
    let o = WriteOptions {
        precision: Precision::RoundTrip,
    };
    write_storage(&dir.join("swing.mot"), &q, &o).unwrap();
    std::fs::copy(dir.join("swing.mot"), dir.join("other.mot")).unwrap();
    write_storage(&dir.join("forces.sto"), &f, &o).unwrap();
}

/// msk-jra's warnings about the force file's settings, and its balance
/// warnings.
fn run(dir: &Path, extra: &[&str]) -> (Vec<String>, Vec<String>) {
    let out = Command::cargo_bin("msk-jra")
        .unwrap()
        .args(["--model", "pendulum.osim", "--forces", "forces.sto"])
        .args(["--joints", "pin", "--out", "r.sto"])
        .args(extra)
        .current_dir(dir)
        .assert()
        .success()
        .get_output()
        .clone();
    let stderr = String::from_utf8(out.stderr).unwrap();
    let pick = |needle: &str| {
        stderr
            .lines()
            .filter(|l| l.contains(needle))
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    (pick("(msk_"), pick("unbalanced by"))
}

#[test]
fn matching_settings_are_not_reported() {
    let tmp = tempfile::tempdir().unwrap();
    write_inputs(tmp.path(), "6");
    let (settings, balance) = run(
        tmp.path(),
        &["--coordinates", "swing.mot", "--lowpass", "6"],
    );
    assert!(settings.is_empty(), "{settings:?}");
    assert!(balance.is_empty(), "{balance:?}");
}

#[test]
fn a_different_lowpass_is_named_with_both_values() {
    let tmp = tempfile::tempdir().unwrap();
    write_inputs(tmp.path(), "6");
    let (settings, _) = run(tmp.path(), &["--coordinates", "swing.mot"]);
    assert_eq!(settings.len(), 1, "{settings:?}");
    let w = &settings[0];
    assert!(w.contains("msk_lowpass_hz") && w.contains("6 Hz"), "{w}");
    assert!(w.contains("none") && w.contains("--lowpass 6"), "{w}");

    // Unfiltered forces, filtered reactions.
    write_inputs(tmp.path(), "-1");
    let (settings, _) = run(
        tmp.path(),
        &["--coordinates", "swing.mot", "--lowpass", "6"],
    );
    assert_eq!(settings.len(), 1, "{settings:?}");
    assert!(settings[0].contains("give no --lowpass"), "{}", settings[0]);
}

#[test]
fn another_coordinates_file_and_time_range_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    write_inputs(tmp.path(), "-1");
    let (settings, _) = run(
        tmp.path(),
        &["--coordinates", "other.mot", "--time", "0.5", "1.5"],
    );
    assert_eq!(settings.len(), 2, "{settings:?}");
    assert!(
        settings[0].contains("swing.mot") && settings[0].contains("other.mot"),
        "{}",
        settings[0]
    );
    assert!(
        settings[1].contains("0 to 2 s") && settings[1].contains("0.5 to 1.5 s"),
        "{}",
        settings[1]
    );
}

#[test]
fn the_balance_file_holds_every_free_coordinate() {
    let tmp = tempfile::tempdir().unwrap();
    write_inputs(tmp.path(), "-1");
    run(
        tmp.path(),
        &["--coordinates", "swing.mot", "--balance", "balance.sto"],
    );
    let b = read_storage(&tmp.path().join("balance.sto")).unwrap();
    assert_eq!(b.labels, vec!["unbalanced_theta".to_string()]);
    assert_eq!(b.nrows(), 481);
    let interior = (24..457).map(|i| b.row(i)[0].abs()).fold(0.0, f64::max);
    assert!(interior < 1e-4, "largest unbalanced torque {interior} N m");
}

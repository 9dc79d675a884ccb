//! `msk-model muscle-analysis --moment-arm-method`: the default is OpenSim's
//! unit-tension moment arm, `length-derivative` writes the exact -dL/dq.
//! On arm26 along its IK motion both files equal the library's serial
//! evaluation of each method (to the 8 written decimals), and the two
//! methods agree where a path does not wrap and differ where it does. An
//! unknown method exits with 2.

use std::path::Path;

use assert_cmd::Command;
use msk_formats::{read_storage, Table};
use msk_mechanics::kinematics::{update_positions, Data};
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_model::coupling::Coupling;
use msk_model::osim;
use msk_muscle::path::{evaluate_path, moment_arms_with, MomentArmMethod, PathSet, PathWorkspace};
use msk_test_support::reference::reference_file;

const COORDINATE: &str = "r_shoulder_elev";

fn run(model: &Path, mot: &Path, out: &Path, method: Option<&str>) -> Table {
    let mut cmd = Command::cargo_bin("msk-model").expect("binary");
    cmd.args(["muscle-analysis", "--model"])
        .arg(model)
        .arg("--coordinates")
        .arg(mot)
        .arg("--out-dir")
        .arg(out)
        .args(["--coordinates-for-moment-arms", COORDINATE]);
    if let Some(m) = method {
        cmd.args(["--moment-arm-method", m]);
    }
    cmd.assert().success();
    read_storage(&out.join(format!("arm26_MuscleAnalysis_MomentArm_{COORDINATE}.sto")))
        .expect("moment arm file")
}

#[test]
fn moment_arm_method_flag_selects_unit_tension_or_exact() {
    let test = "moment_arm_method_flag_selects_unit_tension_or_exact";
    let Some(model_path) = reference_file(test, "opensim-core/staticopt_arm26/arm26.osim") else {
        return;
    };
    let Some(mot) = reference_file(
        test,
        "opensim-core/staticopt_arm26/arm26_InverseKinematics.mot",
    ) else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let default = run(&model_path, &mot, &dir.path().join("default"), None);
    let unit = run(
        &model_path,
        &mot,
        &dir.path().join("unit"),
        Some("unit-tension"),
    );
    let exact = run(
        &model_path,
        &mot,
        &dir.path().join("exact"),
        Some("length-derivative"),
    );
    assert_eq!(default.data, unit.data, "default is unit tension");

    let model = osim::read(&model_path).expect("model").model;
    let paths = PathSet::new(&model).expect("paths");
    let motion = Motion::read(&model, &mot, &MotionOptions::default()).expect("motion");
    let mut coupling = Coupling::new(&model).expect("coupling");
    let k = model
        .coordinates
        .iter()
        .position(|c| c.name == COORDINATE)
        .expect("coordinate");
    let mut data = Data::new(&model);
    let mut ws = PathWorkspace::new(&model);
    let mut arms = vec![0.0; model.coordinates.len()];
    let nm = paths.paths.len();
    let (mut worst, mut wrapped_gap, mut unwrapped_gap) = (0.0f64, 0.0f64, 0.0f64);
    let mut wrapped_at = String::new();
    for f in 0..motion.len() {
        update_positions(&model, &mut data, motion.q(f));
        coupling.update(motion.q(f));
        for (m, p) in paths.paths.iter().enumerate() {
            evaluate_path(&model, &data, p, &mut ws);
            let wraps = ws.wrap_workspace().wrapped.iter().any(|&w| w);
            let mut both = [0.0; 2];
            for (b, (method, table)) in [
                (MomentArmMethod::UnitTension, &unit),
                (MomentArmMethod::LengthDerivative, &exact),
            ]
            .into_iter()
            .enumerate()
            {
                moment_arms_with(method, &model, &data, p, &coupling, &mut ws, &mut arms);
                both[b] = arms[k];
                worst = worst.max((table.data[f * nm + m] - arms[k]).abs());
            }
            let gap = (both[0] - both[1]).abs();
            if !wraps {
                unwrapped_gap = unwrapped_gap.max(gap);
            } else if gap > wrapped_gap {
                wrapped_gap = gap;
                wrapped_at = format!("{} at frame {f}", p.name);
            }
        }
    }
    eprintln!(
        "arm26 {} frames: files vs library {worst:.2e} m; |unit tension - exact| wrapped {wrapped_gap:.3e} m ({wrapped_at}), unwrapped {unwrapped_gap:.2e} m",
        motion.len()
    );
    assert!(worst <= 5.1e-9, "file differs from library by {worst:e}");
    assert!(
        wrapped_gap > 1e-4,
        "wrapped paths: methods differ by {wrapped_gap:e}"
    );
    assert!(
        unwrapped_gap < 1e-12,
        "unwrapped: methods differ by {unwrapped_gap:e}"
    );
}

#[test]
fn unknown_moment_arm_method_exits_with_2() {
    Command::cargo_bin("msk-model")
        .expect("binary")
        .args([
            "muscle-analysis",
            "--model",
            "m.osim",
            "--coordinates",
            "c.mot",
            "--moment-arm-method",
            "finite-difference",
        ])
        .assert()
        .code(2);
}

//! The mistake of issue 18 (defect 9) on the EHF&M fixtures: static
//! optimization on coordinates low-passed at 6 Hz, joint reactions on the
//! same coordinates unfiltered. msk-jra must say so, naming the lumbar
//! coordinates; with the same 6 Hz low-pass it must say nothing.
//!
//! The stages run through their libraries, as `tools/ehfm/Makefile` runs
//! them (IK of the natural stoop's markers over 1.8 to 2.4 s, SO with the
//! pipeline's residual actuators and the force plates over 1.9 to 2.3 s).

use std::path::{Path, PathBuf};

use clap::Parser;
use msk_jra::output::OutputOptions;
use msk_jra::tool::{run, JraInputs, KinematicInput};
use msk_jra::Accelerations;

const TRIAL: &str = "stoop_natural";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn unfiltered_reactions_on_filtered_forces_are_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let root = root();
    let model_path = root.join("fixtures/models/lifting_75kg.osim");
    let residuals = root.join("tools/pipeline/residual_actuators.xml");
    let trials = root.join("fixtures/trials");
    let grf = trials.join(format!("{TRIAL}_grf.xml"));
    let ik = dir.join("ik.mot");
    let cli = msk_ik::cli::Cli::parse_from([
        "msk-ik",
        "--model",
        s(&model_path),
        "--markers",
        s(&trials.join(format!("{TRIAL}_markers.trc"))),
        "--time",
        "1.8",
        "2.4",
        "--out",
        s(&ik),
    ]);
    msk_ik::cli::run_cli(&cli).expect("IK");
    let so_dir = dir.join("so");
    let args = msk_so::cli::Args::parse_from([
        "msk-so",
        "--model",
        s(&model_path),
        "--coordinates",
        s(&ik),
        "--external-loads",
        s(&grf),
        "--actuators",
        s(&residuals),
        "--lowpass",
        "6",
        "--time",
        "1.9",
        "2.3",
        "--prefix",
        "so",
        "--out-dir",
        s(&so_dir),
    ]);
    let config = msk_so::cli::config(&args).unwrap();
    msk_so::cli::run(&config, false, &so_dir).expect("SO");
    let forces = so_dir.join("so_StaticOptimization_force.sto");
    let records_lowpass = msk_formats::read_storage(&forces)
        .unwrap()
        .metadata
        .iter()
        .any(|(k, _)| k == "msk_lowpass_hz");

    let model = msk_model::osim::read_with_force_sets(&model_path, &[residuals], false)
        .unwrap()
        .model;
    let jra = |lowpass: Option<f64>| {
        run(
            &model,
            &JraInputs {
                kinematics: KinematicInput::Coordinates(ik.clone()),
                forces: Some(forces.clone()),
                external_loads: Some(grf.clone()),
                joints: vec!["L5_S1".into()],
                on: vec!["child".into()],
                frames: vec!["child".into()],
                accelerations: Accelerations::Kinematics,
                time_range: Some([1.9, 2.3]),
                lowpass,
                step_interval: 1,
                output: OutputOptions::default(),
            },
        )
        .expect("JRA")
    };
    let lines = |w: &[String], needle: &str| -> Vec<String> {
        w.iter().filter(|l| l.contains(needle)).cloned().collect()
    };

    let matched = jra(Some(6.0));
    let balance = matched.balance.as_ref().unwrap();
    assert!(
        lines(&matched.warnings, "unbalanced by").is_empty(),
        "{:#?}",
        matched.warnings
    );
    for c in &balance.coordinates {
        assert!(
            c.unbalanced_rms < 0.2 * c.floor,
            "{}: {} unbalanced with the same low-pass (floor {})",
            model.coordinates[c.coordinate].name,
            c.unbalanced_rms,
            c.floor
        );
    }
    assert!(
        lines(&matched.warnings, "(msk_").is_empty(),
        "{:#?}",
        matched.warnings
    );

    let mismatched = jra(None);
    let warned = lines(&mismatched.warnings, "unbalanced by");
    assert!(warned.len() >= 10, "{warned:#?}");
    for name in ["L5_S1_FE", "L5_S1_LB", "pelvis_ty"] {
        assert!(
            warned.iter().any(|w| w.contains(&format!("\"{name}\""))),
            "{name} not reported: {warned:#?}"
        );
    }
    if records_lowpass {
        // The header's settings name the cause once, above the imbalances.
        assert!(warned[0].contains("(see above)"), "{}", warned[0]);
        let w = lines(&mismatched.warnings, "(msk_lowpass_hz)");
        assert_eq!(w.len(), 1, "{:#?}", mismatched.warnings);
        assert!(
            w[0].contains("6 Hz") && w[0].contains("--lowpass 6"),
            "{}",
            w[0]
        );
    } else {
        assert!(warned[0].contains("--lowpass"), "{}", warned[0]);
    }
}

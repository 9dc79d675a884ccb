//! Acceptance 1: OpenSim's scaleGait2354 case (testScale.cpp).
//!
//! The scale factors must match `std_subject01_scaleSet_applied.xml` to
//! 1e-9 and the final model's markers, body mass centres, joint frames and
//! path points `std_subject01_simbody.osim` to 1e-6. The standard is
//! printed with 6 significant digits, so 1e-6 is within a factor of two of
//! its own rounding (half a unit of the last digit of 0.405394 is 5e-7);
//! the marker check also reports how far ours is beyond that rounding.

mod common;

use msk_formats::setup::SetupFile;
use msk_formats::trc::{read_trc, MarkerTable};
use msk_ik::{RunOptions, Settings, Tasks};
use msk_scale::assembler::AssemblyRun;
use msk_scale::placer::{PlacerOptions, OPTIMUM};
use msk_scale::tool::{run_setup_file, ToolOptions};
use msk_scale::ScaleSet;
use msk_test_support::reference::reference_file;
use nalgebra::Vector3;

const DIR: &str = "opensim-core/scale_gait2354";

#[test]
fn gait2354_scale_factors_and_model_match_opensim() {
    let name = "gait2354_scale_factors_and_model_match_opensim";
    let Some(setup) = reference_file(name, &format!("{DIR}/subject01_Setup_Scale.xml")) else {
        return;
    };
    let Some(std_set) = reference_file(name, &format!("{DIR}/std_subject01_scaleSet_applied.xml"))
    else {
        return;
    };
    let Some(std_model) = reference_file(name, &format!("{DIR}/std_subject01_simbody.osim")) else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let options = ToolOptions {
        out_dir: Some(tmp.path().to_path_buf()),
        ..Default::default()
    };
    let run = run_setup_file(&setup, &options).unwrap();
    let written = run.write().unwrap();
    for p in &written {
        assert!(
            p.starts_with(tmp.path()),
            "{} written outside the temp dir",
            p.display()
        );
    }

    // Scale factors.
    let std_set = ScaleSet::read(&std_set).unwrap();
    let ours = ScaleSet::read(&tmp.path().join("subject01_scaleSet_applied.xml")).unwrap();
    assert_eq!(ours.entries.len(), std_set.entries.len());
    let mut worst = 0.0f64;
    for (a, b) in ours.entries.iter().zip(&std_set.entries) {
        assert_eq!(a.segment, b.segment);
        assert_eq!(a.apply, b.apply);
        worst = worst.max((a.scales - b.scales).amax());
    }
    eprintln!(
        "scale factors: max |ours - std| = {worst:.3e} over {} entries",
        ours.entries.len()
    );
    assert!(worst <= 1e-9, "scale factors differ by {worst:e}");

    // The final model, read back from the file written.
    let ours = msk_model::osim::read(&tmp.path().join("subject01_simbody.osim"))
        .unwrap()
        .model;
    let std = msk_model::osim::read(&std_model).unwrap().model;
    let d = common::compare(&ours, &std);
    eprintln!("{d:#?}");
    assert!(d.missing.is_empty(), "{:?}", d.missing);
    assert!(
        d.mass_centers.0 <= 1e-6,
        "mass centres {:?}",
        d.mass_centers
    );
    assert!(
        d.joint_frames.0 <= 1e-6,
        "joint frames {:?}",
        d.joint_frames
    );
    assert!(d.path_points.0 <= 1e-6, "path points {:?}", d.path_points);

    // Markers: placed at the pose where OpenSim's assembler stops.
    let excess = beyond_print_precision(&ours, &std);
    let Some(AssemblyRun::QuasiNewton(report)) = &run.placement.as_ref().unwrap().assembler else {
        panic!("expected the L-BFGS-B assembly");
    };
    eprintln!(
        "placed markers: max |ours - std| {:.3e} m ({}); beyond the standard's 6-digit rounding by at most {excess:.3e} m; L-BFGS-B {:?} after {} iterations, {} evaluations, goal {:.9e}",
        d.markers.0, d.markers.1, report.termination, report.iterations, report.evaluations, report.f
    );
    assert!(d.markers.0 <= 1e-6, "markers {:?}", d.markers);
}

/// Largest `|ours - std| - h` over the marker coordinates, `h` half a unit
/// of the 6th significant digit of the standard's value (its printing).
fn beyond_print_precision(ours: &msk_model::model::Model, std: &msk_model::model::Model) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for m in &std.markers {
        let o = ours.markers.iter().find(|o| o.name == m.name).unwrap();
        for k in 0..3 {
            let v = m.location[k];
            let h = if v == 0.0 {
                0.0
            } else {
                0.5 * 10f64.powi(v.abs().log10().floor() as i32 - 5)
            };
            worst = worst.max((o.location[k] - v).abs() - h);
        }
    }
    worst
}

/// The option `PoseSolver::Optimum` solves the MarkerPlacer's objective to
/// convergence: a lower objective than the assembler's stopping point and
/// than OpenSim's pose (recovered from the standard's moved markers, which
/// coincide with the averaged observations at that pose), and markers
/// millimetres from OpenSim's. That difference is why the assembler is
/// the default.
#[test]
fn gait2354_exact_static_pose_is_lower_than_opensims_stopping_point() {
    let name = "gait2354_exact_static_pose_is_lower_than_opensims_stopping_point";
    let Some(setup) = reference_file(name, &format!("{DIR}/subject01_Setup_Scale.xml")) else {
        return;
    };
    let Some(std_model) = reference_file(name, &format!("{DIR}/std_subject01_simbody.osim")) else {
        return;
    };
    let dir = setup.parent().unwrap().to_path_buf();
    let std = msk_model::osim::read(&std_model).unwrap().model;
    let assembled = run_setup_file(&setup, &ToolOptions::default()).unwrap();
    let exact = run_setup_file(
        &setup,
        &ToolOptions {
            placer: PlacerOptions {
                solver: OPTIMUM,
                ..Default::default()
            },
            ..Default::default()
        },
    )
    .unwrap();
    assert!(exact.placement.as_ref().unwrap().assembler.is_none());

    let setup_view = SetupFile::read(&setup).unwrap().scale().unwrap();
    let trial = read_trc(&dir.join("subject01_static.trc"))
        .unwrap()
        .to_meters();
    let rows: Vec<usize> = (0..trial.nframes())
        .filter(|&i| trial.time[i] >= 1.0 && trial.time[i] <= 2.0)
        .collect();
    let mut frame = vec![Vector3::zeros(); trial.nmarkers()];
    for &r in &rows {
        for (a, p) in frame.iter_mut().zip(trial.frame(r)) {
            *a += Vector3::from(*p);
        }
    }
    for a in &mut frame {
        *a /= rows.len() as f64;
    }
    let scaled_text = &exact
        .outputs
        .iter()
        .find(|o| o.what == "scaled model")
        .unwrap()
        .text;
    let mut scaled = msk_model::osim::parse(scaled_text, "scaled.osim".as_ref())
        .unwrap()
        .model;
    msk_scale::markers::delete_unused_markers(&mut scaled, &trial.marker_names);
    let mut with_std = scaled.clone();
    for m in &mut with_std.markers {
        m.location = std
            .markers
            .iter()
            .find(|s| s.name == m.name)
            .unwrap()
            .location;
    }
    let pose = MarkerTable {
        time: vec![1.0],
        frame_numbers: vec![1],
        positions: frame.iter().map(|&p| p.into()).collect(),
        orig_num_frames: 1,
        ..trial.clone()
    };
    let all = Tasks::resolve(&with_std, &trial.marker_names, &[], None, "trc", "-").unwrap();
    let opts = RunOptions {
        settings: Settings {
            accuracy: 1e-10,
            ..Default::default()
        },
        ..Default::default()
    };
    let recovered = msk_ik::run(&with_std, &pose, all, &opts, "trc").unwrap();
    eprintln!(
        "OpenSim pose recovered: marker RMS {:.3e} m",
        recovered.errors[0][1]
    );
    assert!(recovered.errors[0][1] < 1e-6);
    let tasks = Tasks::resolve(
        &scaled,
        &trial.marker_names,
        &setup_view.marker_placer.tasks,
        None,
        "trc",
        "-",
    )
    .unwrap();
    let q_exact = &exact.placement.as_ref().unwrap().q;
    let q_asm = &assembled.placement.as_ref().unwrap().q;
    let g_exact = common::ik_objective(&scaled, &tasks, &frame, q_exact);
    let g_asm = common::ik_objective(&scaled, &tasks, &frame, q_asm);
    let g_osim = common::ik_objective(&scaled, &tasks, &frame, &recovered.q);
    let dq = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let d = common::compare(&exact.model, &std);
    eprintln!(
        "objective: exact {g_exact:.9e}, assembler {g_asm:.9e}, OpenSim's pose {g_osim:.9e}; max |dq| assembler-OpenSim {:.3e}, exact-OpenSim {:.3e}; exact pose's markers differ from the standard by up to {:.3e} m ({})",
        dq(q_asm, &recovered.q),
        dq(q_exact, &recovered.q),
        d.markers.0,
        d.markers.1
    );
    assert!(g_exact < g_asm, "the exact optimum is lower");
    assert!(
        g_exact <= g_osim * (1.0 + 1e-12),
        "and lower than OpenSim's"
    );
    // The assembler's stopping point is OpenSim's: the same goal to the
    // recovered pose's own accuracy (measured 1.9e-6 relative).
    assert!(
        (g_asm - g_osim).abs() <= 1e-5 * g_osim,
        "assembler {g_asm:e} vs OpenSim {g_osim:e}"
    );
}

/// `msk-scale --setup` places the markers as OpenSim does by default, and
/// at the exact optimum with `--exact-static-pose`.
#[test]
fn gait2354_cli_static_pose_flag() {
    let name = "gait2354_cli_static_pose_flag";
    let Some(setup) = reference_file(name, &format!("{DIR}/subject01_Setup_Scale.xml")) else {
        return;
    };
    let Some(std_model) = reference_file(name, &format!("{DIR}/std_subject01_simbody.osim")) else {
        return;
    };
    let std = msk_model::osim::read(&std_model).unwrap().model;
    let cli = |exact: bool| {
        let tmp = tempfile::tempdir().unwrap();
        let mut cmd = assert_cmd::Command::cargo_bin("msk-scale").unwrap();
        cmd.arg("--setup")
            .arg(&setup)
            .arg("--out-dir")
            .arg(tmp.path());
        if exact {
            cmd.arg("--exact-static-pose");
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        msk_model::osim::read(&tmp.path().join("subject01_simbody.osim"))
            .unwrap()
            .model
    };
    let default = common::compare(&cli(false), &std);
    let exact_lib = run_setup_file(
        &setup,
        &ToolOptions {
            placer: PlacerOptions {
                solver: OPTIMUM,
                ..Default::default()
            },
            ..Default::default()
        },
    )
    .unwrap()
    .model;
    let exact = common::compare(&cli(true), &exact_lib);
    eprintln!(
        "CLI: default markers vs std {:.3e} m; --exact-static-pose vs the library's exact run {:.3e} m",
        default.markers.0, exact.markers.0
    );
    assert!(default.markers.0 <= 1e-6, "{:?}", default.markers);
    assert!(exact.markers.0 <= 1e-9, "{:?}", exact.markers);
}

//! Approach 3 with box markers: IK tracks the fixture trial's noisy
//! markers (body and box) through the handling phase with the closed loop
//! (the WeldConstraint between the half boxes) held below 1e-9 at every
//! frame, checked both by the solver's report and independently from the
//! solved poses.

mod support;

use std::path::Path;

use msk_ehfm::approach1::Hands;
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::welded::weld_box;
use msk_ik::{run, FrameStatus, RunOptions, Tasks};
use msk_model::formats::read_trc;
use msk_model::kinematics::{self, body_frame_transform, Data};
use msk_model::model::Constraint;

#[test]
fn approach3_ik_keeps_the_box_loop_closed_on_the_fast_trial() {
    let name = "stoop_fast";
    let (model, trial) = support::generate(name);
    let spec = BoxSpec::standard();
    let i1 = trial.handling.iter().position(|&h| h).unwrap();
    let i3 = trial.handling.iter().rposition(|&h| h).unwrap();
    let columns = spec.marker_columns(&trial.marker_names).unwrap();
    let w = weld_box(
        &model,
        &trial.q[i1],
        &spec,
        trial.frame_markers(i1),
        &columns,
        &Hands::default(),
        true,
        Path::new(name),
    )
    .unwrap();
    let path = support::fixtures().join(format!("trials/{name}_markers.trc"));
    let markers = read_trc(&path).unwrap().to_meters();
    let src = path.display().to_string();
    let tasks = Tasks::resolve(&w.model, &markers.marker_names, &[], None, &src, "-").unwrap();
    let options = RunOptions {
        time_range: Some([trial.time[i1], trial.time[i3]]),
        ..RunOptions::default()
    };
    let ik = run(&w.model, &markers, tasks, &options, &src).unwrap();
    let nq = w.model.coordinates.len();
    assert_eq!(ik.times.len(), i3 - i1 + 1);
    let Some(Constraint::Weld { frame1, frame2, .. }) = w.model.constraints.last() else {
        panic!("no box weld");
    };
    let mut data = Data::new(&w.model);
    let (mut worst_report, mut worst_gap, mut worst_rms) = (0.0f64, 0.0f64, 0.0f64);
    let mut converged = 0;
    for (f, report) in ik.reports.iter().enumerate() {
        // The solver stops most frames on its step test (IterationLimit
        // with the 1 mm noise); the loop must be closed whatever the stop.
        assert_ne!(report.status, FrameStatus::CannotAssemble, "frame {f}");
        converged += (report.status == FrameStatus::Converged) as usize;
        worst_report = worst_report.max(report.constraint_error);
        kinematics::update_positions(&w.model, &mut data, &ik.q[f * nq..(f + 1) * nq]);
        let g1 = data.body_pose[frame1.body] * body_frame_transform(frame1);
        let g2 = data.body_pose[frame2.body] * body_frame_transform(frame2);
        let gap = (g1.translation.vector - g2.translation.vector).norm();
        // The skew part of the relative rotation is sin(angle) times the
        // axis; `angle()` goes through acos, which cannot resolve angles
        // below ~1e-8.
        let r = (g1.rotation.inverse() * g2.rotation).into_inner();
        let ang = 0.5
            * nalgebra::Vector3::new(
                r[(2, 1)] - r[(1, 2)],
                r[(0, 2)] - r[(2, 0)],
                r[(1, 0)] - r[(0, 1)],
            )
            .norm();
        worst_gap = worst_gap.max(gap).max(ang);
        worst_rms = worst_rms.max(ik.errors[f][1]);
        if std::env::var("IK_FRAMES").is_ok() {
            eprintln!("f {f} {:?} it {} cost {:.6e} rms {:.3e} c {:.1e}", report.status, report.iterations, report.cost, ik.errors[f][1], report.constraint_error);
        }
    }
    eprintln!(
        "{} frames ({converged} converged): constraint error (solver) {worst_report:.2e}, weld gap (poses) {worst_gap:.2e}, worst marker RMS {worst_rms:.2e} m",
        ik.times.len()
    );
    assert!(worst_report < 1e-9 && worst_gap < 1e-9);
    // The model is the generating one plus a rigid box, so only the 1 mm
    // noise is left in the markers.
    assert!(worst_rms < 3e-3, "{worst_rms}");
}

//! Approach 3 with box markers: IK tracks the fixture trial's noisy
//! markers (body and box) through the handling phase with the closed loop
//! (the WeldConstraint between the half boxes) held below 1e-9 at every
//! frame, checked both by the solver's report and independently from the
//! solved poses, and every frame converged.
//!
//! The fixture's arms have 5 degrees of freedom and move mirror-
//! symmetrically, so the weld is degenerate (rank 5, singular value ratio
//! ~1e-7) at every frame; the solver holds the degenerate directions (see
//! `msk_ik::solver`). Before that, Gauss-Newton in the first-order null
//! space stalled: 2 of 216 frames converged, 35.6 iterations per frame on
//! average (166 at most); now 216 of 216 in 4.1 on average (5 at most).

mod support;

use std::path::Path;

use msk_ehfm::approach1::Hands;
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::welded::weld_box;
use msk_ik::FrameStatus;
use msk_mechanics::kinematics::{self, body_frame_transform, Data};
use msk_model::model::Constraint;

#[test]
fn approach3_ik_keeps_the_box_loop_closed_on_the_fast_trial() {
    let name = "stoop_fast";
    let (model, trial) = support::generate(name);
    let spec = BoxSpec::standard();
    let support::Handling { i1, i3, window } = support::handling(&trial);
    let columns = spec.marker_columns(&trial.marker_names).unwrap();
    let w = weld_box(
        &model,
        &trial.q[i1],
        &spec,
        &trial.frame_marker_row(i1),
        &columns,
        &Hands::default(),
        true,
        Path::new(name),
    )
    .unwrap();
    let ik = support::ik(&w.model, &support::trc_markers(name), Some(window));
    let nq = w.model.coordinates.len();
    assert_eq!(ik.times.len(), i3 - i1 + 1);
    let Some(Constraint::Weld { frame1, frame2, .. }) = w.model.constraints.last() else {
        panic!("no box weld");
    };
    let mut data = Data::new(&w.model);
    let (mut worst_report, mut worst_gap, mut worst_rms) = (0.0f64, 0.0f64, 0.0f64);
    let (mut converged, mut iterations) = (0, Vec::new());
    for (f, report) in ik.reports.iter().enumerate() {
        assert_eq!(report.status, FrameStatus::Converged, "frame {f}");
        converged += (report.status == FrameStatus::Converged) as usize;
        iterations.push(report.iterations);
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
    }
    let mean = iterations.iter().sum::<usize>() as f64 / iterations.len() as f64;
    let most = iterations.iter().copied().max().unwrap_or(0);
    eprintln!(
        "{} frames ({converged} converged, {mean:.1} iterations per frame, {most} at most): constraint error (solver) {worst_report:.2e}, weld gap (poses) {worst_gap:.2e}, worst marker RMS {worst_rms:.2e} m",
        ik.times.len()
    );
    // Warm-started frames converge in a few iterations.
    assert!(most <= 10, "{most} iterations");
    assert!(worst_report < 1e-9 && worst_gap < 1e-9);
    // The model is the generating one plus a rigid box, so only the 1 mm
    // noise is left in the markers (worst frame RMS 1.87 mm before the
    // degenerate directions were handled, 1.80 mm now).
    assert!(worst_rms < 1.85e-3, "{worst_rms}");
}

//! Acceptance 3: a closed loop. The box-lift fixture (two arms holding a
//! box made of two welded halves, see `support/lift.rs`) tracks a synthetic
//! lift (markers from the model, 1 mm noise) with the WeldConstraint
//! between the halves satisfied below 1e-9 at every frame, checked here
//! from the body poses (not from the solver's own residual).

mod support;

use msk_formats::trc::LengthUnit;
use msk_ik::{run, FrameStatus, RunOptions, Tasks};
use msk_mechanics::kinematics::{self, body_frame_transform, Data};
use msk_model::model::Constraint;

#[test]
fn box_lift_holds_the_weld_at_every_frame() {
    let mut model = support::lift::lift_model(true);
    support::add_body_markers(&mut model, 0.1);
    let frames = 41;
    let times: Vec<f64> = (0..frames).map(|i| i as f64 * 0.05).collect();
    let truth: Vec<Vec<f64>> = times
        .iter()
        .map(|&t| support::lift::lift_pose(&model, t))
        .collect();
    let Constraint::Weld { frame1, frame2, .. } = &model.constraints[0] else {
        panic!("the fixture's constraint is a weld");
    };
    let (x1, x2) = (
        body_frame_transform(&frame1.clone()),
        body_frame_transform(&frame2.clone()),
    );
    let (b1, b2) = (frame1.body, frame2.body);
    let mut data = Data::new(&model);
    let weld_error = |data: &Data| {
        let g1 = data.body_pose[b1] * x1;
        let g2 = data.body_pose[b2] * x2;
        let dp = (g2.translation.vector - g1.translation.vector).amax();
        // sin of the relative angle, from the skew part (acos of the trace
        // has no precision below 1e-8 rad).
        let r = (g2.rotation * g1.rotation.inverse()).into_inner();
        let skew = nalgebra::Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
        let dr = 0.5 * skew.norm();
        dp.max(dr)
    };
    // The synthetic truth itself satisfies the loop.
    for q in &truth {
        kinematics::update_positions(&model, &mut data, q);
        let e = weld_error(&data);
        assert!(
            e < 1e-12,
            "truth weld error {e}: r {} l {}",
            data.body_pose[b1],
            data.body_pose[b2]
        );
    }
    let mut noise = support::Noise::new(11);
    let markers = support::synthesize(
        &model,
        &times,
        &truth,
        0.001,
        &mut noise,
        LengthUnit::Meters,
    );
    let tasks =
        Tasks::resolve(&model, &markers.marker_names, &[], None, "lift", "-").expect("tasks");
    let result = run(&model, &markers, tasks, &RunOptions::default(), "lift").expect("IK runs");
    assert_eq!(result.times.len(), frames, "{:?}", result.warnings);
    let n = model.coordinates.len();
    let (mut worst_weld, mut worst_angle) = (0.0f64, 0.0f64);
    for (i, q_true) in truth.iter().enumerate() {
        let q = &result.q[i * n..(i + 1) * n];
        kinematics::update_positions(&model, &mut data, q);
        worst_weld = worst_weld.max(weld_error(&data));
        for (k, c) in model.coordinates.iter().enumerate() {
            if c.motion_type == msk_model::model::MotionType::Rotational {
                worst_angle = worst_angle.max((q[k] - q_true[k]).abs().to_degrees());
            }
        }
        assert_eq!(
            result.reports[i].status,
            FrameStatus::Converged,
            "frame {i}"
        );
    }
    let iters: usize = result.reports.iter().map(|r| r.iterations).sum();
    eprintln!(
        "closed loop: worst weld error {worst_weld:.2e} (m or rad), worst coordinate error {worst_angle:.3} deg, {:.1} iterations per frame",
        iters as f64 / frames as f64
    );
    assert!(worst_weld < 1e-9, "weld error {worst_weld}");
    assert!(worst_angle < 2.0, "coordinate error {worst_angle} deg");

    // Without the constraint the same data leave the halves apart.
    let mut open = support::lift::lift_model(false);
    support::add_body_markers(&mut open, 0.1);
    let tasks =
        Tasks::resolve(&open, &markers.marker_names, &[], None, "lift", "-").expect("tasks");
    let free = run(&open, &markers, tasks, &RunOptions::default(), "lift").expect("open IK");
    let mut open_gap = 0.0f64;
    for i in 0..frames {
        kinematics::update_positions(&open, &mut data, &free.q[i * n..(i + 1) * n]);
        open_gap = open_gap.max(weld_error(&data));
    }
    eprintln!("open loop on the same data: worst gap between the halves {open_gap:.2e}");
    assert!(
        open_gap > 1e-5,
        "the loop constraint must matter: {open_gap}"
    );
}

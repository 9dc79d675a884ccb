//! Approaches 3 and 4: the welded half-box models write, load back, and at
//! t_1 (their default pose) put every box marker on the measured one with
//! the WeldConstraint between the halves satisfied.

mod support;

use std::path::Path;

use msk_ehfm::approach1::Hands;
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::welded::weld_box;
use msk_mechanics::kinematics::{self, body_frame_transform, Data};
use msk_model::model::Constraint;

#[test]
fn half_boxes_weld_to_the_hands_at_t1_and_reload() {
    let (model, trial) = support::generate("stoop_natural");
    let spec = BoxSpec::standard();
    let i1 = support::handling(&trial).i1;
    let frame = &trial.frame_marker_row(i1)[..];
    let columns = spec.marker_columns(&trial.marker_names).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for constraint in [true, false] {
        let w = weld_box(
            &model,
            &trial.q[i1],
            &spec,
            frame,
            &columns,
            &Hands::default(),
            constraint,
            Path::new("m"),
        )
        .unwrap();
        let path = dir.path().join(format!("a{constraint}.osim"));
        msk_model::osim::write(&w.model, &path).unwrap();
        let back = msk_model::osim::read(&path).unwrap().model;
        assert_eq!(back.bodies.len(), model.bodies.len() + 2);
        assert_eq!(
            back.constraints.len(),
            model.constraints.len() + constraint as usize
        );
        let total: f64 = back.bodies.iter().map(|b| b.mass).sum::<f64>()
            - model.bodies.iter().map(|b| b.mass).sum::<f64>();
        assert!((total - spec.mass).abs() < 1e-12);
        let q: Vec<f64> = back.coordinates.iter().map(|c| c.default_value).collect();
        let mut data = Data::new(&back);
        kinematics::update_positions(&back, &mut data, &q);
        let mut worst = 0.0f64;
        for (name, _) in &spec.markers {
            let m = &back.markers[back.marker_index(name).unwrap()];
            let p = data.body_pose[m.body] * nalgebra::Point3::from(m.location);
            let k = trial.marker_names.iter().position(|n| n == name).unwrap();
            worst = worst.max((p.coords - nalgebra::Vector3::from(frame[k])).norm());
        }
        eprintln!("constraint {constraint}: worst box marker offset at t1 {worst:.2e} m");
        assert!(worst < 1e-9);
        if let Some(Constraint::Weld { frame1, frame2, .. }) =
            back.constraints.last().filter(|_| constraint)
        {
            let g1 = data.body_pose[frame1.body] * body_frame_transform(frame1);
            let g2 = data.body_pose[frame2.body] * body_frame_transform(frame2);
            let gap = (g1.translation.vector - g2.translation.vector).norm();
            let ang = (g1.rotation.inverse() * g2.rotation).angle();
            eprintln!("weld gap {gap:.2e} m, {ang:.2e} rad");
            assert!(gap < 1e-9 && ang < 1e-9);
        }
    }
}

/// The averaged weld placement (`handling_hand_poses`) is the t_1 one when
/// the box is rigidly held (noise-free generated trial: every frame gives
/// the same hand-to-box pose), and with 1 mm marker noise on the box it
/// moves each hand's weld by the noise averaged over the phase's frames
/// and markers (measured 3.5e-5 m and 4.0e-5 m with the welds from the
/// frame nearest the averaged hand-to-hand pose; 2.6e-5 m and 1.7e-5 m
/// with the per-hand averages alone), well below 0.1 mm.
#[test]
fn averaged_weld_equals_t1_weld_for_a_rigid_grip() {
    use msk_ehfm::weld_frame::handling_hand_poses;
    let (model, trial) = support::generate("stoop_fast");
    let spec = BoxSpec::standard();
    let support::Handling { i1, window, .. } = support::handling(&trial);
    let columns = spec.marker_columns(&trial.marker_names).unwrap();
    let motion = support::motion(&trial.time, trial.q.concat(), model.coordinates.len());
    let markers = support::marker_table(&trial, false);
    let pose = spec.pose(&trial.frame_marker_row(i1), &columns).unwrap();
    let hands = Hands::default();
    let averaged = handling_hand_poses(
        &model,
        &motion,
        &markers,
        &spec,
        &columns,
        window,
        &hands,
        &pose,
        Path::new("m"),
    )
    .unwrap();
    let mut data = Data::new(&model);
    kinematics::update_positions(&model, &mut data, &trial.q[i1]);
    let bodies = hands.body_indices(&model, Path::new("m")).unwrap();
    for (h, &b) in bodies.iter().enumerate() {
        let d = data.body_pose[b].inverse() * averaged[h];
        // sin(angle) from the skew part: acos cannot resolve below ~1e-8.
        let r = d.rotation.matrix();
        let da = 0.5
            * nalgebra::Vector3::new(
                r[(2, 1)] - r[(1, 2)],
                r[(0, 2)] - r[(2, 0)],
                r[(1, 0)] - r[(0, 1)],
            )
            .norm();
        let dx = d.translation.vector.norm();
        eprintln!("hand {h}: averaged weld differs from t1 by {dx:.2e} m, {da:.2e} rad");
        assert!(dx < 1e-9 && da < 1e-9, "{dx} m, {da} rad");
    }
    // With noise the average moves the hands, only by the averaged noise.
    let noisy = support::marker_table(&trial, true);
    let averaged = handling_hand_poses(
        &model,
        &motion,
        &noisy,
        &spec,
        &columns,
        window,
        &hands,
        &pose,
        Path::new("m"),
    )
    .unwrap();
    for (h, &b) in bodies.iter().enumerate() {
        let d = data.body_pose[b].inverse() * averaged[h];
        let dx = d.translation.vector.norm();
        eprintln!("noisy: hand {h} moved {dx:.2e} m");
        assert!(dx < 1e-4, "{dx} m");
    }
}

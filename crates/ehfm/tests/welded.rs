//! Approaches 3 and 4: the welded half-box models write, load back, and at
//! t_1 (their default pose) put every box marker on the measured one with
//! the WeldConstraint between the halves satisfied.

mod support;

use std::path::Path;

use msk_ehfm::approach1::Hands;
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::welded::weld_box;
use msk_model::kinematics::{self, body_frame_transform, Data};
use msk_model::model::Constraint;

#[test]
fn half_boxes_weld_to_the_hands_at_t1_and_reload() {
    let (model, trial) = support::generate("stoop_natural");
    let spec = BoxSpec::standard();
    let i1 = trial.handling.iter().position(|&h| h).unwrap();
    let frame = trial.frame_markers(i1);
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
            worst = worst.max((p.coords - frame[k]).norm());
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

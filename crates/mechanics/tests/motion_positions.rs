//! `StatesMotion::read_positions` gives the frames and coordinates of
//! `StatesMotion::read` (filtered and unfiltered), without derivatives.

use std::path::Path;

use msk_mechanics::motion::{MotionOptions, StatesMotion};

#[test]
fn positions_only_motion_has_the_same_frames_and_coordinates() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let model = msk_model::osim::read(&root.join("models/lifting_75kg.osim"))
        .unwrap()
        .model;
    let coords = root.join("trials/stoop_natural_coordinates.mot");
    for lowpass in [None, Some(6.0)] {
        let full = StatesMotion::read(&model, &coords, &MotionOptions::default(), lowpass).unwrap();
        let q = StatesMotion::read_positions(&model, &coords, &MotionOptions::default(), lowpass)
            .unwrap();
        assert_eq!(q.motion.time, full.motion.time);
        assert_eq!(q.motion.q, full.motion.q);
        assert_eq!(q.storage_rows, full.storage_rows);
        assert_eq!(q.cutoff, full.cutoff);
        assert!(q
            .motion
            .qdot
            .iter()
            .chain(&q.motion.qddot)
            .all(|&v| v == 0.0));
        assert!(full.motion.qdot.iter().any(|&v| v != 0.0));
    }
}

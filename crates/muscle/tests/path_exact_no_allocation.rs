//! Path lengths and the exact moment arms (`moment_arms_exact`) allocate
//! nothing per frame once the workspace has seen the frames: arm26
//! (cylinders and ellipsoids, muscles with and without wraps sharing one
//! workspace) along its IK motion, the third pass counted.

use msk_test_support::alloc::{allocations, Counting};

use msk_mechanics::kinematics::{update_positions, Data};
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_model::coupling::Coupling;
use msk_model::osim;
use msk_muscle::path::{evaluate_path, moment_arms_exact, PathSet, PathWorkspace};
use msk_test_support::reference::reference_file;

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn exact_moment_arms_do_not_allocate_per_frame() {
    let test = "exact_moment_arms_do_not_allocate_per_frame";
    let Some(model_path) = reference_file(test, "opensim-core/staticopt_arm26/arm26.osim") else {
        return;
    };
    let Some(mot) = reference_file(
        test,
        "opensim-core/staticopt_arm26/arm26_InverseKinematics.mot",
    ) else {
        return;
    };
    let model = osim::read(&model_path).expect("model").model;
    let paths = PathSet::new(&model).expect("paths");
    let motion = Motion::read(&model, &mot, &MotionOptions::default()).expect("motion");
    let mut coupling = Coupling::new(&model).expect("coupling");
    let mut data = Data::new(&model);
    let mut ws = PathWorkspace::new(&model);
    let mut arms = vec![0.0; model.coordinates.len()];
    let mut sink = 0.0;
    let (mut counted, mut in_lengths) = (0, 0);
    for _pass in 0..3 {
        let before = allocations();
        in_lengths = 0;
        for f in 0..motion.len() {
            update_positions(&model, &mut data, motion.q(f));
            coupling.update(motion.q(f));
            for p in &paths.paths {
                let b = allocations();
                sink += evaluate_path(&model, &data, p, &mut ws).length;
                in_lengths += allocations() - b;
                moment_arms_exact(&model, &data, p, &coupling, &mut ws, &mut arms);
                sink += arms[0];
            }
        }
        counted = allocations() - before;
    }
    eprintln!("{counted} allocations, {in_lengths} of them in evaluate_path");
    assert!(sink.is_finite());
    assert_eq!(
        counted,
        0,
        "{counted} allocations in {} frames",
        motion.len()
    );
}

//! OpenSim's `testJointReactions`: SinglePin and DoublePendulum3D, plain
//! and FrameKeyword setups, reproduce their standards (OpenSim's RMS
//! metric, columns matched by label) with the accelerations `read_setup`
//! chooses, OpenSim's forward dynamics: within 1e-8 per column, the
//! standards' own digits (upstream asserts 1e-5). The kinematic
//! accelerations are reported too: they miss by the spline error, 8e-3 to
//! 1.2e-2.

use std::path::Path;

use msk_formats::compare::compare_column_rms;
use msk_formats::read_storage;
use msk_jra::tool::{read_setup, run};
use msk_jra::Accelerations;
use msk_test_support::reference::reference_file;

fn check(test: &str, setup: &str, standard: &str) {
    let Some(setup_path) = reference_file(test, &format!("opensim-core/jointreaction/{setup}"))
    else {
        return;
    };
    let dir = setup_path.parent().unwrap_or(Path::new("."));
    let standard = read_storage(&dir.join(standard)).expect("standard");
    let mut s = read_setup(&setup_path).expect("setup");
    assert_eq!(s.inputs.accelerations, Accelerations::ForwardDynamics);
    let model = msk_model::osim::read(&s.model_file).expect("model").model;
    for (mode, bound) in [
        (Accelerations::ForwardDynamics, 1e-8),
        (Accelerations::Kinematics, f64::INFINITY),
    ] {
        s.inputs.accelerations = mode;
        let r = run(&model, &s.inputs).expect("run");
        // The plain SinglePin standard was re-saved with 10 digits and one
        // row fewer (the states' duplicate end time): OpenSim's metric
        // matches by time, so only the span is checked.
        let (rt, st) = (&r.table.time, &standard.time);
        assert!(rt[0] <= st[0] && rt[rt.len() - 1] >= st[st.len() - 1] - 1e-9);
        assert_eq!(r.table.labels, standard.labels, "{setup}: labels");
        let rms = compare_column_rms(&r.table, &standard);
        assert_eq!(rms.len(), standard.ncols(), "{setup}: compared columns");
        let (worst, w) = rms
            .iter()
            .fold(("", 0.0f64), |a, (l, v)| if *v > a.1 { (l, *v) } else { a });
        println!("{setup} {mode:?}: worst column RMS {w:.3e} ({worst})");
        for (label, v) in &rms {
            assert!(*v < bound, "{setup} {mode:?}: {label} RMS {v:e}");
        }
    }
}

#[test]
fn single_pin() {
    check(
        "single_pin",
        "SinglePin_Setup_JointReaction.xml",
        "std_SinglePin_JointReaction_ReactionLoads.sto",
    );
}

#[test]
fn single_pin_frame_keyword() {
    check(
        "single_pin_frame_keyword",
        "SinglePin_Setup_JointReaction_FrameKeyword.xml",
        "std_SinglePin_JointReaction_ReactionLoads_FrameKeyword.sto",
    );
}

#[test]
fn double_pendulum_3d() {
    check(
        "double_pendulum_3d",
        "DoublePendulum3D_Setup_JointReaction.xml",
        "std_DoublePendulum3D_JointReaction_ReactionLoads.sto",
    );
}

#[test]
fn double_pendulum_3d_frame_keyword() {
    check(
        "double_pendulum_3d_frame_keyword",
        "DoublePendulum3D_Setup_JointReaction_FrameKeyword.xml",
        "std_DoublePendulum3D_JointReaction_ReactionLoads_FrameKeyword.sto",
    );
}

//! `--weld-average` on a generated trial, as `msk-ehfm approach3` runs it:
//! IK of the body model on the noisy markers, the welds from the
//! handling phase (`handling_hand_poses`), then approach-3 IK on the
//! welded model. The averaged welds are within a millimetre and a degree
//! of the true box-in-hand pose, and approach-3 IK fits the markers at
//! least as well as with the t_1 weld.
//!
//! Before the welds were taken from one IK configuration, each hand's
//! average was right on its own (0.2 mm, 0.05 deg on stoop_fast) but the
//! two together asked for a hand-to-hand pose no IK frame has, which the
//! 5-degree-of-freedom arms close only far from the measured posture: IK
//! held the loop with the markers 4-5 cm off (worst frame RMS 29.3 mm
//! here, 36.4 mm through `msk-ehfm approach3`, against 8.2 mm with the
//! t_1 weld). The weld fit asserted below (`<=` the t_1 weld, < 5 mm)
//! measured 4.05 mm against 8.23 mm.

mod support;

use std::path::Path;

use msk_ehfm::approach1::Hands;
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::welded::{handling_hand_poses, weld_box_at};
use msk_ik::{run, IkRun, RunOptions, Tasks};
use msk_model::formats::{read_trc, MarkerTable};
use msk_model::kinematics::{self, Data};
use msk_model::model::Model;
use msk_model::motion::Motion;
use nalgebra::{IsometryMatrix3, UnitQuaternion};

fn ik(model: &Model, markers: &MarkerTable, window: Option<[f64; 2]>) -> IkRun {
    let tasks = Tasks::resolve(model, &markers.marker_names, &[], None, "trc", "-").unwrap();
    let options = RunOptions {
        time_range: window,
        ..RunOptions::default()
    };
    run(model, markers, tasks, &options, "trc").unwrap()
}

fn worst_rms(r: &IkRun) -> f64 {
    r.errors.iter().map(|e| e[1]).fold(0.0, f64::max)
}

#[test]
fn averaged_weld_is_the_true_grip_and_fits_as_well_as_the_t1_weld() {
    let (model, trial) = support::generate("stoop_fast");
    let spec = BoxSpec::standard();
    let i1 = trial.handling.iter().position(|&h| h).unwrap();
    let i3 = trial.handling.iter().rposition(|&h| h).unwrap();
    let window = [trial.time[i1], trial.time[i3]];
    let columns = spec.marker_columns(&trial.marker_names).unwrap();
    let path = support::fixtures().join("trials/stoop_fast_markers.trc");
    let markers = read_trc(&path).unwrap().to_meters();
    let body = ik(&model, &markers, None);
    let n = model.coordinates.len();
    let frames = body.times.len();
    let motion = Motion {
        time: body.times.clone(),
        n,
        q: body.q.clone(),
        qdot: vec![0.0; n * frames],
        qddot: vec![0.0; n * frames],
        columns: vec![None; n],
    };
    let k1 = body
        .times
        .iter()
        .position(|&t| (t - window[0]).abs() < 1e-9)
        .unwrap();
    let q1 = motion.q(k1).to_vec();
    let pose = spec.pose(markers.frame(i1), &columns).unwrap();
    let hands = Hands::default();
    let bodies = hands.body_indices(&model, Path::new("m")).unwrap();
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
    kinematics::update_positions(&model, &mut data, &q1);
    let at_t1: Vec<IsometryMatrix3<f64>> = bodies.iter().map(|&b| data.body_pose[b]).collect();

    // The true grip: the generating coordinates and the noise-free box.
    kinematics::update_positions(&model, &mut data, &trial.q[i1]);
    let truth = spec.pose(trial.frame_markers(i1), &columns).unwrap();
    let truth = IsometryMatrix3::from_parts(truth.translation, truth.rotation.to_rotation_matrix());
    let measured =
        IsometryMatrix3::from_parts(pose.translation, pose.rotation.to_rotation_matrix());
    for (h, &b) in bodies.iter().enumerate() {
        let grip = |hand: &IsometryMatrix3<f64>| {
            let d = (data.body_pose[b].inverse() * truth).inverse() * (hand.inverse() * measured);
            let angle = UnitQuaternion::from_rotation_matrix(&d.rotation).angle();
            (d.translation.vector.norm(), angle.to_degrees())
        };
        let (dx, da) = grip(&averaged[h]);
        let (dx1, da1) = grip(&at_t1[h]);
        eprintln!(
            "hand {h}: averaged grip off by {:.2} mm, {da:.3} deg (t_1: {:.2} mm, {da1:.3} deg)",
            dx * 1e3,
            dx1 * 1e3
        );
        assert!(dx < 1e-3 && da < 1.0, "{dx} m, {da} deg");
    }

    let fit = |hand_poses: &[IsometryMatrix3<f64>]| {
        let w = weld_box_at(
            &model,
            &q1,
            &spec,
            &pose,
            hand_poses,
            &hands,
            true,
            Path::new("m"),
        )
        .unwrap();
        let r = ik(&w.model, &markers, Some(window));
        let loop_error = r
            .reports
            .iter()
            .map(|p| p.constraint_error)
            .fold(0.0, f64::max);
        (worst_rms(&r), loop_error)
    };
    let (averaged_rms, averaged_loop) = fit(&averaged);
    let (t1_rms, t1_loop) = fit(&at_t1);
    eprintln!(
        "approach-3 IK worst frame RMS: averaged weld {:.2} mm (loop {averaged_loop:.1e}), t_1 weld {:.2} mm (loop {t1_loop:.1e})",
        averaged_rms * 1e3,
        t1_rms * 1e3
    );
    assert!(averaged_loop < 1e-9 && t1_loop < 1e-9);
    assert!(averaged_rms <= t1_rms, "{averaged_rms} vs {t1_rms}");
    // 1 mm marker noise: the true weld gives 1.8 mm (welded_ik.rs).
    assert!(averaged_rms < 5e-3, "{averaged_rms}");
}

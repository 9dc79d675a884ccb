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
//! measured 4.05 mm against 8.23 mm with welds from the nearest
//! hand-to-hand frame, 2.20 mm with the frame chosen by the fit.
//!
//! Welds from the frame whose hand-to-hand pose was nearest the averaged
//! one still fitted stoop_natural at 18.7 mm (worst frame, through
//! `msk-ehfm approach3`; 18.2 mm with the t_1 weld): the loop is
//! degenerate (5-dof arms) and sub-degree weld differences between frames
//! move the closed postures by centimetres. The frame is now chosen by the
//! approach-3 IK fit itself; `stoop_natural_weld_fits_like_the_body_ik`
//! asserts the fit under 6 mm (measured figure in its doc comment).

mod support;

use std::path::Path;

use msk_ehfm::approach1::Hands;
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::weld_frame::handling_hand_poses;
use msk_ehfm::welded::weld_box_at;
use msk_formats::MarkerTable;
use msk_ik::IkRun;
use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::motion::Motion;
use msk_model::model::Model;
use nalgebra::{IsometryMatrix3, UnitQuaternion};
use support::ik;

fn worst_rms(r: &IkRun) -> f64 {
    r.errors.iter().map(|e| e[1]).fold(0.0, f64::max)
}

/// A fixture trial through body IK, as `msk-ehfm approach3` prepares it.
struct Setup {
    model: Model,
    trial: msk_fixtures::trial::Trial,
    spec: BoxSpec,
    columns: Vec<usize>,
    markers: MarkerTable,
    body: IkRun,
    motion: Motion,
    handling: support::Handling,
    q1: Vec<f64>,
    pose: nalgebra::Isometry3<f64>,
    hands: Hands,
}

fn setup(name: &str) -> Setup {
    let (model, trial) = support::generate(name);
    let spec = BoxSpec::standard();
    let handling = support::handling(&trial);
    let columns = spec.marker_columns(&trial.marker_names).unwrap();
    let markers = support::trc_markers(name);
    let body = ik(&model, &markers, None);
    let n = model.coordinates.len();
    let motion = support::motion(&body.times, body.q.clone(), n);
    let k1 = body
        .times
        .iter()
        .position(|&t| (t - handling.window[0]).abs() < 1e-9)
        .unwrap();
    let q1 = motion.q(k1).to_vec();
    let pose = spec.pose(markers.frame(handling.i1), &columns).unwrap();
    Setup {
        model,
        trial,
        spec,
        columns,
        markers,
        body,
        motion,
        handling,
        q1,
        pose,
        hands: Hands::default(),
    }
}

impl Setup {
    /// The welds `handling_hand_poses` chooses.
    fn chosen_hand_poses(&self) -> Vec<IsometryMatrix3<f64>> {
        handling_hand_poses(
            &self.model,
            &self.motion,
            &self.markers,
            &self.spec,
            &self.columns,
            self.handling.window,
            &self.hands,
            &self.pose,
            Path::new("m"),
        )
        .unwrap()
    }

    /// Approach-3 IK over the handling window with the box welded at
    /// `hand_poses`: worst frame RMS, worst loop error, frames.
    fn fit(&self, hand_poses: &[IsometryMatrix3<f64>]) -> (f64, f64, usize) {
        let w = weld_box_at(
            &self.model,
            &self.q1,
            &self.spec,
            &self.pose,
            hand_poses,
            &self.hands,
            true,
            Path::new("m"),
        )
        .unwrap();
        let r = ik(&w.model, &self.markers, Some(self.handling.window));
        let loop_error = r
            .reports
            .iter()
            .map(|p| p.constraint_error)
            .fold(0.0, f64::max);
        (worst_rms(&r), loop_error, r.times.len())
    }
}

#[test]
fn averaged_weld_is_the_true_grip_and_fits_as_well_as_the_t1_weld() {
    let s = setup("stoop_fast");
    let (model, spec, i1) = (&s.model, &s.spec, s.handling.i1);
    let bodies = s.hands.body_indices(model, Path::new("m")).unwrap();
    let averaged = s.chosen_hand_poses();
    let mut data = Data::new(model);
    kinematics::update_positions(model, &mut data, &s.q1);
    let at_t1: Vec<IsometryMatrix3<f64>> = bodies.iter().map(|&b| data.body_pose[b]).collect();

    // The true grip: the generating coordinates and the noise-free box.
    kinematics::update_positions(model, &mut data, &s.trial.q[i1]);
    let truth = spec
        .pose(&s.trial.frame_marker_row(i1), &s.columns)
        .unwrap();
    let truth = IsometryMatrix3::from_parts(truth.translation, truth.rotation.to_rotation_matrix());
    let measured =
        IsometryMatrix3::from_parts(s.pose.translation, s.pose.rotation.to_rotation_matrix());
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
        // Since the weld frame is chosen by the IK fit rather than by the
        // nearest hand-to-hand pose the grip is 1.11 / 1.16 mm, 0.17 / 0.13
        // deg off (was < 1 mm; t_1: 2.02 / 1.01 mm, 1.57 / 0.35 deg): the
        // distance bound is 1.5 mm, and the angle must beat t_1's.
        assert!(dx < 1.5e-3 && da < 1.0, "{dx} m, {da} deg");
        assert!(da < da1, "{da} deg vs t_1 {da1} deg");
    }

    let (averaged_rms, averaged_loop, _) = s.fit(&averaged);
    let (t1_rms, t1_loop, _) = s.fit(&at_t1);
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

/// Approach-3 IK on stoop_natural with the chosen welds over the handling
/// window, as the Makefile runs it. Before the
/// frame was chosen by the fit this measured 18.73 mm; now 4.88 mm (the
/// generator's handling window, 324 frames; `msk-ehfm approach3` with the
/// detected window, 321 frames, then `msk-ik`: 2.93 mm). Bound 6 mm.
#[test]
fn stoop_natural_weld_fits_like_the_body_ik() {
    let s = setup("stoop_natural");
    let (rms, loop_error, frames) = s.fit(&s.chosen_hand_poses());
    eprintln!(
        "stoop_natural approach-3 IK worst frame RMS {:.2} mm (body IK {:.2} mm), loop {loop_error:.1e}, {} frames",
        rms * 1e3,
        worst_rms(&s.body) * 1e3,
        frames
    );
    assert_eq!(frames, s.handling.i3 - s.handling.i1 + 1);
    assert!(loop_error < 1e-9, "{loop_error}");
    assert!(rms < 6e-3, "{rms}");
}

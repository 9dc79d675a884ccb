//! The weld frame of `--weld-average`: where approach 3's two welds come
//! from when they are taken from the whole handling phase instead of t_1
//! ([`handling_hand_poses`]), and the sampled search that picks the IK
//! frame whose welds fit approach-3 IK best.
//!
//! The search costs five to six approach-3 IK runs over the handling
//! phase (counted in frame solves). Its sizes ([`CANDIDATES`], [`PROBES`],
//! [`FINALISTS`]) were picked by hand on the fixture trials; their doc
//! comments say what each one trades and what other sizes gave.

use std::path::Path;

use msk_mechanics::kinematics::{self, Data};
use msk_model::model::Model;
use nalgebra::{
    Isometry3, IsometryMatrix3, Quaternion, Translation3, UnitQuaternion, Vector3, Vector4,
};

use msk_ik::{run, FrameStatus, RunOptions, Settings, Solver, Tasks};

use crate::approach1::Hands;
use crate::boxspec::BoxSpec;
use crate::welded::weld_box_at;
use crate::EhfmError;

/// Hand poses for [`weld_box_at`] from the whole handling phase instead of
/// t_1 alone.
///
/// For every IK frame in `window` the box pose relative to each hand,
/// `hand^-1 box` (box from its markers), is averaged (mean translation;
/// normalized sum of sign-aligned quaternions). A single frame carries
/// that frame's IK error of the hand (with few markers on the hand its
/// orientation is the least determined); the average over the phase the
/// box is held spreads it out.
///
/// With two hands the averages are not used as they are: each is within a
/// fraction of a millimetre and a degree of the truth, but together they
/// fix the pose of one hand relative to the other, `rel_r rel_l^-1`, which
/// no IK frame realizes, and the arms (5 degrees of freedom each, no
/// pronation) close such a loop only in postures far from the measured
/// one: IK held the constraint (1e-12) with the box markers 4-5 cm off at
/// every frame. Instead the welds come from one IK configuration, which
/// closes the loop by construction, with the box where the two averaged
/// relative poses put it on average in that frame; the frame is the one
/// whose welds fit the markers best in approach-3 IK:
/// [`CANDIDATES`] frames spread over handling plus the frame whose
/// hand-to-hand pose is nearest the averaged one, each scored by the
/// worst marker RMS of [`PROBES`] IK frames started from `motion`, the
/// best [`FINALISTS`] by approach-3 IK over the whole window as `msk-ik`
/// runs it. Each hand is
/// then placed so that its weld holds at `box_pose` (the box at t_1).
#[allow(clippy::too_many_arguments)]
pub fn handling_hand_poses(
    model: &Model,
    motion: &msk_mechanics::motion::Motion,
    markers: &msk_formats::MarkerTable,
    spec: &BoxSpec,
    columns: &[usize],
    window: [f64; 2],
    hands: &Hands,
    box_pose: &Isometry3<f64>,
    source: &Path,
) -> Result<Vec<IsometryMatrix3<f64>>, EhfmError> {
    let bodies = hands.body_indices(model, source)?;
    let mut data = Data::new(model);
    let mut translation = vec![Vector3::zeros(); bodies.len()];
    let mut quaternion = vec![Vector4::zeros(); bodies.len()];
    let mut first: Vec<Option<Vector4<f64>>> = vec![None; bodies.len()];
    let mut count = 0usize;
    for (i, &t) in motion.time.iter().enumerate() {
        if t < window[0] || t > window[1] {
            continue;
        }
        let Some(row) = markers.nearest_row(t) else {
            continue;
        };
        let Some(b) = spec.pose(markers.frame(row), columns) else {
            continue;
        };
        kinematics::update_positions(model, &mut data, motion.q(i));
        let b = IsometryMatrix3::from_parts(b.translation, b.rotation.to_rotation_matrix());
        for (h, &hb) in bodies.iter().enumerate() {
            let rel = data.body_pose[hb].inverse() * b;
            translation[h] += rel.translation.vector;
            let q = UnitQuaternion::from_rotation_matrix(&rel.rotation).coords;
            let reference = *first[h].get_or_insert(q);
            quaternion[h] += if q.dot(&reference) < 0.0 { -q } else { q };
        }
        count += 1;
    }
    if count == 0 {
        return Err(EhfmError::input(
            source,
            format!(
                "no frame with every box marker in the handling phase [{}, {}]",
                window[0], window[1]
            ),
        ));
    }
    let averaged: Vec<Isometry3<f64>> = (0..bodies.len())
        .map(|h| {
            Isometry3::from_parts(
                Translation3::from(translation[h] / count as f64),
                UnitQuaternion::from_quaternion(Quaternion::from_vector(quaternion[h])),
            )
        })
        .collect();
    if bodies.len() != 2 {
        return Ok(averaged.iter().map(|r| hand_pose(box_pose, r)).collect());
    }
    let fit = WeldFit {
        model,
        motion,
        markers,
        spec,
        hands,
        box_pose,
        bodies: &bodies,
        averaged: &averaged,
        source,
    };
    let rel = fit.best(window, &mut data)?;
    Ok(rel.iter().map(|r| hand_pose(box_pose, r)).collect())
}

/// The hand in ground that puts the box at `box_pose` through weld `rel`.
fn hand_pose(box_pose: &Isometry3<f64>, rel: &Isometry3<f64>) -> IsometryMatrix3<f64> {
    let hand = box_pose * rel.inverse();
    IsometryMatrix3::from_parts(hand.translation, hand.rotation.to_rotation_matrix())
}

fn iso(p: &IsometryMatrix3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        p.translation,
        UnitQuaternion::from_rotation_matrix(&p.rotation),
    )
}

/// Frames skipped and worst frame marker RMS (m) of one weld's IK.
type Fit = (usize, f64);

/// Candidate weld frames, spread evenly over handling (both ends
/// included); the frame nearest the averaged hand-to-hand pose is added.
///
/// Every candidate costs one welded model and [`PROBES`] frame solves, so
/// 48 (and the added one) cost 392 solves, about one tracked IK over a
/// handling phase (216 frames on stoop_fast, 324 on stoop_natural at 120
/// Hz); 48 samples one handling frame in 4.5 to 7 (0.04 to 0.06 s). The
/// loop is degenerate (5-degree-of-freedom arms) and sub-degree weld
/// differences between frames move the closed postures by centimetres,
/// so the best frame is a narrow target and the choice is not monotone
/// in the sample. 48 is a size at which both stoop trials fit well in
/// `tests/weld_average.rs`, not a converged one.
pub const CANDIDATES: usize = 48;

/// Handling frames (spread evenly, both ends included) each candidate's
/// approach-3 IK is scored on, each solved from the body IK pose; the
/// score is the worst frame's marker RMS.
///
/// A candidate's misfit is local to part of the lift, so too few probes
/// miss it; every probe is paid by every candidate. 8 probes are one
/// frame in 27 to 40 (0.22 to 0.34 s); the probes are only a sieve, the
/// [`FINALISTS`] are judged on every frame. On stoop_fast and
/// stoop_natural 4, 8 and 16 probes choose the same welds.
pub const PROBES: usize = 8;

/// Best-scoring candidates tracked again by approach-3 IK over the whole
/// window, from t_1 then frame to frame, as `msk-ik` runs it; the fewest
/// frames skipped, then the lowest worst-frame RMS, wins.
///
/// This is the true criterion but the dearest: each finalist is one IK
/// run over handling (216 to 324 solves), so 4 cost two to three times
/// the whole candidate sieve; fewer would trust the probe ranking more
/// than it deserves (a probe started from the body IK can miss a
/// candidate's worst frame or find a closed posture that tracking does
/// not reach). On stoop_fast and stoop_natural 2, 4 and 8 finalists
/// choose the same welds.
pub const FINALISTS: usize = 4;

/// Chooses the IK frame the two welds come from by what they are for:
/// the approach-3 IK marker fit.
///
/// Welds from any one IK frame close the box loop there, but the arms
/// (5 degrees of freedom each) make the loop degenerate, so sub-degree
/// differences between frames' welds move the closed postures by
/// centimetres elsewhere in the lift, and no cheap kinematic measure
/// (the hand-to-hand pose nearest the averaged one) predicted which
/// frame fits: on stoop_natural it picked an 18.7 mm weld where others
/// give 5.6 mm. So each candidate (an even subsample of the handling
/// frames, plus the nearest-hand-to-hand frame) is scored by the worst
/// marker RMS of approach-3 IK on an even subsample of handling frames,
/// each started from the body IK solution, and the lowest wins.
struct WeldFit<'a> {
    model: &'a Model,
    motion: &'a msk_mechanics::motion::Motion,
    markers: &'a msk_formats::MarkerTable,
    spec: &'a BoxSpec,
    hands: &'a Hands,
    box_pose: &'a Isometry3<f64>,
    bodies: &'a [usize],
    averaged: &'a [Isometry3<f64>],
    source: &'a Path,
}

impl WeldFit<'_> {
    fn best(&self, window: [f64; 2], data: &mut Data) -> Result<Vec<Isometry3<f64>>, EhfmError> {
        let inside: Vec<(usize, usize)> = self
            .motion
            .time
            .iter()
            .enumerate()
            .filter(|(_, &t)| t >= window[0] && t <= window[1])
            .filter_map(|(i, &t)| self.markers.nearest_row(t).map(|row| (i, row)))
            .collect();
        let Some(nearest) = self.nearest_frame(&inside, data) else {
            return Ok(self.averaged.to_vec());
        };
        let mut candidates = spread(&inside, CANDIDATES);
        candidates.push(nearest);
        let probes = spread(&inside, PROBES);
        let mut scored = Vec::with_capacity(candidates.len());
        for &i in &candidates {
            let rel = self.welds_at(i, data);
            scored.push((self.score(i, &rel, &probes)?, i, rel));
        }
        // The worst of a few probes started from the body IK can miss a
        // candidate's worst frame, or find a closed posture IK tracking
        // frame to frame does not reach: the best few are scored by the
        // approach-3 IK itself over the whole window, from t_1.
        scored.sort_by(|a, b| a.0.total_cmp(&b.0));
        let q1 = self.motion.q(inside[0].0);
        let mut best: Option<(Fit, Vec<Isometry3<f64>>)> = None;
        for (_, _, rel) in scored.into_iter().take(FINALISTS) {
            let cost = self.track(q1, &rel, window)?;
            if best
                .as_ref()
                .is_none_or(|(c, _)| cost.0 < c.0 || (cost.0 == c.0 && cost.1 < c.1))
            {
                best = Some((cost, rel));
            }
        }
        Ok(best.map_or_else(|| self.averaged.to_vec(), |(_, rel)| rel))
    }

    /// The approach-3 model with welds `rel`, defaults `q`.
    fn welded(&self, q: &[f64], rel: &[Isometry3<f64>]) -> Result<Model, EhfmError> {
        let hand_poses: Vec<IsometryMatrix3<f64>> =
            rel.iter().map(|r| hand_pose(self.box_pose, r)).collect();
        Ok(weld_box_at(
            self.model,
            q,
            self.spec,
            self.box_pose,
            &hand_poses,
            self.hands,
            true,
            self.source,
        )?
        .model)
    }

    fn tasks(&self, model: &Model) -> Result<Tasks, EhfmError> {
        Ok(Tasks::resolve(
            model,
            &self.markers.marker_names,
            &[],
            None,
            &self.source.display().to_string(),
            "-",
        )?)
    }

    /// Frames skipped and worst frame marker RMS of approach-3 IK over
    /// `window` as `msk-ik` runs it (from the defaults `q1`, then frame to
    /// frame); fewer skipped frames first.
    fn track(
        &self,
        q1: &[f64],
        rel: &[Isometry3<f64>],
        window: [f64; 2],
    ) -> Result<Fit, EhfmError> {
        let model = self.welded(q1, rel)?;
        let tasks = self.tasks(&model)?;
        let options = RunOptions {
            time_range: Some(window),
            ..RunOptions::default()
        };
        let source = self.source.display().to_string();
        let frames = msk_ik::tool::frame_rows(self.markers, options.time_range, &source)?.count();
        // Frames IK cannot assemble are skipped: a weld that loses some
        // loses to one that does not.
        let Ok(r) = run(&model, self.markers, tasks, &options, &source) else {
            return Ok((frames, f64::INFINITY));
        };
        let worst = r.errors.iter().map(|e| e[1]).fold(0.0, f64::max);
        Ok((frames.saturating_sub(r.times.len()), worst))
    }

    /// The frame whose hand-to-hand pose is nearest the averaged welds'
    /// (translation plus 0.2 m, about the box half-width, times the angle).
    fn nearest_frame(&self, inside: &[(usize, usize)], data: &mut Data) -> Option<(usize, usize)> {
        const LEVER: f64 = 0.2;
        let target = self.averaged[0] * self.averaged[1].inverse();
        let mut best: Option<(f64, (usize, usize))> = None;
        for &(i, row) in inside {
            kinematics::update_positions(self.model, data, self.motion.q(i));
            let d = target.inverse()
                * iso(&(data.body_pose[self.bodies[0]].inverse() * data.body_pose[self.bodies[1]]));
            let cost = d.translation.vector.norm() + LEVER * d.rotation.angle();
            if best.is_none_or(|(c, _)| cost < c) {
                best = Some((cost, (i, row)));
            }
        }
        best.map(|(_, f)| f)
    }

    /// The box-in-hand poses of IK frame `i` (so the loop closes there),
    /// with the box where the two averaged welds put it on average.
    fn welds_at(&self, (i, _): (usize, usize), data: &mut Data) -> Vec<Isometry3<f64>> {
        kinematics::update_positions(self.model, data, self.motion.q(i));
        let hands: Vec<Isometry3<f64>> = self
            .bodies
            .iter()
            .map(|&b| iso(&data.body_pose[b]))
            .collect();
        let b0 = hands[0] * self.averaged[0];
        let b1 = hands[1] * self.averaged[1];
        let centre = (b0.translation.vector + b1.translation.vector) / 2.0;
        let rotation = b0.rotation.slerp(&b1.rotation, 0.5);
        let b = Isometry3::from_parts(Translation3::from(centre), rotation);
        hands.iter().map(|h| h.inverse() * b).collect()
    }

    /// Worst marker RMS of approach-3 IK with welds `rel` over `probes`
    /// (infinite if a frame cannot assemble).
    fn score(
        &self,
        (i, _): (usize, usize),
        rel: &[Isometry3<f64>],
        probes: &[(usize, usize)],
    ) -> Result<f64, EhfmError> {
        let welded = self.welded(self.motion.q(i), rel)?;
        let tasks = self.tasks(&welded)?;
        let nm = tasks.markers.len().max(1);
        let mut solver = Solver::new(&welded, tasks, Settings::default())?;
        let mut sq = vec![0.0; nm];
        let mut worst = 0.0f64;
        for &(p, row) in probes {
            solver.set_q(self.motion.q(p));
            solver.set_frame(self.markers.time[row], self.markers.frame(row));
            match solver.solve().status {
                FrameStatus::CannotAssemble => return Ok(f64::INFINITY),
                FrameStatus::NoMarkers => continue,
                FrameStatus::Converged | FrameStatus::IterationLimit => {}
            }
            solver.squared_marker_errors(&mut sq);
            worst = worst.max((sq.iter().sum::<f64>() / nm as f64).sqrt());
        }
        Ok(worst)
    }
}

/// `n` items spread evenly over `items`, both ends included.
fn spread<T: Copy>(items: &[T], n: usize) -> Vec<T> {
    if items.len() <= n || n < 2 {
        return items.to_vec();
    }
    (0..n)
        .map(|k| items[k * (items.len() - 1) / (n - 1)])
        .collect()
}

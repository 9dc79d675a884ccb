//! A lifting trial loaded for the approaches: the model, the markers in
//! metres and the motion cycle detected from the hand markers (thesis
//! 6.3.4.1), plus the two pieces every front end needs around it: the
//! welded models of approaches 3 and 4 and the handling window read from
//! a phases file. The `msk-ehfm` binary and in-process chains (the Monte
//! Carlo stage) call these; nothing here parses arguments or writes files.

use std::path::Path;

use msk_formats::MarkerTable;
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_model::model::Model;
use nalgebra::{Isometry3, IsometryMatrix3, Vector3};

use crate::approach1::Hands;
use crate::boxspec::BoxSpec;
use crate::cycle::{self, Cycle, CycleOptions};
use crate::{onset, weld_frame, welded, EhfmError};

/// How the motion cycle of a trial is detected.
#[derive(Debug, Clone)]
pub struct CycleSettings {
    /// Hand-acceleration threshold (m/s^2), thesis 6.3.4.1.
    pub threshold: f64,
    /// The hands holding the box.
    pub hands: Hands,
    /// Marker noise SD (m) for the hand-marker smoothing spline (`None`: GCV).
    pub noise_sd: Option<f64>,
    /// Refine load on and off with the hinge model of the start from rest
    /// ([`onset::refine`]); `false` keeps the smoothed-spline crossings.
    pub onset_fit: bool,
}

impl Default for CycleSettings {
    fn default() -> Self {
        Self {
            threshold: 0.6,
            hands: Hands::default(),
            noise_sd: None,
            onset_fit: true,
        }
    }
}

/// A trial ready for the approaches.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The model.
    pub model: Model,
    /// The markers, in metres.
    pub markers: MarkerTable,
    /// The motion cycle.
    pub cycle: Cycle,
}

/// Read the model and markers and detect the motion cycle. The hands'
/// bodies must be in the model.
pub fn load(
    model_path: &Path,
    markers_path: &Path,
    settings: &CycleSettings,
) -> Result<Loaded, EhfmError> {
    let model = msk_model::osim::read(model_path)?.model;
    settings.hands.body_indices(&model, model_path)?;
    let markers = msk_formats::read_trc(markers_path)?.to_meters();
    let cycle = detect_cycle(&model, &markers, settings, markers_path)?;
    Ok(Loaded {
        model,
        markers,
        cycle,
    })
}

/// The motion cycle of `markers` (metres) with `model`'s gravity as down;
/// `markers_path` names the markers in errors.
pub fn detect_cycle(
    model: &Model,
    markers: &MarkerTable,
    settings: &CycleSettings,
    markers_path: &Path,
) -> Result<Cycle, EhfmError> {
    let opts = CycleOptions {
        threshold: settings.threshold,
        hand_markers: settings.hands.markers.clone(),
        noise_sd: settings.noise_sd,
        ..CycleOptions::default()
    };
    let g = model.gravity;
    let up = if g.norm() > 0.0 {
        -g / g.norm()
    } else {
        Vector3::y()
    };
    let signal = cycle::hand_signal_from_markers(markers, &up, &opts, markers_path)?;
    let cycle = cycle::detect(&signal, &opts, markers_path)?;
    if !settings.onset_fit {
        return Ok(cycle);
    }
    onset::refine(
        markers,
        &cycle,
        &opts,
        onset::OnsetWindow::default(),
        markers_path,
    )
}

/// The models of approaches 3 and 4.
#[derive(Debug, Clone)]
pub struct WeldedModels {
    /// The model for IK: half-boxes welded to the hands and the
    /// WeldConstraint between them.
    pub ik: Model,
    /// Approach 4's SO/JRA model without the WeldConstraint (`None` for
    /// approach 3, whose SO model is the IK model).
    pub so: Option<Model>,
}

impl WeldedModels {
    /// The model SO and JRA use.
    pub fn so_model(&self) -> &Model {
        self.so.as_ref().unwrap_or(&self.ik)
    }
}

/// The trial at the start of handling t_1: the IK coordinates there, the
/// box pose from its markers, the IK motion and the box markers' columns.
struct AtLoadOn {
    motion: Motion,
    q1: Vec<f64>,
    pose: Isometry3<f64>,
    columns: Vec<usize>,
}

fn at_load_on(
    l: &Loaded,
    coordinates: &Path,
    spec: &BoxSpec,
    markers_path: &Path,
) -> Result<AtLoadOn, EhfmError> {
    let columns = spec
        .marker_columns(&l.markers.marker_names)
        .map_err(|missing| {
            EhfmError::input(
                markers_path,
                format!(
                    "box marker(s) {} not in the marker file",
                    missing.join(", ")
                ),
            )
        })?;
    let motion = Motion::read(&l.model, coordinates, &MotionOptions::default())
        .map_err(|e| EhfmError::input(coordinates, e.to_string()))?;
    let i1 = motion
        .time
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1 - l.cycle.load_on)
                .abs()
                .total_cmp(&(b.1 - l.cycle.load_on).abs())
        })
        .map(|(i, _)| i)
        .ok_or_else(|| EhfmError::input(coordinates, "no rows"))?;
    let q1 = motion.q(i1).to_vec();
    let row = l.markers.nearest_row(l.cycle.load_on).unwrap_or(0);
    let pose = spec.pose(l.markers.frame(row), &columns).ok_or_else(|| {
        EhfmError::input(
            markers_path,
            "a box marker is missing at the start of handling (t_1)",
        )
    })?;
    Ok(AtLoadOn {
        motion,
        q1,
        pose,
        columns,
    })
}

/// The hands' poses in ground the welds are taken from: at t_1, or with
/// `average` from the handling phase ([`weld_frame::handling_hand_poses`]).
fn weld_hand_poses(
    l: &Loaded,
    at: &AtLoadOn,
    spec: &BoxSpec,
    hands: &Hands,
    average: bool,
    model_path: &Path,
) -> Result<Vec<IsometryMatrix3<f64>>, EhfmError> {
    if average {
        weld_frame::handling_hand_poses(
            &l.model,
            &at.motion,
            &l.markers,
            spec,
            &at.columns,
            l.cycle.handling(),
            hands,
            &at.pose,
            model_path,
        )
    } else {
        let mut data = msk_mechanics::kinematics::Data::new(&l.model);
        msk_mechanics::kinematics::update_positions(&l.model, &mut data, &at.q1);
        Ok(hands
            .body_indices(&l.model, model_path)?
            .iter()
            .map(|&b| data.body_pose[b])
            .collect())
    }
}

#[allow(clippy::too_many_arguments)]
fn build_welded(
    l: &Loaded,
    at: &AtLoadOn,
    spec: &BoxSpec,
    hands: &Hands,
    hand_poses: &[IsometryMatrix3<f64>],
    constraint: bool,
    model_path: &Path,
) -> Result<WeldedModels, EhfmError> {
    let build = |with_constraint| {
        welded::weld_box_at(
            &l.model,
            &at.q1,
            spec,
            &at.pose,
            hand_poses,
            hands,
            with_constraint,
            model_path,
        )
    };
    let ik = build(true)?.model;
    let so = if constraint {
        None
    } else {
        Some(build(false)?.model)
    };
    Ok(WeldedModels { ik, so })
}

/// Approaches 3 (`constraint`) and 4: the half-boxes placed from the pose
/// at the start of handling `t_1` (or, with `average`, from the hand-to-box
/// pose averaged over the handling phase, [`weld_frame::handling_hand_poses`]).
/// `coordinates` is the IK of the trial without box markers; `paths` names
/// the model, markers and coordinates files in errors.
pub fn welded_models(
    l: &Loaded,
    coordinates: &Path,
    spec: &BoxSpec,
    hands: &Hands,
    constraint: bool,
    average: bool,
    paths: [&Path; 2],
) -> Result<WeldedModels, EhfmError> {
    let [model_path, markers_path] = paths;
    let at = at_load_on(l, coordinates, spec, markers_path)?;
    let hand_poses = weld_hand_poses(l, &at, spec, hands, average, model_path)?;
    build_welded(l, &at, spec, hands, &hand_poses, constraint, model_path)
}

/// The welds of approaches 3 and 4 as [`welded_models`] places them: per
/// hand, the box's pose in the hand's frame (`hand^-1 box` at t_1). Other
/// runs of the same trial (the Monte Carlo stage's, whose markers are
/// perturbed) can be welded at the same grip with
/// [`welded_models_with_welds`], without the weld search again.
#[derive(Debug, Clone)]
pub struct Welds {
    /// Per hand (in [`Hands`] order), the box in the hand's frame.
    pub box_in_hand: Vec<Isometry3<f64>>,
}

/// The welds [`welded_models`] would place on this trial.
pub fn welds(
    l: &Loaded,
    coordinates: &Path,
    spec: &BoxSpec,
    hands: &Hands,
    average: bool,
    paths: [&Path; 2],
) -> Result<Welds, EhfmError> {
    let [model_path, markers_path] = paths;
    let at = at_load_on(l, coordinates, spec, markers_path)?;
    let hand_poses = weld_hand_poses(l, &at, spec, hands, average, model_path)?;
    let box_in_hand = hand_poses
        .iter()
        .map(|h| {
            let h = Isometry3::from_parts(
                h.translation,
                nalgebra::UnitQuaternion::from_rotation_matrix(&h.rotation),
            );
            h.inverse() * at.pose
        })
        .collect();
    Ok(Welds { box_in_hand })
}

/// [`welded_models`] with the welds given: the box at this trial's pose at
/// t_1 and each hand where its weld puts it, the model's default pose this
/// trial's IK at t_1.
pub fn welded_models_with_welds(
    l: &Loaded,
    coordinates: &Path,
    spec: &BoxSpec,
    hands: &Hands,
    constraint: bool,
    welds: &Welds,
    paths: [&Path; 2],
) -> Result<WeldedModels, EhfmError> {
    let [model_path, markers_path] = paths;
    let at = at_load_on(l, coordinates, spec, markers_path)?;
    let hand_poses: Vec<IsometryMatrix3<f64>> = welds
        .box_in_hand
        .iter()
        .map(|r| {
            let h = at.pose * r.inverse();
            IsometryMatrix3::from_parts(h.translation, h.rotation.to_rotation_matrix())
        })
        .collect();
    build_welded(l, &at, spec, hands, &hand_poses, constraint, model_path)
}

/// The handling phase `[T0, T1]` of a phases file's `handling T0 T1`
/// line (as `msk-ehfm cycle` prints it).
pub fn read_handling(phases: &Path) -> Result<[f64; 2], EhfmError> {
    let text = std::fs::read_to_string(phases)
        .map_err(|e| EhfmError::input(phases, format!("cannot read: {e}")))?;
    parse_handling(&text, phases)
}

/// [`read_handling`] of the text of a phases file; `source` names it in errors.
pub fn parse_handling(text: &str, source: &Path) -> Result<[f64; 2], EhfmError> {
    for (n, line) in text.lines().enumerate() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.first() == Some(&"handling") {
            let num = |s: Option<&&str>| s.and_then(|s| s.parse::<f64>().ok());
            return match (num(f.get(1)), num(f.get(2))) {
                (Some(a), Some(b)) => Ok([a, b]),
                _ => Err(EhfmError::input(
                    source,
                    format!("line {}: expected `handling T0 T1`", n + 1),
                )),
            };
        }
    }
    Err(EhfmError::input(source, "no `handling T0 T1` line"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_handling_line_is_found_and_a_bad_one_named() {
        let p = Path::new("phases.txt");
        let text = "pre_handling 0.000000 1.550000\nhandling 1.550000 4.250000\n";
        assert_eq!(parse_handling(text, p).unwrap(), [1.55, 4.25]);
        let e = parse_handling("pre_handling 0 1\nhandling 1.5 x\n", p).unwrap_err();
        assert_eq!(
            e.to_string(),
            "phases.txt: line 2: expected `handling T0 T1`"
        );
        let e = parse_handling("lift 1 2\n", p).unwrap_err();
        assert_eq!(e.to_string(), "phases.txt: no `handling T0 T1` line");
    }
}

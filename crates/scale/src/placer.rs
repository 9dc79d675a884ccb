//! Marker placement (`MarkerPlacer::processModel`).
//!
//! The static trial is averaged over the time range (clipped to the data)
//! twice, as OpenSim does: IK tracks the plain row average of the frames
//! whose time lies in the range (`TimeSeriesTable::averageRow`: a marker
//! missing in any of those frames is missing from the pose), and the
//! markers are moved to the average that skips missing samples
//! (`MarkerData::averageFrames` over `findFrameRange`). Model markers the
//! trial does not have are deleted; one IK solve from the default pose
//! (with the MarkerPlacer's IKTaskSet and coordinate file) gives the
//! static pose; then every marker that is not `fixed` is moved to its
//! observed position expressed in its body.
//!
//! The static pose is solved, by default, as OpenSim solves it
//! ([`PoseSolver::Assembler`]: Simbody's Assembler at the
//! AssemblySolver's accuracy 1e-4, see [`crate::assembler`]: L-BFGS-B for
//! a model without constraint errors, IPOPT for one with couplers, locked
//! or prescribed coordinates). That stops short of the optimum, and the
//! markers are moved at that pose, so only this reproduces OpenSim's
//! placed markers: where a coordinate is poorly determined by the
//! markers (forearm rotation, a patella), the stop decides it.
//! [`PoseSolver::Optimum`] solves the same objective to convergence with
//! msk-ik (a lower objective, markers placed at the true least-squares
//! pose); it is also what the assembler path falls back to, with a
//! warning, for models the replay declines (weld or point constraints,
//! IPOPT paths not replayed).
//!
//! The static pose is written as the MarkerPlacer writes it, a states
//! storage of the placed model ([`crate::states`]).

use nalgebra::{Point3, Vector3};

use msk_formats::setup::MarkerPlacerSetup;
use msk_formats::trc::MarkerTable;
use msk_formats::Table;
use msk_ik::{run, FrameReport, FrameStatus, IkRun, RunOptions, Settings, Tasks};
use msk_mechanics::kinematics::{self, Data};
use msk_model::model::Model;

use crate::assembler::{assemble, AssemblyRun, OPENSIM_ACCURACY};
use crate::error::ScaleError;
use crate::markers::delete_unused_markers;
use crate::measure::find_frame_range;
use crate::states::static_pose_states;

/// How the static pose is solved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoseSolver {
    /// As OpenSim: Simbody's Assembler (L-BFGS-B) with this convergence
    /// tolerance (OpenSim's AssemblySolver: 1e-4). The default, because
    /// it reproduces OpenSim's placed markers.
    Assembler {
        /// L-BFGS-B projected-gradient tolerance (relative).
        accuracy: f64,
    },
    /// The exact optimum of the same objective (msk-ik).
    Optimum {
        /// msk-ik accuracy (steps stop below `accuracy / 100`).
        accuracy: f64,
    },
}

/// msk-ik accuracy of the exact optimum (also the fallback's).
pub const OPTIMUM_ACCURACY: f64 = 1e-9;

/// The exact-optimum solver at [`OPTIMUM_ACCURACY`].
pub const OPTIMUM: PoseSolver = PoseSolver::Optimum {
    accuracy: OPTIMUM_ACCURACY,
};

/// Settings of marker placement beyond the setup file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacerOptions {
    /// Move unfixed markers to the observed positions (OpenSim's
    /// `_moveModelMarkers`, always true there).
    pub move_model_markers: bool,
    /// The static-pose solver.
    pub solver: PoseSolver,
}

impl Default for PlacerOptions {
    fn default() -> Self {
        Self {
            move_model_markers: true,
            solver: PoseSolver::Assembler {
                accuracy: OPENSIM_ACCURACY,
            },
        }
    }
}

/// What marker placement produced.
#[derive(Debug, Clone)]
pub struct Placement {
    /// Time of the static pose (start of the clipped range).
    pub time: f64,
    /// The static pose, one value per coordinate.
    pub q: Vec<f64>,
    /// Total squared, RMS and maximum marker error of the pose (m^2, m, m).
    pub errors: [f64; 3],
    /// Markers deleted because the trial does not have them.
    pub deleted_markers: usize,
    /// Markers moved.
    pub moved_markers: usize,
    /// The static pose as the MarkerPlacer's states storage, for
    /// `output_motion_file` ([`crate::states`]).
    pub motion: Table,
    /// Non-fatal remarks.
    pub warnings: Vec<String>,
    /// How the assembler's optimizer ended, when it solved the pose
    /// (None: the exact optimum was solved).
    pub assembler: Option<AssemblyRun>,
}

/// Place the markers of `model` (already scaled) on the static trial
/// `trial` (metres). `coordinates` is the setup's coordinate file.
pub fn place_markers(
    model: &mut Model,
    setup: &MarkerPlacerSetup,
    trial: &MarkerTable,
    coordinates: Option<&Table>,
    options: &PlacerOptions,
    source: &str,
) -> Result<Placement, ScaleError> {
    let Some([mut t0, mut t1]) = setup.time_range else {
        return Err(ScaleError::input(
            "MarkerPlacer",
            "time_range is unspecified; expected two times",
        ));
    };
    if trial.nframes() == 0 {
        return Err(ScaleError::input(source, "the static trial has no frames"));
    }
    let (first, last) = (trial.time[0], trial.time[trial.nframes() - 1]);
    t0 = t0.max(first);
    t1 = t1.min(last);
    let in_range: Vec<usize> = (0..trial.nframes())
        .filter(|&i| trial.time[i] >= t0 && trial.time[i] <= t1)
        .collect();
    if in_range.is_empty() || t1 < t0 {
        return Err(ScaleError::input(
            source,
            format!(
                "MarkerPlacer time range {:?} holds no frame of the static trial (data from {first} to {last} s)",
                setup.time_range
            ),
        ));
    }
    let nm = trial.nmarkers();
    // TimeSeriesTable::averageRow: NaN propagates.
    let mut ik_frame = vec![Vector3::zeros(); nm];
    for &row in &in_range {
        for (a, p) in ik_frame.iter_mut().zip(trial.frame(row)) {
            *a += Vector3::from(*p);
        }
    }
    for a in &mut ik_frame {
        *a /= in_range.len() as f64;
    }
    if ik_frame.iter().all(|p| !p.iter().all(|v| v.is_finite())) {
        return Err(ScaleError::input(
            source,
            format!(
                "no marker is present in every frame from {t0} to {t1} s; the static pose has no usable marker"
            ),
        ));
    }
    // MarkerData::averageFrames: NaN samples skipped.
    let (start, end) = find_frame_range(&trial.time, [t0, t1], source)?;
    let mut move_frame = vec![Vector3::zeros(); nm];
    for (k, out) in move_frame.iter_mut().enumerate() {
        let (mut sum, mut n) = (Vector3::zeros(), 0usize);
        for row in start..=end {
            let p = Vector3::from(trial.frame(row)[k]);
            if p.iter().all(|v| v.is_finite()) {
                sum += p;
                n += 1;
            }
        }
        *out = if n > 0 {
            sum / n as f64
        } else {
            Vector3::repeat(f64::NAN)
        };
    }

    let deleted_markers = delete_unused_markers(model, &trial.marker_names);
    let tasks = Tasks::resolve(
        model,
        &trial.marker_names,
        &setup.tasks,
        coordinates,
        source,
        "MarkerPlacer IKTaskSet",
    )?;
    let pose = MarkerTable {
        marker_names: trial.marker_names.clone(),
        time: vec![t0],
        frame_numbers: vec![1],
        positions: ik_frame.iter().map(|&p| p.into()).collect(),
        data_rate: trial.data_rate,
        camera_rate: trial.camera_rate,
        units: trial.units,
        orig_data_rate: trial.orig_data_rate,
        orig_data_start_frame: trial.orig_data_start_frame,
        orig_num_frames: 1,
    };
    let mut warnings = Vec::new();
    let mut accuracy = OPTIMUM_ACCURACY;
    match options.solver {
        PoseSolver::Optimum { accuracy: a } => accuracy = a,
        PoseSolver::Assembler { accuracy } => {
            // Locked coordinates with a coordinate task are locked out of
            // the problem (`AssemblySolver::setupGoals`).
            let held: Vec<usize> = setup
                .tasks
                .iter()
                .filter(|t| t.apply && t.kind == msk_formats::setup::IkTaskKind::Coordinate)
                .filter_map(|t| model.coordinate_index(&t.name))
                .filter(|&k| model.coordinates[k].locked)
                .collect();
            match assemble(model, &tasks, &ik_frame, t0, accuracy, &held) {
                Ok(a) => {
                    let iterations = match &a.run {
                        AssemblyRun::Untouched => 0,
                        AssemblyRun::QuasiNewton(r) => r.iterations,
                        AssemblyRun::InteriorPoint(r) => r.iterations,
                    };
                    let solved = assembled_run(model, &tasks, &pose, &a.q, iterations);
                    warnings.extend(tasks.warnings.iter().cloned());
                    let mut placed = finish(
                        model,
                        trial,
                        &move_frame,
                        solved,
                        warnings,
                        options,
                        source,
                        [t0, t1],
                        deleted_markers,
                    )?;
                    placed.assembler = Some(a.run);
                    return Ok(placed);
                }
                Err(why) => {
                    warnings.push(format!(
                    "static pose: not solved as OpenSim's assembler does ({}); solved to the exact optimum instead",
                    why.0
                ));
                }
            }
        }
    }
    let run_options = RunOptions {
        time_range: None,
        settings: Settings {
            accuracy,
            ..Settings::default()
        },
        restarts: 3,
    };
    let solved = run(model, &pose, tasks, &run_options, source)?;
    finish(
        model,
        trial,
        &move_frame,
        solved,
        warnings,
        options,
        source,
        [t0, t1],
        deleted_markers,
    )
}

/// The IK-run view of an assembled pose: its errors and motion, as msk-ik
/// reports a frame (squared errors over every marker in use, 0 if missing).
fn assembled_run(
    model: &Model,
    tasks: &Tasks,
    pose: &MarkerTable,
    q: &[f64],
    iterations: usize,
) -> IkRun {
    let mut data = Data::new(model);
    kinematics::update_positions(model, &mut data, q);
    let (mut total, mut max, mut observed) = (0.0, 0.0f64, 0);
    let mut locations = Vec::with_capacity(3 * tasks.markers.len());
    for task in &tasks.markers {
        let m = &model.markers[task.marker];
        let p = kinematics::station_position(model, &data, m.body, &m.location);
        locations.extend_from_slice(p.as_slice());
        let o = Vector3::from(pose.positions[task.column]);
        if o.iter().all(|v| v.is_finite()) {
            let e = (p - o).norm_squared();
            total += e;
            max = max.max(e);
            observed += 1;
        }
    }
    let nm = tasks.markers.len().max(1) as f64;
    IkRun {
        times: pose.time.clone(),
        q: q.to_vec(),
        errors: vec![[total, (total / nm).sqrt(), max.sqrt()]],
        locations,
        reports: vec![FrameReport {
            status: FrameStatus::Converged,
            iterations,
            cost: f64::NAN,
            constraint_error: 0.0,
            markers_observed: observed,
        }],
        marker_names: tasks.markers.iter().map(|t| t.name.clone()).collect(),
        warnings: Vec::new(),
    }
}

/// Move the markers at the solved pose and assemble the [`Placement`].
#[allow(clippy::too_many_arguments)]
fn finish(
    model: &mut Model,
    trial: &MarkerTable,
    move_frame: &[Vector3<f64>],
    solved: IkRun,
    mut warnings: Vec<String>,
    options: &PlacerOptions,
    source: &str,
    [t0, t1]: [f64; 2],
    deleted_markers: usize,
) -> Result<Placement, ScaleError> {
    let q = solved.q.clone();
    let errors = solved.errors[0];
    let (motion, state_warnings) = static_pose_states(model, &q, t0);
    warnings.extend(solved.warnings);
    warnings.extend(state_warnings);

    let mut moved_markers = 0;
    if options.move_model_markers {
        let mut data = Data::new(model);
        kinematics::update_positions(model, &mut data, &q);
        for m in model.markers.iter_mut().filter(|m| !m.fixed) {
            let Some(k) = trial.marker_index(&m.name) else {
                continue;
            };
            let g = move_frame[k];
            if !g.iter().all(|v| v.is_finite()) {
                warnings.push(format!(
                    "marker {:?} has no valid coordinates in {source} between {t0} and {t1} s; not moved",
                    m.name
                ));
                continue;
            }
            m.location = (data.body_pose[m.body].inverse() * Point3::from(g)).coords;
            moved_markers += 1;
        }
    }
    Ok(Placement {
        time: t0,
        q,
        errors,
        deleted_markers,
        moved_markers,
        motion,
        warnings,
        assembler: None,
    })
}

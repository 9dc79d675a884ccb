//! A whole trial from files, as AnalyzeTool runs the JointReaction
//! analysis, and the setup file that describes it.
//!
//! Frames: every row of the coordinates (or states) file in the time range;
//! with `step_interval` n, the first and last rows and every row whose
//! absolute index in the file is a multiple of n (`Analysis::proceed`).
//! Speeds: the coordinate splines' derivatives ([`msk_mechanics::motion`]) or,
//! from a states file, its `<coordinate>_u` (or `.../speed`) columns.
//! Accelerations: as [`JraInputs::accelerations`] says; a setup read by
//! [`read_setup`] asks for OpenSim's, forward dynamics.
//!
//! With a forces file, [`run`] also reports whether the forces balance the
//! motion ([`crate::balance`], one warning per unbalanced coordinate with
//! its likely cause) and which settings recorded in the file's header
//! differ from this run's ([`crate::upstream`]).

use std::path::{Path, PathBuf};

use msk_formats::setup::{AnalysisKind, SetupFile};
use msk_formats::{read_storage, Precision, Table};
use msk_mechanics::loads::LoadSet;
use msk_mechanics::motion::{lowpass_at_file_times, Motion, MotionOptions};
use msk_model::model::MotionType;
use msk_model::Model;

use crate::actuators::{ActuatorForces, ActuatorSet};
use crate::balance::{BalanceCheck, BalanceReport};
use crate::output::{self, OutputOptions};
use crate::selection::{self, ReactionKey};
use crate::solver::{Accelerations, JointReaction};
use crate::upstream::{OwnSettings, Upstream, WINDOW_TOLERANCE};
use crate::JraError;

/// The kinematic input.
#[derive(Debug, Clone)]
pub enum KinematicInput {
    /// Coordinates only; speeds and accelerations from splines.
    Coordinates(PathBuf),
    /// A states file: coordinates and speeds; accelerations from splines
    /// of the coordinates.
    States(PathBuf),
}

/// Everything a run needs.
#[derive(Debug, Clone)]
pub struct JraInputs {
    /// Coordinates or states.
    pub kinematics: KinematicInput,
    /// Actuator forces (static optimization's `_force.sto`).
    pub forces: Option<PathBuf>,
    /// ExternalLoads XML.
    pub external_loads: Option<PathBuf>,
    /// `joint_names` (`ALL` or names).
    pub joints: Vec<String>,
    /// `apply_on_bodies`.
    pub on: Vec<String>,
    /// `express_in_frame`.
    pub frames: Vec<String>,
    /// Where accelerations come from.
    pub accelerations: Accelerations,
    /// Frames analysed: `[start, end]`.
    pub time_range: Option<[f64; 2]>,
    /// Low-pass cutoff (Hz) for a coordinates file (not a states file, as
    /// in OpenSim), applied before splining; `None`: unfiltered.
    pub lowpass: Option<f64>,
    /// Record every n-th row (absolute index), plus the first and last.
    pub step_interval: usize,
    /// Extra columns.
    pub output: OutputOptions,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct JraRun {
    /// The reaction table.
    pub table: Table,
    /// Notes for the user (the balance and settings checks' included).
    pub warnings: Vec<String>,
    /// Whether the forces balance the motion (with a forces file).
    pub balance: Option<BalanceReport>,
    /// Per frame, the unbalanced generalized force of every free
    /// coordinate (`unbalanced_<coordinate>`; with a forces file).
    pub balance_table: Option<Table>,
    /// The settings recorded in the forces file's header, if any.
    pub upstream: Option<Upstream>,
}

/// Speeds of a states file into `motion` (rotational ones in radians).
fn speeds_from_states(
    model: &Model,
    table: &Table,
    path: &Path,
    motion: &mut Motion,
) -> Result<(), JraError> {
    for (k, c) in model.coordinates.iter().enumerate() {
        let j = model.joints[c.joint].name.as_str();
        let candidates = [
            format!("{}_u", c.name),
            format!("/jointset/{j}/{}/speed", c.name),
            format!("{}/speed", c.name),
        ];
        let Some(col) = candidates.iter().find_map(|l| table.column_index(l)) else {
            if motion.columns[k].is_some() {
                return Err(JraError::Input {
                    path: path.to_path_buf(),
                    message: format!(
                        "states file: coordinate {:?} has a value column but no speed column \
                         (expected {:?})",
                        c.name, candidates[0]
                    ),
                });
            }
            continue;
        };
        let scale = if table.in_degrees && c.motion_type == MotionType::Rotational {
            1f64.to_radians()
        } else {
            1.0
        };
        for (f, &t) in motion.time.iter().enumerate() {
            let i = table.time.iter().position(|&x| x == t).unwrap_or(0);
            motion.qdot[f * motion.n + k] = table.row(i)[col] * scale;
        }
    }
    Ok(())
}

/// Run the analysis on `model`.
pub fn run(model: &Model, inputs: &JraInputs) -> Result<JraRun, JraError> {
    let mut warnings = Vec::new();
    let keys: Vec<ReactionKey> =
        selection::resolve(model, &inputs.joints, &inputs.on, &inputs.frames)?;
    let path = match &inputs.kinematics {
        KinematicInput::Coordinates(p) | KinematicInput::States(p) => p.clone(),
    };
    let table = read_storage(&path)?;
    let filtered = match (&inputs.kinematics, inputs.lowpass) {
        (KinematicInput::Coordinates(_), Some(fc)) => {
            if !(fc > 0.0 && fc.is_finite()) {
                return Err(JraError::Usage(format!(
                    "low-pass cutoff {fc} Hz; expected a positive frequency"
                )));
            }
            Some(lowpass_at_file_times(&table, &path, fc)?)
        }
        (KinematicInput::States(_), Some(fc)) => {
            warnings.push(format!(
                "low-pass {fc} Hz not applied: it applies to a coordinates file only, as in OpenSim"
            ));
            None
        }
        _ => None,
    };
    // The filtered table is padded: keep the frames to the original rows.
    let time_range = match (&filtered, inputs.time_range) {
        (Some(_), None) => table
            .time
            .first()
            .zip(table.time.last())
            .map(|(&a, &b)| [a, b]),
        (_, r) => r,
    };
    let options = MotionOptions {
        file: Some(path.clone()),
        require_all_coordinates: false,
        time_range,
    };
    if let (Some(r), Some(&first), Some(&last)) =
        (inputs.time_range, table.time.first(), table.time.last())
    {
        warnings.extend(msk_mechanics::motion::window_warning(
            &path,
            r,
            [first, last],
        ));
    }
    let mut motion = Motion::from_table(model, filtered.as_ref().unwrap_or(&table), &options)?;
    if let KinematicInput::States(p) = &inputs.kinematics {
        speeds_from_states(model, &table, p, &mut motion)?;
    }
    let missing: Vec<&str> = motion
        .columns
        .iter()
        .zip(&model.coordinates)
        .filter(|(c, _)| c.is_none())
        .map(|(_, c)| c.name.as_str())
        .collect();
    if !missing.is_empty() {
        warnings.push(format!(
            "{}: no column for {} coordinates; their default values are used: {:?}",
            path.display(),
            missing.len(),
            &missing[..missing.len().min(8)]
        ));
    }
    let actuators = ActuatorSet::new(model)?;
    let mut upstream = None;
    let mut force_interval = 0.0;
    let mut forces = match &inputs.forces {
        Some(p) => {
            let t = read_storage(p)?;
            if t.nrows() > 1 {
                force_interval = (t.time[t.nrows() - 1] - t.time[0]) / (t.nrows() - 1) as f64;
            }
            if let Some((u, notes)) = Upstream::from_table(&t) {
                warnings.extend(notes.into_iter().map(|n| format!("{}: {n}", p.display())));
                upstream = Some(u);
            }
            let f = ActuatorForces::new(model, &actuators, t, p)?;
            warnings.extend(f.warnings.iter().cloned());
            Some(f)
        }
        None => {
            if !actuators.is_empty() {
                warnings.push(format!(
                    "no forces file: the model's {} actuators apply no force",
                    actuators.len()
                ));
            }
            None
        }
    };
    // Only the load rows the frames need are splined.
    let window = motion
        .time
        .first()
        .zip(motion.time.last())
        .map(|(&a, &b)| [a, b]);
    if let (Some(f), Some(p), Some([t0, t1])) = (&forces, &inputs.forces, window) {
        // Forces are interpolated and held at their ends: a file that ends
        // (or starts) a row interval or more inside the frames would give
        // held-constant forces, so wrong reactions without a word.
        let [a, b] = f.span();
        let slack = crate::upstream::WINDOW_TOLERANCE * force_interval + 1e-9;
        if a > t0 + slack || b < t1 - slack {
            return Err(JraError::Input {
                path: p.clone(),
                message: format!(
                    "the forces span {a} to {b} s but the frames of {} span {t0} to {t1} s; \
                     expected forces over every frame (run static optimization over the same \
                     window, or pass --time within {a} to {b})",
                    path.display()
                ),
            });
        }
    }
    let loads = match &inputs.external_loads {
        Some(p) => {
            let l = match window {
                Some(w) => LoadSet::read_for_window(model, p, w)?,
                None => LoadSet::read(model, p)?,
            };
            warnings.extend(l.warnings.iter().cloned());
            l
        }
        None => LoadSet::default(),
    };
    let n_act = actuators.len();
    let mut solver =
        JointReaction::new(model, actuators, loads, inputs.accelerations, &mut warnings);
    let mut balance = match forces {
        Some(_) => Some(BalanceCheck::new(model)?),
        None => None,
    };
    let mut balance_table = balance.as_ref().map(|b| {
        let labels = b
            .rows()
            .iter()
            .map(|&k| format!("unbalanced_{}", model.coordinates[k].name))
            .collect();
        let mut t = Table::new("Joint Reaction balance", labels);
        t.description = vec![
            "unbalanced_<coordinate>: generalized force (N m or N) the actuator forces, external"
                .into(),
            "loads and passive forces leave unbalanced at the kinematic accelerations.".into(),
            String::new(),
        ];
        t
    });
    let mut out = output::table(model, &keys, &inputs.output);
    let mut row = vec![0.0; out.ncols()];
    let mut actuation = vec![0.0; n_act];
    let step = inputs.step_interval.max(1);
    let first_abs = table
        .time
        .iter()
        .position(|&t| t >= motion.time[0])
        .unwrap_or(0);
    let last = motion.len() - 1;
    for f in 0..motion.len() {
        if !(f == 0 || f == last || (first_abs + f) % step == 0) {
            continue;
        }
        let t = motion.time[f];
        let act = match forces.as_mut() {
            Some(fs) => {
                fs.at(t, &mut actuation);
                Some(actuation.as_slice())
            }
            None => None,
        };
        solver.solve(t, motion.q(f), motion.qdot(f), motion.qddot(f), act)?;
        output::fill_row(&solver, &keys, &inputs.output, &mut row);
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            return Err(JraError::Computation(format!(
                "column {:?} is not finite at time {t}",
                out.labels[j]
            )));
        }
        out.push_row(t, &row)?;
        if let (Some(b), Some(bt)) = (balance.as_mut(), balance_table.as_mut()) {
            b.add_frame(
                model,
                &solver.kin,
                t,
                solver.required(),
                solver.reserve(),
                solver.unbalanced(),
            );
            bt.push_row(t, b.last_frame())?;
        }
    }
    let mut differences = Vec::new();
    if let (Some(u), Some(p)) = (&upstream, &inputs.forces) {
        let own = OwnSettings {
            coordinates_file: &path,
            lowpass_hz: filtered.as_ref().and(inputs.lowpass),
            time_range: out.time.first().zip(out.time.last()).map(|(&a, &b)| [a, b]),
            external_loads_file: inputs.external_loads.as_deref(),
            model_file: None,
            time_tolerance: WINDOW_TOLERANCE * force_interval,
        };
        differences = u.differences(&own);
        warnings.extend(differences.iter().map(|d| format!("{}: {d}", p.display())));
    }
    let balance = balance.map(|b| b.report(model));
    if let (Some(report), Some(p), Some(f)) = (&balance, &inputs.forces, &forces) {
        let causes = Causes {
            settings_differ: !differences.is_empty(),
            ignored_columns: &f.ignored,
        };
        warnings.extend(balance_warnings(
            model,
            report,
            p,
            inputs.accelerations,
            &causes,
        ));
    }
    Ok(JraRun {
        table: out,
        warnings,
        balance,
        balance_table,
        upstream,
    })
}

/// What is known about why forces may not balance the motion.
struct Causes<'a> {
    /// The force file's recorded settings differ from this run's.
    settings_differ: bool,
    /// The force file's columns that are not actuators of the model.
    ignored_columns: &'a [String],
}

/// One warning per unbalanced coordinate of `report`, naming the likely cause.
fn balance_warnings(
    model: &Model,
    report: &BalanceReport,
    forces: &Path,
    mode: Accelerations,
    causes: &Causes<'_>,
) -> Vec<String> {
    let consequence = match mode {
        Accelerations::Kinematics => "the joint reactions carry it",
        Accelerations::ForwardDynamics => {
            "forward dynamics turns it into accelerations the coordinates do not have"
        }
    };
    let mut cause = if causes.settings_differ {
        "the settings the forces were computed with differ from msk-jra's (see above)".to_string()
    } else {
        "forces computed from differently filtered kinematics (msk-jra's --lowpass must be \
         msk-so's), over a different time range, on a different model or with other external \
         loads; or a static optimization that did not balance this coordinate (see its \
         diagnostics file)"
            .to_string()
    };
    if let Some(first) = causes.ignored_columns.first() {
        cause.push_str(&format!(
            "; the force file has {} columns that are not actuators of this model ({first:?}...): \
             if they are actuators the optimization had (msk-so --actuators), give them to \
             msk-jra too",
            causes.ignored_columns.len()
        ));
    }
    report
        .unbalanced()
        .map(|c| {
            let coordinate = &model.coordinates[c.coordinate];
            let unit = match coordinate.motion_type {
                MotionType::Translational => "N",
                _ => "N m",
            };
            format!(
                "{}: the forces leave coordinate {:?} unbalanced by {:.3} {unit} RMS over {} \
                 frames (largest {:.3} {unit} at t = {} s), {:.0} % of the {:.3} {unit} RMS \
                 its motion needs; the reserve and residual actuators supplied {:.3} {unit} \
                 RMS; {consequence}. Likely cause: {cause}",
                forces.display(),
                coordinate.name,
                c.unbalanced_rms,
                report.frames,
                c.unbalanced_max.0,
                c.unbalanced_max.1,
                100.0 * c.unbalanced_rms / c.required_rms.max(f64::MIN_POSITIVE),
                c.required_rms,
                c.reserve_rms,
            )
        })
        .collect()
}

/// A JointReaction run described by an AnalyzeTool setup.
#[derive(Debug, Clone)]
pub struct SetupRun {
    /// The model file.
    pub model_file: PathBuf,
    /// Actuator-set files merged into the model (`force_set_files`).
    pub force_set_files: Vec<PathBuf>,
    /// Whether they replace the model's forces (`replace_force_set`).
    pub replace_force_set: bool,
    /// The inputs (accelerations: forward dynamics, as OpenSim's
    /// JointReaction; callers may change it).
    pub inputs: JraInputs,
    /// `<results_directory>/<tool>_<analysis>_ReactionLoads.sto`.
    pub output_file: PathBuf,
    /// `output_precision`.
    pub precision: Precision,
    /// Notes.
    pub warnings: Vec<String>,
}

/// Read an AnalyzeTool setup and its (first, enabled) JointReaction
/// analysis; every path is resolved against the setup's folder.
pub fn read_setup(path: &Path) -> Result<SetupRun, JraError> {
    let file = SetupFile::read(path)?;
    let a = file.analyze()?;
    let usage = |m: String| JraError::Usage(format!("{}: {m}", path.display()));
    let analysis = a
        .analyses
        .iter()
        .find(|x| x.on && matches!(x.kind, AnalysisKind::JointReaction { .. }))
        .ok_or_else(|| usage("no enabled <JointReaction> analysis in the AnalysisSet".into()))?;
    let AnalysisKind::JointReaction {
        forces_file,
        joint_names,
        apply_on_bodies,
        express_in_frame,
    } = &analysis.kind
    else {
        return Err(usage("not a JointReaction analysis".into()));
    };
    let model_file = a
        .model_file
        .clone()
        .ok_or_else(|| usage("no <model_file>".into()))?;
    let kinematics = match (&a.states_file, &a.coordinates_file) {
        (Some(s), _) => KinematicInput::States(s.clone()),
        (None, Some(c)) => KinematicInput::Coordinates(c.clone()),
        (None, None) => return Err(usage("neither <states_file> nor <coordinates_file>".into())),
    };
    let warnings = Vec::new();
    let lowpass = (a.lowpass_cutoff_frequency_for_coordinates > 0.0)
        .then_some(a.lowpass_cutoff_frequency_for_coordinates);
    let start = analysis.start_time.or(a.initial_time);
    let end = analysis.end_time.or(a.final_time);
    let lo = match (a.initial_time, analysis.start_time) {
        (Some(x), Some(y)) => Some(x.max(y)),
        _ => start,
    };
    let hi = match (a.final_time, analysis.end_time) {
        (Some(x), Some(y)) => Some(x.min(y)),
        _ => end,
    };
    let time_range = match (lo, hi) {
        (None, None) => None,
        (l, h) => Some([l.unwrap_or(f64::NEG_INFINITY), h.unwrap_or(f64::INFINITY)]),
    };
    let output_file = a
        .results_directory
        .join(format!("{}_{}_ReactionLoads.sto", a.name, analysis.name));
    Ok(SetupRun {
        model_file,
        force_set_files: a.force_set_files.clone(),
        replace_force_set: a.replace_force_set,
        inputs: JraInputs {
            kinematics,
            forces: forces_file.clone(),
            external_loads: a.external_loads_file.clone(),
            joints: joint_names.clone(),
            on: apply_on_bodies.clone(),
            frames: express_in_frame.clone(),
            accelerations: Accelerations::ForwardDynamics,
            time_range,
            lowpass,
            step_interval: analysis.step_interval,
            output: OutputOptions::default(),
        },
        output_file,
        precision: Precision::Fixed(a.output_precision),
        warnings,
    })
}

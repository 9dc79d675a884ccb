//! An AnalyzeTool setup run as `AnalyzeTool::run` runs it
//! (`OpenSim/Tools/AnalyzeTool.cpp`, `OpenSim/Simulation/Model/Analysis.cpp`).
//!
//! 1. The model; the states file if the setup (or the caller) names one,
//!    else the coordinates file, low-passed when
//!    `lowpass_cutoff_frequency_for_coordinates` is positive (the filter
//!    never applies to a states file), as
//!    [`StatesMotion`](msk_mechanics::motion::StatesMotion) reads it.
//! 2. The frames from the one at or before `initial_time` to the one at or
//!    before `final_time` (AbstractTool's defaults 0 and 1 when the setup
//!    has none). Every analysis that is `on` records the first and the
//!    last of them and those whose row index in the states storage is a
//!    multiple of its `step_interval`. An analysis's own `start_time` and
//!    `end_time` play no part in an AnalyzeTool run (OpenSim ignores them
//!    too).
//! 3. PointKinematics, BodyKinematics and MuscleAnalysis run with their own
//!    properties; other analyses (StaticOptimization, JointReaction, ...)
//!    belong to their own tools and are reported as not run.
//!
//! Outputs are `<tool name>_<analysis name>_<suffix>.sto`, to be written
//! into `results_directory` with `output_precision` decimals.

use std::path::PathBuf;

use super::kinematics::{BodyKinematics, PointKinematics};
use super::muscles::{MuscleAnalysis, MuscleAnalysisSpec, MuscleStates};
use super::{AnalysisError, Output};
use msk_formats::setup::{AnalysisKind, AnalyzeSetup};
use msk_formats::{read_storage, Table};
use msk_mechanics::motion::{MotionOptions, StatesMotion};
use msk_model::coupling::Coupling;
use msk_muscle::path::{MomentArmMethod, PathSet};

/// The analysis classes this runner runs.
pub const RUNNABLE: [&str; 3] = ["PointKinematics", "BodyKinematics", "MuscleAnalysis"];

/// What the caller changes in a setup (command-line flags).
#[derive(Debug, Clone, PartialEq)]
pub struct Overrides {
    /// Model instead of `model_file`.
    pub model: Option<PathBuf>,
    /// Coordinates instead of `coordinates_file` (and of `states_file`).
    pub coordinates: Option<PathBuf>,
    /// States instead of `states_file`.
    pub states: Option<PathBuf>,
    /// Low-pass cutoff (Hz) instead of the setup's; zero or negative: none.
    pub lowpass: Option<f64>,
    /// `[initial_time, final_time]` instead of the setup's.
    pub time_range: Option<[f64; 2]>,
    /// Equilibrate elastic-tendon muscles whatever the setup says.
    pub solve_for_equilibrium: bool,
    /// Moment-arm method of every MuscleAnalysis.
    pub moment_arm_method: MomentArmMethod,
    /// Run only the analyses of this class.
    pub only: Option<String>,
    /// Unknown muscle or coordinate names in a MuscleAnalysis's lists are
    /// errors, instead of being left out with a warning as OpenSim does.
    pub strict_names: bool,
}

impl Default for Overrides {
    fn default() -> Self {
        Self {
            model: None,
            coordinates: None,
            states: None,
            lowpass: None,
            time_range: None,
            solve_for_equilibrium: false,
            moment_arm_method: MomentArmMethod::UnitTension,
            only: None,
            strict_names: false,
        }
    }
}

/// The outputs of a run, not yet written.
#[derive(Debug, Clone, PartialEq)]
pub struct ToolRun {
    /// File names and tables, in the order OpenSim prints them.
    pub files: Vec<(String, Table)>,
    /// Where they go (`results_directory`).
    pub results_directory: PathBuf,
    /// Decimals (`output_precision`).
    pub precision: usize,
    /// The analyses run: name, class and number of frames recorded.
    pub analyses: Vec<(String, String, usize)>,
    /// The low-pass cutoff used (Hz), if the coordinates were filtered.
    pub cutoff: Option<f64>,
    /// What the user should know (names left out, analyses not run, ...).
    pub warnings: Vec<String>,
}

fn missing(what: &str) -> AnalysisError {
    AnalysisError::Input(format!("no {what}"))
}

/// Run the setup's analyses.
pub fn run(setup: &AnalyzeSetup, overrides: &Overrides) -> Result<ToolRun, AnalysisError> {
    let mut warnings = Vec::new();
    let selected: Vec<_> = setup
        .analyses
        .iter()
        .filter(|a| overrides.only.as_ref().is_none_or(|c| &a.class == c))
        .collect();
    for a in &selected {
        if !RUNNABLE.contains(&a.class.as_str()) {
            warnings.push(format!(
                "analysis {} ({}) is not run here (msk-so and msk-jra run StaticOptimization and JointReaction)",
                a.name, a.class
            ));
        }
    }
    let runnable: Vec<_> = selected
        .into_iter()
        .filter(|a| a.on && RUNNABLE.contains(&a.class.as_str()))
        .collect();
    if runnable.is_empty() {
        return Err(AnalysisError::Input(format!(
            "the setup's AnalysisSet has no {} that is on",
            overrides
                .only
                .clone()
                .unwrap_or_else(|| RUNNABLE.join(", "))
        )));
    }
    let model_path = overrides
        .model
        .clone()
        .or_else(|| setup.model_file.clone())
        .ok_or_else(|| missing("model: give --model or a setup with <model_file>"))?;
    let loaded = msk_model::osim::read(&model_path)?;
    warnings.extend(loaded.warnings.iter().cloned());
    let model = loaded.model;

    let states_path = overrides.states.clone().or_else(|| {
        overrides
            .coordinates
            .is_none()
            .then(|| setup.states_file.clone())
            .flatten()
    });
    let motion_path = states_path
        .clone()
        .or_else(|| overrides.coordinates.clone())
        .or_else(|| setup.coordinates_file.clone())
        .ok_or_else(|| {
            missing("motion: give --coordinates or --states, or a setup with <coordinates_file> or <states_file>")
        })?;
    let cutoff = match (&states_path, overrides.lowpass) {
        // OpenSim filters the coordinates file only.
        (Some(_), _) => None,
        (None, Some(fc)) => Some(fc),
        (None, None) => Some(setup.lowpass_cutoff_frequency_for_coordinates),
    };
    let states = StatesMotion::read(&model, &motion_path, &MotionOptions::default(), cutoff)?;
    let [initial, final_time] = overrides.time_range.unwrap_or([
        setup.initial_time.unwrap_or(0.0),
        setup.final_time.unwrap_or(1.0),
    ]);
    if initial > final_time {
        return Err(AnalysisError::Input(format!(
            "initial time {initial} is after final time {final_time}"
        )));
    }
    let states_table: Option<Table> = match &states_path {
        Some(p) => Some(read_storage(p)?),
        None => None,
    };
    let equilibrate =
        overrides.solve_for_equilibrium || setup.solve_for_equilibrium_for_auxiliary_states;

    let mut muscle_context: Option<(PathSet, Coupling)> = None;
    let mut files = Vec::new();
    let mut analyses = Vec::new();
    for a in runnable {
        let frames = states.analysis_frames(initial, final_time, a.step_interval);
        if frames.is_empty() {
            return Err(AnalysisError::Input(format!(
                "{}: no frames of {} between {initial} and {final_time}",
                a.name,
                motion_path.display()
            )));
        }
        let motion = states.motion.select(&frames);
        let outputs: Vec<Output> = match &a.kind {
            AnalysisKind::PointKinematics {
                body_name,
                relative_to_body_name,
                point_name,
                point,
            } => PointKinematics::new(
                &model,
                body_name,
                *point,
                Some(relative_to_body_name),
                point_name,
            )?
            .run(&model, &motion)?,
            AnalysisKind::BodyKinematics {
                bodies,
                express_results_in_body_local_frame,
            } => BodyKinematics::new(
                &model,
                bodies,
                *express_results_in_body_local_frame,
                a.in_degrees,
            )?
            .run(&model, &motion)?,
            AnalysisKind::MuscleAnalysis {
                muscle_list,
                moment_arm_coordinate_list,
                compute_moments,
            } => {
                if muscle_context.is_none() {
                    muscle_context = Some((PathSet::new(&model)?, Coupling::new(&model)?));
                }
                let Some((paths, coupling)) = &muscle_context else {
                    unreachable!("set above")
                };
                let spec = MuscleAnalysisSpec {
                    muscles: muscle_list.clone(),
                    coordinates: moment_arm_coordinate_list.clone(),
                    compute_moments: *compute_moments,
                    moment_arm_method: overrides.moment_arm_method,
                    strict_names: overrides.strict_names,
                };
                MuscleAnalysis::new(&model, paths, &spec, &mut warnings)?.run(
                    &model,
                    paths,
                    coupling,
                    &motion,
                    MuscleStates {
                        table: states_table.as_ref(),
                        equilibrate,
                    },
                    &mut warnings,
                )?
            }
            _ => unreachable!("only runnable classes remain"),
        };
        analyses.push((a.name.clone(), a.class.clone(), motion.len()));
        for o in outputs {
            files.push((o.file_name(&setup.name, &a.name), o.table));
        }
    }
    Ok(ToolRun {
        files,
        results_directory: setup.results_directory.clone(),
        precision: setup.output_precision,
        analyses,
        cutoff: states.cutoff,
        warnings,
    })
}

//! The RRATool run on in-memory inputs: time range clipped to the desired
//! kinematics (as `RRATool::run` resets `_ti`/`_tf`), the desired
//! kinematics prepared ([`crate::desired`]), the mass-centre adjustment
//! with its before/after residual averages ([`crate::residuals`]), the
//! tracking on the adjusted model ([`crate::track`]) and the final average
//! residuals from the tracking's actuator forces.

use std::path::Path;

use msk_formats::read_storage;
use msk_formats::storage::Table;
use msk_mechanics::loads::LoadSet;
use msk_model::model::Model;
use msk_model::osim;

use crate::desired::Desired;
use crate::plant::{actuators, Actuator, Plant};
use crate::residuals::{
    com_adjustment, inverse_dynamics_averages, residual_averages, time_average, Averages,
    ComAdjustment,
};
use crate::setup::{read_control_bounds, read_tasks, ControlBounds, RraSetup, Task};
use crate::track::{track, TrackSettings, TrackedCoordinate, Tracking};
use crate::RraError;

/// Settings of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Start time.
    pub initial_time: f64,
    /// End time.
    pub final_time: f64,
    /// Control interval (`cmc_time_window`).
    pub window: f64,
    /// Integrator accuracy.
    pub accuracy: f64,
    /// Smallest integrator step.
    pub min_step: f64,
    /// Largest integrator step.
    pub max_step: f64,
    /// Integrator step cap.
    pub max_steps: usize,
    /// FIR cutoff of the desired kinematics (Hz); negative: none.
    pub lowpass: f64,
    /// Body whose mass centre is adjusted (`None`: no adjustment).
    pub adjust_com_body: Option<String>,
    /// Time window of the adjustment (`-1`: the run's).
    pub com_time: [f64; 2],
}

/// Everything a run reads.
#[derive(Debug, Clone)]
pub struct Inputs<'a> {
    /// The model with the RRA actuators.
    pub model: &'a Model,
    /// External loads resolved against it.
    pub loads: Option<&'a LoadSet>,
    /// The desired kinematics table.
    pub kinematics: &'a Table,
    /// Its file name (messages).
    pub kinematics_file: &'a str,
    /// Tracking tasks.
    pub tasks: &'a [Task],
    /// Control bounds (constraints file).
    pub bounds: &'a [ControlBounds],
}

/// The results of a run.
#[derive(Debug, Clone)]
pub struct RraRun {
    /// The times actually run (clipped to the desired kinematics).
    pub time_range: [f64; 2],
    /// Actuators, in output order.
    pub actuators: Vec<Actuator>,
    /// Tracked coordinates, in `pErr` order.
    pub tasks: Vec<TrackedCoordinate>,
    /// Average residuals of the inverse dynamics before the adjustment.
    pub before: Option<Averages>,
    /// The same after it.
    pub after_adjustment: Option<Averages>,
    /// The mass-centre shift and recommended masses.
    pub adjustment: Option<ComAdjustment>,
    /// The tracking.
    pub tracking: Tracking,
    /// Average residuals of the tracking.
    pub final_residuals: Averages,
    /// Warnings.
    pub warnings: Vec<String>,
}

/// Resolve task coordinates against `model`.
pub fn tracked(model: &Model, tasks: &[Task]) -> Result<Vec<TrackedCoordinate>, RraError> {
    tasks
        .iter()
        .map(|t| {
            let coordinate = model.coordinate_index(&t.coordinate).ok_or_else(|| {
                RraError::Input(format!(
                    "task {:?}: coordinate {:?} is not in model {:?}",
                    t.name, t.coordinate, model.name
                ))
            })?;
            Ok(TrackedCoordinate {
                name: t.name.clone(),
                coordinate,
                weight: t.weight,
                kp: t.kp,
                kv: t.kv,
                ka: t.ka,
            })
        })
        .collect()
}

/// Run RRA.
pub fn run(inputs: &Inputs<'_>, settings: &Settings) -> Result<RraRun, RraError> {
    let model = inputs.model;
    let mut warnings = Vec::new();
    if let Some(c) = model
        .constraints
        .iter()
        .find(|c| !matches!(c, msk_model::model::Constraint::CoordinateCoupler { .. }))
    {
        return Err(RraError::Input(format!(
            "model {:?}: constraint {:?} ({}) is not supported; RRA here eliminates coordinate couplers only",
            model.name,
            c.name(),
            c.class_name()
        )));
    }
    let acts = actuators(model)?;
    let tasks = tracked(model, inputs.tasks)?;
    if tasks.is_empty() {
        return Err(RraError::Input(
            "no tracking task is on and active; expected CMC_Joint tasks".into(),
        ));
    }
    let desired = Desired::new(
        model,
        inputs.kinematics,
        settings.lowpass,
        inputs.kinematics_file,
    )?;
    for t in &tasks {
        if !desired.has_column[t.coordinate] {
            warnings.push(format!(
                "{}: no column for tracked coordinate {:?}; it tracks 0 (formCompleteStorages)",
                inputs.kinematics_file, model.coordinates[t.coordinate].name
            ));
        }
    }
    let [mut ti, mut tf] = [settings.initial_time, settings.final_time];
    if ti < desired.span[0] {
        warnings.push(format!(
            "initial time {ti} precedes the desired kinematics; reset to {}",
            desired.span[0]
        ));
        ti = desired.span[0];
    }
    if tf > desired.span[1] {
        warnings.push(format!(
            "final time {tf} is past the desired kinematics; reset to {}",
            desired.span[1]
        ));
        tf = desired.span[1];
    }
    if tf <= ti {
        return Err(RraError::Input(format!(
            "time range [{ti}, {tf}] is empty; expected initial_time < final_time within the desired kinematics"
        )));
    }
    let names: Vec<String> = acts.iter().map(|a| a.name.clone()).collect();
    let mut before = None;
    let mut after_adjustment = None;
    let mut adjustment = None;
    let mut adjusted = model.clone();
    if let Some(body_name) = &settings.adjust_com_body {
        let body = model.body_index(body_name).ok_or_else(|| {
            RraError::Input(format!(
                "adjusted_com_body {body_name:?} is not a body of model {:?}",
                model.name
            ))
        })?;
        let [c0, c1] = if settings.com_time[0] != -1.0 || settings.com_time[1] != -1.0 {
            settings.com_time
        } else {
            [ti, tf]
        };
        let (i0, i1) = (desired.find_index(c0), desired.find_index(c1));
        if i1 <= i0 {
            return Err(RraError::Input(format!(
                "mass-centre adjustment window [{c0}, {c1}] holds fewer than two rows of the desired kinematics"
            )));
        }
        let avg = {
            let mut plant = Plant::new(model, &acts, inputs.loads)?;
            residual_averages(
                &names,
                &inverse_dynamics_averages(&mut plant, &desired, i0, i1)?,
            )
        };
        let adj = com_adjustment(model, body, &avg)?;
        adjusted.bodies[body].mass_center = nalgebra::Vector3::from(adj.new_com);
        let mut plant = Plant::new(&adjusted, &acts, inputs.loads)?;
        after_adjustment = Some(residual_averages(
            &names,
            &inverse_dynamics_averages(&mut plant, &desired, i0, i1)?,
        ));
        before = Some(avg);
        adjustment = Some(adj);
    }
    let bounds_of: Vec<Option<&ControlBounds>> = acts
        .iter()
        .map(|a| {
            inputs
                .bounds
                .iter()
                .find(|b| b.actuator() == a.name || b.name == a.name)
        })
        .collect();
    let bounds = |a: usize, t: f64| -> [f64; 2] {
        match bounds_of[a] {
            Some(b) => b.at(t),
            None => acts[a].control,
        }
    };
    let track_settings = TrackSettings {
        initial_time: ti,
        final_time: tf,
        window: settings.window,
        accuracy: settings.accuracy,
        min_step: settings.min_step,
        max_step: settings.max_step,
        max_steps: settings.max_steps,
    };
    let mut plant = Plant::new(&adjusted, &acts, inputs.loads)?;
    let tracking = track(&mut plant, &desired, &tasks, &bounds, &track_settings)?;
    let avg = time_average(&tracking.time, &tracking.forces, acts.len());
    let final_residuals = residual_averages(&names, &avg);
    Ok(RraRun {
        time_range: [ti, tf],
        actuators: acts,
        tasks,
        before,
        after_adjustment,
        adjustment,
        tracking,
        final_residuals,
        warnings,
    })
}

/// The files of a setup, read.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The model with the force-set files merged in.
    pub model: Model,
    /// The model as its file holds it (the adjusted model is written from it).
    pub original: Model,
    /// External loads, if any.
    pub loads: Option<LoadSet>,
    /// Desired kinematics.
    pub kinematics: Table,
    /// Tracking tasks.
    pub tasks: Vec<Task>,
    /// Control bounds.
    pub bounds: Vec<ControlBounds>,
    /// Warnings from reading.
    pub warnings: Vec<String>,
}

/// Read the model (with `setup`'s force sets), loads, kinematics, tasks
/// and constraints.
pub fn load(
    model_path: &Path,
    setup: &RraSetup,
    kinematics: &Path,
    tasks: &Path,
) -> Result<Loaded, RraError> {
    let read =
        osim::read_with_force_sets(model_path, &setup.force_set_files, setup.replace_force_set)?;
    let mut warnings = read.warnings;
    let model = read.model;
    let original = osim::read(model_path)?.model;
    let loads = match &setup.external_loads_file {
        Some(p) => Some(LoadSet::read(&model, p)?),
        None => None,
    };
    if let Some(l) = &loads {
        warnings.extend(l.warnings.iter().cloned());
    }
    Ok(Loaded {
        kinematics: read_storage(kinematics)?,
        tasks: read_tasks(tasks)?,
        bounds: match &setup.constraints_file {
            Some(p) => read_control_bounds(p)?,
            None => Vec::new(),
        },
        model,
        original,
        loads,
        warnings,
    })
}

/// [`Settings`] from a setup (mass-centre body only when the setup adjusts).
pub fn settings(setup: &RraSetup) -> Settings {
    Settings {
        initial_time: setup.initial_time,
        final_time: setup.final_time,
        window: setup.cmc_time_window,
        accuracy: setup.integrator_error_tolerance,
        min_step: setup.minimum_integrator_step_size,
        max_step: setup.maximum_integrator_step_size,
        max_steps: setup.maximum_number_of_integrator_steps,
        lowpass: setup.lowpass_cutoff_frequency,
        adjust_com_body: if setup.adjust_com_to_reduce_residuals {
            setup.adjusted_com_body.clone()
        } else {
            None
        },
        com_time: setup.com_adjustment_time,
    }
}

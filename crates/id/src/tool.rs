//! The inverse dynamics solver and a whole-trial run.

use std::path::Path;

use msk_formats::Table;
use msk_mechanics::dynamics::{treatment, InverseDynamicsStep, PassiveForceSupport};
use msk_model::model::{CoordIndex, ForceKind, MotionType};
use msk_model::Model;

use crate::coordinates::{
    CoordinateOptions, CoordinateTrajectories, DuplicateTimes, TargetAcceleration,
};
use crate::residuals::{free_base, Residuals};
use crate::IdError;
use msk_mechanics::loads::LoadSet;

/// Model coordinates in multibody tree order (joints in
/// `model.tree_order`, each joint's coordinates in order), the order of
/// OpenSim's ID output columns.
pub fn tree_coordinate_order(model: &Model) -> Vec<CoordIndex> {
    model
        .tree_order
        .iter()
        .flat_map(|&j| model.joints[j].coordinates.iter().copied())
        .collect()
}

/// OpenSim's column label for coordinate `k`: `<name>_moment` for a
/// rotational coordinate, `<name>_force` otherwise.
pub fn output_label(model: &Model, k: CoordIndex) -> String {
    let c = &model.coordinates[k];
    match c.motion_type {
        MotionType::Rotational => format!("{}_moment", c.name),
        _ => format!("{}_force", c.name),
    }
}

/// Output labels in tree order (time excluded).
pub fn output_labels(model: &Model) -> Vec<String> {
    tree_coordinate_order(model)
        .into_iter()
        .map(|k| output_label(model, k))
        .collect()
}

/// Which model forces stay enabled after `DynamicsTool::disableModelForces`:
/// keywords `All`, `Actuators` (muscles included), `Muscles` in any case;
/// otherwise a force name (case-sensitive). Force groups are not kept by
/// the model reader, so a group name only warns.
pub fn enabled_forces(model: &Model, exclude: &[String], warnings: &mut Vec<String>) -> Vec<bool> {
    let mut enabled: Vec<bool> = model.forces.iter().map(|f| f.applies_force).collect();
    for name in exclude {
        match name.to_uppercase().as_str() {
            "ALL" => {
                enabled.fill(false);
                return enabled;
            }
            "ACTUATORS" => {
                for (e, f) in enabled.iter_mut().zip(&model.forces) {
                    *e &= !f.kind.is_actuator();
                }
            }
            "MUSCLES" => {
                for (e, f) in enabled.iter_mut().zip(&model.forces) {
                    *e &= !matches!(f.kind, ForceKind::Muscle(_));
                }
            }
            _ => match model.forces.iter().position(|f| &f.name == name) {
                Some(i) => enabled[i] = false,
                None => warnings.push(format!(
                    "forces_to_exclude: no force named {name:?} (force groups are not read); nothing excluded for it"
                )),
            },
        }
    }
    enabled
}

/// The per-frame inverse dynamics of one model: workspaces sized once,
/// nothing allocated per frame.
#[derive(Debug, Clone)]
pub struct InverseDynamics<'m> {
    model: &'m Model,
    /// The shared per-frame step: after a solve, its kinematics (at
    /// accelerations), per-joint spatial forces and applied forces.
    pub step: InverseDynamicsStep,
    enabled: Vec<bool>,
    loads: LoadSet,
}

impl<'m> InverseDynamics<'m> {
    /// A solver for `model` with `loads`, excluding `exclude` (see
    /// [`enabled_forces`]); notes about forces not computed go to `warnings`.
    pub fn new(
        model: &'m Model,
        loads: LoadSet,
        exclude: &[String],
        warnings: &mut Vec<String>,
    ) -> Self {
        let enabled = enabled_forces(model, exclude, warnings);
        // One line per class and reason (60 muscles of one class would
        // otherwise give 60 lines).
        let mut groups: Vec<(&str, &str, Vec<&str>)> = Vec::new();
        for (f, _) in model.forces.iter().zip(&enabled).filter(|(_, &on)| on) {
            if let PassiveForceSupport::Unsupported(why) = treatment(f) {
                match groups
                    .iter_mut()
                    .find(|(c, w, _)| *c == f.class && *w == why)
                {
                    Some((_, _, names)) => names.push(&f.name),
                    None => groups.push((&f.class, why, vec![&f.name])),
                }
            }
        }
        for (class, why, names) in groups {
            if let [name] = names.as_slice() {
                warnings.push(format!(
                    "force {name:?} ({class}) is not excluded but {why}: it is taken as zero"
                ));
            } else {
                let shown: Vec<String> = names.iter().take(3).map(|n| format!("{n:?}")).collect();
                let more = if names.len() > 3 { ", ..." } else { "" };
                warnings.push(format!(
                    "{} forces of class {class} ({}{more}) are not excluded but {why}: they are taken as zero",
                    names.len(),
                    shown.join(", ")
                ));
            }
        }
        Self {
            model,
            step: InverseDynamicsStep::new(model),
            enabled,
            loads,
        }
    }

    /// The model.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// Generalized forces at time `t` (for the loads) and state `q`,
    /// `qdot`, `qddot`, into `tau` (model coordinate order).
    pub fn solve(&mut self, t: f64, q: &[f64], qdot: &[f64], qddot: &[f64], tau: &mut [f64]) {
        let model = self.model;
        self.step
            .solve(model, &self.loads, &self.enabled, t, [q, qdot, qddot], tau);
    }
}

/// Settings of a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IdOptions {
    /// Low-pass cutoff for the coordinates (Hz); `None`: no filtering.
    pub lowpass: Option<f64>,
    /// Time range.
    pub time_range: Option<[f64; 2]>,
    /// `forces_to_exclude`.
    pub exclude: Vec<String>,
    /// Take missing coordinates at their default values (OpenSim) instead of failing.
    pub allow_missing_coordinates: bool,
}

/// What a run produces.
#[derive(Debug, Clone)]
pub struct IdResult {
    /// Generalized forces, columns in tree order (`output_labels`).
    pub forces: Table,
    /// Base residuals, for a model with a free base.
    pub residuals: Option<Residuals>,
    /// Notes for the user.
    pub warnings: Vec<String>,
}

/// Inverse dynamics over a trial: coordinates `table` (read from
/// `coordinates_path`, named in errors), optional `loads`.
pub fn run(
    model: &Model,
    table: &Table,
    coordinates_path: &Path,
    loads: Option<LoadSet>,
    options: &IdOptions,
) -> Result<IdResult, IdError> {
    let coordinate_options = CoordinateOptions {
        lowpass: options.lowpass,
        time_range: options.time_range,
        allow_missing: options.allow_missing_coordinates,
        step_interval: 1,
        target: TargetAcceleration::Direct,
        duplicate_times: DuplicateTimes::Keep,
    };
    let trajectories =
        CoordinateTrajectories::new(model, table, coordinates_path, &coordinate_options)?;
    let mut warnings = trajectories.warnings.clone();
    let loads = loads.unwrap_or_default();
    warnings.extend(loads.warnings.iter().cloned());
    if let (Some([a, b]), Some(&t0), Some(&t1)) = (
        loads.span,
        trajectories.times.first(),
        trajectories.times.last(),
    ) {
        if t0 < a || t1 > b {
            warnings.push(format!(
                "frames {t0} to {t1} reach outside the load data ({a} to {b}); loads are extrapolated"
            ));
        }
    }
    let mut solver = InverseDynamics::new(model, loads, &options.exclude, &mut warnings);
    let n = model.coordinates.len();
    let order = tree_coordinate_order(model);
    let mut forces = Table::new("Inverse Dynamics Generalized Forces", output_labels(model));
    let base = free_base(model);
    let mut residuals = base.map(|j| Residuals::new(model, j));
    let (mut q, mut qd, mut qdd, mut tau) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut row = vec![0.0; order.len()];
    for &t in &trajectories.times {
        trajectories.eval(t, &mut q, &mut qd, &mut qdd);
        solver.solve(t, &q, &qd, &qdd, &mut tau);
        for (r, &k) in row.iter_mut().zip(&order) {
            *r = tau[k];
        }
        if let Some(k) = row.iter().position(|v| !v.is_finite()) {
            return Err(IdError::Computation(format!(
                "generalized force {} at time {t} is {}; check the model's inertias and the coordinates",
                forces.labels[k], row[k]
            )));
        }
        forces.push_row(t, &row)?;
        if let Some(r) = residuals.as_mut() {
            r.record(model, &solver, t, &tau)?;
        }
    }
    if let Some(r) = residuals.as_mut() {
        r.finish();
    }
    Ok(IdResult {
        forces,
        residuals,
        warnings,
    })
}

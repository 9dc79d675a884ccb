//! The actuators static optimization distributes load over, as OpenSim's
//! StaticOptimizationTarget defines them, and loading a model together with
//! actuator-set files (`force_set_files`, `replace_force_set`).
//!
//! Actuator-set files are merged into the model by
//! `msk_model::osim::read_with_force_sets`, which joint reaction analysis
//! uses too.

use std::path::{Path, PathBuf};

use msk_model::model::{CoordIndex, ForceKind, Model};
use msk_model::osim::Loaded;
use msk_muscle::MuscleModel;

use crate::error::SoError;

/// What an actuator is, as far as its generalized forces go.
#[derive(Debug, Clone)]
pub enum ActuatorKind {
    /// A muscle: force along its path; its moment arms come from the path.
    Muscle(Box<MuscleModel>),
    /// `CoordinateActuator`: a generalized force on one coordinate.
    Coordinate(CoordIndex),
    /// `PointActuator`, `TorqueActuator`, `PointToPointActuator`: a force or
    /// torque on bodies, mapped to generalized forces by Jacobians.
    Body,
}

/// One static-optimization variable's actuator.
#[derive(Debug, Clone)]
pub struct Actuator {
    /// Name (the column name in the output files).
    pub name: String,
    /// Index in `model.forces`.
    pub force: usize,
    /// Control bounds `[min_control, max_control]`.
    pub bounds: [f64; 2],
    /// Max isometric force of a muscle, optimal force otherwise.
    pub nominal_force: f64,
    /// Kind.
    pub kind: ActuatorKind,
}

impl Actuator {
    /// The force at unit activation, `F_opt`: `F0 * f_L * f_V * cos(alpha)`
    /// under a rigid tendon for a muscle with physiology, the nominal force
    /// otherwise.
    pub fn optimal_force(
        &self,
        musculotendon_length: f64,
        lengthening_speed: f64,
        physiology: bool,
    ) -> Result<f64, SoError> {
        match &self.kind {
            ActuatorKind::Muscle(m) if physiology => {
                let state = m.rigid_tendon_fiber(musculotendon_length, lengthening_speed);
                Ok(self.nominal_force * m.so_force_multiplier(&state)?)
            }
            _ => Ok(self.nominal_force),
        }
    }
}

/// The model's actuators in force-set order, skipping forces that do not
/// apply force (as OpenSim removes them, issue #2438).
pub fn actuators(model: &Model) -> Result<Vec<Actuator>, SoError> {
    let mut out = Vec::new();
    for (k, f) in model.forces.iter().enumerate() {
        if !f.applies_force {
            continue;
        }
        let (bounds, nominal, kind) = match &f.kind {
            ForceKind::Muscle(m) => (
                m.control,
                m.max_isometric_force,
                ActuatorKind::Muscle(Box::new(MuscleModel::from_force(f)?)),
            ),
            ForceKind::CoordinateActuator {
                coordinate,
                optimal_force,
                control,
            } => (
                *control,
                *optimal_force,
                ActuatorKind::Coordinate(*coordinate),
            ),
            other => match other.actuator_gain() {
                Some((optimal_force, control)) => (control, optimal_force, ActuatorKind::Body),
                None => continue,
            },
        };
        out.push(Actuator {
            name: f.name.clone(),
            force: k,
            bounds,
            nominal_force: nominal,
            kind,
        });
    }
    Ok(out)
}

/// Read a model and merge actuator-set files into its ForceSet: appended
/// in file order (skipping names already present, as OpenSim's
/// `ForceSet::append` does), or replacing the model's forces when `replace`
/// is true (AnalyzeTool's `replace_force_set`).
pub fn load_model(
    model_path: &Path,
    actuator_files: &[PathBuf],
    replace: bool,
) -> Result<Loaded, SoError> {
    Ok(msk_model::osim::read_with_force_sets(
        model_path,
        actuator_files,
        replace,
    )?)
}

/// Add a reserve (`CoordinateActuator` named `<coordinate>_reserve`,
/// `optimal_force`, unbounded control) on every free coordinate that no
/// muscle crosses: spine models leave the pelvis's six and some others
/// to reserves, without which no activations balance them (issue 5's
/// "reserve actuators on every coordinate that has no muscle"). Returns
/// how many were added.
pub fn add_uncrossed_reserves(model: &mut Model, optimal_force: f64) -> Result<usize, SoError> {
    let acts = actuators(model)?;
    let st = crate::structure::structure(model, &acts);
    let mut crossed = vec![false; st.rows.len()];
    for (a, rows) in acts.iter().zip(&st.actuator_rows) {
        if matches!(a.kind, ActuatorKind::Muscle(_)) {
            rows.iter().for_each(|&r| crossed[r] = true);
        }
    }
    let mut added = 0;
    for (r, &k) in st.rows.iter().enumerate() {
        if !crossed[r] {
            model.forces.push(msk_model::model::Force {
                name: format!("{}_reserve", model.coordinates[k].name),
                class: "CoordinateActuator".into(),
                applies_force: true,
                kind: ForceKind::CoordinateActuator {
                    coordinate: k,
                    optimal_force,
                    control: [f64::NEG_INFINITY, f64::INFINITY],
                },
                extra: Vec::new(),
            });
            added += 1;
        }
    }
    Ok(added)
}

//! The columns of the force file, as OpenSim's StaticOptimization writes
//! it: `StaticOptimization::record` steps a `ForceReporter` over its working
//! model, which records `Force::getRecordLabels`/`getRecordValues` of every
//! force that applies force, in the model's component order (the ForceSet
//! in order, actuator files appended, then the ExternalLoads AnalyzeTool
//! adds to the model), `ForceReporter::constructColumnLabels` and `record`
//! (`OpenSim/Analyses/ForceReporter.cpp`):
//!
//! - every actuator, muscles included: `<name>`, its actuation
//!   `a F_opt` (`Actuator.h`, `ScalarActuator::getRecordValues`);
//! - `CoordinateLimitForce`: `<name>`, `PotentialEnergy` (the limit's
//!   generalized force and its stored energy, `CoordinateLimitForce.cpp`);
//! - `PointToPointSpring`: `<name>.<body>.force.{X,Y,Z}` and
//!   `<name>.<body>.point.{X,Y,Z}` for body1 then body2: the spring's force
//!   on each body and its point, both in ground (`PointToPointSpring.cpp`);
//! - `BushingForce`: `<name>.<frame>.force.{X,Y,Z}` and
//!   `<name>.<frame>.torque.{X,Y,Z}` for frame1 then frame2: the bushing's
//!   spatial force on each frame's body, in ground, the torque about the
//!   body's origin (Simbody's body forces, `BushingForce.cpp`);
//! - each `ExternalForce`, after the ForceSet:
//!   `<applied_to_body>_<name>_{Fx,Fy,Fz,px,py,pz,Tx,Ty,Tz}`
//!   ([`LoadSet::record_labels`]).
//!
//! Forces whose values are not modelled here (ligaments, classes msk does
//! not read) have no columns; [`ForceRecords::warnings`] names them.
//! Assumes the kinematics of a frame are at velocities when values are
//! asked for.

use msk_mechanics::dynamics::{add_passive_forces, AppliedForces};
use msk_mechanics::kinematics::Data;
use msk_mechanics::loads::LoadSet;
use msk_model::model::{Bushing, CoordinateLimit, ForceKind, Model, MotionType, NonlinearBushing};
use nalgebra::{Point3, Vector3};

use crate::actuators::Actuator;

/// Where a group of force-file columns comes from.
#[derive(Debug, Clone, Copy)]
enum Source {
    /// Actuator `i` of [`crate::actuators::actuators`]: one column.
    Actuator(usize),
    /// `model.forces[k]`, a CoordinateLimitForce (two columns),
    /// PointToPointSpring or BushingForce (twelve).
    Passive(usize),
    /// The external loads' columns.
    ExternalLoads,
}

/// The force file's layout: labels in OpenSim's order and how each is
/// computed.
#[derive(Debug, Clone)]
pub struct ForceRecords {
    /// Column labels (time excluded).
    pub labels: Vec<String>,
    sources: Vec<Source>,
    /// Forces left out of the file (not modelled), for the user.
    pub warnings: Vec<String>,
}

/// Per-thread scratch of [`ForceRecords::fill`], sized once per model.
#[derive(Debug, Clone)]
pub struct RecordScratch {
    applied: AppliedForces,
    enabled: Vec<bool>,
}

impl RecordScratch {
    /// Scratch for `model`.
    pub fn new(model: &Model) -> Self {
        Self {
            applied: AppliedForces::new(model),
            enabled: vec![false; model.forces.len()],
        }
    }
}

impl ForceRecords {
    /// The layout for `model`'s forces (`actuators` as
    /// [`crate::actuators::actuators`] lists them) and the external `loads`.
    pub fn new(model: &Model, actuators: &[Actuator], loads: &LoadSet) -> Self {
        let mut labels = Vec::new();
        let mut sources = Vec::new();
        let mut warnings = Vec::new();
        for (k, f) in model.forces.iter().enumerate() {
            if !f.applies_force {
                continue;
            }
            if let Some(i) = actuators.iter().position(|a| a.force == k) {
                labels.push(f.name.clone());
                sources.push(Source::Actuator(i));
                continue;
            }
            let name = &f.name;
            match &f.kind {
                ForceKind::CoordinateLimit(_) => {
                    labels.extend([name.clone(), "PotentialEnergy".into()]);
                    sources.push(Source::Passive(k));
                }
                ForceKind::PointToPointSpring { body1, body2, .. } => {
                    for b in [body1, body2] {
                        let root = format!("{name}.{}", model.bodies[*b].name);
                        for what in ["force", "point"] {
                            labels.extend(["X", "Y", "Z"].map(|c| format!("{root}.{what}.{c}")));
                        }
                    }
                    sources.push(Source::Passive(k));
                }
                ForceKind::Bushing(Bushing { frame1, frame2, .. })
                | ForceKind::NonlinearBushing(NonlinearBushing { frame1, frame2, .. }) => {
                    for frame in [frame1, frame2] {
                        let root = format!("{name}.{}", frame.name);
                        for what in ["force", "torque"] {
                            labels.extend(["X", "Y", "Z"].map(|c| format!("{root}.{what}.{c}")));
                        }
                    }
                    sources.push(Source::Passive(k));
                }
                _ => warnings.push(format!(
                    "force {name:?} ({}): its record columns are not written to the force file \
                     (OpenSim writes them; msk does not compute this force's values)",
                    f.class
                )),
            }
        }
        let external = loads.record_labels();
        if !external.is_empty() {
            labels.extend(external);
            sources.push(Source::ExternalLoads);
        }
        Self {
            labels,
            sources,
            warnings,
        }
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Whether there are no columns.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// One row of the force file at time `t` into `out` (as long as
    /// [`ForceRecords::labels`]): `actuator_forces` (one per actuator) in
    /// their columns, the other forces' values from `kin` (at velocities).
    /// Does not allocate.
    #[allow(clippy::too_many_arguments)]
    pub fn fill(
        &self,
        model: &Model,
        kin: &Data,
        loads: &LoadSet,
        t: f64,
        actuator_forces: &[f64],
        scratch: &mut RecordScratch,
        out: &mut [f64],
    ) {
        let mut at = 0;
        for source in &self.sources {
            match *source {
                Source::Actuator(i) => {
                    out[at] = actuator_forces[i];
                    at += 1;
                }
                Source::Passive(k) => {
                    alone(model, kin, k, scratch);
                    at += passive_values(model, kin, k, &scratch.applied, &mut out[at..]);
                }
                Source::ExternalLoads => {
                    let n = self.labels.len() - at;
                    loads.record_values(t, kin, &mut out[at..at + n]);
                    at += n;
                }
            }
        }
    }
}

/// The record values of passive force `model.forces[k]`, whose forces
/// alone are `applied`, into the start of `out`; returns how many.
fn passive_values(
    model: &Model,
    kin: &Data,
    k: usize,
    applied: &AppliedForces,
    out: &mut [f64],
) -> usize {
    let force = |b: usize| -> Vector3<f64> { applied.body[b].fixed_rows::<3>(3).into_owned() };
    match &model.forces[k].kind {
        ForceKind::CoordinateLimit(CoordinateLimit { coordinate, .. }) => {
            out[0] = applied.mobility[*coordinate];
            out[1] = coordinate_limit_energy(model, k, kin.q[*coordinate]);
            2
        }
        ForceKind::PointToPointSpring {
            body1,
            point1,
            body2,
            point2,
            ..
        } => {
            for (slot, (b, p)) in [(*body1, point1), (*body2, point2)].into_iter().enumerate() {
                let point = kin.body_pose[b] * Point3::from(*p);
                out[6 * slot..6 * slot + 3].copy_from_slice(force(b).as_slice());
                out[6 * slot + 3..6 * slot + 6].copy_from_slice(point.coords.as_slice());
            }
            12
        }
        ForceKind::Bushing(Bushing { frame1, frame2, .. })
        | ForceKind::NonlinearBushing(NonlinearBushing { frame1, frame2, .. }) => {
            for (slot, b) in [frame1.body, frame2.body].into_iter().enumerate() {
                let f = force(b);
                // About the ground origin in `applied`; about the body's
                // origin in Simbody's body forces.
                let origin = kin.body_pose[b].translation.vector;
                let m = applied.body[b].fixed_rows::<3>(0) - origin.cross(&f);
                out[6 * slot..6 * slot + 3].copy_from_slice(f.as_slice());
                out[6 * slot + 3..6 * slot + 6].copy_from_slice(m.as_slice());
            }
            12
        }
        _ => 0,
    }
}

/// The forces of `model.forces[k]` alone into `scratch.applied`.
fn alone(model: &Model, kin: &Data, k: usize, scratch: &mut RecordScratch) {
    scratch.applied.clear();
    scratch.enabled[k] = true;
    add_passive_forces(model, kin, &scratch.enabled, &mut scratch.applied);
    scratch.enabled[k] = false;
}

/// `CoordinateLimitForce::computePotentialEnergy` at coordinate value `q`
/// (formula and units as OpenSim has them).
fn coordinate_limit_energy(model: &Model, k: usize, q: f64) -> f64 {
    let ForceKind::CoordinateLimit(CoordinateLimit {
        coordinate,
        upper_stiffness,
        upper_limit,
        lower_stiffness,
        lower_limit,
        transition,
        ..
    }) = model.forces[k].kind
    else {
        return 0.0;
    };
    let w = if model.coordinates[coordinate].motion_type == MotionType::Rotational {
        1f64.to_radians()
    } else {
        1.0
    };
    let (k, delta) = if q > w * upper_limit {
        (upper_stiffness / w, q - w * upper_limit)
    } else if q < w * lower_limit {
        (lower_stiffness / w, w * lower_limit - q)
    } else {
        return 0.0;
    };
    let trans = w * transition;
    if delta >= trans {
        k * ((-2.0 / 14.0) * trans * trans + 0.5 * delta * delta)
    } else {
        let x = delta / trans;
        k * x * x * x * (2.0 - 2.5 * x + (6.0 / 7.0) * x * x) * (delta * delta)
    }
}

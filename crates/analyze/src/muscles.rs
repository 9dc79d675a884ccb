//! OpenSim's MuscleAnalysis (`OpenSim/Analyses/MuscleAnalysis.cpp`) on a
//! motion's frames.
//!
//! Tables, one column per muscle (OpenSim's names, the muscle list's order)
//! and one row per recorded frame, in `allocateStorageObjects`'s order:
//! `MomentArm_<coordinate>` and `Moment_<coordinate>` (only with
//! `compute_moments`; moment = moment arm x tendon force), then
//! PennationAngle, Length, FiberLength, NormalizedFiberLength, TendonLength,
//! FiberVelocity, NormFiberVelocity, PennationAngularVelocity, TendonForce,
//! FiberForce, ActiveFiberForce, PassiveFiberForce,
//! ActiveFiberForceAlongTendon, PassiveFiberForceAlongTendon,
//! FiberActivePower, FiberPassivePower, TendonPower, MuscleActuatorPower.
//!
//! Each muscle is evaluated at the state an AnalyzeTool run gives it
//! ([`msk_muscle::dynamics`]): its activation and fibre state from the
//! states table when it has them (`<muscle>.activation`,
//! `/forceset/<muscle>/fiber_length`, ...), else the model's defaults
//! (`default_activation`, `default_fiber_length`); with `equilibrate` the
//! fibre state is the equilibrium at that activation, every frame
//! (`AnalyzeTool::run` calls `Model::equilibrateMuscles`). An elastic
//! tendon without a states file or equilibrium therefore reports the
//! forces of its default fibre length, as OpenSim does.
//!
//! `Schutte1993Muscle_Deprecated` (fibre length only: the isometric
//! equilibrium at the file's activation, or the file's fibre length) and
//! classes without ported curves report the path length and NaN elsewhere.
//! Moment arms are OpenSim's (unit tension) or exactly -dL/dq
//! ([`MomentArmMethod`]). Frames are computed in parallel, one workspace
//! per thread, and returned in time order.

use std::sync::Mutex;

use rayon::prelude::*;

use super::{AnalysisError, Output};
use msk_formats::Table;
use msk_mechanics::kinematics::{update_positions, update_velocities, Data};
use msk_mechanics::motion::Motion;
use msk_model::coupling::Coupling;
use msk_model::model::Model;
use msk_muscle::path::{evaluate_path, moment_arms_with, MomentArmMethod, PathSet, PathWorkspace};
use msk_muscle::{FiberStateVariable, MuscleError, SchutteMuscle, StatefulMuscle};

/// The per-muscle tables after the moment files, in OpenSim's order.
pub const QUANTITIES: [&str; 18] = [
    "PennationAngle",
    "Length",
    "FiberLength",
    "NormalizedFiberLength",
    "TendonLength",
    "FiberVelocity",
    "NormFiberVelocity",
    "PennationAngularVelocity",
    "TendonForce",
    "FiberForce",
    "ActiveFiberForce",
    "PassiveFiberForce",
    "ActiveFiberForceAlongTendon",
    "PassiveFiberForceAlongTendon",
    "FiberActivePower",
    "FiberPassivePower",
    "TendonPower",
    "MuscleActuatorPower",
];
const NQ: usize = QUANTITIES.len();
/// Index of `TendonForce` in [`QUANTITIES`].
const TENDON_FORCE: usize = 8;

/// MuscleAnalysis's properties.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleAnalysisSpec {
    /// `muscle_list`: names, or `all`.
    pub muscles: Vec<String>,
    /// `moment_arm_coordinate_list`: names, or `all`.
    pub coordinates: Vec<String>,
    /// `compute_moments`: write the moment-arm and moment tables.
    pub compute_moments: bool,
    /// How moment arms are computed.
    pub moment_arm_method: MomentArmMethod,
    /// Unknown names are errors (command line) instead of being dropped
    /// with a warning (OpenSim's treatment of a setup's lists).
    pub strict_names: bool,
}

/// Where the muscles' states come from besides the defaults.
#[derive(Debug, Clone, Copy, Default)]
pub struct MuscleStates<'a> {
    /// The states table, when the motion came from one.
    pub table: Option<&'a Table>,
    /// `solve_for_equilibrium_for_auxiliary_states`.
    pub equilibrate: bool,
}

/// How a selected muscle is evaluated.
enum Kind {
    /// A class with ported dynamics.
    Dynamic(Box<StatefulMuscle>),
    /// Schutte1993Muscle_Deprecated: fibre length only.
    Schutte(Box<SchutteMuscle>),
    /// Path length only.
    LengthOnly,
}

struct Selected {
    path: usize,
    name: String,
    kind: Kind,
}

/// A MuscleAnalysis resolved against a model.
pub struct MuscleAnalysis {
    selected: Vec<Selected>,
    coordinates: Vec<usize>,
    compute_moments: bool,
    method: MomentArmMethod,
}

fn is_all(list: &[String]) -> bool {
    list.is_empty() || (list.len() == 1 && list[0].eq_ignore_ascii_case("all"))
}

/// Where a muscle's per-frame states come from.
struct StateColumns {
    activation: Vec<f64>,
    fiber_state: Vec<f64>,
    equilibrate: bool,
}

impl MuscleAnalysis {
    /// Resolve the lists against the model; warnings go to `warnings`.
    pub fn new(
        model: &Model,
        paths: &PathSet,
        spec: &MuscleAnalysisSpec,
        warnings: &mut Vec<String>,
    ) -> Result<Self, AnalysisError> {
        let mut indices = Vec::new();
        if is_all(&spec.muscles) {
            indices.extend(0..paths.paths.len());
        } else {
            for name in &spec.muscles {
                match paths.index(name) {
                    Some(i) => indices.push(i),
                    None if spec.strict_names => {
                        return Err(AnalysisError::Input(format!(
                            "muscle {name:?} is not a muscle of the model"
                        )))
                    }
                    None => warnings.push(format!(
                        "MuscleAnalysis: {name} is not a muscle of the model; left out"
                    )),
                }
            }
        }
        let mut unsupported = std::collections::BTreeSet::new();
        let mut selected = Vec::with_capacity(indices.len());
        for i in indices {
            let force = &model.forces[paths.forces[i]];
            let kind = if force.class.starts_with("Schutte1993Muscle") {
                SchutteMuscle::from_force(force)
                    .map(|m| Kind::Schutte(Box::new(m)))
                    .map_err(AnalysisError::Muscle)?
            } else {
                match StatefulMuscle::from_force(force) {
                    Ok(m) => Kind::Dynamic(Box::new(m)),
                    Err(MuscleError::UnsupportedClass { .. }) => {
                        if unsupported.insert(force.class.clone()) {
                            warnings.push(format!(
                                "MuscleAnalysis: class {} has no ported curves; its columns other than Length are NaN",
                                force.class
                            ));
                        }
                        Kind::LengthOnly
                    }
                    Err(e) => return Err(AnalysisError::Input(e.to_string())),
                }
            };
            selected.push(Selected {
                path: i,
                name: force.name.clone(),
                kind,
            });
        }
        let mut coordinates = Vec::new();
        if spec.compute_moments {
            if is_all(&spec.coordinates) {
                coordinates.extend(0..model.coordinates.len());
            } else {
                for name in &spec.coordinates {
                    match model.coordinate_index(name) {
                        Some(k) => coordinates.push(k),
                        None if spec.strict_names => {
                            return Err(AnalysisError::Input(format!(
                                "coordinate {name:?} is not a coordinate of the model"
                            )))
                        }
                        None => warnings.push(format!(
                            "MuscleAnalysis: coordinate {name} is not part of the model; left out"
                        )),
                    }
                }
            }
        }
        Ok(Self {
            selected,
            coordinates,
            compute_moments: spec.compute_moments,
            method: spec.moment_arm_method,
        })
    }

    /// Number of selected muscles.
    pub fn muscle_count(&self) -> usize {
        self.selected.len()
    }

    /// The coordinates moment arms are computed about.
    pub fn moment_coordinates(&self) -> &[usize] {
        &self.coordinates
    }

    /// Per muscle, the activation and fibre state of every frame: from
    /// `states` (rows matched by time) where it has the column, else the
    /// muscle's defaults.
    fn state_columns(
        &self,
        motion: &Motion,
        states: Option<&Table>,
        equilibrate: bool,
        warnings: &mut Vec<String>,
    ) -> Result<Vec<StateColumns>, AnalysisError> {
        let rows: Option<Vec<usize>> = match states {
            None => None,
            Some(table) => Some(
                motion
                    .time
                    .iter()
                    .map(|&t| {
                        table
                            .time
                            .iter()
                            .position(|&s| (s - t).abs() <= 1e-9 * t.abs().max(1.0))
                            .ok_or_else(|| {
                                AnalysisError::Input(format!("states file: no row at time {t}"))
                            })
                    })
                    .collect::<Result<_, _>>()?,
            ),
        };
        let column = |name: &str, var: &str| -> Option<Vec<f64>> {
            let (table, rows) = (states?, rows.as_ref()?);
            let j = table
                .column_index(&format!("{name}.{var}"))
                .or_else(|| table.column_index(&format!("/forceset/{name}/{var}")))?;
            Some(rows.iter().map(|&r| table.row(r)[j]).collect())
        };
        let n = motion.len();
        let mut out = Vec::with_capacity(self.selected.len());
        for s in &self.selected {
            let (activation, fiber_state, equilibrate) = match &s.kind {
                Kind::Dynamic(m) => {
                    let activation =
                        match (m.ignore_activation_dynamics, column(&s.name, "activation")) {
                            (false, Some(a)) => a,
                            _ => vec![m.initial_activation(); n],
                        };
                    let fiber_state = m
                        .fiber_state()
                        .name()
                        .and_then(|var| column(&s.name, var))
                        .unwrap_or_else(|| vec![m.default_fiber_state; n]);
                    let eq = equilibrate && m.fiber_state() != FiberStateVariable::None;
                    (activation, fiber_state, eq)
                }
                Kind::Schutte(_) => {
                    // Without a states file there is nothing to equilibrate with.
                    let var = if equilibrate {
                        "activation"
                    } else {
                        "fiber_length"
                    };
                    match column(&s.name, var) {
                        Some(values) => (values.clone(), values, equilibrate),
                        None => {
                            warnings.push(format!(
                                "MuscleAnalysis: muscle {}: no {var} state; its fibre columns are NaN",
                                s.name
                            ));
                            (vec![f64::NAN; n], vec![f64::NAN; n], false)
                        }
                    }
                }
                Kind::LengthOnly => (vec![f64::NAN; n], vec![f64::NAN; n], false),
            };
            out.push(StateColumns {
                activation,
                fiber_state,
                equilibrate,
            });
        }
        Ok(out)
    }

    /// The tables of every frame of `motion`.
    pub fn run(
        &self,
        model: &Model,
        paths: &PathSet,
        coupling: &Coupling,
        motion: &Motion,
        states: MuscleStates<'_>,
        warnings: &mut Vec<String>,
    ) -> Result<Vec<Output>, AnalysisError> {
        let columns = self.state_columns(motion, states.table, states.equilibrate, warnings)?;
        let nm = self.selected.len();
        let nc = self.coordinates.len();
        let stride = nm * (NQ + 2 * nc);
        let mut records = vec![0.0; stride * motion.len()];
        // Failed evaluations (NaN columns) and failed equilibria (default
        // fibre state kept): a count and the first message of each.
        let failures: Mutex<[(usize, Option<String>); 2]> = Mutex::new([(0, None), (0, None)]);
        let note = |which: usize, message: String| {
            if let Ok(mut f) = failures.lock() {
                f[which].0 += 1;
                f[which].1.get_or_insert(message);
            }
        };
        records
            .par_chunks_mut(stride.max(1))
            .enumerate()
            .for_each_init(
                || {
                    (
                        Data::new(model),
                        PathWorkspace::new(model),
                        coupling.clone(),
                        vec![0.0; model.coordinates.len()],
                    )
                },
                |(data, ws, coupling, arms), (f, record)| {
                    update_positions(model, data, motion.q(f));
                    update_velocities(model, data, motion.qdot(f));
                    coupling.update(motion.q(f));
                    for (m, s) in self.selected.iter().enumerate() {
                        let path = &paths.paths[s.path];
                        let state = evaluate_path(model, data, path, ws);
                        let c = &columns[m];
                        let at = |e: &MuscleError| {
                            format!("muscle {} at time {}: {e}", s.name, motion.time[f])
                        };
                        let values = match evaluate(s, c, f, state.length, state.lengthening_speed)
                        {
                            Ok((v, None)) => v,
                            Ok((v, Some(e))) => {
                                note(1, at(&e));
                                v
                            }
                            Err(e) => {
                                note(0, at(&e));
                                let mut v = [f64::NAN; NQ];
                                v[1] = state.length;
                                v
                            }
                        };
                        for (q, v) in values.iter().enumerate() {
                            record[(2 * nc + q) * nm + m] = *v;
                        }
                        if nc > 0 {
                            moment_arms_with(self.method, model, data, path, coupling, ws, arms);
                            for (k, &j) in self.coordinates.iter().enumerate() {
                                record[k * nm + m] = arms[j];
                                record[(nc + k) * nm + m] = arms[j] * values[TENDON_FORCE];
                            }
                        }
                    }
                },
            );
        if let Ok([evaluations, equilibria]) = failures.into_inner() {
            if let (count, Some(first)) = evaluations {
                warnings.push(format!(
                    "MuscleAnalysis: {count} muscle evaluations failed (their columns are NaN); first: {first}"
                ));
            }
            if let (count, Some(first)) = equilibria {
                warnings.push(format!(
                    "MuscleAnalysis: {count} fibre equilibria failed (the fibre state was left at its value, as AnalyzeTool does); first: {first}"
                ));
            }
        }
        let labels: Vec<String> = self.selected.iter().map(|s| s.name.clone()).collect();
        let mut names: Vec<String> = Vec::with_capacity(NQ + 2 * nc);
        if self.compute_moments {
            for prefix in ["MomentArm", "Moment"] {
                for &k in &self.coordinates {
                    names.push(format!("{prefix}_{}", model.coordinates[k].name));
                }
            }
        }
        names.extend(QUANTITIES.iter().map(|s| s.to_string()));
        let mut outputs = Vec::with_capacity(names.len());
        let mut row = vec![0.0; nm];
        for (block, name) in names.into_iter().enumerate() {
            let mut table = Table::new(name.clone(), labels.clone());
            table.description = description();
            for (f, &t) in motion.time.iter().enumerate() {
                let start = f * stride + block * nm;
                row.copy_from_slice(&records[start..start + nm]);
                table.push_row(t, &row)?;
            }
            outputs.push(Output::new(name, table));
        }
        Ok(outputs)
    }
}

/// The per-muscle quantities of one frame, in [`QUANTITIES`] order, and
/// the error of a failed equilibrium (the state is then left as it was).
fn evaluate(
    s: &Selected,
    c: &StateColumns,
    f: usize,
    length: f64,
    speed: f64,
) -> Result<([f64; NQ], Option<MuscleError>), MuscleError> {
    let mut v = [f64::NAN; NQ];
    v[1] = length;
    let mut equilibrium_error = None;
    match &s.kind {
        Kind::Dynamic(m) => {
            let activation = c.activation[f];
            let fiber_state = if c.equilibrate {
                match m.equilibrium(length, speed, activation) {
                    Ok(e) => e.state(),
                    Err(e) => {
                        equilibrium_error = Some(e);
                        c.fiber_state[f]
                    }
                }
            } else {
                c.fiber_state[f]
            };
            let d = m.evaluate(length, speed, activation, fiber_state)?;
            v = [
                d.pennation_angle,
                d.length,
                d.fiber_length,
                d.normalized_fiber_length,
                d.tendon_length,
                d.fiber_velocity,
                d.normalized_fiber_velocity,
                d.pennation_angular_velocity,
                d.tendon_force,
                d.fiber_force,
                d.active_fiber_force,
                d.passive_fiber_force,
                d.active_fiber_force_along_tendon,
                d.passive_fiber_force_along_tendon,
                d.fiber_active_power,
                d.fiber_passive_power,
                d.tendon_power,
                d.muscle_actuator_power,
            ];
        }
        Kind::Schutte(muscle) => {
            let lf = if c.equilibrate {
                muscle
                    .isometric_equilibrium(length, c.activation[f])
                    .fiber_length
            } else {
                c.fiber_state[f]
            };
            let pennation = muscle.pennation(lf);
            v[0] = pennation;
            v[2] = lf;
            v[3] = lf / muscle.geometry.optimal_fiber_length;
            v[4] = length - lf * pennation.cos();
        }
        Kind::LengthOnly => {}
    }
    Ok((v, equilibrium_error))
}

/// MuscleAnalysis's storage description.
fn description() -> Vec<String> {
    vec![
        String::new(),
        "This analysis gathers basic information about muscles during a simulation (e.g., forces, tendon lengths, moment arms, etc).".into(),
        "Units are S.I. units (second, meters, Newtons, ...)".into(),
        "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).".into(),
        String::new(),
    ]
}

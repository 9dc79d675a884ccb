//! The static pose as the MarkerPlacer writes it (`output_motion_file`):
//! a `StatesReporter` storage of the placed model's state.
//!
//! One row at the start of the time range; one column per state
//! variable, named by its component path, in the order OpenSim lists
//! them (`Component::getStateVariableNames`): the coordinates of each
//! joint in the joint set (`/jointset/<joint>/<coordinate>/value` and
//! `/speed`, radians and metres, `inDegrees=no`), then the muscle states
//! of the force set (`/forceset/<muscle>/activation`, `/fiber_length`,
//! ...). The values are what `initSystem` leaves in the state and the
//! assembly changes: the static pose, the default speeds, and each
//! muscle's default activation and fibre length as its class sets them
//! (`extendInitStateFromProperties`):
//!
//! - `Thelen2003Muscle` and the other `ActivationFiberLengthMuscle`s:
//!   `activation`, `fiber_length`, always, unclamped;
//! - `Millard2012EquilibriumMuscle`: `activation` unless
//!   `ignore_activation_dynamics`, clamped to `[minimum_activation, 1]`;
//!   `fiber_length` unless `ignore_tendon_compliance`, at least the
//!   minimum fibre length;
//! - `DeGrooteFregly2016Muscle`: `activation` unless
//!   `ignore_activation_dynamics`, `normalized_tendon_force` unless
//!   `ignore_tendon_compliance`;
//! - `ActivationCoordinateActuator`: `activation`.
//!
//! Defaults of absent properties are the classes' constructor values.
//! Forces of other classes have no states here; a muscle class whose
//! states are not known is reported in the warnings. Numbers are written
//! to round-trip exactly (OpenSim prints 8 decimals).

use msk_formats::Table;
use msk_model::model::{Force, ForceKind, Model};
use msk_muscle::pennation::SIGNIFICANT_REAL;
use msk_muscle::{MillardCurves, MuscleModel};

/// The states table of `model` at pose `q` (one value per coordinate) and
/// time `time`, and remarks about states not written.
pub fn static_pose_states(model: &Model, q: &[f64], time: f64) -> (Table, Vec<String>) {
    let mut labels = Vec::new();
    let mut values = Vec::new();
    for joint in &model.joints {
        for &k in &joint.coordinates {
            let c = &model.coordinates[k];
            labels.push(format!("/jointset/{}/{}/value", joint.name, c.name));
            values.push(q[k]);
            labels.push(format!("/jointset/{}/{}/speed", joint.name, c.name));
            values.push(c.default_speed);
        }
    }
    let mut warnings = Vec::new();
    for force in &model.forces {
        match force_states(force) {
            Ok(states) => {
                for (name, v) in states {
                    labels.push(format!("/forceset/{}/{name}", force.name));
                    values.push(v);
                }
            }
            Err(why) => warnings.push(format!(
                "static pose: the states of {} {:?} are not written ({why})",
                force.class, force.name
            )),
        }
    }
    let mut table = Table::new("static pose", labels);
    table.in_degrees = false;
    // One row, labels and values built together: lengths agree.
    let _ = table.push_row(time, &values);
    (table, warnings)
}

/// The state variables of one force and their initial values.
fn force_states(force: &Force) -> Result<Vec<(&'static str, f64)>, String> {
    let p = |name: &str, default: f64| match &force.kind {
        ForceKind::Muscle(m) => m.parameter(name).unwrap_or(default),
        _ => force
            .extra
            .iter()
            .find(|e| e.tag == name)
            .and_then(|e| e.text.trim().parse().ok())
            .unwrap_or(default),
    };
    let flag = |name: &str| {
        force
            .extra
            .iter()
            .find(|e| e.tag == name)
            .is_some_and(|e| e.text.trim() == "true")
    };
    let ignore_tendon = match &force.kind {
        ForceKind::Muscle(m) => m.ignore_tendon_compliance,
        _ => false,
    };
    // The properties' constructor default (`optimal_fiber_length`'s own
    // default of 0.1 m when the fibre length default is taken from it).
    let default_fiber_length = p("default_fiber_length", 0.1);
    match force.class.as_str() {
        "Thelen2003Muscle" | "Schutte1993Muscle_Deprecated" | "Delp1990Muscle_Deprecated" => {
            Ok(vec![
                ("activation", p("default_activation", 0.05)),
                ("fiber_length", default_fiber_length),
            ])
        }
        "Millard2012EquilibriumMuscle" => {
            let mut states = Vec::new();
            if !flag("ignore_activation_dynamics") {
                let a = p("default_activation", 0.05);
                states.push(("activation", a.clamp(p("minimum_activation", 0.01), 1.0)));
            }
            if !ignore_tendon {
                let model = MuscleModel::from_force(force).map_err(|e| e.to_string())?;
                let MuscleModel::Millard(curves) = &model else {
                    return Err("not read as a Millard muscle".into());
                };
                let minimum = millard_minimum_fiber_length(curves, &model);
                states.push(("fiber_length", default_fiber_length.max(minimum)));
            }
            Ok(states)
        }
        "DeGrooteFregly2016Muscle" => {
            let mut states = Vec::new();
            if !flag("ignore_activation_dynamics") {
                states.push(("activation", p("default_activation", 0.5)));
            }
            if !ignore_tendon {
                states.push((
                    "normalized_tendon_force",
                    p("default_normalized_tendon_force", 0.5),
                ));
            }
            Ok(states)
        }
        "ActivationCoordinateActuator" => Ok(vec![("activation", p("default_activation", 0.5))]),
        class if matches!(force.kind, ForceKind::Muscle(_)) => {
            Err(format!("the states of class {class} are not known here"))
        }
        _ => Ok(Vec::new()),
    }
}

/// Millard's minimum fibre length: the larger of the active curve's
/// minimum and the pennation model's (`extendFinalizeFromProperties`).
fn millard_minimum_fiber_length(curves: &MillardCurves, model: &MuscleModel) -> f64 {
    let active_min = curves.active_force_length.min_norm_active_fiber_length
        * curves.geometry.optimal_fiber_length;
    SIGNIFICANT_REAL.max(active_min.max(model.pennation().minimum_fiber_length))
}

//! Helpers shared by the integration tests.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use msk_formats::{write_storage, Table, WriteOptions};
use msk_jra::ActuatorSet;
use msk_model::model::{Force, ForceKind, PointActuator, PointToPointActuator, TorqueActuator};
use msk_model::Model;
use msk_model_builder::{ModelBuilder, Offset};
use nalgebra::Vector3;

/// A pendulum: body `link` of `mass` kg (mass centre 0.5 m below the pin)
/// on pin joint `pin` (coordinate `theta`), driven by CoordinateActuator
/// `motor` (optimal force 10 N m, control +-1), under `gravity`.
pub fn motor_pendulum(mass: f64, gravity: Vector3<f64>) -> Model {
    let mut b = ModelBuilder::new("pendulum");
    b.set_gravity(gravity);
    b.add_body(
        "link",
        mass,
        Vector3::new(0.0, -0.5, 0.0),
        [0.1, 0.01, 0.1, 0.0, 0.0, 0.0],
    );
    b.add_pin_joint(
        "pin",
        "ground",
        Offset::identity(),
        "link",
        Offset::identity(),
        "theta",
    );
    let mut model = b.build().expect("pendulum model");
    model.forces.push(Force {
        name: "motor".into(),
        class: "CoordinateActuator".into(),
        applies_force: true,
        kind: ForceKind::CoordinateActuator {
            coordinate: 0,
            optimal_force: 10.0,
            control: [-1.0, 1.0],
        },
        extra: Vec::new(),
    });
    model
}

/// A constant force per actuator: `fraction` of each muscle's maximum
/// isometric force, `fraction` times the optimal force of other actuators,
/// alternating in sign for those (they push both ways).
pub fn constant_forces(model: &Model, set: &ActuatorSet, fraction: f64) -> Vec<f64> {
    set.forces
        .iter()
        .enumerate()
        .map(|(a, &i)| match &model.forces[i].kind {
            ForceKind::Muscle(m) => fraction * m.max_isometric_force * (1.0 + 0.01 * a as f64),
            ForceKind::CoordinateActuator { optimal_force, .. }
            | ForceKind::PointActuator(PointActuator { optimal_force, .. })
            | ForceKind::TorqueActuator(TorqueActuator { optimal_force, .. })
            | ForceKind::PointToPointActuator(PointToPointActuator { optimal_force, .. }) => {
                let sign = if a % 2 == 0 { 1.0 } else { -1.0 };
                sign * fraction * optimal_force
            }
            _ => 0.0,
        })
        .collect()
}

/// Write a force file holding `values` (one per actuator) at `t0` and `t1`.
pub fn write_force_file(
    dir: &Path,
    model: &Model,
    set: &ActuatorSet,
    values: &[f64],
    [t0, t1]: [f64; 2],
) -> PathBuf {
    let labels = set.names(model).map(str::to_string).collect();
    let mut t = Table::new("forces", labels);
    t.push_row(t0, values).expect("row");
    t.push_row(t1, values).expect("row");
    let path = dir.join("forces.sto");
    write_storage(&path, &t, &WriteOptions::default()).expect("write forces");
    path
}

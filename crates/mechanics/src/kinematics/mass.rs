//! Mass centres of bodies and of the whole model.

use nalgebra::Vector3;

use super::data::{Data, Stage};
use super::{station_acceleration, station_position, station_velocity};
use msk_model::model::{BodyIndex, Model};

/// Position, velocity and acceleration of a point, in ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointKinematics {
    /// Position (m).
    pub position: Vector3<f64>,
    /// Velocity (m/s).
    pub velocity: Vector3<f64>,
    /// Acceleration (m/s^2).
    pub acceleration: Vector3<f64>,
}

/// Mass centre of `body` in ground; needs [`Stage::Accelerations`].
pub fn body_mass_center(model: &Model, data: &Data, body: BodyIndex) -> PointKinematics {
    let c = &model.bodies[body].mass_center;
    PointKinematics {
        position: station_position(model, data, body, c),
        velocity: station_velocity(model, data, body, c),
        acceleration: station_acceleration(model, data, body, c),
    }
}

/// Position of the whole model's mass centre in ground; needs only
/// [`Stage::Positions`]. A massless model gives the ground origin.
pub fn mass_center_position(model: &Model, data: &Data) -> Vector3<f64> {
    data.require(Stage::Positions, "mass_center_position");
    let mut moment = Vector3::zeros();
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        moment += body.mass * station_position(model, data, b, &body.mass_center);
    }
    let mass = model.total_mass();
    if mass > 0.0 {
        moment / mass
    } else {
        moment
    }
}

/// Mass centre of the whole model (position, velocity, acceleration) in
/// ground; needs [`Stage::Accelerations`]. A massless model gives zeros.
pub fn mass_center(model: &Model, data: &Data) -> PointKinematics {
    data.require(Stage::Accelerations, "mass_center");
    let mut sum = PointKinematics {
        position: Vector3::zeros(),
        velocity: Vector3::zeros(),
        acceleration: Vector3::zeros(),
    };
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        let k = body_mass_center(model, data, b);
        sum.position += body.mass * k.position;
        sum.velocity += body.mass * k.velocity;
        sum.acceleration += body.mass * k.acceleration;
    }
    let mass = model.total_mass();
    if mass > 0.0 {
        sum.position /= mass;
        sum.velocity /= mass;
        sum.acceleration /= mass;
    }
    sum
}

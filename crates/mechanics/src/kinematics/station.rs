//! Kinematics of points fixed on a body (stations, in Simbody's words).

use nalgebra::{Point3, Vector3};

use super::data::{Data, Stage};
use msk_model::model::{BodyIndex, Model};

/// Position in ground of `point` (in `body`'s frame).
pub fn station_position(
    _model: &Model,
    data: &Data,
    body: BodyIndex,
    point: &Vector3<f64>,
) -> Vector3<f64> {
    data.require(Stage::Positions, "station_position");
    (data.body_pose[body] * Point3::from(*point)).coords
}

/// Velocity in ground of `point` (in `body`'s frame).
pub fn station_velocity(
    _model: &Model,
    data: &Data,
    body: BodyIndex,
    point: &Vector3<f64>,
) -> Vector3<f64> {
    data.require(Stage::Velocities, "station_velocity");
    let r = data.body_pose[body].rotation * point;
    data.body_linear_velocity[body] + data.body_angular_velocity[body].cross(&r)
}

/// Acceleration in ground of `point` (in `body`'s frame).
pub fn station_acceleration(
    _model: &Model,
    data: &Data,
    body: BodyIndex,
    point: &Vector3<f64>,
) -> Vector3<f64> {
    data.require(Stage::Accelerations, "station_acceleration");
    let r = data.body_pose[body].rotation * point;
    let omega = data.body_angular_velocity[body];
    data.body_linear_acceleration[body]
        + data.body_angular_acceleration[body].cross(&r)
        + omega.cross(&omega.cross(&r))
}

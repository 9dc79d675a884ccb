//! Kinematics: poses, velocities, accelerations, Jacobians, mass centres.
//!
//! The Model/Data split of Pinocchio: the [`Model`](msk_model::Model) is never
//! modified; a [`Data`] workspace made once per model (and per thread)
//! holds every per-frame quantity, and the algorithms are free functions
//! `f(&Model, &mut Data, inputs)` that allocate nothing.
//!
//! | Stage | Function | Gives |
//! |---|---|---|
//! | positions | [`update_positions`] | joint transforms `X_FM`, body poses `X_GB`, Jacobian columns |
//! | velocities | [`update_velocities`] | body angular velocity and origin velocity in ground |
//! | accelerations | [`update_accelerations`] | body angular and origin acceleration in ground |
//!
//! Queries: [`station_position`], [`station_velocity`],
//! [`station_acceleration`], [`station_jacobian`], [`frame_jacobian`],
//! [`frame_jacobian_derivative`],
//! [`body_mass_center`], [`mass_center`], [`mass_center_position`],
//! [`generalized_gravity`].
//!
//! Conventions:
//! - Every joint is OpenSim's SpatialTransform: three rotations about
//!   body-fixed axes, then a translation in the parent frame F (see
//!   [`forward`] for the formulas and how they follow Simbody's
//!   `FunctionBased` mobilizer). Body pose `X_GB = X_GP X_PF X_FM X_MB`.
//! - Generalized speeds are the coordinate rates `qdot` for every joint
//!   (Simbody uses angular velocity for Ball/Free joints; OpenSim's IK and
//!   ID work with Euler angles, as here).
//! - Coordinates are treated as independent: constraints are applied by
//!   the caller (IK), not here.
//! - Linear velocities and accelerations of a body are those of its origin.

mod data;
pub mod forward;
mod jacobian;
mod jacobian_derivative;
mod mass;
mod station;

pub use data::{body_frame_transform, Data, Stage};
pub use forward::{update, update_accelerations, update_positions, update_velocities};
pub use jacobian::{frame_jacobian, generalized_gravity, station_jacobian};
pub use jacobian_derivative::frame_jacobian_derivative;
pub use mass::{body_mass_center, mass_center, mass_center_position, PointKinematics};
pub use station::{station_acceleration, station_position, station_velocity};

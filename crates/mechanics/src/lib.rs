//! # msk-mechanics: kinematics and dynamics of a model
//!
//! Computations on an immutable [`msk_model::Model`] with a per-thread
//! [`kinematics::Data`] workspace, the Model/Data split of Pinocchio: the
//! model is never written during a computation, so threads share it.
//!
//! - [`kinematics`]: poses, velocities, accelerations, Jacobians, mass centres.
//! - [`dynamics`]: inverse dynamics, mass matrix, applied and passive forces.
//! - [`loads`]: ExternalLoads resolved against a model and evaluated in time.
//! - [`motion`]: a coordinates file turned into q, q-dot, q-ddot per frame.
//! - [`dense`]: small dense symmetric solves on caller-owned buffers.
//!
//! What it assumes: OpenSim 4.6 semantics as documented in
//! `shared/methods/opensim_notes.md`.

pub mod dense;
pub mod dynamics;
pub mod kinematics;
pub mod loads;
pub mod motion;

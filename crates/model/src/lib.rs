//! # msk-model: OpenSim models
//!
//! What a musculoskeletal model is, and its `.osim` file. It reads every
//! OpenSim model version (1.x to 4.x, upgraded on read) into an immutable
//! [`Model`] and writes it back as OpenSim 4.6 does. Computations on a model
//! (kinematics, dynamics, loads, motions) live in `msk-mechanics`, muscle
//! curves and path geometry in `msk-muscle`: this crate is the description
//! they share.
//!
//! - [`osim`]: XML element tree to [`Model`] and back (version upgrades live here).
//! - [`model`]: the model types.
//! - [`force`]: the force elements (actuators, bushings, limits, ligaments).
//! - [`function`]: OpenSim's functions with analytic derivatives.
//! - [`coupler`]: the enforced coordinate couplers, checked and in evaluation order.
//! - [`coupling`]: the speed coupling those couplers impose (moment arms, motions).
//! - [`rotation`]: body-fixed X-Y-Z Euler angles to rotation matrices and back.
//!
//! What it assumes: OpenSim 4.6 semantics as documented in
//! `shared/methods/opensim_notes.md`.

pub mod coupler;
pub mod coupling;
pub mod expression;
pub mod force;
pub mod function;
pub mod model;
pub mod osim;
pub mod rotation;

pub use function::Function;
pub use model::Model;

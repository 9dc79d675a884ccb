//! # msk-model: OpenSim models, file formats and kinematics
//!
//! The foundation of the toolkit. It reads every OpenSim model version
//! (1.x to 4.x, upgraded on read) into an immutable [`Model`], reads and
//! writes the files the stages exchange (`.sto`, `.mot`, `.trc`,
//! ExternalLoads and tool setup XML), and computes kinematics with a
//! per-thread [`kinematics::Data`] workspace, the Model/Data split of
//! Pinocchio.
//!
//! - [`xml`]: XML text to a positioned element tree (no model knowledge).
//! - [`osim`]: element tree to [`Model`] and back (version upgrades live here).
//! - [`model`]: the model types.
//! - [`function`]: OpenSim's functions with analytic derivatives.
//! - [`gcvspl`]: Woltring's GCV spline.
//! - [`formats`]: `.sto`/`.mot`, `.trc`, ExternalLoads, setup XML.
//! - [`kinematics`]: poses, velocities, accelerations, Jacobians, mass centres.
//!
//! What it assumes: OpenSim 4.6 semantics as documented in
//! `shared/methods/opensim_notes.md`. What it does not do: muscle path
//! geometry and dynamics arrive in later crates and modules.

pub mod builder;
pub mod dynamics;
pub mod formats;
pub mod function;
pub mod gcvspl;
pub mod kinematics;
pub mod model;
pub mod motion;
pub mod muscle;
pub mod osim;
pub mod path;
pub mod reference;
pub mod wrap;
pub mod xml;

pub use function::Function;
pub use model::Model;

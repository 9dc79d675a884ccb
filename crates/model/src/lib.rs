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
//! - [`coupler`]: the enforced coordinate couplers, checked and in evaluation order.
//! - [`function`]: OpenSim's functions with analytic derivatives.
//! - [`gcvspl`]: Woltring's GCV spline.
//! - [`formats`]: `.sto`/`.mot`, `.trc`, ExternalLoads, setup XML.
//! - [`kinematics`]: poses, velocities, accelerations, Jacobians, mass centres.
//! - [`dynamics`]: inverse dynamics, mass matrix, applied and passive forces.
//! - [`loads`]: ExternalLoads resolved against a model and evaluated in time.
//! - [`filter`]: OpenSim's padding, resampling and Butterworth low-pass.
//! - [`motion`]: a coordinates file turned into q, q-dot, q-ddot per frame.
//! - [`muscle`], [`path`], [`wrap`]: muscle curves and dynamics, path geometry, moment arms.
//! - [`analyses`]: AnalyzeTool's PointKinematics, BodyKinematics and MuscleAnalysis.
//!
//! What it assumes: OpenSim 4.6 semantics as documented in
//! `shared/methods/opensim_notes.md`.

pub mod analyses;
#[cfg(any(test, feature = "builder"))]
pub mod builder;
pub mod coupler;
pub mod dense;
pub mod dynamics;
pub mod function;
pub mod kinematics;
pub mod loads;
pub mod model;
pub mod motion;
pub mod muscle;
pub mod osim;
pub mod path;
pub mod wrap;

pub use function::Function;
pub use model::Model;

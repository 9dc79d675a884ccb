//! # msk-id: inverse dynamics as OpenSim's InverseDynamicsTool computes it
//!
//! Reads a model, a coordinates file and optionally ExternalLoads,
//! processes the coordinates exactly as OpenSim does ([`coordinates`]: the
//! ID tool's way of [`msk_mechanics::motion`]'s one coordinate layer), and solves `tau = M(q) qddot + C(q, qdot) - G(q) -
//! f_applied` per frame with the recursive Newton-Euler algorithm of
//! [`msk_mechanics::dynamics`], constraints ignored (as OpenSim). Results are
//! the generalized forces `<coordinate>_moment` / `<coordinate>_force` in
//! multibody tree order ([`tool::output_labels`]); for a model with a free
//! base, [`residuals`] also reports the base forces in ground at the whole-
//! body mass centre.
//!
//! - [`tool::InverseDynamics`]: the per-frame solver (allocation-free).
//! - [`tool::run`]: a whole trial, as the tool runs it.
//! - [`setup::read`]: the `InverseDynamicsTool` setup file as the tool uses it.
//! - [`msk_mechanics::loads::LoadSet`]: external loads resolved against the model.
//! - [`filter_loads`]: external-load data low-passed as the coordinates are
//!   (the `msk-filter-loads` binary).

/// The coordinates as the ID tool processes them: the shared layer of
/// [`msk_mechanics::motion`] ([`CoordinateTrajectories`](coordinates::CoordinateTrajectories)
/// with [`TargetAcceleration::Direct`](coordinates::TargetAcceleration::Direct)).
pub mod coordinates {
    pub use msk_mechanics::motion::{
        CoordinateOptions, CoordinateTrajectories, DuplicateTimes, TargetAcceleration,
    };
}
pub mod filter_loads;
pub mod residuals;
pub mod setup;
pub mod tool;

use std::path::PathBuf;

/// Why inverse dynamics could not run.
#[derive(Debug, thiserror::Error)]
pub enum IdError {
    /// A data or setup file could not be read or is malformed.
    #[error(transparent)]
    Format(Box<msk_formats::FormatError>),
    /// The model file could not be read.
    #[error(transparent)]
    Model(Box<msk_model::osim::OsimError>),
    /// An input file does not hold what inverse dynamics needs.
    #[error("{}: {message}", path.display())]
    Input {
        /// The file at fault.
        path: PathBuf,
        /// What was found and what was expected.
        message: String,
    },
    /// The coordinates could not be processed.
    #[error(transparent)]
    Motion(Box<msk_mechanics::motion::MotionError>),
    /// The external loads could not be resolved against the model.
    #[error(transparent)]
    Loads(#[from] msk_mechanics::loads::LoadError),
    /// The command line or settings are inconsistent.
    #[error("{0}")]
    Usage(String),
    /// The computation failed (non-finite results, output not writable).
    #[error("{0}")]
    Computation(String),
}

impl IdError {
    /// How the run ends ([`msk_cli`]): a failed computation or an output
    /// that could not be written is a failure, anything else bad input.
    pub fn exit(&self) -> msk_cli::Exit {
        match self {
            Self::Format(e) if matches!(**e, msk_formats::FormatError::Write { .. }) => {
                msk_cli::Exit::Failure
            }
            Self::Computation(_) => msk_cli::Exit::Failure,
            _ => msk_cli::Exit::BadInput,
        }
    }
}

impl From<msk_formats::FormatError> for IdError {
    fn from(e: msk_formats::FormatError) -> Self {
        Self::Format(Box::new(e))
    }
}

impl From<msk_mechanics::motion::MotionError> for IdError {
    fn from(e: msk_mechanics::motion::MotionError) -> Self {
        Self::Motion(Box::new(e))
    }
}

impl From<msk_model::osim::OsimError> for IdError {
    fn from(e: msk_model::osim::OsimError) -> Self {
        Self::Model(Box::new(e))
    }
}

//! Errors of stability-constrained static optimization.

/// Why SCSO could not run.
#[derive(Debug, thiserror::Error)]
pub enum ScsoError {
    /// Static optimization's own errors (problem, solver, inputs, model).
    #[error(transparent)]
    So(#[from] msk_so::SoError),
    /// External loads could not be resolved against the model.
    #[error(transparent)]
    Loads(#[from] msk_mechanics::loads::LoadError),
    /// Muscle paths could not be prepared.
    #[error(transparent)]
    Path(#[from] msk_muscle::path::PathError),
    /// Coordinate couplers not supported.
    #[error(transparent)]
    Coupling(#[from] msk_model::coupler::CouplingError),
    /// The coordinates could not be read.
    #[error(transparent)]
    Motion(#[from] msk_mechanics::motion::MotionError),
    /// A storage file could not be read or written.
    #[error(transparent)]
    Format(#[from] msk_formats::FormatError),
    /// The command line or an option file is inconsistent.
    #[error("{0}")]
    Usage(String),
    /// The model holds something SCSO does not support.
    #[error("{0}")]
    Unsupported(String),
}

impl ScsoError {
    /// How the run ends ([`msk_cli`]): a solver or write failure is a
    /// failure, anything else bad input.
    pub fn exit(&self) -> msk_cli::Exit {
        match self {
            Self::So(msk_so::SoError::Solver(_))
            | Self::Format(msk_formats::FormatError::Write { .. }) => msk_cli::Exit::Failure,
            _ => msk_cli::Exit::BadInput,
        }
    }
}

//! Errors of static optimization.

use std::path::PathBuf;

/// Why static optimization could not run.
#[derive(Debug, thiserror::Error)]
pub enum SoError {
    /// The problem declaration is inconsistent.
    #[error("problem: {0}")]
    Problem(String),
    /// A solver could not be set up or updated.
    #[error("solver: {0}")]
    Solver(String),
    /// An input file holds something static optimization cannot use.
    #[error("{path}: {message}")]
    Input {
        /// File.
        path: PathBuf,
        /// What was wrong (with line and element where known).
        message: String,
    },
    /// The model could not be read.
    #[error(transparent)]
    Osim(#[from] msk_model::osim::OsimError),
    /// An XML file could not be read.
    #[error(transparent)]
    Xml(#[from] msk_formats::xml::XmlError),
    /// A storage file could not be read or written.
    #[error(transparent)]
    Format(#[from] msk_formats::FormatError),
    /// An output would replace an input, or a prefix leaves the output
    /// folder (bad input).
    #[error(transparent)]
    Output(#[from] msk_cli::OutputClash),
    /// A frame could not be computed (non-finite generalized forces...).
    #[error("computation: {0}")]
    Computation(String),
    /// A muscle path could not be prepared.
    #[error(transparent)]
    Path(#[from] msk_muscle::path::PathError),
    /// The coordinates could not be turned into states.
    #[error(transparent)]
    Motion(#[from] msk_mechanics::motion::MotionError),
    /// External loads could not be resolved against the model.
    #[error(transparent)]
    Loads(#[from] msk_mechanics::loads::LoadError),
    /// A muscle could not be evaluated.
    #[error(transparent)]
    Muscle(#[from] msk_muscle::MuscleError),
}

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
    Xml(#[from] msk_model::xml::XmlError),
    /// A storage file could not be read or written.
    #[error(transparent)]
    Format(#[from] msk_model::formats::FormatError),
    /// A muscle could not be evaluated.
    #[error(transparent)]
    Muscle(#[from] msk_model::muscle::MuscleError),
}

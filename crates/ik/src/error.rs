//! Errors of the IK stage.

use std::path::PathBuf;

/// Why an IK run could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum IkError {
    /// A data, model or setup file could not be read or is malformed.
    #[error(transparent)]
    Format(#[from] msk_formats::FormatError),
    /// The model file could not be read.
    #[error("{path}: {message}")]
    Model {
        /// Model file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The inputs do not fit together (names, units, ranges).
    #[error("{source_name}: {message}")]
    Input {
        /// File or setting the problem comes from.
        source_name: String,
        /// What was found and what was expected.
        message: String,
    },
    /// Coupler constraints this solver cannot handle (more than one
    /// independent coordinate, a coordinate driven twice, a loop).
    #[error(transparent)]
    Coupling(#[from] msk_model::coupler::CouplingError),
    /// An output path is one of the inputs (bad input, exit 2).
    #[error(transparent)]
    Output(#[from] msk_cli::OutputClash),
    /// The computation failed (no frame could be solved, output not written).
    #[error("{0}")]
    Computation(String),
}

impl IkError {
    /// Whether the error is bad input or usage (exit code 2) rather than a
    /// computation failure or an output that could not be written (exit
    /// code 1).
    pub fn is_bad_input(&self) -> bool {
        !matches!(
            self,
            Self::Computation(_) | Self::Format(msk_formats::FormatError::Write { .. })
        )
    }

    /// An [`IkError::Input`].
    pub fn input(source_name: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Input {
            source_name: source_name.into(),
            message: message.into(),
        }
    }
}

//! Errors of the scaling stage.

use std::path::PathBuf;

/// Why a scaling run could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum ScaleError {
    /// A setup, marker or data file could not be read or is malformed.
    #[error(transparent)]
    Format(#[from] msk_formats::FormatError),
    /// A model file could not be read or written.
    #[error("{path}: {message}")]
    Model {
        /// Model file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The inputs do not fit together (names, ranges, missing settings).
    #[error("{source_name}: {message}")]
    Input {
        /// File or setting the problem comes from.
        source_name: String,
        /// What was found and what was expected.
        message: String,
    },
    /// Marker placement (IK on the static pose) failed.
    #[error("marker placement: {0}")]
    Ik(#[from] msk_ik::IkError),
    /// An output would replace one of the run's inputs (bad input).
    #[error(transparent)]
    Output(#[from] msk_cli::OutputClash),
    /// The computation failed.
    #[error("{0}")]
    Computation(String),
}

impl ScaleError {
    /// Whether the error is bad input or usage (exit code 2) rather than a
    /// computation failure or an output that could not be written (exit
    /// code 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            Self::Computation(_) | Self::Format(msk_formats::FormatError::Write { .. }) => false,
            Self::Ik(e) => e.is_bad_input(),
            _ => true,
        }
    }

    /// A [`ScaleError::Input`].
    pub fn input(source_name: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Input {
            source_name: source_name.into(),
            message: message.into(),
        }
    }
}

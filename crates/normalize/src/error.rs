//! The error type of the library.

use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong in this crate.
///
/// [`NormalizeError::is_bad_input`] separates problems with the input
/// (exit code 2 in the binary) from failures during the computation (1).
#[derive(Debug, Error)]
pub enum NormalizeError {
    /// Two sequences that must pair up element by element do not.
    #[error("{what}: lengths differ ({left} vs {right})")]
    LengthMismatch {
        /// What was being paired, e.g. "pearson: x and y".
        what: String,
        /// Length of the first sequence.
        left: usize,
        /// Length of the second sequence.
        right: usize,
    },
    /// A statistic needs more points than it was given.
    #[error("{what}: needs at least {needed} points, got {got}")]
    TooFewPoints {
        /// The statistic.
        what: String,
        /// Minimum number of points.
        needed: usize,
        /// Number of points given.
        got: usize,
    },
    /// A value outside the domain of the method (non-positive body weight,
    /// NaN, an angle outside a table, constant data for a correlation).
    #[error("{what}: {message}")]
    InvalidInput {
        /// Where the value was found.
        what: String,
        /// What was expected.
        message: String,
    },
    /// An iterative method did not reach its tolerance.
    #[error("{what}: did not converge after {iterations} iterations")]
    NoConvergence {
        /// The method.
        what: String,
        /// Iterations done.
        iterations: usize,
    },
    /// A file could not be parsed.
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number (0 when the whole file is at fault).
        line: usize,
        /// What was expected.
        message: String,
    },
    /// A `.sto`/`.mot` file could not be read or is malformed (the message
    /// of the model crate's storage reader, which names file and line).
    #[error("{0}")]
    Storage(String),
    /// A file could not be read.
    #[error("reading {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The system error.
        source: std::io::Error,
    },
    /// An error of a step named by `context` (a column, a file); the
    /// message is both, as one line.
    #[error("{context}: {error}")]
    Context {
        /// What was being done.
        context: String,
        /// The error.
        error: Box<NormalizeError>,
    },
    /// A file could not be written.
    #[error("writing {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The system error.
        source: std::io::Error,
    },
}

impl From<msk_formats::FormatError> for NormalizeError {
    /// A failed atomic write keeps its own variant (a computation-side
    /// failure); any other format error is the storage reader's message.
    fn from(e: msk_formats::FormatError) -> Self {
        match e {
            msk_formats::FormatError::Write { path, source } => {
                NormalizeError::Write { path, source }
            }
            e => NormalizeError::Storage(e.to_string()),
        }
    }
}

impl NormalizeError {
    /// True when the input (data or files) is at fault rather than the computation.
    pub fn is_bad_input(&self) -> bool {
        if let NormalizeError::Context { error, .. } = self {
            return error.is_bad_input();
        }
        !matches!(
            self,
            NormalizeError::NoConvergence { .. } | NormalizeError::Write { .. }
        )
    }

    pub(crate) fn invalid(what: impl Into<String>, message: impl Into<String>) -> Self {
        NormalizeError::InvalidInput {
            what: what.into(),
            message: message.into(),
        }
    }
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, NormalizeError>;

/// Fails unless `x` and `y` have the same length.
pub(crate) fn same_len(what: &str, x: &[f64], y: &[f64]) -> Result<()> {
    if x.len() != y.len() {
        return Err(NormalizeError::LengthMismatch {
            what: what.to_string(),
            left: x.len(),
            right: y.len(),
        });
    }
    Ok(())
}

/// Fails unless `n >= needed`.
pub(crate) fn at_least(what: &str, n: usize, needed: usize) -> Result<()> {
    if n < needed {
        return Err(NormalizeError::TooFewPoints {
            what: what.to_string(),
            needed,
            got: n,
        });
    }
    Ok(())
}

/// Fails when any value is not finite.
pub(crate) fn finite(what: &str, v: &[f64]) -> Result<()> {
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(NormalizeError::invalid(
            what,
            format!("value {} at index {i} is not a finite number", v[i]),
        ));
    }
    Ok(())
}

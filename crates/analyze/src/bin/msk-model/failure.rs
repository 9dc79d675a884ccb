//! The two ways a run fails ([`msk_cli`]): bad input (exit 2) or a
//! computation or write that could not be completed (exit 1).

use std::process::ExitCode;

/// A failed run with its exit code class.
pub enum Failure {
    /// Bad input or usage: exit code 2.
    Input(anyhow::Error),
    /// Failure during computation: exit code 1.
    Compute(anyhow::Error),
}

impl Failure {
    /// A computation failure.
    pub fn compute(error: anyhow::Error) -> Self {
        Self::Compute(error)
    }

    /// Print `msk-model: error: ...` with its context chain and return the
    /// exit code ([`msk_cli`]).
    pub fn report(self) -> ExitCode {
        let (exit, error) = match self {
            Self::Input(e) => (msk_cli::Exit::BadInput, e),
            Self::Compute(e) => (msk_cli::Exit::Failure, e),
        };
        msk_cli::fail("msk-model", exit, &format!("{error:#}"))
    }
}

/// Attach context to a library error and classify it as bad input.
pub trait InputContext<T> {
    /// Bad input, with what was being done.
    fn input(self, doing: &str) -> Result<T, Failure>;
    /// A computation failure, with what was being done.
    fn compute(self, doing: &str) -> Result<T, Failure>;
}

impl<T, E> InputContext<T> for Result<T, E>
where
    E: std::error::Error + Send + Sync + 'static,
{
    fn input(self, doing: &str) -> Result<T, Failure> {
        self.map_err(|e| Failure::Input(anyhow::Error::new(e).context(doing.to_string())))
    }

    fn compute(self, doing: &str) -> Result<T, Failure> {
        self.map_err(|e| Failure::Compute(anyhow::Error::new(e).context(doing.to_string())))
    }
}

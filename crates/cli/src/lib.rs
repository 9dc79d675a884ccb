//! # msk-cli: the exit policy every msk binary follows
//!
//! | code | meaning |
//! |------|---------|
//! | 0 | success |
//! | 1 | the run failed: a computation did not complete, frames were infeasible (without `--allow-infeasible`), or an output could not be written |
//! | 2 | bad input or usage: a file is missing or malformed, an option is wrong; nothing is written |
//!
//! An output that cannot be written is a failure of the run (1), whatever
//! the binary: the inputs were fine, and writes are atomic, so no partial
//! file is left. Infeasible frames are reported by `msk-so` and `msk-scso`
//! with the same wording ([`infeasible`]) and code 1; their least-violating
//! results are written first, so a caller that accepts them passes
//! `--allow-infeasible` (exit 0).
//!
//! Errors go to stderr as `<program>: error: <message>`, where the message
//! names the file, the line or element, and what was expected.
//! [`broken_pipe`] lets a binary that prints to stdout exit quietly (0)
//! when the reader goes away (`| head`).

use std::fmt::Display;
use std::process::ExitCode;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// Exit code 0.
    Success,
    /// Exit code 1: a computation failed, frames were infeasible, or an
    /// output could not be written.
    Failure,
    /// Exit code 2: bad input or usage.
    BadInput,
}

impl Exit {
    /// The process exit code.
    pub const fn code(self) -> u8 {
        match self {
            Self::Success => 0,
            Self::Failure => 1,
            Self::BadInput => 2,
        }
    }

    /// [`Exit::BadInput`] when `bad_input`, else [`Exit::Failure`].
    pub const fn input_or_failure(bad_input: bool) -> Self {
        if bad_input {
            Self::BadInput
        } else {
            Self::Failure
        }
    }
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> Self {
        ExitCode::from(e.code())
    }
}

/// Print `<program>: error: <error>` on stderr and return `exit`'s code.
pub fn fail(program: &str, exit: Exit, error: &dyn Display) -> ExitCode {
    eprintln!("{program}: error: {error}");
    exit.into()
}

/// The message for `n` infeasible frames (results written), shared by
/// `msk-so` and `msk-scso`.
pub fn infeasible_message(program: &str, n: usize) -> String {
    format!(
        "{program}: {n} frame(s) infeasible; least-violating results written; pass --allow-infeasible to accept them"
    )
}

/// Report `n` infeasible frames and return [`Exit::Failure`]'s code.
pub fn infeasible(program: &str, n: usize) -> ExitCode {
    eprintln!("{}", infeasible_message(program, n));
    Exit::Failure.into()
}

/// Whether an I/O error means the reader of stdout went away (exit 0
/// quietly rather than report it).
pub fn broken_pipe(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::BrokenPipe
}

/// Write `text` to stdout; a reader that went away (`| head`) is not an
/// error.
pub fn print(text: &str) -> std::io::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if broken_pipe(&e) => Ok(()),
        r => r,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_the_documented_ones() {
        assert_eq!(Exit::Success.code(), 0);
        assert_eq!(Exit::Failure.code(), 1);
        assert_eq!(Exit::BadInput.code(), 2);
        assert_eq!(Exit::input_or_failure(true), Exit::BadInput);
        assert_eq!(Exit::input_or_failure(false), Exit::Failure);
    }

    #[test]
    fn infeasible_wording_names_the_program_and_the_count() {
        let m = infeasible_message("msk-so", 3);
        assert!(m.starts_with("msk-so: 3 frame(s) infeasible;"), "{m}");
        assert!(m.contains("--allow-infeasible"), "{m}");
    }
}

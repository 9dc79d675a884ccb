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
//!
//! Outputs never replace inputs: every binary passes its run's inputs and
//! outputs to [`check_outputs`] before computing, which refuses (exit 2) an
//! output that is the same file as an input, and [`check_prefix`] refuses a
//! file-name prefix that would leave the output folder.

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

/// An output path that would destroy one of the run's inputs, or a prefix
/// that would leave the output folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputClash(String);

impl std::fmt::Display for OutputClash {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for OutputClash {}

/// Whether `a` and `b` name the same existing file (device and inode on
/// Unix, canonical paths elsewhere). A path that does not exist is no
/// file, so it is never an input.
fn same_file(a: &std::path::Path, b: &std::path::Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Refuse, before anything is computed, an output that is one of the run's
/// inputs (`--out in.trc` with `--markers in.trc`), or two outputs that are
/// the same file. Each entry is the option (or setup element) that named
/// the path, and the path.
pub fn check_outputs(
    inputs: &[(&str, &std::path::Path)],
    outputs: &[(&str, &std::path::Path)],
) -> Result<(), OutputClash> {
    for &(out_flag, out) in outputs {
        for &(in_flag, input) in inputs {
            if same_file(out, input) {
                return Err(OutputClash(format!(
                    "{out_flag} {} is also the input {in_flag}; writing it would destroy that input; choose another output path",
                    out.display()
                )));
            }
        }
    }
    for (i, &(a_flag, a)) in outputs.iter().enumerate() {
        for &(b_flag, b) in &outputs[i + 1..] {
            if a == b || same_file(a, b) {
                return Err(OutputClash(format!(
                    "{a_flag} {} and {b_flag} {} are the same file; choose different output paths",
                    a.display(),
                    b.display()
                )));
            }
        }
    }
    Ok(())
}

/// Refuse a file-name prefix that is not a plain name (a path separator,
/// `..`, or empty), so every output stays inside its output folder.
pub fn check_prefix(flag: &str, prefix: &str) -> Result<(), OutputClash> {
    let plain = !prefix.is_empty()
        && prefix != "."
        && prefix != ".."
        && !prefix.contains('/')
        && !prefix.contains(std::path::MAIN_SEPARATOR);
    if plain {
        Ok(())
    } else {
        Err(OutputClash(format!(
            "{flag} {prefix:?}: expected a file-name prefix without path separators or `..` (outputs stay in the output folder)"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_that_is_an_input_is_refused() {
        let dir = std::env::temp_dir().join(format!("msk-cli-clash-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let input = dir.join("in.trc");
        std::fs::write(&input, "x").unwrap();
        let other = dir.join("sub/../in.trc");
        let fresh = dir.join("out.mot");
        let e = check_outputs(&[("--markers", &input)], &[("--out", &other)]).unwrap_err();
        let m = e.to_string();
        assert!(m.starts_with("--out "), "{m}");
        assert!(m.contains("is also the input --markers"), "{m}");
        assert!(check_outputs(&[("--markers", &input)], &[("--out", &fresh)]).is_ok());
        let e = check_outputs(&[], &[("--out", &fresh), ("--residuals", &fresh)]).unwrap_err();
        assert!(e.to_string().contains("are the same file"), "{e}");
        #[cfg(unix)]
        {
            let link = dir.join("link.trc");
            let _ = std::fs::remove_file(&link);
            std::os::unix::fs::symlink(&input, &link).unwrap();
            assert!(check_outputs(&[("--markers", &input)], &[("--out", &link)]).is_err());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn prefixes_stay_in_the_folder() {
        assert!(check_prefix("--prefix", "trial").is_ok());
        assert!(check_prefix("--prefix", "a.b").is_ok());
        for bad in ["../x", "a/b", "..", ".", ""] {
            let e = check_prefix("--prefix", bad).unwrap_err();
            assert!(e.to_string().starts_with("--prefix"), "{e}");
        }
    }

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

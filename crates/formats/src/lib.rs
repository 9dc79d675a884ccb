//! # msk-formats: the files OpenSim tools exchange
//!
//! Parsers and writers with no knowledge of models: a model file is only
//! an XML tree here, and tables are named columns over time.
//!
//! - [`xml`]: XML text to a positioned element tree (and back).
//! - [`storage`]: `.sto` / `.mot` time tables (every header variant OpenSim reads).
//! - [`trc`]: `.trc` marker trajectories.
//! - [`external_loads`]: ExternalLoads XML and its column matching.
//! - [`setup`]: tool setup XML (IK, ID, Analyze, Scale) with `file=` includes.
//! - [`atomic`]: write-to-temporary-then-rename, shared by every writer.
//! - [`compare`]: OpenSim's column-RMS comparison of two tables.
//!
//! Every parser has a text entry point (`parse_*(text, path)`) beside its
//! file reader, so that fuzzing and in-memory tests need no files; `path`
//! is only used in error messages and to resolve relative names.

use std::path::PathBuf;

pub mod atomic;
pub mod compare;
mod decimal;
pub mod external_loads;
pub mod setup;
pub mod storage;
mod table;
pub mod trc;
pub mod xml;

pub use external_loads::{read_external_loads, write_external_loads, ExternalForce, ExternalLoads};
pub use setup::SetupFile;
pub use storage::{parse_storage, read_storage, write_storage, Precision, Table, WriteOptions};
pub use trc::{parse_trc, read_trc, write_trc, LengthUnit, MarkerTable};

/// Print a reader's warnings on stderr, one line each, as
/// `<program>: warning: <message>` (the program is the running binary's
/// file name). The file readers (`read_storage`, `read_trc`) call this, so
/// every binary reports a file that disagrees with its own header without
/// each caller passing warnings along; the `*_with_warnings` entry points
/// return them instead.
pub fn report_warnings(warnings: &[String]) {
    if warnings.is_empty() {
        return;
    }
    let program = std::env::args_os()
        .next()
        .map(PathBuf::from)
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "msk".into());
    for w in warnings {
        eprintln!("{program}: warning: {w}");
    }
}

/// Something wrong with a data or setup file, or with a table built in memory.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// File that failed.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The file could not be written (nothing is left at `path`).
    #[error("{path}: cannot write: {source}")]
    Write {
        /// Target file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A line of a text file does not hold what was expected.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// File (or the name given to a text entry point).
        path: PathBuf,
        /// 1-based line of the problem.
        line: usize,
        /// What was found and what was expected.
        message: String,
    },
    /// An XML file (ExternalLoads, setup) is malformed or an element is wrong.
    #[error(transparent)]
    Xml(#[from] crate::xml::XmlError),
    /// An in-memory table is inconsistent or its data fail a check.
    #[error("table {table:?}: {message}")]
    Table {
        /// Name of the table.
        table: String,
        /// What is wrong.
        message: String,
    },
}

impl FormatError {
    /// A [`FormatError::Parse`] for `path:line`.
    pub fn parse(path: &std::path::Path, line: usize, message: impl Into<String>) -> Self {
        Self::Parse {
            path: path.to_path_buf(),
            line,
            message: message.into(),
        }
    }
}

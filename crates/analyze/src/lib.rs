//! OpenSim's AnalyzeTool and the analyses it runs on a coordinates (or
//! states) motion: PointKinematics, BodyKinematics and MuscleAnalysis.
//!
//! - [`kinematics`]: PointKinematics and BodyKinematics tables.
//! - [`muscles`]: MuscleAnalysis tables (lengths, fibre kinematics, forces,
//!   powers, moment arms and moments).
//! - [`posture`]: static trunk-flexion postures split between pelvis and
//!   lumbar levels by a lumbopelvic ratio (thesis study 3).
//! - [`tool`]: an AnalyzeTool setup run as OpenSim runs it: the motion
//!   read and optionally low-passed once, every analysis that is `on`
//!   recording the frames its `step_interval` selects between the tool's
//!   `initial_time` and `final_time`, outputs named
//!   `<tool>_<analysis>_<suffix>.sto`.
//!
//! Reads a [`Model`](msk_model::Model) and a [`StatesMotion`](msk_mechanics::motion::StatesMotion);
//! returns tables and writes nothing except through [`write_outputs`],
//! which writes every table atomically into a folder it creates.

pub mod kinematics;
pub mod muscles;
pub mod posture;
pub mod tool;

use std::path::{Path, PathBuf};

use msk_formats::{write_storage, FormatError, Precision, Table, WriteOptions};

/// Why an analysis could not run.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The setup or the arguments ask for something the model or the
    /// files do not have.
    #[error("{0}")]
    Input(String),
    /// A file could not be read or written.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// The motion could not be built.
    #[error(transparent)]
    Motion(#[from] msk_mechanics::motion::MotionError),
    /// The model could not be read.
    #[error(transparent)]
    Model(#[from] msk_model::osim::OsimError),
    /// The muscle paths could not be prepared.
    #[error(transparent)]
    Path(#[from] msk_muscle::path::PathError),
    /// The coupler constraints are not supported.
    #[error(transparent)]
    Coupling(#[from] msk_model::coupler::CouplingError),
    /// An output could not be written.
    #[error("writing the results: {0}")]
    Write(#[source] FormatError),
    /// A muscle computation failed.
    #[error(transparent)]
    Muscle(#[from] msk_muscle::MuscleError),
    /// A results folder could not be created.
    #[error("{path}: cannot create the results folder: {source}")]
    CreateDir {
        /// The folder.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

impl AnalysisError {
    /// Whether the failure is bad input (exit 2) rather than a failure
    /// while computing (exit 1).
    pub fn is_input(&self) -> bool {
        !matches!(self, Self::Write(_) | Self::Muscle(_))
    }
}

/// One table an analysis writes, with the part of its file name after
/// `<tool>_<analysis>_`.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// File name suffix without extension, e.g. `hand_pos`, `FiberLength`.
    pub suffix: String,
    /// The table.
    pub table: Table,
}

impl Output {
    /// An output.
    pub fn new(suffix: impl Into<String>, table: Table) -> Self {
        Self {
            suffix: suffix.into(),
            table,
        }
    }

    /// `<prefix>_<analysis>_<suffix>.sto`, OpenSim's name for it.
    pub fn file_name(&self, prefix: &str, analysis: &str) -> String {
        format!("{prefix}_{analysis}_{}.sto", self.suffix)
    }
}

/// Write `files` (name, table) into `dir`, creating it (and its parents)
/// first, as OpenSim creates `results_directory`. The files are written as
/// one set ([`msk_formats::atomic::FileSet`]: all or none); `precision` is the number of decimals (`output_precision`).
///
/// `manifest`, when given, is the set's manifest: its file name and the
/// run's inputs and settings ([`msk_formats::atomic::FileSet::manifest`]).
pub fn write_outputs(
    dir: &Path,
    files: &[(String, &Table)],
    precision: usize,
    manifest: Option<(&str, Vec<(String, String)>)>,
) -> Result<Vec<PathBuf>, AnalysisError> {
    std::fs::create_dir_all(dir).map_err(|source| AnalysisError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    let options = WriteOptions {
        precision: Precision::Fixed(precision),
    };
    // One set: a failed write leaves the folder's earlier files as they were.
    let mut set = msk_formats::atomic::FileSet::new(dir).map_err(AnalysisError::Write)?;
    for (name, table) in files {
        write_storage(&set.stage(name), table, &options).map_err(AnalysisError::Write)?;
    }
    if let Some((name, entries)) = manifest {
        set.manifest(name, entries);
    }
    set.commit().map_err(AnalysisError::Write)
}

//! The three result files, named and laid out as OpenSim writes the first
//! two: `<prefix>_StaticOptimization_activation.sto` (one column per
//! actuator, force-set order), `<prefix>_StaticOptimization_force.sto`
//! (OpenSim's ForceReporter table "ModelForces": the actuators' forces and
//! the other forces' record values, [`crate::records`]) and our
//! `<prefix>_StaticOptimization_diagnostics.sto` (status, iterations,
//! equality residual, and the unbalanced generalized force per coordinate).
//!
//! Every file's header carries the run's settings ([`RunSettings`]) as
//! `msk_*` keys, which msk-jra compares with its own: `msk_coordinates_file`,
//! `msk_lowpass_hz` (-1: none), `msk_time_range` (first and last row
//! written), `msk_external_loads_file` (empty: none), `msk_model_file`,
//! paths absolute. OpenSim's readers ignore header keys they do not know.

use std::path::{Path, PathBuf};

use msk_formats::atomic::FileSet;
use msk_formats::{write_storage, Precision, Table, WriteOptions};

use crate::error::SoError;
use crate::frame::FrameOutcome;

/// Result tables accumulated frame by frame.
#[derive(Debug, Clone)]
pub struct SoTables {
    /// Activations (one column per actuator).
    pub activation: Table,
    /// The force file: actuator forces `a * F_opt` and the other forces'
    /// record values, OpenSim's columns.
    pub force: Table,
    /// Per-frame diagnostics.
    pub diagnostics: Table,
    row: Vec<f64>,
}

const DESCRIPTION: &str = "This file contains static optimization results.";

/// `ForceReporter::constructDescription`, line by line.
const FORCE_DESCRIPTION: [&str; 8] = [
    "",
    "This file contains the forces exerted on a model during a simulation.",
    "",
    "A force is a generalized force, meaning that it can be either a force (N) or a torque (Nm).",
    "",
    "Units are S.I. units (second, meters, Newtons, ...)",
    "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).",
    "",
];

/// The settings of a run that a downstream stage must share (msk-jra
/// checks its own against them), recorded in every output header.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// The model file.
    pub model_file: PathBuf,
    /// The coordinates file.
    pub coordinates_file: PathBuf,
    /// Low-pass cutoff of the coordinates (Hz), `None` when unfiltered.
    pub lowpass_hz: Option<f64>,
    /// The ExternalLoads file, if any.
    pub external_loads_file: Option<PathBuf>,
}

impl RunSettings {
    /// The header entries for rows from `first` to `last` (paths made
    /// absolute against the working directory, not canonicalized).
    pub fn header(&self, time_range: Option<[f64; 2]>) -> Vec<(String, String)> {
        let absolute = |p: &Path| {
            std::path::absolute(p)
                .unwrap_or_else(|_| p.to_path_buf())
                .display()
                .to_string()
        };
        let range = time_range.map_or(String::new(), |[a, b]| format!("{a} {b}"));
        vec![
            (
                "msk_coordinates_file".into(),
                absolute(&self.coordinates_file),
            ),
            (
                "msk_lowpass_hz".into(),
                self.lowpass_hz.map_or("-1".into(), |f| f.to_string()),
            ),
            ("msk_time_range".into(), range),
            (
                "msk_external_loads_file".into(),
                self.external_loads_file
                    .as_deref()
                    .map_or(String::new(), absolute),
            ),
            ("msk_model_file".into(), absolute(&self.model_file)),
        ]
    }

    /// Record these settings in `table`'s header for the rows it holds
    /// (replacing earlier `msk_*` entries).
    pub fn record_in(&self, table: &mut Table) {
        let range = table
            .time
            .first()
            .zip(table.time.last())
            .map(|(&a, &b)| [a, b]);
        table.metadata.retain(|(k, _)| !k.starts_with("msk_"));
        table.metadata.extend(self.header(range));
    }
}

/// The manifest of a set written with `prefix` (`<prefix>_manifest.txt`).
pub fn manifest_name(prefix: &str) -> String {
    format!("{prefix}_manifest.txt")
}

impl SoTables {
    /// Empty tables for these actuators and coordinate rows; the force file
    /// holds the actuators' forces only.
    pub fn new<S: AsRef<str>>(actuators: &[S], coordinates: &[S]) -> Self {
        Self::with_force_columns(actuators, actuators, coordinates)
    }

    /// Empty tables whose force file has the columns `force_columns`
    /// (OpenSim's, [`crate::records::ForceRecords::labels`]).
    pub fn with_force_columns<S: AsRef<str>, T: AsRef<str>>(
        actuators: &[S],
        force_columns: &[T],
        coordinates: &[S],
    ) -> Self {
        let names: Vec<String> = actuators.iter().map(|s| s.as_ref().to_string()).collect();
        let mut activation = Table::new("Static Optimization", names);
        activation.description = vec![DESCRIPTION.into(), String::new()];
        let mut force = Table::new(
            "ModelForces",
            force_columns
                .iter()
                .map(|s| s.as_ref().to_string())
                .collect(),
        );
        force.description = FORCE_DESCRIPTION.iter().map(|s| s.to_string()).collect();
        let mut labels: Vec<String> = ["status", "iterations", "residual_relative", "residual_max"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        labels.extend(
            coordinates
                .iter()
                .map(|c| format!("unbalanced_{}", c.as_ref())),
        );
        let mut diagnostics = Table::new("Static Optimization diagnostics", labels);
        diagnostics.description = vec![
            "status: 0 solved, 1 infeasible (least-violating solution), 2 solver failure.".into(),
            "unbalanced_<coordinate>: generalized force the actuators could not supply (b - A x)."
                .into(),
            String::new(),
        ];
        Self {
            activation,
            force,
            diagnostics,
            row: Vec::new(),
        }
    }

    /// Record `settings` in every table's header (call once the rows are in).
    pub fn record_settings(&mut self, settings: &RunSettings) {
        for t in [&mut self.activation, &mut self.force, &mut self.diagnostics] {
            settings.record_in(t);
        }
    }

    /// Append one frame: activations, the force file's row (as wide as its
    /// columns), and the outcome.
    pub fn push(
        &mut self,
        time: f64,
        activations: &[f64],
        forces: &[f64],
        outcome: &FrameOutcome,
    ) -> Result<(), SoError> {
        self.activation.push_row(time, activations)?;
        self.force.push_row(time, forces)?;
        self.row.clear();
        let worst = outcome.violation.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        self.row.extend([
            outcome.status.code(),
            outcome.iterations as f64,
            outcome.residual,
            worst,
        ]);
        self.row.extend_from_slice(&outcome.violation);
        self.diagnostics.push_row(time, &self.row)?;
        Ok(())
    }

    /// Write the three files into `dir` as one set (all or none, see
    /// [`FileSet`]); returns their paths in the order activation, force,
    /// diagnostics.
    pub fn write(
        &self,
        dir: &Path,
        prefix: &str,
        precision: usize,
    ) -> Result<[PathBuf; 3], SoError> {
        let mut set = FileSet::new(dir)?;
        let paths = self.write_staged(&mut set, prefix, precision)?;
        set.manifest(&manifest_name(prefix), self.manifest_entries());
        set.commit()?;
        Ok(paths)
    }

    /// The run's inputs and settings as recorded in the files' headers
    /// (`msk_*` entries, without the prefix), for the set's manifest.
    pub fn manifest_entries(&self) -> Vec<(String, String)> {
        self.activation
            .metadata
            .iter()
            .filter_map(|(k, v)| k.strip_prefix("msk_").map(|k| (k.to_string(), v.clone())))
            .collect()
    }

    /// Stage the three files in `set`; returns their final paths in the
    /// order activation, force, diagnostics.
    pub fn write_staged(
        &self,
        set: &mut FileSet,
        prefix: &str,
        precision: usize,
    ) -> Result<[PathBuf; 3], SoError> {
        let opts = WriteOptions {
            precision: Precision::Fixed(precision),
        };
        let names = ["activation", "force", "diagnostics"]
            .map(|s| format!("{prefix}_StaticOptimization_{s}.sto"));
        write_storage(&set.stage(&names[0]), &self.activation, &opts)?;
        write_storage(&set.stage(&names[1]), &self.force, &opts)?;
        write_storage(&set.stage(&names[2]), &self.diagnostics, &opts)?;
        Ok(names.map(|n| set.target(&n)))
    }
}

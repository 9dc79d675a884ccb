//! The three result files, named and laid out as OpenSim writes the first
//! two: `<prefix>_StaticOptimization_activation.sto`,
//! `<prefix>_StaticOptimization_force.sto` (actuator columns in force-set
//! order) and our `<prefix>_StaticOptimization_diagnostics.sto` (status,
//! iterations, equality residual, and the unbalanced generalized force per
//! coordinate).

use std::path::{Path, PathBuf};

use msk_model::formats::{write_storage, Precision, Table, WriteOptions};

use crate::error::SoError;
use crate::frame::FrameOutcome;

/// Result tables accumulated frame by frame.
#[derive(Debug, Clone)]
pub struct SoTables {
    /// Activations (one column per actuator).
    pub activation: Table,
    /// Actuator forces `a * F_opt`.
    pub force: Table,
    /// Per-frame diagnostics.
    pub diagnostics: Table,
    row: Vec<f64>,
}

const DESCRIPTION: &str = "This file contains static optimization results.";

impl SoTables {
    /// Empty tables for these actuators and coordinate rows.
    pub fn new<S: AsRef<str>>(actuators: &[S], coordinates: &[S]) -> Self {
        let names: Vec<String> = actuators.iter().map(|s| s.as_ref().to_string()).collect();
        let mut activation = Table::new("Static Optimization", names.clone());
        activation.description = vec![DESCRIPTION.into(), String::new()];
        let mut force = Table::new("Static Optimization", names);
        force.description = vec![DESCRIPTION.into(), String::new()];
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

    /// Append one frame: activations, the matching forces, and the outcome.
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

    /// Write the three files into `dir` (atomically each); returns their
    /// paths in the order activation, force, diagnostics.
    pub fn write(
        &self,
        dir: &Path,
        prefix: &str,
        precision: usize,
    ) -> Result<[PathBuf; 3], SoError> {
        let opts = WriteOptions {
            precision: Precision::Fixed(precision),
        };
        let paths = ["activation", "force", "diagnostics"]
            .map(|s| dir.join(format!("{prefix}_StaticOptimization_{s}.sto")));
        write_storage(&paths[0], &self.activation, &opts)?;
        write_storage(&paths[1], &self.force, &opts)?;
        write_storage(&paths[2], &self.diagnostics, &opts)?;
        Ok(paths)
    }
}

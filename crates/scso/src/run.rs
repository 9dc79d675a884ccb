//! Whole trials: every frame through a [`Workspace`], into msk-so's result
//! tables (for the SCSO solution; its force file has msk-so's, OpenSim's,
//! columns) and the stability table, each header recording the run's
//! settings ([`ScsoResult::record_settings`]).

use msk_formats::atomic::FileSet;
use msk_formats::{write_storage, Precision, Table, WriteOptions};
use msk_so::{FrameStatus, Frames, RunSettings, SoTables, FRAMES_PER_CHUNK};
use std::path::{Path, PathBuf};

use crate::error::ScsoError;
use crate::evaluate::{ScsoStatus, Workspace, ROW_TOLERANCE};
use crate::system::ScsoSystem;

/// An infeasible frame: time, status and the rows short of their level
/// with their deficits (N m).
pub type InfeasibleFrame = (f64, ScsoStatus, Vec<(String, f64)>);

/// The result of a trial.
#[derive(Debug, Clone)]
pub struct ScsoResult {
    /// SCSO activations, forces and diagnostics (msk-so's layout).
    pub scso: SoTables,
    /// SO activations of the same frames.
    pub so_activation: Table,
    /// Stability margins: status, then per row `<row>_SCSO`, `<row>_SO`,
    /// `<row>_EW`, `<row>_deficit`.
    pub stability: Table,
    /// Frames whose SCSO solution is not [`ScsoStatus::Solved`]:
    /// `(time, status, [(row, deficit)])`.
    pub infeasible: Vec<InfeasibleFrame>,
    /// Frames whose SO solution violates a stability row.
    pub so_violating_frames: usize,
    /// Status of each frame's SO solution.
    pub so_status: Vec<FrameStatus>,
}

/// Run every frame of `frames`.
pub fn run_trial(
    system: &ScsoSystem<'_>,
    ws: &mut Workspace,
    frames: &Frames,
) -> Result<ScsoResult, ScsoError> {
    let model = system.model();
    let names: Vec<&str> = system
        .so
        .actuators
        .iter()
        .map(|a| a.name.as_str())
        .collect();
    let coords: Vec<&str> = system
        .so
        .structure
        .rows
        .iter()
        .map(|&k| model.coordinates[k].name.as_str())
        .collect();
    let mut scso = SoTables::with_force_columns(&names, &system.so.records.labels, &coords);
    let mut so_activation = Table::new(
        "Static Optimization",
        names.iter().map(|s| s.to_string()).collect(),
    );
    let mut labels = vec!["status".to_string(), "SO_status".to_string()];
    for r in &system.spec.rows {
        for s in ["SCSO", "SO", "EW", "deficit"] {
            labels.push(format!("{}_{s}", r.name));
        }
    }
    let mut stability = Table::new("SCSO stability", labels);
    stability.description = vec![
        "Stability margin S = sum GS F - EW (N m) per joint axis, for the SCSO and the SO solution;"
            .into(),
        "EW: external work; deficit: level - S of the SCSO solution when positive.".into(),
        "status: 0 solved, 1 stability infeasible (least-violating), 2 equilibrium infeasible, 3 failed."
            .into(),
        "SO_status: msk-so's (0 solved, 1 infeasible: least-violating, 2 failed).".into(),
        String::new(),
    ];
    let mut force = vec![0.0; names.len()];
    let mut force_row = vec![0.0; system.so.records.len()];
    let mut row = Vec::with_capacity(2 + 4 * system.spec.rows.len());
    let mut so_status = Vec::with_capacity(frames.len());
    let mut infeasible = Vec::new();
    let mut so_violating_frames = 0;
    for f in 0..frames.len() {
        let t = frames.time[f];
        if f % FRAMES_PER_CHUNK == 0 {
            // SO's frames as ModelSo::run solves them (each chunk's first
            // frame cold, the others warm-started from the one before):
            // the reference and SO's own output are the same solves.
            ws.reset();
        }
        let (q, qd, qdd) = frames.state(f);
        ws.fill(system, t, q, qd, qdd)?;
        ws.solve(system)?;
        for ((fo, a), f_opt) in force
            .iter_mut()
            .zip(&ws.scso_activation)
            .zip(ws.optimal_force())
        {
            *fo = a * f_opt;
        }
        ws.record_row(system, t, &force, &mut force_row);
        scso.push(t, &ws.scso_activation, &force_row, &ws.scso)?;
        so_activation.push_row(t, ws.so_activation())?;
        row.clear();
        row.push(ws.status.code());
        row.push(ws.so.status.code());
        so_status.push(ws.so.status);
        let mut so_violates = false;
        for (k, r) in system.spec.rows.iter().enumerate() {
            row.extend([ws.scso_margin[k], ws.so_margin[k], ws.ew[k], ws.deficit[k]]);
            so_violates |= ws.so_margin[k] < r.level - ROW_TOLERANCE * (1.0 + ws.ew[k].abs());
        }
        so_violating_frames += usize::from(so_violates);
        stability.push_row(t, &row)?;
        if ws.status != ScsoStatus::Solved {
            let rows = system
                .spec
                .rows
                .iter()
                .zip(ws.deficit.iter().zip(&ws.ew))
                .filter(|(_, (&d, ew))| d > 1e-6 * (1.0 + ew.abs()))
                .map(|(r, (&d, _))| (r.name.clone(), d))
                .collect();
            infeasible.push((t, ws.status, rows));
        }
    }
    Ok(ScsoResult {
        scso,
        so_activation,
        stability,
        infeasible,
        so_violating_frames,
        so_status,
    })
}

impl ScsoResult {
    /// Record the run's settings in every table's header (msk-so's
    /// `msk_*` keys).
    pub fn record_settings(&mut self, settings: &RunSettings) {
        self.scso.record_settings(settings);
        settings.record_in(&mut self.stability);
        settings.record_in(&mut self.so_activation);
    }

    /// Write msk-so's three files for the SCSO solution,
    /// `<prefix>_SCSO_stability.sto` and `<prefix>_SO_activation.sto` as
    /// one set (all or none); returns every path written.
    pub fn write(
        &self,
        dir: &Path,
        prefix: &str,
        precision: usize,
    ) -> Result<Vec<PathBuf>, ScsoError> {
        let mut set = FileSet::new(dir)?;
        self.scso.write_staged(&mut set, prefix, precision)?;
        let opts = WriteOptions {
            precision: Precision::Fixed(precision),
        };
        write_storage(
            &set.stage(&format!("{prefix}_SCSO_stability.sto")),
            &self.stability,
            &opts,
        )?;
        write_storage(
            &set.stage(&format!("{prefix}_SO_activation.sto")),
            &self.so_activation,
            &opts,
        )?;
        set.manifest(
            &msk_so::output::manifest_name(prefix),
            self.scso.manifest_entries(),
        );
        Ok(set.commit()?)
    }
}

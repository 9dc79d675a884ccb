//! Whole trials: every frame through a [`Workspace`], into msk-so's result
//! tables (for the SCSO solution) and the stability table.

use msk_model::formats::{write_storage, Precision, Table, WriteOptions};
use msk_model::model::Model;
use msk_model::motion::Motion;
use msk_so::SoTables;
use std::path::{Path, PathBuf};

use crate::error::ScsoError;
use crate::evaluate::{ScsoStatus, Workspace};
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
}

/// Run every frame of `motion` (with `static_frames`, each row is a static
/// posture: speeds and accelerations zero).
pub fn run_trial(
    system: &ScsoSystem,
    ws: &mut Workspace<'_>,
    model: &Model,
    motion: &Motion,
    static_frames: bool,
) -> Result<ScsoResult, ScsoError> {
    let names: Vec<&str> = system.actuators.iter().map(|a| a.name.as_str()).collect();
    let coords: Vec<&str> = system
        .structure
        .rows
        .iter()
        .map(|&k| model.coordinates[k].name.as_str())
        .collect();
    let mut scso = SoTables::new(&names, &coords);
    let mut so_activation = Table::new(
        "Static Optimization",
        names.iter().map(|s| s.to_string()).collect(),
    );
    let mut labels = vec!["status".to_string()];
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
        String::new(),
    ];
    let n = motion.n;
    let zeros = vec![0.0; n];
    let mut force = vec![0.0; names.len()];
    let mut row = Vec::with_capacity(1 + 4 * system.spec.rows.len());
    let mut infeasible = Vec::new();
    let mut so_violating_frames = 0;
    for f in 0..motion.len() {
        let t = motion.time[f];
        let (qd, qdd) = if static_frames {
            (&zeros[..], &zeros[..])
        } else {
            (motion.qdot(f), motion.qddot(f))
        };
        ws.fill(system, t, motion.q(f), qd, qdd)?;
        ws.solve(system)?;
        for (i, fo) in force.iter_mut().enumerate() {
            *fo = ws.scso_activation[i] * ws.optimal_force[i];
        }
        scso.push(t, &ws.scso_activation, &force, &ws.scso)?;
        so_activation.push_row(t, ws.so_activation())?;
        row.clear();
        row.push(ws.status.code());
        let mut so_violates = false;
        for (k, r) in system.spec.rows.iter().enumerate() {
            row.extend([ws.scso_margin[k], ws.so_margin[k], ws.ew[k], ws.deficit[k]]);
            so_violates |= ws.so_margin[k] < r.level - 1e-9 * (1.0 + ws.ew[k].abs());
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
    })
}

impl ScsoResult {
    /// Write msk-so's three files for the SCSO solution and
    /// `<prefix>_SCSO_stability.sto`; returns every path written.
    pub fn write(&self, dir: &Path, prefix: &str) -> Result<Vec<PathBuf>, ScsoError> {
        let mut paths = self.scso.write(dir, prefix, 8)?.to_vec();
        let p = dir.join(format!("{prefix}_SCSO_stability.sto"));
        let opts = WriteOptions {
            precision: Precision::Fixed(8),
        };
        write_storage(&p, &self.stability, &opts)?;
        paths.push(p);
        let p = dir.join(format!("{prefix}_SO_activation.sto"));
        write_storage(&p, &self.so_activation, &opts)?;
        paths.push(p);
        Ok(paths)
    }
}

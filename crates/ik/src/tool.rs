//! The IK tool loop: frame selection, warm starts, restarts, reports.
//!
//! Frames are the marker file's rows from the row nearest the start of the
//! time range (clipped to the data) to the row nearest its end, as
//! `InverseKinematicsTool::run` picks them. The first frame starts from the
//! model's default pose (with a few perturbed restarts if it does not
//! converge); every later frame starts from the previous solution.

use nalgebra::Vector3;

use msk_formats::trc::MarkerTable;
use msk_formats::Table;
use msk_model::model::{Model, MotionType};

use crate::error::IkError;
use crate::solver::{FrameReport, FrameStatus, Settings, Solver};
use crate::tasks::Tasks;

/// Options of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Time window (clipped to the data); `None`: every row.
    pub time_range: Option<[f64; 2]>,
    /// Solver settings.
    pub settings: Settings,
    /// Perturbed restarts tried when the first frame does not converge.
    pub restarts: usize,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            time_range: None,
            settings: Settings::default(),
            restarts: 3,
        }
    }
}

/// Results of a run: one row per solved frame.
#[derive(Debug, Clone)]
pub struct IkRun {
    /// Frame times.
    pub times: Vec<f64>,
    /// Coordinates, row-major `frames x coordinates` (radians or metres).
    pub q: Vec<f64>,
    /// Per frame: total squared marker error, RMS, maximum (m^2, m, m).
    pub errors: Vec<[f64; 3]>,
    /// Per frame: model marker locations in ground, `3 x markers` values.
    pub locations: Vec<f64>,
    /// Per frame: the solver's report.
    pub reports: Vec<FrameReport>,
    /// Markers in use, in report order.
    pub marker_names: Vec<String>,
    /// Frames skipped or not assembled, and task warnings.
    pub warnings: Vec<String>,
}

/// Rows of `markers` IK solves for `range` (see the module docs).
pub fn frame_rows(
    markers: &MarkerTable,
    range: Option<[f64; 2]>,
    source: &str,
) -> Result<std::ops::RangeInclusive<usize>, IkError> {
    let (Some(&first), Some(&last)) = (markers.time.first(), markers.time.last()) else {
        return Err(IkError::input(source, "the marker file has no rows"));
    };
    let [t0, t1] = range.unwrap_or([first, last]);
    let start = t0.max(first);
    let end = t1.min(last);
    if end < start {
        return Err(IkError::input(
            source,
            format!("time range {t0} to {t1} does not overlap the marker data ({first} to {last})"),
        ));
    }
    match (markers.nearest_row(start), markers.nearest_row(end)) {
        (Some(a), Some(b)) => Ok(a..=b),
        _ => Err(IkError::input(source, "no marker row in the time range")),
    }
}

/// Solve every frame. `markers` must be in metres.
pub fn run(
    model: &Model,
    markers: &MarkerTable,
    tasks: Tasks,
    options: &RunOptions,
    source: &str,
) -> Result<IkRun, IkError> {
    let rows = frame_rows(markers, options.time_range, source)?;
    let mut warnings = tasks.warnings.clone();
    let marker_names: Vec<String> = tasks.markers.iter().map(|t| t.name.clone()).collect();
    let nm = marker_names.len();
    let n = model.coordinates.len();
    let mut solver = Solver::new(model, tasks, options.settings)?;
    let frames = rows.clone().count();
    let mut out = IkRun {
        times: Vec::with_capacity(frames),
        q: Vec::with_capacity(frames * n),
        errors: Vec::with_capacity(frames),
        locations: Vec::with_capacity(frames * 3 * nm),
        reports: Vec::with_capacity(frames),
        marker_names,
        warnings: Vec::new(),
    };
    let mut sq = vec![0.0; nm];
    let mut loc = vec![Vector3::zeros(); nm];
    let mut first = true;
    let mut best_q = vec![0.0; n];
    for row in rows {
        let t = markers.time[row];
        solver.set_frame(t, markers.frame(row));
        let report = if first {
            solve_first(&mut solver, options.restarts, &mut best_q)
        } else {
            solver.solve()
        };
        match report.status {
            FrameStatus::NoMarkers => {
                warnings.push(format!(
                    "{source}: frame {} (t = {t}): every tracked marker is missing; frame skipped",
                    row + 1
                ));
                continue;
            }
            FrameStatus::CannotAssemble => {
                warnings.push(format!(
                    "{source}: frame {} (t = {t}): cannot assemble, constraint error {:.3e} (tolerance {:.1e}); frame skipped",
                    row + 1,
                    report.constraint_error,
                    options.settings.constraint_tolerance
                ));
                continue;
            }
            FrameStatus::IterationLimit => warnings.push(format!(
                "{source}: frame {} (t = {t}): not converged in {} iterations (objective {:.3e}); kept the best pose",
                row + 1,
                report.iterations,
                report.cost
            )),
            FrameStatus::Converged => {}
        }
        first = false;
        solver.squared_marker_errors(&mut sq);
        let total: f64 = sq.iter().sum();
        let max = sq.iter().fold(0.0f64, |a, &b| a.max(b));
        out.errors
            .push([total, (total / nm as f64).sqrt(), max.sqrt()]);
        solver.marker_locations(&mut loc);
        for p in &loc {
            out.locations.extend_from_slice(p.as_slice());
        }
        out.times.push(t);
        out.q.extend_from_slice(solver.q());
        out.reports.push(report);
    }
    out.warnings = warnings;
    if out.times.is_empty() {
        return Err(IkError::Computation(format!(
            "{source}: no frame could be solved ({})",
            out.warnings.last().map_or("no frames", String::as_str)
        )));
    }
    Ok(out)
}

/// The first frame: from the default pose, then perturbed restarts if it
/// does not converge; the best objective wins.
fn solve_first(solver: &mut Solver<'_>, restarts: usize, best_q: &mut [f64]) -> FrameReport {
    solver.reset_to_defaults();
    let mut best = solver.solve();
    if matches!(best.status, FrameStatus::NoMarkers) {
        return best;
    }
    best_q.copy_from_slice(solver.q());
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    for attempt in 1..=restarts {
        if best.status == FrameStatus::Converged {
            break;
        }
        solver.reset_to_defaults();
        solver.perturb(attempt as f64 * 0.2, &mut seed);
        let report = solver.solve();
        let better = report.status != FrameStatus::CannotAssemble
            && (best.status == FrameStatus::CannotAssemble || report.cost < best.cost);
        if better {
            best = report;
            best_q.copy_from_slice(solver.q());
        }
    }
    solver.set_q(best_q);
    let status = best.status;
    let report = solver.solve();
    if status == FrameStatus::Converged || report.status == FrameStatus::Converged {
        report
    } else {
        best
    }
}

impl IkRun {
    /// The motion as OpenSim's Kinematics analysis writes it: model
    /// coordinate order, rotational coordinates in degrees.
    pub fn motion_table(&self, model: &Model) -> Table {
        let labels = model.coordinates.iter().map(|c| c.name.clone()).collect();
        let mut table = Table::new("Coordinates", labels);
        table.in_degrees = true;
        table.description = vec![
            String::new(),
            "Units are S.I. units (second, meters, Newtons, ...)".into(),
            "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).".into(),
            String::new(),
        ];
        let n = model.coordinates.len();
        let mut row = vec![0.0; n];
        for (i, &t) in self.times.iter().enumerate() {
            for (k, c) in model.coordinates.iter().enumerate() {
                let v = self.q[i * n + k];
                row[k] = if c.motion_type == MotionType::Rotational {
                    v.to_degrees()
                } else {
                    v
                };
            }
            // Times come from the marker file and increase.
            let _ = table.push_row(t, &row);
        }
        table
    }

    /// `<name>_ik_marker_errors.sto`.
    pub fn error_table(&self) -> Table {
        let labels = [
            "total_squared_error",
            "marker_error_RMS",
            "marker_error_max",
        ]
        .map(String::from)
        .to_vec();
        let mut table = Table::new("Model Marker Errors from IK", labels);
        for (t, e) in self.times.iter().zip(&self.errors) {
            let _ = table.push_row(*t, e);
        }
        table
    }

    /// `<name>_ik_model_marker_locations.sto` (`<marker>_tx/_ty/_tz`).
    pub fn locations_table(&self) -> Table {
        let labels = self
            .marker_names
            .iter()
            .flat_map(|m| ["_tx", "_ty", "_tz"].map(|s| format!("{m}{s}")))
            .collect();
        let mut table = Table::new("Model Marker Locations from IK", labels);
        let w = 3 * self.marker_names.len();
        for (i, &t) in self.times.iter().enumerate() {
            let _ = table.push_row(t, &self.locations[i * w..(i + 1) * w]);
        }
        table
    }
}

//! The frames static optimization solves, with their `q`, `qdot` and target
//! accelerations, as OpenSim's AnalyzeTool and StaticOptimization form them.
//!
//! 1. Optional low-pass filtering exactly as the tools do it (pad by half
//!    the rows, resample if the sampling is not uniform, forward-backward
//!    3rd-order Butterworth: `msk_signal::filter`).
//! 2. `msk_mechanics::motion::Motion::from_table` on every row: degrees to
//!    radians, coupler-dependent coordinates recomputed, and `qdot` from a
//!    quintic GCV spline of `q` (`formCompleteStorages`).
//! 3. Target accelerations: by default the derivative of a second quintic
//!    GCV spline fitted to those speeds at the data times
//!    (`StaticOptimization::begin`, `_statesSplineSet.constructStorage(1)`);
//!    [`TargetAcceleration::Direct`] takes the second derivative of the
//!    position spline instead (what inverse dynamics uses).
//! 4. Frames: the rows from the row at or before the start time to the row
//!    at or before the end time, within the data's own time range (never
//!    the filter's padding; without a time range, all of the data), keeping the first, the last and every row
//!    whose absolute index is a multiple of `step_interval`
//!    (`Analysis::proceed`).

use std::path::Path;

use msk_formats::Table;
use msk_mechanics::motion::{
    increasing_rows, lowpass_table, Motion, MotionOptions, TableStepError,
};
use msk_model::Model;
use msk_signal::filter::min_time_step;
use msk_signal::gcvspl::GcvSplineSet;

use crate::error::SoError;

/// Where the target accelerations come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TargetAcceleration {
    /// Derivative of a spline of the speeds (OpenSim's StaticOptimization).
    #[default]
    Respline,
    /// Second derivative of the coordinate spline.
    Direct,
}

/// How the frames are formed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateOptions {
    /// Low-pass cutoff (Hz) for the coordinates; `None`: unfiltered.
    pub lowpass: Option<f64>,
    /// Time range; `None`: every row.
    pub time_range: Option<[f64; 2]>,
    /// Record every n-th row (absolute index), plus the first and last.
    pub step_interval: usize,
    /// Target accelerations.
    pub target: TargetAcceleration,
}

impl Default for StateOptions {
    fn default() -> Self {
        Self {
            lowpass: None,
            time_range: None,
            step_interval: 1,
            target: TargetAcceleration::Respline,
        }
    }
}

/// Per-frame states, row-major with `n` (model coordinates) values a row.
#[derive(Debug, Clone, PartialEq)]
pub struct Frames {
    /// Frame times.
    pub time: Vec<f64>,
    /// Values per frame.
    pub n: usize,
    /// Coordinates.
    pub q: Vec<f64>,
    /// Speeds.
    pub qdot: Vec<f64>,
    /// Target accelerations.
    pub qddot: Vec<f64>,
}

impl Frames {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Frame `i`: `(q, qdot, qddot)`.
    pub fn state(&self, i: usize) -> (&[f64], &[f64], &[f64]) {
        let r = i * self.n..(i + 1) * self.n;
        (&self.q[r.clone()], &self.qdot[r.clone()], &self.qddot[r])
    }
}

fn input(path: &Path, message: String) -> SoError {
    SoError::Input {
        path: path.to_path_buf(),
        message,
    }
}

/// Filter the table's columns as the tools do (time padded too, and
/// resampled when the steps were uneven: OpenSim's AnalyzeTool keeps the
/// resampled times).
fn lowpass(table: &Table, path: &Path, fc: f64) -> Result<Table, SoError> {
    match lowpass_table(table, fc) {
        Ok(f) => Ok(f.table),
        Err(TableStepError::Table(e)) => Err(e.into()),
        Err(e) => Err(input(path, e.to_string())),
    }
}

/// [`increasing_rows`] with the error naming `path`.
fn increasing(table: &Table, path: &Path) -> Result<Table, SoError> {
    match increasing_rows(table) {
        Ok(t) => Ok(t),
        Err(TableStepError::Table(e)) => Err(e.into()),
        Err(e) => Err(input(path, e.to_string())),
    }
}

/// The frames of `table` (read from `path`) for `model`.
pub fn frames(
    model: &Model,
    table: &Table,
    path: &Path,
    options: &StateOptions,
) -> Result<Frames, SoError> {
    if table.nrows() < 6 {
        return Err(input(
            path,
            format!("{} rows; a quintic spline needs at least 6", table.nrows()),
        ));
    }
    let deduplicated;
    let table = if table.time.windows(2).any(|w| w[1] <= w[0]) {
        deduplicated = increasing(table, path)?;
        &deduplicated
    } else {
        table
    };
    // The filter pads the data; frames come from the data's own times only.
    let (data_first, data_last) = (table.time[0], table.time[table.nrows() - 1]);
    let filtered;
    let table = match options.lowpass {
        Some(fc) if fc > 0.0 => {
            filtered = lowpass(table, path, fc)?;
            &filtered
        }
        _ => table,
    };
    let motion = Motion::from_table(
        model,
        table,
        &MotionOptions {
            file: Some(path.to_path_buf()),
            ..MotionOptions::default()
        },
    )?;
    let n = motion.n;
    let rows = motion.len();
    let time = &motion.time;
    let (first, last) = (data_first, data_last);
    let [t0, t1] = options.time_range.unwrap_or([first, last]);
    if t0 > t1 || t0 > last || t1 < first {
        return Err(input(
            path,
            format!("time range {t0} to {t1} is outside the data ({first} to {last})"),
        ));
    }
    // Rows at or before t, but never a padded row before the data. A
    // resampled grid is shifted from the data's times by rounding, so the
    // first row is the one within half a step of the data's first time.
    let half_step = 0.5 * min_time_step(time);
    let first_row = time
        .iter()
        .position(|&x| x >= first - half_step)
        .unwrap_or(0);
    let find = |t: f64| {
        time.iter()
            .rposition(|&x| x <= t)
            .unwrap_or(0)
            .max(first_row)
    };
    let (start, end) = (find(t0.max(first)), find(t1.min(last)));
    let step = options.step_interval.max(1);
    let keep: Vec<usize> = (start..=end)
        .filter(|&i| i == start || i == end || i % step == 0)
        .collect();
    let mut out = Frames {
        time: Vec::with_capacity(keep.len()),
        n,
        q: Vec::with_capacity(keep.len() * n),
        qdot: Vec::with_capacity(keep.len() * n),
        qddot: vec![0.0; keep.len() * n],
    };
    for &i in &keep {
        out.time.push(time[i]);
        out.q.extend_from_slice(motion.q(i));
        out.qdot.extend_from_slice(motion.qdot(i));
    }
    match options.target {
        TargetAcceleration::Direct => {
            for (f, &i) in keep.iter().enumerate() {
                out.qddot[f * n..(f + 1) * n].copy_from_slice(motion.qddot(i));
            }
        }
        TargetAcceleration::Respline => {
            let speeds: Vec<Vec<f64>> = (0..n)
                .map(|k| (0..rows).map(|i| motion.qdot(i)[k]).collect())
                .collect();
            let set = GcvSplineSet::interpolate(5, time, speeds.iter().map(Vec::as_slice))
                .map_err(|e| input(path, format!("quintic spline of the speeds: {e}")))?;
            for (f, &i) in keep.iter().enumerate() {
                set.eval_into(time[i], 1, &mut out.qddot[f * n..(f + 1) * n]);
            }
        }
    }
    // Locked coordinates do not move, whatever the spline of a constant says.
    for (k, c) in model.coordinates.iter().enumerate() {
        if c.locked {
            for f in 0..keep.len() {
                out.qdot[f * n + k] = 0.0;
                out.qddot[f * n + k] = 0.0;
            }
        }
    }
    Ok(out)
}

/// Every row of a coordinates file as a static posture (no splines: speeds
/// and accelerations zero), degrees converted for rotational coordinates:
/// `msk-scso --static` (the thesis's simulated postures).
pub fn static_frames(
    model: &msk_model::Model,
    path: &Path,
    range: Option<[f64; 2]>,
) -> Result<Frames, SoError> {
    use msk_model::model::MotionType;
    let table = msk_formats::read_storage(path)?;
    let n = model.coordinates.len();
    let columns: Vec<Option<usize>> = model
        .coordinates
        .iter()
        .map(|c| table.labels.iter().position(|l| *l == c.name))
        .collect();
    let mut time = Vec::new();
    let mut q = Vec::new();
    for i in 0..table.nrows() {
        let t = table.time[i];
        if range.is_some_and(|[a, b]| t < a || t > b) {
            continue;
        }
        time.push(t);
        let row = table.row(i);
        for (k, c) in model.coordinates.iter().enumerate() {
            let v = match columns[k] {
                Some(j) if !row[j].is_finite() => {
                    return Err(input(
                        path,
                        format!("column {:?} is not finite at time {t}", table.labels[j]),
                    ))
                }
                Some(j) if table.in_degrees && c.motion_type == MotionType::Rotational => {
                    row[j].to_radians()
                }
                Some(j) => row[j],
                None => c.default_value,
            };
            q.push(v);
        }
    }
    if time.is_empty() {
        return Err(input(path, "no rows in the time range".into()));
    }
    let zeros = vec![0.0; q.len()];
    Ok(Frames {
        time,
        n,
        q,
        qdot: zeros.clone(),
        qddot: zeros,
    })
}

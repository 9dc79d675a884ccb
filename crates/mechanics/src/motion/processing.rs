//! The one coordinate-processing layer of the stages: a coordinates table
//! turned into the frames a tool solves, with their `q`, `qdot` and `qddot`,
//! under one set of [`CoordinateOptions`] (low-pass or not, target
//! accelerations re-splined or direct, time range, step interval,
//! duplicate-time policy, missing coordinates).
//!
//! Three entry points, one per way OpenSim's tools form their frames:
//!
//! - [`frames`]: AnalyzeTool and StaticOptimization (msk-so, msk-scso,
//!   msk-ehfm). Optional low-pass (pad by half the rows, resample when the
//!   steps are uneven, forward-backward Butterworth: [`lowpass_table`]),
//!   then [`Motion::from_table`] on every row (degrees to radians, coupled
//!   coordinates recomputed, `qdot` from a quintic GCV spline of `q`,
//!   `formCompleteStorages`); target accelerations are by default the
//!   derivative of a second quintic spline fitted to those speeds
//!   (`StaticOptimization::begin`, `_statesSplineSet.constructStorage(1)`),
//!   or with [`TargetAcceleration::Direct`] the second derivative of the
//!   position spline. Frames are the rows from the one at or before the
//!   start to the one at or before the end, within the data's own time span
//!   (never the filter's padding), keeping the first, the last and every row
//!   whose absolute index is a multiple of `step_interval`
//!   (`Analysis::proceed`).
//! - [`CoordinateTrajectories`](super::CoordinateTrajectories): the
//!   InverseDynamicsTool (msk-id), splines evaluated at any time.
//! - [`lowpass_at_file_times`]: the filtered table back on the file's own
//!   (padded) times, for a tool that then builds a [`Motion`] of the rows
//!   (msk-jra).
//!
//! [`static_frames`] reads every row as a posture without splines
//! (msk-scso's simulated postures).

use std::path::Path;

use msk_formats::storage::{read_storage, Table};
use msk_model::model::{Model, MotionType};
use msk_signal::filter::min_time_step;
use msk_signal::gcvspl::GcvSplineSet;

use super::{increasing_rows, lowpass_table, Motion, MotionError, MotionOptions, TableStepError};

/// Where the target accelerations come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TargetAcceleration {
    /// Derivative of a spline of the speeds (OpenSim's StaticOptimization).
    #[default]
    Respline,
    /// Second derivative of the coordinate spline (OpenSim's inverse
    /// dynamics).
    Direct,
}

/// What is done with a row whose time repeats the previous row's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DuplicateTimes {
    /// Drop it ([`increasing_rows`]; a time going back is an error).
    #[default]
    Drop,
    /// Keep the table as it is (the spline or the filter refuses it).
    Keep,
}

/// How a coordinates table is processed into frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinateOptions {
    /// Low-pass cutoff (Hz) for the coordinates; `None` (or not positive):
    /// unfiltered (OpenSim: a negative
    /// `lowpass_cutoff_frequency_for_coordinates`).
    pub lowpass: Option<f64>,
    /// Time range (clamped to the data); `None`: every row.
    pub time_range: Option<[f64; 2]>,
    /// Keep every n-th row (absolute index), plus the first and last.
    pub step_interval: usize,
    /// Target accelerations.
    pub target: TargetAcceleration,
    /// Use a coordinate's default value when the table lacks it (OpenSim's
    /// behaviour); otherwise a missing coordinate is an error.
    pub allow_missing: bool,
    /// Rows repeating the previous time.
    pub duplicate_times: DuplicateTimes,
}

impl Default for CoordinateOptions {
    fn default() -> Self {
        Self {
            lowpass: None,
            time_range: None,
            step_interval: 1,
            target: TargetAcceleration::Respline,
            allow_missing: true,
            duplicate_times: DuplicateTimes::Drop,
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

pub(super) fn input(path: &Path, message: String) -> MotionError {
    MotionError::Input {
        file: path.display().to_string(),
        message,
    }
}

/// A [`TableStepError`] of `path`: a row that could not be stored as the
/// format's error, anything else as bad input naming the file.
pub(super) fn step_error(path: &Path, e: TableStepError) -> MotionError {
    match e {
        TableStepError::Table(e) => MotionError::Read(e),
        e => input(path, e.to_string()),
    }
}

/// The warning for a requested time range that reaches past the data
/// (`data`: the file's first and last times) and is clipped to it, or
/// `None` when the range lies within the data (a step's rounding allowed).
/// The wording every stage uses (msk-id, msk-so, msk-scso, msk-jra).
pub fn window_warning(path: &Path, range: [f64; 2], data: [f64; 2]) -> Option<String> {
    let ([t0, t1], [first, last]) = (range, data);
    let slack = 1e-9 * (last - first).abs().max(1.0);
    (t0 < first - slack || t1 > last + slack).then(|| {
        format!(
            "{}: time range {t0} to {t1} reaches past the data ({first} to {last}); {} to {} used",
            path.display(),
            t0.max(first),
            t1.min(last)
        )
    })
}

/// `table` with the duplicate-time policy applied.
pub(super) fn apply_duplicates<'t>(
    table: &'t Table,
    path: &Path,
    policy: DuplicateTimes,
    owned: &'t mut Option<Table>,
) -> Result<&'t Table, MotionError> {
    if policy == DuplicateTimes::Drop && table.time.windows(2).any(|w| w[1] <= w[0]) {
        let t = increasing_rows(table).map_err(|e| step_error(path, e))?;
        Ok(owned.insert(t))
    } else {
        Ok(table)
    }
}

/// Row indices `start..=end` kept with `step`: the first, the last and
/// every absolute index that is a multiple of `step`.
pub(super) fn stepped(start: usize, end: usize, step: usize) -> Vec<usize> {
    let step = step.max(1);
    (start..=end)
        .filter(|&i| i == start || i == end || i % step == 0)
        .collect()
}

/// The frames of `table` (read from `path`) for `model`, as AnalyzeTool
/// and StaticOptimization form them.
pub fn frames(
    model: &Model,
    table: &Table,
    path: &Path,
    options: &CoordinateOptions,
) -> Result<Frames, MotionError> {
    if table.nrows() < 6 {
        return Err(input(
            path,
            format!("{} rows; a quintic spline needs at least 6", table.nrows()),
        ));
    }
    let mut deduplicated = None;
    let table = apply_duplicates(table, path, options.duplicate_times, &mut deduplicated)?;
    // The filter pads the data; frames come from the data's own times only.
    let (first, last) = (table.time[0], table.time[table.nrows() - 1]);
    let filtered;
    let table = match options.lowpass {
        Some(fc) if fc > 0.0 => {
            filtered = lowpass_table(table, fc)
                .map_err(|e| step_error(path, e))?
                .table;
            &filtered
        }
        _ => table,
    };
    let motion = Motion::from_table(
        model,
        table,
        &MotionOptions {
            file: Some(path.to_path_buf()),
            require_all_coordinates: !options.allow_missing,
            ..MotionOptions::default()
        },
    )?;
    let n = motion.n;
    let rows = motion.len();
    let time = &motion.time;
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
    let keep = stepped(
        find(t0.max(first)),
        find(t1.min(last)),
        options.step_interval,
    );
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
/// and accelerations zero), degrees converted for rotational coordinates,
/// the rows within `range` only: `msk-scso --static` (simulated postures).
pub fn static_frames(
    model: &Model,
    path: &Path,
    range: Option<[f64; 2]>,
) -> Result<Frames, MotionError> {
    let table = read_storage(path)?;
    super::check_radians(model, &table, &path.display().to_string())?;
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

/// The low-passed, padded copy of `table` (read from `path`), cutoff `fc`
/// Hz, on the file's own padded times: when the steps were uneven the
/// filter ran on a resampled grid, and a quintic spline of its output
/// brings the columns back, so the frames stay the file's rows. The padded
/// rows stay so a later spline has no end effects; the caller keeps the
/// frames to the data's time range.
pub fn lowpass_at_file_times(table: &Table, path: &Path, fc: f64) -> Result<Table, MotionError> {
    if table.nrows() < 4 {
        return Err(input(
            path,
            format!(
                "{} rows; filtering needs at least 4 (6 for the spline)",
                table.nrows()
            ),
        ));
    }
    let filtered = lowpass_table(table, fc).map_err(|e| step_error(path, e))?;
    if !filtered.resampled {
        return Ok(filtered.table);
    }
    let f = &filtered.table;
    let columns: Vec<Vec<f64>> = (0..f.ncols()).map(|j| f.column(j).collect()).collect();
    let set = GcvSplineSet::interpolate(5, &f.time, columns.iter().map(Vec::as_slice))
        .map_err(|e| input(path, format!("resampling back: {e}")))?;
    let columns: Vec<Vec<f64>> = set
        .splines()
        .iter()
        .map(|s| filtered.padded_time.iter().map(|&t| s.eval(t)).collect())
        .collect();
    let mut out = Table::new(table.name.clone(), table.labels.clone());
    out.in_degrees = table.in_degrees;
    let mut row = vec![0.0; columns.len()];
    for (i, &t) in filtered.padded_time.iter().enumerate() {
        for (r, c) in row.iter_mut().zip(&columns) {
            *r = c[i];
        }
        out.push_row(t, &row)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(f: impl Fn(f64) -> f64) -> Table {
        let mut t = Table::new("q", vec!["a".into()]);
        for i in 0..240 {
            let x = i as f64 / 120.0;
            t.push_row(x, &[f(x)]).unwrap();
        }
        t
    }

    #[test]
    fn lowpass_removes_content_above_the_cutoff_and_keeps_what_is_below() {
        let slow = |x: f64| (2.0 * std::f64::consts::PI * 0.5 * x).sin();
        let noisy = table(|x| slow(x) + 0.1 * (2.0 * std::f64::consts::PI * 40.0 * x).sin());
        let f = lowpass_at_file_times(&noisy, Path::new("q.mot"), 6.0).unwrap();
        assert_eq!(
            f.nrows(),
            240 + 2 * 120,
            "padded by half the length each side"
        );
        let worst = (0..f.nrows())
            .filter(|&i| (0.25..=1.75).contains(&f.time[i]))
            .map(|i| (f.row(i)[0] - slow(f.time[i])).abs())
            .fold(0.0, f64::max);
        // Away from the ends: the padding reflects about the end samples,
        // noise included, so the end values keep their noise.
        // A 40 Hz component is attenuated by the filter's gain squared
        // (about 1e-5 at 40/6 of the cutoff); 0.5 Hz passes nearly intact.
        assert!(worst < 2e-3, "worst deviation {worst}");
    }

    #[test]
    fn uneven_steps_come_back_onto_the_file_times() {
        let mut t = Table::new("q", vec!["a".into()]);
        for i in 0..200 {
            let x = i as f64 / 100.0 + if i % 2 == 1 { 0.002 } else { 0.0 };
            t.push_row(x, &[x.sin()]).unwrap();
        }
        let f = lowpass_at_file_times(&t, Path::new("q.mot"), 6.0).unwrap();
        for (i, x) in t.time.iter().enumerate() {
            assert_eq!(f.time[i + 100], *x, "row {i} keeps the file's time");
        }
    }

    #[test]
    fn step_interval_keeps_the_ends_and_the_multiples() {
        assert_eq!(stepped(3, 11, 4), vec![3, 4, 8, 11]);
        assert_eq!(stepped(0, 3, 0), vec![0, 1, 2, 3]);
    }
}

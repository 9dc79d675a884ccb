//! Coordinates processed as OpenSim's ID tool does
//! (`InverseDynamicsTool::run`), kept as splines to evaluate at any time:
//!
//! 1. if a cutoff is given: `Storage::pad(size / 2)` (time too), resample
//!    at the smallest step if the sampling is not uniform, then the
//!    forward-backward Butterworth filter of [`msk_signal::filter`];
//! 2. degrees to radians for rotational coordinates if the file is in degrees;
//! 3. a quintic interpolating GCV spline per coordinate (`GCVSplineSet(5,
//!    storage)`), whose 1st and 2nd derivatives give `qdot` and `qddot`
//!    ([`TargetAcceleration::Direct`]; with
//!    [`TargetAcceleration::Respline`] the accelerations are the derivative
//!    of a second spline fitted to the speeds at the processed rows).
//!
//! Unlike [`frames`](super::frames), coupled coordinates are not
//! recomputed: the ID tool splines the file's columns as they are. The
//! frames solved are the rows of the processed table within the time range
//! (`Storage::findIndex`: the row at or before each end), thinned by the
//! step interval, so after resampling they are the resampled times, as in
//! OpenSim.

use std::path::Path;

use msk_formats::Table;
use msk_model::model::{Model, MotionType};
use msk_signal::filter::lowpass_padded;
use msk_signal::gcvspl::GcvSplineSet;

use super::processing::{apply_duplicates, input, stepped};
use super::{CoordinateOptions, MotionError, TargetAcceleration};

/// Where a model coordinate's trajectory comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Source {
    /// Spline `i` of the set.
    Spline(usize),
    /// A constant (the default value).
    Constant(f64),
}

/// Coordinate trajectories, ready for per-frame evaluation.
#[derive(Debug, Clone)]
pub struct CoordinateTrajectories {
    splines: GcvSplineSet,
    /// Splines of the speeds, when the accelerations are re-splined.
    speeds: Option<GcvSplineSet>,
    sources: Vec<Source>,
    /// Times of the frames to solve.
    pub times: Vec<f64>,
    /// The cutoff the filter actually used (after OpenSim's clamp).
    pub cutoff_used: Option<f64>,
    /// Whether the data were resampled before filtering.
    pub resampled: bool,
    /// Notes for the user (missing coordinates taken as defaults...).
    pub warnings: Vec<String>,
}

fn column_of(table: &Table, name: &str) -> Option<usize> {
    let value_path = format!("/{name}/value");
    table
        .labels
        .iter()
        .position(|l| l == name)
        .or_else(|| table.labels.iter().position(|l| l.ends_with(&value_path)))
}

impl CoordinateTrajectories {
    /// Process `table` (read from `path`, named in errors) for `model`.
    pub fn new(
        model: &Model,
        table: &Table,
        path: &Path,
        options: &CoordinateOptions,
    ) -> Result<Self, MotionError> {
        if table.nrows() < 2 {
            return Err(input(
                path,
                format!(
                    "{} rows; expected at least 2 (6 for a quintic spline)",
                    table.nrows()
                ),
            ));
        }
        let mut deduplicated = None;
        let table = apply_duplicates(table, path, options.duplicate_times, &mut deduplicated)?;
        super::check_radians(model, table, &path.display().to_string())?;
        let mut warnings = Vec::new();
        let mut sources = Vec::with_capacity(model.coordinates.len());
        let mut used = Vec::new();
        let mut missing = Vec::new();
        for c in &model.coordinates {
            match column_of(table, &c.name) {
                Some(j) => {
                    sources.push(Source::Spline(used.len()));
                    used.push((j, c.motion_type == MotionType::Rotational));
                }
                None => {
                    missing.push(c.name.clone());
                    sources.push(Source::Constant(c.default_value));
                }
            }
        }
        if !missing.is_empty() {
            if options.allow_missing {
                warnings.push(format!(
                    "{}: no column for coordinates {missing:?}; their default values are used",
                    path.display()
                ));
            } else {
                return Err(input(path, format!(
                    "no column for model coordinates {missing:?}; expected one column per coordinate of the model (labels {:?})",
                    table.labels
                )));
            }
        }
        let first = table.time[0];
        let last = table.time[table.nrows() - 1];
        let (start, end) = match options.time_range {
            Some([t0, t1]) => {
                if t0 > t1 || t0 > last || t1 < first {
                    return Err(input(path, format!(
                        "time range {t0} to {t1} is outside the data ({first} to {last}); expected a range overlapping the data"
                    )));
                }
                // A step's rounding is no reason to warn; a window that
                // reaches past the data by more is clipped visibly.
                warnings.extend(super::processing::window_warning(
                    path,
                    [t0, t1],
                    [first, last],
                ));
                (t0.max(first), t1.min(last))
            }
            None => (first, last),
        };
        let mut time = table.time.clone();
        let mut columns: Vec<Vec<f64>> = used
            .iter()
            .map(|&(j, _)| table.column(j).collect())
            .collect();
        for (col, &(j, _)) in columns.iter().zip(&used) {
            if let Some(i) = col.iter().position(|v| !v.is_finite()) {
                return Err(input(
                    path,
                    format!(
                        "column {:?} at time {} is {}; expected a finite number",
                        table.labels[j], table.time[i], col[i]
                    ),
                ));
            }
        }
        let mut cutoff_used = None;
        let mut resampled = false;
        if let Some(fc) = options.lowpass {
            let filtered =
                lowpass_padded(&time, &columns, fc).map_err(|e| input(path, e.to_string()))?;
            time = filtered.time;
            columns = filtered.columns;
            resampled = filtered.resampled;
            cutoff_used = filtered.cutoff;
            if let Some(used) = cutoff_used.filter(|&c| c != fc) {
                warnings.push(format!(
                    "cutoff {fc} Hz is not below half the sampling rate; {used} Hz used, as OpenSim does"
                ));
            }
        }
        if table.in_degrees {
            let k = 1f64.to_radians();
            for (c, &(_, rotational)) in columns.iter_mut().zip(&used) {
                if rotational {
                    c.iter_mut().for_each(|v| *v *= k);
                }
            }
        }
        let splines = GcvSplineSet::interpolate(5, &time, columns.iter().map(Vec::as_slice))
            .map_err(|e| input(path, format!("quintic spline of the coordinates: {e}")))?;
        let speeds = match options.target {
            TargetAcceleration::Direct => None,
            TargetAcceleration::Respline => {
                let speeds: Vec<Vec<f64>> = splines
                    .splines()
                    .iter()
                    .map(|s| time.iter().map(|&t| s.eval3(t)[1]).collect())
                    .collect();
                Some(
                    GcvSplineSet::interpolate(5, &time, speeds.iter().map(Vec::as_slice))
                        .map_err(|e| input(path, format!("quintic spline of the speeds: {e}")))?,
                )
            }
        };
        let find = |t: f64| time.iter().rposition(|&x| x <= t).unwrap_or(0);
        let times = stepped(find(start), find(end), options.step_interval)
            .into_iter()
            .map(|i| time[i])
            .collect();
        Ok(Self {
            splines,
            speeds,
            sources,
            times,
            cutoff_used,
            resampled,
            warnings,
        })
    }

    /// `q`, `qdot` and `qddot` at `t` (one slot per model coordinate).
    pub fn eval(&self, t: f64, q: &mut [f64], qdot: &mut [f64], qddot: &mut [f64]) {
        let splines = self.splines.splines();
        let speeds = self.speeds.as_ref().map(GcvSplineSet::splines);
        for (k, source) in self.sources.iter().enumerate() {
            match *source {
                Source::Spline(i) => {
                    let [v, d1, d2] = splines[i].eval3(t);
                    q[k] = v;
                    qdot[k] = d1;
                    qddot[k] = speeds.map_or(d2, |s| s[i].eval3(t)[1]);
                }
                Source::Constant(v) => {
                    q[k] = v;
                    qdot[k] = 0.0;
                    qddot[k] = 0.0;
                }
            }
        }
    }
}

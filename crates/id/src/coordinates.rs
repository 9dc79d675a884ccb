//! Coordinates from a motion file, processed as OpenSim's ID tool does
//! (`InverseDynamicsTool::run`):
//!
//! 1. if a cutoff is given: `Storage::pad(size / 2)` (time too), resample
//!    at the smallest step if the sampling is not uniform, then the
//!    forward-backward Butterworth filter of [`msk_signal::filter`];
//! 2. degrees to radians for rotational coordinates if the file is in degrees;
//! 3. a quintic interpolating GCV spline per coordinate (`GCVSplineSet(5,
//!    storage)`), whose 1st and 2nd derivatives give `qdot` and `qddot`.
//!
//! The frames solved are the rows of the processed table within the time
//! range (`Storage::findIndex`: the row at or before each end), so after
//! resampling they are the resampled times, as in OpenSim.

use std::path::{Path, PathBuf};

use msk_formats::Table;
use msk_model::model::MotionType;
use msk_model::Model;
use msk_signal::gcvspl::GcvSplineSet;

use crate::IdError;
use msk_signal::filter::lowpass_padded;

/// How the coordinates are processed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinateOptions {
    /// Low-pass cutoff (Hz); `None` fits the splines to the raw data
    /// (OpenSim: a negative `lowpass_cutoff_frequency_for_coordinates`).
    pub lowpass: Option<f64>,
    /// Time range requested (clamped to the data).
    pub time_range: Option<[f64; 2]>,
    /// Use a coordinate's default value when the file lacks it (OpenSim's
    /// behaviour); otherwise a missing coordinate is an error.
    pub allow_missing: bool,
}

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
    ) -> Result<Self, IdError> {
        let input = |message: String| IdError::Input {
            path: PathBuf::from(path),
            message,
        };
        if table.nrows() < 2 {
            return Err(input(format!(
                "{} rows; expected at least 2 (6 for a quintic spline)",
                table.nrows()
            )));
        }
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
                return Err(input(format!(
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
                    return Err(input(format!(
                        "time range {t0} to {t1} is outside the data ({first} to {last}); expected a range overlapping the data"
                    )));
                }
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
                return Err(input(format!(
                    "column {:?} at time {} is {}; expected a finite number",
                    table.labels[j], table.time[i], col[i]
                )));
            }
        }
        let mut cutoff_used = None;
        let mut resampled = false;
        if let Some(fc) = options.lowpass {
            let filtered = lowpass_padded(&time, &columns, fc).map_err(|e| input(e.to_string()))?;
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
            .map_err(|e| input(format!("quintic spline of the coordinates: {e}")))?;
        let find = |t: f64| time.iter().rposition(|&x| x <= t).unwrap_or(0);
        let times = time[find(start)..=find(end)].to_vec();
        Ok(Self {
            splines,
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
        for (k, source) in self.sources.iter().enumerate() {
            match *source {
                Source::Spline(i) => {
                    let [v, d1, d2] = splines[i].eval3(t);
                    q[k] = v;
                    qdot[k] = d1;
                    qddot[k] = d2;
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

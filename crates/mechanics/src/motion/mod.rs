//! A coordinate motion turned into per-frame `(q, qdot, qddot)` as
//! OpenSim's AnalyzeTool does it (`AnalyzeTool::setStatesFromMotion`,
//! `SimbodyEngine::formCompleteStorages`, `convertDegreesToRadians`).
//!
//! Columns are matched to coordinates by name or by state path
//! (`/jointset/knee_r/knee_angle_r/value`); rotational coordinates are
//! converted from degrees when the table says `inDegrees=yes`; coordinates
//! absent from the table take their default value; every dependent
//! coordinate of an enforced coupler is recomputed from its coupler (what
//! the per-frame assembly does); then one interpolating quintic GCV spline
//! per coordinate (`GCVSplineSet(5, q, 0)`) gives the speeds and
//! accelerations as its first and second derivatives. The coordinate
//! values themselves are the table's, not the spline's.
//!
//! [`StatesMotion`] adds what `AnalyzeTool::loadStatesFromFile` does before:
//! with `lowpass_cutoff_frequency_for_coordinates`, the table is padded by
//! half its rows each side, resampled when its steps are uneven and
//! low-passed forward and backward ([`msk_signal::filter::lowpass_padded`], the
//! pre-processing every stage shares); the frames are then the filtered
//! storage's rows within the data's own time span (never the padding), each
//! with its row index in that storage, which is what an analysis's
//! `step_interval` counts (`AnalyzeTool::run`, `Analysis::proceed`). A row
//! repeating the previous row's time is dropped first (OpenSim would
//! resample at its 100000-sample cap instead, the smallest step being 0).
//!
//! The frames a tool solves, under one set of options, come from
//! [`frames`] (AnalyzeTool, StaticOptimization), [`CoordinateTrajectories`]
//! (the ID tool) and [`lowpass_at_file_times`] (JointReaction): see
//! [`processing`].
//!
//! Not done: speeds read from a speeds or states file (they are always the
//! spline's derivative).

pub mod processing;
mod trajectories;

pub use processing::{
    frames, lowpass_at_file_times, static_frames, window_warning, CoordinateOptions,
    DuplicateTimes, Frames, TargetAcceleration,
};
pub use trajectories::CoordinateTrajectories;

use std::path::{Path, PathBuf};

use msk_formats::storage::{read_storage, Table};
use msk_formats::FormatError;
use msk_model::coupler::CouplingError;
use msk_model::coupling::Coupling;
use msk_model::model::{CoordIndex, Model, MotionType};
use msk_signal::filter::{lowpass_padded, min_time_step, FilterError};
use msk_signal::gcvspl::{GcvError, GcvSplineSet};

/// Options of [`Motion::from_table`].
#[derive(Debug, Clone, Default)]
pub struct MotionOptions {
    /// The file the table came from, for error messages.
    pub file: Option<PathBuf>,
    /// Fail when a coordinate has no column (instead of using its default).
    pub require_all_coordinates: bool,
    /// Keep only rows with `start <= t <= end` (AnalyzeTool's
    /// `initial_time`/`final_time`); the splines use every row.
    pub time_range: Option<[f64; 2]>,
}

/// Why a motion could not be built.
#[derive(Debug, thiserror::Error)]
pub enum MotionError {
    /// The file could not be read.
    #[error(transparent)]
    Read(#[from] FormatError),
    /// A coordinate has no column and the options require one.
    #[error("{file}: no column for coordinate {coordinate:?}")]
    MissingColumn {
        /// File (or table name).
        file: String,
        /// The coordinate.
        coordinate: String,
    },
    /// A coordinate column holds NaN or infinity.
    #[error("{file}: column {column:?} is not finite at time {time}")]
    NotFinite {
        /// File (or table name).
        file: String,
        /// Column label.
        column: String,
        /// Time of the bad row.
        time: f64,
    },
    /// The table has no rows (in the time range).
    #[error("{file}: no rows{range}")]
    Empty {
        /// File (or table name).
        file: String,
        /// The time range, if one was asked for.
        range: String,
    },
    /// The coordinate splines could not be fitted.
    #[error("{file}: fitting the coordinate splines: {source}")]
    Spline {
        /// File (or table name).
        file: String,
        /// The spline error.
        #[source]
        source: GcvError,
    },
    /// A time is smaller than the one before it.
    #[error(
        "{file}: time {time} at row {row} goes back from {previous}; expected increasing times"
    )]
    TimeGoesBack {
        /// File (or table name).
        file: String,
        /// Data row (1-based).
        row: usize,
        /// Its time.
        time: f64,
        /// The time before it.
        previous: f64,
    },
    /// The coordinates could not be low-pass filtered.
    #[error("{file}: low-pass filtering the coordinates: {source}")]
    Filter {
        /// File (or table name).
        file: String,
        /// The filter error.
        #[source]
        source: FilterError,
    },
    /// The table cannot be processed as asked (too few rows, a time range
    /// outside the data, a spline or filter refusing it...).
    #[error("{file}: {message}")]
    Input {
        /// File (or table name).
        file: String,
        /// What was found and what was expected.
        message: String,
    },
    /// The model's couplers are not supported.
    #[error("{file}: {source}")]
    Coupling {
        /// File (or table name).
        file: String,
        /// The coupling error.
        #[source]
        source: CouplingError,
    },
}

impl MotionError {
    /// No rows of `file` (in `range`, if one was asked for).
    fn empty(file: String, range: Option<[f64; 2]>) -> Self {
        Self::Empty {
            file,
            range: range.map_or_else(String::new, |[a, b]| format!(" in [{a}, {b}]")),
        }
    }
}

/// Coordinates, speeds and accelerations per frame (row-major, one row of
/// `n` values per frame, `n` = number of model coordinates).
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Frame times.
    pub time: Vec<f64>,
    /// Number of coordinates per frame.
    pub n: usize,
    /// Coordinates (rad or m).
    pub q: Vec<f64>,
    /// Coordinate rates.
    pub qdot: Vec<f64>,
    /// Coordinate accelerations.
    pub qddot: Vec<f64>,
    /// For each coordinate, the table column it came from (None: default
    /// value or coupler).
    pub columns: Vec<Option<usize>>,
}

impl Motion {
    /// Read a `.mot`/`.sto` file and build the motion.
    pub fn read(model: &Model, path: &Path, options: &MotionOptions) -> Result<Self, MotionError> {
        let table = read_storage(path)?;
        let mut options = options.clone();
        options.file.get_or_insert_with(|| path.to_path_buf());
        Self::from_table(model, &table, &options)
    }

    /// Build the motion of `model` from `table`.
    pub fn from_table(
        model: &Model,
        table: &Table,
        options: &MotionOptions,
    ) -> Result<Self, MotionError> {
        Self::build(model, table, options, true)
    }

    /// The coordinates of [`Motion::from_table`] alone: the same `q`, with
    /// `qdot` and `qddot` left zero (no splines fitted), for what only
    /// poses the model (viewers, marker and path geometry).
    pub fn positions_from_table(
        model: &Model,
        table: &Table,
        options: &MotionOptions,
    ) -> Result<Self, MotionError> {
        Self::build(model, table, options, false)
    }

    fn build(
        model: &Model,
        table: &Table,
        options: &MotionOptions,
        derivatives: bool,
    ) -> Result<Self, MotionError> {
        let file = options
            .file
            .as_ref()
            .map_or_else(|| table.name.clone(), |p| p.display().to_string());
        check_radians(model, table, &file)?;
        let n = model.coordinates.len();
        let mut columns: Vec<Option<usize>> = vec![None; n];
        for (j, label) in table.labels.iter().enumerate() {
            if let Some(k) = model.coordinate_index(label) {
                columns[k].get_or_insert(j);
            }
        }
        if options.require_all_coordinates {
            if let Some(k) = columns.iter().position(Option::is_none) {
                return Err(MotionError::MissingColumn {
                    file,
                    coordinate: model.coordinates[k].name.clone(),
                });
            }
        }
        let coupling = Coupling::new(model).map_err(|source| MotionError::Coupling {
            file: file.clone(),
            source,
        })?;
        let rows = table.nrows();
        let mut q_all = vec![0.0; rows * n];
        for i in 0..rows {
            let row = table.row(i);
            let q = &mut q_all[i * n..(i + 1) * n];
            for (k, c) in model.coordinates.iter().enumerate() {
                q[k] = match columns[k] {
                    Some(j) => {
                        let v = row[j];
                        if !v.is_finite() {
                            return Err(MotionError::NotFinite {
                                file,
                                column: table.labels[j].clone(),
                                time: table.time[i],
                            });
                        }
                        if table.in_degrees && c.motion_type == MotionType::Rotational {
                            v.to_radians()
                        } else {
                            v
                        }
                    }
                    None => c.default_value,
                };
            }
            coupling.apply_positions(q);
        }
        let splines = if derivatives {
            let column_of =
                |k: CoordIndex| -> Vec<f64> { (0..rows).map(|i| q_all[i * n + k]).collect() };
            let per_coordinate: Vec<Vec<f64>> = (0..n).map(column_of).collect();
            Some(
                GcvSplineSet::interpolate(5, &table.time, per_coordinate.iter().map(Vec::as_slice))
                    .map_err(|source| MotionError::Spline {
                        file: file.clone(),
                        source,
                    })?,
            )
        } else {
            None
        };
        let keep: Vec<usize> = (0..rows)
            .filter(|&i| {
                options
                    .time_range
                    .is_none_or(|[a, b]| table.time[i] >= a && table.time[i] <= b)
            })
            .collect();
        if keep.is_empty() {
            return Err(MotionError::empty(file, options.time_range));
        }
        let mut motion = Self {
            time: Vec::with_capacity(keep.len()),
            n,
            q: Vec::with_capacity(keep.len() * n),
            qdot: vec![0.0; keep.len() * n],
            qddot: vec![0.0; keep.len() * n],
            columns,
        };
        for (f, &i) in keep.iter().enumerate() {
            let t = table.time[i];
            motion.time.push(t);
            motion.q.extend_from_slice(&q_all[i * n..(i + 1) * n]);
            if let Some(splines) = &splines {
                splines.eval_into(t, 1, &mut motion.qdot[f * n..(f + 1) * n]);
                splines.eval_into(t, 2, &mut motion.qddot[f * n..(f + 1) * n]);
            }
        }
        Ok(motion)
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Coordinates of frame `i`.
    pub fn q(&self, i: usize) -> &[f64] {
        &self.q[i * self.n..(i + 1) * self.n]
    }

    /// Speeds of frame `i`.
    pub fn qdot(&self, i: usize) -> &[f64] {
        &self.qdot[i * self.n..(i + 1) * self.n]
    }

    /// Accelerations of frame `i`.
    pub fn qddot(&self, i: usize) -> &[f64] {
        &self.qddot[i * self.n..(i + 1) * self.n]
    }

    /// The motion restricted to `frames` (indices into this motion, in the
    /// order given).
    pub fn select(&self, frames: &[usize]) -> Self {
        let n = self.n;
        let pick = |v: &[f64]| -> Vec<f64> {
            frames
                .iter()
                .flat_map(|&f| v[f * n..(f + 1) * n].iter().copied())
                .collect()
        };
        Self {
            time: frames.iter().map(|&f| self.time[f]).collect(),
            n,
            q: pick(&self.q),
            qdot: pick(&self.qdot),
            qddot: pick(&self.qddot),
            columns: self.columns.clone(),
        }
    }
}

/// Why [`increasing_rows`] or [`lowpass_table`] refused a table (the
/// callers add the file's name).
#[derive(Debug, thiserror::Error)]
pub enum TableStepError {
    /// A time is smaller than the one before it.
    #[error("time {time} at row {row} goes back from {previous}; expected increasing times")]
    TimeGoesBack {
        /// Data row (1-based).
        row: usize,
        /// Its time.
        time: f64,
        /// The time before it.
        previous: f64,
    },
    /// The filter refused the data.
    #[error(transparent)]
    Filter(#[from] FilterError),
    /// A row could not be stored (a NaN time).
    #[error(transparent)]
    Table(#[from] FormatError),
}

/// The rows of `table` with strictly increasing times: a row repeating
/// the previous time is dropped (recorders often write the last row twice,
/// and neither a spline nor the filter's step can use it); a time going
/// back is an error. The one duplicate-time policy of every stage.
pub fn increasing_rows(table: &Table) -> Result<Table, TableStepError> {
    let mut out = Table::new(table.name.clone(), table.labels.clone());
    out.in_degrees = table.in_degrees;
    for i in 0..table.nrows() {
        if let Some(&previous) = out.time.last() {
            let time = table.time[i];
            if time < previous {
                return Err(TableStepError::TimeGoesBack {
                    row: i + 1,
                    time,
                    previous,
                });
            }
            if time == previous {
                continue;
            }
        }
        out.push_row(table.time[i], table.row(i))?;
    }
    Ok(out)
}

/// A [`TableStepError`] of `file` as a [`MotionError`].
fn table_step(e: TableStepError, file: &str) -> MotionError {
    let file = file.to_string();
    match e {
        TableStepError::TimeGoesBack {
            row,
            time,
            previous,
        } => MotionError::TimeGoesBack {
            file,
            row,
            time,
            previous,
        },
        TableStepError::Filter(source) => MotionError::Filter { file, source },
        TableStepError::Table(e) => MotionError::Read(e),
    }
}

/// A table low-passed by [`lowpass_table`].
#[derive(Debug, Clone, PartialEq)]
pub struct LowpassedTable {
    /// Every column filtered, on the padded (and, if resampled, the
    /// resampled) times: OpenSim's tools keep those rows.
    pub table: Table,
    /// The padded times before resampling ([`msk_signal::filter::Padded`]).
    pub padded_time: Vec<f64>,
    /// Whether the steps were uneven and the data were resampled.
    pub resampled: bool,
    /// The cutoff the filter used (Hz), if it ran.
    pub cutoff: Option<f64>,
}

/// Every column of `table` low-passed as OpenSim's tools pre-process
/// coordinates ([`lowpass_padded`]: padded by half the rows each side,
/// resampled at the smallest step when uneven, forward-backward
/// Butterworth at `fc` Hz). The one coordinate filter of msk-so, msk-jra
/// and the analyses.
pub fn lowpass_table(table: &Table, fc: f64) -> Result<LowpassedTable, TableStepError> {
    let columns: Vec<Vec<f64>> = (0..table.ncols())
        .map(|j| table.column(j).collect())
        .collect();
    let filtered = lowpass_padded(&table.time, &columns, fc)?;
    let mut out = Table::new(table.name.clone(), table.labels.clone());
    out.in_degrees = table.in_degrees;
    let mut row = vec![0.0; filtered.columns.len()];
    for (i, &t) in filtered.time.iter().enumerate() {
        for (r, c) in row.iter_mut().zip(&filtered.columns) {
            *r = c[i];
        }
        out.push_row(t, &row)?;
    }
    Ok(LowpassedTable {
        table: out,
        padded_time: filtered.padded_time,
        resampled: filtered.resampled,
        cutoff: filtered.cutoff,
    })
}

/// A motion as AnalyzeTool's states storage holds it: optionally
/// low-passed, with every frame's row index in that storage.
#[derive(Debug, Clone, PartialEq)]
pub struct StatesMotion {
    /// The frames (the data's time span only).
    pub motion: Motion,
    /// Row index of each frame in the states storage, counting the rows
    /// the filter's padding added before the data.
    pub storage_rows: Vec<usize>,
    /// The cutoff the filter used (Hz; lowered to 0.49 of the sampling
    /// rate when above half of it); `None` when unfiltered.
    pub cutoff: Option<f64>,
}

impl StatesMotion {
    /// Read a `.mot`/`.sto` file; `lowpass` is the cutoff in Hz (`None`,
    /// zero or negative: unfiltered).
    pub fn read(
        model: &Model,
        path: &Path,
        options: &MotionOptions,
        lowpass: Option<f64>,
    ) -> Result<Self, MotionError> {
        Self::read_with(model, path, options, lowpass, true)
    }

    /// [`StatesMotion::read`] without speeds and accelerations (see
    /// [`Motion::positions_from_table`]): the same frames and coordinates.
    pub fn read_positions(
        model: &Model,
        path: &Path,
        options: &MotionOptions,
        lowpass: Option<f64>,
    ) -> Result<Self, MotionError> {
        Self::read_with(model, path, options, lowpass, false)
    }

    fn read_with(
        model: &Model,
        path: &Path,
        options: &MotionOptions,
        lowpass: Option<f64>,
        derivatives: bool,
    ) -> Result<Self, MotionError> {
        let table = read_storage(path)?;
        let mut options = options.clone();
        options.file.get_or_insert_with(|| path.to_path_buf());
        Self::build(model, &table, &options, lowpass, derivatives)
    }

    /// Build from a table. `options.time_range`, when given, keeps the
    /// frames with `start <= t <= end` after filtering.
    pub fn from_table(
        model: &Model,
        table: &Table,
        options: &MotionOptions,
        lowpass: Option<f64>,
    ) -> Result<Self, MotionError> {
        Self::build(model, table, options, lowpass, true)
    }

    fn build(
        model: &Model,
        table: &Table,
        options: &MotionOptions,
        lowpass: Option<f64>,
        derivatives: bool,
    ) -> Result<Self, MotionError> {
        let motion_of = |table: &Table, options: &MotionOptions| {
            Motion::build(model, table, options, derivatives)
        };
        let file = options
            .file
            .as_ref()
            .map_or_else(|| table.name.clone(), |p| p.display().to_string());
        let deduplicated;
        let table = if table.time.windows(2).any(|w| w[1] <= w[0]) {
            deduplicated = increasing_rows(table).map_err(|e| table_step(e, &file))?;
            &deduplicated
        } else {
            table
        };
        let Some(fc) = lowpass.filter(|&fc| fc > 0.0) else {
            let motion = motion_of(table, options)?;
            // Without a filter the storage is the table itself (the rows
            // `Motion::from_table` keeps).
            let storage_rows = (0..table.nrows())
                .filter(|&i| {
                    let t = table.time[i];
                    options.time_range.is_none_or(|[a, b]| t >= a && t <= b)
                })
                .collect();
            return Ok(Self {
                motion,
                storage_rows,
                cutoff: None,
            });
        };
        if table.nrows() == 0 {
            return Err(MotionError::Empty {
                file,
                range: String::new(),
            });
        }
        let filtered = lowpass_table(table, fc).map_err(|e| table_step(e, &file))?;
        let storage = filtered.table;
        // All rows, so that the splines see the padding as OpenSim's do.
        let all = motion_of(
            &storage,
            &MotionOptions {
                time_range: None,
                ..options.clone()
            },
        )?;
        // A resampled grid is shifted from the data's times by rounding:
        // the data span is taken to half a step either side.
        let (first, last) = (table.time[0], table.time[table.nrows() - 1]);
        let half_step = 0.5 * min_time_step(&all.time);
        let keep: Vec<usize> = (0..all.len())
            .filter(|&i| {
                let t = all.time[i];
                t >= first - half_step
                    && t <= last + half_step
                    && options.time_range.is_none_or(|[a, b]| t >= a && t <= b)
            })
            .collect();
        if keep.is_empty() {
            return Err(MotionError::empty(file, options.time_range));
        }
        Ok(Self {
            motion: all.select(&keep),
            storage_rows: keep,
            cutoff: filtered.cutoff,
        })
    }

    /// The frames an analysis records between `initial` and `final_time`
    /// with `step_interval` n, as `AnalyzeTool::run` calls it: from the
    /// last frame at or before `initial` (the first frame if none) to the
    /// last frame at or before `final_time`, keeping the first, the last
    /// and every frame whose storage row index is a multiple of n.
    pub fn analysis_frames(
        &self,
        initial: f64,
        final_time: f64,
        step_interval: usize,
    ) -> Vec<usize> {
        let time = &self.motion.time;
        let at_or_before = |t: f64| time.iter().rposition(|&x| x <= t).unwrap_or(0);
        let (start, end) = (at_or_before(initial), at_or_before(final_time));
        let step = step_interval.max(1);
        (start..=end)
            .filter(|&f| f == start || f == end || self.storage_rows[f].is_multiple_of(step))
            .collect()
    }
}

/// How far beyond its range a rotational value in radians must lie before
/// the file is taken to hold degrees (a full turn: no joint needs it).
const DEGREES_HINT_MARGIN: f64 = std::f64::consts::TAU;

/// Refuse a table that says `inDegrees=no` but whose rotational columns
/// lie more than a full turn outside their coordinates' ranges: degrees
/// read as radians would give wrong numbers without a word.
pub(crate) fn check_radians(model: &Model, table: &Table, file: &str) -> Result<(), MotionError> {
    if table.in_degrees {
        return Ok(());
    }
    for c in &model.coordinates {
        if c.motion_type != MotionType::Rotational {
            continue;
        }
        let value_path = format!("/{}/value", c.name);
        let Some(j) = table
            .labels
            .iter()
            .position(|l| *l == c.name || l.ends_with(&value_path))
        else {
            continue;
        };
        let [lo, hi] = c.range;
        for i in 0..table.nrows() {
            let v = table.row(i)[j];
            if v > hi + DEGREES_HINT_MARGIN || v < lo - DEGREES_HINT_MARGIN {
                return Err(MotionError::Input {
                    file: file.to_string(),
                    message: format!(
                        "column {:?} at time {}: {v} rad is more than a full turn outside the range \
                         [{lo}, {hi}] of coordinate {}; the header says inDegrees=no but the values \
                         look like degrees (set inDegrees=yes)",
                        table.labels[j], table.time[i], c.name
                    ),
                });
            }
        }
    }
    Ok(())
}

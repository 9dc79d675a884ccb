//! One spline per column of a table whose rows share their times, as
//! OpenSim's `GCVSplineSet(degree, storage, errorVariance)` builds for
//! coordinates (`OpenSim/Common/GCVSplineSet.cpp`): each column is fitted on
//! its own (GCVSPL with one data set, unit weights), never jointly.

use super::lanes::Lanes;
use super::{FitMode, Fitter, GcvError, Spline};

/// Splines of one degree on shared knots, one per data column.
#[derive(Debug, Clone, PartialEq)]
pub struct GcvSplineSet {
    splines: Vec<Spline>,
}

impl GcvSplineSet {
    /// Fit every column of `columns` (each one value per time) on `times`.
    /// The knot-dependent part of the fit is computed once for all columns,
    /// and the columns' searches run side by side (see `lanes.rs`); each
    /// column comes out bit for bit as [`Fitter::fit`] alone would fit it.
    pub fn fit<'a, I>(
        degree: usize,
        times: &[f64],
        columns: I,
        mode: FitMode,
    ) -> Result<Self, GcvError>
    where
        I: IntoIterator<Item = &'a [f64]>,
    {
        let fitter = Fitter::new(degree, times, None)?;
        let columns: Vec<&[f64]> = columns.into_iter().collect();
        for (column, y) in columns.iter().enumerate() {
            fitter.check(y, mode).map_err(|e| GcvError::InColumn {
                column,
                source: Box::new(e),
            })?;
        }
        let mut lanes = Lanes::new(&fitter);
        let splines = lanes
            .fit(fitter.el(), &columns, mode)
            .into_iter()
            .map(|(coefficients, stats)| fitter.spline(coefficients, stats))
            .collect();
        Ok(Self { splines })
    }

    /// Fit the columns of a row-major table `data` of `times.len()` rows and
    /// `n_columns` columns (time excluded).
    pub fn fit_rows(
        degree: usize,
        times: &[f64],
        data: &[f64],
        n_columns: usize,
        mode: FitMode,
    ) -> Result<Self, GcvError> {
        let rows = times.len();
        if data.len() != rows * n_columns {
            return Err(GcvError::LengthMismatch {
                what: "table",
                got: data.len(),
                expected: rows * n_columns,
            });
        }
        let columns: Vec<Vec<f64>> = (0..n_columns)
            .map(|j| (0..rows).map(|i| data[i * n_columns + j]).collect())
            .collect();
        Self::fit(degree, times, columns.iter().map(Vec::as_slice), mode)
    }

    /// OpenSim's `GCVSplineSet(degree, store, 0)`: interpolating splines.
    pub fn interpolate<'a, I>(degree: usize, times: &[f64], columns: I) -> Result<Self, GcvError>
    where
        I: IntoIterator<Item = &'a [f64]>,
    {
        Self::fit(degree, times, columns, FitMode::ErrorVariance(0.0))
    }

    /// The splines, in column order.
    pub fn splines(&self) -> &[Spline] {
        &self.splines
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.splines.len()
    }

    /// Whether the set has no columns.
    pub fn is_empty(&self) -> bool {
        self.splines.is_empty()
    }

    /// Smallest knot (shared by all columns); NaN for an empty set.
    pub fn min_x(&self) -> f64 {
        self.splines.first().map_or(f64::NAN, Spline::min_x)
    }

    /// Largest knot; NaN for an empty set.
    pub fn max_x(&self) -> f64 {
        self.splines.first().map_or(f64::NAN, Spline::max_x)
    }

    /// Derivative of order `order` (0 = value) of every column at `t`, into
    /// `out` (one slot per column; extra slots are left alone). No allocation.
    pub fn eval_into(&self, t: f64, order: usize, out: &mut [f64]) {
        for (o, s) in out.iter_mut().zip(&self.splines) {
            *o = s.derivative(t, order);
        }
    }
}

//! Woltring's GCVSPL: generalized cross-validatory natural spline fitting
//! and evaluation, as OpenSim uses it through Simbody.
//!
//! Follows Simbody's `SimTKmath/Geometry/src/gcvspl.cpp` (Woltring 1986,
//! "A FORTRAN package for generalized, cross-validatory spline smoothing and
//! differentiation", Adv. Eng. Software 8(2):104-113), `SplineFitter.h` and
//! `Spline.h`, and OpenSim's `GCVSpline.cpp` / `GCVSplineSet.cpp`.
//!
//! - [`Spline`]: a fitted spline of odd degree `2m - 1` (1, 3, 5, 7);
//!   [`Spline::fit`] with a [`FitMode`], then [`Spline::eval`],
//!   [`Spline::derivative`], [`Spline::eval3`] (no allocation).
//! - [`Fitter`]: the fit for fixed knots, reusable across data columns.
//! - [`GcvSplineSet`]: one spline per column of a table sharing its times
//!   (OpenSim's `GCVSplineSet`, used for coordinates in IK, ID and SO).
//!   Use it for many columns: it runs the columns' searches side by side
//!   and shares factorizations between them, so many columns cost little
//!   more than one, with results identical to one [`Fitter`] per column.
//! - [`eval_stored`], [`opensim_coefficients`]: the evaluation and fit behind
//!   OpenSim's `GCVSpline` function (the function type lives in the model).
//!
//! Reads knots and samples; writes coefficients. Assumes what GCVSPL
//! assumes: strictly increasing knots, positive weights, at least `2m`
//! samples. The spline is natural: outside the knots it continues as a
//! polynomial of degree `m - 1`, which is what Simbody evaluates there.

mod band;
mod eval;
mod fit;
mod kernels;
mod lanes;
mod search;
mod set;

pub use fit::{FitMode, FitStats, Fitter};
pub use set::GcvSplineSet;

/// Largest half order supported (degree 7, OpenSim's `GCVSpline` limit).
pub(crate) const MAX_HALF_ORDER: usize = 4;

/// Why a spline could not be fitted or built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GcvError {
    /// The degree is not 1, 3, 5 or 7.
    #[error("spline degree {0} is not one of 1, 3, 5, 7")]
    InvalidDegree(usize),
    /// Fewer samples than the degree plus one.
    #[error("{got} samples are too few for a degree-{degree} spline (need at least {need})")]
    TooFewPoints {
        /// Samples given.
        got: usize,
        /// Samples needed (`degree + 1`).
        need: usize,
        /// Requested degree.
        degree: usize,
    },
    /// An array does not have one entry per knot.
    #[error("{what} has {got} values; expected {expected}, one per knot")]
    LengthMismatch {
        /// Which array.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The knot count.
        expected: usize,
    },
    /// Knots do not strictly increase.
    #[error("knots must strictly increase: x[{index}] = {value} follows {previous}")]
    NotIncreasing {
        /// Index of the offending knot.
        index: usize,
        /// Its value.
        value: f64,
        /// The knot before it.
        previous: f64,
    },
    /// A knot or sample is NaN or infinite.
    #[error("{what}[{index}] = {value} is not finite")]
    NotFinite {
        /// `"x"` or `"y"`.
        what: &'static str,
        /// Index of the offending value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A weight is not a positive finite number.
    #[error("weight[{index}] = {value} must be positive and finite")]
    BadWeight {
        /// Index of the weight.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The value carried by the fit mode is out of range.
    #[error("{mode:?}: the value must be finite and >= 0 (degrees of freedom at most n - m)")]
    BadModeValue {
        /// The mode as given.
        mode: FitMode,
    },
    /// A column of a set failed to fit.
    #[error("column {column}: {source}")]
    InColumn {
        /// Column index (0-based, time excluded).
        column: usize,
        /// What went wrong.
        source: Box<GcvError>,
    },
}

/// Half order `m` of a supported degree `2m - 1`.
pub(crate) fn check_degree(degree: usize) -> Result<usize, GcvError> {
    if degree % 2 == 1 && degree < 2 * MAX_HALF_ORDER {
        Ok(degree.div_ceil(2))
    } else {
        Err(GcvError::InvalidDegree(degree))
    }
}

/// Knots finite and strictly increasing.
pub(crate) fn check_knots(x: &[f64]) -> Result<(), GcvError> {
    for (index, &value) in x.iter().enumerate() {
        if !value.is_finite() {
            return Err(GcvError::NotFinite {
                what: "x",
                index,
                value,
            });
        }
        if index > 0 && value <= x[index - 1] {
            return Err(GcvError::NotIncreasing {
                index,
                value,
                previous: x[index - 1],
            });
        }
    }
    Ok(())
}

/// A natural spline of odd degree in GCVSPL's representation.
#[derive(Debug, Clone, PartialEq)]
pub struct Spline {
    degree: usize,
    x: Vec<f64>,
    coefficients: Vec<f64>,
    stats: FitStats,
}

impl Spline {
    /// Fit a spline of degree `degree` (1, 3, 5, 7) to samples `y` at knots
    /// `x`, with optional weights (1 when `None`), choosing the smoothing
    /// parameter by `mode`. `FitMode::ErrorVariance(0.0)` interpolates.
    pub fn fit(
        degree: usize,
        x: &[f64],
        y: &[f64],
        weights: Option<&[f64]>,
        mode: FitMode,
    ) -> Result<Self, GcvError> {
        if y.len() != x.len() {
            return Err(GcvError::LengthMismatch {
                what: "y",
                got: y.len(),
                expected: x.len(),
            });
        }
        Fitter::new(degree, x, weights)?.fit(y, mode)
    }

    /// A spline from known coefficients, like Simbody's `Spline_(degree, x,
    /// coefficients)`. The statistics are left at zero.
    pub fn from_coefficients(
        degree: usize,
        x: Vec<f64>,
        coefficients: Vec<f64>,
    ) -> Result<Self, GcvError> {
        let m = check_degree(degree)?;
        if x.len() < 2 * m {
            return Err(GcvError::TooFewPoints {
                got: x.len(),
                need: 2 * m,
                degree,
            });
        }
        check_knots(&x)?;
        if coefficients.len() != x.len() {
            return Err(GcvError::LengthMismatch {
                what: "coefficients",
                got: coefficients.len(),
                expected: x.len(),
            });
        }
        Ok(Self {
            degree,
            x,
            coefficients,
            stats: FitStats::default(),
        })
    }

    /// Degree `2m - 1`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Knots.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// GCVSPL coefficients (Simbody's "control point values").
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    /// Statistics of the fit that produced this spline.
    pub fn stats(&self) -> &FitStats {
        &self.stats
    }

    /// Smallest knot.
    pub fn min_x(&self) -> f64 {
        self.x[0]
    }

    /// Largest knot.
    pub fn max_x(&self) -> f64 {
        self.x[self.x.len() - 1]
    }

    /// Value at `t`.
    pub fn eval(&self, t: f64) -> f64 {
        self.derivative(t, 0)
    }

    /// Derivative of order `order` at `t` (0 is the value). Orders above the
    /// degree are zero, as SPLDER returns.
    pub fn derivative(&self, t: f64, order: usize) -> f64 {
        eval::splder(
            order,
            self.degree.div_ceil(2),
            &self.x,
            &self.coefficients,
            t,
        )
    }

    /// Value, first and second derivative at `t`.
    pub fn eval3(&self, t: f64) -> [f64; 3] {
        [0, 1, 2].map(|order| self.derivative(t, order))
    }
}

/// Value, first and second derivative at `x` of an OpenSim `GCVSpline`
/// function, from its stored half order, knots and coefficients, as
/// `GCVSpline::calcValue`/`calcDerivative` evaluate them (SPLDER of degree
/// `2 * half_order - 1`). Stored data that GCVSPL could not evaluate (half
/// order outside 1..=4, a coefficient count different from the knot count,
/// fewer than `2 * half_order` knots) gives NaN; [`opensim_coefficients`]
/// builds consistent data.
///
/// OpenSim refits the coefficients from the knots and the error variance
/// when it first evaluates the function, ignoring those in the file; readers
/// should refit on load ([`opensim_coefficients`]) to reproduce that.
pub fn eval_stored(half_order: usize, knots: &[f64], coefficients: &[f64], x: f64) -> [f64; 3] {
    let m = half_order;
    if !(1..=MAX_HALF_ORDER).contains(&m)
        || knots.len() < 2 * m
        || coefficients.len() != knots.len()
    {
        return [f64::NAN; 3];
    }
    [0, 1, 2].map(|order| eval::splder(order, m, knots, coefficients, x))
}

/// The coefficients of an OpenSim `GCVSpline` fitted as
/// `GCVSpline::createSimTKFunction` does: unit weights, GCV when
/// `error_variance < 0`, else the error-variance mode.
pub fn opensim_coefficients(
    half_order: usize,
    error_variance: f64,
    x: &[f64],
    y: &[f64],
) -> Result<Vec<f64>, GcvError> {
    let degree = (2 * half_order).saturating_sub(1);
    let mode = if error_variance < 0.0 {
        FitMode::Gcv
    } else {
        FitMode::ErrorVariance(error_variance)
    };
    Ok(Spline::fit(degree, x, y, None, mode)?.coefficients)
}

//! OpenSim's function classes, with analytic first and second derivatives.
//!
//! Joint transform axes, coupler constraints, moving path points and
//! prescribed motions are driven by these. Evaluation matches OpenSim's
//! (`OpenSim/Common/SimmSpline.cpp`, `PiecewiseLinearFunction.cpp`,
//! `PolynomialFunction.h`, `GCVSpline.cpp`, `MultiplierFunction.cpp`).

use msk_signal::gcvspl::{self, GcvError};

/// A function of one or more arguments, as read from an `.osim`.
///
/// Construction goes through the constructors (`Function::simm_spline` etc.)
/// so that spline coefficients are computed once, on load.
#[derive(Debug, Clone, PartialEq)]
pub enum Function {
    /// `Constant`: the same value for every argument.
    Constant(f64),
    /// `LinearFunction`: `slope * x + intercept`.
    Linear {
        /// Slope.
        slope: f64,
        /// Intercept.
        intercept: f64,
    },
    /// `PolynomialFunction`: coefficients highest power first, as written in XML.
    Polynomial(Vec<f64>),
    /// `SimmSpline` (and the old `NaturalCubicSpline`): SIMM/FMM cubic spline.
    SimmSpline(CubicSpline),
    /// `PiecewiseLinearFunction`.
    PiecewiseLinear(Knots),
    /// `PiecewiseConstantFunction`.
    PiecewiseConstant(Knots),
    /// `GCVSpline`: Woltring's GCVSPL spline of degree `2 * half_order - 1`.
    GcvSpline(GcvSpline),
    /// `MultiplierFunction`: `scale * f(x)`.
    Multiplier {
        /// Inner function.
        function: Box<Function>,
        /// Scale factor.
        scale: f64,
    },
    /// `StepFunction`: smooth step from `start_value` at `start_time` to
    /// `end_value` at `end_time`.
    Step {
        /// Start of the transition.
        start_time: f64,
        /// End of the transition.
        end_time: f64,
        /// Value before the transition.
        start_value: f64,
        /// Value after the transition.
        end_value: f64,
    },
    /// `Sine`: `amplitude * sin(omega * x + phase) + offset`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency.
        omega: f64,
        /// Phase.
        phase: f64,
        /// Offset.
        offset: f64,
    },
}

/// Knots of a tabulated function (`x` strictly increasing).
#[derive(Debug, Clone, PartialEq)]
pub struct Knots {
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

/// A cubic spline in SIMM form: on `[x[k], x[k+1]]`,
/// `y[k] + dx (b[k] + dx (c[k] + dx d[k]))`.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    /// Knots as read.
    pub knots: Knots,
    /// Linear coefficients.
    pub b: Vec<f64>,
    /// Quadratic coefficients.
    pub c: Vec<f64>,
    /// Cubic coefficients.
    pub d: Vec<f64>,
}

/// A GCVSPL spline as stored in an `.osim` (`half_order`, `error_variance`,
/// knots, weights, and the fitted coefficients).
#[derive(Debug, Clone, PartialEq)]
pub struct GcvSpline {
    /// Half order m; the degree is `2m - 1`.
    pub half_order: usize,
    /// Error variance used for the fit (0 = interpolation).
    pub error_variance: f64,
    /// Knots.
    pub knots: Knots,
    /// Weights, one per knot.
    pub weights: Vec<f64>,
    /// Spline coefficients, one per knot.
    pub coefficients: Vec<f64>,
}

impl GcvSpline {
    /// An OpenSim `GCVSpline` fitted as `GCVSpline::createSimTKFunction`
    /// does: unit weights, GCV when `error_variance < 0`, else the
    /// error-variance mode.
    pub fn fit(
        half_order: usize,
        error_variance: f64,
        x: Vec<f64>,
        y: Vec<f64>,
    ) -> Result<Self, GcvError> {
        let coefficients = gcvspl::opensim_coefficients(half_order, error_variance, &x, &y)?;
        let weights = vec![1.0; x.len()];
        Ok(Self {
            half_order,
            error_variance,
            knots: Knots { x, y },
            weights,
            coefficients,
        })
    }

    /// Recompute the coefficients from the knots and error variance, as
    /// OpenSim does before first evaluating a stored `GCVSpline`.
    pub fn refit(&mut self) -> Result<(), GcvError> {
        self.coefficients = gcvspl::opensim_coefficients(
            self.half_order,
            self.error_variance,
            &self.knots.x,
            &self.knots.y,
        )?;
        Ok(())
    }

    /// Value, first and second derivative at `x` from the stored half order,
    /// knots and coefficients ([`gcvspl::eval_stored`]; NaN for data GCVSPL
    /// cannot evaluate).
    pub fn eval(&self, x: f64) -> [f64; 3] {
        gcvspl::eval_stored(self.half_order, &self.knots.x, &self.coefficients, x)
    }
}

/// TINY_NUMBER of `SimmMacros.h`: the smallest knot spacing SimmSpline uses.
const TINY_NUMBER: f64 = 1e-7;
/// ROUNDOFF_ERROR of `SimmMacros.h`: end points closer than this return the end value.
const ROUNDOFF_ERROR: f64 = 2e-13;

/// Why a function could not be built from its data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FunctionError {
    /// `x` and `y` differ in length, or are too short.
    #[error("x has {x} values and y has {y}; need equal counts of at least {min}")]
    KnotCount {
        /// Count of x values.
        x: usize,
        /// Count of y values.
        y: usize,
        /// Minimum required.
        min: usize,
    },
    /// `x` is not increasing.
    #[error("x values must increase (x[{index}] = {value} follows {previous})")]
    NotIncreasing {
        /// Index of the offending knot.
        index: usize,
        /// Its value.
        value: f64,
        /// The previous value.
        previous: f64,
    },
    /// A knot is not finite.
    #[error("knot {index} is not finite")]
    NotFinite {
        /// Index of the offending knot.
        index: usize,
    },
    /// Other invalid data.
    #[error("{0}")]
    Invalid(String),
}

impl Knots {
    /// Validate and build knots; `min` is the smallest allowed count.
    pub fn new(x: Vec<f64>, y: Vec<f64>, min: usize) -> Result<Self, FunctionError> {
        if x.len() != y.len() || x.len() < min {
            return Err(FunctionError::KnotCount {
                x: x.len(),
                y: y.len(),
                min,
            });
        }
        for (i, (&xi, &yi)) in x.iter().zip(&y).enumerate() {
            if !xi.is_finite() || !yi.is_finite() {
                return Err(FunctionError::NotFinite { index: i });
            }
            if i > 0 && xi < x[i - 1] {
                return Err(FunctionError::NotIncreasing {
                    index: i,
                    value: xi,
                    previous: x[i - 1],
                });
            }
        }
        Ok(Self { x, y })
    }

    /// The segment k with `x[k] <= t <= x[k+1]` (clamped to the ends).
    fn segment(&self, t: f64) -> usize {
        let n = self.x.len();
        if n < 2 || t <= self.x[0] {
            return 0;
        }
        if t >= self.x[n - 1] {
            return n - 2;
        }
        // partition_point gives the first knot greater than t.
        let k = self.x.partition_point(|&xi| xi <= t);
        k.saturating_sub(1).min(n - 2)
    }
}

impl CubicSpline {
    /// Fit SIMM's cubic spline (`SimmSpline::calcCoefficients`, the
    /// Forsythe-Malcolm-Moler `spline` routine; not a natural spline).
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, FunctionError> {
        let knots = Knots::new(x, y, 2)?;
        let (x, y) = (&knots.x, &knots.y);
        let n = x.len();
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        if n == 2 {
            let slope = (y[1] - y[0]) / (x[1] - x[0]).max(TINY_NUMBER);
            b.fill(slope);
            return Ok(Self { knots, b, c, d });
        }
        let nm1 = n - 1;
        d[0] = (x[1] - x[0]).max(TINY_NUMBER);
        c[1] = (y[1] - y[0]) / d[0];
        for i in 1..nm1 {
            d[i] = (x[i + 1] - x[i]).max(TINY_NUMBER);
            b[i] = 2.0 * (d[i - 1] + d[i]);
            c[i + 1] = (y[i + 1] - y[i]) / d[i];
            c[i] = c[i + 1] - c[i];
        }
        b[0] = -d[0];
        b[nm1] = -d[n - 2];
        c[0] = 0.0;
        c[nm1] = 0.0;
        if n > 3 {
            let d31 = (x[3] - x[1]).max(TINY_NUMBER);
            let d20 = (x[2] - x[0]).max(TINY_NUMBER);
            let d1 = (x[nm1] - x[n - 3]).max(TINY_NUMBER);
            let d2 = (x[n - 2] - x[n - 4]).max(TINY_NUMBER);
            let d30 = (x[3] - x[0]).max(TINY_NUMBER);
            let d3 = (x[nm1] - x[n - 4]).max(TINY_NUMBER);
            c[0] = c[2] / d31 - c[1] / d20;
            c[nm1] = c[n - 2] / d1 - c[n - 3] / d2;
            c[0] = c[0] * d[0] * d[0] / d30;
            c[nm1] = -c[nm1] * d[n - 2] * d[n - 2] / d3;
        }
        for i in 1..n {
            let t = d[i - 1] / b[i - 1];
            b[i] -= t * d[i - 1];
            c[i] -= t * c[i - 1];
        }
        c[nm1] /= b[nm1];
        for i in (0..nm1).rev() {
            c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
        }
        b[nm1] = (y[nm1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[nm1]);
        for i in 0..nm1 {
            b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
            d[i] = (c[i + 1] - c[i]) / d[i];
            c[i] *= 3.0;
        }
        c[nm1] *= 3.0;
        d[nm1] = d[n - 2];
        Ok(Self { knots, b, c, d })
    }

    /// Value and first two derivatives at `t`, as `SimmSpline::calcValue`
    /// and `calcDerivative` compute them (linear extrapolation outside).
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let x = &self.knots.x;
        let y = &self.knots.y;
        let n = x.len();
        if t < x[0] {
            return [y[0] + (t - x[0]) * self.b[0], self.b[0], 0.0];
        }
        if t > x[n - 1] {
            return [
                y[n - 1] + (t - x[n - 1]) * self.b[n - 1],
                self.b[n - 1],
                0.0,
            ];
        }
        if (t - x[0]).abs() < ROUNDOFF_ERROR {
            return [y[0], self.b[0], 2.0 * self.c[0]];
        }
        if (t - x[n - 1]).abs() < ROUNDOFF_ERROR {
            let k = n - 1;
            return [y[k], self.b[k], 2.0 * self.c[k]];
        }
        let k = self.knots.segment(t);
        let dx = t - x[k];
        let (b, c, d) = (self.b[k], self.c[k], self.d[k]);
        [
            y[k] + dx * (b + dx * (c + dx * d)),
            b + dx * (2.0 * c + 3.0 * dx * d),
            2.0 * c + 6.0 * dx * d,
        ]
    }
}

impl Function {
    /// `SimmSpline` through the knots.
    pub fn simm_spline(x: Vec<f64>, y: Vec<f64>) -> Result<Self, FunctionError> {
        CubicSpline::new(x, y).map(Self::SimmSpline)
    }

    /// `PiecewiseLinearFunction` through the knots.
    pub fn piecewise_linear(x: Vec<f64>, y: Vec<f64>) -> Result<Self, FunctionError> {
        Knots::new(x, y, 2).map(Self::PiecewiseLinear)
    }

    /// `PiecewiseConstantFunction` on the knots.
    pub fn piecewise_constant(x: Vec<f64>, y: Vec<f64>) -> Result<Self, FunctionError> {
        Knots::new(x, y, 1).map(Self::PiecewiseConstant)
    }

    /// The identity `LinearFunction` (slope 1, intercept 0).
    pub fn identity() -> Self {
        Self::Linear {
            slope: 1.0,
            intercept: 0.0,
        }
    }

    /// Value, first and second derivative with respect to the (first) argument.
    pub fn eval(&self, x: f64) -> [f64; 3] {
        match self {
            Self::Constant(c) => [*c, 0.0, 0.0],
            Self::Linear { slope, intercept } => [slope * x + intercept, *slope, 0.0],
            Self::Polynomial(coefficients) => {
                // Horner on value and both derivatives together.
                let (mut f, mut df, mut ddf) = (0.0, 0.0, 0.0);
                for &c in coefficients {
                    ddf = ddf * x + 2.0 * df;
                    df = df * x + f;
                    f = f * x + c;
                }
                [f, df, ddf]
            }
            Self::SimmSpline(s) => s.eval(x),
            Self::PiecewiseLinear(k) => {
                let n = k.x.len();
                let i = k.segment(x);
                let dx = (k.x[i + 1] - k.x[i]).max(f64::MIN_POSITIVE);
                let slope = (k.y[i + 1] - k.y[i]) / dx;
                let _ = n;
                [k.y[i] + slope * (x - k.x[i]), slope, 0.0]
            }
            Self::PiecewiseConstant(k) => {
                // OpenSim returns the value of the knot at or after x
                // (PiecewiseConstantFunction::calcValue); end values outside.
                let i = k.x.partition_point(|&xi| xi < x).min(k.x.len() - 1);
                [k.y[i], 0.0, 0.0]
            }
            Self::GcvSpline(s) => s.eval(x),
            Self::Multiplier { function, scale } => {
                let [f, df, ddf] = function.eval(x);
                [scale * f, scale * df, scale * ddf]
            }
            Self::Step {
                start_time,
                end_time,
                start_value,
                end_value,
            } => step(x, *start_time, *end_time, *start_value, *end_value),
            Self::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                let arg = omega * x + phase;
                [
                    amplitude * arg.sin() + offset,
                    amplitude * omega * arg.cos(),
                    -amplitude * omega * omega * arg.sin(),
                ]
            }
        }
    }

    /// Value only.
    pub fn value(&self, x: f64) -> f64 {
        self.eval(x)[0]
    }

    /// Whether this is `LinearFunction` with slope +1 or -1 (the test
    /// OpenSim uses to call a coordinate rotational or translational).
    pub fn is_unit_linear(&self) -> bool {
        matches!(self, Self::Linear { slope, .. } if (slope.abs() - 1.0).abs() < 1e-12)
    }
}

/// `StepFunction`: SimTK::Function::Step's quintic smooth step.
fn step(x: f64, t0: f64, t1: f64, y0: f64, y1: f64) -> [f64; 3] {
    if x <= t0 {
        return [y0, 0.0, 0.0];
    }
    if x >= t1 {
        return [y1, 0.0, 0.0];
    }
    let width = t1 - t0;
    let u = (x - t0) / width;
    let dy = y1 - y0;
    let s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
    let ds = 30.0 * u * u * (1.0 - u) * (1.0 - u);
    let dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u);
    [y0 + dy * s, dy * ds / width, dy * dds / (width * width)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn finite_difference(f: &Function, x: f64) -> (f64, f64) {
        let h = 1e-5;
        let d1 = (f.value(x + h) - f.value(x - h)) / (2.0 * h);
        let d2 = (f.value(x + h) - 2.0 * f.value(x) + f.value(x - h)) / (h * h);
        (d1, d2)
    }

    #[test]
    fn simm_spline_interpolates_and_differentiates() {
        let x = vec![0.0, 0.3, 0.7, 1.2, 2.0, 2.5];
        let y: Vec<f64> = x.iter().map(|v: &f64| v.sin()).collect();
        let f = Function::simm_spline(x.clone(), y.clone()).unwrap();
        for (xi, yi) in x.iter().zip(&y) {
            assert!((f.value(*xi) - yi).abs() < 1e-14);
        }
        for t in [0.1, 0.5, 1.0, 1.7, 2.3] {
            let [_, d1, d2] = f.eval(t);
            let (n1, n2) = finite_difference(&f, t);
            assert!((d1 - n1).abs() < 1e-8, "{d1} {n1}");
            assert!((d2 - n2).abs() < 1e-4, "{d2} {n2}");
        }
        // Linear extrapolation outside the knots.
        let [v, d1, d2] = f.eval(3.0);
        let [v_end, d_end, _] = f.eval(2.5);
        assert!((v - (v_end + 0.5 * d_end)).abs() < 1e-12);
        assert_eq!((d1, d2), (d_end, 0.0));
    }

    #[test]
    fn simm_spline_reproduces_a_cubic_exactly() {
        // FMM end conditions match third derivatives, so a cubic is exact.
        let x: Vec<f64> = (0..7).map(|i| f64::from(i) * 0.5).collect();
        let cubic = |t: f64| 1.0 - 2.0 * t + 0.5 * t * t + 0.25 * t * t * t;
        let y: Vec<f64> = x.iter().map(|&t| cubic(t)).collect();
        let f = Function::simm_spline(x, y).unwrap();
        for t in [0.1, 0.77, 1.9, 2.95] {
            assert!((f.value(t) - cubic(t)).abs() < 1e-12);
        }
    }

    #[test]
    fn polynomial_highest_power_first() {
        let f = Function::Polynomial(vec![2.0, -3.0, 1.0]); // 2x^2 - 3x + 1
        assert_eq!(f.eval(2.0), [3.0, 5.0, 4.0]);
    }

    #[test]
    fn multiplier_scales_derivatives() {
        let f = Function::Multiplier {
            function: Box::new(Function::Linear {
                slope: 2.0,
                intercept: 1.0,
            }),
            scale: 3.0,
        };
        assert_eq!(f.eval(1.0), [9.0, 6.0, 0.0]);
    }

    #[test]
    fn step_is_smooth_and_reaches_its_ends() {
        let f = Function::Step {
            start_time: 1.0,
            end_time: 2.0,
            start_value: -1.0,
            end_value: 3.0,
        };
        assert_eq!(f.value(0.5), -1.0);
        assert_eq!(f.value(2.5), 3.0);
        assert!((f.value(1.5) - 1.0).abs() < 1e-14);
        let (n1, n2) = finite_difference(&f, 1.3);
        let [_, d1, d2] = f.eval(1.3);
        assert!((d1 - n1).abs() < 1e-7 && (d2 - n2).abs() < 1e-3);
    }

    #[test]
    fn bad_knots_are_rejected() {
        assert!(matches!(
            Function::simm_spline(vec![0.0, 2.0, 1.0], vec![0.0; 3]),
            Err(FunctionError::NotIncreasing { index: 2, .. })
        ));
        assert!(matches!(
            Function::simm_spline(vec![0.0], vec![0.0, 1.0]),
            Err(FunctionError::KnotCount { .. })
        ));
    }
}

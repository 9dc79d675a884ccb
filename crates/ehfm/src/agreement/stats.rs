//! The trend line y = a x with its slope interval, and ICC(A,1) with
//! tasks as rows.

use msk_normalize::error::NormalizeError;
use msk_normalize::icc::{icc_a1, Icc};
use msk_normalize::stats::{trend_through_origin, Trend};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A trend line y = a x with the (1 - alpha) interval of its slope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrendLine {
    /// Slope, its standard error (n - 1 df), test against 1, uncentred R².
    pub trend: Trend,
    /// `slope -+ t_{1 - alpha/2, n - 1} stderr`.
    pub ci: [f64; 2],
    /// Whether the interval excludes 1 (the slope differs from 1).
    pub differs_from_one: bool,
}

fn invalid(what: &str, message: String) -> NormalizeError {
    NormalizeError::InvalidInput {
        what: what.into(),
        message,
    }
}

pub(super) fn check_alpha(alpha: f64) -> Result<(), NormalizeError> {
    if alpha > 0.0 && alpha < 1.0 {
        Ok(())
    } else {
        Err(invalid(
            "confidence interval",
            format!("alpha must be in (0, 1), got {alpha}"),
        ))
    }
}

/// Fits y = a x and the slope's (1 - alpha) t interval.
pub fn trend_line(x: &[f64], y: &[f64], alpha: f64) -> Result<TrendLine, NormalizeError> {
    check_alpha(alpha)?;
    let trend = trend_through_origin(x, y)?;
    // trend_through_origin needs 3 points, so df >= 2 and the quantile exists.
    let df = (trend.n - 1) as f64;
    let q = StudentsT::new(0.0, 1.0, df)
        .map_err(|e| invalid("trend", e.to_string()))?
        .inverse_cdf(1.0 - 0.5 * alpha);
    let h = q * trend.slope_stderr;
    let ci = [trend.slope - h, trend.slope + h];
    Ok(TrendLine {
        trend,
        ci,
        differs_from_one: ci[0] > 1.0 || ci[1] < 1.0,
    })
}

/// ICC(A,1) of `values[task][approach]`: tasks as subjects (rows),
/// approaches as raters (columns), with a (1 - alpha) interval.
pub fn icc_across_tasks(values: &[Vec<f64>], alpha: f64) -> Result<Icc, NormalizeError> {
    let k = values.first().map_or(0, Vec::len);
    let raters: Vec<Vec<f64>> = (0..k)
        .map(|j| {
            values
                .iter()
                .map(|row| row.get(j).copied().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    icc_a1(&raters, alpha)
}

//! Pearson correlation, least-squares lines and y = a x trends.
//!
//! These follow SciPy's `pearsonr` and `linregress` (same estimators, same
//! two-sided p-values from Student's t) and, for the trend through the
//! origin, the ordinary least-squares model without a constant (the "trend
//! line with intercept 0" of D-SI.6 and D-SI.7).

use crate::error::{at_least, finite, same_len, NormalizeError, Result};
use crate::special::t_two_sided_p;
use serde::Serialize;

/// Pearson's product-moment correlation with its two-sided p-value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pearson {
    /// Correlation coefficient r.
    pub r: f64,
    /// Two-sided p-value of H0: r = 0 (t distribution with n - 2 df).
    pub p: f64,
    /// Number of pairs.
    pub n: usize,
}

/// Mean of a slice.
pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Centred sums of squares and cross products: (Sxx, Syy, Sxy).
fn centred_sums(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let (mx, my) = (mean(x), mean(y));
    let mut sxx = 0.0;
    let mut syy = 0.0;
    let mut sxy = 0.0;
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    (sxx, syy, sxy)
}

fn check_pairs(what: &str, x: &[f64], y: &[f64], needed: usize) -> Result<()> {
    same_len(&format!("{what}: x and y"), x, y)?;
    at_least(what, x.len(), needed)?;
    finite(&format!("{what}: x"), x)?;
    finite(&format!("{what}: y"), y)
}

/// Pearson r between `x` and `y` and its two-sided p-value.
///
/// Needs at least three pairs (with two, r is always ±1 and p undefined)
/// and non-constant x and y.
pub fn pearson(x: &[f64], y: &[f64]) -> Result<Pearson> {
    check_pairs("pearson", x, y, 3)?;
    let (sxx, syy, sxy) = centred_sums(x, y);
    if sxx == 0.0 || syy == 0.0 {
        return Err(NormalizeError::invalid(
            "pearson",
            "x or y is constant, the correlation is undefined",
        ));
    }
    let r = (sxy / (sxx.sqrt() * syy.sqrt())).clamp(-1.0, 1.0);
    let n = x.len();
    let df = (n - 2) as f64;
    let p = if r.abs() == 1.0 {
        0.0
    } else {
        t_two_sided_p(r * (df / ((1.0 - r) * (1.0 + r))).sqrt(), df)
    };
    Ok(Pearson { r, p, n })
}

/// Least-squares line y = slope x + intercept, as SciPy's `linregress`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LinearFit {
    /// Slope a.
    pub slope: f64,
    /// Intercept b.
    pub intercept: f64,
    /// Pearson r between x and y.
    pub r: f64,
    /// Coefficient of determination, r².
    pub r_squared: f64,
    /// Two-sided p-value of H0: slope = 0 (the significance of the regression).
    pub p: f64,
    /// Standard error of the slope.
    pub slope_stderr: f64,
    /// Standard error of the intercept.
    pub intercept_stderr: f64,
    /// Number of points.
    pub n: usize,
}

/// Fits y = a x + b by least squares (needs three points and non-constant x).
pub fn linregress(x: &[f64], y: &[f64]) -> Result<LinearFit> {
    check_pairs("linear fit", x, y, 3)?;
    let (sxx, syy, sxy) = centred_sums(x, y);
    if sxx == 0.0 {
        return Err(NormalizeError::invalid(
            "linear fit",
            "x is constant, the slope is undefined",
        ));
    }
    let n = x.len();
    let slope = sxy / sxx;
    let intercept = mean(y) - slope * mean(x);
    let r = if syy == 0.0 {
        0.0
    } else {
        (sxy / (sxx.sqrt() * syy.sqrt())).clamp(-1.0, 1.0)
    };
    let df = (n - 2) as f64;
    // SciPy's formulas: stderr from r so that a perfect fit gives exactly 0.
    let slope_stderr = ((1.0 - r * r) * syy / sxx / df).max(0.0).sqrt();
    let sum_x2: f64 = x.iter().map(|v| v * v).sum();
    let intercept_stderr = slope_stderr * (sum_x2 / n as f64).sqrt();
    let p = if r.abs() == 1.0 {
        0.0
    } else {
        t_two_sided_p(r * (df / ((1.0 - r) * (1.0 + r))).sqrt(), df)
    };
    Ok(LinearFit {
        slope,
        intercept,
        r,
        r_squared: r * r,
        p,
        slope_stderr,
        intercept_stderr,
        n,
    })
}

/// A trend line through the origin, y = a x, with the slope tested against 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Trend {
    /// Slope a = Σxy / Σx².
    pub slope: f64,
    /// Standard error of the slope, sqrt(SSE / (n - 1) / Σx²).
    pub slope_stderr: f64,
    /// t statistic of H0: a = 1.
    pub t_vs_one: f64,
    /// Two-sided p-value of H0: a = 1 (n - 1 df).
    pub p_vs_one: f64,
    /// Uncentred R² = 1 - SSE / Σy², the usual figure for a zero-intercept model.
    pub r_squared: f64,
    /// Number of points.
    pub n: usize,
}

/// Fits y = a x (D-SI.7) and tests whether the slope differs from 1.
pub fn trend_through_origin(x: &[f64], y: &[f64]) -> Result<Trend> {
    check_pairs("trend", x, y, 3)?;
    let sxx: f64 = x.iter().map(|v| v * v).sum();
    if sxx == 0.0 {
        return Err(NormalizeError::invalid("trend", "x is all zeros"));
    }
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| a * b).sum();
    let syy: f64 = y.iter().map(|v| v * v).sum();
    let slope = sxy / sxx;
    let sse: f64 = x.iter().zip(y).map(|(a, b)| (b - slope * a).powi(2)).sum();
    let n = x.len();
    let df = (n - 1) as f64;
    let slope_stderr = (sse / df / sxx).sqrt();
    let t_vs_one = (slope - 1.0) / slope_stderr;
    let p_vs_one = if slope_stderr == 0.0 {
        if slope == 1.0 {
            1.0
        } else {
            0.0
        }
    } else {
        t_two_sided_p(t_vs_one, df)
    };
    Ok(Trend {
        slope,
        slope_stderr,
        t_vs_one,
        p_vs_one,
        r_squared: if syy == 0.0 { 1.0 } else { 1.0 - sse / syy },
        n,
    })
}

/// The uncertainty limit of D-SI.7: a safety threshold divided by the
/// largest slope among trend lines (3400 N / 1.08 = 3148 N).
pub fn uncertainty_limit(threshold: f64, slopes: &[f64]) -> Result<f64> {
    at_least("uncertainty limit: slopes", slopes.len(), 1)?;
    finite("uncertainty limit: slopes", slopes)?;
    let max = slopes.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if max <= 0.0 {
        return Err(NormalizeError::invalid(
            "uncertainty limit",
            format!("the largest slope is {max}, expected a positive slope"),
        ));
    }
    Ok(threshold / max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perfect_line_has_r_one_and_p_zero() {
        let x = [1.0, 2.0, 3.0, 4.0];
        let y = [3.0, 5.0, 7.0, 9.0];
        let f = linregress(&x, &y).unwrap();
        assert!((f.slope - 2.0).abs() < 1e-15 && (f.intercept - 1.0).abs() < 1e-14);
        assert!(f.p < 1e-12);
        assert!((pearson(&x, &y).unwrap().r - 1.0).abs() < 1e-15);
    }

    #[test]
    fn thesis_uncertainty_limit() {
        let l = uncertainty_limit(3400.0, &[1.06, 1.08, 1.02]).unwrap();
        assert_eq!(l.round(), 3148.0);
    }

    #[test]
    fn two_points_are_rejected() {
        assert!(matches!(
            pearson(&[1.0, 2.0], &[2.0, 1.0]),
            Err(NormalizeError::TooFewPoints { .. })
        ));
    }
}

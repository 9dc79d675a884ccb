//! Body-weight normalization of spinal forces (chapter 5.3.2, appendix
//! C-SI.1, D-SI.4) and the thesis's success test of a normalization.
//!
//! Four techniques, with y the spinal force and x the body weight:
//!
//! | name  | model       | normalized value |
//! |-------|-------------|------------------|
//! | BWDN  | y = a x     | y / x            |
//! | SDN   | y = a y_std | y / y_std (standing force of the same subject) |
//! | BWON  | y = a x + b | (y - b) / x      |
//! | BWPCN | y = a x^b   | y / x^b          |
//!
//! A normalization is deemed successful when the normalized values are
//! not significantly correlated with body weight (Pearson, p >= 0.05).

use crate::error::{finite, same_len, NormalizeError, Result};
use crate::fit::{power_fit, power_fit_loglog};
use crate::stats::{linregress, pearson, Pearson};
use serde::Serialize;

/// Significance level of the success test (chapter 5.3.2).
pub const ALPHA: f64 = 0.05;

/// BWDN: y / x.
pub fn bwdn(y: &[f64], x: &[f64]) -> Result<Vec<f64>> {
    check_divisor("BWDN", y, x, "body weight")?;
    Ok(y.iter().zip(x).map(|(y, x)| y / x).collect())
}

/// SDN: y divided by the standing force of the same subject.
pub fn sdn(y: &[f64], standing: &[f64]) -> Result<Vec<f64>> {
    check_divisor("SDN", y, standing, "standing force")?;
    Ok(y.iter().zip(standing).map(|(y, s)| y / s).collect())
}

/// BWON: (y - b) / x with one offset b for all subjects.
pub fn bwon(y: &[f64], x: &[f64], b: f64) -> Result<Vec<f64>> {
    check_divisor("BWON", y, x, "body weight")?;
    Ok(y.iter().zip(x).map(|(y, x)| (y - b) / x).collect())
}

/// BWON with one offset per value (a dynamic trial: b from the flexion angle).
pub fn bwon_per_instant(y: &[f64], x: f64, b: &[f64]) -> Result<Vec<f64>> {
    same_len("BWON: forces and offsets", y, b)?;
    positive_scalar("BWON", x)?;
    finite("BWON: forces", y)?;
    Ok(y.iter().zip(b).map(|(y, b)| (y - b) / x).collect())
}

/// BWPCN: y / x^b.
pub fn bwpcn(y: &[f64], x: &[f64], b: f64) -> Result<Vec<f64>> {
    check_divisor("BWPCN", y, x, "body weight")?;
    if let Some(i) = x.iter().position(|&v| v <= 0.0) {
        return Err(NormalizeError::invalid(
            "BWPCN",
            format!("body weight must be positive, found {} at index {i}", x[i]),
        ));
    }
    Ok(y.iter().zip(x).map(|(y, x)| y / x.powf(b)).collect())
}

fn positive_scalar(what: &str, x: f64) -> Result<()> {
    if !(x.is_finite() && x > 0.0) {
        return Err(NormalizeError::invalid(
            what,
            format!("body weight must be a positive number, got {x}"),
        ));
    }
    Ok(())
}

fn check_divisor(what: &str, y: &[f64], d: &[f64], name: &str) -> Result<()> {
    same_len(&format!("{what}: forces and {name}"), y, d)?;
    finite(&format!("{what}: forces"), y)?;
    finite(&format!("{what}: {name}"), d)?;
    if let Some(i) = d.iter().position(|&v| v == 0.0) {
        return Err(NormalizeError::invalid(
            what,
            format!("{name} is zero at index {i}, cannot divide"),
        ));
    }
    Ok(())
}

/// The four techniques, and the log-log variant of BWPCN.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Method {
    /// No normalization (the "Raw Data" column of tables C.1 to C.5).
    Raw,
    /// Body-weight division.
    Bwdn,
    /// Standing division.
    Sdn,
    /// Body-weight offset normalization, b from y = a x + b.
    Bwon,
    /// Body-weight power-curve normalization, b from nonlinear least squares.
    Bwpcn,
    /// BWPCN with b from the log-log method (C-SI.1).
    BwpcnLogLog,
}

impl Method {
    /// The name the thesis uses.
    pub fn name(self) -> &'static str {
        match self {
            Method::Raw => "Raw",
            Method::Bwdn => "BWDN",
            Method::Sdn => "SDN",
            Method::Bwon => "BWON",
            Method::Bwpcn => "BWPCN",
            Method::BwpcnLogLog => "BWPCN-loglog",
        }
    }
}

/// The outcome of normalizing one task's forces across subjects.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// The technique.
    pub method: Method,
    /// The coefficient used (b for BWON/BWPCN), None for the others.
    pub coefficient: Option<f64>,
    /// Normalized values, one per subject.
    pub normalized: Vec<f64>,
    /// Correlation between normalized values and body weight.
    pub correlation: Pearson,
    /// True when p >= 0.05: no significant correlation remains.
    pub success: bool,
}

/// Normalizes forces `y` of subjects with body weights `x` and tests the result.
///
/// BWON and BWPCN fit their coefficient to the same data, as chapter 5 did;
/// SDN needs the standing forces of the same subjects.
pub fn normalize_and_test(
    method: Method,
    x: &[f64],
    y: &[f64],
    standing: Option<&[f64]>,
) -> Result<Outcome> {
    let (normalized, coefficient) = match method {
        Method::Raw => (y.to_vec(), None),
        Method::Bwdn => (bwdn(y, x)?, None),
        Method::Sdn => {
            let s = standing.ok_or_else(|| {
                NormalizeError::invalid("SDN", "needs the standing forces of the same subjects")
            })?;
            (sdn(y, s)?, None)
        }
        Method::Bwon => {
            let b = linregress(x, y)?.intercept;
            (bwon(y, x, b)?, Some(b))
        }
        Method::Bwpcn => {
            let b = power_fit(x, y)?.b;
            (bwpcn(y, x, b)?, Some(b))
        }
        Method::BwpcnLogLog => {
            let b = power_fit_loglog(x, y)?.b;
            (bwpcn(y, x, b)?, Some(b))
        }
    };
    let correlation = correlation_test(&normalized, x)?;
    Ok(Outcome {
        method,
        coefficient,
        normalized,
        success: correlation.p >= ALPHA,
        correlation,
    })
}

/// Pearson r between normalized forces and body weight (the success test).
pub fn correlation_test(normalized: &[f64], x: &[f64]) -> Result<Pearson> {
    same_len(
        "correlation test: normalized forces and body weight",
        normalized,
        x,
    )?;
    pearson(x, normalized)
}

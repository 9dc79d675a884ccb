//! The power curve y = a x^b of BWPCN (chapter 5.3.2 and appendix C-SI.1),
//! fitted by nonlinear least squares (what MATLAB's fitting tool and
//! SciPy's `curve_fit` do) or by the log-log method (Eq. C.2).

use crate::error::{at_least, finite, same_len, NormalizeError, Result};
use crate::special::f_sf;
use crate::stats::{linregress, mean};
use serde::Serialize;

/// A fitted power curve y = a x^b.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PowerFit {
    /// Coefficient a.
    pub a: f64,
    /// Exponent b (the coefficient BWPCN divides by: y / x^b).
    pub b: f64,
    /// Standard error of a (from s² (JᵀJ)⁻¹, as `curve_fit`'s pcov).
    pub a_stderr: f64,
    /// Standard error of b.
    pub b_stderr: f64,
    /// Coefficient of determination 1 - SSE/SST, on y (not on ln y).
    pub r_squared: f64,
    /// F statistic of the regression against the mean (1 and n - 2 df).
    pub f: f64,
    /// p-value of the regression (the "significance of the regression").
    pub p: f64,
    /// Number of points.
    pub n: usize,
}

fn check_power_input(what: &str, x: &[f64], y: &[f64]) -> Result<()> {
    same_len(&format!("{what}: x and y"), x, y)?;
    at_least(what, x.len(), 3)?;
    finite(&format!("{what}: x"), x)?;
    finite(&format!("{what}: y"), y)?;
    if let Some(i) = x.iter().position(|&v| v <= 0.0) {
        return Err(NormalizeError::invalid(
            what,
            format!(
                "x (body weight) must be positive for a power curve, found {} at index {i}",
                x[i]
            ),
        ));
    }
    Ok(())
}

/// R², F and p of a two-parameter model from its residual sum of squares.
fn regression_summary(y: &[f64], sse: f64) -> (f64, f64, f64) {
    let my = mean(y);
    let sst: f64 = y.iter().map(|v| (v - my).powi(2)).sum();
    let df = (y.len() - 2) as f64;
    let r2 = 1.0 - sse / sst;
    let f = (sst - sse) / (sse / df);
    let p = if sse == 0.0 { 0.0 } else { f_sf(f, 1.0, df) };
    (r2, f, p)
}

/// Fits y = a x^b by nonlinear least squares (Levenberg-Marquardt).
///
/// The model is solved as y = c (x/g)^b with g the geometric mean of x,
/// which decorrelates the two parameters (a and b are nearly collinear for
/// body weights of 490 to 980 N); a = c / g^b afterwards. The start is the
/// log-log estimate when every y is positive.
pub fn power_fit(x: &[f64], y: &[f64]) -> Result<PowerFit> {
    const WHAT: &str = "power fit";
    check_power_input(WHAT, x, y)?;
    let n = x.len();
    let ln_g = x.iter().map(|v| v.ln()).sum::<f64>() / n as f64;
    let lnu: Vec<f64> = x.iter().map(|v| v.ln() - ln_g).collect();
    let (mut c, mut b) = if y.iter().all(|&v| v > 0.0) {
        let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
        let l = linregress(&lnu, &ly)?;
        (l.intercept.exp(), l.slope)
    } else {
        (mean(y), 1.0)
    };
    let cost = |c: f64, b: f64| -> f64 {
        lnu.iter()
            .zip(y)
            .map(|(l, yi)| (yi - c * (b * l).exp()).powi(2))
            .sum()
    };
    let mut sse = cost(c, b);
    let mut lambda = 1e-3;
    let mut converged = false;
    for _ in 0..1000 {
        // Gradient and Gauss-Newton matrix of 0.5 Σ r² with r = y - c u^b.
        let (mut h11, mut h12, mut h22, mut g1, mut g2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (l, yi) in lnu.iter().zip(y) {
            let ub = (b * l).exp();
            let r = yi - c * ub;
            let (j1, j2) = (-ub, -c * ub * l);
            h11 += j1 * j1;
            h12 += j1 * j2;
            h22 += j2 * j2;
            g1 += j1 * r;
            g2 += j2 * r;
        }
        let (a11, a22) = (h11 * (1.0 + lambda), h22 * (1.0 + lambda));
        let det = a11 * a22 - h12 * h12;
        let dc = -(a22 * g1 - h12 * g2) / det;
        let db = -(a11 * g2 - h12 * g1) / det;
        let trial = cost(c + dc, b + db);
        if trial <= sse {
            c += dc;
            b += db;
            let tiny =
                dc.abs() <= 1e-15 * c.abs().max(1e-300) && db.abs() <= 1e-15 * b.abs().max(1.0);
            sse = trial;
            lambda = (lambda * 0.1).max(1e-12);
            if tiny {
                converged = true;
                break;
            }
        } else {
            lambda *= 10.0;
            // No step reduces the cost any more: the minimum is reached to
            // the precision of the arithmetic.
            if lambda > 1e12 {
                converged = true;
                break;
            }
        }
    }
    if !converged || !c.is_finite() || !b.is_finite() {
        return Err(NormalizeError::NoConvergence {
            what: WHAT.to_string(),
            iterations: 1000,
        });
    }
    let a = c * (-b * ln_g).exp();
    // Covariance in (c, b), then mapped to (a, b) by the Jacobian of
    // a = c exp(-b ln g): better conditioned than inverting JᵀJ in (a, b).
    let (mut h11, mut h12, mut h22) = (0.0, 0.0, 0.0);
    for l in &lnu {
        let ub = (b * l).exp();
        let (j1, j2) = (ub, c * ub * l);
        h11 += j1 * j1;
        h12 += j1 * j2;
        h22 += j2 * j2;
    }
    let s2 = sse / (n - 2) as f64;
    let det = h11 * h22 - h12 * h12;
    let (vcc, vcb, vbb) = (s2 * h22 / det, -s2 * h12 / det, s2 * h11 / det);
    let (dadc, dadb) = ((-b * ln_g).exp(), -a * ln_g);
    let vaa = dadc * dadc * vcc + 2.0 * dadc * dadb * vcb + dadb * dadb * vbb;
    let (r_squared, f, p) = regression_summary(y, sse);
    Ok(PowerFit {
        a,
        b,
        a_stderr: vaa.max(0.0).sqrt(),
        b_stderr: vbb.max(0.0).sqrt(),
        r_squared,
        f,
        p,
        n,
    })
}

/// A power curve from the log-log method (Eq. C.2): ln y = ln a + b ln x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LogLogFit {
    /// Coefficient a = exp(intercept).
    pub a: f64,
    /// Exponent b, the slope in log-log space.
    pub b: f64,
    /// R² of the regression in log-log space.
    pub r_squared: f64,
    /// p-value of the slope in log-log space.
    pub p: f64,
    /// Number of points.
    pub n: usize,
}

/// Fits y = a x^b by linear regression of ln y on ln x (x and y positive).
pub fn power_fit_loglog(x: &[f64], y: &[f64]) -> Result<LogLogFit> {
    const WHAT: &str = "log-log power fit";
    check_power_input(WHAT, x, y)?;
    if let Some(i) = y.iter().position(|&v| v <= 0.0) {
        return Err(NormalizeError::invalid(
            WHAT,
            format!(
                "y must be positive to take its logarithm, found {} at index {i}",
                y[i]
            ),
        ));
    }
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let l = linregress(&lx, &ly)?;
    Ok(LogLogFit {
        a: l.intercept.exp(),
        b: l.slope,
        r_squared: l.r_squared,
        p: l.p,
        n: l.n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_power_curve_is_recovered() {
        let x: Vec<f64> = (0..11).map(|i| 490.0 + 49.0 * i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 0.37 * v.powf(1.19)).collect();
        let f = power_fit(&x, &y).unwrap();
        assert!((f.a / 0.37 - 1.0).abs() < 1e-10 && (f.b - 1.19).abs() < 1e-10);
        let l = power_fit_loglog(&x, &y).unwrap();
        assert!((l.a / 0.37 - 1.0).abs() < 1e-10 && (l.b - 1.19).abs() < 1e-11);
    }

    #[test]
    fn non_positive_body_weight_is_rejected() {
        let e = power_fit(&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0]).unwrap_err();
        assert!(e.to_string().contains("must be positive"), "{e}");
    }
}

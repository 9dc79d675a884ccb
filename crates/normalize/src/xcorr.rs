//! Normalized cross-correlation, as MATLAB's `xcorr(x, y, 'coeff')` used in
//! chapter 6.3.4.2 to compare average curves.
//!
//! c(m) = Σ_n x(n + m) y(n) / sqrt(Σ x² Σ y²) for lags m = -(N-1) ... N-1,
//! without removing the means (MATLAB does not either).

use crate::error::{at_least, finite, same_len, NormalizeError, Result};
use serde::Serialize;

/// The peak of a normalized cross-correlation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct XcorrPeak {
    /// The coefficient of largest magnitude, with its sign (1 for a curve
    /// against itself, -1 against its negative).
    pub coefficient: f64,
    /// The lag m (samples) at which it occurs: x is best matched by y shifted by m.
    pub lag: isize,
    /// The coefficient at lag 0.
    pub at_zero_lag: f64,
}

/// All coefficients c(m) for m = -(N-1) ... N-1 (length 2N - 1).
pub fn xcorr_coeff(x: &[f64], y: &[f64]) -> Result<Vec<f64>> {
    same_len("cross-correlation: x and y", x, y)?;
    at_least("cross-correlation", x.len(), 1)?;
    finite("cross-correlation: x", x)?;
    finite("cross-correlation: y", y)?;
    let ex: f64 = x.iter().map(|v| v * v).sum();
    let ey: f64 = y.iter().map(|v| v * v).sum();
    if ex == 0.0 || ey == 0.0 {
        return Err(NormalizeError::invalid(
            "cross-correlation",
            "a curve is all zeros, the coefficient is undefined",
        ));
    }
    let n = x.len() as isize;
    let scale = 1.0 / (ex.sqrt() * ey.sqrt());
    Ok((-(n - 1)..n)
        .map(|m| {
            let (lo, hi) = ((-m).max(0), (n - m).min(n));
            (lo..hi)
                .map(|i| x[(i + m) as usize] * y[i as usize])
                .sum::<f64>()
                * scale
        })
        .collect())
}

/// The coefficient of largest magnitude over all lags, optionally limited
/// to |m| <= `max_lag`.
pub fn xcorr_peak(x: &[f64], y: &[f64], max_lag: Option<usize>) -> Result<XcorrPeak> {
    let c = xcorr_coeff(x, y)?;
    let n = x.len() as isize;
    let limit = max_lag.map_or(n - 1, |l| (l as isize).min(n - 1));
    let mut best = (0.0_f64, 0_isize);
    for m in -limit..=limit {
        let v = c[(m + n - 1) as usize];
        if v.abs() > best.0.abs() {
            best = (v, m);
        }
    }
    Ok(XcorrPeak {
        coefficient: best.0,
        lag: best.1,
        at_zero_lag: c[(n - 1) as usize],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn self_and_negative() {
        let x: Vec<f64> = (0..50).map(|i| (i as f64 * 0.2).sin() + 2.0).collect();
        let neg: Vec<f64> = x.iter().map(|v| -v).collect();
        let p = xcorr_peak(&x, &x, None).unwrap();
        assert!((p.coefficient - 1.0).abs() < 1e-14 && p.lag == 0);
        let q = xcorr_peak(&x, &neg, None).unwrap();
        assert!((q.coefficient + 1.0).abs() < 1e-14 && q.lag == 0);
    }

    #[test]
    fn shifted_pulse_peaks_at_its_lag() {
        let pulse = |c: f64| (0..60).map(move |i| (-((i as f64 - c) / 4.0).powi(2)).exp());
        let x: Vec<f64> = pulse(35.0).collect();
        let y: Vec<f64> = pulse(30.0).collect();
        assert_eq!(xcorr_peak(&x, &y, None).unwrap().lag, 5);
    }
}

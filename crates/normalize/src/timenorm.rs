//! Time normalization of a curve to N points over a cycle (101 points in
//! chapter 4.4.1, 601 in 6.3.4.1), the lifting and lowering halves, peaks,
//! and the relative difference of maxima (Eq. 4.11).

use crate::error::{at_least, finite, same_len, NormalizeError, Result};
use serde::Serialize;

/// Resamples `y(t)` at `n` equally spaced instants from `start` to `end`
/// by linear interpolation (MATLAB's `interp1` default). `t` must increase
/// strictly and cover `[start, end]`.
pub fn resample(t: &[f64], y: &[f64], start: f64, end: f64, n: usize) -> Result<Vec<f64>> {
    same_len("time normalization: time and values", t, y)?;
    at_least("time normalization", t.len(), 2)?;
    finite("time normalization: time", t)?;
    finite("time normalization: values", y)?;
    if n < 2 {
        return Err(NormalizeError::invalid(
            "time normalization",
            format!("the number of points must be at least 2, got {n}"),
        ));
    }
    if let Some(i) = t.windows(2).position(|w| w[1] <= w[0]) {
        return Err(NormalizeError::invalid(
            "time normalization",
            format!(
                "time must increase strictly, but {} follows {} at row {}",
                t[i + 1],
                t[i],
                i + 2
            ),
        ));
    }
    if start >= end || start.is_nan() || end.is_nan() || start < t[0] || end > t[t.len() - 1] {
        return Err(NormalizeError::invalid(
            "time normalization",
            format!(
                "the cycle [{start}, {end}] must be a non-empty interval inside the data [{}, {}]",
                t[0],
                t[t.len() - 1]
            ),
        ));
    }
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    for i in 0..n {
        let s = if i == n - 1 {
            end
        } else {
            start + (end - start) * i as f64 / (n - 1) as f64
        };
        while k + 2 < t.len() && t[k + 1] < s {
            k += 1;
        }
        let w = (s - t[k]) / (t[k + 1] - t[k]);
        out.push(y[k] + w * (y[k + 1] - y[k]));
    }
    Ok(out)
}

/// Percent of cycle of each of `n` normalized points (0 to 100).
pub fn percent_axis(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 100.0 * i as f64 / (n.max(2) - 1) as f64)
        .collect()
}

/// The lifting and lowering halves of a normalized cycle: the first and
/// the last floor(n/2) points (chapter 4.4.1: "the first 50 and last 50
/// data points" of 101; the midpoint of an odd count belongs to neither).
pub fn halves(y: &[f64]) -> (&[f64], &[f64]) {
    let h = y.len() / 2;
    (&y[..h], &y[y.len() - h..])
}

/// An extreme of a curve (its maximum or its minimum) and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// The largest (or smallest) value.
    pub value: f64,
    /// Its index in the whole curve.
    pub index: usize,
}

fn max_of(y: &[f64], offset: usize) -> Option<Peak> {
    y.iter()
        .enumerate()
        .fold(None, |best: Option<Peak>, (i, &v)| match best {
            Some(b) if b.value >= v => Some(b),
            _ => Some(Peak {
                value: v,
                index: i + offset,
            }),
        })
}

fn min_of(y: &[f64], offset: usize) -> Option<Peak> {
    y.iter()
        .enumerate()
        .fold(None, |best: Option<Peak>, (i, &v)| match best {
            Some(b) if b.value <= v => Some(b),
            _ => Some(Peak {
                value: v,
                index: i + offset,
            }),
        })
}

/// Signed extremes of a normalized cycle: whole, lifting half, lowering
/// half. Both the largest and the smallest value are kept, so a curve that
/// is mostly negative (a shear force) shows its magnitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CyclePeaks {
    /// Maximum over the whole cycle.
    pub whole: Peak,
    /// Maximum over the lifting half.
    pub lifting: Peak,
    /// Maximum over the lowering half.
    pub lowering: Peak,
    /// Minimum over the whole cycle.
    pub whole_min: Peak,
    /// Minimum over the lifting half.
    pub lifting_min: Peak,
    /// Minimum over the lowering half.
    pub lowering_min: Peak,
}

/// Peaks of a cycle of at least two points.
pub fn cycle_peaks(y: &[f64]) -> Result<CyclePeaks> {
    at_least("peaks", y.len(), 2)?;
    finite("peaks", y)?;
    let (lift, low) = halves(y);
    let none = || NormalizeError::invalid("peaks", "empty curve");
    Ok(CyclePeaks {
        whole: max_of(y, 0).ok_or_else(none)?,
        lifting: max_of(lift, 0).ok_or_else(none)?,
        lowering: max_of(low, y.len() - low.len()).ok_or_else(none)?,
        whole_min: min_of(y, 0).ok_or_else(none)?,
        lifting_min: min_of(lift, 0).ok_or_else(none)?,
        lowering_min: min_of(low, y.len() - low.len()).ok_or_else(none)?,
    })
}

/// Eq. 4.11: 100 (max_i - max_ref) / max_ref.
pub fn relative_difference(max: f64, reference_max: f64) -> Result<f64> {
    if reference_max == 0.0 || !reference_max.is_finite() || !max.is_finite() {
        return Err(NormalizeError::invalid(
            "relative difference",
            format!("reference maximum must be a non-zero number, got {reference_max}"),
        ));
    }
    Ok(100.0 * (max - reference_max) / reference_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_signal_resamples_exactly() {
        let t: Vec<f64> = (0..37).map(|i| 0.013 * i as f64).collect();
        let y: Vec<f64> = t.iter().map(|v| 3.0 * v - 1.0).collect();
        let r = resample(&t, &y, 0.05, 0.4, 101).unwrap();
        for (i, v) in r.iter().enumerate() {
            let s = 0.05 + 0.35 * i as f64 / 100.0;
            assert!((v - (3.0 * s - 1.0)).abs() < 1e-13);
        }
    }

    #[test]
    fn peaks_keep_both_signed_extremes() {
        // A shear-like curve: small positive start, large negative dip in
        // the lowering half.
        let y: Vec<f64> = (0..101)
            .map(|i| {
                let s = i as f64 / 100.0;
                39.5 * (1.0 - s)
                    - 859.0 * (std::f64::consts::PI * s).sin().powi(8) * (s > 0.5) as u8 as f64
            })
            .collect();
        let p = cycle_peaks(&y).unwrap();
        assert_eq!((p.whole.value, p.whole.index), (39.5, 0));
        let lo = y.iter().cloned().fold(f64::INFINITY, f64::min);
        assert_eq!(p.whole_min.value, lo);
        assert!(lo < -800.0, "{lo}");
        assert!(p.lowering_min.index > 50 && p.lowering_min.value == lo);
        assert!(p.lifting_min.index < 50 && p.lifting_min.value > 0.0);
    }

    #[test]
    fn halves_of_101_are_50_and_50() {
        let y: Vec<f64> = (0..101).map(|i| i as f64).collect();
        let (a, b) = halves(&y);
        assert_eq!((a.len(), b.len(), a[49], b[0]), (50, 50, 49.0, 51.0));
        let p = cycle_peaks(&y).unwrap();
        assert_eq!(
            (p.lifting.index, p.lowering.index, p.whole.index),
            (49, 100, 100)
        );
    }
}

//! Dynamic time warping and the averaging of curves by DTW used for the
//! average curves of chapter 6.3.4.2 (Bender and Bergmann 2012).
//!
//! Averaging follows their idea of merging signals pairwise along the
//! warping path, averaging both time and amplitude: the two closest curves
//! (smallest DTW distance) are merged first, each weighted by the number
//! of original curves it already stands for, until one curve remains. The
//! merged points are resampled onto the common grid of N samples. Curves
//! must be time-normalized to the same N first ([`crate::timenorm`]).

use crate::error::{at_least, finite, NormalizeError, Result};

/// Optimal warping of two curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Warping {
    /// Sum of |x_i - y_j| along the path (MATLAB's `dtw` distance for 1-D data).
    pub distance: f64,
    /// Matched index pairs from (0, 0) to (n - 1, m - 1).
    pub path: Vec<(usize, usize)>,
}

/// DTW with steps (1,0), (0,1), (1,1) and cost |x_i - y_j|.
pub fn dtw(x: &[f64], y: &[f64]) -> Result<Warping> {
    at_least("DTW: first curve", x.len(), 1)?;
    at_least("DTW: second curve", y.len(), 1)?;
    finite("DTW: first curve", x)?;
    finite("DTW: second curve", y)?;
    let (n, m) = (x.len(), y.len());
    let mut d = vec![f64::INFINITY; n * m];
    for i in 0..n {
        for j in 0..m {
            let c = (x[i] - y[j]).abs();
            let prev = if i == 0 && j == 0 {
                0.0
            } else {
                let diag = if i > 0 && j > 0 {
                    d[(i - 1) * m + j - 1]
                } else {
                    f64::INFINITY
                };
                let up = if i > 0 {
                    d[(i - 1) * m + j]
                } else {
                    f64::INFINITY
                };
                let left = if j > 0 {
                    d[i * m + j - 1]
                } else {
                    f64::INFINITY
                };
                diag.min(up).min(left)
            };
            d[i * m + j] = c + prev;
        }
    }
    // Backtrack, preferring the diagonal on ties so paths stay short.
    let mut path = vec![(n - 1, m - 1)];
    let (mut i, mut j) = (n - 1, m - 1);
    while i > 0 || j > 0 {
        if i == 0 {
            j -= 1;
        } else if j == 0 {
            i -= 1;
        } else {
            let diag = d[(i - 1) * m + j - 1];
            let up = d[(i - 1) * m + j];
            let left = d[i * m + j - 1];
            if diag <= up && diag <= left {
                i -= 1;
                j -= 1;
            } else if up <= left {
                i -= 1;
            } else {
                j -= 1;
            }
        }
        path.push((i, j));
    }
    path.reverse();
    Ok(Warping {
        distance: d[n * m - 1],
        path,
    })
}

/// Merges two curves of equal length n along their warping path, with
/// weights `wx` and `wy`, and resamples the result onto indices 0..n.
fn merge(x: &[f64], wx: f64, y: &[f64], wy: f64, path: &[(usize, usize)]) -> Vec<f64> {
    let w = wx + wy;
    let t: Vec<f64> = path
        .iter()
        .map(|&(i, j)| (wx * i as f64 + wy * j as f64) / w)
        .collect();
    let v: Vec<f64> = path
        .iter()
        .map(|&(i, j)| (wx * x[i] + wy * y[j]) / w)
        .collect();
    // Every step moves i or j forward, so t increases strictly.
    let n = x.len();
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    for s in 0..n {
        let s = s as f64;
        while k + 2 < t.len() && t[k + 1] < s {
            k += 1;
        }
        if t.len() == 1 {
            out.push(v[0]);
            continue;
        }
        let a = ((s - t[k]) / (t[k + 1] - t[k])).clamp(0.0, 1.0);
        out.push(v[k] + a * (v[k + 1] - v[k]));
    }
    out
}

/// DTW average of curves of equal length (closest pairs merged first).
pub fn dtw_mean(curves: &[Vec<f64>]) -> Result<Vec<f64>> {
    at_least("DTW mean: curves", curves.len(), 1)?;
    let n = curves[0].len();
    at_least("DTW mean: samples per curve", n, 2)?;
    for (c, v) in curves.iter().enumerate() {
        if v.len() != n {
            return Err(NormalizeError::LengthMismatch {
                what: format!(
                    "DTW mean: curve 1 and curve {} (time-normalize them first)",
                    c + 1
                ),
                left: n,
                right: v.len(),
            });
        }
        finite(&format!("DTW mean: curve {}", c + 1), v)?;
    }
    let mut pool: Vec<(Vec<f64>, f64)> = curves.iter().map(|c| (c.clone(), 1.0)).collect();
    while pool.len() > 1 {
        let mut best: Option<(usize, usize, Warping)> = None;
        for a in 0..pool.len() {
            for b in a + 1..pool.len() {
                let w = dtw(&pool[a].0, &pool[b].0)?;
                if best.as_ref().is_none_or(|(.., d)| w.distance < d.distance) {
                    best = Some((a, b, w));
                }
            }
        }
        let Some((a, b, Warping { path, .. })) = best else {
            break;
        };
        let merged = merge(&pool[a].0, pool[a].1, &pool[b].0, pool[b].1, &path);
        let weight = pool[a].1 + pool[b].1;
        pool.swap_remove(b);
        pool[a] = (merged, weight);
    }
    Ok(pool.swap_remove(0).0)
}

/// The averaging sequence of 6.3.4.2: a DTW mean of each subject's trials,
/// then a DTW mean of the subject means (each subject counts once).
pub fn dtw_mean_of_subjects(subjects: &[Vec<Vec<f64>>]) -> Result<Vec<f64>> {
    at_least("DTW mean: subjects", subjects.len(), 1)?;
    let means = subjects
        .iter()
        .map(|s| dtw_mean(s))
        .collect::<Result<Vec<_>>>()?;
    dtw_mean(&means)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_curves_have_zero_distance_and_diagonal_path() {
        let x = [1.0, 3.0, 2.0, 5.0];
        let w = dtw(&x, &x).unwrap();
        assert_eq!(w.distance, 0.0);
        assert_eq!(w.path, vec![(0, 0), (1, 1), (2, 2), (3, 3)]);
    }

    #[test]
    fn repeated_sample_is_absorbed() {
        let w = dtw(&[0.0, 1.0, 2.0], &[0.0, 1.0, 1.0, 2.0]).unwrap();
        assert_eq!(w.distance, 0.0);
    }
}

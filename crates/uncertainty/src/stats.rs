//! Summaries of Monte Carlo samples: quantiles and bands, the peak's
//! interval and exceedance probability, and the first-order and total
//! Sobol indices.
//!
//! Quantiles interpolate linearly between order statistics (Hyndman and
//! Fan 1996, type 7, the default of R and NumPy).
//!
//! Sobol indices use Saltelli's scheme (Saltelli et al. 2010, "Variance
//! based sensitivity analysis of model output", Comput. Phys. Commun.
//! 181:259-270): two independent sample matrices A and B of N rows, and
//! for each source i the matrix A_B^i, A with source i's draws taken from
//! B. With f the model output and V the variance of f over A and B
//! together,
//!
//! - first order (their table 2, eq. (b), Saltelli 2010):
//!   `S_i = (1/N) sum_j (f(B)_j - f0) (f(A_B^i)_j - f(A)_j) / V`, with the
//!   outputs centred on their mean f0: the expectation is unchanged, as
//!   `E[f(A_B^i) - f(A)] = 0`, and the variance a large mean adds (spinal
//!   loads of 3000 N varying by 200 N) is gone;
//! - total (Jansen 1999, their eq. (f)):
//!   `ST_i = (1/(2N)) sum_j (f(A)_j - f(A_B^i)_j)^2 / V`.
//!
//! Both cost N (k + 2) runs for k sources. Their Monte Carlo standard
//! errors are estimated from the same rows (the sample standard deviation
//! of the summands over sqrt(N), divided by V).

/// The quantile `p` (0 to 1) of `sorted` (ascending, not empty), type 7.
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 1 {
        return sorted[0];
    }
    let h = (n - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The band levels written per point: 2.5, 25, 50, 75 and 97.5 %.
pub const LEVELS: [f64; 5] = [0.025, 0.25, 0.5, 0.75, 0.975];

/// Quantiles of `values` at [`LEVELS`] (NaN for no values); `values` is
/// reordered.
pub fn levels(values: &mut [f64]) -> [f64; 5] {
    if values.is_empty() {
        return [f64::NAN; 5];
    }
    values.sort_by(f64::total_cmp);
    LEVELS.map(|p| quantile_sorted(values, p))
}

/// A scalar output's distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distribution {
    /// Samples.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Standard deviation (n - 1).
    pub sd: f64,
    /// Quantiles at [`LEVELS`].
    pub levels: [f64; 5],
    /// Fraction of samples above the threshold it was made with.
    pub exceedance: f64,
}

impl Distribution {
    /// The distribution of `values` and the fraction above `threshold`.
    pub fn of(values: &[f64], threshold: f64) -> Self {
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n.max(1) as f64;
        let sd = if n > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        let mut sorted = values.to_vec();
        let levels = levels(&mut sorted);
        let above = values.iter().filter(|&&v| v > threshold).count();
        Self {
            n,
            mean,
            sd,
            levels,
            exceedance: above as f64 / n.max(1) as f64,
        }
    }

    /// The 95 % interval (2.5 and 97.5 % quantiles).
    pub fn interval95(&self) -> [f64; 2] {
        [self.levels[0], self.levels[4]]
    }
}

/// First-order and total indices of one source, with standard errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Indices {
    /// First-order index S_i (Saltelli 2010).
    pub first: f64,
    /// Its Monte Carlo standard error.
    pub first_se: f64,
    /// Total index ST_i (Jansen).
    pub total: f64,
    /// Its Monte Carlo standard error.
    pub total_se: f64,
}

fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, (var / n).sqrt())
}

/// Sobol indices from the outputs on A, B and each A_B^i (all of N rows,
/// N >= 2). `None` when the output does not vary (V = 0).
pub fn sobol(a: &[f64], b: &[f64], ab: &[Vec<f64>]) -> Option<Vec<Indices>> {
    let n = a.len();
    if n < 2 || b.len() != n || ab.iter().any(|v| v.len() != n) {
        return None;
    }
    let all: Vec<f64> = a.iter().chain(b).copied().collect();
    let m = all.iter().sum::<f64>() / all.len() as f64;
    let v = all.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (all.len() - 1) as f64;
    if v.is_nan() || v <= 0.0 {
        return None;
    }
    let mut out = Vec::with_capacity(ab.len());
    let mut s = vec![0.0; n];
    let mut t = vec![0.0; n];
    for abi in ab {
        for j in 0..n {
            s[j] = (b[j] - m) * (abi[j] - a[j]);
            t[j] = 0.5 * (a[j] - abi[j]).powi(2);
        }
        let (sm, sse) = mean_se(&s);
        let (tm, tse) = mean_se(&t);
        out.push(Indices {
            first: sm / v,
            first_se: sse / v,
            total: tm / v,
            total_se: tse / v,
        });
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_7_quantiles_interpolate_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile_sorted(&v, 0.5), 3.0);
        assert_eq!(quantile_sorted(&v, 0.25), 2.0);
        // h = 4 * 0.975 = 3.9: 4 + 0.9 * (5 - 4).
        assert!((quantile_sorted(&v, 0.975) - 4.9).abs() < 1e-12);
        assert_eq!(quantile_sorted(&v, 0.0), 1.0);
        assert_eq!(quantile_sorted(&v, 1.0), 5.0);
    }

    #[test]
    fn exceedance_counts_strictly_above() {
        let d = Distribution::of(&[1.0, 2.0, 3.0, 4.0], 2.0);
        assert_eq!(d.exceedance, 0.5);
        assert_eq!(d.n, 4);
        assert!((d.mean - 2.5).abs() < 1e-12);
    }
}

//! ICC(A,1): two-way random effects, absolute agreement, single measure
//! (McGraw and Wong 1996, case 2A), with its 95 % confidence interval. This
//! is what chapter 4.4.1 computed in SPSS and what pingouin calls ICC2.

use crate::error::{at_least, finite, NormalizeError, Result};
use crate::special::{f_ppf, f_sf};
use serde::Serialize;

/// ICC(A,1) with its F test and confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Icc {
    /// The intraclass correlation coefficient.
    pub icc: f64,
    /// Lower bound of the confidence interval.
    pub ci_low: f64,
    /// Upper bound of the confidence interval.
    pub ci_high: f64,
    /// F = MS_rows / MS_error.
    pub f: f64,
    /// Numerator degrees of freedom, n - 1.
    pub df1: f64,
    /// Denominator degrees of freedom, (n - 1)(k - 1).
    pub df2: f64,
    /// p-value of H0: ICC = 0.
    pub p: f64,
    /// Number of targets (rows, e.g. tasks).
    pub n: usize,
    /// Number of raters (columns, e.g. modelling approaches).
    pub k: usize,
}

/// ICC(A,1) of `raters`, each a column of n ratings of the same targets,
/// with a (1 - alpha) confidence interval (alpha = 0.05 in the thesis).
pub fn icc_a1(raters: &[Vec<f64>], alpha: f64) -> Result<Icc> {
    at_least("ICC: raters (columns)", raters.len(), 2)?;
    let n = raters[0].len();
    at_least("ICC: targets (rows)", n, 2)?;
    for (j, r) in raters.iter().enumerate() {
        if r.len() != n {
            return Err(NormalizeError::LengthMismatch {
                what: format!("ICC: rater 1 and rater {}", j + 1),
                left: n,
                right: r.len(),
            });
        }
        finite(&format!("ICC: rater {}", j + 1), r)?;
    }
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(NormalizeError::invalid(
            "ICC",
            format!("alpha must be in (0, 1), got {alpha}"),
        ));
    }
    let k = raters.len();
    let (nf, kf) = (n as f64, k as f64);
    let grand = raters.iter().flatten().sum::<f64>() / (nf * kf);
    let row_mean = |i: usize| raters.iter().map(|r| r[i]).sum::<f64>() / kf;
    let ss_rows: f64 = (0..n).map(|i| (row_mean(i) - grand).powi(2)).sum::<f64>() * kf;
    let ss_cols: f64 = raters
        .iter()
        .map(|r| (r.iter().sum::<f64>() / nf - grand).powi(2))
        .sum::<f64>()
        * nf;
    let ss_total: f64 = raters.iter().flatten().map(|v| (v - grand).powi(2)).sum();
    let ss_err = ss_total - ss_rows - ss_cols;
    let df1 = nf - 1.0;
    let df_cols = kf - 1.0;
    let df2 = df1 * df_cols;
    let (msr, msc, mse) = (ss_rows / df1, ss_cols / df_cols, ss_err / df2);
    if msr + (kf - 1.0) * mse + kf * (msc - mse) / nf == 0.0 {
        return Err(NormalizeError::invalid(
            "ICC",
            "all ratings are equal, the ICC is undefined",
        ));
    }
    let icc = (msr - mse) / (msr + (kf - 1.0) * mse + kf * (msc - mse) / nf);
    let f = msr / mse;
    if mse == 0.0 {
        // Raters agree exactly: the interval collapses onto the estimate.
        return Ok(Icc {
            icc,
            ci_low: icc,
            ci_high: icc,
            f,
            df1,
            df2,
            p: 0.0,
            n,
            k,
        });
    }
    let p = f_sf(f, df1, df2);
    // McGraw and Wong (1996) case 2A interval, with Satterthwaite's df v.
    let fj = msc / mse;
    let c = nf * (1.0 + (kf - 1.0) * icc) - kf * icc;
    let v = df2 * (kf * icc * fj + c).powi(2) / (df1 * kf * kf * icc * icc * fj * fj + c * c);
    let fu = f_ppf(1.0 - alpha / 2.0, df1, v);
    let fl = f_ppf(1.0 - alpha / 2.0, v, df1);
    let common = kf * msc + (kf * nf - kf - nf) * mse;
    let ci_low = nf * (msr - fu * mse) / (fu * common + nf * msr);
    let ci_high = nf * (fl * msr - mse) / (common + nf * fl * msr);
    Ok(Icc {
        icc,
        ci_low,
        ci_high,
        f,
        df1,
        df2,
        p,
        n,
        k,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_raters_agree_perfectly() {
        let a = vec![1.0, 4.0, 2.0, 8.0, 5.0];
        let i = icc_a1(&[a.clone(), a], 0.05).unwrap();
        assert!((i.icc - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_constant_offset_lowers_absolute_agreement() {
        let a = vec![1.0, 4.0, 2.0, 8.0, 5.0];
        let b: Vec<f64> = a.iter().map(|v| v + 3.0).collect();
        let i = icc_a1(&[a, b], 0.05).unwrap();
        assert!(i.icc < 0.9 && i.icc > 0.0);
    }
}

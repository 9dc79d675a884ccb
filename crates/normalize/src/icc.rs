//! Single-measure intraclass correlations of a targets x raters table,
//! all from its two-way ANOVA mean squares ([`MeanSquares`]):
//!
//! - ICC(A,1) ([`icc_a1`], [`MeanSquares::icc_absolute`]): two-way random
//!   effects, absolute agreement (McGraw and Wong 1996, case 2A; Shrout
//!   and Fleiss ICC(2,1)), with its F test and McGraw and Wong's interval.
//!   This is what chapter 4.4.1 computed in SPSS and what pingouin calls
//!   ICC2.
//! - ICC(C,1) ([`MeanSquares::icc_consistency`]): consistency (Shrout and
//!   Fleiss ICC(3,1), McGraw and Wong case 3), which ignores a constant
//!   offset between raters and so separates "ranks and spaces the targets
//!   alike" from "gives the same values".
//! - ICC(1) ([`MeanSquares::icc_one_way`]): one-way (Shrout and Fleiss
//!   ICC(1,1)).
//!
//! The last two take the exact F intervals of Shrout and Fleiss (1979).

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

/// An ICC with its confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IccEstimate {
    /// The coefficient.
    pub icc: f64,
    /// Lower and upper bounds.
    pub ci: [f64; 2],
}

/// Two-way ANOVA mean squares of a complete targets x raters table
/// (Shrout and Fleiss' names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanSquares {
    /// Between targets, n - 1 df.
    pub bms: f64,
    /// Between raters (judges), k - 1 df.
    pub jms: f64,
    /// Residual, (n - 1)(k - 1) df.
    pub ems: f64,
    /// Within targets (raters and residual pooled), n (k - 1) df.
    pub wms: f64,
    /// Targets.
    pub n: usize,
    /// Raters.
    pub k: usize,
}

/// What the inner vectors of a table are.
#[derive(Clone, Copy, PartialEq)]
enum Lines {
    /// `values[target][rater]`.
    Targets,
    /// `values[rater][target]`.
    Raters,
}

/// The length of the lines of `lines` if they form a complete table of
/// at least 2 x 2 finite values.
fn complete(lines: &[Vec<f64>], kind: Lines) -> Result<usize> {
    let [line, these, others] = match kind {
        Lines::Targets => ["target", "targets (rows)", "raters (columns)"],
        Lines::Raters => ["rater", "raters (columns)", "targets (rows)"],
    };
    at_least(&format!("ICC: {these}"), lines.len(), 2)?;
    let len = lines[0].len();
    at_least(&format!("ICC: {others}"), len, 2)?;
    for (j, l) in lines.iter().enumerate() {
        if l.len() != len {
            return Err(NormalizeError::LengthMismatch {
                what: format!("ICC: {line} 1 and {line} {}", j + 1),
                left: len,
                right: l.len(),
            });
        }
        finite(&format!("ICC: {line} {}", j + 1), l)?;
    }
    Ok(len)
}

/// ICC(A,1) of `raters`, each a column of n ratings of the same targets,
/// with a (1 - alpha) confidence interval (alpha = 0.05 in the thesis).
pub fn icc_a1(raters: &[Vec<f64>], alpha: f64) -> Result<Icc> {
    MeanSquares::of_raters(raters)?.icc_absolute(alpha)
}

impl MeanSquares {
    /// The mean squares of `values[target][rater]` (at least 2 targets, 2
    /// raters, finite values).
    pub fn new(values: &[Vec<f64>]) -> Result<Self> {
        Self::of_lines(values, Lines::Targets)
    }

    /// The mean squares of `raters[rater][target]`, each rater a column of
    /// the same n targets (at least 2 of each, finite values).
    pub fn of_raters(raters: &[Vec<f64>]) -> Result<Self> {
        Self::of_lines(raters, Lines::Raters)
    }

    fn of_lines(lines: &[Vec<f64>], kind: Lines) -> Result<Self> {
        let len = complete(lines, kind)?;
        let by_target = kind == Lines::Targets;
        let (n, k) = if by_target {
            (lines.len(), len)
        } else {
            (len, lines.len())
        };
        let at = |i: usize, j: usize| if by_target { lines[i][j] } else { lines[j][i] };
        Ok(Self::from_table(n, k, at, lines.iter().flatten().copied()))
    }

    /// `at(target, rater)`; `cells` are the same values in storage order,
    /// which is the order the grand mean and the total sum of squares add
    /// them in (so each layout sums exactly as it did on its own).
    fn from_table(
        n: usize,
        k: usize,
        at: impl Fn(usize, usize) -> f64,
        cells: impl Iterator<Item = f64> + Clone,
    ) -> Self {
        let (nf, kf) = (n as f64, k as f64);
        let grand = cells.clone().sum::<f64>() / (nf * kf);
        let ss_rows = kf
            * (0..n)
                .map(|i| ((0..k).map(|j| at(i, j)).sum::<f64>() / kf - grand).powi(2))
                .sum::<f64>();
        let ss_cols = nf
            * (0..k)
                .map(|j| ((0..n).map(|i| at(i, j)).sum::<f64>() / nf - grand).powi(2))
                .sum::<f64>();
        let ss_total: f64 = cells.map(|v| (v - grand).powi(2)).sum();
        let ss_err = ss_total - ss_rows - ss_cols;
        Self {
            bms: ss_rows / (nf - 1.0),
            jms: ss_cols / (kf - 1.0),
            ems: ss_err / ((nf - 1.0) * (kf - 1.0)),
            wms: (ss_cols + ss_err) / (nf * (kf - 1.0)),
            n,
            k,
        }
    }

    /// ICC(A,1) = (BMS - EMS) / (BMS + (k - 1) EMS + k (JMS - EMS) / n),
    /// F = BMS / EMS on (n - 1, (n - 1)(k - 1)) df, and McGraw and Wong's
    /// (1996) case 2A interval with Satterthwaite's df.
    pub fn icc_absolute(&self, alpha: f64) -> Result<Icc> {
        if !(alpha > 0.0 && alpha < 1.0) {
            return Err(NormalizeError::invalid(
                "ICC",
                format!("alpha must be in (0, 1), got {alpha}"),
            ));
        }
        let (n, k) = (self.n, self.k);
        let (nf, kf) = (n as f64, k as f64);
        let df1 = nf - 1.0;
        let df2 = df1 * (kf - 1.0);
        let (msr, msc, mse) = (self.bms, self.jms, self.ems);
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

    /// ICC(C,1) = (BMS - EMS) / (BMS + (k - 1) EMS), interval from
    /// F = BMS / EMS on (n - 1, (n - 1)(k - 1)) df.
    pub fn icc_consistency(&self, alpha: f64) -> IccEstimate {
        let (n, k) = (self.n as f64, self.k as f64);
        self.f_interval(self.ems, n - 1.0, (n - 1.0) * (k - 1.0), alpha)
    }

    /// ICC(1) = (BMS - WMS) / (BMS + (k - 1) WMS), interval from
    /// F = BMS / WMS on (n - 1, n (k - 1)) df.
    pub fn icc_one_way(&self, alpha: f64) -> IccEstimate {
        let (n, k) = (self.n as f64, self.k as f64);
        self.f_interval(self.wms, n - 1.0, n * (k - 1.0), alpha)
    }

    /// `(BMS - E) / (BMS + (k - 1) E)` and Shrout and Fleiss' interval:
    /// F_L = F / F_{1-alpha/2}(df1, df2), F_U = F F_{1-alpha/2}(df2, df1),
    /// bounds (F - 1) / (F + k - 1).
    fn f_interval(&self, error_ms: f64, df1: f64, df2: f64, alpha: f64) -> IccEstimate {
        let k = self.k as f64;
        let icc = (self.bms - error_ms) / (self.bms + (k - 1.0) * error_ms);
        if error_ms == 0.0 {
            // Raters agree exactly: the interval collapses onto the estimate.
            return IccEstimate {
                icc,
                ci: [icc, icc],
            };
        }
        let f = self.bms / error_ms;
        let q = 1.0 - 0.5 * alpha;
        let fl = f / f_ppf(q, df1, df2);
        let fu = f * f_ppf(q, df2, df1);
        let bound = |x: f64| (x - 1.0) / (x + k - 1.0);
        IccEstimate {
            icc,
            ci: [bound(fl), bound(fu)],
        }
    }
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

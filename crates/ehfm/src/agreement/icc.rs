//! The two-way ANOVA mean squares of a targets x raters table and the
//! single-measure ICCs that sit beside ICC(A,1)
//! ([`msk_normalize::icc::icc_a1`], the thesis' statistic): ICC(C,1),
//! consistency (Shrout and Fleiss ICC(3,1), McGraw and Wong case 3), which
//! ignores a constant offset between approaches and so separates "ranks
//! and spaces the tasks alike" from "gives the same newtons"; and ICC(1),
//! one-way (Shrout and Fleiss ICC(1,1)). Their intervals are the exact F
//! intervals of Shrout and Fleiss (1979).

use msk_normalize::error::NormalizeError;
use msk_normalize::special::f_ppf;

/// Mean squares of `values[target][rater]` (Shrout and Fleiss' names).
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

/// An ICC with its confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IccEstimate {
    /// The coefficient.
    pub icc: f64,
    /// Lower and upper bounds.
    pub ci: [f64; 2],
}

impl MeanSquares {
    /// The mean squares of a complete table (at least 2 targets, 2 raters,
    /// finite values).
    pub fn new(values: &[Vec<f64>]) -> Result<Self, NormalizeError> {
        let n = values.len();
        let k = values.first().map_or(0, Vec::len);
        if n < 2 || k < 2 {
            return Err(NormalizeError::TooFewPoints {
                what: "ICC: targets and raters".into(),
                needed: 2,
                got: n.min(k),
            });
        }
        for (i, row) in values.iter().enumerate() {
            if row.len() != k {
                return Err(NormalizeError::LengthMismatch {
                    what: format!("ICC: target 1 and target {}", i + 1),
                    left: k,
                    right: row.len(),
                });
            }
            if row.iter().any(|v| !v.is_finite()) {
                return Err(NormalizeError::InvalidInput {
                    what: format!("ICC: target {}", i + 1),
                    message: "non-finite rating".into(),
                });
            }
        }
        let (nf, kf) = (n as f64, k as f64);
        let grand = values.iter().flatten().sum::<f64>() / (nf * kf);
        let ss_rows = kf
            * values
                .iter()
                .map(|r| (r.iter().sum::<f64>() / kf - grand).powi(2))
                .sum::<f64>();
        let ss_cols = nf
            * (0..k)
                .map(|j| (values.iter().map(|r| r[j]).sum::<f64>() / nf - grand).powi(2))
                .sum::<f64>();
        let ss_total: f64 = values.iter().flatten().map(|v| (v - grand).powi(2)).sum();
        let ss_err = ss_total - ss_rows - ss_cols;
        Ok(Self {
            bms: ss_rows / (nf - 1.0),
            jms: ss_cols / (kf - 1.0),
            ems: ss_err / ((nf - 1.0) * (kf - 1.0)),
            wms: (ss_cols + ss_err) / (nf * (kf - 1.0)),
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

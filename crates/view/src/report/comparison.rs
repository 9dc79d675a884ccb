//! The EHF&M comparison report (tools/ehfm's folder): tables 4.1 and 4.2,
//! figure 4.5 and the agreement tables.

use std::path::Path;

use msk_plot::Figure;

use super::page::Page;
use super::{fmt_cell, num, optional_series, CsvTable, Curve, NIOSH_N};
use crate::types::Series;
use crate::ViewError;

/// What the EHF&M comparison report shows.
#[derive(Debug, Clone, Default)]
pub struct ComparisonReport {
    /// Per trial: its `compare.csv`.
    pub compare: Vec<(String, CsvTable)>,
    /// Per trial: the handling window and each approach's L5/S1 resultant (time, N).
    pub resultants: Vec<(String, [f64; 2], Vec<Curve>)>,
    /// Agreement tables by title.
    pub agreement: Vec<(String, CsvTable)>,
}

/// Points of a normalized cycle.
const CYCLE_POINTS: usize = 101;

/// Linear resampling of (t, y) onto `n` points of [a, b], in percent.
fn normalize(t: &[f64], y: &[f64], window: [f64; 2], n: usize) -> (Vec<f64>, Vec<f64>) {
    let s = Series {
        labels: vec!["y".into()],
        time: t.to_vec(),
        data: y.to_vec(),
        ..Series::default()
    };
    let mut xs = Vec::with_capacity(n);
    let mut ys = Vec::with_capacity(n);
    for k in 0..n {
        let f = k as f64 / (n - 1).max(1) as f64;
        let at = window[0] + f * (window[1] - window[0]);
        xs.push(100.0 * f);
        ys.push(s.locate(at).map_or(f64::NAN, |loc| s.value(loc, 0)));
    }
    (xs, ys)
}

impl ComparisonReport {
    /// Gather the comparison from an EHF&M output folder (tools/ehfm).
    pub fn gather(dir: &Path) -> Result<Self, ViewError> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .map_err(|e| {
                ViewError::Input(format!(
                    "{}: {e}; expected the EHF&M output folder",
                    dir.display()
                ))
            })?
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                e.file_name()
                    .to_str()
                    .and_then(|n| n.strip_suffix("_compare.csv"))
                    .map(str::to_string)
            })
            .collect();
        names.sort();
        if names.is_empty() {
            return Err(ViewError::Input(format!(
                "{}: no <trial>_compare.csv; expected the output of `make -C tools/ehfm`",
                dir.display()
            )));
        }
        let mut r = Self::default();
        for trial in names {
            if let Some(t) = CsvTable::read(&dir.join(format!("{trial}_compare.csv")))? {
                r.compare.push((trial.clone(), t));
            }
            let phases = std::fs::read_to_string(dir.join(format!("{trial}_phases.txt")))
                .unwrap_or_default();
            let window = phases.lines().find_map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                (f.len() >= 3 && f[0] == "handling").then(|| [num(f[1]), num(f[2])])
            });
            let Some(window) = window else { continue };
            let mut curves = Vec::new();
            for a in 1..=5 {
                let p = dir.join(&trial).join(format!("a{a}")).join("jra.sto");
                let Some(s) = optional_series(&p)? else {
                    continue;
                };
                let Some(j) = s
                    .labels
                    .iter()
                    .position(|l| l.starts_with("L5_S1_on_") && l.ends_with("_resultant"))
                else {
                    continue;
                };
                let (x, y) = normalize(&s.time, &s.column(j), window, CYCLE_POINTS);
                curves.push((format!("approach {a}"), x, y));
            }
            r.resultants.push((trial, window, curves));
        }
        for (file, title) in [
            (
                "agreement.csv",
                "Agreement: trend lines y = a x against the reference approach",
            ),
            (
                "agreement_icc.csv",
                "Agreement: ICC(A,1) of the largest and mean resultant across trials",
            ),
            (
                "agreement_limits.csv",
                "Safe limits: largest slope of approaches 3-5 and LIMIT / a_max (table D.2)",
            ),
        ] {
            if let Some(t) = CsvTable::read(&dir.join(file))? {
                r.agreement.push((title.to_string(), t));
            }
        }
        Ok(r)
    }

    /// The report as one HTML page.
    pub fn to_html(&self) -> Result<String, ViewError> {
        let mut page = Page::new("EHF&M comparison");
        page.section(
            "table41",
            "Table 4.1: L5/S1 compression by hand-load approach",
        );
        let cols = [
            ("L5_S1_peak_compression_N", "peak compression (N)"),
            ("peak_time_s", "at (s)"),
            ("L5_S1_lifting_max_compression_N", "lifting max (N)"),
            ("L5_S1_lowering_max_compression_N", "lowering max (N)"),
            ("L5_S1_lifting_max_resultant_N", "lifting max resultant (N)"),
            (
                "L5_S1_lowering_max_resultant_N",
                "lowering max resultant (N)",
            ),
            ("rd_lifting_vs_1_pct", "eq. 4.11 lifting vs 1 (%)"),
            ("rd_lowering_vs_1_pct", "eq. 4.11 lowering vs 1 (%)"),
        ];
        let residuals = [
            "rms_FX_ground_at_com",
            "rms_FY_ground_at_com",
            "rms_FZ_ground_at_com",
            "rms_MX_ground_at_com",
            "rms_MY_ground_at_com",
            "rms_MZ_ground_at_com",
        ];
        let pick = |t: &CsvTable, names: &[&str]| -> Vec<Vec<String>> {
            t.rows
                .iter()
                .map(|row| {
                    let mut out = vec![
                        row.first().cloned().unwrap_or_default(),
                        row.get(1).cloned().unwrap_or_default(),
                    ];
                    for n in names {
                        out.push(
                            t.index(n)
                                .and_then(|j| row.get(j))
                                .map_or_else(|| "-".into(), |c| fmt_cell(c)),
                        );
                    }
                    out
                })
                .collect()
        };
        let mut rows = Vec::new();
        for (_, t) in &self.compare {
            rows.extend(pick(t, &cols.map(|c| c.0)));
        }
        let mut header = vec!["trial", "approach"];
        header.extend(cols.map(|c| c.1));
        page.table(&header, &rows);
        page.section("table42", "Table 4.2: pelvis residual RMS over handling");
        let mut rows = Vec::new();
        for (_, t) in &self.compare {
            rows.extend(pick(t, &residuals));
        }
        page.table(
            &[
                "trial", "approach", "FX (N)", "FY (N)", "FZ (N)", "MX (N m)", "MY (N m)",
                "MZ (N m)",
            ],
            &rows,
        );
        page.section(
            "figure45",
            "Figure 4.5: L5/S1 resultant by approach over handling",
        );
        for (trial, window, curves) in &self.resultants {
            if curves.is_empty() {
                continue;
            }
            let mut f = Figure::new(
                &format!(
                    "{trial}: L5/S1 resultant, handling {:.2} s to {:.2} s",
                    window[0], window[1]
                ),
                "handling phase (%)",
                "resultant joint force (N)",
            );
            for (label, x, y) in curves {
                f.line(label, x, y);
            }
            f.hline("NIOSH 3400 N", NIOSH_N);
            page.figure(&f)?;
        }
        if !self.agreement.is_empty() {
            page.section("agreement", "Agreement across trials");
            for (title, t) in &self.agreement {
                page.para(title);
                let rows: Vec<Vec<String>> = t
                    .rows
                    .iter()
                    .map(|r| r.iter().map(|c| fmt_cell(c)).collect())
                    .collect();
                let header: Vec<&str> = t.header.iter().map(String::as_str).collect();
                page.table(&header, &rows);
            }
        }
        Ok(page.finish())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalize_resamples_the_window() {
        let t: Vec<f64> = (0..=10).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 10.0 * t).collect();
        let (x, v) = normalize(&t, &y, [0.2, 0.6], 5);
        assert_eq!(x, [0.0, 25.0, 50.0, 75.0, 100.0]);
        for (a, b) in v.iter().zip([2.0, 3.0, 4.0, 5.0, 6.0]) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}

//! The trial report's "Uncertainty" section: the Monte Carlo study
//! `msk-uncertainty` wrote for the trial (docs/uncertainty.md), drawn
//! from its files: `<name>_bands.sto` (per point of the cycle the 2.5, 25,
//! 50, 75 and 97.5 % quantiles of each curve), `<name>_peaks.csv` (each
//! peak's distribution and P(peak > 3400 N)) and `<name>_sobol.csv` (the
//! first-order and total indices per source, ranked by the total).
//!
//! The study is found in a folder by the names its two front ends give
//! it: `<trial>_uncertainty_*` (the pipeline with `UNCERTAINTY=1`, in the
//! pipeline's own folder) or `<trial>_*` (`make uncertainty` and the
//! workflow, in a folder of their own).

use std::path::{Path, PathBuf};

use msk_plot::Figure;

use super::page::Page;
use super::{num, rounded, CsvTable, LEVELS, NIOSH_N};
use crate::inputs::read_series;
use crate::types::Series;
use crate::ViewError;

/// One trial's Monte Carlo study.
#[derive(Debug, Clone)]
pub struct Uncertainty {
    /// The files' common prefix (`<dir>/<name>_`), for the report's text.
    pub prefix: PathBuf,
    /// The bands (time: percent of the cycle).
    pub bands: Series,
    /// The peaks' distributions.
    pub peaks: CsvTable,
    /// The indices (absent: the study ran without them).
    pub sobol: Option<CsvTable>,
}

/// The quantile columns of a curve in `<name>_bands.sto`, lowest first.
const QUANTILES: [&str; 5] = ["p2.5", "p25", "p50", "p75", "p97.5"];

impl Uncertainty {
    /// The study of `trial` in `dir`: the first of the names of the module
    /// docs whose `_bands.sto` is there (its `_peaks.csv` must be too);
    /// `None` when neither is.
    pub fn find(dir: &Path, trial: &str) -> Result<Option<Self>, ViewError> {
        for name in [format!("{trial}_uncertainty"), trial.to_string()] {
            if let Some(u) = Self::named(dir, &name)? {
                return Ok(Some(u));
            }
        }
        Ok(None)
    }

    /// The study whose files are `<dir>/<name>_*`; `None` without
    /// `<name>_bands.sto`.
    pub fn named(dir: &Path, name: &str) -> Result<Option<Self>, ViewError> {
        let file = |s: &str| dir.join(format!("{name}_{s}"));
        let (bands, peaks) = (file("bands.sto"), file("peaks.csv"));
        if !bands.is_file() {
            return Ok(None);
        }
        let Some(peaks_table) = CsvTable::read(&peaks)? else {
            return Err(ViewError::Input(format!(
                "{}: the uncertainty study {name} has its bands but no {name}_peaks.csv",
                dir.display()
            )));
        };
        if peaks_table.index("scalar").is_none() {
            return Err(ViewError::Input(format!(
                "{}: no `scalar` column; expected msk-uncertainty's peaks file",
                peaks.display()
            )));
        }
        Ok(Some(Self {
            prefix: dir.join(format!("{name}_")),
            bands: read_series(&bands)?,
            peaks: peaks_table,
            sobol: CsvTable::read(&file("sobol.csv"))?,
        }))
    }

    /// A curve's five quantiles over the cycle, when all are in the file.
    fn quantiles(&self, curve: &str) -> Option<Vec<Vec<f64>>> {
        QUANTILES
            .iter()
            .map(|q| self.bands.column_named(&format!("{curve}_{q}")))
            .collect()
    }

    /// A peak's row of the peaks file by its scalar name.
    fn peak(&self, scalar: &str) -> Option<&Vec<String>> {
        let j = self.peaks.index("scalar")?;
        self.peaks
            .rows
            .iter()
            .find(|r| r.get(j).map(String::as_str) == Some(scalar))
    }

    fn peak_value(&self, row: &[String], column: &str) -> f64 {
        self.peaks
            .index(column)
            .and_then(|j| row.get(j))
            .map_or(f64::NAN, |c| num(c))
    }

    /// Render the section into `page`.
    pub(crate) fn render(&self, page: &mut Page, trial: &str) -> Result<(), ViewError> {
        page.section("uncertainty", "Uncertainty");
        page.para(&format!(
            "Monte Carlo study of msk-uncertainty ({}*): the loads over the \
             handling cycle with their 50 % and 95 % bands over the sampled \
             inputs, each peak's 95 % interval and the sources ranked by their \
             Sobol indices (docs/uncertainty.md).",
            self.prefix.display()
        ));
        if let Some(row) = self.peak("L5_S1_compression_peak") {
            let runs = self.peak_value(row, "runs");
            page.para(&format!(
                "L5/S1 peak compression: median {:.0} N, 95 % interval {:.0} to {:.0} N over {:.0} runs; P(peak > 3400 N) = {:.3}.",
                self.peak_value(row, "p50"),
                self.peak_value(row, "p2.5"),
                self.peak_value(row, "p97.5"),
                runs,
                self.peak_value(row, "p_above_3400N"),
            ));
        }
        let x = &self.bands.time;
        for level in LEVELS {
            let Some(q) = self.quantiles(&format!("{level}_compression")) else {
                continue;
            };
            let name = level.replace('_', "/");
            let mut f = Figure::new(
                &format!("{trial}: {name} compression over the cycle, median and bands"),
                "handling cycle (%)",
                "compression (N)",
            );
            f.band(&format!("{name} 2.5-97.5 %"), x, &q[0], &q[4]);
            f.band(&format!("{name} 25-75 %"), x, &q[1], &q[3]);
            f.line(&format!("{name} median"), x, &q[2]);
            f.hline("NIOSH 3400 N", NIOSH_N);
            page.figure(&f)?;
        }
        let rows: Vec<Vec<String>> = self
            .peaks
            .rows
            .iter()
            .map(|r| {
                let p = self.peak_value(r, "p_above_3400N");
                vec![
                    r.first().cloned().unwrap_or_default(),
                    rounded(self.peak_value(r, "p50")),
                    format!(
                        "{} to {}",
                        rounded(self.peak_value(r, "p2.5")),
                        rounded(self.peak_value(r, "p97.5"))
                    ),
                    if p.is_finite() {
                        format!("{p:.3}")
                    } else {
                        "-".into()
                    },
                ]
            })
            .collect();
        page.table(&["peak", "median", "95 % interval", "P(> 3400 N)"], &rows);
        if let Some(s) = &self.sobol {
            let col = |n: &str| s.index(n);
            if let (Some(js), Some(jsrc), Some(jf), Some(jfe), Some(jt), Some(jte)) = (
                col("scalar"),
                col("source"),
                col("first_order"),
                col("first_order_se"),
                col("total"),
                col("total_se"),
            ) {
                let ranked: Vec<Vec<String>> = s
                    .rows
                    .iter()
                    .filter(|r| r.get(js).map(String::as_str) == Some("L5_S1_compression_peak"))
                    .map(|r| {
                        let c = |j: usize| r.get(j).map_or(f64::NAN, |v| num(v));
                        vec![
                            r.get(jsrc).cloned().unwrap_or_default(),
                            format!("{:.3} ± {:.3}", c(jt), c(jte)),
                            format!("{:.3} ± {:.3}", c(jf), c(jfe)),
                        ]
                    })
                    .collect();
                if !ranked.is_empty() {
                    page.para(
                        "Sources of the L5/S1 peak compression's variance, ranked by \
                         the total Sobol index (with its Monte Carlo standard error):",
                    );
                    page.table(&["source", "total index", "first-order index"], &ranked);
                }
            }
        }
        Ok(())
    }
}

//! The files of a Monte Carlo study, written as one set (all or none,
//! `msk_formats::atomic::FileSet`) into the output folder:
//!
//! - `<name>_bands.sto`: per point of the cycle (the time column holds
//!   0 to 100 %), `<curve>_p2.5`, `_p25`, `_p50`, `_p75`, `_p97.5`;
//! - `<name>_peaks.csv`: per scalar the runs, mean, SD, the five
//!   quantiles and, for compression peaks, P(peak > 3400 N);
//! - `<name>_sobol.csv`: per scalar and source the first-order and total
//!   indices with their standard errors, ranked by the total index;
//! - `<name>_runs.csv`: every run (row, matrix, scalars, error);
//! - `<name>_bands.svg`: the L5/S1 compression bands and median, the
//!   other levels' medians and the 3400 N limit;
//! - `<name>_summary.md`: the study in words, the sentence for a README.
//!
//! Numbers are printed with fixed decimals, so equal results give equal
//! bytes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use msk_formats::atomic::FileSet;
use msk_formats::{write_storage, Precision, Table, WriteOptions};
use msk_plot::Figure;

use crate::mc::{Run, Summary, Variant};
use crate::stats::LEVELS;
use crate::UncertaintyError;

/// The NIOSH action limit of L5/S1 compression (N).
pub const COMPRESSION_LIMIT: f64 = 3400.0;

fn level_name(p: f64) -> String {
    let pct = p * 100.0;
    if pct.fract() == 0.0 {
        format!("p{pct:.0}")
    } else {
        format!("p{pct:.1}")
    }
}

/// The exceedance threshold of each scalar: 3400 N for compression peaks.
pub fn thresholds(scalars: &[String]) -> Vec<f64> {
    scalars
        .iter()
        .map(|s| {
            if s.ends_with("compression_peak") {
                COMPRESSION_LIMIT
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

/// The bands as a storage table.
pub fn bands_table(s: &Summary, name: &str) -> Result<Table, UncertaintyError> {
    let mut labels = Vec::new();
    for c in &s.curves {
        for p in LEVELS {
            labels.push(format!("{c}_{}", level_name(p)));
        }
    }
    let mut t = Table::new(format!("{name}_bands"), labels);
    let points = s.bands.first().map_or(0, Vec::len);
    let mut row = Vec::with_capacity(s.curves.len() * LEVELS.len());
    for p in 0..points {
        row.clear();
        for band in &s.bands {
            row.extend_from_slice(&band[p]);
        }
        let x = 100.0 * p as f64 / (points.max(2) - 1) as f64;
        t.push_row(x, &row)?;
    }
    Ok(t)
}

/// `<name>_peaks.csv`.
pub fn peaks_csv(s: &Summary) -> String {
    let mut out = String::from("scalar,runs,mean,sd");
    for p in LEVELS {
        let _ = write!(out, ",{}", level_name(p));
    }
    out.push_str(",p_above_3400N\n");
    let thresholds = thresholds(&s.scalars);
    for ((name, d), t) in s.scalars.iter().zip(&s.distributions).zip(thresholds) {
        let _ = write!(out, "{name},{},{:.4},{:.4}", d.n, d.mean, d.sd);
        for q in d.levels {
            let _ = write!(out, ",{q:.4}");
        }
        if t.is_finite() {
            let _ = writeln!(out, ",{:.4}", d.exceedance);
        } else {
            out.push_str(",\n");
        }
    }
    out
}

/// `<name>_sobol.csv` (empty but for the header without sensitivity runs).
pub fn sobol_csv(s: &Summary) -> String {
    let mut out = String::from("scalar,source,rank,first_order,first_order_se,total,total_se\n");
    for (name, idx) in s.scalars.iter().zip(&s.indices) {
        let Some(idx) = idx else { continue };
        let mut order: Vec<usize> = (0..idx.len()).collect();
        order.sort_by(|&a, &b| idx[b].total.total_cmp(&idx[a].total).then(a.cmp(&b)));
        for (rank, &i) in order.iter().enumerate() {
            let x = idx[i];
            let _ = writeln!(
                out,
                "{name},{},{},{:.4},{:.4},{:.4},{:.4}",
                s.sources[i],
                rank + 1,
                x.first,
                x.first_se,
                x.total,
                x.total_se
            );
        }
    }
    out
}

/// `<name>_runs.csv`.
pub fn runs_csv(s: &Summary, runs: &[Run]) -> String {
    let mut out = String::from("row,matrix");
    for n in &s.scalars {
        let _ = write!(out, ",{n}");
    }
    out.push_str(",error\n");
    for r in runs {
        let m = match r.variant {
            Variant::A => "A".to_string(),
            Variant::B => "B".to_string(),
            Variant::AB(i) => format!("AB_{}", s.sources[i]),
        };
        let _ = write!(out, "{},{m}", r.row);
        if r.error.is_some() {
            for _ in &s.scalars {
                out.push(',');
            }
        } else {
            for v in &r.scalars {
                let _ = write!(out, ",{v:.4}");
            }
        }
        let e = r.error.as_deref().unwrap_or("").replace([',', '\n'], ";");
        let _ = writeln!(out, ",{e}");
    }
    out
}

/// The bands figure.
pub fn figure(s: &Summary, title: &str) -> Figure {
    let points = s.bands.first().map_or(0, Vec::len);
    let x: Vec<f64> = (0..points)
        .map(|p| 100.0 * p as f64 / (points.max(2) - 1) as f64)
        .collect();
    let mut f = Figure::new(title, "cycle (%)", "compression (N)");
    let col = |c: &str, k: usize| -> Option<Vec<f64>> {
        let i = s.curves.iter().position(|n| n == c)?;
        Some(s.bands[i].iter().map(|b| b[k]).collect())
    };
    if let (Some(lo), Some(hi)) = (col("L5_S1_compression", 0), col("L5_S1_compression", 4)) {
        f.band("L5/S1 2.5-97.5 %", &x, &lo, &hi);
    }
    if let (Some(lo), Some(hi)) = (col("L5_S1_compression", 1), col("L5_S1_compression", 3)) {
        f.band("L5/S1 25-75 %", &x, &lo, &hi);
    }
    for (c, label) in [
        ("L5_S1_compression", "L5/S1 median"),
        ("L4_L5_compression", "L4/L5 median"),
        ("L1_L2_compression", "L1/L2 median"),
    ] {
        if let Some(m) = col(c, 2) {
            f.line(label, &x, &m);
        }
    }
    f.hline("NIOSH limit 3400 N", COMPRESSION_LIMIT);
    f
}

/// The sentence that states the L5/S1 peak with its interval and
/// exceedance probability.
pub fn headline(s: &Summary, trial: &str) -> Option<String> {
    let i = s
        .scalars
        .iter()
        .position(|n| n == "L5_S1_compression_peak")?;
    let d = &s.distributions[i];
    let [lo, hi] = d.interval95();
    Some(format!(
        "{trial}: L5/S1 peak compression {:.0} N (median; 95 % interval {:.0} to {:.0} N over {} runs), P(peak > 3400 N) = {:.3}",
        d.levels[2], lo, hi, d.n, d.exceedance
    ))
}

/// `<name>_summary.md`.
pub fn summary_md(s: &Summary, trial: &str, settings: &str) -> String {
    let mut out = format!("# Uncertainty of {trial}\n\n{settings}\n\n");
    if let Some(h) = headline(s, trial) {
        let _ = writeln!(out, "{h}\n");
    }
    let _ = writeln!(
        out,
        "Sources: {}. Complete rows for the indices: {}. Failed runs: {}.\n",
        s.sources.join(", "),
        s.complete_rows,
        s.failures.len()
    );
    out.push_str("| scalar | median | 95 % interval | P(> 3400 N) |\n|---|---|---|---|\n");
    let thresholds = thresholds(&s.scalars);
    for ((name, d), t) in s.scalars.iter().zip(&s.distributions).zip(thresholds) {
        let [lo, hi] = d.interval95();
        let p = if t.is_finite() {
            format!("{:.3}", d.exceedance)
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "| {name} | {:.1} | {:.1} to {:.1} | {p} |",
            d.levels[2], lo, hi
        );
    }
    if let Some(Some(idx)) = s
        .scalars
        .iter()
        .position(|n| n == "L5_S1_compression_peak")
        .map(|i| &s.indices[i])
    {
        out.push_str("\nSobol indices of the L5/S1 peak compression (ranked by total):\n\n| source | first order | total |\n|---|---|---|\n");
        let mut order: Vec<usize> = (0..idx.len()).collect();
        order.sort_by(|&a, &b| idx[b].total.total_cmp(&idx[a].total).then(a.cmp(&b)));
        for i in order {
            let x = idx[i];
            let _ = writeln!(
                out,
                "| {} | {:.3} ± {:.3} | {:.3} ± {:.3} |",
                s.sources[i], x.first, x.first_se, x.total, x.total_se
            );
        }
    }
    for (row, v, e) in s.failures.iter().take(10) {
        let _ = writeln!(out, "\nfailed: row {row} {v:?}: {e}");
    }
    out
}

/// Write every file of the study into `dir` as `<name>_*`; returns their paths.
pub fn write_all(
    dir: &Path,
    name: &str,
    trial: &str,
    settings: &str,
    s: &Summary,
    runs: &[Run],
) -> Result<Vec<PathBuf>, UncertaintyError> {
    let bands = bands_table(s, name)?;
    let svg = figure(s, &format!("{trial}: L5/S1 compression over the cycle")).to_svg()?;
    std::fs::create_dir_all(dir).map_err(|e| {
        UncertaintyError::Computation(format!("{}: cannot create: {e}", dir.display()))
    })?;
    let mut set = FileSet::new(dir)?;
    write_storage(
        &set.stage(&format!("{name}_bands.sto")),
        &bands,
        &WriteOptions {
            precision: Precision::Fixed(6),
        },
    )?;
    let text = [
        ("peaks.csv", peaks_csv(s)),
        ("sobol.csv", sobol_csv(s)),
        ("runs.csv", runs_csv(s, runs)),
        ("bands.svg", svg),
        ("summary.md", summary_md(s, trial, settings)),
    ];
    for (suffix, body) in text {
        msk_formats::atomic::write_atomic_str(&set.stage(&format!("{name}_{suffix}")), &body)?;
    }
    Ok(set.commit()?)
}

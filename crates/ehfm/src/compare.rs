//! The comparison of the approaches on one trial (thesis 4.4, tables 4.1
//! and 4.2, figure 4.5): each approach's joint reaction (JRA) and pelvis
//! residual (ID) files over the handling phase give
//!
//! - the raw peak compression (frame maximum) and where it is;
//! - the time-normalized curves (101 points over the handling phase,
//!   `msk_normalize::timenorm`) of compression and resultant, and their
//!   maxima over the lifting and lowering halves (the first and last 50
//!   points);
//! - equation 4.11, `100 (max_i - max_1) / max_1`, of the resultant's
//!   half maxima against approach 1 (table 4.1);
//! - the RMS of the six pelvis residuals (`F?/M?_ground_at_com`, table
//!   4.2) over the same window;
//! - the spread of the peak compression across approaches, `max - min`,
//!   absolute and relative to approach 1 (chapter 4 reports up to 35 %).
//!
//! The window is the handling phase cut to the rows every approach's JRA
//! file covers, so every approach is normalized over the same instants.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use msk_formats::Table;
use msk_normalize::timenorm::{cycle_peaks, percent_axis, relative_difference, resample};

use crate::EhfmError;

/// The six pelvis residuals of table 4.2, as `msk-id --residuals` names them.
pub const RESIDUALS: [&str; 6] = [
    "FX_ground_at_com",
    "FY_ground_at_com",
    "FZ_ground_at_com",
    "MX_ground_at_com",
    "MY_ground_at_com",
    "MZ_ground_at_com",
];

/// One approach's results on a trial.
#[derive(Debug, Clone)]
pub struct ApproachRun {
    /// Approach number (1 to 5).
    pub approach: u8,
    /// Its joint reactions (`msk-jra --resultant --decompose JOINT`).
    pub jra: Table,
    /// Where `jra` came from (for errors).
    pub jra_path: PathBuf,
    /// Its ID residuals (`msk-id --residuals`), when run.
    pub residuals: Option<(Table, PathBuf)>,
}

/// Settings of [`compare`].
#[derive(Debug, Clone, PartialEq)]
pub struct CompareOptions {
    /// Joint whose reaction is compared (JRA's column prefix).
    pub joint: String,
    /// Points of the normalized curves (101 in chapter 4.4.1).
    pub points: usize,
    /// Handling phase `[load on, load off]` (s).
    pub window: [f64; 2],
}

/// What [`compare`] finds for one approach.
#[derive(Debug, Clone, PartialEq)]
pub struct ApproachSummary {
    /// Approach number.
    pub approach: u8,
    /// Frame maximum of the compression in the window (N).
    pub peak_compression: f64,
    /// Its time (s).
    pub peak_time: f64,
    /// Normalized compression maxima over the lifting and lowering halves (N).
    pub compression_halves: [f64; 2],
    /// Normalized resultant maxima over the lifting and lowering halves (N).
    pub resultant_halves: [f64; 2],
    /// Equation 4.11 of the resultant half maxima against approach 1 (%).
    pub relative_to_1: Option<[f64; 2]>,
    /// RMS of the six pelvis residuals ([`RESIDUALS`] order; N, N m).
    pub residual_rms: Option<[f64; 6]>,
    /// Normalized compression curve (N).
    pub compression_curve: Vec<f64>,
}

/// The comparison of the approaches on one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Trial name.
    pub trial: String,
    /// Joint compared.
    pub joint: String,
    /// The window actually used (s).
    pub window: [f64; 2],
    /// One row per approach, in the order given.
    pub approaches: Vec<ApproachSummary>,
}

pub(crate) fn column(table: &Table, name: &str, path: &Path) -> Result<Vec<f64>, EhfmError> {
    let j = table.column_index(name).ok_or_else(|| {
        EhfmError::input(
            path,
            format!("no column `{name}` (expected msk-jra --resultant --decompose output)"),
        )
    })?;
    Ok(table.column(j).collect())
}

pub(crate) fn resultant_column(
    table: &Table,
    joint: &str,
    path: &Path,
) -> Result<Vec<f64>, EhfmError> {
    let prefix = format!("{joint}_on_");
    let name = table
        .labels
        .iter()
        .find(|l| l.starts_with(&prefix) && l.ends_with("_resultant"))
        .ok_or_else(|| {
            EhfmError::input(
                path,
                format!("no column `{joint}_on_<body>_in_<frame>_resultant` (run msk-jra with --resultant)"),
            )
        })?;
    column(table, name, path)
}

fn normalize_err(path: &Path) -> impl Fn(msk_normalize::error::NormalizeError) -> EhfmError + '_ {
    move |e| EhfmError::input(path, e.to_string())
}

/// Compare the approaches' results (rules in the module docs).
pub fn compare(
    trial: &str,
    runs: &[ApproachRun],
    options: &CompareOptions,
) -> Result<Comparison, EhfmError> {
    let Some(first) = runs.first() else {
        return Err(EhfmError::input(trial, "no approach to compare"));
    };
    let [mut start, mut end] = options.window;
    for r in runs {
        let (Some(&t0), Some(&t1)) = (r.jra.time.first(), r.jra.time.last()) else {
            return Err(EhfmError::input(&r.jra_path, "no rows"));
        };
        start = start.max(t0);
        end = end.min(t1);
    }
    if start >= end {
        return Err(EhfmError::input(
            &first.jra_path,
            format!(
                "the approaches' joint reactions share no part of the handling phase [{}, {}]",
                options.window[0], options.window[1]
            ),
        ));
    }
    let mut approaches = Vec::with_capacity(runs.len());
    for r in runs {
        let p = &r.jra_path;
        let compression = column(&r.jra, &format!("{}_compression", options.joint), p)?;
        let resultant = resultant_column(&r.jra, &options.joint, p)?;
        let (mut peak, mut peak_time) = (f64::NEG_INFINITY, f64::NAN);
        for (t, c) in r.jra.time.iter().zip(&compression) {
            if *t >= start && *t <= end && *c > peak {
                (peak, peak_time) = (*c, *t);
            }
        }
        let curve = resample(&r.jra.time, &compression, start, end, options.points)
            .map_err(normalize_err(p))?;
        let res_curve = resample(&r.jra.time, &resultant, start, end, options.points)
            .map_err(normalize_err(p))?;
        let cp = cycle_peaks(&curve).map_err(normalize_err(p))?;
        let rp = cycle_peaks(&res_curve).map_err(normalize_err(p))?;
        let residual_rms = match &r.residuals {
            None => None,
            Some((table, path)) => {
                let mut rms = [0.0; 6];
                for (k, name) in RESIDUALS.iter().enumerate() {
                    let v = column(table, name, path)?;
                    let (mut ss, mut n) = (0.0, 0usize);
                    for (t, x) in table.time.iter().zip(&v) {
                        if *t >= start && *t <= end {
                            ss += x * x;
                            n += 1;
                        }
                    }
                    if n == 0 {
                        return Err(EhfmError::input(
                            path,
                            format!("no residual rows in the window [{start}, {end}]"),
                        ));
                    }
                    rms[k] = (ss / n as f64).sqrt();
                }
                Some(rms)
            }
        };
        approaches.push(ApproachSummary {
            approach: r.approach,
            peak_compression: peak,
            peak_time,
            compression_halves: [cp.lifting.value, cp.lowering.value],
            resultant_halves: [rp.lifting.value, rp.lowering.value],
            relative_to_1: None,
            residual_rms,
            compression_curve: curve,
        });
    }
    if let Some(reference) = approaches.iter().find(|a| a.approach == 1).cloned() {
        for a in &mut approaches {
            let rd = |k: usize| {
                relative_difference(a.resultant_halves[k], reference.resultant_halves[k])
            };
            a.relative_to_1 = Some([
                rd(0).map_err(normalize_err(&first.jra_path))?,
                rd(1).map_err(normalize_err(&first.jra_path))?,
            ]);
        }
    }
    Ok(Comparison {
        trial: trial.to_owned(),
        joint: options.joint.clone(),
        window: [start, end],
        approaches,
    })
}

/// Spread of the peak compression across approaches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// Largest peak (N) and its approach.
    pub max: (f64, u8),
    /// Smallest peak (N) and its approach.
    pub min: (f64, u8),
    /// `max - min` as a percentage of approach 1's peak, when run.
    pub percent_of_1: Option<f64>,
}

impl Comparison {
    /// The spread of the peak compression (`None` without approaches).
    pub fn spread(&self) -> Option<Spread> {
        let a = &self.approaches;
        let max = a
            .iter()
            .max_by(|x, y| x.peak_compression.total_cmp(&y.peak_compression))?;
        let min = a
            .iter()
            .min_by(|x, y| x.peak_compression.total_cmp(&y.peak_compression))?;
        let d = max.peak_compression - min.peak_compression;
        let percent_of_1 = a
            .iter()
            .find(|x| x.approach == 1)
            .map(|r| 100.0 * d / r.peak_compression);
        Some(Spread {
            max: (max.peak_compression, max.approach),
            min: (min.peak_compression, min.approach),
            percent_of_1,
        })
    }

    /// One CSV row per approach.
    pub fn to_csv(&self) -> String {
        let j = &self.joint;
        let mut s = format!(
            "trial,approach,{j}_peak_compression_N,peak_time_s,{j}_lifting_max_compression_N,{j}_lowering_max_compression_N,{j}_lifting_max_resultant_N,{j}_lowering_max_resultant_N,rd_lifting_vs_1_pct,rd_lowering_vs_1_pct"
        );
        for r in RESIDUALS {
            let _ = write!(s, ",rms_{r}");
        }
        s.push('\n');
        let opt = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
        for a in &self.approaches {
            let _ = write!(
                s,
                "{},{},{},{},{},{},{},{},{},{}",
                self.trial,
                a.approach,
                a.peak_compression,
                a.peak_time,
                a.compression_halves[0],
                a.compression_halves[1],
                a.resultant_halves[0],
                a.resultant_halves[1],
                opt(a.relative_to_1.map(|r| r[0])),
                opt(a.relative_to_1.map(|r| r[1])),
            );
            for k in 0..6 {
                let _ = write!(s, ",{}", opt(a.residual_rms.map(|r| r[k])));
            }
            s.push('\n');
        }
        s
    }

    /// A Markdown table (rounded) and the spread.
    pub fn to_markdown(&self) -> String {
        let j = &self.joint;
        let mut s = format!(
            "Trial `{}`, {j}, handling phase {:.3} to {:.3} s.\n\n| approach | peak compression (N) | at (s) | max compression lifting / lowering (N) | max resultant lifting / lowering (N) | eq. 4.11 vs 1 lifting / lowering (%) | pelvis residual RMS FX FY FZ (N) | MX MY MZ (N m) |\n|---|---:|---:|---:|---:|---:|---:|---:|\n",
            self.trial, self.window[0], self.window[1]
        );
        for a in &self.approaches {
            let rd = a
                .relative_to_1
                .map(|r| format!("{:+.1} / {:+.1}", r[0], r[1]))
                .unwrap_or_else(|| "-".into());
            let (f, m) = a
                .residual_rms
                .map(|r| {
                    (
                        format!("{:.1} {:.1} {:.1}", r[0], r[1], r[2]),
                        format!("{:.1} {:.1} {:.1}", r[3], r[4], r[5]),
                    )
                })
                .unwrap_or_else(|| ("-".into(), "-".into()));
            let _ = writeln!(
                s,
                "| {} | {:.0} | {:.3} | {:.0} / {:.0} | {:.0} / {:.0} | {rd} | {f} | {m} |",
                a.approach,
                a.peak_compression,
                a.peak_time,
                a.compression_halves[0],
                a.compression_halves[1],
                a.resultant_halves[0],
                a.resultant_halves[1],
            );
        }
        if let Some(sp) = self.spread() {
            let pct = sp
                .percent_of_1
                .map(|p| format!(", {p:.1} % of approach 1's"))
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "\nSpread of the peak compression: {:.0} N (approach {} {:.0} N to approach {} {:.0} N){pct}.",
                sp.max.0 - sp.min.0,
                sp.min.1,
                sp.min.0,
                sp.max.1,
                sp.max.0
            );
        }
        s
    }

    /// The normalized compression curves as CSV: percent of handling, one
    /// column per approach.
    pub fn curves_csv(&self) -> String {
        let n = self
            .approaches
            .first()
            .map_or(0, |a| a.compression_curve.len());
        let mut s = String::from("percent_handling");
        for a in &self.approaches {
            let _ = write!(s, ",approach{}_{}_compression", a.approach, self.joint);
        }
        s.push('\n');
        for (i, p) in percent_axis(n).iter().enumerate() {
            let _ = write!(s, "{p}");
            for a in &self.approaches {
                let _ = write!(s, ",{}", a.compression_curve[i]);
            }
            s.push('\n');
        }
        s
    }

    /// Figure 4.5: the normalized compression of every approach (SVG),
    /// with the 3400 N NIOSH limit.
    pub fn plot(&self, path: &Path) -> Result<(), EhfmError> {
        use msk_normalize::plot::{plot_figure, Figure};
        let n = self
            .approaches
            .first()
            .map_or(0, |a| a.compression_curve.len());
        let x = percent_axis(n);
        let mut figure = Figure::new(
            &format!(
                "{}: {} compression by hand-load approach",
                self.trial, self.joint
            ),
            "handling phase (%)",
            "compression (N)",
        );
        for a in &self.approaches {
            figure.line(
                &format!("approach {}", a.approach),
                &x,
                &a.compression_curve,
            );
        }
        figure.hline("NIOSH limit 3400 N", 3400.0);
        plot_figure(path, &figure).map_err(|e| EhfmError::Computation(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jra(t: &[f64], c: impl Fn(f64) -> f64) -> Table {
        let mut table = Table::new(
            "jra",
            vec![
                "L5_S1_on_lumbar5_in_lumbar5_resultant".into(),
                "L5_S1_compression".into(),
            ],
        );
        for &ti in t {
            table.time.push(ti);
            table.data.extend([2.0 * c(ti), c(ti)]);
        }
        table
    }

    #[test]
    fn peaks_halves_and_relative_difference_of_known_curves() {
        // Approach 1: a hump peaking 1000 N at 25 % and 800 N at 75 %;
        // approach 2: the same scaled by 1.1, so eq. 4.11 is +10 % on both
        // halves and the spread is 100 N, 10 % of approach 1.
        let t: Vec<f64> = (0..=400).map(|i| i as f64 * 0.005).collect();
        let f1 = |t: f64| {
            if t < 1.0 {
                1000.0 * (std::f64::consts::PI * t).sin()
            } else {
                800.0 * (std::f64::consts::PI * (t - 1.0)).sin()
            }
        };
        let runs: Vec<ApproachRun> = [(1u8, 1.0), (2, 1.1)]
            .iter()
            .map(|&(a, k)| ApproachRun {
                approach: a,
                jra: jra(&t, |x| k * f1(x)),
                jra_path: PathBuf::from(format!("a{a}.sto")),
                residuals: None,
            })
            .collect();
        let options = CompareOptions {
            joint: "L5_S1".into(),
            points: 101,
            window: [0.0, 2.0],
        };
        let c = compare("x", &runs, &options).unwrap();
        let a1 = &c.approaches[0];
        assert!((a1.peak_compression - 1000.0).abs() < 1e-9);
        assert!((a1.peak_time - 0.5).abs() < 1e-12);
        assert!((a1.compression_halves[0] - 1000.0).abs() < 1e-9);
        assert!((a1.compression_halves[1] - 800.0).abs() < 1e-9);
        assert!((a1.resultant_halves[1] - 1600.0).abs() < 1e-9);
        let rd = c.approaches[1].relative_to_1.unwrap();
        assert!((rd[0] - 10.0).abs() < 1e-9 && (rd[1] - 10.0).abs() < 1e-9);
        let s = c.spread().unwrap();
        assert!((s.max.0 - s.min.0 - 100.0).abs() < 1e-9);
        assert_eq!((s.max.1, s.min.1), (2, 1));
        assert!((s.percent_of_1.unwrap() - 10.0).abs() < 1e-9);
    }
}

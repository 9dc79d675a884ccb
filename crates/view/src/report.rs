//! Self-contained HTML reports (inline SVG from msk-plot, inline CSS, no
//! script, no network).
//!
//! - [`TrialReport`]: one trial's pipeline folder. Sections, each present
//!   when its inputs exist: the trial; IK marker errors with the worst
//!   markers; coordinates; pelvis residuals against 5 % body weight; SO
//!   unsolved frames, reserve use and an activation heat map; L5/S1,
//!   L4/L5 and L1/L2 compression and shear against the 3400 N NIOSH line;
//!   the five hand-load approaches on the normalized cycle; the stages'
//!   warnings.
//! - [`ComparisonReport`]: the EHF&M comparison folder (tools/ehfm):
//!   thesis tables 4.1 (L5/S1 compression by approach) and 4.2 (pelvis
//!   residuals), figure 4.5 (the L5/S1 resultant of every approach over the
//!   handling phase, one plot per trial) and the agreement tables.
//!
//! Gathering reads files by the names the Makefiles give them; rendering
//! works on the gathered data only.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use msk_plot::{escape, Figure, HeatMap};

use crate::inputs::read_series;
use crate::types::Series;
use crate::ViewError;

/// The NIOSH compression limit (N).
pub const NIOSH_N: f64 = 3400.0;
/// Spinal levels reported, as JRA names them.
pub const LEVELS: [&str; 3] = ["L5_S1", "L4_L5", "L1_L2"];

/// Per-marker IK error over a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerError {
    /// Marker name.
    pub name: String,
    /// RMS distance (m).
    pub rms: f64,
    /// Largest distance (m).
    pub max: f64,
}

/// A small CSV table (header and rows of text cells).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CsvTable {
    /// Column names.
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<String>>,
}

impl CsvTable {
    /// Parse comma-separated text (no quoting: the stages write none).
    pub fn parse(text: &str) -> Self {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let split = |l: &str| l.split(',').map(|c| c.trim().to_string()).collect();
        let header = lines.next().map(split).unwrap_or_default();
        Self {
            header,
            rows: lines.map(split).collect(),
        }
    }

    /// Read a CSV file, `None` when absent.
    pub fn read(path: &Path) -> Result<Option<Self>, ViewError> {
        if !path.is_file() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| ViewError::Input(format!("{}: {e}", path.display())))?;
        Ok(Some(Self::parse(&text)))
    }

    /// A column's index.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// What a trial report shows.
#[derive(Debug, Clone, Default)]
pub struct TrialReport {
    /// Trial name.
    pub trial: String,
    /// Model name and mass (kg), when the model was given.
    pub model: Option<(String, f64)>,
    /// Gravity (m/s²) for body weight.
    pub gravity: f64,
    /// IK coordinates.
    pub coordinates: Option<Series>,
    /// Which coordinates are translations.
    pub translational: Vec<String>,
    /// IK marker errors over time (`_ik_marker_errors.sto`).
    pub marker_errors: Option<Series>,
    /// Per-marker errors, worst first.
    pub worst_markers: Vec<MarkerError>,
    /// Pelvis residuals (`_residuals.sto`).
    pub residuals: Option<Series>,
    /// SO activations.
    pub activations: Option<Series>,
    /// SO actuator forces.
    pub forces: Option<Series>,
    /// SO diagnostics (status per frame).
    pub diagnostics: Option<Series>,
    /// Muscle names (to tell reserves from muscles).
    pub muscles: Vec<String>,
    /// JRA loads.
    pub jra: Option<Series>,
    /// Hand-load approaches on the normalized cycle: (label, percent, compression N).
    pub approaches: Vec<Curve>,
    /// Warnings the stages printed: (log file, line).
    pub warnings: Vec<(String, String)>,
}

fn optional_series(path: &Path) -> Result<Option<Series>, ViewError> {
    if path.is_file() {
        read_series(path).map(Some)
    } else {
        Ok(None)
    }
}

/// The first file in `dir` whose name passes `keep`, in name order.
fn find(dir: &Path, keep: impl Fn(&str) -> bool) -> Option<PathBuf> {
    let mut names: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(&keep))
        .collect();
    names.sort();
    names.into_iter().next()
}

impl TrialReport {
    /// Gather trial `trial` from pipeline folder `dir` (files named as
    /// tools/pipeline names them); `ehfm` is the EHF&M folder holding
    /// `<trial>_compare_curves.csv`.
    pub fn gather(dir: &Path, trial: &str, ehfm: Option<&Path>) -> Result<Self, ViewError> {
        if !dir.is_dir() {
            return Err(ViewError::Input(format!(
                "{}: not a folder; expected a pipeline output folder",
                dir.display()
            )));
        }
        let file = |suffix: &str| dir.join(format!("{trial}{suffix}"));
        let mut r = TrialReport {
            trial: trial.to_string(),
            gravity: 9.80665,
            coordinates: optional_series(&file("_ik.mot"))?,
            marker_errors: optional_series(&file("_ik_marker_errors.sto"))?,
            residuals: optional_series(&file("_residuals.sto"))?,
            ..Self::default()
        };
        // SO (msk-so or msk-scso prefix) and the JRA of it.
        for prefix in ["so", "scso"] {
            let so = dir.join(format!("{trial}_{prefix}"));
            let f = |kind: &str| so.join(format!("{prefix}_StaticOptimization_{kind}.sto"));
            if f("activation").is_file() {
                r.activations = optional_series(&f("activation"))?;
                r.forces = optional_series(&f("force"))?;
                r.diagnostics = optional_series(&f("diagnostics"))?;
                r.jra = optional_series(&file(&format!("_jra_{prefix}.sto")))?;
                break;
            }
        }
        if r.jra.is_none() {
            if let Some(p) = find(dir, |n| {
                n.starts_with(&format!("{trial}_jra")) && n.ends_with(".sto")
            }) {
                r.jra = Some(read_series(&p)?);
            }
        }
        if let Some(e) = ehfm {
            if let Some(t) = CsvTable::read(&e.join(format!("{trial}_compare_curves.csv")))? {
                let x: Vec<f64> = t.rows.iter().map(|row| num(&row[0])).collect();
                for (j, h) in t.header.iter().enumerate().skip(1) {
                    let y = t
                        .rows
                        .iter()
                        .map(|row| row.get(j).map_or(f64::NAN, |c| num(c)));
                    let label = h
                        .strip_prefix("approach")
                        .and_then(|s| s.split('_').next())
                        .map_or_else(|| h.clone(), |n| format!("approach {n}"));
                    r.approaches.push((label, x.clone(), y.collect()));
                }
            }
        }
        // Warnings from the stages' logs.
        let mut logs: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| ViewError::Input(format!("{}: {e}", dir.display())))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(&format!("{trial}_")) && n.ends_with(".log"))
            })
            .collect();
        logs.sort();
        for log in logs {
            let text = std::fs::read_to_string(&log).unwrap_or_default();
            let name = log
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            for line in text.lines() {
                if line.to_ascii_lowercase().contains("warning") {
                    r.warnings.push((name.clone(), line.trim().to_string()));
                }
            }
        }
        Ok(r)
    }

    /// Body weight (N), when the model is known.
    pub fn body_weight(&self) -> Option<f64> {
        self.model.as_ref().map(|(_, m)| m * self.gravity)
    }

    /// The report as one HTML page.
    pub fn to_html(&self) -> Result<String, ViewError> {
        let mut page = Page::new(&format!("Trial {}", self.trial));
        self.trial_section(&mut page);
        self.ik_section(&mut page)?;
        self.coordinate_section(&mut page)?;
        self.residual_section(&mut page)?;
        self.so_section(&mut page)?;
        self.jra_section(&mut page)?;
        if !self.approaches.is_empty() {
            page.section("approaches", "Hand-load approaches on the normalized cycle");
            let mut f = Figure::new(
                &format!("{}: L5/S1 compression by hand-load approach", self.trial),
                "handling phase (%)",
                "compression (N)",
            );
            for (label, x, y) in &self.approaches {
                f.line(label, x, y);
            }
            f.hline("NIOSH 3400 N", NIOSH_N);
            page.figure(&f)?;
        }
        if !self.warnings.is_empty() {
            page.section("warnings", "Warnings the stages printed");
            page.warnings(&self.warnings);
        }
        Ok(page.finish())
    }

    fn trial_section(&self, page: &mut Page) {
        page.section("trial", "The trial");
        let mut rows: Vec<(String, String)> = vec![("trial".into(), self.trial.clone())];
        if let Some((name, mass)) = &self.model {
            rows.push(("model".into(), name.clone()));
            rows.push(("mass".into(), format!("{mass:.2} kg")));
            if let Some(bw) = self.body_weight() {
                rows.push(("body weight".into(), format!("{bw:.1} N")));
            }
        }
        if let Some(c) = &self.coordinates {
            rows.push(("frames".into(), c.len().to_string()));
            if let (Some(a), Some(b)) = (c.time.first(), c.time.last()) {
                rows.push(("time range".into(), format!("{a:.3} s to {b:.3} s")));
            }
        }
        let stages: Vec<&str> = [
            ("IK", self.coordinates.is_some()),
            ("ID residuals", self.residuals.is_some()),
            ("SO", self.activations.is_some()),
            ("JRA", self.jra.is_some()),
            ("EHF&M", !self.approaches.is_empty()),
        ]
        .iter()
        .filter(|s| s.1)
        .map(|s| s.0)
        .collect();
        rows.push(("stage outputs found".into(), stages.join(", ")));
        page.key_values(&rows);
    }

    fn ik_section(&self, page: &mut Page) -> Result<(), ViewError> {
        let Some(e) = &self.marker_errors else {
            return Ok(());
        };
        page.section("ik", "IK marker errors");
        let mut f = Figure::new(
            &format!("{}: IK marker errors", self.trial),
            "time (s)",
            "marker error (mm)",
        );
        for (col, label) in [("marker_error_RMS", "RMS"), ("marker_error_max", "largest")] {
            if let Some(v) = e.column_named(col) {
                let mm: Vec<f64> = v.iter().map(|x| 1000.0 * x).collect();
                f.line(label, &e.time, &mm);
            }
        }
        page.figure(&f)?;
        if !self.worst_markers.is_empty() {
            page.para("Worst markers over the trial:");
            let rows: Vec<Vec<String>> = self
                .worst_markers
                .iter()
                .take(8)
                .map(|m| {
                    vec![
                        m.name.clone(),
                        format!("{:.1}", 1000.0 * m.rms),
                        format!("{:.1}", 1000.0 * m.max),
                    ]
                })
                .collect();
            page.table(&["marker", "RMS error (mm)", "largest error (mm)"], &rows);
        }
        Ok(())
    }

    fn coordinate_section(&self, page: &mut Page) -> Result<(), ViewError> {
        let Some(c) = &self.coordinates else {
            return Ok(());
        };
        page.section("coordinates", "Coordinates");
        let unit = if c.in_degrees { "deg" } else { "rad" };
        let range = |j: usize| {
            let v = c.column(j);
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            (lo, hi)
        };
        let (mut rot, mut trans): (Vec<usize>, Vec<usize>) = (0..c.labels.len())
            .partition(|&j| !self.translational.iter().any(|t| t == &c.labels[j]));
        let by_range = |v: &mut Vec<usize>| {
            v.sort_by(|&a, &b| {
                let (ra, rb) = (range(a), range(b));
                (rb.1 - rb.0).total_cmp(&(ra.1 - ra.0))
            })
        };
        by_range(&mut rot);
        by_range(&mut trans);
        let mut f = Figure::new(
            &format!("{}: the eight rotations that move most", self.trial),
            "time (s)",
            &format!("angle ({unit})"),
        );
        for &j in rot.iter().take(8) {
            f.line(&c.labels[j], &c.time, &c.column(j));
        }
        if !f.series.is_empty() {
            page.figure(&f)?;
        }
        if !trans.is_empty() {
            let mut f = Figure::new(
                &format!("{}: translations", self.trial),
                "time (s)",
                "position (m)",
            );
            for &j in trans.iter().take(6) {
                f.line(&c.labels[j], &c.time, &c.column(j));
            }
            page.figure(&f)?;
        }
        let rows: Vec<Vec<String>> = (0..c.labels.len())
            .map(|j| {
                let (lo, hi) = range(j);
                vec![c.labels[j].clone(), format!("{lo:.2}"), format!("{hi:.2}")]
            })
            .collect();
        page.details(
            &format!("All {} coordinates (range)", c.labels.len()),
            &["coordinate", "min", "max"],
            &rows,
        );
        Ok(())
    }

    fn residual_section(&self, page: &mut Page) -> Result<(), ViewError> {
        let Some(r) = &self.residuals else {
            return Ok(());
        };
        page.section("residuals", "Pelvis residuals");
        let forces: Vec<usize> = (0..r.labels.len())
            .filter(|&j| r.labels[j].ends_with("_force"))
            .collect();
        let moments: Vec<usize> = (0..r.labels.len())
            .filter(|&j| r.labels[j].ends_with("_moment"))
            .collect();
        let mut f = Figure::new(
            &format!("{}: pelvis residual forces", self.trial),
            "time (s)",
            "force (N)",
        );
        for &j in &forces {
            f.line(&r.labels[j], &r.time, &r.column(j));
        }
        if let Some(bw) = self.body_weight() {
            f.hband(
                &format!("±5 % body weight ({:.0} N)", 0.05 * bw),
                -0.05 * bw,
                0.05 * bw,
            );
        }
        page.figure(&f)?;
        let mut m = Figure::new(
            &format!("{}: pelvis residual moments", self.trial),
            "time (s)",
            "moment (N m)",
        );
        for &j in &moments {
            m.line(&r.labels[j], &r.time, &r.column(j));
        }
        page.figure(&m)?;
        let rows: Vec<Vec<String>> = forces
            .iter()
            .chain(&moments)
            .map(|&j| {
                let v = r.column(j);
                let rms = (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
                let max = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                let pct = match (self.body_weight(), r.labels[j].ends_with("_force")) {
                    (Some(bw), true) => format!("{:.1}", 100.0 * max / bw),
                    _ => "-".into(),
                };
                vec![
                    r.labels[j].clone(),
                    format!("{rms:.2}"),
                    format!("{max:.2}"),
                    pct,
                ]
            })
            .collect();
        page.table(
            &["residual", "RMS", "largest |value|", "largest (% BW)"],
            &rows,
        );
        Ok(())
    }

    fn so_section(&self, page: &mut Page) -> Result<(), ViewError> {
        let Some(a) = &self.activations else {
            return Ok(());
        };
        page.section("so", "Static optimization");
        if let Some(d) = &self.diagnostics {
            if let Some(status) = d.column_named("status") {
                let bad: Vec<f64> = status
                    .iter()
                    .zip(&d.time)
                    .filter(|(s, _)| **s != 0.0)
                    .map(|(_, t)| *t)
                    .collect();
                let text = if bad.is_empty() {
                    format!("All {} frames solved.", status.len())
                } else {
                    format!(
                        "{} of {} frames unsolved (least-violating or failed), at {}{}.",
                        bad.len(),
                        status.len(),
                        bad.iter()
                            .take(12)
                            .map(|t| format!("{t:.3} s"))
                            .collect::<Vec<_>>()
                            .join(", "),
                        if bad.len() > 12 { ", ..." } else { "" }
                    )
                };
                page.para(&text);
            }
        }
        let is_muscle = |l: &str| self.muscles.is_empty() || self.muscles.iter().any(|m| m == l);
        let muscles: Vec<usize> = (0..a.labels.len())
            .filter(|&j| {
                is_muscle(&a.labels[j])
                    && (!self.muscles.is_empty()
                        || !a.labels[j].starts_with("reserve")
                            && !a.labels[j].starts_with("residual"))
            })
            .collect();
        let reserves: Vec<&String> = a
            .labels
            .iter()
            .enumerate()
            .filter(|(j, _)| !muscles.contains(j))
            .map(|(_, l)| l)
            .collect();
        if let (Some(fs), false) = (&self.forces, reserves.is_empty()) {
            let mut cols: Vec<(usize, f64)> = reserves
                .iter()
                .filter_map(|l| fs.index(l))
                .map(|j| (j, fs.column(j).iter().fold(0.0f64, |m, x| m.max(x.abs()))))
                .collect();
            cols.sort_by(|x, y| y.1.total_cmp(&x.1));
            let mut f = Figure::new(
                &format!(
                    "{}: reserve and residual actuators (largest eight)",
                    self.trial
                ),
                "time (s)",
                "force (N) or moment (N m)",
            );
            for &(j, _) in cols.iter().take(8) {
                f.line(&fs.labels[j], &fs.time, &fs.column(j));
            }
            page.figure(&f)?;
            let rows: Vec<Vec<String>> = cols
                .iter()
                .map(|&(j, m)| vec![fs.labels[j].clone(), format!("{m:.2}")])
                .collect();
            page.details(
                &format!("All {} reserve and residual actuators", rows.len()),
                &["actuator", "largest |force|"],
                &rows,
            );
        }
        if !muscles.is_empty() {
            let n = a.len();
            let mut values = Vec::with_capacity(muscles.len() * n);
            for &j in &muscles {
                values.extend(a.column(j));
            }
            let h = HeatMap {
                title: format!("{}: muscle activations", self.trial),
                x_label: "time (s)".into(),
                y_label: "muscle".into(),
                value_label: "activation (-)".into(),
                rows: muscles.iter().map(|&j| a.labels[j].clone()).collect(),
                x: a.time.clone(),
                values,
                range: (0.0, 1.0),
                width: 900,
            };
            page.svg(&h.to_svg().map_err(|e| ViewError::Compute(e.to_string()))?);
        }
        Ok(())
    }

    fn jra_section(&self, page: &mut Page) -> Result<(), ViewError> {
        let Some(j) = &self.jra else {
            return Ok(());
        };
        let levels: Vec<&str> = LEVELS
            .iter()
            .copied()
            .filter(|l| j.index(&format!("{l}_compression")).is_some())
            .collect();
        if levels.is_empty() {
            return Ok(());
        }
        page.section("jra", "Lumbar joint loads");
        let mut c = Figure::new(
            &format!("{}: lumbar compression", self.trial),
            "time (s)",
            "compression (N)",
        );
        let mut s = Figure::new(
            &format!("{}: lumbar shear", self.trial),
            "time (s)",
            "shear (N)",
        );
        let mut rows = Vec::new();
        for l in &levels {
            let name = l.replace('_', "/");
            if let Some(v) = j.column_named(&format!("{l}_compression")) {
                let (k, peak) =
                    v.iter()
                        .enumerate()
                        .fold(
                            (0, f64::NEG_INFINITY),
                            |acc, (k, &x)| if x > acc.1 { (k, x) } else { acc },
                        );
                rows.push(vec![
                    name.clone(),
                    format!("{peak:.0}"),
                    format!("{:.3}", j.time.get(k).copied().unwrap_or(f64::NAN)),
                    format!("{:.0}", 100.0 * peak / NIOSH_N),
                ]);
                c.line(&format!("{name} compression"), &j.time, &v);
            }
            for axis in ["x", "z"] {
                if let Some(v) = j.column_named(&format!("{l}_shear_{axis}")) {
                    s.line(&format!("{name} shear {axis}"), &j.time, &v);
                }
            }
        }
        c.hline("NIOSH 3400 N", NIOSH_N);
        page.figure(&c)?;
        if !s.series.is_empty() {
            page.figure(&s)?;
        }
        page.table(
            &[
                "level",
                "peak compression (N)",
                "at (s)",
                "% of NIOSH 3400 N",
            ],
            &rows,
        );
        Ok(())
    }
}

fn num(s: &str) -> f64 {
    s.trim().parse().unwrap_or(f64::NAN)
}

/// A labelled curve: (label, x, y).
pub type Curve = (String, Vec<f64>, Vec<f64>);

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

/// A number cell rounded for reading (text cells as they are).
fn fmt_cell(c: &str) -> String {
    match c.parse::<f64>() {
        Ok(v) if c.contains('.') || c.contains('e') => {
            if v.abs() >= 100.0 {
                format!("{v:.0}")
            } else if v.abs() >= 1.0 {
                format!("{v:.2}")
            } else {
                format!("{v:.3}")
            }
        }
        _ => c.to_string(),
    }
}

/// An HTML page being built.
struct Page {
    html: String,
}

const STYLE: &str = "body{font-family:sans-serif;margin:24px auto;max-width:980px;color:#222}\
h1{font-size:24px}h2{font-size:19px;border-bottom:1px solid #ccc;padding-bottom:4px;margin-top:32px}\
table{border-collapse:collapse;margin:8px 0 16px}td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px;text-align:right}\
td:first-child,th:first-child{text-align:left}th{background:#f3f3f3}\
figure{margin:8px 0}svg{max-width:100%;height:auto}pre.warnings{font-size:12px;background:#fff8e1;padding:8px;white-space:pre-wrap}";

impl Page {
    fn new(title: &str) -> Self {
        let t = escape(title);
        Self {
            html: format!(
                "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{t}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{t}</h1>\n"
            ),
        }
    }

    fn section(&mut self, id: &str, title: &str) {
        if self.html.contains("<section") {
            self.html.push_str("</section>\n");
        }
        let _ = writeln!(
            self.html,
            "<section id=\"{id}\">\n<h2>{}</h2>",
            escape(title)
        );
    }

    fn para(&mut self, text: &str) {
        let _ = writeln!(self.html, "<p>{}</p>", escape(text));
    }

    fn svg(&mut self, svg: &str) {
        let _ = writeln!(self.html, "<figure>\n{svg}</figure>");
    }

    fn figure(&mut self, f: &Figure) -> Result<(), ViewError> {
        let svg = f.to_svg().map_err(|e| ViewError::Compute(e.to_string()))?;
        self.svg(&svg);
        Ok(())
    }

    fn table(&mut self, header: &[&str], rows: &[Vec<String>]) {
        self.html.push_str("<table>\n<tr>");
        for h in header {
            let _ = write!(self.html, "<th>{}</th>", escape(h));
        }
        self.html.push_str("</tr>\n");
        for r in rows {
            self.html.push_str("<tr>");
            for c in r {
                let _ = write!(self.html, "<td>{}</td>", escape(c));
            }
            self.html.push_str("</tr>\n");
        }
        self.html.push_str("</table>\n");
    }

    fn details(&mut self, summary: &str, header: &[&str], rows: &[Vec<String>]) {
        let _ = writeln!(
            self.html,
            "<details>\n<summary>{}</summary>",
            escape(summary)
        );
        self.table(header, rows);
        self.html.push_str("</details>\n");
    }

    fn key_values(&mut self, rows: &[(String, String)]) {
        self.html.push_str("<table class=\"facts\">\n");
        for (k, v) in rows {
            let _ = writeln!(
                self.html,
                "<tr><th>{}</th><td>{}</td></tr>",
                escape(k),
                escape(v)
            );
        }
        self.html.push_str("</table>\n");
    }

    fn warnings(&mut self, lines: &[(String, String)]) {
        // Repeated lines once, with their count.
        let mut seen: Vec<(String, usize)> = Vec::new();
        for (file, line) in lines {
            let text = format!("{file}: {line}");
            match seen.iter_mut().find(|(t, _)| *t == text) {
                Some(s) => s.1 += 1,
                None => seen.push((text, 1)),
            }
        }
        let _ = writeln!(
            self.html,
            "<p>{} warning lines.</p>\n<pre class=\"warnings\">",
            lines.len()
        );
        for (text, n) in seen.iter().take(60) {
            let times = if *n > 1 {
                format!(" (x{n})")
            } else {
                String::new()
            };
            let _ = writeln!(self.html, "{}{times}", escape(text));
        }
        if seen.len() > 60 {
            let _ = writeln!(self.html, "... and {} more", seen.len() - 60);
        }
        self.html.push_str("</pre>\n");
    }

    fn finish(mut self) -> String {
        if self.html.contains("<section") {
            self.html.push_str("</section>\n");
        }
        self.html.push_str("</body>\n</html>\n");
        self.html
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_parses_header_and_rows() {
        let t = CsvTable::parse("a,b\n1,2\n\n3,4\n");
        assert_eq!(t.header, ["a", "b"]);
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.index("b"), Some(1));
    }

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

    #[test]
    fn empty_trial_has_only_the_trial_section() {
        let r = TrialReport {
            trial: "t".into(),
            ..TrialReport::default()
        };
        let html = r.to_html().unwrap();
        assert!(html.contains("<section id=\"trial\">"));
        assert_eq!(html.matches("<section").count(), 1);
        assert!(!html.contains("<svg"));
    }
}

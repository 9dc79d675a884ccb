//! The trial report: one trial's pipeline folder, its sections present
//! when their inputs exist.

use std::path::{Path, PathBuf};

use msk_plot::{Figure, HeatMap};

use super::page::Page;
use super::Uncertainty;
use super::{find, num, optional_series, CsvTable, Curve, MarkerError, LEVELS, NIOSH_N};
use crate::inputs::read_series;
use crate::types::Series;
use crate::ViewError;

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
    /// The Monte Carlo study of the trial's loads (msk-uncertainty).
    pub uncertainty: Option<Uncertainty>,
    /// Warnings the stages printed: (log file, line).
    pub warnings: Vec<(String, String)>,
}

impl TrialReport {
    /// Gather trial `trial` from pipeline folder `dir` (files named as
    /// tools/pipeline names them); `ehfm` is the EHF&M folder holding
    /// `<trial>_compare_curves.csv`. The pipeline's own uncertainty study
    /// (`<trial>_uncertainty_*`, `UNCERTAINTY=1`) is read when it is in
    /// `dir`; [`Uncertainty::find`] reads one from elsewhere.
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
        r.uncertainty = Uncertainty::named(dir, &format!("{trial}_uncertainty"))?;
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
        if let Some(u) = &self.uncertainty {
            u.render(&mut page, &self.trial)?;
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
            ("uncertainty", self.uncertainty.is_some()),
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

#[cfg(test)]
mod tests {
    use super::*;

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

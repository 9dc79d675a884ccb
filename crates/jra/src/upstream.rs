//! The settings a force file was computed with, against msk-jra's own.
//!
//! msk-so and msk-scso record in every output header (among the lines
//! before `endheader`, which OpenSim's readers keep as metadata):
//!
//! ```text
//! msk_coordinates_file=<absolute path>
//! msk_lowpass_hz=<cutoff in Hz, or -1 when none>
//! msk_time_range=<first time> <last time>      (of the rows written)
//! msk_external_loads_file=<absolute path, or empty>
//! msk_model_file=<absolute path>
//! ```
//!
//! [`Upstream::differences`] names every one that differs from msk-jra's
//! run (paths compared after resolving them, time ranges to 1.5 row
//! intervals of the forces file): forces
//! computed from other kinematics do not balance the motion msk-jra
//! computes, and the difference goes into the reactions. A file without
//! these keys (OpenSim's own, or an older msk-so's) is not checked.

use std::path::{Path, PathBuf};

use msk_formats::Table;

/// The `msk_*` settings of a force file (each `None` when absent).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Upstream {
    /// `msk_coordinates_file`.
    pub coordinates_file: Option<PathBuf>,
    /// `msk_lowpass_hz`: `Some(None)` for -1 (unfiltered).
    pub lowpass_hz: Option<Option<f64>>,
    /// `msk_time_range`.
    pub time_range: Option<[f64; 2]>,
    /// `msk_external_loads_file`: `Some(None)` when empty (no loads).
    pub external_loads_file: Option<Option<PathBuf>>,
    /// `msk_model_file`.
    pub model_file: Option<PathBuf>,
}

/// msk-jra's own settings, as the force file's are recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct OwnSettings<'a> {
    /// The coordinates (or states) file.
    pub coordinates_file: &'a Path,
    /// The low-pass actually applied to the coordinates.
    pub lowpass_hz: Option<f64>,
    /// First and last time of the rows msk-jra writes.
    pub time_range: Option<[f64; 2]>,
    /// The ExternalLoads file.
    pub external_loads_file: Option<&'a Path>,
    /// The model file, when known.
    pub model_file: Option<&'a Path>,
    /// Time ranges whose ends differ by less are the same window (s):
    /// [`WINDOW_TOLERANCE`] force-file row intervals.
    pub time_tolerance: f64,
}

/// Row intervals by which a range's ends may differ and still be the same
/// window: a filter's resampling shifts the rows by less than one, and
/// msk-so keeps the resampled row just before the window's start.
pub const WINDOW_TOLERANCE: f64 = 1.5;

fn same_path(a: &Path, b: &Path) -> bool {
    let resolve = |p: &Path| {
        std::fs::canonicalize(p)
            .or_else(|_| std::path::absolute(p))
            .unwrap_or_else(|_| p.to_path_buf())
    };
    resolve(a) == resolve(b)
}

fn lowpass_text(f: Option<f64>) -> String {
    f.map_or("none".into(), |f| format!("{f} Hz"))
}

impl Upstream {
    /// The settings recorded in `table`'s header; `None` when it holds no
    /// `msk_*` key. Malformed values are returned as notes.
    pub fn from_table(table: &Table) -> Option<(Self, Vec<String>)> {
        let mut out = Self::default();
        let mut notes = Vec::new();
        let mut any = false;
        for (key, value) in &table.metadata {
            let value = value.trim();
            match key.trim() {
                "msk_coordinates_file" => out.coordinates_file = Some(PathBuf::from(value)),
                "msk_lowpass_hz" => match value.parse::<f64>() {
                    Ok(f) => out.lowpass_hz = Some((f > 0.0).then_some(f)),
                    Err(_) => notes.push(format!(
                        "msk_lowpass_hz={value:?}: expected a cutoff in Hz or -1"
                    )),
                },
                "msk_time_range" => {
                    let t: Vec<f64> = value
                        .split_whitespace()
                        .filter_map(|x| x.parse().ok())
                        .collect();
                    match t.as_slice() {
                        [a, b] => out.time_range = Some([*a, *b]),
                        _ => notes.push(format!("msk_time_range={value:?}: expected two times")),
                    }
                }
                "msk_external_loads_file" => {
                    out.external_loads_file =
                        Some((!value.is_empty()).then(|| PathBuf::from(value)))
                }
                "msk_model_file" => out.model_file = Some(PathBuf::from(value)),
                _ => continue,
            }
            any = true;
        }
        any.then_some((out, notes))
    }

    /// One sentence per setting that differs from `own`.
    pub fn differences(&self, own: &OwnSettings<'_>) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(theirs) = &self.coordinates_file {
            if !same_path(theirs, own.coordinates_file) {
                out.push(format!(
                    "the forces were computed from the coordinates {} (msk_coordinates_file); \
                     msk-jra reads {}",
                    theirs.display(),
                    own.coordinates_file.display()
                ));
            }
        }
        if let Some(theirs) = self.lowpass_hz {
            let differ = match (theirs, own.lowpass_hz) {
                (Some(a), Some(b)) => (a - b).abs() > 1e-9 * a.abs(),
                (None, None) => false,
                _ => true,
            };
            if differ {
                out.push(format!(
                    "the forces were computed from coordinates low-passed at {} \
                     (msk_lowpass_hz); msk-jra's low-pass is {}{}",
                    lowpass_text(theirs),
                    lowpass_text(own.lowpass_hz),
                    match theirs {
                        Some(f) => format!(" (give --lowpass {f})"),
                        None => " (give no --lowpass)".into(),
                    }
                ));
            }
        }
        if let (Some([a0, a1]), Some([b0, b1])) = (self.time_range, own.time_range) {
            let tol = own.time_tolerance.max(1e-9);
            if (a0 - b0).abs() > tol || (a1 - b1).abs() > tol {
                out.push(format!(
                    "the forces cover {a0} to {a1} s (msk_time_range); msk-jra computes \
                     {b0} to {b1} s{}",
                    if b0 < a0 - tol || b1 > a1 + tol {
                        ": outside the forces' range they are held at their end values"
                    } else {
                        ""
                    }
                ));
            }
        }
        if let Some(theirs) = &self.external_loads_file {
            let differ = match (theirs, own.external_loads_file) {
                (Some(a), Some(b)) => !same_path(a, b),
                (None, None) => false,
                _ => true,
            };
            if differ {
                let text = |p: Option<&Path>| p.map_or("none".into(), |p| p.display().to_string());
                out.push(format!(
                    "the forces were computed with the external loads {} \
                     (msk_external_loads_file); msk-jra applies {}",
                    text(theirs.as_deref()),
                    text(own.external_loads_file)
                ));
            }
        }
        if let Some(mine) = own.model_file {
            out.extend(self.model_difference(mine));
        }
        out
    }

    /// The sentence naming a model file other than `mine`, if it differs.
    pub fn model_difference(&self, mine: &Path) -> Option<String> {
        let theirs = self.model_file.as_ref()?;
        (!same_path(theirs, mine)).then(|| {
            format!(
                "the forces were computed on the model {} (msk_model_file); msk-jra's model \
                 is {}",
                theirs.display(),
                mine.display()
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(keys: &[(&str, &str)]) -> Table {
        let mut t = Table::new("forces", vec!["a".into()]);
        t.metadata = keys
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        t
    }

    #[test]
    fn a_file_without_msk_keys_is_not_checked() {
        assert!(Upstream::from_table(&table(&[("inDegrees", "no")])).is_none());
    }

    #[test]
    fn reads_every_key_and_names_what_differs() {
        let t = table(&[
            ("msk_coordinates_file", "/data/ik.mot"),
            ("msk_lowpass_hz", "6"),
            ("msk_time_range", "0.5 1.5"),
            ("msk_external_loads_file", ""),
            ("msk_model_file", "/data/m.osim"),
        ]);
        let (u, notes) = Upstream::from_table(&t).unwrap();
        assert!(notes.is_empty());
        assert_eq!(u.lowpass_hz, Some(Some(6.0)));
        assert_eq!(u.time_range, Some([0.5, 1.5]));
        assert_eq!(u.external_loads_file, Some(None));
        let same = OwnSettings {
            coordinates_file: Path::new("/data/ik.mot"),
            lowpass_hz: Some(6.0),
            time_range: Some([0.5, 1.5]),
            external_loads_file: None,
            model_file: Some(Path::new("/data/m.osim")),
            time_tolerance: 0.01,
        };
        assert!(
            u.differences(&same).is_empty(),
            "{:?}",
            u.differences(&same)
        );
        let other = OwnSettings {
            coordinates_file: Path::new("/data/other.mot"),
            lowpass_hz: None,
            time_range: Some([0.4, 1.5]),
            external_loads_file: Some(Path::new("/data/grf.xml")),
            model_file: Some(Path::new("/data/m2.osim")),
            time_tolerance: 0.01,
        };
        let d = u.differences(&other);
        assert_eq!(d.len(), 5, "{d:?}");
        assert!(d[0].contains("/data/ik.mot") && d[0].contains("/data/other.mot"));
        assert!(d[1].contains("6 Hz") && d[1].contains("none") && d[1].contains("--lowpass 6"));
        assert!(d[2].contains("0.5 to 1.5") && d[2].contains("0.4 to 1.5"));
        assert!(d[2].contains("held at their end values"));
        // A filter's resampling moves the rows by less than an interval.
        let shifted = OwnSettings {
            time_range: Some([0.5 + 0.004, 1.5 - 0.004]),
            ..same
        };
        assert!(u.differences(&shifted).is_empty());
    }

    #[test]
    fn unfiltered_forces_and_filtered_reactions_differ_too() {
        let (u, _) = Upstream::from_table(&table(&[("msk_lowpass_hz", "-1")])).unwrap();
        let own = OwnSettings {
            coordinates_file: Path::new("q.mot"),
            lowpass_hz: Some(6.0),
            time_range: None,
            external_loads_file: None,
            model_file: None,
            time_tolerance: 0.0,
        };
        let d = u.differences(&own);
        assert_eq!(d.len(), 1);
        assert!(d[0].contains("give no --lowpass"), "{}", d[0]);
    }

    #[test]
    fn malformed_values_are_noted() {
        let (_, notes) = Upstream::from_table(&table(&[
            ("msk_lowpass_hz", "six"),
            ("msk_time_range", "1"),
        ]))
        .unwrap();
        assert_eq!(notes.len(), 2, "{notes:?}");
    }
}

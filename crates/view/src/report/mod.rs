//! Self-contained HTML reports (inline SVG from msk-plot, inline CSS, no
//! script, no network).
//!
//! - [`TrialReport`]: one trial's pipeline folder. Sections, each present
//!   when its inputs exist: the trial; IK marker errors with the worst
//!   markers; coordinates; pelvis residuals against 5 % body weight; SO
//!   unsolved frames, reserve use and an activation heat map; L5/S1,
//!   L4/L5 and L1/L2 compression and shear against the 3400 N NIOSH line;
//!   the five hand-load approaches on the normalized cycle; the Monte
//!   Carlo uncertainty of the loads ([`Uncertainty`]: bands, peak
//!   intervals, P(> 3400 N), ranked Sobol indices); the stages' warnings.
//! - [`ComparisonReport`]: the EHF&M comparison folder (tools/ehfm):
//!   thesis tables 4.1 (L5/S1 compression by approach) and 4.2 (pelvis
//!   residuals), figure 4.5 (the L5/S1 resultant of every approach over the
//!   handling phase, one plot per trial) and the agreement tables.
//!
//! Gathering reads files by the names the Makefiles give them; rendering
//! works on the gathered data only.

mod comparison;
mod page;
mod trial;
mod uncertainty;

use std::path::{Path, PathBuf};

use crate::inputs::read_series;
use crate::types::Series;
use crate::ViewError;

pub use comparison::ComparisonReport;
pub use trial::TrialReport;
pub use uncertainty::Uncertainty;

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

/// A labelled curve: (label, x, y).
pub type Curve = (String, Vec<f64>, Vec<f64>);

pub(crate) fn optional_series(path: &Path) -> Result<Option<Series>, ViewError> {
    if path.is_file() {
        read_series(path).map(Some)
    } else {
        Ok(None)
    }
}

/// The first file in `dir` whose name passes `keep`, in name order.
pub(crate) fn find(dir: &Path, keep: impl Fn(&str) -> bool) -> Option<PathBuf> {
    let mut names: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(&keep))
        .collect();
    names.sort();
    names.into_iter().next()
}

pub(crate) fn num(s: &str) -> f64 {
    s.trim().parse().unwrap_or(f64::NAN)
}

/// A number cell rounded for reading (text cells as they are).
pub(crate) fn fmt_cell(c: &str) -> String {
    match c.parse::<f64>() {
        Ok(v) if c.contains('.') || c.contains('e') => rounded(v),
        _ => c.to_string(),
    }
}

/// A value rounded for reading: from 100 up to the unit, from 1 to two
/// decimals, below to three.
pub(crate) fn rounded(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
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
}

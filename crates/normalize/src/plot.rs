//! SVG plots of raw and normalized data, drawn by msk-plot (the
//! toolkit's one plotting module) and written atomically.

use crate::error::{NormalizeError, Result};
use std::path::Path;

pub use msk_plot::Figure;

/// One named series of (x, y) points.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates.
    pub y: &'a [f64],
    /// Drawn faintly (raw trials behind a mean).
    pub faint: bool,
}

/// How series are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Polylines (curves over a cycle).
    Lines,
    /// Markers (forces against body weight).
    Points,
}

/// Draws the series into an SVG file (written atomically).
pub fn plot_svg(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    style: Style,
) -> Result<()> {
    let mut figure = Figure::new(title, x_label, y_label);
    for s in series {
        let kind = match (s.faint, style) {
            (true, _) => msk_plot::Style::Faint,
            (false, Style::Lines) => msk_plot::Style::Line,
            (false, Style::Points) => msk_plot::Style::Points,
        };
        figure.series(s.label, s.x, s.y, kind);
    }
    plot_figure(path, &figure)
}

/// Writes a figure (with any bands and reference lines) as an SVG file.
pub fn plot_figure(path: &Path, figure: &Figure) -> Result<()> {
    let svg = figure.to_svg().map_err(|e| NormalizeError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    Ok(msk_formats::atomic::write_atomic_bytes(
        path,
        svg.as_bytes(),
    )?)
}

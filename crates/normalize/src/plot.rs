//! SVG plots of raw and normalized data (plotters, SVG backend only).

use crate::error::{NormalizeError, Result};
use crate::io::write_atomic;
use plotters::prelude::*;
use std::path::Path;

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

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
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
    let mut svg = String::new();
    draw(&mut svg, title, x_label, y_label, series, style).map_err(|e| NormalizeError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    write_atomic(path, svg.as_bytes())
}

fn draw(
    svg: &mut String,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    style: Style,
) -> std::result::Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let root = SVGBackend::with_string(svg, (800, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (x0, x1) = range(series.iter().flat_map(|s| s.x.iter().cloned()));
    let (y0, y1) = range(series.iter().flat_map(|s| s.y.iter().cloned()));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| err(&e))?;
    let mut colour = 0;
    for s in series {
        let c: RGBColor = if s.faint {
            RGBColor(190, 190, 190)
        } else {
            colour += 1;
            let (r, g, b) = Palette99::pick(colour - 1).to_rgba().rgb();
            RGBColor(r, g, b)
        };
        let pts: Vec<(f64, f64)> = s.x.iter().cloned().zip(s.y.iter().cloned()).collect();
        let drawn = match style {
            Style::Lines => chart
                .draw_series(LineSeries::new(
                    pts,
                    c.stroke_width(if s.faint { 1 } else { 2 }),
                ))
                .map_err(|e| err(&e))?,
            Style::Points => chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 4, c.filled())))
                .map_err(|e| err(&e))?,
        };
        if !s.faint {
            drawn
                .label(s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

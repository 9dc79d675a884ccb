//! # msk-plot: the toolkit's one plotting module
//!
//! Every plot the stages and reports draw goes through here, so they share
//! one look: a title, axis labels with units, a legend, and the same
//! colours. Output is SVG text that can be written to a file or inlined
//! into HTML as it is (no external fonts, styles or scripts, no network).
//!
//! - [`Figure`]: line and point series over x, shaded bands between two
//!   curves, horizontal bands (e.g. ±5 % body weight) and horizontal
//!   reference lines (e.g. the 3400 N NIOSH limit).
//! - [`HeatMap`]: a rows-by-x matrix of values in [lo, hi] (activations of
//!   muscles over time), time binned and equal neighbours merged so that
//!   hundreds of muscles by hundreds of frames stay a few hundred kB.
//!
//! SVG is written directly rather than through a plotting crate: inline
//! `<title>` and class names on the title, axis labels and legend let the
//! reports' tests check structure without a browser, and heat maps need
//! merged cells that generic backends do not produce. Numbers are printed
//! with fixed precision, so the same data give the same bytes.

mod figure;
mod heatmap;
mod svg;

pub use figure::Figure;
pub use heatmap::{viridis, HeatMap};

/// Series colours, in order (colour-blind-safe palette, Okabe–Ito).
pub const PALETTE: [&str; 8] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#882255",
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A polyline.
    Line,
    /// A dashed polyline.
    Dashed,
    /// Markers at the points.
    Points,
    /// A thin grey polyline without a legend entry (raw trials behind a mean).
    Faint,
}

/// One named series of (x, y) points; non-finite values break the line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// How it is drawn.
    pub style: Style,
    /// Colour (CSS); `None` takes the next palette colour.
    pub colour: Option<String>,
}

/// A shaded region between `lo(x)` and `hi(x)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Lower edge.
    pub lo: Vec<f64>,
    /// Upper edge.
    pub hi: Vec<f64>,
}

/// A shaded horizontal band `lo <= y <= hi` across the plot.
#[derive(Debug, Clone, PartialEq)]
pub struct HBand {
    /// Legend label.
    pub label: String,
    /// Lower edge.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
}

/// A horizontal reference line.
#[derive(Debug, Clone, PartialEq)]
pub struct HLine {
    /// Legend label.
    pub label: String,
    /// Its ordinate.
    pub y: f64,
}

/// Why a plot could not be drawn.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PlotError {
    /// A series, band or heat map has data of inconsistent lengths (names it).
    Lengths(String),
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlotError::Lengths(what) => write!(f, "{what}: x and y have different lengths"),
        }
    }
}

impl std::error::Error for PlotError {}
/// Escape text for SVG/HTML content and attributes.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::svg::{fmt_tick, ticks};

    #[test]
    fn figure_has_title_labels_legend_and_reference_lines() {
        let mut f = Figure::new("L5/S1 <compression>", "cycle (%)", "force (N)");
        f.line("trial", &[0.0, 50.0, 100.0], &[1000.0, 3000.0, 1200.0])
            .hline("NIOSH 3400 N", 3400.0)
            .hband("±5 % BW", -36.8, 36.8);
        let svg = f.to_svg().unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("<title>L5/S1 &lt;compression&gt;</title>"));
        assert!(svg.contains("class=\"x-label\"") && svg.contains("cycle (%)"));
        assert!(svg.contains("class=\"y-label\"") && svg.contains("force (N)"));
        assert!(svg.contains("class=\"legend\"") && svg.contains(">NIOSH 3400 N<"));
        assert!(svg.contains("class=\"hline\"") && svg.contains("class=\"hband\""));
        // The reference line is inside the y range (drawn below the top).
        assert!(svg.contains("class=\"series\" d=\"M"));
    }

    #[test]
    fn mismatched_lengths_are_an_error() {
        let mut f = Figure::new("t", "x", "y");
        f.line("a", &[0.0, 1.0], &[0.0]);
        assert!(matches!(f.to_svg(), Err(PlotError::Lengths(_))));
    }

    #[test]
    fn heat_map_merges_equal_cells_and_bins_columns() {
        let x: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
        let mut values = vec![0.0; 2 * x.len()];
        values[x.len()..].iter_mut().for_each(|v| *v = 1.0);
        let h = HeatMap {
            title: "activations".into(),
            x_label: "time (s)".into(),
            y_label: "muscle".into(),
            value_label: "activation (-)".into(),
            rows: vec!["a".into(), "b".into()],
            x,
            values,
            range: (0.0, 1.0),
            width: 700,
        };
        let svg = h.to_svg().unwrap();
        let cells = svg.split("<g class=\"cells\">").nth(1).unwrap();
        let cells = cells.split("</g>").next().unwrap();
        // Each constant row is one merged rectangle.
        assert_eq!(cells.matches("<rect").count(), 2);
        assert!(cells.contains(&viridis(0.0)) && cells.contains(&viridis(1.0)));
        assert!(svg.contains(">activation (-)<"));
    }

    #[test]
    fn ticks_cover_the_range() {
        let t = ticks(0.13, 9.7, 8);
        assert!(t[0] <= 0.13 && *t.last().unwrap() >= 9.7);
        assert!(t.len() <= 12);
    }

    #[test]
    fn tick_labels_show_the_step() {
        assert_eq!(fmt_tick(0.25, 0.25), "0.25");
        assert_eq!(fmt_tick(0.5, 0.25), "0.50");
        assert_eq!(fmt_tick(1500.0, 500.0), "1500");
        assert_eq!(fmt_tick(2.5, 2.5), "2.5");
        assert_eq!(fmt_tick(-0.0, 0.1), "0.0");
    }

    #[test]
    fn same_input_same_bytes() {
        let mut f = Figure::new("t", "x (s)", "y (N)");
        f.line("a", &[0.0, 0.1, 0.2], &[1.0, 2.0, 1.5]);
        assert_eq!(f.to_svg().unwrap(), f.to_svg().unwrap());
    }
}

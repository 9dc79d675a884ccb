//! Line and point plots: series, bands between curves, horizontal bands
//! and reference lines, with axes and a legend.

use std::fmt::Write as _;

use crate::svg::{axes, draw_series, open_svg, ticks, Area, Range, MARGIN};
use crate::{escape, Band, HBand, HLine, PlotError, Series, Style, PALETTE};

/// A line/point plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title (drawn and in the SVG `<title>`).
    pub title: String,
    /// x-axis label with its unit, e.g. `time (s)`.
    pub x_label: String,
    /// y-axis label with its unit, e.g. `force (N)`.
    pub y_label: String,
    /// Width in px.
    pub width: u32,
    /// Height in px.
    pub height: u32,
    /// The series.
    pub series: Vec<Series>,
    /// Bands between curves.
    pub bands: Vec<Band>,
    /// Horizontal bands.
    pub hbands: Vec<HBand>,
    /// Reference lines.
    pub hlines: Vec<HLine>,
}

impl Figure {
    /// An empty figure, 860 x 360 px (the legend right of the plot).
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            width: 860,
            height: 360,
            series: Vec::new(),
            bands: Vec::new(),
            hbands: Vec::new(),
            hlines: Vec::new(),
        }
    }

    /// Add a series drawn with `style`.
    pub fn series(&mut self, label: &str, x: &[f64], y: &[f64], style: Style) -> &mut Self {
        self.series.push(Series {
            label: label.to_string(),
            x: x.to_vec(),
            y: y.to_vec(),
            style,
            colour: None,
        });
        self
    }

    /// Add a polyline.
    pub fn line(&mut self, label: &str, x: &[f64], y: &[f64]) -> &mut Self {
        self.series(label, x, y, Style::Line)
    }

    /// Add a band between two curves.
    pub fn band(&mut self, label: &str, x: &[f64], lo: &[f64], hi: &[f64]) -> &mut Self {
        self.bands.push(Band {
            label: label.to_string(),
            x: x.to_vec(),
            lo: lo.to_vec(),
            hi: hi.to_vec(),
        });
        self
    }

    /// Add a horizontal band.
    pub fn hband(&mut self, label: &str, lo: f64, hi: f64) -> &mut Self {
        self.hbands.push(HBand {
            label: label.to_string(),
            lo,
            hi,
        });
        self
    }

    /// Add a horizontal reference line.
    pub fn hline(&mut self, label: &str, y: f64) -> &mut Self {
        self.hlines.push(HLine {
            label: label.to_string(),
            y,
        });
        self
    }

    fn check(&self) -> Result<(), PlotError> {
        for s in &self.series {
            if s.x.len() != s.y.len() {
                return Err(PlotError::Lengths(format!("series {:?}", s.label)));
            }
        }
        for b in &self.bands {
            if b.x.len() != b.lo.len() || b.x.len() != b.hi.len() {
                return Err(PlotError::Lengths(format!("band {:?}", b.label)));
            }
        }
        Ok(())
    }

    /// The data ranges: x from series and bands, y from everything.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut x = Range::default();
        let mut y = Range::default();
        for s in &self.series {
            for (&a, &b) in s.x.iter().zip(&s.y) {
                if a.is_finite() && b.is_finite() {
                    x.add(a);
                    y.add(b);
                }
            }
        }
        for b in &self.bands {
            b.x.iter().for_each(|&v| x.add(v));
            b.lo.iter().chain(&b.hi).for_each(|&v| y.add(v));
        }
        for h in &self.hbands {
            y.add(h.lo);
            y.add(h.hi);
        }
        for h in &self.hlines {
            y.add(h.y);
        }
        (x.padded(0.0), y.padded(0.05))
    }

    /// The figure as SVG text (inline-able: no XML prolog).
    pub fn to_svg(&self) -> Result<String, PlotError> {
        self.check()?;
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let ((x0, x1), (y0, y1)) = self.ranges();
        let xt = ticks(x0, x1, 8);
        let yt = ticks(y0, y1, 6);
        // y extends to whole ticks; x stays the data's span.
        let (y0, y1) = (y0.min(yt[0]), y1.max(yt[yt.len() - 1]));
        let legend_w = legend_width(self);
        let area = Area {
            left: MARGIN.0,
            right: w - MARGIN.1 - legend_w,
            top: MARGIN.2,
            bottom: h - MARGIN.3,
            x0,
            x1,
            y0,
            y1,
        };
        let mut svg = String::new();
        open_svg(&mut svg, self.width, self.height, &self.title);
        axes(&mut svg, &area, &xt, &yt, &self.x_label, &self.y_label);
        let mut legend: Vec<LegendEntry> = Vec::new();
        let _ = writeln!(svg, "<g class=\"data\" clip-path=\"none\">");
        for b in &self.hbands {
            let (ya, yb) = (area.py(b.hi.max(b.lo)), area.py(b.hi.min(b.lo)));
            let _ = writeln!(
                svg,
                "<rect class=\"hband\" x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#9e9e9e\" fill-opacity=\"0.25\"/>",
                area.left,
                ya,
                area.right - area.left,
                (yb - ya).max(0.5)
            );
            legend.push(LegendEntry::swatch(&b.label, "#9e9e9e"));
        }
        for (k, b) in self.bands.iter().enumerate() {
            let colour = PALETTE[(k + 3) % PALETTE.len()];
            let mut d = String::new();
            for (i, (&x, &v)) in b.x.iter().zip(&b.hi).enumerate() {
                let _ = write!(
                    d,
                    "{}{:.1},{:.1}",
                    if i == 0 { "M" } else { " L" },
                    area.px(x),
                    area.py(v)
                );
            }
            for (&x, &v) in b.x.iter().zip(&b.lo).rev() {
                let _ = write!(d, " L{:.1},{:.1}", area.px(x), area.py(v));
            }
            if !d.is_empty() {
                d.push_str(" Z");
            }
            let _ = writeln!(
                svg,
                "<path class=\"band\" d=\"{d}\" fill=\"{colour}\" fill-opacity=\"0.2\" stroke=\"none\"/>"
            );
            legend.push(LegendEntry::swatch(&b.label, colour));
        }
        let mut next = 0;
        for s in &self.series {
            let colour = match (&s.colour, s.style) {
                (Some(c), _) => c.clone(),
                (None, Style::Faint) => "#bdbdbd".to_string(),
                (None, _) => {
                    next += 1;
                    PALETTE[(next - 1) % PALETTE.len()].to_string()
                }
            };
            draw_series(&mut svg, &area, s, &colour);
            if s.style != Style::Faint {
                legend.push(LegendEntry {
                    label: s.label.clone(),
                    colour,
                    kind: s.style,
                });
            }
        }
        for l in &self.hlines {
            let y = area.py(l.y);
            let _ = writeln!(
                svg,
                "<line class=\"hline\" x1=\"{:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#c62828\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"/>",
                area.left, area.right
            );
            legend.push(LegendEntry {
                label: l.label.clone(),
                colour: "#c62828".to_string(),
                kind: Style::Dashed,
            });
        }
        svg.push_str("</g>\n");
        draw_legend(&mut svg, &area, &legend);
        svg.push_str("</svg>\n");
        Ok(svg)
    }
}

struct LegendEntry {
    label: String,
    colour: String,
    kind: Style,
}

impl LegendEntry {
    fn swatch(label: &str, colour: &str) -> Self {
        Self {
            label: label.to_string(),
            colour: colour.to_string(),
            // Points marks a filled swatch in the legend.
            kind: Style::Points,
        }
    }
}

/// Width of the legend box right of the plot area (0 without entries).
fn legend_width(f: &Figure) -> f64 {
    let labels = f
        .series
        .iter()
        .filter(|s| s.style != Style::Faint)
        .map(|s| &s.label)
        .chain(f.bands.iter().map(|b| &b.label))
        .chain(f.hbands.iter().map(|b| &b.label))
        .chain(f.hlines.iter().map(|l| &l.label));
    match labels.map(|l| l.chars().count()).max() {
        Some(n) => n as f64 * 6.6 + 52.0,
        None => 0.0,
    }
}

fn draw_legend(svg: &mut String, a: &Area, entries: &[LegendEntry]) {
    if entries.is_empty() {
        return;
    }
    let width = entries
        .iter()
        .map(|e| e.label.chars().count())
        .max()
        .unwrap_or(0) as f64
        * 6.6
        + 40.0;
    let (x, y) = (a.right + 12.0, a.top);
    let _ = writeln!(
        svg,
        "<g class=\"legend\"><rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{width:.1}\" height=\"{:.1}\" fill=\"#ffffff\" fill-opacity=\"0.85\" stroke=\"#999\"/>",
        entries.len() as f64 * 16.0 + 6.0
    );
    for (k, e) in entries.iter().enumerate() {
        let ey = y + 12.0 + k as f64 * 16.0;
        match e.kind {
            Style::Points => {
                let _ = write!(
                    svg,
                    "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"20\" height=\"9\" fill=\"{}\" fill-opacity=\"0.6\"/>",
                    x + 6.0,
                    ey - 5.0,
                    e.colour
                );
            }
            _ => {
                let dash = if e.kind == Style::Dashed {
                    " stroke-dasharray=\"6 4\""
                } else {
                    ""
                };
                let _ = write!(
                    svg,
                    "<line x1=\"{:.1}\" y1=\"{ey:.1}\" x2=\"{:.1}\" y2=\"{ey:.1}\" stroke=\"{}\" stroke-width=\"2\"{dash}/>",
                    x + 6.0,
                    x + 26.0,
                    e.colour
                );
            }
        }
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
            x + 32.0,
            ey + 4.0,
            escape(&e.label)
        );
    }
    svg.push_str("</g>\n");
}

//! Heat maps: a rows-by-x matrix of values (activations of muscles over
//! time), time binned and equal neighbours merged.

use std::fmt::Write as _;

use crate::svg::{axes, fmt_tick, open_svg, ticks, Area, MARGIN};
use crate::{escape, PlotError};

/// A heat map: `rows.len()` rows by `x.len()` columns of values.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    /// Title.
    pub title: String,
    /// x-axis label with its unit.
    pub x_label: String,
    /// y-axis label (what the rows are).
    pub y_label: String,
    /// What the colour means, with its unit (the colour bar's label).
    pub value_label: String,
    /// Row names, top to bottom.
    pub rows: Vec<String>,
    /// Column abscissae (increasing).
    pub x: Vec<f64>,
    /// Row-major values, `rows.len() * x.len()`.
    pub values: Vec<f64>,
    /// Colour scale limits.
    pub range: (f64, f64),
    /// Width in px.
    pub width: u32,
}

/// Columns a heat map is binned to at most.
const HEAT_COLUMNS: usize = 240;
/// Colour levels of a heat map (neighbouring cells of one level merge).
const HEAT_LEVELS: usize = 24;

impl HeatMap {
    /// The heat map as SVG text; rows are 10 px high (at most 900 px in all).
    pub fn to_svg(&self) -> Result<String, PlotError> {
        let (nr, nc) = (self.rows.len(), self.x.len());
        if self.values.len() != nr * nc {
            return Err(PlotError::Lengths(format!("heat map {:?}", self.title)));
        }
        let row_h = if nr == 0 {
            10.0
        } else {
            (900.0 / nr as f64).clamp(1.5, 12.0)
        };
        let label_w = if row_h >= 7.0 { 130.0 } else { 72.0 };
        let top = MARGIN.2;
        let plot_h = row_h * nr.max(1) as f64;
        let height = top + plot_h + MARGIN.3 + 30.0;
        let width = f64::from(self.width);
        let (x0, x1) = match (self.x.first(), self.x.last()) {
            (Some(&a), Some(&b)) if b > a => (a, b),
            (Some(&a), _) => (a, a + 1.0),
            _ => (0.0, 1.0),
        };
        let xt = ticks(x0, x1, 8);
        let area = Area {
            left: label_w,
            right: width - 90.0,
            top,
            bottom: top + plot_h,
            x0,
            x1,
            y0: 0.0,
            y1: 1.0,
        };
        let mut svg = String::new();
        open_svg(&mut svg, self.width, height.ceil() as u32, &self.title);
        // Bins: each column covers [edge_k, edge_k+1) of the plot width.
        let bins = nc.clamp(1, HEAT_COLUMNS);
        let (lo, hi) = self.range;
        let span = if hi > lo { hi - lo } else { 1.0 };
        let _ = writeln!(svg, "<g class=\"cells\">");
        for r in 0..nr {
            let y = top + r as f64 * row_h;
            let mut levels = Vec::with_capacity(bins);
            for b in 0..bins {
                let (c0, c1) = (b * nc / bins, ((b + 1) * nc / bins).max(b * nc / bins + 1));
                let cells = &self.values[r * nc + c0..r * nc + c1.min(nc)];
                let finite: Vec<f64> = cells.iter().copied().filter(|v| v.is_finite()).collect();
                levels.push(if finite.is_empty() {
                    None
                } else {
                    let mean = finite.iter().sum::<f64>() / finite.len() as f64;
                    let t = ((mean - lo) / span).clamp(0.0, 1.0);
                    Some(((t * (HEAT_LEVELS - 1) as f64).round()) as usize)
                });
            }
            let bin_w = (area.right - area.left) / bins as f64;
            let mut b = 0;
            while b < bins {
                let mut e = b + 1;
                while e < bins && levels[e] == levels[b] {
                    e += 1;
                }
                if let Some(level) = levels[b] {
                    let colour = viridis(level as f64 / (HEAT_LEVELS - 1) as f64);
                    let _ = writeln!(
                        svg,
                        "<rect x=\"{:.1}\" y=\"{y:.1}\" width=\"{:.1}\" height=\"{:.2}\" fill=\"{colour}\"/>",
                        area.left + b as f64 * bin_w,
                        (e - b) as f64 * bin_w + 0.3,
                        row_h + 0.05
                    );
                }
                b = e;
            }
        }
        svg.push_str("</g>\n");
        // Row labels (all when legible, otherwise every k-th).
        let every = (7.0 / row_h).ceil().max(1.0) as usize;
        let _ = writeln!(
            svg,
            "<g class=\"row-labels\" font-size=\"{:.0}\">",
            row_h.clamp(7.0, 10.0)
        );
        for (r, name) in self.rows.iter().enumerate().step_by(every) {
            let _ = writeln!(
                svg,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" dominant-baseline=\"middle\">{}</text>",
                area.left - 4.0,
                top + (r as f64 + 0.5) * row_h,
                escape(name)
            );
        }
        svg.push_str("</g>\n");
        axes(&mut svg, &area, &xt, &[], &self.x_label, &self.y_label);
        // Colour bar as the legend.
        let (bx, bw) = (area.right + 20.0, 14.0);
        let _ = writeln!(svg, "<g class=\"legend\">");
        let n = 20;
        for k in 0..n {
            let t = 1.0 - k as f64 / (n - 1) as f64;
            let _ = writeln!(
                svg,
                "<rect x=\"{bx:.1}\" y=\"{:.1}\" width=\"{bw:.1}\" height=\"{:.2}\" fill=\"{}\"/>",
                top + k as f64 * 8.0,
                8.3,
                viridis(t)
            );
        }
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{}</text>\n<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{}</text>",
            bx + bw + 3.0,
            top + 8.0,
            fmt_tick(hi, span),
            bx + bw + 3.0,
            top + n as f64 * 8.0,
            fmt_tick(lo, span)
        );
        let _ = writeln!(
            svg,
            "<text class=\"legend-label\" x=\"{bx:.1}\" y=\"{:.1}\" font-size=\"10\">{}</text>",
            top + n as f64 * 8.0 + 16.0,
            escape(&self.value_label)
        );
        svg.push_str("</g>\n</svg>\n");
        Ok(svg)
    }
}

/// Viridis colour map (9 stops, linear between them), `t` in [0, 1].
pub fn viridis(t: f64) -> String {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let k = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(a.0, b.0),
        mix(a.1, b.1),
        mix(a.2, b.2)
    )
}

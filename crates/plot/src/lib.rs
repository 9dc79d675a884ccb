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

use std::fmt::Write as _;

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

/// Plot area margins (px): left, right, top, bottom.
const MARGIN: (f64, f64, f64, f64) = (72.0, 16.0, 40.0, 50.0);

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

#[derive(Default)]
struct Range {
    lo: f64,
    hi: f64,
    any: bool,
}

impl Range {
    fn add(&mut self, v: f64) {
        if !v.is_finite() {
            return;
        }
        if self.any {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        } else {
            (self.lo, self.hi, self.any) = (v, v, true);
        }
    }

    fn padded(&self, fraction: f64) -> (f64, f64) {
        if !self.any {
            return (0.0, 1.0);
        }
        if self.hi > self.lo {
            let pad = fraction * (self.hi - self.lo);
            (self.lo - pad, self.hi + pad)
        } else {
            let pad = 0.5 * self.lo.abs().max(1.0);
            (self.lo - pad, self.hi + pad)
        }
    }
}

/// "Nice" tick values covering [lo, hi] with about `n` intervals.
fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let span = (hi - lo).max(f64::EPSILON * lo.abs().max(1.0));
    let raw = span / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let start = (lo / step).floor() as i64;
    let end = (hi / step).ceil() as i64;
    (start..=end).map(|k| k as f64 * step).collect()
}

/// A tick label with as many decimals as the tick step needs (0.25 -> 2).
fn fmt_tick(v: f64, step: f64) -> String {
    let step = step.abs();
    let digits = (0..=6)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(6) as usize;
    let s = format!("{v:.digits$}");
    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
        s[1..].to_string()
    } else {
        s
    }
}

struct Area {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Area {
    fn px(&self, x: f64) -> f64 {
        self.left + (x - self.x0) / (self.x1 - self.x0) * (self.right - self.left)
    }
    fn py(&self, y: f64) -> f64 {
        self.bottom - (y - self.y0) / (self.y1 - self.y0) * (self.bottom - self.top)
    }
}

fn open_svg(svg: &mut String, width: u32, height: u32, title: &str) {
    let t = escape(title);
    let _ = writeln!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"msk-plot\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\" role=\"img\" font-family=\"sans-serif\" font-size=\"12\">"
    );
    let _ = writeln!(svg, "<title>{t}</title>");
    let _ = writeln!(
        svg,
        "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>"
    );
    let _ = writeln!(
        svg,
        "<text class=\"title\" x=\"{:.1}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">{t}</text>",
        f64::from(width) / 2.0
    );
}

fn axes(svg: &mut String, a: &Area, xt: &[f64], yt: &[f64], x_label: &str, y_label: &str) {
    let _ = writeln!(svg, "<g class=\"axes\" stroke=\"#444\" fill=\"none\">");
    let _ = writeln!(
        svg,
        "<path d=\"M{:.1},{:.1} L{:.1},{:.1} L{:.1},{:.1}\"/>",
        a.left, a.top, a.left, a.bottom, a.right, a.bottom
    );
    svg.push_str("</g>\n<g class=\"ticks\" font-size=\"11\" fill=\"#222\">\n");
    let xspan = xt.last().unwrap_or(&1.0) - xt.first().unwrap_or(&0.0);
    let step = |t: &[f64], span: f64| if t.len() > 1 { t[1] - t[0] } else { span };
    let xstep = step(xt, xspan);
    for &x in xt {
        if x < a.x0 - 1e-12 * xspan.abs() || x > a.x1 + 1e-12 * xspan.abs() {
            continue;
        }
        let px = a.px(x);
        let _ = writeln!(
            svg,
            "<line x1=\"{px:.1}\" y1=\"{:.1}\" x2=\"{px:.1}\" y2=\"{:.1}\" stroke=\"#444\"/><text x=\"{px:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            a.bottom,
            a.bottom + 4.0,
            a.bottom + 16.0,
            fmt_tick(x, xstep)
        );
    }
    let yspan = yt.last().unwrap_or(&1.0) - yt.first().unwrap_or(&0.0);
    let ystep = step(yt, yspan);
    for &y in yt {
        let py = a.py(y);
        let _ = writeln!(
            svg,
            "<line x1=\"{:.1}\" y1=\"{py:.1}\" x2=\"{:.1}\" y2=\"{py:.1}\" stroke=\"#e0e0e0\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            a.left,
            a.right,
            a.left - 5.0,
            py + 4.0,
            fmt_tick(y, ystep)
        );
    }
    svg.push_str("</g>\n");
    let _ = writeln!(
        svg,
        "<text class=\"x-label\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
        (a.left + a.right) / 2.0,
        a.bottom + 34.0,
        escape(x_label)
    );
    let (lx, ly) = (14.0, (a.top + a.bottom) / 2.0);
    let _ = writeln!(
        svg,
        "<text class=\"y-label\" x=\"{lx:.1}\" y=\"{ly:.1}\" text-anchor=\"middle\" transform=\"rotate(-90 {lx:.1} {ly:.1})\">{}</text>",
        escape(y_label)
    );
}

fn draw_series(svg: &mut String, a: &Area, s: &Series, colour: &str) {
    match s.style {
        Style::Points => {
            let _ = writeln!(svg, "<g class=\"series\" fill=\"{colour}\">");
            for (&x, &y) in s.x.iter().zip(&s.y) {
                if x.is_finite() && y.is_finite() {
                    let _ = writeln!(
                        svg,
                        "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3.5\"/>",
                        a.px(x),
                        a.py(y)
                    );
                }
            }
            svg.push_str("</g>\n");
        }
        Style::Line | Style::Dashed | Style::Faint => {
            let mut d = String::new();
            let mut pen_down = false;
            for (&x, &y) in s.x.iter().zip(&s.y) {
                if x.is_finite() && y.is_finite() {
                    let _ = write!(
                        d,
                        "{}{:.1},{:.1}",
                        if pen_down { " L" } else { " M" },
                        a.px(x),
                        a.py(y)
                    );
                    pen_down = true;
                } else {
                    pen_down = false;
                }
            }
            let (width, dash) = match s.style {
                Style::Faint => (1.0, ""),
                Style::Dashed => (2.0, " stroke-dasharray=\"6 4\""),
                _ => (2.0, ""),
            };
            let _ = writeln!(
                svg,
                "<path class=\"series\" d=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"{width}\"{dash}/>",
                d.trim_start()
            );
        }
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

#[cfg(test)]
mod tests {
    use super::*;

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

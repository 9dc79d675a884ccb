//! The SVG pieces every plot shares: value ranges and ticks, the plot
//! area, the document head, axes and a drawn series.

use std::fmt::Write as _;

use crate::{escape, Series, Style};

/// Plot area margins (px): left, right, top, bottom.
pub(crate) const MARGIN: (f64, f64, f64, f64) = (72.0, 16.0, 40.0, 50.0);

#[derive(Default)]
pub(crate) struct Range {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) any: bool,
}

impl Range {
    pub(crate) fn add(&mut self, v: f64) {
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

    pub(crate) fn padded(&self, fraction: f64) -> (f64, f64) {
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
pub(crate) fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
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
pub(crate) fn fmt_tick(v: f64, step: f64) -> String {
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

pub(crate) struct Area {
    pub(crate) left: f64,
    pub(crate) right: f64,
    pub(crate) top: f64,
    pub(crate) bottom: f64,
    pub(crate) x0: f64,
    pub(crate) x1: f64,
    pub(crate) y0: f64,
    pub(crate) y1: f64,
}

impl Area {
    pub(crate) fn px(&self, x: f64) -> f64 {
        self.left + (x - self.x0) / (self.x1 - self.x0) * (self.right - self.left)
    }
    pub(crate) fn py(&self, y: f64) -> f64 {
        self.bottom - (y - self.y0) / (self.y1 - self.y0) * (self.bottom - self.top)
    }
}

pub(crate) fn open_svg(svg: &mut String, width: u32, height: u32, title: &str) {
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

pub(crate) fn axes(
    svg: &mut String,
    a: &Area,
    xt: &[f64],
    yt: &[f64],
    x_label: &str,
    y_label: &str,
) {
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

pub(crate) fn draw_series(svg: &mut String, a: &Area, s: &Series, colour: &str) {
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

//! A curve plot: y against x on linear axes, with ticks, grid, a legend and, optionally, error
//! bars and a caption.

use super::{Anchor, Canvas, Curve, GRID, INK, MUTED, legend, legend_rows, nice_ceiling, runs};
use crate::font;

/// A curve plot: y against x on linear axes, with ticks, grid and a legend.
pub struct XyPlot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_range: (f64, f64),
    /// The y axis range; from 0 to a nice bound above the data when `None`.
    pub y_range: Option<(f64, f64)>,
    pub x_ticks: &'a [f64],
    pub curves: &'a [Curve],
}

/// Vertical error bars: (x, low, high) at each point, with caps, moved `offset` pixels sideways
/// (so that the bars of curves at the same x stand side by side).
#[derive(Clone, Debug)]
pub struct ErrorBars {
    pub color: [u8; 3],
    pub points: Vec<(f64, f64, f64)>,
    pub offset: f64,
}

/// What a plot may have besides its curves.
#[derive(Clone, Debug, Default)]
pub struct XyExtras<'a> {
    pub error_bars: &'a [ErrorBars],
    /// The legend in rows under the axes rather than inside the plot's top-right corner, so that
    /// it covers no curve.
    pub legend_below: bool,
    /// Lines of text under everything else.
    pub caption: &'a [String],
}

impl XyPlot<'_> {
    /// The plot on a canvas of the given size.
    pub fn draw(&self, width: usize, height: usize) -> Canvas {
        self.draw_with(width, height, &XyExtras::default())
    }

    /// The plot with error bars, the legend below and a caption as `extras` asks.
    pub fn draw_with(&self, width: usize, height: usize, extras: &XyExtras) -> Canvas {
        let mut c = Canvas::new(width, height);
        let (l, r, t) = (70.0, 20.0, 40.0);
        let legend_h = if extras.legend_below {
            legend_rows(&mut Canvas::new(width, height), 0.0, 0.0, width as f64 - 2.0 * l, self.curves) + 6.0
        } else {
            0.0
        };
        let caption_h = 12.0 * extras.caption.len() as f64;
        let b = 50.0 + legend_h + caption_h;
        let (pw, ph) = (width as f64 - l - r, height as f64 - t - b);
        let ymax_data =
            self.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).filter(|v| v.is_finite()).fold(0.0, f64::max);
        let (y0, y1) = self.y_range.unwrap_or((0.0, nice_ceiling(ymax_data.max(1e-12))));
        let (x0, x1) = self.x_range;
        let px = |x: f64| l + (x - x0) / (x1 - x0) * pw;
        let py = |y: f64| t + ph - (y - y0) / (y1 - y0) * ph;
        let title_scale = if font::text_width(self.title, 2) + 10 <= width { 2 } else { 1 };
        let title = font::fit_text(self.title, width.saturating_sub(10), title_scale);
        c.text(width as f64 / 2.0, 10.0, &title, title_scale, INK, Anchor::Middle);
        for k in 0..=5 {
            let y = y0 + (y1 - y0) * k as f64 / 5.0;
            c.polyline(vec![(l, py(y)), (l + pw, py(y))], GRID, 1.0, false);
            c.text(l - 6.0, py(y) - 4.0, &super::fmt_value(y), 1, INK, Anchor::End);
        }
        for &x in self.x_ticks {
            c.polyline(vec![(px(x), t), (px(x), t + ph)], GRID, 1.0, false);
            c.text(px(x), t + ph + 6.0, &super::fmt_value(x), 1, INK, Anchor::Middle);
        }
        c.polyline(vec![(l, t), (l, t + ph), (l + pw, t + ph)], INK, 1.5, false);
        c.text(l + pw / 2.0, t + ph + 24.0, self.x_label, 1, INK, Anchor::Middle);
        c.text(8.0, t - 16.0, self.y_label, 1, INK, Anchor::Start);
        for bars in extras.error_bars {
            for &(x, lo, hi) in &bars.points {
                if !(x.is_finite() && lo.is_finite() && hi.is_finite()) {
                    continue;
                }
                let xx = px(x) + bars.offset;
                let (ylo, yhi) = (py(lo.clamp(y0, y1)), py(hi.clamp(y0, y1)));
                c.polyline(vec![(xx, ylo), (xx, yhi)], bars.color, 1.5, false);
                for y in [ylo, yhi] {
                    c.polyline(vec![(xx - 2.5, y), (xx + 2.5, y)], bars.color, 1.5, false);
                }
            }
        }
        for cv in self.curves {
            for run in runs(&cv.points) {
                let pts: Vec<(f64, f64)> = run.iter().map(|&(x, y)| (px(x), py(y.clamp(y0, y1)))).collect();
                c.polyline(pts, cv.color, 2.0, cv.dashed);
            }
        }
        if extras.legend_below {
            legend_rows(&mut c, l, t + ph + 44.0, width as f64 - 2.0 * l, self.curves);
        } else {
            legend(&mut c, l + pw - 200.0, t + 8.0, self.curves);
        }
        for (i, line) in extras.caption.iter().enumerate() {
            c.text(l, t + ph + 44.0 + legend_h + 12.0 * i as f64, line, 1, MUTED, Anchor::Start);
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::super::PALETTE;
    use super::*;

    fn count(r: &super::super::Raster, color: [u8; 3]) -> usize {
        r.data.iter().filter(|p| **p == color).count()
    }

    #[test]
    fn error_bars_draw_and_the_legend_can_go_below() {
        let curve = Curve {
            label: "rho".into(),
            color: PALETTE[0],
            points: (0..10).map(|k| (k as f64 * 10.0, 0.5)).collect(),
            dashed: false,
        };
        let plot = XyPlot {
            title: "t",
            x_label: "x",
            y_label: "y",
            x_range: (0.0, 90.0),
            y_range: Some((0.0, 1.0)),
            x_ticks: &[0.0, 45.0, 90.0],
            curves: std::slice::from_ref(&curve),
        };
        let plain = plot.draw(400, 300).to_raster();
        let bars = [ErrorBars {
            color: PALETTE[1],
            points: (0..10).map(|k| (k as f64 * 10.0, 0.4, 0.6)).collect(),
            offset: 0.0,
        }];
        let caption = ["mode: importance".to_string()];
        let extras = XyExtras { error_bars: &bars, legend_below: true, caption: &caption };
        let canvas = plot.draw_with(400, 300, &extras);
        let with = canvas.to_raster();
        assert_eq!(count(&plain, PALETTE[1]), 0);
        // Ten bars of a fifth of the plot's height (35 pixels) each, the curve across them.
        assert!(count(&with, PALETTE[1]) > 10 * 15, "{}", count(&with, PALETTE[1]));
        let svg = canvas.to_svg();
        assert!(svg.contains("mode: importance"));
        // The legend's label sits below the x axis label, not in the plot area.
        let y_of = |needle: &str| -> f64 {
            let i = svg.find(needle).unwrap();
            let line = &svg[svg[..i].rfind('\n').unwrap()..i];
            let y = line.split("y=\"").nth(1).unwrap();
            y[..y.find('"').unwrap()].parse().unwrap()
        };
        assert!(y_of(">\nrho\n<") > y_of(">\nx\n<"));
    }
}

//! Plots: lobes in polar form, curves against an angle, and half/difference-angle slices.
//!
//! - `canvas`: the drawing surface, a `Canvas` of vector shapes written as SVG or rasterised
//!   into a `Raster` (PNG);
//! - `lobe`: the values to plot, f along a cut through the lobe (`lobe_curve`) and the delta
//!   directions of specular lobes (`delta_lobes`);
//! - `polar`: a polar panel of such curves (`PolarPanel`), with the delta directions as arrows;
//! - `xy`: a curve plot on linear axes (`XyPlot`), with error bars;
//! - `slice`: the theta_h x theta_d slice (`slice_image`) and its picture with a colour bar
//!   (`SlicePicture`, `ColorMap`).
//!
//! What they share is here: curves, colours, axis numbers, legends and a placer that keeps
//! labels apart.

mod canvas;
mod lobe;
mod polar;
mod slice;
mod xy;

pub use canvas::{Anchor, Canvas, Raster};
pub use lobe::{DeltaLobe, LobeCut, delta_lobes, delta_only, lobe_curve, transmits};
pub use polar::{PolarFrame, PolarPanel};
pub use slice::{AUTO_TOP_ABOVE, ColorMap, SlicePicture, SliceScale, rusinkiewicz, slice_above, slice_image};
pub use xy::{ErrorBars, XyExtras, XyPlot};

use crate::font;

/// Colours for overlaid curves, in order.
pub const PALETTE: [[u8; 3]; 8] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [255, 127, 14],
    [148, 103, 189],
    [23, 190, 207],
    [140, 86, 75],
    [227, 119, 194],
];

const INK: [u8; 3] = [30, 30, 30];
const GRID: [u8; 3] = [200, 200, 200];
const MUTED: [u8; 3] = [90, 90, 90];

/// One curve of a plot.
#[derive(Clone, Debug)]
pub struct Curve {
    pub label: String,
    pub color: [u8; 3],
    /// (x, y) points: for polar plots, (angle from the normal in radians, value). A point with a
    /// non-finite value is a gap: the line stops there and starts again at the next point.
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
}

/// The runs of consecutive points with finite values (the pieces of a curve between gaps).
pub fn runs(points: &[(f64, f64)]) -> impl Iterator<Item = &[(f64, f64)]> {
    points.split(|p| !(p.0.is_finite() && p.1.is_finite())).filter(|r| !r.is_empty())
}

/// A "nice" upper bound of the axis: 1, 2 or 5 times a power of ten, at least `v`.
pub fn nice_ceiling(v: f64) -> f64 {
    if !(v > 0.0) || !v.is_finite() {
        return 1.0;
    }
    let p = 10f64.powf(v.log10().floor());
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        if m * p >= v * (1.0 - 1e-12) {
            return m * p;
        }
    }
    10.0 * p
}

/// A "nice" step for at most `n` ticks from 0 to `v`: 1, 2, 2.5 or 5 times a power of ten.
pub fn nice_step(v: f64, n: usize) -> f64 {
    if !(v > 0.0) || !v.is_finite() {
        return 1.0;
    }
    let raw = v / n.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        if m * p >= raw * (1.0 - 1e-12) {
            return m * p;
        }
    }
    10.0 * p
}

/// Format an axis value compactly.
pub fn fmt_value(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&v.abs()) {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The boxes of the labels placed so far, so that a new one can avoid them.
#[derive(Clone, Debug, Default)]
pub struct Placer {
    boxes: Vec<[f64; 4]>,
}

impl Placer {
    /// The box (x0, y0, x1, y1) of `text` at scale `scale` with its top at `y`, anchored at `x`.
    pub fn text_box(x: f64, y: f64, text: &str, scale: usize, anchor: Anchor) -> [f64; 4] {
        let w = font::text_width(text, scale) as f64;
        let x0 = match anchor {
            Anchor::Start => x,
            Anchor::Middle => x - 0.5 * w,
            Anchor::End => x - w,
        };
        [x0, y, x0 + w, y + (font::GLYPH_H * scale) as f64]
    }

    /// Whether `b`, grown by `pad` pixels on each side, overlaps a placed box.
    pub fn collides(&self, b: [f64; 4], pad: f64) -> bool {
        self.boxes.iter().any(|o| b[0] - pad < o[2] && o[0] < b[2] + pad && b[1] - pad < o[3] && o[1] < b[3] + pad)
    }

    /// Keep a box.
    pub fn add(&mut self, b: [f64; 4]) {
        self.boxes.push(b);
    }

    /// Place `b` where it is or, if it collides, moved by `step` (x, y) until it does not (at
    /// most 12 moves); returns the box used.
    pub fn place(&mut self, mut b: [f64; 4], step: (f64, f64)) -> [f64; 4] {
        for _ in 0..12 {
            if !self.collides(b, 1.0) {
                break;
            }
            b = [b[0] + step.0, b[1] + step.1, b[2] + step.0, b[3] + step.1];
        }
        self.add(b);
        b
    }
}

/// Draw a legend: one coloured line and label a row, top-left at (`x`, `y`).
pub fn legend(canvas: &mut Canvas, x: f64, y: f64, curves: &[Curve]) {
    for (i, c) in curves.iter().enumerate() {
        let yy = y + 16.0 * i as f64;
        canvas.polyline(vec![(x, yy + 5.0), (x + 22.0, yy + 5.0)], c.color, 2.0, c.dashed);
        canvas.text(x + 28.0, yy, &c.label, 1, INK, Anchor::Start);
    }
}

/// Draw a legend as rows of entries side by side, wrapped within `width`, top-left at (`x`,
/// `y`); returns the height used. For legends outside the plotted area.
pub fn legend_rows(canvas: &mut Canvas, x: f64, y: f64, width: f64, curves: &[Curve]) -> f64 {
    let (mut cx, mut cy) = (x, y);
    for c in curves {
        let w = 28.0 + font::text_width(&c.label, 1) as f64 + 20.0;
        if cx > x && cx + w > x + width {
            cx = x;
            cy += 16.0;
        }
        canvas.polyline(vec![(cx, cy + 5.0), (cx + 22.0, cy + 5.0)], c.color, 2.0, c.dashed);
        canvas.text(cx + 28.0, cy, &c.label, 1, INK, Anchor::Start);
        cx += w;
    }
    if curves.is_empty() { 0.0 } else { cy - y + 16.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canvas_writes_svg_and_draws_pixels() {
        let mut c = Canvas::new(100, 60);
        c.polyline(vec![(10.0, 10.0), (90.0, 50.0)], [255, 0, 0], 2.0, false);
        c.polyline(vec![(10.0, 50.0), (90.0, 50.0)], [0, 0, 255], 2.0, true);
        c.text(50.0, 2.0, "a<b", 1, INK, Anchor::Middle);
        let svg = c.to_svg();
        assert!(svg.starts_with("<svg") && svg.contains("\na&lt;b\n</text>"), "{svg}");
        // The solid line is one path, the dashed line one path a dash (8 over 80 pixels).
        assert_eq!(svg.matches("<polyline").count(), 1 + 8, "{svg}");
        let r = c.to_raster();
        assert_eq!(r.get(50, 30), [255, 0, 0]);
        // Dashes of 6 pixels and gaps of 4 from x = 10.
        assert_eq!(r.get(12, 50), [0, 0, 255]);
        assert_eq!(r.get(17, 50), [255, 255, 255]);
        assert_eq!(r.get(22, 50), [0, 0, 255]);
        assert_eq!(nice_ceiling(0.37), 0.5);
        assert_eq!(nice_ceiling(3.0), 5.0);
        assert_eq!(nice_step(1.0, 5), 0.2);
        assert_eq!(nice_step(0.37, 4), 0.1);
    }

    #[test]
    fn gaps_split_curves_into_runs() {
        let pts = [(0.0, 1.0), (1.0, 2.0), (2.0, f64::NAN), (3.0, 1.0), (4.0, 1.0), (5.0, f64::INFINITY)];
        let r: Vec<usize> = runs(&pts).map(|r| r.len()).collect();
        assert_eq!(r, vec![2, 2]);
    }

    #[test]
    fn placer_moves_a_label_off_another() {
        let mut p = Placer::default();
        let a = p.place(Placer::text_box(10.0, 10.0, "label", 1, Anchor::Start), (0.0, 10.0));
        let b = p.place(Placer::text_box(12.0, 12.0, "other", 1, Anchor::Start), (0.0, 10.0));
        assert_eq!(a[1], 10.0);
        assert!(b[1] >= a[3] + 1.0, "{a:?} {b:?}");
        assert!(!Placer { boxes: vec![a] }.collides(Placer::text_box(100.0, 10.0, "x", 1, Anchor::Start), 1.0));
    }

    #[test]
    fn legend_rows_wrap_within_the_width() {
        let curves: Vec<Curve> = (0..6)
            .map(|i| Curve { label: format!("material {i}"), color: PALETTE[i], points: vec![], dashed: false })
            .collect();
        let mut c = Canvas::new(300, 100);
        let h = legend_rows(&mut c, 0.0, 0.0, 300.0, &curves);
        // Each entry is 28 + 59 + 20 = 107 pixels: two a row, three rows.
        assert_eq!(h, 48.0);
    }
}

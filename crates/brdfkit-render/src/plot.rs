//! Plots: lobes in polar form, curves against an angle, and half/difference-angle slices.
//!
//! A `Canvas` holds vector shapes (polylines, rectangles, text) and writes them either as SVG or,
//! rasterised with anti-aliased lines and the built-in bitmap font, as a PNG (`Raster`).

use crate::Error;
use crate::font;
use crate::image::{Image, ToneMap, encode_png_rgb8, write_atomic};
use brdfkit::{Bsdf, TransportMode, Vec3};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

/// An 8-bit sRGB raster image.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    pub width: usize,
    pub height: usize,
    pub data: Vec<[u8; 3]>,
}

impl Raster {
    /// A raster filled with `bg`.
    pub fn new(width: usize, height: usize, bg: [u8; 3]) -> Raster {
        Raster { width, height, data: vec![bg; width * height] }
    }

    /// A linear image tone-mapped to sRGB.
    pub fn from_image(img: &Image, exposure: f64, tonemap: ToneMap) -> Raster {
        let bytes = img.to_srgb8(exposure, tonemap);
        Raster {
            width: img.width,
            height: img.height,
            data: bytes.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        }
    }

    /// The pixel at (`x`, `y`).
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> [u8; 3] {
        self.data[y * self.width + x]
    }

    /// Blend `color` over pixel (`x`, `y`) with opacity `alpha`; outside pixels are ignored.
    #[inline]
    pub fn blend(&mut self, x: i64, y: i64, color: [u8; 3], alpha: f64) {
        if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height || alpha <= 0.0 {
            return;
        }
        let a = alpha.min(1.0);
        let p = &mut self.data[y as usize * self.width + x as usize];
        for c in 0..3 {
            p[c] = (p[c] as f64 * (1.0 - a) + color[c] as f64 * a + 0.5) as u8;
        }
    }

    /// Copy `src` with its top-left corner at (`x0`, `y0`), clipped.
    pub fn blit(&mut self, src: &Raster, x0: usize, y0: usize) {
        for y in 0..src.height.min(self.height.saturating_sub(y0)) {
            for x in 0..src.width.min(self.width.saturating_sub(x0)) {
                self.data[(y0 + y) * self.width + x0 + x] = src.get(x, y);
            }
        }
    }

    /// Fill a rectangle.
    pub fn fill_rect(&mut self, x: i64, y: i64, w: usize, h: usize, color: [u8; 3]) {
        for yy in y..y + h as i64 {
            for xx in x..x + w as i64 {
                self.blend(xx, yy, color, 1.0);
            }
        }
    }

    /// Draw text with its top-left corner at (`x`, `y`).
    pub fn text(&mut self, text: &str, x: i64, y: i64, scale: usize, color: [u8; 3]) {
        let mut pts = Vec::new();
        font::text_pixels(text, x, y, scale, |px, py| pts.push((px, py)));
        for (px, py) in pts {
            self.blend(px, py, color, 1.0);
        }
    }

    /// An anti-aliased line segment of the given width: coverage from the distance of each pixel
    /// centre to the segment.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), width: f64, color: [u8; 3]) {
        let hw = 0.5 * width.max(0.5);
        let (x0, x1) = (a.0.min(b.0) - hw - 1.0, a.0.max(b.0) + hw + 1.0);
        let (y0, y1) = (a.1.min(b.1) - hw - 1.0, a.1.max(b.1) + hw + 1.0);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        for py in (y0.floor() as i64)..=(y1.ceil() as i64) {
            for px in (x0.floor() as i64)..=(x1.ceil() as i64) {
                let (cx, cy) = (px as f64 + 0.5, py as f64 + 0.5);
                let t = if len2 > 0.0 { (((cx - a.0) * dx + (cy - a.1) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
                let (qx, qy) = (a.0 + t * dx - cx, a.1 + t * dy - cy);
                let dist = (qx * qx + qy * qy).sqrt();
                let cov = (hw + 0.5 - dist).clamp(0.0, 1.0);
                if cov > 0.0 {
                    self.blend_max(px, py, color, cov);
                }
            }
        }
    }

    /// Like `blend`, but a pixel already blended towards `color` is not darkened twice (joints
    /// of a polyline).
    fn blend_max(&mut self, x: i64, y: i64, color: [u8; 3], alpha: f64) {
        if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height {
            return;
        }
        let p = self.data[y as usize * self.width + x as usize];
        if p == color {
            return;
        }
        self.blend(x, y, color, alpha);
    }

    /// Encode as PNG.
    pub fn encode_png(&self) -> Result<Vec<u8>, Error> {
        let bytes: Vec<u8> = self.data.iter().flatten().copied().collect();
        encode_png_rgb8(self.width, self.height, &bytes)
    }

    /// Write as PNG through a temporary file.
    pub fn save_png(&self, path: &Path) -> Result<(), Error> {
        write_atomic(path, &self.encode_png()?)
    }
}

/// Where text is anchored horizontally.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

#[derive(Clone, Debug)]
enum Shape {
    Polyline { pts: Vec<(f64, f64)>, color: [u8; 3], width: f64, dashed: bool },
    Rect { x: f64, y: f64, w: f64, h: f64, color: [u8; 3] },
    Text { x: f64, y: f64, text: String, scale: usize, color: [u8; 3], anchor: Anchor },
}

/// A vector drawing in pixel coordinates (origin top-left), written as SVG or PNG.
#[derive(Clone, Debug)]
pub struct Canvas {
    pub width: usize,
    pub height: usize,
    pub background: [u8; 3],
    shapes: Vec<Shape>,
}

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

impl Canvas {
    /// An empty canvas.
    pub fn new(width: usize, height: usize) -> Canvas {
        Canvas { width, height, background: [255, 255, 255], shapes: Vec::new() }
    }

    /// A polyline.
    pub fn polyline(&mut self, pts: Vec<(f64, f64)>, color: [u8; 3], width: f64, dashed: bool) {
        if pts.len() >= 2 {
            self.shapes.push(Shape::Polyline { pts, color, width, dashed });
        }
    }

    /// A filled rectangle.
    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, color: [u8; 3]) {
        self.shapes.push(Shape::Rect { x, y, w, h, color });
    }

    /// A line of text whose top is at `y`, anchored at `x`; `scale` multiplies the 5x7 font.
    pub fn text(&mut self, x: f64, y: f64, text: &str, scale: usize, color: [u8; 3], anchor: Anchor) {
        self.shapes.push(Shape::Text { x, y, text: text.to_string(), scale: scale.max(1), color, anchor });
    }

    /// The drawing as an SVG document.
    pub fn to_svg(&self) -> String {
        let hex = |c: [u8; 3]| format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#,
            w = self.width,
            h = self.height
        );
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="{}"/>"#, hex(self.background));
        for sh in &self.shapes {
            match sh {
                Shape::Polyline { pts, color, width, dashed } => {
                    let p: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
                    let dash = if *dashed { r#" stroke-dasharray="6,4""# } else { "" };
                    let _ = writeln!(
                        s,
                        r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{width}" stroke-linejoin="round"{dash}/>"#,
                        p.join(" "),
                        hex(*color)
                    );
                }
                Shape::Rect { x, y, w, h, color } => {
                    let _ = writeln!(s, r#"<rect x="{x}" y="{y}" width="{w}" height="{h}" fill="{}"/>"#, hex(*color));
                }
                Shape::Text { x, y, text, scale, color, anchor } => {
                    let a = match anchor {
                        Anchor::Start => "start",
                        Anchor::Middle => "middle",
                        Anchor::End => "end",
                    };
                    let size = 8.5 * *scale as f64;
                    let _ = writeln!(
                        s,
                        r#"<text x="{x:.1}" y="{:.1}" font-family="monospace" font-size="{size:.1}" fill="{}" text-anchor="{a}">{}</text>"#,
                        y + 7.0 * *scale as f64,
                        hex(*color),
                        xml_escape(text)
                    );
                }
            }
        }
        s.push_str("</svg>\n");
        s
    }

    /// The drawing rasterised.
    pub fn to_raster(&self) -> Raster {
        let mut r = Raster::new(self.width, self.height, self.background);
        for sh in &self.shapes {
            match sh {
                Shape::Polyline { pts, color, width, dashed } => {
                    if *dashed {
                        for seg in dash(pts, 6.0, 4.0) {
                            for w in seg.windows(2) {
                                r.line(w[0], w[1], *width, *color);
                            }
                        }
                    } else {
                        for w in pts.windows(2) {
                            r.line(w[0], w[1], *width, *color);
                        }
                    }
                }
                Shape::Rect { x, y, w, h, color } => {
                    r.fill_rect(x.round() as i64, y.round() as i64, w.round() as usize, h.round() as usize, *color)
                }
                Shape::Text { x, y, text, scale, color, anchor } => {
                    let tw = font::text_width(text, *scale) as f64;
                    let x0 = match anchor {
                        Anchor::Start => *x,
                        Anchor::Middle => x - 0.5 * tw,
                        Anchor::End => x - tw,
                    };
                    r.text(text, x0.round() as i64, y.round() as i64, *scale, *color);
                }
            }
        }
        r
    }

    /// Write as SVG (`.svg`) or PNG (`.png`), chosen by the extension, through a temporary file.
    pub fn save(&self, path: &Path) -> Result<(), Error> {
        match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
            Some("svg") => write_atomic(path, self.to_svg().as_bytes()),
            Some("png") => self.to_raster().save_png(path),
            _ => Err(Error::new(format!("plot output '{}' must end in .svg or .png", path.display()))),
        }
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Split a polyline into dashes of length `on` separated by gaps of length `off`.
fn dash(pts: &[(f64, f64)], on: f64, off: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = vec![pts[0]];
    let mut drawing = true;
    let mut left = on;
    for w in pts.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        while len > left {
            let t = left / len;
            let p = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            if drawing {
                cur.push(p);
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![p];
            }
            drawing = !drawing;
            len -= left;
            left = if drawing { on } else { off };
            a = p;
        }
        left -= len;
        if drawing {
            cur.push(b);
        }
    }
    if drawing && cur.len() >= 2 {
        out.push(cur);
    }
    out
}

/// One curve of a plot.
#[derive(Clone, Debug)]
pub struct Curve {
    pub label: String,
    pub color: [u8; 3],
    /// (x, y) points: for polar plots, (angle from the normal in radians, value).
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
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

/// A polar panel: curves of value against the angle from the normal (-90 to 90 degrees, drawn as
/// a half disc), radius linear in the value or, with `log_decades`, logarithmic over that many
/// decades below the maximum. `marks` are (angle, label) spokes drawn dashed, such as the incident
/// and mirror directions.
pub struct PolarPanel<'a> {
    pub title: &'a str,
    pub curves: &'a [Curve],
    pub marks: &'a [(f64, &'a str)],
    pub log_decades: Option<f64>,
    /// The value at the outer ring; the largest curve value when `None`.
    pub max: Option<f64>,
}

impl PolarPanel<'_> {
    /// The largest finite value of the curves.
    pub fn data_max(&self) -> f64 {
        self.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).filter(|v| v.is_finite()).fold(0.0, f64::max)
    }

    /// Draw into `canvas` within the `w` x `h` box whose top-left corner is (`x0`, `y0`).
    pub fn draw(&self, canvas: &mut Canvas, x0: f64, y0: f64, w: f64, h: f64) {
        let title_h = 28.0;
        let radius = (0.5 * w - 30.0).min(h - title_h - 40.0).max(10.0);
        let (cx, cy) = (x0 + 0.5 * w, y0 + title_h + 14.0 + radius);
        let vmax = self.max.unwrap_or_else(|| nice_ceiling(self.data_max()));
        let to_r = |v: f64| -> f64 {
            if !(v > 0.0) || !v.is_finite() {
                return 0.0;
            }
            match self.log_decades {
                None => (v / vmax).min(1.0) * radius,
                Some(dec) => ((v / vmax).log10() / dec + 1.0).clamp(0.0, 1.0) * radius,
            }
        };
        let at = |theta: f64, r: f64| (cx + r * theta.sin(), cy - r * theta.cos());
        let title_scale = if font::text_width(self.title, 2) as f64 <= w - 10.0 { 2 } else { 1 };
        canvas.text(x0 + 0.5 * w, y0 + 6.0, self.title, title_scale, INK, Anchor::Middle);
        // Rings with their values.
        let rings: Vec<f64> = match self.log_decades {
            None => vec![0.25, 0.5, 0.75, 1.0].into_iter().map(|f| f * vmax).collect(),
            Some(dec) => (0..dec.round() as i32).map(|k| vmax / 10f64.powi(k)).collect(),
        };
        for v in rings {
            let r = to_r(v);
            let pts: Vec<(f64, f64)> = (0..=90).map(|i| at(-PI / 2.0 + PI * i as f64 / 90.0, r)).collect();
            canvas.polyline(pts, GRID, 1.0, false);
            canvas.text(cx + 3.0, cy - r - 11.0, &fmt_value(v), 1, [110, 110, 110], Anchor::Start);
        }
        // Spokes every 30 degrees.
        for k in -3..=3 {
            let t = k as f64 * PI / 6.0;
            canvas.polyline(vec![(cx, cy), at(t, radius)], GRID, 1.0, false);
            let (lx, ly) = at(t, radius + 14.0);
            canvas.text(lx, ly - 4.0, &format!("{}°", k * 30), 1, [90, 90, 90], Anchor::Middle);
        }
        canvas.polyline(vec![(cx - radius, cy), (cx + radius, cy)], INK, 1.5, false);
        for (t, label) in self.marks {
            canvas.polyline(vec![(cx, cy), at(*t, radius)], [120, 120, 120], 1.2, true);
            let (lx, ly) = at(*t, radius * 0.55);
            canvas.text(lx + 4.0, ly, label, 1, [90, 90, 90], Anchor::Start);
        }
        for c in self.curves {
            let pts: Vec<(f64, f64)> = c.points.iter().map(|&(t, v)| at(t, to_r(v))).collect();
            canvas.polyline(pts, c.color, 2.0, c.dashed);
        }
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

impl XyPlot<'_> {
    /// The plot on a canvas of the given size.
    pub fn draw(&self, width: usize, height: usize) -> Canvas {
        let mut c = Canvas::new(width, height);
        let (l, r, t, b) = (70.0, 20.0, 40.0, 50.0);
        let (pw, ph) = (width as f64 - l - r, height as f64 - t - b);
        let ymax_data =
            self.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).filter(|v| v.is_finite()).fold(0.0, f64::max);
        let (y0, y1) = self.y_range.unwrap_or((0.0, nice_ceiling(ymax_data.max(1e-12))));
        let (x0, x1) = self.x_range;
        let px = |x: f64| l + (x - x0) / (x1 - x0) * pw;
        let py = |y: f64| t + ph - (y - y0) / (y1 - y0) * ph;
        let title_scale = if font::text_width(self.title, 2) + 10 <= width { 2 } else { 1 };
        c.text(width as f64 / 2.0, 10.0, self.title, title_scale, INK, Anchor::Middle);
        for k in 0..=5 {
            let y = y0 + (y1 - y0) * k as f64 / 5.0;
            c.polyline(vec![(l, py(y)), (l + pw, py(y))], GRID, 1.0, false);
            c.text(l - 6.0, py(y) - 4.0, &fmt_value(y), 1, INK, Anchor::End);
        }
        for &x in self.x_ticks {
            c.polyline(vec![(px(x), t), (px(x), t + ph)], GRID, 1.0, false);
            c.text(px(x), t + ph + 6.0, &fmt_value(x), 1, INK, Anchor::Middle);
        }
        c.polyline(vec![(l, t), (l, t + ph), (l + pw, t + ph)], INK, 1.5, false);
        c.text(l + pw / 2.0, t + ph + 24.0, self.x_label, 1, INK, Anchor::Middle);
        c.text(8.0, t - 16.0, self.y_label, 1, INK, Anchor::Start);
        for cv in self.curves {
            let pts: Vec<(f64, f64)> =
                cv.points.iter().filter(|p| p.1.is_finite()).map(|&(x, y)| (px(x), py(y.clamp(y0, y1)))).collect();
            c.polyline(pts, cv.color, 2.0, cv.dashed);
        }
        legend(&mut c, l + pw - 200.0, t + 8.0, self.curves);
        c
    }
}

/// f(wo, wi) as luminance at `n` + 1 angles theta_o from -90 to 90 degrees in a plane through
/// the normal: the plane of incidence (wo in the x-z plane, wi at +x) or, with `perpendicular`,
/// the plane through the mirror direction and the y axis. Returns (angle, value) pairs.
pub fn lobe_curve(bsdf: &Bsdf, theta_i: f64, perpendicular: bool, cosine: bool, n: usize) -> Vec<(f64, f64)> {
    let wi = Vec3::new(theta_i.sin(), 0.0, theta_i.cos());
    let mirror = Vec3::new(-wi.x, 0.0, wi.z);
    (0..=n)
        .map(|k| {
            let t = -PI / 2.0 + PI * k as f64 / n as f64;
            let t = t.clamp(-PI / 2.0 + 1e-6, PI / 2.0 - 1e-6);
            let wo = if perpendicular {
                // The great circle through the mirror direction (at t = 0) and the y axis.
                (mirror * t.cos() + Vec3::Y * t.sin()).normalize()
            } else {
                Vec3::new(t.sin(), 0.0, t.cos())
            };
            let f = bsdf.f(wo, wi, TransportMode::Radiance).luminance();
            (t, if cosine { f * wo.z.max(0.0) } else { f })
        })
        .collect()
}

/// The half/difference-angle slice (Rusinkiewicz 1998) of a BSDF at azimuth `phi_d`: a
/// `size` x `size` image of f, theta_h from 0 (left) to 90 degrees (right) and theta_d from 0
/// (bottom) to 90 degrees (top), as BRDF Explorer shows it. Pairs below the horizon are black.
pub fn slice_image(bsdf: &Bsdf, size: usize, phi_d: f64) -> Image {
    let mut img = Image::new(size, size);
    for row in 0..size {
        let td = (size - 1 - row) as f64 + 0.5;
        let theta_d = td / size as f64 * PI / 2.0;
        for col in 0..size {
            let theta_h = (col as f64 + 0.5) / size as f64 * PI / 2.0;
            let (wi, wo) = rusinkiewicz(theta_h, theta_d, phi_d);
            if wi.z <= 0.0 || wo.z <= 0.0 {
                continue;
            }
            let f = bsdf.f(wo, wi, TransportMode::Radiance);
            img.set(col, row, [f[0] as f32, f[1] as f32, f[2] as f32]);
        }
    }
    img
}

/// (wi, wo) of the half vector at (theta_h, phi_h = 0) and the difference vector at
/// (theta_d, phi_d) in the half vector's frame.
pub fn rusinkiewicz(theta_h: f64, theta_d: f64, phi_d: f64) -> (Vec3, Vec3) {
    let d = brdfkit::geometry::spherical_direction(theta_d, phi_d);
    let rot = |v: Vec3| {
        let (s, c) = theta_h.sin_cos();
        Vec3::new(v.x * c + v.z * s, v.y, -v.x * s + v.z * c)
    };
    (rot(d), rot(Vec3::new(-d.x, -d.y, d.z)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use brdfkit::material::MaterialDesc;

    fn bsdf(json: &str) -> Bsdf {
        MaterialDesc::from_json_str(json).unwrap().build().unwrap()
    }

    #[test]
    fn rusinkiewicz_half_vector_is_where_it_should_be() {
        let (wi, wo) = rusinkiewicz(0.3, 0.7, 1.1);
        let h = (wi + wo).normalize();
        assert!((h - Vec3::new(0.3f64.sin(), 0.0, 0.3f64.cos())).length() < 1e-12);
        assert!((wi.dot(h) - 0.7f64.cos()).abs() < 1e-12);
    }

    #[test]
    fn lambertian_lobe_is_a_half_circle_and_slice_is_flat() {
        let b = bsdf(r#"{"type":"lambertian","reflectance":0.5}"#);
        for (_, v) in lobe_curve(&b, 0.5, false, false, 36) {
            assert!((v - 0.5 / PI).abs() < 1e-12);
        }
        let img = slice_image(&b, 16, PI / 2.0);
        let lit: Vec<f32> = img.data.iter().map(|p| p[0]).filter(|v| *v > 0.0).collect();
        assert!(lit.len() > 100 && lit.iter().all(|v| (*v as f64 - 0.5 / PI).abs() < 1e-6));
    }

    #[test]
    fn glossy_lobe_peaks_at_the_mirror_direction() {
        let b = bsdf(r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"none"}}"#);
        let c = lobe_curve(&b, 40f64.to_radians(), false, false, 180);
        let (t, _) = c.iter().copied().fold((0.0, 0.0), |a, p| if p.1 > a.1 { p } else { a });
        assert!((t.to_degrees() + 40.0).abs() <= 1.5, "peak at {}", t.to_degrees());
        let p = lobe_curve(&b, 40f64.to_radians(), true, false, 180);
        let (tp, _) = p.iter().copied().fold((0.0, 0.0), |a, p| if p.1 > a.1 { p } else { a });
        assert!(tp.abs() <= 1.5f64.to_radians());
    }

    #[test]
    fn canvas_writes_svg_and_draws_pixels() {
        let mut c = Canvas::new(100, 60);
        c.polyline(vec![(10.0, 10.0), (90.0, 50.0)], [255, 0, 0], 2.0, false);
        c.polyline(vec![(10.0, 50.0), (90.0, 50.0)], [0, 0, 255], 2.0, true);
        c.text(50.0, 2.0, "a<b", 1, INK, Anchor::Middle);
        let svg = c.to_svg();
        assert!(svg.starts_with("<svg") && svg.contains("a&lt;b") && svg.contains("stroke-dasharray"));
        let r = c.to_raster();
        assert_eq!(r.get(50, 30), [255, 0, 0]);
        // Dashes of 6 pixels and gaps of 4 from x = 10.
        assert_eq!(r.get(12, 50), [0, 0, 255]);
        assert_eq!(r.get(17, 50), [255, 255, 255]);
        assert_eq!(r.get(22, 50), [0, 0, 255]);
        assert_eq!(nice_ceiling(0.37), 0.5);
        assert_eq!(nice_ceiling(3.0), 5.0);
    }
}

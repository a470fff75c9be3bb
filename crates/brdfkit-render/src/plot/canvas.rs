//! The drawing surface of the plots: a `Canvas` of vector shapes (polylines, rectangles, text)
//! drawn through plotters' back ends, as SVG (`plotters-svg`) or into a `Raster` (an 8-bit sRGB
//! image, saved as PNG; `plotters-bitmap`). Text is the built-in 5x7 font (`font`) as a plotters
//! text style: the raster back end draws its cells, so that labels look the same on every
//! machine without a system font, and SVG writes it as `<text>` in a monospace family.

use crate::Error;
use crate::font;
use crate::image::{Image, ToneMap, encode_png_rgb8, write_atomic};
use plotters_backend::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind, FontFamily,
};
use plotters_bitmap::BitMapBackend;
use plotters_svg::SVGBackend;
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

    /// Draw every shape on a plotters back end, in order, `k` back-end pixels to a canvas pixel.
    /// Coordinates are rounded to whole back-end pixels and stroke widths to whole numbers of
    /// them, as plotters takes them; text starts on a whole canvas pixel, so that the font's
    /// cells stay sharp; dashes are split here, into one path each.
    fn draw<B: DrawingBackend>(&self, back: &mut B, k: usize) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let kf = k as f64;
        let px = |p: &(f64, f64)| ((p.0 * kf).round() as i32, (p.1 * kf).round() as i32);
        let (w, h) = ((self.width * k) as i32, (self.height * k) as i32);
        back.draw_rect((0, 0), (w, h), &Stroke::new(self.background, 1.0), true)?;
        for sh in &self.shapes {
            match sh {
                Shape::Polyline { pts, color, width, dashed } => {
                    let style = Stroke::new(*color, width * kf);
                    if *dashed {
                        for seg in dash(pts, 6.0, 4.0) {
                            back.draw_path(seg.iter().map(px), &style)?;
                        }
                    } else {
                        back.draw_path(pts.iter().map(px), &style)?;
                    }
                }
                Shape::Rect { x, y, w, h, color } => {
                    let ul = px(&(*x, *y));
                    let br = px(&(x + w, y + h));
                    back.draw_rect(ul, br, &Stroke::new(*color, 1.0), true)?;
                }
                Shape::Text { x, y, text, scale, color, anchor } => {
                    let at = (x.round() as i32 * k as i32, y.round() as i32 * k as i32);
                    back.draw_text(text, &Label { scale: scale * k, color: *color, anchor: *anchor }, at)?;
                }
            }
        }
        back.present()
    }

    /// The drawing as an SVG document (plotters' SVG back end).
    pub fn to_svg(&self) -> String {
        let mut s = String::new();
        {
            let mut back = SVGBackend::with_string(&mut s, (self.width as u32, self.height as u32));
            // Writing into a String cannot fail, and the built-in font's layout never does.
            let _ = self.draw(&mut back, 1);
        }
        s
    }

    /// The drawing rasterised: plotters' bitmap back end draws it at `SUPERSAMPLE` times the
    /// size (its lines wider than a pixel are not anti-aliased), and each block of
    /// `SUPERSAMPLE` x `SUPERSAMPLE` pixels is averaged into one.
    pub fn to_raster(&self) -> Raster {
        const SUPERSAMPLE: usize = 2;
        let k = SUPERSAMPLE;
        let (bw, bh) = (self.width * k, self.height * k);
        let mut big = Raster::new(bw, bh, self.background);
        {
            let mut back = BitMapBackend::with_buffer(big.data.as_flattened_mut(), (bw as u32, bh as u32));
            // A borrowed buffer of the right size: drawing into it does not fail.
            let _ = self.draw(&mut back, k);
        }
        let mut r = Raster::new(self.width, self.height, self.background);
        for y in 0..self.height {
            for x in 0..self.width {
                let mut sum = [0u32; 3];
                for dy in 0..k {
                    for dx in 0..k {
                        let p = big.get(x * k + dx, y * k + dy);
                        for c in 0..3 {
                            sum[c] += p[c] as u32;
                        }
                    }
                }
                let n = (k * k) as u32;
                r.data[y * self.width + x] = sum.map(|v| ((v + n / 2) / n) as u8);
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

/// A stroke or fill colour with a line width, as plotters' back ends take them.
struct Stroke {
    color: [u8; 3],
    width: u32,
}

impl Stroke {
    fn new(color: [u8; 3], width: f64) -> Stroke {
        Stroke { color, width: width.round().max(1.0) as u32 }
    }
}

fn backend_color(c: [u8; 3]) -> BackendColor {
    BackendColor { alpha: 1.0, rgb: (c[0], c[1], c[2]) }
}

impl BackendStyle for Stroke {
    fn color(&self) -> BackendColor {
        backend_color(self.color)
    }
    fn stroke_width(&self) -> u32 {
        self.width
    }
}

/// A label in the built-in font: `scale` times the 5x7 cells, the top of the line at the anchor.
struct Label {
    scale: usize,
    color: [u8; 3],
    anchor: Anchor,
}

impl BackendTextStyle for Label {
    type FontError = std::fmt::Error;

    fn color(&self) -> BackendColor {
        backend_color(self.color)
    }

    /// The SVG font size (plotters writes size / 1.24): a monospace font whose em is about
    /// 8.5 font cells, so that the SVG text is as wide as the raster's.
    fn size(&self) -> f64 {
        8.5 * self.scale as f64 * 1.24
    }

    fn anchor(&self) -> Pos {
        let h = match self.anchor {
            Anchor::Start => HPos::Left,
            Anchor::Middle => HPos::Center,
            Anchor::End => HPos::Right,
        };
        Pos::new(h, VPos::Top)
    }

    fn family(&self) -> FontFamily<'_> {
        FontFamily::Monospace
    }

    fn layout_box(&self, text: &str) -> Result<((i32, i32), (i32, i32)), Self::FontError> {
        let w = font::text_width(text, self.scale) as i32;
        Ok(((0, 0), (w, (font::GLYPH_H * self.scale) as i32)))
    }

    fn draw<E, F: FnMut(i32, i32, BackendColor) -> Result<(), E>>(
        &self,
        text: &str,
        pos: BackendCoord,
        mut draw: F,
    ) -> Result<Result<(), E>, Self::FontError> {
        let color = backend_color(self.color);
        let mut result = Ok(());
        font::text_pixels(text, pos.0 as i64, pos.1 as i64, self.scale, |x, y| {
            if result.is_ok() {
                result = draw(x as i32, y as i32, color);
            }
        });
        Ok(result)
    }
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

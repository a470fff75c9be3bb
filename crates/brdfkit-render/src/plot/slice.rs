//! The half/difference-angle slice (Rusinkiewicz 1998) of a BSDF, and its picture: the slice
//! framed by its axes, with a colour bar whose labelled values tell what a colour means, on a
//! linear or logarithmic scale, in the material's own colour or a false-colour map.

use super::{Anchor, Placer, Raster, fmt_value, nice_step};
use crate::font;
use crate::image::{Image, ToneMap, linear_to_srgb};
use brdfkit::{Bsdf, TransportMode, Vec3};
use std::f64::consts::PI;

/// The half/difference-angle slice (Rusinkiewicz 1998) of a BSDF at azimuth `phi_d`: a
/// `size` x `size` image of f, theta_h from 0 (left) to 90 degrees (right) and theta_d from 0
/// (bottom) to 90 degrees (top), as BRDF Explorer shows it. Pairs below the horizon are black.
pub fn slice_image(bsdf: &Bsdf, size: usize, phi_d: f64) -> Image {
    let mut img = Image::new(size, size);
    for row in 0..size {
        for col in 0..size {
            let (wi, wo) = slice_pair(size, phi_d, col, row);
            if wi.z <= 0.0 || wo.z <= 0.0 {
                continue;
            }
            let f = bsdf.f(wo, wi, TransportMode::Radiance);
            img.set(col, row, [f[0] as f32, f[1] as f32, f[2] as f32]);
        }
    }
    img
}

/// Which pixels of `slice_image(_, size, phi_d)` hold a pair above the horizon (row by row).
pub fn slice_above(size: usize, phi_d: f64) -> Vec<bool> {
    (0..size * size)
        .map(|i| {
            let (wi, wo) = slice_pair(size, phi_d, i % size, i / size);
            wi.z > 0.0 && wo.z > 0.0
        })
        .collect()
}

/// (wi, wo) at the centre of pixel (`col`, `row`) of a slice.
fn slice_pair(size: usize, phi_d: f64, col: usize, row: usize) -> (Vec3, Vec3) {
    let theta_d = ((size - 1 - row) as f64 + 0.5) / size as f64 * PI / 2.0;
    let theta_h = (col as f64 + 0.5) / size as f64 * PI / 2.0;
    rusinkiewicz(theta_h, theta_d, phi_d)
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

/// How the slice's values become colours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorMap {
    /// The colour of f as light: each channel scaled, tone-mapped and sRGB-encoded.
    Rgb,
    /// The luminance of f as grey levels, evenly spaced in sRGB code values.
    Grey,
    /// The luminance of f through matplotlib's viridis.
    Viridis,
    /// The luminance of f through matplotlib's inferno.
    Inferno,
}

// Degree-6 polynomial fits (in t, lowest power first, one [r, g, b] row a power) of
// matplotlib's viridis and inferno (van der Walt and Smith, 2015), by Matt Zucker, "Colormap
// approximations", Shadertoy WlfXRN (2019, CC0): within about one 8-bit step of the tables.
const VIRIDIS: [[f64; 3]; 7] = [
    [0.277_727_327_223_417_7, 0.005_407_344_544_966_578, 0.334_099_805_335_306_1],
    [0.105_093_043_108_577_4, 1.404_613_529_898_575, 1.384_590_162_594_685],
    [-0.330_861_828_725_556_3, 0.214_847_559_468_213, 0.095_095_163_028_236_59],
    [-4.634_230_498_983_486, -5.799_100_973_351_585, -19.332_440_956_279_87],
    [6.228_269_936_347_081, 14.179_933_366_805_09, 56.690_552_600_681_05],
    [4.776_384_997_670_288, -13.745_145_377_746_01, -65.353_032_633_372_34],
    [-5.435_455_855_934_631, 4.645_852_612_178_535, 26.312_435_249_583_2],
];
const INFERNO: [[f64; 3]; 7] = [
    [0.000_218_940_369_119_226_5, 0.001_651_004_631_001_012, -0.019_480_898_437_091_84],
    [0.106_513_419_485_611_6, 0.563_956_436_788_409_1, 3.932_712_388_889_277],
    [11.602_493_082_471_87, -3.972_853_965_665_698, -15.942_394_106_291_4],
    [-41.703_996_131_394_59, 17.436_398_882_053_13, 44.354_145_198_728_13],
    [77.162_935_699_427, -33.402_358_942_100_92, -81.807_309_257_389_93],
    [-71.319_428_244_992_14, 32.626_064_263_977_23, 73.209_519_858_032_02],
    [25.131_126_224_773_41, -12.242_668_952_385_67, -23.070_325_002_871_72],
];

fn polynomial(c: &[[f64; 3]; 7], t: f64) -> [u8; 3] {
    let mut out = [0u8; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let v = c.iter().rev().fold(0.0, |acc, row| acc * t + row[k]);
        *o = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    }
    out
}

fn code(v: f64) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

impl ColorMap {
    /// The names accepted on the command line.
    pub const NAMES: &'static [&'static str] = &["rgb", "grey", "viridis", "inferno"];

    /// Parse a name from `NAMES` (or `gray`).
    pub fn from_name(s: &str) -> Option<ColorMap> {
        match s {
            "rgb" => Some(ColorMap::Rgb),
            "grey" | "gray" => Some(ColorMap::Grey),
            "viridis" => Some(ColorMap::Viridis),
            "inferno" => Some(ColorMap::Inferno),
            _ => None,
        }
    }

    /// The colour at `t` in [0, 1]: for `Rgb` and `Grey` the grey level t in sRGB code values.
    pub fn at(self, t: f64) -> [u8; 3] {
        let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
        match self {
            ColorMap::Rgb | ColorMap::Grey => [code(t); 3],
            ColorMap::Viridis => polynomial(&VIRIDIS, t),
            ColorMap::Inferno => polynomial(&INFERNO, t),
        }
    }

    /// The value of a pixel that the scale applies to: each channel for `Rgb` (the largest
    /// stands for the pixel), the luminance for the others.
    fn value(self, c: [f32; 3]) -> f64 {
        let c = c.map(|v| v as f64);
        match self {
            ColorMap::Rgb => c[0].max(c[1]).max(c[2]),
            _ => 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2],
        }
    }
}

/// The scale of a slice picture, from 0 (or the bottom) to the top of the colour bar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SliceScale {
    /// Linear from 0 to the top, through the tone map (clamp: exactly linear up to the top).
    Linear(ToneMap),
    /// Logarithmic over this many decades below the top.
    Log(f64),
}

/// The picture of a slice: the image framed by its axes (theta_h along the bottom, theta_d up
/// the left, both 0 to 90 degrees) and a colour bar beside it with labelled values, the top of
/// the bar at `top`, the largest value of the slice written under the bar.
pub struct SlicePicture<'a> {
    pub image: &'a Image,
    /// Which pixels are above the horizon (`slice_above`); the others are left as background.
    pub above: &'a [bool],
    pub colormap: ColorMap,
    pub scale: SliceScale,
    /// The value at the top of the colour bar.
    pub top: f64,
    pub title: &'a str,
}

/// The fraction of the slice's values allowed above the automatic top of the colour bar.
pub const AUTO_TOP_ABOVE: f64 = 0.001;

/// `v` with three significant digits.
fn fmt_sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return fmt_value(v);
    }
    if !(1e-3..1e4).contains(&v.abs()) {
        return format!("{v:.2e}");
    }
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

impl SlicePicture<'_> {
    /// The automatic top of the colour bar: the 99.9th percentile (nearest rank) of the positive
    /// values above the horizon (the largest channel for `Rgb`, the luminance otherwise), so that
    /// at most one value in a thousand, such as a specular spike at theta_h = 0, is shown at the
    /// top colour and the rest are not saturated; 1 if no value is positive.
    pub fn auto_top(image: &Image, above: &[bool], colormap: ColorMap) -> f64 {
        let mut v: Vec<f64> = image
            .data
            .iter()
            .zip(above)
            .filter(|(_, a)| **a)
            .map(|(c, _)| colormap.value(*c))
            .filter(|v| v.is_finite() && *v > 0.0)
            .collect();
        if v.is_empty() {
            return 1.0;
        }
        v.sort_by(f64::total_cmp);
        let rank = ((1.0 - AUTO_TOP_ABOVE) * v.len() as f64).ceil() as usize;
        v[rank.clamp(1, v.len()) - 1]
    }

    /// The largest finite value above the horizon.
    pub fn data_max(&self) -> f64 {
        self.image
            .data
            .iter()
            .zip(self.above)
            .filter(|(_, a)| **a)
            .map(|(c, _)| self.colormap.value(*c))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max)
    }

    /// Where `v` falls on the logarithmic scale, 0 (bottom) to 1 (top).
    fn log_position(&self, v: f64, decades: f64) -> f64 {
        if !(v > 0.0) {
            return 0.0;
        }
        ((v / self.top).log10() / decades + 1.0).clamp(0.0, 1.0)
    }

    /// The colour of a pixel of linear value `c`.
    pub fn color(&self, c: [f32; 3]) -> [u8; 3] {
        let top = self.top as f32;
        match (self.colormap, self.scale) {
            (ColorMap::Rgb, SliceScale::Linear(tm)) => {
                tm.apply(c.map(|v| v / top)).map(|v| code(linear_to_srgb(v) as f64))
            }
            (ColorMap::Rgb, SliceScale::Log(d)) => c.map(|v| code(self.log_position(v as f64, d))),
            (m, SliceScale::Linear(tm)) => {
                let x = (m.value(c) / self.top) as f32;
                m.at(tm.apply([x; 3])[0] as f64)
            }
            (m, SliceScale::Log(d)) => m.at(self.log_position(m.value(c), d)),
        }
    }

    /// The value at height `q` of the colour bar (0 bottom, 1 top).
    fn bar_value(&self, q: f64) -> f64 {
        match self.scale {
            SliceScale::Linear(_) => q * self.top,
            SliceScale::Log(d) => self.top * 10f64.powf(-d * (1.0 - q)),
        }
    }

    /// The height on the colour bar of the value `v` (0 bottom, 1 top).
    fn bar_position(&self, v: f64) -> f64 {
        match self.scale {
            SliceScale::Linear(_) => (v / self.top).clamp(0.0, 1.0),
            SliceScale::Log(d) => self.log_position(v, d),
        }
    }

    /// The labelled values of the colour bar, the top first: nice steps from 0 (linear) or the
    /// powers of ten (logarithmic) within the bar.
    fn ticks(&self) -> Vec<f64> {
        let mut t = vec![self.top];
        match self.scale {
            SliceScale::Linear(_) => {
                let step = nice_step(self.top, 4);
                let mut k = 0.0;
                while k * step <= self.top * (1.0 + 1e-9) {
                    t.push(k * step);
                    k += 1.0;
                }
            }
            SliceScale::Log(d) => {
                let bottom = self.top * 10f64.powf(-d);
                let mut p = self.top.log10().floor() as i32;
                while 10f64.powi(p) >= bottom * (1.0 - 1e-9) && t.len() < 40 {
                    t.push(10f64.powi(p));
                    p -= 1;
                }
            }
        }
        t
    }

    /// The picture as a raster.
    pub fn render(&self) -> Raster {
        let (w, h) = (self.image.width, self.image.height);
        let (ml, mt, mb) = (44usize, 34usize, 34usize);
        let (gap, bar_w) = (14usize, 16usize);
        let ink = [230, 230, 230];
        let bg = [24, 24, 24];
        let ticks = self.ticks();
        let labels: Vec<String> =
            ticks.iter().enumerate().map(|(i, v)| if i == 0 { fmt_sig(*v) } else { fmt_value(*v) }).collect();
        let header = if self.colormap == ColorMap::Rgb { "f" } else { "lum(f)" };
        let max_note = format!("max {}", fmt_sig(self.data_max()));
        let label_w = labels.iter().map(|l| font::text_width(l, 1)).max().unwrap_or(0);
        let mr = (gap + bar_w + 7 + label_w + 8).max(gap + font::text_width(&max_note, 1) + 8);
        let mut r = Raster::new(ml + w + mr, mt + h + mb, bg);
        for y in 0..h {
            for x in 0..w {
                if self.above.get(y * w + x).copied().unwrap_or(false) {
                    r.data[(mt + y) * r.width + ml + x] = self.color(self.image.get(x, y));
                }
            }
        }
        // The colour bar, top to bottom, with its ticks and values.
        let bar_x = ml + w + gap;
        for row in 0..h {
            let v = self.bar_value(1.0 - (row as f64 + 0.5) / h as f64) as f32;
            let c = self.color([v; 3]);
            for x in bar_x..bar_x + bar_w {
                r.data[(mt + row) * r.width + x] = c;
            }
        }
        let mut placed = Placer::default();
        for (v, label) in ticks.iter().zip(&labels) {
            let y = mt as f64 + (1.0 - self.bar_position(*v)) * (h as f64 - 1.0);
            let b = Placer::text_box((bar_x + bar_w + 7) as f64, (y - 3.0).round(), label, 1, Anchor::Start);
            if placed.collides(b, 5.0) {
                continue;
            }
            placed.add(b);
            r.fill_rect((bar_x + bar_w) as i64, y.round() as i64, 4, 1, ink);
            r.text(label, b[0] as i64, b[1] as i64, 1, ink);
        }
        r.text(header, bar_x as i64, mt as i64 - 14, 1, ink);
        r.text(&max_note, bar_x as i64, (mt + h) as i64 + 4, 1, ink);
        // The axes.
        r.text(&font::fit_text(self.title, r.width - 4, 1), 2, 6, 1, ink);
        let y_axis = (mt + h) as i64;
        for (i, label) in ["0", "45", "90"].iter().enumerate() {
            let x = ml as i64 + (i * w / 2) as i64 - font::text_width(label, 1) as i64 / 2;
            r.text(label, x, y_axis + 4, 1, ink);
            let y = y_axis - (i * h / 2) as i64 - 4;
            r.text(label, ml as i64 - 6 - font::text_width(label, 1) as i64, y, 1, ink);
        }
        let xl = "theta_h (degrees)";
        r.text(xl, (ml + w / 2) as i64 - font::text_width(xl, 1) as i64 / 2, y_axis + 18, 1, ink);
        r.text("theta_d", 2, mt as i64 - 14, 1, ink);
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use brdfkit::material::MaterialDesc;

    fn bsdf(json: &str) -> Bsdf {
        MaterialDesc::from_json_str(json).unwrap().build().unwrap()
    }

    fn luma(c: [u8; 3]) -> f64 {
        0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64
    }

    #[test]
    fn rusinkiewicz_half_vector_is_where_it_should_be() {
        let (wi, wo) = rusinkiewicz(0.3, 0.7, 1.1);
        let h = (wi + wo).normalize();
        assert!((h - Vec3::new(0.3f64.sin(), 0.0, 0.3f64.cos())).length() < 1e-12);
        assert!((wi.dot(h) - 0.7f64.cos()).abs() < 1e-12);
    }

    #[test]
    fn lambertian_slice_is_flat() {
        let b = bsdf(r#"{"type":"lambertian","reflectance":0.5}"#);
        let img = slice_image(&b, 16, PI / 2.0);
        let lit: Vec<f32> = img.data.iter().map(|p| p[0]).filter(|v| *v > 0.0).collect();
        assert!(lit.len() > 100 && lit.iter().all(|v| (*v as f64 - 0.5 / PI).abs() < 1e-6));
        assert!(slice_above(16, PI / 2.0).iter().all(|a| *a), "at phi_d = 90° every pair is above");
        let above = slice_above(16, 0.0);
        assert!(above.iter().any(|a| !a) && above.iter().any(|a| *a));
        let img0 = slice_image(&b, 16, 0.0);
        for (p, a) in img0.data.iter().zip(&above) {
            assert_eq!(*a, p[0] > 0.0);
        }
    }

    #[test]
    fn colour_maps_match_matplotlib_and_grow_in_lightness() {
        // matplotlib's tables at 0, 128/255 and 1.
        let close = |a: [u8; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (*x as f64 / 255.0 - y).abs() < 0.02);
        assert!(close(ColorMap::Viridis.at(0.0), [0.267004, 0.004874, 0.329415]));
        assert!(close(ColorMap::Viridis.at(128.0 / 255.0), [0.127568, 0.566949, 0.550556]));
        assert!(close(ColorMap::Viridis.at(1.0), [0.993248, 0.906157, 0.143936]));
        assert!(close(ColorMap::Inferno.at(0.0), [0.001462, 0.000466, 0.013866]));
        assert!(close(ColorMap::Inferno.at(128.0 / 255.0), [0.735683, 0.215906, 0.330245]));
        assert!(close(ColorMap::Inferno.at(1.0), [0.988362, 0.998364, 0.644924]));
        for m in [ColorMap::Grey, ColorMap::Viridis, ColorMap::Inferno] {
            let l: Vec<f64> = (0..=50).map(|k| luma(m.at(k as f64 / 50.0))).collect();
            assert!(l.windows(2).all(|w| w[1] >= w[0] - 0.5), "{m:?}: {l:?}");
        }
        for n in ColorMap::NAMES {
            assert!(ColorMap::from_name(n).is_some());
        }
        assert_eq!(ColorMap::from_name("gray"), Some(ColorMap::Grey));
        assert_eq!(fmt_sig(1.8734), "1.87");
        assert_eq!(fmt_sig(0.012345), "0.0123");
        assert_eq!(fmt_sig(123.4), "123");
    }

    /// A slice whose values rise across: v = x + 1 at column x, with one spike.
    fn ramp() -> (Image, Vec<bool>) {
        let mut img = Image::new(100, 10);
        for y in 0..10 {
            for x in 0..100 {
                img.set(x, y, [(x + 1) as f32; 3]);
            }
        }
        img.set(5, 5, [1e6; 3]);
        (img, vec![true; 1000])
    }

    #[test]
    fn the_automatic_top_ignores_a_spike_and_saturates_almost_nothing() {
        let (img, above) = ramp();
        let top = SlicePicture::auto_top(&img, &above, ColorMap::Grey);
        assert!((99.0..=100.0).contains(&top), "{top}");
        let pic = SlicePicture {
            image: &img,
            above: &above,
            colormap: ColorMap::Grey,
            scale: SliceScale::Linear(ToneMap::Clamp),
            top,
            title: "t",
        };
        let white = img.data.iter().filter(|c| pic.color(**c)[0] == 255).count();
        assert!(white <= 12, "{white} of 1000 at the top colour");
        assert_eq!(pic.data_max(), 1e6);
        assert_eq!(SlicePicture::auto_top(&Image::new(4, 4), &[true; 16], ColorMap::Rgb), 1.0);
    }

    #[test]
    fn the_colour_bar_stands_beside_the_image_and_runs_dark_to_light() {
        let (img, above) = ramp();
        for scale in [SliceScale::Linear(ToneMap::Clamp), SliceScale::Log(3.0)] {
            let pic =
                SlicePicture { image: &img, above: &above, colormap: ColorMap::Grey, scale, top: 100.0, title: "t" };
            let r = pic.render();
            assert!(r.width >= 44 + 100 + 14 + 16 + 20, "{}", r.width);
            let x = 44 + 100 + 14 + 8;
            let col: Vec<f64> = (34..44).map(|y| luma(r.get(x, y))).collect();
            assert!(col.windows(2).all(|w| w[1] <= w[0]), "{scale:?}: {col:?}");
            assert!(col[0] > 240.0 && *col.last().unwrap() < 30.0, "{col:?}");
            assert_eq!(pic.ticks()[0], 100.0);
        }
        let log = SlicePicture {
            image: &img,
            above: &above,
            colormap: ColorMap::Viridis,
            scale: SliceScale::Log(2.0),
            top: 100.0,
            title: "t",
        };
        assert_eq!(log.ticks(), vec![100.0, 100.0, 10.0, 1.0]);
        let near = |a: [u8; 3], b: [u8; 3]| a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= 1);
        // One decade below the top is half way up two decades.
        assert!(near(log.color([10.0; 3]), ColorMap::Viridis.at(0.5)));
        let lin = SlicePicture { scale: SliceScale::Linear(ToneMap::Clamp), ..log };
        assert_eq!(lin.ticks(), vec![100.0, 0.0, 25.0, 50.0, 75.0, 100.0]);
        assert!(near(lin.color([50.0; 3]), ColorMap::Viridis.at(0.5)));
    }
}

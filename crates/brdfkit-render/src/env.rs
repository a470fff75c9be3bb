//! Latitude-longitude environment maps: bilinear lookup, importance sampling by luminance, and
//! the built-in procedural "studio".
//!
//! Orientation is that of Mitsuba 3's `envmap` emitter with an identity `to_world`, checked
//! against Mitsuba numerically (see the tests and `tools/mitsuba/`): a world direction
//! d = (x, y, z) has texture coordinates
//!   u = atan2(x, -z) / (2 pi)  (wrapped to [0, 1)),   v = acos(y) / pi,
//! so +Y is the top row, -Z the left and right edges (u = 0), +Z the middle column (u = 1/2) and
//! +X a quarter of the way across. Bilinear lookup places pixel column i at u = (i + 1/2) / W,
//! wrapping around, and row j at v = j / (H - 1), the first and last rows on the poles.
//!
//! Sampling draws one of the W x (H - 1) cells between pixel centres with probability
//! proportional to its mean corner luminance times the solid angle of the cell, then a point
//! uniformly in (u, v) within the cell: a row from an alias table over the rows, then a cell from
//! that row's alias table (Walker 1977; Vose 1991), so that the tables of the bright rows, where
//! most samples go, stay in cache.

use crate::Error;
use crate::image::Image;
use brdfkit::{Rgb, Vec2, Vec3};
use std::f64::consts::PI;
use std::path::Path;

/// One pixel of the map, with the sampling density of the cell whose top-left corner it is
/// (stored together: a lookup reads both from the same cache line).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(16))]
pub(crate) struct Texel {
    pub(crate) rgb: [f32; 3],
    /// Density in (u, v) of the cell spanning this texel and the next one right and down
    /// (integrating to 1 over the unit square); 0 on the last row.
    pub(crate) pdf: f32,
}

/// An entry of an alias table: the probability of keeping this entry, else its alias.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Alias {
    pub(crate) p: f32,
    pub(crate) alias: u32,
}

/// A latitude-longitude environment map with its sampling distribution.
#[derive(Clone, Debug)]
pub struct EnvMap {
    pub(crate) width: usize,
    pub(crate) height: usize,
    /// Pixels, row-major, with one extra column (a copy of column 0) for wrapping.
    pub(crate) texels: Vec<Texel>,
    /// Alias table over the H - 1 rows of cells.
    pub(crate) rows: Vec<Alias>,
    /// One alias table over the W cells of each row, row after row.
    pub(crate) cols: Vec<Alias>,
    name: String,
}

/// Rec. 709 luminance.
#[inline]
fn lum(c: [f32; 3]) -> f64 {
    0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64
}

/// Pick an entry of an alias table with `u` in [0, 1); returns it and `u` remapped to [0, 1).
#[inline]
fn alias_pick(table: &[Alias], u: f64) -> (usize, f64) {
    let n = table.len();
    let s = u * n as f64;
    let idx = (s as usize).min(n - 1);
    let frac = s - idx as f64;
    let Alias { p, alias: a } = table[idx];
    let p = p as f64;
    if frac < p { (idx, frac / p) } else { (a as usize, ((frac - p) / (1.0 - p)).clamp(0.0, 1.0)) }
}

impl EnvMap {
    /// Build from a lat-long image (width = 2 x height). `name` is used in messages.
    pub fn from_image(image: &Image, name: &str) -> Result<EnvMap, Error> {
        let (w, h) = (image.width, image.height);
        if w == 0 || h == 0 {
            return Err(Error::new(format!("environment '{name}' has no pixels")));
        }
        if w != 2 * h {
            return Err(Error::new(format!(
                "environment '{name}' is {w}x{h}: a latitude-longitude map must be twice as wide as high"
            )));
        }
        if h < 2 {
            return Err(Error::new(format!("environment '{name}' must be at least 4x2 pixels")));
        }
        if let Some(i) = image.data.iter().position(|p| p.iter().any(|v| !v.is_finite() || *v < 0.0)) {
            return Err(Error::new(format!(
                "environment '{name}' has a negative or non-finite pixel at x={}, y={}",
                i % w,
                i / w
            )));
        }
        let stride = w + 1;
        let mut texels = Vec::with_capacity(stride * h);
        for y in 0..h {
            let row = &image.data[y * w..(y + 1) * w];
            texels.extend(row.iter().map(|&rgb| Texel { rgb, pdf: 0.0 }));
            texels.push(Texel { rgb: row[0], pdf: 0.0 });
        }
        // Cell (i, j) spans columns i..i+1 (wrapping) and rows j..j+1 of pixel centres; its
        // weight is its mean corner luminance times its solid angle (up to 2 pi / W).
        let nrows = h - 1;
        let mut weights = vec![0.0f64; w * nrows];
        let mut row_sums = vec![0.0f64; nrows];
        for j in 0..nrows {
            let (c0, c1) = ((PI * j as f64 / nrows as f64).cos(), (PI * (j + 1) as f64 / nrows as f64).cos());
            let solid = c0 - c1;
            for i in 0..w {
                let l = lum(texels[j * stride + i].rgb)
                    + lum(texels[j * stride + i + 1].rgb)
                    + lum(texels[(j + 1) * stride + i].rgb)
                    + lum(texels[(j + 1) * stride + i + 1].rgb);
                weights[j * w + i] = 0.25 * l * solid;
            }
            row_sums[j] = weights[j * w..(j + 1) * w].iter().sum();
        }
        let total: f64 = row_sums.iter().sum();
        if !(total > 0.0) {
            return Err(Error::new(format!("environment '{name}' is black everywhere")));
        }
        let n = weights.len() as f64;
        for j in 0..nrows {
            for i in 0..w {
                texels[j * stride + i].pdf = (weights[j * w + i] / total * n) as f32;
            }
        }
        let rows = build_alias(&row_sums);
        let mut cols = Vec::with_capacity(w * nrows);
        for j in 0..nrows {
            cols.extend(build_alias(&weights[j * w..(j + 1) * w]));
        }
        Ok(EnvMap { width: w, height: h, texels, rows, cols, name: name.to_string() })
    }

    /// Read a lat-long OpenEXR file.
    pub fn from_exr(path: &Path) -> Result<EnvMap, Error> {
        let img = Image::read_exr(path)?;
        EnvMap::from_image(&img, &path.display().to_string())
    }

    /// A constant environment of radiance `c` everywhere.
    pub fn constant(c: Rgb) -> EnvMap {
        let px = [c[0] as f32, c[1] as f32, c[2] as f32];
        EnvMap::from_image(&Image::filled(64, 32, px), "constant").expect("a constant positive environment")
    }

    /// The built-in procedural studio: a dim grey room, lighter above, with a large soft key
    /// light high on the camera's left, a fill light on the right and a strip light behind.
    /// `height` is the resolution of the map (width = 2 x height).
    pub fn studio(height: usize) -> EnvMap {
        let img = studio_image(height.max(8));
        EnvMap::from_image(&img, "studio").expect("the studio environment is valid")
    }

    /// The name given when the map was built (a file path, "studio" or "constant").
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Texture coordinates (u, v) of a unit world direction. Computed in single precision, a
    /// few 1e-7 of a turn, far below a pixel of any map.
    #[inline]
    pub fn direction_to_uv(d: Vec3) -> (f64, f64) {
        let mut u = (d.x as f32).atan2(-d.z as f32) as f64 * (0.5 / PI);
        if u < 0.0 {
            u += 1.0;
        }
        if u >= 1.0 {
            u -= 1.0;
        }
        (u, (d.y.clamp(-1.0, 1.0) as f32).acos() as f64 / PI)
    }

    /// The unit world direction at texture coordinates (u, v).
    #[inline]
    pub fn uv_to_direction(u: f64, v: f64) -> Vec3 {
        let (st, ct) = (v * PI).sin_cos();
        let (sp, cp) = (u * 2.0 * PI).sin_cos();
        Vec3::new(st * sp, ct, -st * cp)
    }

    /// The bilinear interpolation in cell (`i`, `j`) at fractions (`fx`, `fy`), and the cell's
    /// density in (u, v).
    #[inline]
    fn bilerp(&self, i: usize, j: usize, fx: f32, fy: f32) -> (Rgb, f64) {
        let stride = self.width + 1;
        let k = j * stride + i;
        let (a, b, c, e) =
            (&self.texels[k], &self.texels[k + 1], &self.texels[k + stride], &self.texels[k + stride + 1]);
        let out: [f64; 3] = std::array::from_fn(|ch| {
            let top = a.rgb[ch] + (b.rgb[ch] - a.rgb[ch]) * fx;
            let bot = c.rgb[ch] + (e.rgb[ch] - c.rgb[ch]) * fx;
            (top + (bot - top) * fy) as f64
        });
        (Rgb(out), a.pdf as f64)
    }

    /// The cell containing (u, v) and the fractions within it.
    #[inline]
    fn locate(&self, u: f64, v: f64) -> (usize, usize, f32, f32) {
        let w = self.width;
        let mut x = u * w as f64 - 0.5;
        if x < 0.0 {
            x += w as f64;
        }
        let y = v * (self.height - 1) as f64;
        let i = (x as usize).min(w - 1);
        let j = (y as usize).min(self.height - 2);
        (i, j, (x - i as f64).clamp(0.0, 1.0) as f32, (y - j as f64).clamp(0.0, 1.0) as f32)
    }

    /// Radiance arriving from world direction `d` (unit), looked up bilinearly.
    #[inline]
    pub fn eval(&self, d: Vec3) -> Rgb {
        let (u, v) = EnvMap::direction_to_uv(d);
        self.lookup(u, v)
    }

    /// Bilinear lookup at texture coordinates.
    #[inline]
    pub fn lookup(&self, u: f64, v: f64) -> Rgb {
        let (i, j, fx, fy) = self.locate(u, v);
        self.bilerp(i, j, fx, fy).0
    }

    /// Radiance from direction `d` (unit) and the solid-angle density with which `sample`
    /// returns it, together (one coordinate conversion, one memory access).
    #[inline]
    pub fn eval_pdf(&self, d: Vec3) -> (Rgb, f64) {
        let (u, v) = EnvMap::direction_to_uv(d);
        let (i, j, fx, fy) = self.locate(u, v);
        let (l, p) = self.bilerp(i, j, fx, fy);
        let sin_t = (1.0 - d.y * d.y).max(0.0).sqrt();
        (l, if sin_t > 0.0 { p / (2.0 * PI * PI * sin_t) } else { 0.0 })
    }

    /// Solid-angle density with which `sample` returns direction `d` (unit).
    #[inline]
    pub fn pdf(&self, d: Vec3) -> f64 {
        self.eval_pdf(d).1
    }

    /// Sample a direction with density roughly proportional to the luminance arriving from it.
    /// Returns the direction, its radiance and its solid-angle density.
    #[inline]
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, Rgb, f64)> {
        let w = self.width;
        let nrows = self.height - 1;
        let (j, r) = alias_pick(&self.rows, u.x);
        let (i, fx) = alias_pick(&self.cols[j * w..(j + 1) * w], r);
        let fy = u.y;
        let mut uu = (i as f64 + 0.5 + fx) / w as f64;
        if uu >= 1.0 {
            uu -= 1.0;
        }
        let vv = (j as f64 + fy) / nrows as f64;
        // Single-precision trigonometry, as in `direction_to_uv`; the direction is renormalised.
        let (st, ct) = ((vv * PI) as f32).sin_cos();
        let (sp, cp) = ((uu * 2.0 * PI) as f32).sin_cos();
        let (st, ct, sp, cp) = (st as f64, ct as f64, sp as f64, cp as f64);
        if !(st > 0.0) {
            return None;
        }
        let d = Vec3::new(st * sp, ct, -st * cp).normalize();
        let (l, p) = self.bilerp(i, j, fx as f32, fy as f32);
        let pdf = p / (2.0 * PI * PI * st);
        if !(pdf > 0.0) {
            return None;
        }
        Some((d, l, pdf))
    }
}

/// Vose's stable construction of Walker's alias table.
fn build_alias(weights: &[f64]) -> Vec<Alias> {
    let n = weights.len();
    let total: f64 = weights.iter().sum();
    if !(total > 0.0) {
        // Never selected; any valid table will do.
        return (0..n).map(|i| Alias { p: 1.0, alias: i as u32 }).collect();
    }
    let mut scaled: Vec<f64> = weights.iter().map(|w| w / total * n as f64).collect();
    let mut table = vec![Alias { p: 1.0, alias: 0 }; n];
    let (mut small, mut large): (Vec<usize>, Vec<usize>) = (0..n).partition(|&i| scaled[i] < 1.0);
    while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
        small.pop();
        table[s] = Alias { p: scaled[s] as f32, alias: l as u32 };
        scaled[l] = (scaled[l] + scaled[s]) - 1.0;
        if scaled[l] < 1.0 {
            large.pop();
            small.push(l);
        }
    }
    for i in large.into_iter().chain(small) {
        table[i] = Alias { p: 1.0, alias: i as u32 };
    }
    table
}

/// The studio environment as an image.
fn studio_image(h: usize) -> Image {
    let w = 2 * h;
    let mut img = Image::new(w, h);
    // Soft rectangular lights: (centre direction, half-extents in radians (azimuth, elevation),
    // radiance).
    let lights: [(Vec3, f64, f64, [f64; 3]); 3] = [
        (Vec3::new(-0.55, 0.65, 0.52).normalize(), 0.42, 0.30, [9.0, 8.6, 8.0]),
        (Vec3::new(0.85, 0.15, 0.5).normalize(), 0.22, 0.45, [2.2, 2.4, 2.6]),
        (Vec3::new(0.2, 0.35, -0.9).normalize(), 0.60, 0.08, [6.0, 6.0, 6.0]),
    ];
    for y in 0..h {
        for x in 0..w {
            let u = (x as f64 + 0.5) / w as f64;
            let v = y as f64 / (h - 1) as f64;
            let d = EnvMap::uv_to_direction(u, v);
            // Background: a floor of dark grey, walls rising to a lighter ceiling.
            let t = 0.5 * (d.y + 1.0);
            let base = if d.y < 0.0 { 0.05 + 0.06 * t } else { 0.11 + 0.27 * t * t };
            let mut c = [base, base, base * 1.05];
            for (centre, ha, he, rad) in lights {
                // Local coordinates of d about the light's centre.
                let up = Vec3::Y;
                let right = up.cross(centre).normalize();
                let top = centre.cross(right);
                let cos_c = d.dot(centre);
                if cos_c <= 0.0 {
                    continue;
                }
                let a = d.dot(right).atan2(cos_c);
                let e = d.dot(top).atan2(cos_c);
                // Smooth edges (a smoothstep over 15% of the extent).
                let edge = |q: f64, half: f64| {
                    let s = ((half - q.abs()) / (0.15 * half)).clamp(0.0, 1.0);
                    s * s * (3.0 - 2.0 * s)
                };
                let k = edge(a, ha) * edge(e, he);
                for ch in 0..3 {
                    c[ch] += k * rad[ch];
                }
            }
            img.set(x, y, c.map(|v| v as f32));
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;
    use brdfkit::sampling::Sampler;

    #[test]
    fn uv_direction_round_trip() {
        let mut s = Sampler::new(1, 1);
        for _ in 0..1000 {
            let (u, v) = (s.next_1d(), 0.001 + 0.998 * s.next_1d());
            let d = EnvMap::uv_to_direction(u, v);
            let (u2, v2) = EnvMap::direction_to_uv(d);
            let du = (u - u2).abs();
            assert!(du.min(1.0 - du) < 1e-6 && (v - v2).abs() < 1e-6);
        }
        // The landmarks of the orientation.
        assert!((EnvMap::uv_to_direction(0.5, 0.5) - Vec3::Z).length() < 1e-12);
        assert!((EnvMap::uv_to_direction(0.25, 0.5) - Vec3::X).length() < 1e-12);
        assert!((EnvMap::uv_to_direction(0.0, 0.0) - Vec3::Y).length() < 1e-12);
    }

    #[test]
    fn pdf_integrates_to_one_and_matches_sampling() {
        let env = EnvMap::studio(32);
        // Integrate the pdf over the sphere on a fine (u, v) grid aligned with the 64 x 31 cells.
        let (nu, nv) = (512, 248);
        let mut sum = 0.0;
        for j in 0..nv {
            for i in 0..nu {
                let (u, v) = ((i as f64 + 0.5) / nu as f64, (j as f64 + 0.5) / nv as f64);
                let d = EnvMap::uv_to_direction(u, v);
                sum += env.pdf(d) * (v * PI).sin() * 2.0 * PI * PI / (nu * nv) as f64;
            }
        }
        assert!((sum - 1.0).abs() < 1e-6, "{sum}");
        // Sampled directions report the density that pdf() gives them, and the radiance of eval().
        let mut s = Sampler::new(2, 3);
        for _ in 0..2000 {
            let (d, l, p) = env.sample(s.next_2d()).unwrap();
            assert!((d.length() - 1.0).abs() < 1e-9);
            let p2 = env.pdf(d);
            assert!((p - p2).abs() <= 1e-6 * p.max(1.0), "{p} {p2}");
            assert!((l - env.eval(d)).max_component().abs() < 1e-4);
        }
        // An estimator of the integral of luminance by sampling agrees with quadrature.
        let mut est = 0.0;
        let n = 200_000;
        for _ in 0..n {
            let (_, l, p) = env.sample(s.next_2d()).unwrap();
            est += l.luminance() / p;
        }
        est /= n as f64;
        let mut quad = 0.0;
        for j in 0..nv {
            for i in 0..nu {
                let (u, v) = ((i as f64 + 0.5) / nu as f64, (j as f64 + 0.5) / nv as f64);
                quad += env.lookup(u, v).luminance() * (v * PI).sin() * 2.0 * PI * PI / (nu * nv) as f64;
            }
        }
        assert!((est / quad - 1.0).abs() < 0.01, "{est} vs {quad}");
    }

    #[test]
    fn bad_maps_are_rejected() {
        assert!(EnvMap::from_image(&Image::new(6, 4), "x").unwrap_err().to_string().contains("twice as wide"));
        assert!(EnvMap::from_image(&Image::new(0, 0), "x").is_err());
        assert!(EnvMap::from_image(&Image::new(8, 4), "x").unwrap_err().to_string().contains("black"));
        let mut img = Image::filled(8, 4, [1.0; 3]);
        img.set(3, 2, [f32::NAN, 0.0, 0.0]);
        assert!(EnvMap::from_image(&img, "x").unwrap_err().to_string().contains("x=3, y=2"));
    }

    #[test]
    fn constant_map_is_constant() {
        let env = EnvMap::constant(Rgb::new(0.5, 1.0, 2.0));
        let mut s = Sampler::new(5, 5);
        for _ in 0..100 {
            let d = brdfkit::sampling::sample_uniform_sphere(s.next_2d());
            if d.y.abs() > 0.9 {
                continue;
            }
            let l = env.eval(d);
            assert!((l - Rgb::new(0.5, 1.0, 2.0)).max_component().abs() < 1e-6);
            // Uniform over the sphere up to the sin(theta) discretisation.
            let p = env.pdf(d) * 4.0 * PI;
            assert!(p > 0.5 && p < 2.0, "{p}");
        }
    }
}

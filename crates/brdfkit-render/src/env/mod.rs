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
//!
//! The files: `alias.rs` builds the alias tables, `lanes.rs` holds the lookups and the sampling,
//! written once over any number type (the scalar methods here are their one-lane
//! instantiation), `studio.rs` the procedural studio, `table.rs` the memory maps (memmap2, huge pages) of the tables.

mod alias;
mod lanes;
mod studio;
mod table;

pub use lanes::EnvSample;

use crate::Error;
use crate::image::Image;
use alias::{Alias, AliasScratch, CELL_P_UNIT, CellAlias, build_alias_into, realised, sum};
use brdfkit::{Rgb, Vec2, Vec3};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::Path;
use table::Table;

/// One pixel of the map: its RGB radiance, and (at [`PDF`]) the sampling density of the cell
/// whose top-left corner it is, in (u, v), integrating to 1 over the unit square (0 on the last
/// row). Stored together, so that a lookup reads both from the same cache line.
pub(crate) type Texel = [f32; 4];

/// Where a texel keeps its cell's density.
pub(crate) const PDF: usize = 3;

/// Largest number of pixels of a map: the texel table (four floats a pixel, one extra column)
/// must be indexable by the 32-bit signed offsets of the SIMD gathers.
pub const MAX_PIXELS: usize = 1 << 29;

/// The linear value that `EnvMap::auto_exposure` gives the map's mean luminance.
pub const AUTO_EXPOSURE_KEY: f64 = 0.18;

/// Widest map whose columns a cell's alias entry can name.
pub const MAX_WIDTH: usize = 1 << 16;

/// A latitude-longitude environment map with its sampling distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMap {
    pub(crate) width: usize,
    pub(crate) height: usize,
    /// Pixels, row-major, with one extra column (a copy of column 0) for wrapping.
    pub(crate) texels: Table<Texel>,
    /// The alias table over the H - 1 rows of cells: the probability of keeping each row, and
    /// its alias.
    pub(crate) row_p: Vec<f32>,
    pub(crate) row_alias: Vec<u32>,
    /// One alias table over the W cells of each row, row after row (`CellAlias` bits).
    pub(crate) cols: Table<u32>,
    /// The mean luminance over the sphere of directions (solid-angle weighted).
    mean_luminance: f64,
    name: String,
}

/// The luminances of a row of texels.
pub(crate) fn luminances(t: &[Texel], l: &mut [f32]) {
    for (l, t) in l.iter_mut().zip(t) {
        *l = lum(t) as f32;
    }
}

/// Rec. 709 luminance.
#[inline]
fn lum(c: &Texel) -> f64 {
    0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64
}

/// The size checks of a lat-long map.
pub(crate) fn check_size(w: usize, h: usize, name: &str) -> Result<(), Error> {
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
    if w > MAX_WIDTH || (w + 1) * h > MAX_PIXELS {
        return Err(Error::new(format!(
            "environment '{name}' is {w}x{h} pixels, more than the {} supported",
            MAX_PIXELS
        )));
    }
    Ok(())
}

impl EnvMap {
    /// Build from a lat-long image (width = 2 x height). `name` is used in messages.
    pub fn from_image(image: &Image, name: &str) -> Result<EnvMap, Error> {
        let (w, h) = (image.width, image.height);
        check_size(w, h, name)?;
        if let Some(i) = image.data.iter().position(|p| p.iter().any(|v| !v.is_finite() || *v < 0.0)) {
            return Err(Error::new(format!(
                "environment '{name}' has a negative or non-finite pixel at x={}, y={}",
                i % w,
                i / w
            )));
        }
        let stride = w + 1;
        let mut texels: Table<Texel> = Table::zeroed(stride * h);
        texels.par_chunks_mut(stride).zip(image.data.par_chunks(w)).for_each(|(t, row)| {
            for (t, &[r, g, b]) in t.iter_mut().zip(row) {
                *t = [r, g, b, 0.0];
            }
            t[w] = t[0];
        });
        let mut lums = vec![0.0f32; stride * h];
        lums.par_chunks_mut(stride).zip(texels.par_chunks(stride)).for_each(|(l, t)| luminances(t, l));
        EnvMap::from_texels(texels, lums, w, h, name)
    }

    /// Build the sampling tables over texels laid out as in `EnvMap::texels` (the wrapping
    /// column filled in, radiance finite and non-negative), rows in parallel.
    /// `lums` are the texels' luminances, in single precision: the weights only shape the
    /// sampling distribution, whose densities are computed from the tables themselves.
    fn from_texels(mut texels: Table<Texel>, lums: Vec<f32>, w: usize, h: usize, name: &str) -> Result<EnvMap, Error> {
        let stride = w + 1;
        let nrows = h - 1;
        // Cell (i, j) spans columns i..i+1 (wrapping) and rows j..j+1 of pixel centres; its
        // weight is its mean corner luminance times its solid angle (up to 2 pi / W).
        let cell_weights = |j: usize, out: &mut Vec<f64>| -> f64 {
            let (c0, c1) = ((PI * j as f64 / nrows as f64).cos(), (PI * (j + 1) as f64 / nrows as f64).cos());
            let solid = c0 - c1;
            let (top, bot) = (&lums[j * stride..(j + 1) * stride], &lums[(j + 1) * stride..(j + 2) * stride]);
            out.clear();
            out.extend((0..w).map(|i| 0.25 * ((top[i] + top[i + 1]) as f64 + (bot[i] + bot[i + 1]) as f64) * solid));
            sum(out)
        };
        // The row sums, then (once the total is known) each row's densities and alias table,
        // rows in parallel.
        let row_sums: Vec<f64> =
            (0..nrows).into_par_iter().map_init(Vec::new, |scratch, j| cell_weights(j, scratch)).collect();
        let total = sum(&row_sums);
        if !(total > 0.0) {
            return Err(Error::new(format!("environment '{name}' is black everywhere")));
        }
        // Each texel's density is the probability with which the two tables pick its cell
        // (the tables' probabilities are rounded, so that of a cell differs from its share of
        // the weight by a few 1e-5 of the row's mean), over the cell's area in (u, v).
        let mut rows = vec![Alias { p: 1.0, alias: 0 }; nrows];
        build_alias_into(&row_sums, &mut rows, None, &mut AliasScratch::default());
        let mut row_p = Vec::new();
        realised(nrows, |j| (rows[j].p as f64, rows[j].alias as usize), &mut row_p);
        let cells = (w * nrows) as f64;
        let mut cols: Table<u32> = Table::zeroed(w * nrows);
        texels.par_chunks_mut(stride).zip(cols.par_chunks_mut(w)).enumerate().for_each_init(
            || (Vec::new(), AliasScratch::default(), vec![Alias { p: 1.0, alias: 0 }; w], Vec::new()),
            |(weights, aux, table, prob), (j, (t, crow))| {
                cell_weights(j, weights);
                build_alias_into(weights, table, Some(CELL_P_UNIT), aux);
                for (c, a) in crow.iter_mut().zip(table.iter()) {
                    *c = CellAlias::new(a.p as f64, a.alias).0;
                }
                realised(w, |i| (CellAlias(crow[i]).p(), CellAlias(crow[i]).alias()), prob);
                for (t, p) in t.iter_mut().zip(prob.iter()) {
                    t[PDF] = (p * row_p[j] * cells) as f32;
                }
            },
        );
        Ok(EnvMap {
            width: w,
            height: h,
            texels,
            row_p: rows.iter().map(|a| a.p).collect(),
            row_alias: rows.iter().map(|a| a.alias).collect(),
            cols,
            // The weights sum luminance x (c0 - c1); a cell's solid angle is (c0 - c1) 2 pi / W.
            mean_luminance: total * (2.0 * PI / w as f64) / (4.0 * PI),
            name: name.to_string(),
        })
    }

    /// Read a lat-long OpenEXR file (the RGB channels of its first layer that has them, largest
    /// resolution level; negative values read as zero) with the `exr` crate's reader.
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
        let img = studio::studio_image(height.max(8));
        EnvMap::from_image(&img, "studio").expect("the studio environment is valid")
    }

    /// The mean luminance (Rec. 709) of the map over the sphere of directions: the radiance a
    /// white Lambertian surface reflects under a uniform map of the same power.
    pub fn mean_luminance(&self) -> f64 {
        self.mean_luminance
    }

    /// The exposure in stops that maps the map's mean luminance to middle grey (0.18, the key of
    /// Reinhard et al. 2002), so that a sphere under any map reads at once; every material under
    /// one map gets the same exposure, so that renders compare.
    pub fn auto_exposure(&self) -> f64 {
        (AUTO_EXPOSURE_KEY / self.mean_luminance).log2().clamp(-64.0, 64.0)
    }

    /// The name given when the map was built (a file path, "studio" or "constant").
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Texture coordinates (u, v) of a unit world direction.
    pub fn direction_to_uv(d: Vec3) -> (f64, f64) {
        EnvMap::uv::<f64>(d.into())
    }

    /// The unit world direction at texture coordinates (u, v).
    #[inline]
    pub fn uv_to_direction(u: f64, v: f64) -> Vec3 {
        EnvMap::direction::<f64>(u, v).0.into()
    }

    /// Radiance arriving from world direction `d` (unit), looked up bilinearly.
    pub fn eval(&self, d: Vec3) -> Rgb {
        self.eval_lanes::<f64>(d.into()).into()
    }

    /// Bilinear lookup at texture coordinates.
    pub fn lookup(&self, u: f64, v: f64) -> Rgb {
        let (i, j, fx, fy) = self.locate::<f64>(u, v);
        self.bilerp::<f64>(i, j, fx, fy, false).0.into()
    }

    /// Radiance from direction `d` (unit) and the solid-angle density with which `sample`
    /// returns it, together (one coordinate conversion, one memory access).
    pub fn eval_pdf(&self, d: Vec3) -> (Rgb, f64) {
        let (l, p) = self.eval_pdf_lanes::<f64>(d.into());
        (l.into(), p)
    }

    /// Solid-angle density with which `sample` returns direction `d` (unit).
    pub fn pdf(&self, d: Vec3) -> f64 {
        self.eval_pdf(d).1
    }

    /// Sample a direction with density roughly proportional to the luminance arriving from it,
    /// from `u` in [0, 1)^2 (taken as 32-bit fractions). Returns the direction, its radiance
    /// and its solid-angle density.
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, Rgb, f64)> {
        let bits = |x: f64| (x.clamp(0.0, 1.0) * 4_294_967_296.0).min(u32::MAX as f64) as u32;
        let s = self.sample_lanes::<f64>(bits(u.x), bits(u.y));
        s.ok.then(|| (s.dir.into(), s.le.into(), s.pdf))
    }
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

    #[test]
    fn mean_luminance_and_auto_exposure() {
        // A constant map's mean is its luminance; the exposure maps it to the key.
        let env = EnvMap::constant(Rgb::new(0.5, 1.0, 2.0));
        let l = 0.2126 * 0.5 + 0.7152 * 1.0 + 0.0722 * 2.0;
        assert!((env.mean_luminance() / l - 1.0).abs() < 1e-3, "{}", env.mean_luminance());
        assert!((l * 2f64.powf(env.auto_exposure()) - AUTO_EXPOSURE_KEY).abs() < 1e-3);
        // A map bright in one hemisphere only has half the mean of a uniform one: the weights are
        // per solid angle, not per texel.
        let (w, h) = (64, 32);
        let mut img = Image::filled(w, h, [0.0; 3]);
        for y in 0..h / 2 {
            for x in 0..w {
                img.set(x, y, [1.0; 3]);
            }
        }
        let half = EnvMap::from_image(&img, "half").unwrap();
        assert!((half.mean_luminance() - 0.5).abs() < 0.05, "{}", half.mean_luminance());
    }
}

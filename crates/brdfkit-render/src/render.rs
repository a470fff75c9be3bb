//! The integrators and the tiled, parallel render loop.
//!
//! Every random number is a function of the seed, the pixel, the sample and the dimension
//! (`samples`), so an image depends only on the scene, the settings and the seed, never on the
//! number of threads or the order in which tiles finish.

use crate::Error;
use crate::image::Image;
use crate::samples::{BSDF, COMPONENT, LIGHT, PixelKeys, ROULETTE, SampleNumbers, bounce_dim};
use crate::scene::{Light, Scene, sphere_frame};
use brdfkit::sampling::power_heuristic;
use brdfkit::{Rgb, TransportMode, Vec2, Vec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// How radiance is estimated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Integrator {
    /// Classic local shading: ka Ia + sum over point and directional lights of
    /// f(wo, wi) cos(theta_i) E_l, with no shadows and no indirect light. Deterministic: the
    /// pixel samples lie on a fixed grid.
    Local,
    /// Direct lighting: one light sample and one BSDF sample per pixel sample, combined by
    /// multiple importance sampling with the power heuristic; paths of at most two segments.
    Direct,
    /// Unidirectional path tracing with next-event estimation and MIS, up to `max_depth`
    /// segments (as Mitsuba 3's `path` integrator's `max_depth`), Russian roulette from depth 5.
    #[default]
    Path,
}

impl Integrator {
    /// The names accepted on the command line.
    pub const NAMES: &'static [&'static str] = &["local", "direct", "path"];

    /// Parse a name from `NAMES`.
    pub fn from_name(s: &str) -> Option<Integrator> {
        match s {
            "local" => Some(Integrator::Local),
            "direct" => Some(Integrator::Direct),
            "path" => Some(Integrator::Path),
            _ => None,
        }
    }
}

/// Render settings.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    pub integrator: Integrator,
    /// Samples per pixel.
    pub spp: usize,
    /// Longest path, in segments from the camera: 1 sees only the background, 2 is direct
    /// lighting, 3 adds one bounce.
    pub max_depth: usize,
    pub seed: u64,
    /// Stratify the pixel position and the first light and BSDF samples (scrambled Sobol'
    /// points, see `samples`; the default); otherwise every sample is independent, as with
    /// Mitsuba's `independent` sampler.
    pub stratify: bool,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings { integrator: Integrator::Path, spp: 64, max_depth: 3, seed: 0, stratify: true }
    }
}

/// Largest accepted image side, in pixels.
pub const MAX_SIDE: usize = 16384;
/// Largest accepted samples per pixel.
pub const MAX_SPP: usize = 1 << 20;
/// Largest accepted total sample count (pixels x samples per pixel).
pub const MAX_TOTAL_SAMPLES: u128 = 1 << 36;
/// Largest accepted path depth.
pub const MAX_DEPTH: usize = 1000;

impl Settings {
    /// Check the settings against an image size; a message naming the bad value otherwise.
    pub fn validate(&self, width: usize, height: usize) -> Result<(), Error> {
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(Error::new(format!(
                "image size {width}x{height} is out of range: each side must be in [1, {MAX_SIDE}]"
            )));
        }
        if self.spp == 0 || self.spp > MAX_SPP {
            return Err(Error::new(format!("--spp must be in [1, {MAX_SPP}], got {}", self.spp)));
        }
        let total = width as u128 * height as u128 * self.spp as u128;
        if total > MAX_TOTAL_SAMPLES {
            return Err(Error::new(format!(
                "{width}x{height} pixels at {} samples each is {total} samples, more than the limit of {MAX_TOTAL_SAMPLES}",
                self.spp
            )));
        }
        if self.max_depth == 0 || self.max_depth > MAX_DEPTH {
            return Err(Error::new(format!("--max-depth must be in [1, {MAX_DEPTH}], got {}", self.max_depth)));
        }
        Ok(())
    }
}

/// A rendered image with its per-pixel noise estimate.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// The estimate of the mean radiance through each pixel.
    pub image: Image,
    /// The estimated variance of each pixel's estimate (the sample variance over spp).
    pub variance: Image,
}

/// Side of the square tiles that the threads take in turn.
pub const TILE: usize = 16;

/// Number of tiles a render of this size is split into (for progress reporting).
pub fn tile_count(width: usize, height: usize) -> usize {
    width.div_ceil(TILE) * height.div_ceil(TILE)
}

/// Render the scene on the current rayon thread pool. `progress`, when given, is incremented
/// once per finished tile (`tile_count` in all).
///
/// Scenes that the vectorised path integrator supports (an environment without point or
/// directional lights, Lambertian and GGX microfacet materials) are rendered sixteen samples at
/// a time in single precision where the CPU has AVX-512; every other scene, and other CPUs,
/// take the scalar path of `render_scalar`. Both compute the same estimator with the same
/// random numbers.
pub fn render(scene: &Scene, settings: &Settings, progress: Option<&AtomicUsize>) -> Result<Rendered, Error> {
    render_impl(scene, settings, progress, true)
}

/// `render` on the scalar, double-precision path for every scene (the reference of the
/// vectorised path).
pub fn render_scalar(scene: &Scene, settings: &Settings, progress: Option<&AtomicUsize>) -> Result<Rendered, Error> {
    render_impl(scene, settings, progress, false)
}

/// Whether `render` takes the vectorised path for this scene on this CPU.
pub fn is_vectorised(scene: &Scene, settings: &Settings) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        crate::packet::Packet::new(scene, settings).is_some()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (scene, settings);
        false
    }
}

fn render_impl(
    scene: &Scene,
    settings: &Settings,
    progress: Option<&AtomicUsize>,
    vectorise: bool,
) -> Result<Rendered, Error> {
    let (w, h) = (scene.camera.width, scene.camera.height);
    settings.validate(w, h)?;
    for s in &scene.spheres {
        if s.material >= scene.materials.len() {
            return Err(Error::new(format!("a sphere refers to material {} of {}", s.material, scene.materials.len())));
        }
        if !(s.radius > 0.0 && s.radius.is_finite() && s.center.is_finite()) {
            return Err(Error::new("every sphere needs a finite centre and a positive radius"));
        }
    }
    #[cfg(target_arch = "x86_64")]
    let packet = if vectorise { crate::packet::Packet::new(scene, settings) } else { None };
    #[cfg(not(target_arch = "x86_64"))]
    let _ = vectorise;
    let pixel = |x: usize, y: usize| {
        #[cfg(target_arch = "x86_64")]
        if let Some(p) = &packet {
            return p.render_pixel(x, y);
        }
        render_pixel(scene, settings, x, y)
    };
    let (tx, ty) = (w.div_ceil(TILE), h.div_ceil(TILE));
    type Tile = (usize, Vec<[f32; 3]>, Vec<[f32; 3]>);
    let tiles: Vec<Tile> = (0..tx * ty)
        .into_par_iter()
        .map(|t| {
            let (x0, y0) = ((t % tx) * TILE, (t / tx) * TILE);
            let (x1, y1) = ((x0 + TILE).min(w), (y0 + TILE).min(h));
            let mut mean = Vec::with_capacity((x1 - x0) * (y1 - y0));
            let mut var = Vec::with_capacity(mean.capacity());
            for y in y0..y1 {
                for x in x0..x1 {
                    let (m, v) = pixel(x, y);
                    mean.push(m);
                    var.push(v);
                }
            }
            if let Some(p) = progress {
                p.fetch_add(1, Ordering::Relaxed);
            }
            (t, mean, var)
        })
        .collect();
    let mut image = Image::new(w, h);
    let mut variance = Image::new(w, h);
    for (t, mean, var) in tiles {
        let (x0, y0) = ((t % tx) * TILE, (t / tx) * TILE);
        let tw = (x0 + TILE).min(w) - x0;
        for (i, (m, v)) in mean.into_iter().zip(var).enumerate() {
            image.set(x0 + i % tw, y0 + i / tw, m);
            variance.set(x0 + i % tw, y0 + i / tw, v);
        }
    }
    Ok(Rendered { image, variance })
}

/// The mean and the variance of the mean of one pixel's samples.
fn render_pixel(scene: &Scene, settings: &Settings, x: usize, y: usize) -> ([f32; 3], [f32; 3]) {
    let cam = &scene.camera;
    let index = (y * cam.width + x) as u64;
    let keys = PixelKeys::new(settings.seed, index);
    let n = settings.spp;
    let mut sum = [0.0f64; 3];
    let mut sum2 = [0.0f64; 3];
    let side = (n as f64).sqrt().ceil() as usize;
    // The pixel position and the first light and BSDF samples are stratified (scrambled
    // Sobol' points, see `samples`) unless independent samples are asked for.
    let stratified = settings.stratify && n > 1;
    for i in 0..n {
        let s = SampleNumbers::new(keys, i as u32, n as u32, stratified);
        let (jx, jy) = if settings.integrator == Integrator::Local {
            // A fixed grid of positions: the centre for one sample.
            let (a, b) = (i % side, i / side);
            let rows = n.div_ceil(side);
            ((a as f64 + 0.5) / side as f64, (b as f64 + 0.5) / rows as f64)
        } else {
            s.get_2d(0)
        };
        let d = cam.ray_direction(x as f64 + jx, y as f64 + jy);
        let l = match settings.integrator {
            Integrator::Local => li_local(scene, cam.position, d),
            Integrator::Direct => li_path(scene, cam.position, d, 2, &s),
            Integrator::Path => li_path(scene, cam.position, d, settings.max_depth, &s),
        };
        // A non-finite sample (which the models avoid) would poison the pixel: count it as zero.
        let l = if l.is_finite() { l } else { Rgb::ZERO };
        for c in 0..3 {
            sum[c] += l[c];
            sum2[c] += l[c] * l[c];
        }
    }
    finish_pixel(n, sum, sum2)
}

/// The mean and the variance of the mean from the sums of `n` samples and of their squares.
pub(crate) fn finish_pixel(n: usize, sum: [f64; 3], sum2: [f64; 3]) -> ([f32; 3], [f32; 3]) {
    let nf = n as f64;
    let mut mean = [0.0f32; 3];
    let mut var = [0.0f32; 3];
    for c in 0..3 {
        let m = sum[c] / nf;
        mean[c] = m as f32;
        var[c] = if n > 1 { ((sum2[c] / nf - m * m).max(0.0) / (nf - 1.0)) as f32 } else { 0.0 };
    }
    (mean, var)
}

/// The background seen along a camera ray that hits nothing.
#[inline]
fn background(scene: &Scene, d: Vec3) -> Rgb {
    match (&scene.env, scene.show_background) {
        (Some(env), true) => env.eval(d),
        _ => Rgb::ZERO,
    }
}

/// Local shading of the first hit.
fn li_local(scene: &Scene, o: Vec3, d: Vec3) -> Rgb {
    let Some(hit) = scene.intersect(o, d, f64::INFINITY, None) else {
        return background(scene, d);
    };
    let bsdf = &scene.materials[scene.spheres[hit.sphere].material];
    let frame = sphere_frame(hit.normal);
    let wo = frame.to_local(-d);
    let mut l = bsdf.ambient() * scene.ambient;
    for light in &scene.lights {
        let (wi, e) = match *light {
            Light::Point { position, intensity } => {
                let to = position - hit.point;
                let r2 = to.length_squared();
                (to / r2.sqrt(), intensity / r2)
            }
            Light::Directional { direction, irradiance } => (direction, irradiance),
        };
        let wi_l = frame.to_local(wi);
        if wi_l.z <= 0.0 {
            continue;
        }
        l += bsdf.f(wo, wi_l, TransportMode::Radiance) * e * wi_l.z;
    }
    l
}

/// Path tracing with next-event estimation: radiance along the camera ray `o + t d`.
fn li_path(scene: &Scene, o: Vec3, d: Vec3, max_depth: usize, sampler: &SampleNumbers) -> Rgb {
    let mut l = Rgb::ZERO;
    let mut beta = Rgb::ONE;
    let (mut o, mut d) = (o, d);
    let mut skip = None;
    // Segments traced before the current ray, the density of the BSDF sample that produced it,
    // and whether that sample was a delta lobe.
    let mut depth = 0usize;
    let mut prev_pdf = 0.0;
    let mut prev_delta = true;
    loop {
        let Some(hit) = scene.intersect(o, d, f64::INFINITY, skip) else {
            if depth == 0 {
                l += background(scene, d);
            } else if let Some(env) = &scene.env {
                let (le, pdf_l) = env.eval_pdf(d);
                let w = if prev_delta { 1.0 } else { power_heuristic(1.0, prev_pdf, 1.0, pdf_l) };
                l += beta * le * w;
            }
            break;
        };
        if depth + 1 >= max_depth {
            break;
        }
        let bsdf = &scene.materials[scene.spheres[hit.sphere].material];
        let frame = sphere_frame(hit.normal);
        let wo = frame.to_local(-d);
        let dims = bounce_dim(depth);
        let u_light = {
            let (a, b) = sampler.get_2d(dims + LIGHT);
            Vec2::new(a, b)
        };
        if bsdf.flags().has_non_specular() {
            // Environment sample.
            if let Some(env) = &scene.env
                && let Some((wi, le, pdf_l)) = env.sample(u_light)
            {
                let wi_l = frame.to_local(wi);
                let f = bsdf.f(wo, wi_l, TransportMode::Radiance);
                if !f.is_black() && !scene.occluded(hit.point, wi, f64::INFINITY, Some(hit.sphere)) {
                    let pdf_b = bsdf.pdf(wo, wi_l);
                    let w = power_heuristic(1.0, pdf_l, 1.0, pdf_b);
                    l += beta * f * le * (wi_l.z.abs() * w / pdf_l);
                }
            }
            // Point and directional lights (delta lights: no MIS).
            for light in &scene.lights {
                let (wi, e, dist) = match *light {
                    Light::Point { position, intensity } => {
                        let to = position - hit.point;
                        let r2 = to.length_squared();
                        let r = r2.sqrt();
                        (to / r, intensity / r2, r)
                    }
                    Light::Directional { direction, irradiance } => (direction, irradiance, f64::INFINITY),
                };
                let wi_l = frame.to_local(wi);
                let f = bsdf.f(wo, wi_l, TransportMode::Radiance);
                if !f.is_black() && !scene.occluded(hit.point, wi, dist, Some(hit.sphere)) {
                    l += beta * f * e * wi_l.z.abs();
                }
            }
        }
        let uc = sampler.get_f64(dims + COMPONENT);
        let u = {
            let (a, b) = sampler.get_2d(dims + BSDF);
            Vec2::new(a, b)
        };
        let Some(s) = bsdf.sample_f(wo, uc, u, TransportMode::Radiance) else {
            break;
        };
        beta *= s.f * (s.wi.z.abs() / s.pdf);
        if beta.is_black() || !beta.is_finite() {
            break;
        }
        prev_pdf = s.pdf;
        prev_delta = s.is_specular();
        o = hit.point;
        d = frame.to_world(s.wi).normalize();
        skip = Some(hit.sphere);
        depth += 1;
        if depth >= 5 {
            let q = beta.max_component().min(0.95);
            if sampler.get_f64(dims + ROULETTE) >= q {
                break;
            }
            beta /= q;
        }
    }
    l
}

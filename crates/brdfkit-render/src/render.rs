//! The integrators and the tiled, parallel render loop.
//!
//! The integrators are written once, generic over the number type of `brdfkit::lanes`: a
//! packet is `T::LANES` samples of one pixel, traced together (the lanes of a packet hit nearby
//! points and look up nearby texels). With `T = f64` (one lane) it is the double-precision
//! reference path (`render_scalar`); with the f32 lanes of a SIMD level (thirty-two with
//! AVX-512, sixteen with AVX2, eight with SSE2, four with NEON) it is the vectorised path that
//! `render` runs at `Level::active()`. Every scene takes it: every material through `Bsdf::eval`,
//! `density` and `sample`, point and directional lights, environments, and the three
//! integrators. Branches that depend on a lane are masks and selects; a path ends lane by lane,
//! and a packet goes on while any of its lanes does.
//!
//! Every random number is a function of the seed, the pixel, the sample and the dimension
//! (`samples`), so an image depends only on the scene, the settings, the seed and the SIMD
//! level, never on the number of threads or the order in which tiles finish; the levels draw
//! the same numbers and differ only by rounding.

use crate::Error;
use crate::image::Image;
use crate::samples::{BSDF, COMPONENT, LIGHT, PixelKeys, ROULETTE, SampleNumbers, bounce_dim};
use crate::scene::{LaneFrame, Light, NO_SPHERE, Scene};
use brdfkit::lanes::{C3, Kernel, Level, Mask, Real, UInt, V3, dispatch};
use brdfkit::{Bsdf, Rgb, TransportMode};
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
    /// The largest channel a camera sample's radiance may have: a brighter sample is scaled
    /// down to it, its hue kept (pbrt-v4's film `maxcomponentvalue`). Biased, and for previews:
    /// it removes fireflies, the rare paths of very high value (a rough refraction that finds a
    /// small bright light) that need thousands of samples to average out. None (the default)
    /// renders the unbiased estimate.
    pub clamp: Option<f64>,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings { integrator: Integrator::Path, spp: 64, max_depth: 3, seed: 0, stratify: true, clamp: None }
    }
}

/// Largest accepted image side, in pixels.
pub const MAX_SIDE: usize = 1 << 16;
/// Largest image side the command line renders without `--force`.
pub const LARGE_SIDE: usize = 16384;

/// The peak memory of rendering and writing a `width` x `height` image, in bytes: the tiles'
/// mean and variance (24 bytes a pixel), the assembled image and variance (24), and the encoded
/// output (at most 16).
pub fn memory_estimate(width: usize, height: usize) -> u64 {
    width as u64 * height as u64 * 64
}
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
        if let Some(c) = self.clamp
            && !(c > 0.0 && c.is_finite())
        {
            return Err(Error::new(format!("--clamp must be a positive radiance, got {c}")));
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

/// Render the scene on the current rayon thread pool, at the SIMD level `Level::active()`
/// (`BRDFKIT_SIMD`, else the widest this CPU has). `progress`, when given, is incremented once
/// per finished tile (`tile_count` in all).
pub fn render(scene: &Scene, settings: &Settings, progress: Option<&AtomicUsize>) -> Result<Rendered, Error> {
    render_at(scene, settings, Level::active(), progress)
}

/// `render` on the scalar, double-precision path (the reference of the vectorised path).
pub fn render_scalar(scene: &Scene, settings: &Settings, progress: Option<&AtomicUsize>) -> Result<Rendered, Error> {
    render_at(scene, settings, Level::Scalar, progress)
}

/// `render` at a chosen SIMD level (the scalar level where the CPU lacks it).
pub fn render_at(
    scene: &Scene,
    settings: &Settings,
    level: Level,
    progress: Option<&AtomicUsize>,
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
    if scene.spheres.len() >= NO_SPHERE as usize {
        return Err(Error::new("too many spheres"));
    }
    let ctx = Context::new(scene, settings);
    let (tx, ty) = (w.div_ceil(TILE), h.div_ceil(TILE));
    type Tile = (usize, Vec<[f32; 3]>, Vec<[f32; 3]>);
    let tiles: Vec<Tile> = (0..tx * ty)
        .into_par_iter()
        .map(|t| {
            let (x0, y0) = ((t % tx) * TILE, (t / tx) * TILE);
            let (x1, y1) = ((x0 + TILE).min(w), (y0 + TILE).min(h));
            let mut mean = vec![[0.0f32; 3]; (x1 - x0) * (y1 - y0)];
            let mut var = mean.clone();
            dispatch(level, TileKernel { ctx: &ctx, x0, y0, x1, y1, mean: &mut mean, var: &mut var });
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

/// What the integrators need of the scene and the settings, prepared once per render.
struct Context<'a> {
    scene: &'a Scene,
    integrator: Integrator,
    spp: usize,
    /// The longest path, in segments (2 for direct lighting).
    max_depth: usize,
    seed: u64,
    stratified: bool,
    /// `Settings::clamp`, infinite when not set.
    clamp: f64,
    /// The film: the ray direction through the top-left corner of the image, and the steps
    /// across one pixel to the right and down (as `Camera::ray_direction`).
    corner: [f64; 3],
    step_x: [f64; 3],
    step_y: [f64; 3],
    /// Whether some material has a non-delta lobe (else no light is sampled).
    any_smooth: bool,
    /// The lights, directions of directional lights normalised.
    lights: Vec<Light>,
    /// Ambient term of local shading per material.
    ambient: Vec<Rgb>,
}

impl<'a> Context<'a> {
    fn new(scene: &'a Scene, settings: &Settings) -> Context<'a> {
        let cam = &scene.camera;
        let (w, h) = (cam.width as f64, cam.height as f64);
        let right = cam.right * (cam.tan_half_fov * w / h);
        let up = cam.up * cam.tan_half_fov;
        let v = |v: brdfkit::Vec3| [v.x, v.y, v.z];
        let lights = scene
            .lights
            .iter()
            .map(|l| match *l {
                Light::Directional { direction, irradiance } => {
                    Light::Directional { direction: direction.normalize_or_zero(), irradiance }
                }
                l => l,
            })
            .collect();
        Context {
            scene,
            integrator: settings.integrator,
            spp: settings.spp,
            max_depth: if settings.integrator == Integrator::Direct { 2 } else { settings.max_depth },
            seed: settings.seed,
            stratified: settings.stratify && settings.spp > 1,
            clamp: settings.clamp.unwrap_or(f64::INFINITY),
            corner: v(cam.forward - right + up),
            step_x: v(right * (2.0 / w)),
            step_y: v(-up * (2.0 / h)),
            any_smooth: scene.materials.iter().any(|m| m.flags().has_non_specular()),
            lights,
            ambient: scene.materials.iter().map(|m| m.ambient() * scene.ambient).collect(),
        }
    }
}

/// The pixels of one tile at one level.
struct TileKernel<'a> {
    ctx: &'a Context<'a>,
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
    mean: &'a mut [[f32; 3]],
    var: &'a mut [[f32; 3]],
}

impl Kernel for TileKernel<'_> {
    type Output = ();
    #[inline(always)]
    fn run<T: Real>(self) {
        let mut k = 0;
        for y in self.y0..self.y1 {
            for x in self.x0..self.x1 {
                let (m, v) = render_pixel::<T>(self.ctx, x, y);
                self.mean[k] = m;
                self.var[k] = v;
                k += 1;
            }
        }
    }
}

/// The mean and the variance of the mean of one pixel's samples, `T::LANES` at a time.
#[inline(always)]
fn render_pixel<T: Real>(ctx: &Context, x: usize, y: usize) -> ([f32; 3], [f32; 3]) {
    let cam = &ctx.scene.camera;
    let keys = PixelKeys::new(ctx.seed, (y * cam.width + x) as u64);
    let n = ctx.spp;
    let mut sum = [0.0f64; 3];
    let mut sum2 = [0.0f64; 3];
    // The film position of the pixel's corner.
    let corner = V3::<T>::c(
        ctx.corner[0] + ctx.step_x[0] * x as f64 + ctx.step_y[0] * y as f64,
        ctx.corner[1] + ctx.step_x[1] * x as f64 + ctx.step_y[1] * y as f64,
        ctx.corner[2] + ctx.step_x[2] * x as f64 + ctx.step_y[2] * y as f64,
    );
    let step_x = V3::<T>::c(ctx.step_x[0], ctx.step_x[1], ctx.step_x[2]);
    let step_y = V3::<T>::c(ctx.step_y[0], ctx.step_y[1], ctx.step_y[2]);
    let origin = V3::<T>::c(cam.position.x, cam.position.y, cam.position.z);
    // Local shading's fixed grid of positions (the centre for one sample).
    let side = (n as f64).sqrt().ceil();
    let rows = (n as f64 / side).ceil();
    let mut base = 0usize;
    while base < n {
        let idx = T::U::iota().wrapping_add(T::U::splat(base as u32));
        let valid = idx.lt(T::U::splat(n as u32));
        // Padding lanes past the last sample repeat it, and are not counted.
        let i = idx.min(T::U::splat(n as u32 - 1));
        let s = SampleNumbers::new(keys, i, n as u32, ctx.stratified);
        let (jx, jy) = if ctx.integrator == Integrator::Local {
            // Row b = floor((i + 1/2) / side) is exact: the quotient is at least 1 / (2 side)
            // away from an integer.
            let fi = T::from_u(i);
            let b = ((fi + T::c(0.5)) * T::c(1.0 / side)).floor();
            let a = b.mul_add(T::c(-side), fi);
            ((a + T::c(0.5)) * T::c(1.0 / side), (b + T::c(0.5)) * T::c(1.0 / rows))
        } else {
            let (a, b) = s.get_2d(0);
            (T::unit(a), T::unit(b))
        };
        let d = (corner + step_x * jx + step_y * jy).normalize();
        let l = match ctx.integrator {
            Integrator::Local => li_local(ctx, origin, d, valid),
            Integrator::Direct | Integrator::Path => li_path(ctx, origin, d, &s, valid),
        };
        // A non-finite sample (which the models avoid) would poison the pixel: count it as zero.
        let l = l.keep(valid & l.is_finite());
        let lanes = (n - base).min(T::LANES);
        for lane in 0..lanes {
            let mut v = [l.0[0].lane(lane), l.0[1].lane(lane), l.0[2].lane(lane)];
            let peak = v[0].max(v[1]).max(v[2]);
            if peak > ctx.clamp {
                v = v.map(|x| x * (ctx.clamp / peak));
            }
            for c in 0..3 {
                sum[c] += v[c];
                sum2[c] += v[c] * v[c];
            }
        }
        base += T::LANES;
    }
    finish_pixel(n, sum, sum2)
}

/// The background seen along camera rays that hit nothing.
#[inline(always)]
fn background<T: Real>(scene: &Scene, d: V3<T>) -> C3<T> {
    match (&scene.env, scene.show_background) {
        (Some(env), true) => env.eval_lanes(d),
        _ => C3::zero(),
    }
}

/// The lanes of `active` whose hit has material `k` (all of them in a scene of one material).
#[inline(always)]
fn with_material<T: Real>(scene: &Scene, material: T::U, k: usize, active: T::Mask) -> T::Mask {
    if scene.materials.len() == 1 { active } else { active & material.eq(T::U::splat(k as u32)) }
}

/// The direction towards a light from points `p`, the irradiance it gives a surface facing it,
/// and its distance.
#[inline(always)]
fn light_at<T: Real>(light: &Light, p: V3<T>) -> (V3<T>, C3<T>, T) {
    match *light {
        Light::Point { position, intensity } => {
            let to = V3::c(position.x, position.y, position.z) - p;
            let r2 = to.length_squared();
            let r = r2.sqrt();
            (to * r.recip(), C3::c(intensity) * r2.recip(), r)
        }
        Light::Directional { direction, irradiance } => {
            (V3::c(direction.x, direction.y, direction.z), C3::c(irradiance), T::c(f64::INFINITY))
        }
    }
}

/// Local shading of the first hit: ka Ia + the sum over lights of f cos(theta_i) E, unshadowed.
#[inline(always)]
fn li_local<T: Real>(ctx: &Context, o: V3<T>, d: V3<T>, active: T::Mask) -> C3<T> {
    let scene = ctx.scene;
    let hit = scene.intersect_lanes(o, d, T::c(f64::INFINITY), T::U::splat(NO_SPHERE), active);
    let mut l = background(scene, d).keep(active & !hit.hit);
    if hit.hit.none() {
        return l;
    }
    let frame = LaneFrame::sphere(hit.normal);
    let wo = frame.to_local(-d);
    for (k, bsdf) in scene.materials.iter().enumerate() {
        let mk = with_material::<T>(scene, hit.material, k, hit.hit);
        if mk.none() {
            continue;
        }
        let mut lk = C3::c(ctx.ambient[k]);
        for light in &ctx.lights {
            let (wi, e, _) = light_at(light, hit.point);
            let wi_l = frame.to_local(wi);
            let lit = mk & wi_l.z.gt(T::zero());
            if lit.any() {
                lk += (bsdf.eval(wo, wi_l, TransportMode::Radiance) * e * wi_l.z).keep(lit);
            }
        }
        l = C3::select(mk, lk, l);
    }
    l
}

/// Path tracing with next-event estimation: radiance along the camera rays `o + t d` of the
/// lanes `active`, with the random numbers `s` of their samples.
#[inline(always)]
fn li_path<T: Real>(ctx: &Context, o: V3<T>, d: V3<T>, s: &SampleNumbers<T::U>, active: T::Mask) -> C3<T> {
    let scene = ctx.scene;
    let mut l = C3::zero();
    let mut beta = C3::splat(T::one());
    let (mut o, mut d) = (o, d);
    let mut skip = T::U::splat(NO_SPHERE);
    let mut active = active;
    // The density of the BSDF sample that produced the current ray, and whether it was a delta
    // lobe (the camera ray counts as one).
    let mut prev_pdf = T::zero();
    let mut prev_delta = T::Mask::splat(true);
    // Segments traced before the current ray (the same in every lane).
    let mut depth = 0usize;
    loop {
        let hit = scene.intersect_lanes(o, d, T::c(f64::INFINITY), skip, active);
        let miss = active & !hit.hit;
        if miss.any() {
            if depth == 0 {
                l += background(scene, d).keep(miss);
            } else if let Some(env) = &scene.env {
                let (le, pdf_l) = env.eval_pdf_lanes(d);
                // The power heuristic against the light sample's density.
                let p2 = prev_pdf * prev_pdf;
                let w = T::select(prev_delta, T::one(), (p2 / pdf_l.mul_add(pdf_l, p2)).finite_or_zero());
                l += (beta * le * w).keep(miss);
            }
        }
        active = active & hit.hit;
        if depth + 1 >= ctx.max_depth || active.none() {
            break;
        }
        let frame = LaneFrame::sphere(hit.normal);
        let wo = frame.to_local(-d);
        let dims = bounce_dim(depth);
        // Next-event estimation: one environment sample and every point or directional light,
        // with their shadow rays, shared by the materials.
        let env_sample = match &scene.env {
            Some(env) if ctx.any_smooth => {
                let (a, b) = s.get_2d(dims + LIGHT);
                let es = env.sample_lanes::<T>(a, b);
                let ok = active & es.ok;
                let blocked = scene.occluded_lanes(hit.point, es.dir, T::c(f64::INFINITY), hit.sphere, ok);
                Some((es, ok & !blocked))
            }
            _ => None,
        };
        let uc = T::unit(s.get(dims + COMPONENT));
        let (b0, b1) = s.get_2d(dims + BSDF);
        let u = [T::unit(b0), T::unit(b1)];
        let mut next_d = d;
        let mut next_pdf = prev_pdf;
        let mut next_delta = prev_delta;
        let mut alive = T::Mask::splat(false);
        for (k, bsdf) in scene.materials.iter().enumerate() {
            let mk = with_material::<T>(scene, hit.material, k, active);
            if mk.none() {
                continue;
            }
            if bsdf.flags().has_non_specular() {
                if let Some((es, ok)) = &env_sample {
                    let lk = mk & *ok;
                    if lk.any() {
                        l += env_light(bsdf, &frame, wo, es, beta, lk);
                    }
                }
                for light in &ctx.lights {
                    l += delta_light(scene, bsdf, &frame, wo, light, &hit, beta, mk);
                }
            }
            let sm = bsdf.sample(wo, uc, u, TransportMode::Radiance);
            let ok = mk & sm.valid;
            beta = C3::select(mk, beta * sm.weight(), beta);
            next_d = V3::select(ok, frame.to_world(sm.wi).normalize(), next_d);
            next_pdf = T::select(ok, sm.pdf, next_pdf);
            next_delta = T::Mask::select_mask(ok, sm.specular, next_delta);
            alive = alive | ok;
        }
        // Paths end where sampling failed or the throughput is black or not finite.
        let [r, g, b] = beta.0;
        let nonzero = r.gt(T::zero()) | g.gt(T::zero()) | b.gt(T::zero());
        active = active & alive & beta.is_finite() & nonzero;
        o = hit.point;
        d = next_d;
        skip = hit.sphere;
        prev_pdf = next_pdf;
        prev_delta = next_delta;
        depth += 1;
        if depth >= 5 && active.any() {
            let q = r.max(g).max(b).min(T::c(0.95));
            let u = T::unit(s.get(dims + ROULETTE));
            active = active & u.lt(q);
            beta = C3::select(active, beta * q.recip(), beta);
        }
        if active.none() {
            break;
        }
    }
    l
}

/// The environment sample `es` seen through `bsdf` in the lanes `m`, weighted against BSDF
/// sampling by the power heuristic: beta f Le |cos| w / pdf_l with w = pdf_l^2 / (pdf_l^2 +
/// pdf_b^2).
#[inline(always)]
fn env_light<T: Real>(
    bsdf: &Bsdf,
    frame: &LaneFrame<T>,
    wo: V3<T>,
    es: &crate::env::EnvSample<T>,
    beta: C3<T>,
    m: T::Mask,
) -> C3<T> {
    let wi = frame.to_local(es.dir);
    let (f, pdf_b) = bsdf.eval_density(wo, wi, TransportMode::Radiance);
    let g = (wi.z.abs() * es.pdf / es.pdf.mul_add(es.pdf, pdf_b * pdf_b)).finite_or_zero();
    (beta * f * es.le * g).keep(m)
}

/// A point or directional light seen through `bsdf` in the lanes `m` where it is not shadowed
/// (a delta light: no MIS).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn delta_light<T: Real>(
    scene: &Scene,
    bsdf: &Bsdf,
    frame: &LaneFrame<T>,
    wo: V3<T>,
    light: &Light,
    hit: &crate::scene::Hits<T>,
    beta: C3<T>,
    m: T::Mask,
) -> C3<T> {
    let (wi, e, dist) = light_at(light, hit.point);
    let wi_l = frame.to_local(wi);
    let f = bsdf.eval(wo, wi_l, TransportMode::Radiance);
    let lit = m & !scene.occluded_lanes(hit.point, wi, dist, hit.sphere, m);
    (beta * f * e * wi_l.z.abs()).keep(lit)
}

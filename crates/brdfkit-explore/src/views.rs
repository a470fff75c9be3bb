//! What the views show, computed from the library's models: every value of f goes through the
//! batch path (`Bsdf::f_batch`, structure-of-arrays f32 directions in the local frame), and the
//! albedo through `Bsdf::rho_hd`. Angles arrive in degrees (the API's fields say so) and are
//! radians from here on.
//!
//! Conventions (as the library's): local frame z = normal, x = tangent; wo towards the viewer,
//! wi towards the light, both pointing away from the surface; f without the cosine. Values
//! plotted as one number are the luminance of f's linear-RGB value (Rec. 709 weights).

use base64::Engine;
use brdfkit::geometry::spherical_direction;
use brdfkit::{Bsdf, BxdfFlags, Frame, Rgb, TransportMode, Vec3};
use serde::Serialize;
use std::f64::consts::PI;
use std::sync::{Arc, OnceLock};

/// Luminance of a linear-RGB triple.
pub fn luminance(c: [f32; 3]) -> f32 {
    Rgb::new(c[0] as f64, c[1] as f64, c[2] as f64).luminance() as f32
}

/// Pairs per parallel task of `Pairs::eval`.
const CHUNK: usize = 4096;

/// Direction pairs gathered into the batch path's layout.
#[derive(Default)]
pub struct Pairs {
    wo: [Vec<f32>; 3],
    wi: [Vec<f32>; 3],
}

impl Pairs {
    pub fn with_capacity(n: usize) -> Pairs {
        let v = || [Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n)];
        Pairs { wo: v(), wi: v() }
    }
    pub fn push(&mut self, wo: Vec3, wi: Vec3) {
        for k in 0..3 {
            self.wo[k].push(wo[k] as f32);
            self.wi[k].push(wi[k] as f32);
        }
    }
    pub fn len(&self) -> usize {
        self.wo[0].len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// f at every pair, through `Bsdf::f_batch`, as RGB triples. Large batches are split into
    /// chunks evaluated in parallel (rayon).
    pub fn eval(&self, bsdf: &Bsdf) -> Vec<[f32; 3]> {
        use rayon::prelude::*;
        let n = self.len();
        let (mut r, mut g, mut b) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
        let (wo, wi) = (&self.wo, &self.wi);
        r.par_chunks_mut(CHUNK).zip(g.par_chunks_mut(CHUNK)).zip(b.par_chunks_mut(CHUNK)).enumerate().for_each(
            |(c, ((r, g), b))| {
                let s = c * CHUNK..c * CHUNK + r.len();
                bsdf.f_batch(
                    [&wo[0][s.clone()], &wo[1][s.clone()], &wo[2][s.clone()]],
                    [&wi[0][s.clone()], &wi[1][s.clone()], &wi[2][s]],
                    TransportMode::Radiance,
                    [r, g, b],
                );
            },
        );
        (0..n).map(|k| [finite(r[k]), finite(g[k]), finite(b[k])]).collect()
    }
}

fn finite(v: f32) -> f32 {
    if v.is_finite() { v } else { 0.0 }
}

/// The incident (light) direction at theta_i, phi_i (radians).
pub fn incident(theta_i: f64, phi_i: f64) -> Vec3 {
    spherical_direction(theta_i, phi_i)
}

/// The 3D lobe: f(wo, wi) |cos theta_i| (luminance) over a grid of wo, `n_theta` + 1 rings from
/// theta = 0 to `theta_max` (pi/2, or pi for transmissive materials) and `n_phi` azimuths
/// phi = 2 pi j / n_phi; value index ring * n_phi + j.
pub fn lobe(bsdf: &Bsdf, theta_i: f64, phi_i: f64, n_theta: usize, n_phi: usize, theta_max: f64) -> Vec<f32> {
    let wi = incident(theta_i, phi_i);
    let cos_i = wi.z.abs() as f32;
    let mut pairs = Pairs::with_capacity((n_theta + 1) * n_phi);
    for t in 0..=n_theta {
        let theta = theta_max * t as f64 / n_theta as f64;
        // Keep the last ring just off the horizon, where f of a reflection model is still defined.
        let theta = if (theta - PI / 2.0).abs() < 1e-9 { PI / 2.0 - 1e-4 } else { theta };
        for p in 0..n_phi {
            let phi = 2.0 * PI * p as f64 / n_phi as f64;
            pairs.push(spherical_direction(theta, phi), wi);
        }
    }
    pairs.eval(bsdf).into_iter().map(|c| luminance(c) * cos_i).collect()
}

/// Whether the material transmits (its lobe and polar plots cover the lower hemisphere too).
pub fn transmits(bsdf: &Bsdf) -> bool {
    bsdf.flags().contains(BxdfFlags::TRANSMISSION)
}

/// Whether every lobe of the material is a delta (f is zero for any pair of directions).
pub fn delta_only(bsdf: &Bsdf) -> bool {
    let f = bsdf.flags();
    f.contains(BxdfFlags::SPECULAR) && !f.intersects(BxdfFlags::DIFFUSE | BxdfFlags::GLOSSY)
}

/// The curves of the 1D views, each sampled at `n` + 1 points (luminance of f; `None` where a
/// direction falls below the horizon).
#[derive(Serialize)]
pub struct Curves {
    pub n: usize,
    /// wo in the plane of incidence at theta_v from -90 to 90 degrees (negative: the mirror
    /// side, opposite wi); also the f(theta_v) view.
    pub in_plane: Vec<Option<f32>>,
    /// wo on the great circle through the mirror direction across the plane of incidence,
    /// from -90 to 90 degrees away from the mirror direction.
    pub across: Vec<Option<f32>>,
    /// For transmissive materials: wo in the plane of incidence below the surface, at theta
    /// from -90 to 90 degrees from -z (negative: the side opposite wi).
    pub in_plane_below: Option<Vec<Option<f32>>>,
    /// f against theta_h from 0 to 90 degrees at the given theta_d and phi_d.
    pub theta_h: Vec<Option<f32>>,
    /// f against theta_d from 0 to 90 degrees at the given theta_h and phi_d.
    pub theta_d: Vec<Option<f32>>,
}

/// Rusinkiewicz's half/difference parametrisation: (wi, wo) for the half vector at (theta_h,
/// phi_h = 0) and the difference vector at (theta_d, phi_d) in the half vector's frame.
pub fn half_diff_pair(theta_h: f64, theta_d: f64, phi_d: f64) -> (Vec3, Vec3) {
    brdfkit_render::plot::rusinkiewicz(theta_h, theta_d, phi_d)
}

#[derive(Clone, Debug)]
pub struct CurveParams {
    pub theta_i: f64,
    pub phi_i: f64,
    pub theta_h: f64,
    pub theta_d: f64,
    pub phi_d: f64,
    pub n: usize,
}

pub fn curves(bsdf: &Bsdf, c: &CurveParams) -> Curves {
    let n = c.n;
    let wi = incident(c.theta_i, c.phi_i);
    let (cp, sp) = (c.phi_i.cos(), c.phi_i.sin());
    let mirror = Vec3::new(-wi.x, -wi.y, wi.z);
    let across_axis = Vec3::new(-sp, cp, 0.0);
    let lim = PI / 2.0 - 1e-4;
    let angle = |k: usize| (-PI / 2.0 + PI * k as f64 / n as f64).clamp(-lim, lim);
    let mut pairs = Pairs::with_capacity(5 * (n + 1));
    for k in 0..=n {
        let t = angle(k);
        pairs.push(Vec3::new(t.sin() * cp, t.sin() * sp, t.cos()), wi);
    }
    for k in 0..=n {
        let t = angle(k);
        pairs.push((mirror * t.cos() + across_axis * t.sin()).normalize(), wi);
    }
    let below = transmits(bsdf);
    if below {
        for k in 0..=n {
            let t = angle(k);
            pairs.push(Vec3::new(-t.sin() * cp, -t.sin() * sp, -t.cos()), wi);
        }
    }
    let mut above = Vec::with_capacity(2 * (n + 1));
    for k in 0..=n {
        let th = (PI / 2.0) * k as f64 / n as f64;
        let (i, o) = half_diff_pair(th.min(lim), c.theta_d, c.phi_d);
        above.push(i.z > 0.0 && o.z > 0.0);
        pairs.push(o, i);
    }
    for k in 0..=n {
        let td = (PI / 2.0) * k as f64 / n as f64;
        let (i, o) = half_diff_pair(c.theta_h, td.min(lim), c.phi_d);
        above.push(i.z > 0.0 && o.z > 0.0);
        pairs.push(o, i);
    }
    let f = pairs.eval(bsdf);
    let m = n + 1;
    let lum = |s: &[[f32; 3]]| s.iter().map(|c| Some(luminance(*c))).collect::<Vec<_>>();
    let mut at = 0;
    let mut next = |len: usize| {
        let s = &f[at..at + len];
        at += len;
        s
    };
    let in_plane = lum(next(m));
    let across = lum(next(m));
    let in_plane_below = if below { Some(lum(next(m))) } else { None };
    let masked = |s: &[[f32; 3]], mask: &[bool]| {
        s.iter().zip(mask).map(|(c, ok)| if *ok { Some(luminance(*c)) } else { None }).collect::<Vec<_>>()
    };
    let theta_h = masked(next(m), &above[..m]);
    let theta_d = masked(next(m), &above[m..]);
    Curves { n, in_plane, across, in_plane_below, theta_h, theta_d }
}

/// The theta_h x theta_d slice at azimuth phi_d: `size` x `size` RGB values, row 0 at the top
/// (theta_d near 90 degrees), column 0 at theta_h = 0; `None` where a direction is below the
/// horizon. Index (row * size + col) * 3 + channel.
pub fn slice(bsdf: &Bsdf, phi_d: f64, size: usize) -> Vec<Option<f32>> {
    let mut pairs = Pairs::with_capacity(size * size);
    let mut ok = Vec::with_capacity(size * size);
    for row in 0..size {
        let theta_d = ((size - 1 - row) as f64 + 0.5) / size as f64 * PI / 2.0;
        for col in 0..size {
            let theta_h = (col as f64 + 0.5) / size as f64 * PI / 2.0;
            let (wi, wo) = half_diff_pair(theta_h, theta_d, phi_d);
            ok.push(wi.z > 0.0 && wo.z > 0.0);
            pairs.push(wo, wi);
        }
    }
    let f = pairs.eval(bsdf);
    let mut out = Vec::with_capacity(3 * size * size);
    for (c, ok) in f.iter().zip(&ok) {
        for v in c {
            out.push(if *ok { Some(*v) } else { None });
        }
    }
    out
}

/// rho(theta_o) at `steps` angles theta_o = 90 k / steps degrees (as `brdfkit albedo`), at
/// azimuth phi. With `samples` None: `Bsdf::rho_hd` (a closed form where the model has one,
/// else importance sampling with the library's fixed stratified set of 4096 samples; no error
/// estimate). With `samples`: `validation::albedo_estimate` (as `brdfkit albedo --samples N
/// --seed 1`: angle k uses seed 1 + k), with its standard error. Angles run in parallel.
/// Returns (theta_o in degrees, RGB, standard error).
pub fn albedo(bsdf: &Bsdf, steps: usize, phi: f64, samples: Option<usize>) -> Vec<(f64, [f32; 3], Option<[f32; 3]>)> {
    use rayon::prelude::*;
    let f = |r: Rgb| [r[0] as f32, r[1] as f32, r[2] as f32];
    (0..steps)
        .into_par_iter()
        .map(|k| {
            let t = 90.0 * k as f64 / steps as f64;
            let wo = spherical_direction(t.to_radians(), phi);
            match samples {
                None => (t, f(bsdf.rho_hd(wo, TransportMode::Radiance)), None),
                Some(n) => {
                    let (m, e) =
                        brdfkit::validation::albedo_estimate(bsdf, wo, TransportMode::Radiance, n, 1 + k as u64);
                    (t, f(m), Some(f(e)))
                }
            }
        })
        .collect()
}

/// The sphere under a directional light, seen head-on from far away (orthographic, x right, y
/// up, the camera on +z): radiance f(wo, wi) cos theta_i E with E = pi, so that a white
/// Lambertian surface facing the light has radiance 1; the light comes from (theta_i, phi_i)
/// measured from the viewing direction. Each pixel's shading frame is the renderer's
/// (`brdfkit_render::scene::sphere_frame`). Returns `size` x `size` sRGB bytes (RGB, row 0 at
/// the top), exposure in stops, clamped.
pub fn lit_sphere(bsdf: &Bsdf, theta_i: f64, phi_i: f64, size: usize, exposure: f64) -> Vec<u8> {
    let light = incident(theta_i, phi_i);
    let view = Vec3::Z;
    let mut pairs = Pairs::with_capacity(size * size);
    let mut cos_i = Vec::with_capacity(size * size);
    let mut index = Vec::with_capacity(size * size);
    for row in 0..size {
        let y = 1.0 - 2.0 * (row as f64 + 0.5) / size as f64;
        for col in 0..size {
            let x = 2.0 * (col as f64 + 0.5) / size as f64 - 1.0;
            let r2 = x * x + y * y;
            if r2 >= 1.0 {
                continue;
            }
            let n = Vec3::new(x, y, (1.0 - r2).sqrt());
            let frame: Frame = brdfkit_render::scene::sphere_frame(n);
            let wo = frame.to_local(view);
            let wi = frame.to_local(light);
            pairs.push(wo, wi);
            cos_i.push(wi.z.max(0.0) as f32);
            index.push(row * size + col);
        }
    }
    let f = pairs.eval(bsdf);
    let scale = (PI * 2f64.powf(exposure)) as f32;
    let background = [40u8, 42, 48];
    let mut out: Vec<u8> = background.iter().copied().cycle().take(3 * size * size).collect();
    let lut = srgb_table();
    let last = (lut.len() - 1) as f32;
    for ((c, ci), &px) in f.iter().zip(&cos_i).zip(&index) {
        for k in 0..3 {
            let v = (c[k] * ci * scale).clamp(0.0, 1.0);
            out[3 * px + k] = lut[(v * last + 0.5) as usize];
        }
    }
    out
}

/// 8-bit sRGB of linear values k / 4095 (the renderer's transfer curve).
fn srgb_table() -> &'static [u8] {
    static T: OnceLock<Vec<u8>> = OnceLock::new();
    T.get_or_init(|| {
        (0..4096)
            .map(|k| (brdfkit_render::image::linear_to_srgb(k as f32 / 4095.0) * 255.0 + 0.5).clamp(0.0, 255.0) as u8)
            .collect()
    })
}

// ---------------------------------------------------------------------------------------------
// The views as the API returns them

/// The 3D lobe's grid (see `lobe`).
#[derive(Serialize)]
pub struct LobeOut {
    pub n_theta: usize,
    pub n_phi: usize,
    pub theta_max_deg: f64,
    pub values: Vec<f32>,
    pub max: f32,
}

/// The lobe over the upper hemisphere, or the whole sphere (twice the rings) if the material
/// transmits.
pub fn lobe_out(bsdf: &Bsdf, theta_i: f64, phi_i: f64, n_theta: usize, n_phi: usize) -> LobeOut {
    let t = transmits(bsdf);
    let theta_max = if t { PI } else { PI / 2.0 };
    let rings = if t { 2 * n_theta } else { n_theta };
    let values = lobe(bsdf, theta_i, phi_i, rings, n_phi, theta_max);
    let max = values.iter().copied().fold(0f32, f32::max);
    LobeOut { n_theta: rings, n_phi, theta_max_deg: theta_max.to_degrees(), values, max }
}

#[derive(Serialize)]
pub struct SliceOut {
    pub size: usize,
    pub phi_d_deg: f64,
    pub rgb: Vec<Option<f32>>,
    pub max: f32,
}

pub fn slice_out(bsdf: &Bsdf, phi_d: f64, size: usize) -> SliceOut {
    let rgb = slice(bsdf, phi_d, size);
    let max = rgb.iter().flatten().copied().fold(0f32, f32::max);
    SliceOut { size, phi_d_deg: phi_d.to_degrees(), rgb, max }
}

#[derive(Serialize)]
pub struct SphereOut {
    pub size: usize,
    /// `size` x `size` sRGB bytes (RGB), base64.
    pub rgb_base64: String,
}

#[derive(Serialize)]
pub struct ProbeOut {
    pub wo: [f64; 3],
    pub wi: [f64; 3],
    pub f: [f32; 3],
}

#[derive(Serialize)]
pub struct AlbedoOut {
    pub theta_deg: Vec<f64>,
    pub rgb: Vec<[f32; 3]>,
    /// Standard errors, for an estimate with a given sample count.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stderr: Option<Vec<[f32; 3]>>,
    /// The sample count per angle, or None for `Bsdf::rho_hd`.
    pub samples: Option<usize>,
}

pub fn albedo_out(bsdf: &Bsdf, steps: usize, phi: f64, samples: Option<usize>) -> AlbedoOut {
    let rows = albedo(bsdf, steps, phi, samples);
    AlbedoOut {
        theta_deg: rows.iter().map(|r| r.0).collect(),
        rgb: rows.iter().map(|r| r.1).collect(),
        stderr: samples.map(|_| rows.iter().map(|r| r.2.unwrap_or([0.0; 3])).collect()),
        samples,
    }
}

/// What `/api/views` computes (angles in radians).
#[derive(Clone, Debug)]
pub struct ViewParams {
    pub curves: CurveParams,
    pub lobe_n_theta: usize,
    pub lobe_n_phi: usize,
    pub slice_size: usize,
    pub sphere_size: usize,
    pub exposure: f64,
    /// (theta_o, phi_o) of the probe direction.
    pub probe: Option<(f64, f64)>,
}

/// Every view of one material at one incident direction (the albedo is added by the caller,
/// which caches it: it does not depend on the incident direction).
#[derive(Serialize)]
pub struct ViewsOut {
    pub transmits: bool,
    pub delta_only: bool,
    pub lobe: LobeOut,
    pub curves: Curves,
    pub slice: SliceOut,
    pub sphere: SphereOut,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub albedo: Option<Arc<AlbedoOut>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub probe: Option<ProbeOut>,
    pub compute_ms: f64,
}

pub fn all(bsdf: &Bsdf, p: &ViewParams) -> ViewsOut {
    let start = std::time::Instant::now();
    let c = &p.curves;
    let sphere = lit_sphere(bsdf, c.theta_i, c.phi_i, p.sphere_size, p.exposure);
    let probe = p.probe.map(|(t, ph)| {
        let wo = spherical_direction(t, ph);
        let wi = incident(c.theta_i, c.phi_i);
        let mut pairs = Pairs::with_capacity(1);
        pairs.push(wo, wi);
        ProbeOut { wo: wo.to_array(), wi: wi.to_array(), f: pairs.eval(bsdf)[0] }
    });
    let mut out = ViewsOut {
        transmits: transmits(bsdf),
        delta_only: delta_only(bsdf),
        lobe: lobe_out(bsdf, c.theta_i, c.phi_i, p.lobe_n_theta, p.lobe_n_phi),
        curves: curves(bsdf, c),
        slice: slice_out(bsdf, c.phi_d, p.slice_size),
        sphere: SphereOut {
            size: p.sphere_size,
            rgb_base64: base64::engine::general_purpose::STANDARD.encode(&sphere),
        },
        albedo: None,
        probe,
        compute_ms: 0.0,
    };
    out.compute_ms = start.elapsed().as_secs_f64() * 1e3;
    out
}

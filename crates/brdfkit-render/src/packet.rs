//! The path integrator sixteen samples at a time, in single precision with AVX-512.
//!
//! It computes the estimator of `render::li_path` (next-event estimation of the environment and
//! BSDF sampling, combined with the power heuristic, Russian roulette from depth 5) with the same
//! random numbers (`samples`), for the scenes it supports: an environment and no point or
//! directional lights, and materials that are one Lambertian lobe or one GGX microfacet
//! reflection lobe with Smith masking (separable or height-correlated) and any Fresnel term of
//! the core. Every other scene takes the scalar path. The lanes of a packet are samples of one
//! pixel, so that they hit nearby points and look up nearby texels.
#![allow(clippy::needless_range_loop)] // Loops over the three channels index several arrays.

use crate::env::{Alias, CELL_P_UNIT, CellAlias, Texel};
use crate::render::{Integrator, Settings, finish_pixel};
use crate::samples::{
    BSDF, DIM_STEP, LIGHT, OWEN_MUL, PERM_MUL, PixelKeys, ROULETTE, SOBOL1_REV, bounce_dim, index_bits,
};
use crate::scene::Scene;
use crate::simd::{ALL, D, F, M, U, acos, atan2, sincospi};
use brdfkit::bxdf::{Bxdf, Masking, TorranceSparrow};
use brdfkit::fresnel::Fresnel;
use brdfkit::microfacet::MicrofacetDistribution;

/// Three lanes-wide coordinates.
#[derive(Clone, Copy)]
struct V3 {
    x: F,
    y: F,
    z: F,
}

impl V3 {
    #[inline(always)]
    fn splat(v: [f32; 3]) -> V3 {
        V3 { x: F::splat(v[0]), y: F::splat(v[1]), z: F::splat(v[2]) }
    }
    #[inline(always)]
    fn dot(self, o: V3) -> F {
        self.x.mul_add(o.x, self.y.mul_add(o.y, self.z * o.z))
    }
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
    #[inline(always)]
    fn sub(self, o: V3) -> V3 {
        V3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
    #[inline(always)]
    fn scale(self, s: F) -> V3 {
        V3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    /// self + o s.
    #[inline(always)]
    fn add_scaled(self, o: V3, s: F) -> V3 {
        V3 { x: o.x.mul_add(s, self.x), y: o.y.mul_add(s, self.y), z: o.z.mul_add(s, self.z) }
    }
    #[inline(always)]
    fn neg(self) -> V3 {
        V3 { x: -self.x, y: -self.y, z: -self.z }
    }
    #[inline(always)]
    fn cross(self, o: V3) -> V3 {
        V3 {
            x: self.y.mul_add(o.z, -(self.z * o.y)),
            y: self.z.mul_add(o.x, -(self.x * o.z)),
            z: self.x.mul_add(o.y, -(self.y * o.x)),
        }
    }
    #[inline(always)]
    fn length2(self) -> F {
        self.dot(self)
    }
    #[inline(always)]
    fn normalize(self) -> V3 {
        self.scale(self.length2().rsqrt())
    }
    #[inline(always)]
    fn select(m: M, a: V3, b: V3) -> V3 {
        V3 { x: F::select(m, a.x, b.x), y: F::select(m, a.y, b.y), z: F::select(m, a.z, b.z) }
    }
}

/// RGB in lanes.
type C3 = [F; 3];

/// `[e(0), e(1), e(2)]` for an expression `e` of the channel `k`, written out (closures would
/// not inherit the target features of the kernel).
macro_rules! c3 {
    ($k:ident => $e:expr) => {
        [
            {
                let $k = 0usize;
                $e
            },
            {
                let $k = 1usize;
                $e
            },
            {
                let $k = 2usize;
                $e
            },
        ]
    };
}

#[inline(always)]
fn c3_zero() -> C3 {
    [F::zero(); 3]
}

/// The shading frame of `scene::sphere_frame`: the normal, and a tangent along the circles of
/// latitude about +Y.
#[derive(Clone, Copy)]
struct Frame {
    s: V3,
    t: V3,
    n: V3,
}

impl Frame {
    #[inline(always)]
    fn sphere(n: V3) -> Frame {
        let len2 = n.z.mul_add(n.z, n.x * n.x);
        let ok = len2.gt(F::splat(1e-12));
        let inv = len2.max(F::splat(1e-30)).rsqrt();
        let s =
            V3 { x: F::select(ok, n.z * inv, F::splat(1.0)), y: F::zero(), z: F::select(ok, -(n.x * inv), F::zero()) };
        Frame { s, t: n.cross(s), n }
    }
    #[inline(always)]
    fn to_local(self, v: V3) -> V3 {
        V3 { x: v.x.mul_add(self.s.x, v.z * self.s.z), y: v.dot(self.t), z: v.dot(self.n) }
    }
    #[inline(always)]
    fn to_world(self, v: V3) -> V3 {
        V3 {
            x: self.s.x.mul_add(v.x, self.t.x.mul_add(v.y, self.n.x * v.z)),
            y: self.t.y.mul_add(v.y, self.n.y * v.z),
            z: self.s.z.mul_add(v.x, self.t.z.mul_add(v.y, self.n.z * v.z)),
        }
    }
}

/// Fresnel terms in single precision.
#[derive(Clone, Copy, Debug)]
enum Fr {
    One,
    /// Conductor: eta^2 - k^2 and 4 eta^2 k^2 per channel.
    Conductor {
        a: [f32; 3],
        b: [f32; 3],
    },
    Schlick {
        r0: [f32; 3],
    },
    Dielectric {
        eta: f32,
    },
}

impl Fr {
    /// The reflectance at cosine `c` (in [0, 1]) to the microfacet normal.
    #[inline(always)]
    fn eval(&self, c: F) -> C3 {
        let one = F::splat(1.0);
        match *self {
            Fr::One => [one; 3],
            Fr::Conductor { a, b } => {
                // Born & Wolf 13.2 in real arithmetic (as `fresnel::fr_conductor_real`):
                // F = (t1 - 2ac) t3 / ((t1 + 2ac) (t3 + 2ac sin^2)), the three channels' divisions
                // done as one reciprocal (each denominator lies in [1e-2, 1e5]).
                let c = c.min(one).max(F::zero());
                let c2 = c * c;
                let s2 = one - c2;
                let s4 = s2 * s2;
                let [(n0, d0), (n1, d1), (n2, d2)] = c3!(k => {
                    let t0 = F::splat(a[k]) - s2;
                    let p = t0.mul_add(t0, F::splat(b[k])).sqrt_fast();
                    let ac2 = ((p + t0) * c2 * 2.0).sqrt_fast();
                    let t1 = p + c2;
                    let t3 = c2.mul_add(p, s4);
                    ((t1 - ac2) * t3, (t1 + ac2) * ac2.mul_add(s2, t3))
                });
                let inv = (d0 * d1 * d2).recip();
                let r = [n0 * d1 * d2 * inv, n1 * d0 * d2 * inv, n2 * d0 * d1 * inv];
                c3!(k => F::select(r[k].finite(), r[k], one))
            }
            Fr::Schlick { r0 } => {
                let m = one - c.abs().min(one);
                let m2 = m * m;
                let m5 = m2 * m2 * m;
                c3!(k => F::splat(1.0 - r0[k]).mul_add(m5, F::splat(r0[k])))
            }
            Fr::Dielectric { eta } => {
                let c = c.min(one);
                let sin2_t = (one - c * c) * (1.0 / (eta * eta));
                let tir = sin2_t.ge(one);
                let cos_t = (one - sin2_t).max(F::zero()).sqrt();
                let e = F::splat(eta);
                let ec = e * c;
                let ect = e * cos_t;
                let r_parl = (ec - cos_t) / (ec + cos_t);
                let r_perp = (c - ect) / (c + ect);
                let r = r_parl.mul_add(r_parl, r_perp * r_perp) * 0.5;
                [F::select(tir, one, r); 3]
            }
        }
    }
}

/// GGX microfacet reflection with Smith masking.
#[derive(Clone, Copy, Debug)]
struct Ggx {
    ax: f32,
    ay: f32,
    ax2: f32,
    ay2: f32,
    inv_ax2: f32,
    inv_ay2: f32,
    /// 1 / (pi ax ay).
    d_norm: f32,
    /// Component weight times reflectance, per channel.
    scale: [f32; 3],
    correlated: bool,
    fresnel: Fr,
}

/// What the models need of wo, computed once per vertex.
#[derive(Clone, Copy)]
struct Outgoing {
    wo: V3,
    /// sqrt(wo.z^2 + ax^2 wo.x^2 + ay^2 wo.y^2) (GGX only).
    so: F,
    /// Smith's G1(wo) (GGX only).
    g1o: F,
    /// G1(wo) / (4 wo.z): the density of a sampled direction is this times D (GGX only).
    pdf_scale: F,
}

#[derive(Clone, Copy, Debug)]
enum Material {
    Lambert { r_over_pi: [f32; 3], r: [f32; 3] },
    Ggx(Ggx),
}

/// A BSDF sample: the direction, f cos / pdf, the density, and the lanes where it exists.
struct Sampled {
    wi: V3,
    weight: C3,
    pdf: F,
    ok: M,
}

impl Material {
    fn from_bsdf(bsdf: &brdfkit::Bsdf) -> Option<Material> {
        let [c] = bsdf.components() else { return None };
        let w = c.weight;
        if !(w.min_component() >= 0.0 && w.is_finite()) {
            return None;
        }
        let f3 = |r: brdfkit::Rgb| [r[0] as f32, r[1] as f32, r[2] as f32];
        match &c.bxdf {
            Bxdf::Lambertian(l) => {
                let r = w * l.reflectance;
                Some(Material::Lambert { r_over_pi: f3(r * std::f64::consts::FRAC_1_PI), r: f3(r) })
            }
            Bxdf::TorranceSparrow(TorranceSparrow { reflectance, distribution, fresnel, masking }) => {
                let MicrofacetDistribution::Ggx { alpha_x, alpha_y } = *distribution else { return None };
                if !((1e-3..=10.0).contains(&alpha_x) && (1e-3..=10.0).contains(&alpha_y)) {
                    return None;
                }
                let correlated = match masking {
                    Masking::Smith => false,
                    Masking::SmithCorrelated => true,
                    Masking::VGroove => return None,
                };
                let fresnel = match *fresnel {
                    Fresnel::None => Fr::One,
                    Fresnel::Conductor { eta, k } => Fr::Conductor {
                        a: [0, 1, 2].map(|i| (eta[i] * eta[i] - k[i] * k[i]) as f32),
                        b: [0, 1, 2].map(|i| (4.0 * eta[i] * eta[i] * k[i] * k[i]) as f32),
                    },
                    Fresnel::Schlick { r0 } => Fr::Schlick { r0: f3(r0) },
                    Fresnel::Dielectric { eta } => Fr::Dielectric { eta: eta as f32 },
                };
                Some(Material::Ggx(Ggx {
                    ax: alpha_x as f32,
                    ay: alpha_y as f32,
                    ax2: (alpha_x * alpha_x) as f32,
                    ay2: (alpha_y * alpha_y) as f32,
                    inv_ax2: (1.0 / (alpha_x * alpha_x)) as f32,
                    inv_ay2: (1.0 / (alpha_y * alpha_y)) as f32,
                    d_norm: (1.0 / (std::f64::consts::PI * alpha_x * alpha_y)) as f32,
                    scale: f3(w * *reflectance),
                    correlated,
                    fresnel,
                }))
            }
            _ => None,
        }
    }

    #[inline(always)]
    fn outgoing(&self, wo: V3) -> Outgoing {
        match self {
            Material::Lambert { .. } => Outgoing { wo, so: F::zero(), g1o: F::zero(), pdf_scale: F::zero() },
            Material::Ggx(g) => {
                let so = g.projected(wo);
                // G1(wo) = 2 wo.z / (wo.z + so); G1(wo) / (4 wo.z) = 1 / (2 (wo.z + so)).
                let inv = (wo.z + so).recip();
                Outgoing { wo, so, g1o: (wo.z + wo.z) * inv, pdf_scale: inv * 0.5 }
            }
        }
    }

    /// f(wo, wi) and the density of sampling wi, for unit local directions.
    #[inline(always)]
    fn eval_pdf(&self, o: &Outgoing, wi: V3) -> (C3, F) {
        let wo = o.wo;
        let up = wo.z.gt(F::zero()) & wi.z.gt(F::zero());
        match self {
            Material::Lambert { r_over_pi, .. } => {
                let f = c3!(k => F::splat(r_over_pi[k]).keep(up));
                (f, (wi.z * std::f32::consts::FRAC_1_PI).keep(up))
            }
            Material::Ggx(g) => {
                let h = wo.add(wi);
                let len2 = h.length2();
                let ok = up & len2.gt(F::zero());
                let h = h.scale(len2.max(F::splat(1e-30)).rsqrt());
                let d = g.d(h);
                let pdf = o.g1o * d / (wo.z * 4.0);
                let si = g.projected(wi);
                let common =
                    if g.correlated { d / (so_iz(o.so, wi.z, si, wo.z) * 2.0) } else { pdf * 2.0 / (wi.z + si) };
                let fr = g.fresnel.eval(wo.dot(h));
                let ok = ok & common.finite() & pdf.finite();
                let f = c3!(k => (fr[k] * common * g.scale[k]).keep(ok));
                (f, pdf.keep(ok))
            }
        }
    }

    /// Sample wi with the canonical numbers (u1, u2).
    #[inline(always)]
    fn sample(&self, o: &Outgoing, u1: F, u2: F) -> Sampled {
        let wo = o.wo;
        let one = F::splat(1.0);
        match self {
            Material::Lambert { r, .. } => {
                // Malley's method through Shirley & Chiu's concentric map, as
                // `sampling::sample_cosine_hemisphere`.
                let ox = u1.mul_add(F::splat(2.0), F::splat(-1.0));
                let oy = u2.mul_add(F::splat(2.0), F::splat(-1.0));
                let xmaj = ox.abs().gt(oy.abs());
                let rad = F::select(xmaj, ox, oy);
                let ratio = F::select(xmaj, oy / ox, ox / oy);
                let t = F::select(xmaj, ratio * 0.25, ratio.neg_mul_add(F::splat(0.25), F::splat(0.5)));
                let (s, c) = sincospi(t);
                let centre = ox.abs().max(oy.abs()).le(F::zero());
                let dx = (rad * c).keep(!centre);
                let dy = (rad * s).keep(!centre);
                let z = (one - dx * dx - dy * dy).max(F::zero()).sqrt();
                let wi = V3 { x: dx, y: dy, z };
                let pdf = z * std::f32::consts::FRAC_1_PI;
                let ok = wo.z.gt(F::zero()) & z.gt(F::zero()) & pdf.gt(F::zero());
                Sampled { wi, weight: c3!(k => F::splat(r[k])), pdf, ok }
            }
            Material::Ggx(g) => {
                // Visible normals (Heitz 2018), as `microfacet::sample_ggx_visible`.
                let (ax, ay) = (F::splat(g.ax), F::splat(g.ay));
                let vh = V3 { x: ax * wo.x, y: ay * wo.y, z: wo.z }.normalize();
                let l2 = vh.x.mul_add(vh.x, vh.y * vh.y);
                let has = l2.gt(F::zero());
                let inv = l2.max(F::splat(1e-30)).rsqrt();
                let t1 = V3 { x: F::select(has, -(vh.y * inv), one), y: (vh.x * inv).keep(has), z: F::zero() };
                let t2 = vh.cross(t1);
                let r = u1.sqrt_fast();
                let (sp, cp) = sincospi(u2 + u2);
                let p1 = r * cp;
                let p2 = r * sp;
                let s = (one + vh.z) * 0.5;
                let p2 = (one - s).mul_add(p1.neg_mul_add(p1, one).sqrt_fast(), s * p2);
                let pz = (one - p1 * p1 - p2 * p2).sqrt_fast();
                let nh = V3 {
                    x: p1.mul_add(t1.x, p2.mul_add(t2.x, pz * vh.x)),
                    y: p1.mul_add(t1.y, p2.mul_add(t2.y, pz * vh.y)),
                    z: p2.mul_add(t2.z, pz * vh.z),
                };
                let wh = V3 { x: ax * nh.x, y: ay * nh.y, z: nh.z.max(F::splat(1e-9)) }.normalize();
                let oh = wo.dot(wh);
                let wi = wh.scale(oh + oh).sub(wo);
                let d = g.d(wh);
                let pdf = o.pdf_scale * d;
                let si = g.projected(wi);
                // f cos(theta_i) / pdf = F G / G1(wo): F G1(wi) for separable masking.
                let gw = if g.correlated {
                    wi.z * (wo.z + o.so) * so_iz(o.so, wi.z, si, wo.z).recip()
                } else {
                    (wi.z + wi.z) * (wi.z + si).recip()
                };
                let fr = g.fresnel.eval(oh);
                let ok = wo.z.gt(F::zero())
                    & oh.gt(F::zero())
                    & wi.z.gt(F::zero())
                    & pdf.gt(F::zero())
                    & pdf.finite()
                    & gw.finite();
                Sampled { wi, weight: c3!(k => fr[k] * gw * g.scale[k]), pdf, ok }
            }
        }
    }
}

/// so wi.z + si wo.z (the height-correlated masking denominator).
#[inline(always)]
fn so_iz(so: F, iz: F, si: F, oz: F) -> F {
    so.mul_add(iz, si * oz)
}

impl Ggx {
    /// D(h) for a unit h.
    #[inline(always)]
    fn d(&self, h: V3) -> F {
        let t = (h.x * h.x).mul_add(F::splat(self.inv_ax2), (h.y * h.y).mul_add(F::splat(self.inv_ay2), h.z * h.z));
        (t * t).recip() * self.d_norm
    }
    /// sqrt(w.z^2 + ax^2 w.x^2 + ay^2 w.y^2): G1(w) = 2 w.z / (w.z + this).
    #[inline(always)]
    fn projected(&self, w: V3) -> F {
        (w.x * w.x).mul_add(F::splat(self.ax2), (w.y * w.y).mul_add(F::splat(self.ay2), w.z * w.z)).sqrt_fast()
    }
}

/// A sphere in single precision.
#[derive(Clone, Copy, Debug)]
struct Ball {
    c: [f32; 3],
    r: f32,
    inv_r: f32,
    material: u32,
}

/// The environment's tables, read in place.
struct Env<'a> {
    texels: &'a [Texel],
    rows: &'a [Alias],
    cols: &'a [CellAlias],
    width: u32,
    height: u32,
}

/// What a ray hit.
struct Hit {
    hit: M,
    t: F,
    sphere: U,
    centre: V3,
    inv_r: F,
    material: U,
}

/// The scene as the packet integrator sees it.
pub(crate) struct Packet<'a> {
    origin: [f32; 3],
    forward: [f64; 3],
    right: [f64; 3],
    up: [f64; 3],
    width: usize,
    height: usize,
    balls: Vec<Ball>,
    materials: Vec<Material>,
    env: Env<'a>,
    show_background: bool,
    spp: usize,
    max_depth: usize,
    seed: u64,
    stratified: bool,
}

impl<'a> Packet<'a> {
    /// The packet integrator for this scene, if it supports it and the CPU can run it.
    pub(crate) fn new(scene: &'a Scene, settings: &Settings) -> Option<Packet<'a>> {
        if !crate::simd::available() || !scene.lights.is_empty() {
            return None;
        }
        let max_depth = match settings.integrator {
            Integrator::Local => return None,
            Integrator::Direct => 2,
            Integrator::Path => settings.max_depth,
        };
        let env = scene.env.as_deref()?;
        let materials = scene.materials.iter().map(Material::from_bsdf).collect::<Option<Vec<_>>>()?;
        let cam = &scene.camera;
        let (w, h) = (cam.width as f64, cam.height as f64);
        let aspect = w / h;
        let t = cam.tan_half_fov;
        let v3 = |v: brdfkit::Vec3| [v.x, v.y, v.z];
        let balls = scene
            .spheres
            .iter()
            .map(|s| Ball {
                c: [s.center.x as f32, s.center.y as f32, s.center.z as f32],
                r: s.radius as f32,
                inv_r: (1.0 / s.radius) as f32,
                material: s.material as u32,
            })
            .collect();
        Some(Packet {
            origin: [cam.position.x as f32, cam.position.y as f32, cam.position.z as f32],
            forward: v3(cam.forward),
            right: v3(cam.right * (t * aspect)),
            up: v3(cam.up * t),
            width: cam.width,
            height: cam.height,
            balls,
            materials,
            env: Env {
                texels: &env.texels,
                rows: &env.rows,
                cols: &env.cols,
                width: env.width as u32,
                height: env.height as u32,
            },
            show_background: scene.show_background,
            spp: settings.spp,
            max_depth,
            seed: settings.seed,
            stratified: settings.stratify && settings.spp > 1,
        })
    }

    /// The mean and the variance of the mean of pixel (x, y), as `render::render_pixel`.
    pub(crate) fn render_pixel(&self, x: usize, y: usize) -> ([f32; 3], [f32; 3]) {
        // SAFETY: `new` checked that the CPU has the features.
        unsafe { self.render_pixel_avx512(x, y) }
    }

    #[target_feature(enable = "avx512f,avx512dq,avx512bw,avx512vl,fma")]
    fn render_pixel_avx512(&self, x: usize, y: usize) -> ([f32; 3], [f32; 3]) {
        let keys = PixelKeys::new(self.seed, (y * self.width + x) as u64);
        let n = self.spp;
        // Sums of the samples and of their squares, per channel, in double precision.
        let mut sums = [D::zero(); 6];
        let mut sums2 = [D::zero(); 6];
        // The film position of the pixel's corner and the steps across it, as
        // `Camera::ray_direction` computes them.
        let (w, h) = (self.width as f64, self.height as f64);
        let sx0 = 2.0 * x as f64 / w - 1.0;
        let sy0 = 1.0 - 2.0 * y as f64 / h;
        let corner: [f32; 3] =
            std::array::from_fn(|k| (self.forward[k] + self.right[k] * sx0 + self.up[k] * sy0) as f32);
        let step_x: [f32; 3] = std::array::from_fn(|k| (self.right[k] * 2.0 / w) as f32);
        let step_y: [f32; 3] = std::array::from_fn(|k| (-self.up[k] * 2.0 / h) as f32);
        let strat = Strata::new(&keys, n as u32, self.stratified);
        let nums = Numbers { k1: U::splat(keys.k1), k2: U::splat(keys.k2), strat: &strat };
        let mut base = 0usize;
        while base < n {
            // A group of up to GROUP packets goes through each stage together, so that the
            // memory accesses of the packets' environment lookups overlap.
            let count = (n - base).div_ceil(16).min(GROUP);
            let mut paths = [Path::EMPTY; GROUP];
            for (k, path) in paths.iter_mut().enumerate().take(count) {
                let first = base + 16 * k;
                let lanes = (n - first).min(16);
                let m: M = if lanes == 16 { ALL } else { ((1u32 << lanes) - 1) as M };
                *path = self.camera_path(&nums, U::iota() + U::splat(first as u32), m, corner, step_x, step_y);
            }
            self.trace(&nums, &mut paths[..count]);
            for path in paths.iter().take(count) {
                // A non-finite sample counts as zero, as in `render_pixel`.
                let ok = path.m & path.l[0].finite() & path.l[1].finite() & path.l[2].finite();
                for (c, lc) in path.l.iter().enumerate() {
                    let (lo, hi) = D::halves(lc.keep(ok));
                    sums[2 * c] = sums[2 * c] + lo;
                    sums[2 * c + 1] = sums[2 * c + 1] + hi;
                    sums2[2 * c] = lo.mul_add(lo, sums2[2 * c]);
                    sums2[2 * c + 1] = hi.mul_add(hi, sums2[2 * c + 1]);
                }
            }
            base += 16 * count;
        }
        let sum = c3!(c => (sums[2 * c] + sums[2 * c + 1]).sum());
        let sum2 = c3!(c => (sums2[2 * c] + sums2[2 * c + 1]).sum());
        finish_pixel(n, sum, sum2)
    }

    /// The camera rays of samples `i` (the lanes of `m`).
    #[inline(always)]
    fn camera_path(&self, nums: &Numbers, i: U, m: M, corner: [f32; 3], step_x: [f32; 3], step_y: [f32; 3]) -> Path {
        let sh = mix32(i ^ nums.k1);
        let (jx, jy) = nums.pair(sh, i, 0);
        let d = V3::splat(corner)
            .add_scaled(V3::splat(step_x), jx.unit_f32())
            .add_scaled(V3::splat(step_y), jy.unit_f32())
            .normalize();
        Path {
            o: V3::splat(self.origin),
            d,
            beta: [F::splat(1.0); 3],
            l: c3_zero(),
            m,
            active: m,
            skip: U::splat(u32::MAX),
            prev_pdf: F::zero(),
            sh,
            i,
            p: V3::splat([0.0; 3]),
            normal: V3::splat([0.0; 3]),
            sphere: U::splat(u32::MAX),
            material: U::splat(0),
        }
    }

    /// Trace a group of packets to the end, stage by stage.
    #[inline(always)]
    fn trace(&self, nums: &Numbers, paths: &mut [Path]) {
        let mut depth = 0usize;
        loop {
            // Intersections, and the environment seen by the rays that leave the scene.
            let mut any = false;
            for path in paths.iter_mut() {
                if path.active != 0 {
                    self.stage_hit(path, depth);
                    any |= path.active != 0;
                }
            }
            if !any {
                break;
            }
            // Environment samples for next-event estimation.
            let mut samples = [EnvSample::EMPTY; GROUP];
            let dims = bounce_dim(depth);
            for (path, es) in paths.iter().zip(samples.iter_mut()) {
                if path.active != 0 {
                    let (u0, u1) = nums.pair(path.sh, path.i, dims + LIGHT);
                    *es = self.env_sample(u0, u1.unit_f32(), path.active);
                }
            }
            // Shading: the light sample, the BSDF sample, the next ray.
            for (path, es) in paths.iter_mut().zip(samples.iter()) {
                if path.active != 0 {
                    self.stage_shade(nums, path, es, depth);
                }
            }
            depth += 1;
        }
    }

    /// Intersect the paths' rays; add the environment where they leave the scene; keep the
    /// lanes that hit a surface at which the path may continue.
    #[inline(always)]
    fn stage_hit(&self, path: &mut Path, depth: usize) {
        let hit = self.intersect(path.o, path.d, path.skip, path.active);
        let miss = path.active & !hit.hit;
        if miss != 0 {
            if depth == 0 {
                if self.show_background {
                    let (le, _) = self.env_eval(path.d, miss, false);
                    for c in 0..3 {
                        path.l[c] = path.l[c] + le[c].keep(miss);
                    }
                }
            } else {
                let (le, pdf_l) = self.env_eval(path.d, miss, true);
                let p2 = path.prev_pdf * path.prev_pdf;
                let w = p2 / pdf_l.mul_add(pdf_l, p2);
                let w = w.keep(miss & w.finite());
                for c in 0..3 {
                    path.l[c] = (path.beta[c] * le[c]).mul_add(w, path.l[c]);
                }
            }
        }
        path.active &= hit.hit;
        if depth + 1 >= self.max_depth {
            path.active = 0;
        }
        if path.active == 0 {
            return;
        }
        let p = path.o.add_scaled(path.d, hit.t);
        path.p = p;
        path.normal = p.sub(hit.centre).scale(hit.inv_r);
        path.sphere = hit.sphere;
        path.material = hit.material;
    }

    /// Next-event estimation with the environment sample `es`, then the BSDF sample that
    /// continues the path.
    #[inline(always)]
    fn stage_shade(&self, nums: &Numbers, path: &mut Path, es: &EnvSample, depth: usize) {
        let active = path.active;
        let frame = Frame::sphere(path.normal);
        let wo = frame.to_local(path.d.neg());
        let dims = bounce_dim(depth);
        let (ub0, ub1) = nums.pair(path.sh, path.i, dims + BSDF);
        let (ub0, ub1) = (ub0.unit_f32(), ub1.unit_f32());
        let wi_l = frame.to_local(es.dir);
        let blocked = self.occluded(path.p, es.dir, path.sphere, es.ok);
        let light_ok = es.ok & !blocked;
        let mut next_d = path.d;
        let mut next_ok: M = 0;
        let mut next_pdf = path.prev_pdf;
        let mut beta = path.beta;
        for (k, mat) in self.materials.iter().enumerate() {
            let mk = if self.materials.len() == 1 { active } else { active & path.material.eq(U::splat(k as u32)) };
            if mk == 0 {
                continue;
            }
            let og = mat.outgoing(wo);
            let lk = mk & light_ok;
            if lk != 0 {
                let (f, pdf_b) = mat.eval_pdf(&og, wi_l);
                // f le cos w / pdf_l with w = pdf_l^2 / (pdf_l^2 + pdf_b^2).
                let g = wi_l.z.abs() * es.pdf / es.pdf.mul_add(es.pdf, pdf_b * pdf_b);
                let g = g.keep(lk & g.finite());
                for c in 0..3 {
                    path.l[c] = (beta[c] * f[c] * es.le[c]).mul_add(g, path.l[c]);
                }
            }
            let s = mat.sample(&og, ub0, ub1);
            let ok = mk & s.ok;
            for c in 0..3 {
                beta[c] = F::select(mk, beta[c] * s.weight[c], beta[c]);
            }
            next_d = V3::select(ok, frame.to_world(s.wi).normalize(), next_d);
            next_pdf = F::select(ok, s.pdf, next_pdf);
            next_ok |= ok;
        }
        // Paths end where sampling failed or the throughput is black or not finite.
        let mut alive = next_ok;
        let mut nonzero: M = 0;
        for b in &beta {
            alive &= b.finite();
            nonzero |= b.gt(F::zero());
        }
        let mut active = active & alive & nonzero;
        path.o = path.p;
        path.d = next_d;
        path.prev_pdf = next_pdf;
        path.skip = path.sphere;
        if depth + 1 >= 5 && active != 0 {
            let q = beta[0].max(beta[1]).max(beta[2]).min(F::splat(0.95));
            let u = nums.single(path.sh, path.i, dims + ROULETTE).unit_f32();
            active &= u.lt(q);
            let inv = F::splat(1.0) / q;
            for bc in &mut beta {
                *bc = F::select(active, *bc * inv, *bc);
            }
        }
        path.beta = beta;
        path.active = active;
    }

    /// The nearest sphere along o + t d, as `Scene::intersect`.
    #[inline(always)]
    fn intersect(&self, o: V3, d: V3, skip: U, m: M) -> Hit {
        let mut best_t = F::splat(f32::INFINITY);
        let mut hit: M = 0;
        let mut sphere = U::splat(u32::MAX);
        let mut centre = V3::splat([0.0; 3]);
        let mut inv_r = F::zero();
        let mut material = U::splat(0);
        for (k, s) in self.balls.iter().enumerate() {
            let c = V3::splat(s.c);
            let oc = o.sub(c);
            let b = oc.dot(d);
            let own = skip.eq(U::splat(k as u32));
            // Leaving this sphere: the other root, -2 b.
            let t_own = -(b + b);
            let r2 = F::splat(s.r * s.r);
            let cc = oc.length2() - r2;
            let perp = oc.add_scaled(d, -b);
            let disc = r2 - perp.length2();
            let sq = disc.max(F::zero()).sqrt();
            let q = F::select(b.gt(F::zero()), -b - sq, sq - b);
            let a0 = cc / q;
            let t0 = a0.min(q);
            let t1 = a0.max(q);
            let eps = F::splat(1e-9);
            let t_other = F::select(t0.gt(eps), t0, t1);
            let other_ok = disc.ge(F::zero()) & t_other.gt(eps);
            let t = F::select(own, t_own, t_other);
            let ok = m & ((own & b.lt(F::zero())) | (!own & other_ok));
            let better = ok & t.gt(F::zero()) & t.lt(best_t);
            best_t = F::select(better, t, best_t);
            hit |= better;
            sphere = U::select(better, U::splat(k as u32), sphere);
            centre = V3::select(better, c, centre);
            inv_r = F::select(better, F::splat(s.inv_r), inv_r);
            material = U::select(better, U::splat(s.material), material);
        }
        Hit { hit, t: best_t, sphere, centre, inv_r, material }
    }

    /// Whether a sphere blocks the ray from o (on sphere `skip`) along d, as `Scene::occluded`
    /// with no distance limit.
    #[inline(always)]
    fn occluded(&self, o: V3, d: V3, skip: U, m: M) -> M {
        let mut blocked: M = 0;
        for (k, s) in self.balls.iter().enumerate() {
            let oc = o.sub(V3::splat(s.c));
            let b = oc.dot(d);
            let own = skip.eq(U::splat(k as u32));
            let own_blocked = own & b.lt(F::zero());
            let r2 = F::splat(s.r * s.r);
            let cc = oc.length2() - r2;
            let away = cc.gt(F::zero()) & b.gt(F::zero());
            let perp = oc.add_scaled(d, -b);
            let disc = r2 - perp.length2();
            let sq = disc.max(F::zero()).sqrt();
            let (t0, t1) = (-b - sq, sq - b);
            let eps = F::splat(1e-9);
            let crosses = t0.gt(eps) | (t0.le(eps) & t1.gt(eps));
            let other = !own & !away & disc.ge(F::zero()) & crosses;
            blocked |= m & (own_blocked | other);
        }
        blocked
    }

    /// Bilinear lookup in cell (i, j) at (fx, fy), and the cell's density in (u, v).
    #[inline(always)]
    fn bilerp(&self, i: U, j: U, fx: F, fy: F, m: M, with_pdf: bool) -> (C3, F) {
        let e = &self.env;
        let stride = e.width + 1;
        let idx = (j.wrapping_mul(U::splat(stride)) + i).shl(2);
        let base = e.texels.as_ptr() as *const f32;
        let row = 4 * stride as usize;
        // SAFETY: i < W and j < H - 1, so the four texels lie in the (W + 1) x H table.
        unsafe {
            let out = c3!(c => {
                let a = F::gather(base.add(c), idx, m);
                let b = F::gather(base.add(4 + c), idx, m);
                let cc = F::gather(base.add(row + c), idx, m);
                let dd = F::gather(base.add(row + 4 + c), idx, m);
                let top = (b - a).mul_add(fx, a);
                let bot = (dd - cc).mul_add(fx, cc);
                (bot - top).mul_add(fy, top)
            });
            (out, if with_pdf { F::gather(base.add(3), idx, m) } else { F::zero() })
        }
    }

    /// Radiance from unit direction d and (`with_pdf`) its solid-angle density under
    /// `env_sample`.
    #[inline(always)]
    fn env_eval(&self, d: V3, m: M, with_pdf: bool) -> (C3, F) {
        let e = &self.env;
        let inv_2pi = 0.5 * std::f32::consts::FRAC_1_PI;
        let mut u = atan2(d.x, -d.z) * inv_2pi;
        u = F::select(u.lt(F::zero()), u + 1.0, u);
        u = F::select(u.ge(F::splat(1.0)), u - 1.0, u);
        let v = acos(d.y) * std::f32::consts::FRAC_1_PI;
        let (wf, hm1) = (e.width as f32, (e.height - 1) as f32);
        let mut x = u.mul_add(F::splat(wf), F::splat(-0.5));
        x = F::select(x.lt(F::zero()), x + wf, x);
        let y = v * hm1;
        let i = x.floor().to_u32().min(U::splat(e.width - 1));
        let j = y.floor().to_u32().min(U::splat(e.height - 2));
        let one = F::splat(1.0);
        let fx = (x - i.to_f32()).max(F::zero()).min(one);
        let fy = (y - j.to_f32()).max(F::zero()).min(one);
        let (le, p) = self.bilerp(i, j, fx, fy, m, with_pdf);
        if !with_pdf {
            return (le, F::zero());
        }
        let st = d.y.neg_mul_add(d.y, one).sqrt_fast();
        let pdf = (p * (st * (2.0 * std::f32::consts::PI * std::f32::consts::PI)).max(F::splat(1e-30)).recip())
            .keep(st.gt(F::zero()));
        (le, pdf)
    }

    /// A direction drawn as `EnvMap::sample`: a row and a cell from the alias tables (the row
    /// from the 32 bits of `ux` in integer arithmetic), then a point in the cell.
    #[inline(always)]
    fn env_sample(&self, ux: U, uy: F, m: M) -> EnvSample {
        let e = &self.env;
        let nrows = e.height - 1;
        let one = F::splat(1.0);
        let j0 = ux.mul_hi(U::splat(nrows)).min(U::splat(nrows - 1));
        let frac = ux.wrapping_mul(U::splat(nrows)).unit_f32();
        let rows = e.rows.as_ptr() as *const u32;
        // SAFETY: j0 < nrows, the length of the row table.
        let (rp, ra) = unsafe {
            let k = j0.shl(1);
            (F::gather(rows as *const f32, k, m), U::gather(rows.add(1), k, m))
        };
        let keep = frac.lt(rp);
        let r = remap(keep, frac, rp);
        let j = U::select(keep, j0, ra);
        let s2 = r * e.width as f32;
        let i0 = s2.floor().to_u32().min(U::splat(e.width - 1));
        let f2 = s2 - i0.to_f32();
        let cols = e.cols.as_ptr() as *const u32;
        // SAFETY: j < nrows and i0 < W index the W x (H - 1) cell table.
        let cell = unsafe { U::gather(cols, j.wrapping_mul(U::splat(e.width)) + i0, m) };
        let cp = cell.shr_const::<16>().to_f32() * (1.0 / CELL_P_UNIT as f32);
        let ca = cell & U::splat(0xffff);
        let keep = f2.lt(cp);
        let fx = remap(keep, f2, cp);
        let i = U::select(keep, i0, ca);
        let fy = uy;
        let wf = e.width as f32;
        let mut uu = (i.to_f32() + 0.5 + fx) * (1.0 / wf);
        uu = F::select(uu.ge(one), uu - 1.0, uu);
        let vv = (j.to_f32() + fy) * (1.0 / nrows as f32);
        let (st, ct) = sincospi(vv);
        let (sp, cp) = sincospi(uu + uu);
        let dir = V3 { x: st * sp, y: ct, z: -(st * cp) }.normalize();
        let (le, p) = self.bilerp(i, j, fx, fy, m, true);
        let pdf = p * (st * (2.0 * std::f32::consts::PI * std::f32::consts::PI)).max(F::splat(1e-30)).recip();
        let ok = m & st.gt(F::zero()) & pdf.gt(F::zero()) & pdf.finite();
        EnvSample { dir, le, pdf, ok }
    }
}

#[derive(Clone, Copy)]
struct EnvSample {
    dir: V3,
    le: C3,
    pdf: F,
    ok: M,
}

impl EnvSample {
    // SAFETY: all-zero bits are valid for every field.
    const EMPTY: EnvSample = unsafe { std::mem::zeroed() };
}

/// Packets of the samples of a pixel that go through the stages together.
const GROUP: usize = 4;

/// The state of sixteen paths.
#[derive(Clone, Copy)]
struct Path {
    o: V3,
    d: V3,
    beta: C3,
    /// The radiance gathered so far.
    l: C3,
    /// The lanes that hold samples.
    m: M,
    /// The lanes whose path goes on.
    active: M,
    /// The sphere the ray leaves (u32::MAX for none).
    skip: U,
    /// The density of the BSDF sample that produced the ray.
    prev_pdf: F,
    /// `PixelKeys::sample_hash` of each lane's sample, and the sample index.
    sh: U,
    i: U,
    /// The surface hit by the ray (set by `stage_hit`).
    p: V3,
    normal: V3,
    sphere: U,
    material: U,
}

impl Path {
    // SAFETY (of the zeroed constants): all-zero bits are valid for every field.
    const EMPTY: Path = unsafe { std::mem::zeroed() };
}

/// The random numbers of a pixel.
struct Numbers<'s> {
    k1: U,
    k2: U,
    strat: &'s Strata,
}

impl Numbers<'_> {
    /// `PixelKeys::independent` in lanes, for samples with `sample_hash` sh.
    #[inline(always)]
    fn indep(&self, sh: U, d: u32) -> U {
        mix32((sh + U::splat(d.wrapping_mul(DIM_STEP))) ^ self.k2)
    }

    /// The pair of dimensions starting at `d` of samples i, as `SampleNumbers::get_2d`.
    #[inline(always)]
    fn pair(&self, sh: U, i: U, d: u32) -> (U, U) {
        if self.strat.on { self.strat.pair(i, d) } else { (self.indep(sh, d), self.indep(sh, d + 1)) }
    }

    /// A single dimension, as `SampleNumbers::get`.
    #[inline(always)]
    fn single(&self, sh: U, i: U, d: u32) -> U {
        if self.strat.on { self.strat.single(i, d) } else { self.indep(sh, d) }
    }
}

/// `frac` in [0, 1) remapped to [0, 1) after an alias table's choice: frac / p where the entry
/// was kept (frac < p), else (frac - p) / (1 - p).
#[inline(always)]
fn remap(keep: M, frac: F, p: F) -> F {
    let one = F::splat(1.0);
    let num = F::select(keep, frac, frac - p);
    let den = F::select(keep, p, one - p);
    (num / den).max(F::zero()).min(one)
}

/// `samples::mix32` in lanes.
#[inline(always)]
fn mix32(x: U) -> U {
    let x = x ^ x.shr_const::<16>();
    let x = x.wrapping_mul(U::splat(0x7feb_352d));
    let x = x ^ x.shr_const::<15>();
    let x = x.wrapping_mul(U::splat(0x846c_a68b));
    x ^ x.shr_const::<16>()
}

/// `SOBOL1_REV` combined four bits at a time: entry v of table m is the XOR of the direction
/// numbers 4 m + b for the set bits b of v.
const SOBOL1_NIBBLES: [[u32; 16]; 8] = {
    let mut t = [[0u32; 16]; 8];
    let mut m = 0;
    while m < 8 {
        let mut v = 0;
        while v < 16 {
            let mut b = 0;
            while b < 4 {
                if v >> b & 1 != 0 {
                    t[m][v] ^= SOBOL1_REV[4 * m + b];
                }
                b += 1;
            }
            v += 1;
        }
        m += 1;
    }
    t
};

/// The stratified dimensions of a pixel: `samples::stratified_2d` and `stratified_1d` in lanes,
/// with the keys of the first bounce's dimensions computed once per pixel.
struct Strata {
    on: bool,
    n: u32,
    bits: u32,
    mask: u32,
    pixel: PixelKeys,
    /// Permutation key and the two scramble seeds of the pairs at dimensions 0, light, BSDF.
    keys: [(u32, u32, u32); 3],
}

impl Strata {
    fn new(keys: &PixelKeys, n: u32, on: bool) -> Strata {
        let bits = index_bits(n);
        let mask = if bits >= 32 { u32::MAX } else { (1u32 << bits) - 1 };
        let b = bounce_dim(0);
        let k = |d: u32| (keys.perm_key(d), keys.scramble_seed(d), keys.scramble_seed(d + 1));
        Strata { on, n, bits, mask, pixel: *keys, keys: [k(0), k(b + LIGHT), k(b + BSDF)] }
    }

    /// The pair of dimensions starting at `d`.
    #[inline(always)]
    fn pair(&self, i: U, d: u32) -> (U, U) {
        let b = bounce_dim(0);
        let (key, s0, s1) = match d {
            0 => self.keys[0],
            _ if d == b + LIGHT => self.keys[1],
            _ if d == b + BSDF => self.keys[2],
            _ => (self.pixel.perm_key(d), self.pixel.scramble_seed(d), self.pixel.scramble_seed(d + 1)),
        };
        let j = self.permute(i, key);
        // The second coordinate: the XOR of the direction numbers of j's set bits, four bits
        // at a time from tables of the sixteen combinations.
        let mut x1 = U::splat(0);
        for (m, t) in SOBOL1_NIBBLES.iter().enumerate().take(self.bits.div_ceil(4) as usize) {
            x1 = x1 ^ j.shr(4 * m as u32).lookup16(U::from_array(*t));
        }
        (owen(j, s0), owen(x1, s1))
    }

    /// The single dimension `d`.
    #[inline(always)]
    fn single(&self, i: U, d: u32) -> U {
        owen(self.permute(i, self.pixel.perm_key(d)), self.pixel.scramble_seed(d))
    }

    /// `samples::permute` in lanes.
    #[inline(always)]
    fn permute(&self, i: U, key: u32) -> U {
        if self.bits == 0 {
            return U::splat(0);
        }
        let n = U::splat(self.n);
        let mut x = self.round(i, key);
        // Lanes past the last sample (i >= n) may sit on cycles that never fall below n.
        let mut pending = !x.lt(n) & i.lt(n);
        while pending != 0 {
            x = U::select(pending, self.round(x, key), x);
            pending &= !x.lt(n);
        }
        x
    }

    /// `samples::perm_round` in lanes.
    #[inline(always)]
    fn round(&self, x: U, key: u32) -> U {
        let s = self.bits.div_ceil(2).max(1);
        let mask = U::splat(self.mask);
        let x = (x ^ U::splat(key)) & mask;
        let x = x.wrapping_mul(U::splat(PERM_MUL[0])) & mask;
        let x = x ^ x.shr(s);
        let x = (x + U::splat(key >> 8)).wrapping_mul(U::splat(PERM_MUL[1])) & mask;
        let x = x ^ x.shr(s);
        let x = (x ^ U::splat(key >> 16)).wrapping_mul(U::splat(PERM_MUL[2])) & mask;
        x ^ x.shr(s)
    }
}

/// `samples::owen_scramble_rev` in lanes.
#[inline(always)]
fn owen(x: U, seed: u32) -> U {
    let x = x + U::splat(seed);
    let x = x ^ x.wrapping_mul(U::splat(OWEN_MUL[0]));
    let x = x + U::splat(seed.rotate_left(13) | 1);
    let x = x ^ x.wrapping_mul(U::splat(OWEN_MUL[1]));
    let x = x ^ x.wrapping_mul(U::splat(OWEN_MUL[2]));
    x.reverse_bits()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::samples::SampleNumbers;

    #[target_feature(enable = "avx512f,avx512dq,avx512bw,avx512vl,fma")]
    fn check_numbers() {
        for n in [1u32, 2, 7, 16, 64, 100, 256] {
            for strat_on in [false, true] {
                let keys = PixelKeys::new(42, 777);
                let strat = Strata::new(&keys, n, strat_on && n > 1);
                for base in (0..n).step_by(16) {
                    let i = U::iota() + U::splat(base);
                    for d in
                        [0, bounce_dim(0) + LIGHT, bounce_dim(0) + BSDF, bounce_dim(1) + LIGHT, bounce_dim(2) + BSDF]
                    {
                        if !strat.on {
                            continue;
                        }
                        let (x, y) = strat.pair(i, d);
                        let (x, y) = (x.to_array(), y.to_array());
                        let z = strat.single(i, bounce_dim(1) + ROULETTE).to_array();
                        for l in 0..16 {
                            let s = SampleNumbers::new(keys, base + l as u32, n, true);
                            if base + (l as u32) < n {
                                assert_eq!((x[l], y[l]), (s.get(d), s.get(d + 1)), "n {n} d {d} lane {l}");
                                assert_eq!(z[l], s.get(bounce_dim(1) + ROULETTE));
                            }
                        }
                    }
                    let sh = mix32(i ^ U::splat(keys.k1)).to_array();
                    for l in 0..16 {
                        assert_eq!(sh[l], keys.sample_hash(base + l as u32));
                    }
                }
            }
        }
    }

    #[test]
    fn lanes_draw_the_scalar_numbers() {
        if crate::simd::available() {
            // SAFETY: the CPU has the features.
            unsafe { check_numbers() }
        }
    }
}

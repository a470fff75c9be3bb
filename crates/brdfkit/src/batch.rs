//! Batch evaluation: structure-of-arrays directions in, RGB out.
//!
//! The generic path evaluates each pair through the scalar model in f64. Microfacet reflection
//! with the GGX distribution and Smith masking (the workhorse of production renderers) has a
//! dedicated f32 kernel written branch-free over slices so that the compiler vectorises it, and
//! compiled for AVX-512 and AVX2 with FMA, chosen at run time.

use crate::bsdf::Bsdf;
use crate::bxdf::{Bxdf, Masking, TorranceSparrow, TransportMode};
use crate::fresnel::Fresnel;
use crate::geometry::Vec3;
use crate::microfacet::MicrofacetDistribution;

/// Evaluate f for every pair (wo[k], wi[k]) of unit local directions.
/// Panics if the slices differ in length.
pub fn f_batch(bsdf: &Bsdf, wo: [&[f32]; 3], wi: [&[f32]; 3], mode: TransportMode, out: [&mut [f32]; 3]) {
    let level = if cpu_has_avx512() {
        SimdLevel::Avx512
    } else if cpu_has_avx2() {
        SimdLevel::Avx2
    } else {
        SimdLevel::Baseline
    };
    f_batch_at_level(bsdf, level, wo, wi, mode, out)
}

/// Instruction-set levels of the batch kernels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimdLevel {
    /// The scalar f64 model, pair by pair.
    Scalar,
    /// The f32 kernel compiled for the baseline target.
    Baseline,
    /// The f32 kernel compiled for AVX2 and FMA.
    Avx2,
    /// The f32 kernel with AVX-512 intrinsics.
    Avx512,
}

impl SimdLevel {
    /// Whether this CPU can run the level.
    pub fn available(self) -> bool {
        match self {
            SimdLevel::Scalar | SimdLevel::Baseline => true,
            SimdLevel::Avx2 => cpu_has_avx2(),
            SimdLevel::Avx512 => cpu_has_avx512(),
        }
    }
}

/// `f_batch` at a chosen level (for tests and comparisons); a level this CPU lacks, or a BSDF
/// without a kernel, falls back to the scalar path.
pub fn f_batch_at_level(
    bsdf: &Bsdf,
    level: SimdLevel,
    wo: [&[f32]; 3],
    wi: [&[f32]; 3],
    mode: TransportMode,
    out: [&mut [f32]; 3],
) {
    let n = wo[0].len();
    assert!(
        wo.iter().chain(wi.iter()).all(|s| s.len() == n) && out.iter().all(|s| s.len() == n),
        "f_batch: every slice must have the same length"
    );
    if let (Some(k), true) = (GgxKernel::for_bsdf(bsdf), level != SimdLevel::Scalar && level.available()) {
        k.run(level, wo, wi, out);
        return;
    }
    let [r, g, b] = out;
    for k in 0..n {
        let o = Vec3::new(wo[0][k] as f64, wo[1][k] as f64, wo[2][k] as f64);
        let i = Vec3::new(wi[0][k] as f64, wi[1][k] as f64, wi[2][k] as f64);
        let v = bsdf.f(o, i, mode);
        r[k] = v[0] as f32;
        g[k] = v[1] as f32;
        b[k] = v[2] as f32;
    }
}

/// Which evaluation path `f_batch` takes for a BSDF.
pub fn path_name(bsdf: &Bsdf) -> &'static str {
    match GgxKernel::for_bsdf(bsdf) {
        Some(GgxKernel { fresnel: KernelFresnel::Conductor { eta, k, .. }, .. })
            if cpu_has_avx512() && FresnelSpline::with_cached(eta, k, |sp| sp.is_some()) =>
        {
            "vectorised GGX kernel (f32, AVX-512, conductor Fresnel spline)"
        }
        Some(_) if cpu_has_avx512() => "vectorised GGX kernel (f32, AVX-512)",
        Some(_) if cpu_has_avx2() => "vectorised GGX kernel (f32, AVX2+FMA)",
        Some(_) => "vectorised GGX kernel (f32, baseline SIMD)",
        None => "scalar (f64 per pair)",
    }
}

/// The widest SIMD level allowed: `BRDFKIT_SIMD=avx512|avx2|none` lowers it (for testing each
/// path and for comparisons); the default is what the CPU supports.
fn simd_limit() -> u8 {
    static LIMIT: std::sync::OnceLock<u8> = std::sync::OnceLock::new();
    *LIMIT.get_or_init(|| match std::env::var("BRDFKIT_SIMD").as_deref() {
        Ok("none") | Ok("scalar") => 0,
        Ok("avx2") => 1,
        _ => 2,
    })
}

fn cpu_has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        simd_limit() >= 2
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

fn cpu_has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        simd_limit() >= 1 && std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The Fresnel term of the kernel, per channel.
#[derive(Clone, Copy, Debug)]
enum KernelFresnel {
    /// F = 1.
    One,
    /// Conductor with complex index eta + i k per channel.
    Conductor { eta: [f64; 3], k: [f64; 3] },
    /// Schlick with r0 per channel.
    Schlick { r0: [f32; 3] },
    /// Exact dielectric with relative index eta (F is grey).
    Dielectric { eta2: f32 },
}

/// Microfacet reflection with GGX, Smith masking, in f32.
#[derive(Clone, Copy, Debug)]
struct GgxKernel {
    ax2: f32,
    ay2: f32,
    inv_ax2: f32,
    inv_ay2: f32,
    /// reflectance / (pi ax ay), per channel.
    scale: [f32; 3],
    correlated: bool,
    fresnel: KernelFresnel,
}

impl GgxKernel {
    fn for_bsdf(bsdf: &Bsdf) -> Option<GgxKernel> {
        let [c] = bsdf.components() else { return None };
        let Bxdf::TorranceSparrow(TorranceSparrow { reflectance, distribution, fresnel, masking }) = &c.bxdf else {
            return None;
        };
        let MicrofacetDistribution::Ggx { alpha_x, alpha_y } = *distribution else { return None };
        let correlated = match masking {
            Masking::Smith => false,
            Masking::SmithCorrelated => true,
            Masking::VGroove => return None,
        };
        let fresnel = match *fresnel {
            Fresnel::None => KernelFresnel::One,
            Fresnel::Conductor { eta, k } => {
                KernelFresnel::Conductor { eta: [eta[0], eta[1], eta[2]], k: [k[0], k[1], k[2]] }
            }
            Fresnel::Schlick { r0 } => KernelFresnel::Schlick { r0: [r0[0] as f32, r0[1] as f32, r0[2] as f32] },
            Fresnel::Dielectric { eta } => KernelFresnel::Dielectric { eta2: (eta * eta) as f32 },
        };
        let w = c.weight * *reflectance / (std::f64::consts::PI * alpha_x * alpha_y);
        Some(GgxKernel {
            ax2: (alpha_x * alpha_x) as f32,
            ay2: (alpha_y * alpha_y) as f32,
            inv_ax2: (1.0 / (alpha_x * alpha_x)) as f32,
            inv_ay2: (1.0 / (alpha_y * alpha_y)) as f32,
            scale: [w[0] as f32, w[1] as f32, w[2] as f32],
            correlated,
            fresnel,
        })
    }

    fn run(&self, level: SimdLevel, wo: [&[f32]; 3], wi: [&[f32]; 3], out: [&mut [f32]; 3]) {
        #[cfg(target_arch = "x86_64")]
        {
            if level == SimdLevel::Avx512 && cpu_has_avx512() {
                // SAFETY: the CPU supports the features the function is compiled for.
                unsafe { self.run_avx512(wo, wi, out) };
                return;
            }
            if level == SimdLevel::Avx2 && cpu_has_avx2() {
                // SAFETY: as above.
                unsafe { self.run_avx2(wo, wi, out) };
                return;
            }
        }
        let _ = level;
        self.run_generic(wo, wi, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
    unsafe fn run_avx512(&self, wo: [&[f32]; 3], wi: [&[f32]; 3], out: [&mut [f32]; 3]) {
        if let KernelFresnel::Conductor { eta, k } = self.fresnel {
            // SAFETY (both calls): same target features as this function.
            match FresnelSpline::with_cached(eta, k, |sp| sp.map(|sp| sp.scaled(self.scale))) {
                Some(spline) => unsafe { avx512::ggx_conductor(self, &spline, wo, wi, out) },
                None => unsafe { avx512::ggx_conductor(self, &ExactConductor::new(eta, k), wo, wi, out) },
            }
            return;
        }
        self.run_generic(wo, wi, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn run_avx2(&self, wo: [&[f32]; 3], wi: [&[f32]; 3], out: [&mut [f32]; 3]) {
        self.run_generic(wo, wi, out)
    }

    #[inline(always)]
    fn run_generic(&self, wo: [&[f32]; 3], wi: [&[f32]; 3], out: [&mut [f32]; 3]) {
        let n = wo[0].len();
        let (ox, oy, oz) = (&wo[0][..n], &wo[1][..n], &wo[2][..n]);
        let (ix, iy, iz) = (&wi[0][..n], &wi[1][..n], &wi[2][..n]);
        let [r, g, b] = out;
        let (r, g, b) = (&mut r[..n], &mut g[..n], &mut b[..n]);
        match self.fresnel {
            KernelFresnel::Conductor { eta, k } => {
                let ExactConductor { a, b: bb } = ExactConductor::new(eta, k);
                for k in 0..n {
                    let (common, _, c2, valid) = self.geometry(ox[k], oy[k], oz[k], ix[k], iy[k], iz[k]);
                    let s2 = 1.0 - c2;
                    // Exact conductor Fresnel (Born & Wolf 13.2) written with p = a^2 + b^2 and
                    // the product a cos: F = Rs (1 + Rp/Rs)/2 = num / den with
                    // num = (p + c^2 - 2ac)(c^2 p + s^4), den = (p + c^2 + 2ac)(c^2 p + s^4 + 2ac s^2).
                    let fr = |a: f32, bb: f32| -> (f32, f32) {
                        let t0 = a - s2;
                        let p = (t0 * t0 + bb).sqrt();
                        let ac2 = 2.0 * (0.5 * (p + t0) * c2).max(0.0).sqrt();
                        let t1 = p + c2;
                        let t3 = c2 * p + s2 * s2;
                        ((t1 - ac2) * t3, (t1 + ac2) * (t3 + ac2 * s2))
                    };
                    let (nr, dr) = fr(a[0], bb[0]);
                    let (ng, dg) = fr(a[1], bb[1]);
                    let (nb, db) = fr(a[2], bb[2]);
                    // One division for the three channels (each den lies in [1e-2, 1e5]).
                    let inv = common / (dr * dg * db);
                    r[k] = if valid { self.scale[0] * nr * dg * db * inv } else { 0.0 };
                    g[k] = if valid { self.scale[1] * ng * dr * db * inv } else { 0.0 };
                    b[k] = if valid { self.scale[2] * nb * dr * dg * inv } else { 0.0 };
                }
            }
            KernelFresnel::One => {
                for k in 0..n {
                    let (common, _, _, valid) = self.geometry(ox[k], oy[k], oz[k], ix[k], iy[k], iz[k]);
                    let v = if valid { common } else { 0.0 };
                    r[k] = self.scale[0] * v;
                    g[k] = self.scale[1] * v;
                    b[k] = self.scale[2] * v;
                }
            }
            KernelFresnel::Schlick { r0 } => {
                for k in 0..n {
                    let (common, c, _, valid) = self.geometry(ox[k], oy[k], oz[k], ix[k], iy[k], iz[k]);
                    let m = 1.0 - c;
                    let m5 = m * m * m * m * m;
                    let v = if valid { common } else { 0.0 };
                    r[k] = self.scale[0] * v * (r0[0] + (1.0 - r0[0]) * m5);
                    g[k] = self.scale[1] * v * (r0[1] + (1.0 - r0[1]) * m5);
                    b[k] = self.scale[2] * v * (r0[2] + (1.0 - r0[2]) * m5);
                }
            }
            KernelFresnel::Dielectric { eta2 } => {
                for k in 0..n {
                    let (common, c, c2, valid) = self.geometry(ox[k], oy[k], oz[k], ix[k], iy[k], iz[k]);
                    // Exact dielectric Fresnel from outside (c > 0): g^2 = eta^2 - 1 + c^2.
                    let g2 = eta2 - 1.0 + c2;
                    let tir = g2 <= 0.0;
                    let gg = g2.max(0.0).sqrt();
                    let rs = (c - gg) / (c + gg);
                    let rp = (eta2 * c - gg) / (eta2 * c + gg);
                    let f = if tir { 1.0 } else { 0.5 * (rs * rs + rp * rp) };
                    let v = if valid { common * f } else { 0.0 };
                    r[k] = self.scale[0] * v;
                    g[k] = self.scale[1] * v;
                    b[k] = self.scale[2] * v;
                }
            }
        }
    }

    /// D G / (4 cos_o cos_i) without the 1/(pi ax ay) factor, cos(wo, wh), its square, and
    /// whether the pair is a valid reflection.
    #[inline(always)]
    fn geometry(&self, ox: f32, oy: f32, oz: f32, ix: f32, iy: f32, iz: f32) -> (f32, f32, f32, bool) {
        let (hx, hy, hz) = (ox + ix, oy + iy, oz + iz);
        let len2 = hx * hx + hy * hy + hz * hz;
        // GGX with an unnormalised half vector h: D = |h|^4 / (pi ax ay t^2),
        // t = hx^2/ax^2 + hy^2/ay^2 + hz^2.
        let t = hx * hx * self.inv_ax2 + hy * hy * self.inv_ay2 + hz * hz;
        // Smith: G1(w) = 2 cos / (cos + sqrt(cos^2 + ax^2 x^2 + ay^2 y^2)), so that
        // G / (4 cos_o cos_i) = 1 / ((oz + so) (iz + si)); height-correlated:
        // G / (4 cos_o cos_i) = 1 / (2 (iz so + oz si)).
        let so = (oz * oz + self.ax2 * ox * ox + self.ay2 * oy * oy).sqrt();
        let si = (iz * iz + self.ax2 * ix * ix + self.ay2 * iy * iy).sqrt();
        let gden = if self.correlated { 2.0 * (iz * so + oz * si) } else { (oz + so) * (iz + si) };
        let common = (len2 * len2) / (t * t * gden);
        let oh = ox * hx + oy * hy + oz * hz;
        let c2 = (oh * oh / len2).min(1.0);
        let c = c2.sqrt();
        let valid = oz > 0.0 && iz > 0.0 && len2 > 0.0 && common.is_finite();
        (common, c, c2, valid)
    }
}

/// The constants of the exact conductor Fresnel form in f32, per channel: A = eta^2 - k^2 and
/// B = 4 eta^2 k^2, so that a^2 + b^2 = sqrt((A - sin^2)^2 + B).
#[derive(Clone, Copy, Debug)]
struct ExactConductor {
    a: [f32; 3],
    b: [f32; 3],
}

impl ExactConductor {
    fn new(eta: [f64; 3], k: [f64; 3]) -> ExactConductor {
        ExactConductor {
            a: [0, 1, 2].map(|i| (eta[i] * eta[i] - k[i] * k[i]) as f32),
            b: [0, 1, 2].map(|i| (4.0 * eta[i] * eta[i] * k[i] * k[i]) as f32),
        }
    }
}

/// Segments of the conductor Fresnel spline over cos(theta) in [0, 1].
const SPLINE_SEGMENTS: usize = 32;
/// Coefficients per segment (a quartic).
const SPLINE_COEFFS: usize = 5;
/// Largest relative error of the spline against the exact reflectance that the fit accepts.
const SPLINE_TOLERANCE: f64 = 1e-6;

/// Conductor Fresnel reflectance, per channel, as a piecewise quartic in cos(theta) over 32
/// equal segments, each interpolating the exact reflectance (Born & Wolf 13.2) at five Chebyshev
/// nodes. The AVX-512 kernel evaluates it with in-register table lookups instead of the four
/// square roots and the division of the exact form. The fit is checked against the exact
/// reflectance at 33 points of every segment and refused beyond 1e-6 relative error (indices
/// near 1, where a Brewster-like dip is too sharp for it), in which case the kernel evaluates
/// the exact form.
#[derive(Clone, Debug)]
struct FresnelSpline {
    /// q[channel][power][segment]: F = sum over p of q[p] u^p, u = 32 cos(theta) - segment.
    q: [[[f32; SPLINE_SEGMENTS]; SPLINE_COEFFS]; 3],
}

impl FresnelSpline {
    /// `f` of the spline for (eta, k), fitted once per thread and index (a benchmark or a render
    /// evaluates one material in many batches), or of None where the fit is refused.
    fn with_cached<R>(eta: [f64; 3], k: [f64; 3], f: impl FnOnce(Option<&FresnelSpline>) -> R) -> R {
        type Entry = ([u64; 6], Option<FresnelSpline>);
        thread_local! {
            static LAST: std::cell::RefCell<Option<Entry>> = const { std::cell::RefCell::new(None) };
        }
        let key = [eta[0], eta[1], eta[2], k[0], k[1], k[2]].map(f64::to_bits);
        LAST.with(|cell| {
            let mut last = cell.borrow_mut();
            if !matches!(&*last, Some((kk, _)) if *kk == key) {
                *last = Some((key, FresnelSpline::fit(eta, k)));
            }
            f(last.as_ref().and_then(|(_, sp)| sp.as_ref()))
        })
    }

    fn fit(eta: [f64; 3], k: [f64; 3]) -> Option<FresnelSpline> {
        let n = SPLINE_COEFFS;
        let nodes: [f64; SPLINE_COEFFS] =
            std::array::from_fn(|m| 0.5 * (1.0 - ((2 * m + 1) as f64 * std::f64::consts::PI / (2 * n) as f64).cos()));
        let mut sp = FresnelSpline { q: [[[0.0; SPLINE_SEGMENTS]; SPLINE_COEFFS]; 3] };
        for ch in 0..3 {
            for j in 0..SPLINE_SEGMENTS {
                let exact =
                    |u: f64| crate::fresnel::fr_conductor_real((j as f64 + u) / SPLINE_SEGMENTS as f64, eta[ch], k[ch]);
                // Newton's divided differences at the nodes, then the power basis in u.
                let mut d: [f64; SPLINE_COEFFS] = std::array::from_fn(|m| exact(nodes[m]));
                for level in 1..n {
                    for m in (level..n).rev() {
                        d[m] = (d[m] - d[m - 1]) / (nodes[m] - nodes[m - level]);
                    }
                }
                let mut poly = [0.0f64; SPLINE_COEFFS];
                poly[0] = d[n - 1];
                for m in (0..n - 1).rev() {
                    // poly <- poly (u - x_m) + d_m
                    for p in (1..n).rev() {
                        poly[p] = poly[p - 1] - nodes[m] * poly[p];
                    }
                    poly[0] = d[m] - nodes[m] * poly[0];
                }
                let q32 = poly.map(|v| v as f32);
                for i in 0..=32 {
                    let u = i as f64 / 32.0;
                    let approx = q32.iter().rev().fold(0.0f64, |acc, &c| acc * u + c as f64);
                    let e = exact(u);
                    if !((approx - e).abs() <= SPLINE_TOLERANCE * e) {
                        return None;
                    }
                }
                for (row, &q) in sp.q[ch].iter_mut().zip(&q32) {
                    row[j] = q;
                }
            }
        }
        Some(sp)
    }

    /// The spline times a per-channel factor.
    fn scaled(&self, s: [f32; 3]) -> FresnelSpline {
        FresnelSpline { q: std::array::from_fn(|ch| self.q[ch].map(|row| row.map(|v| v * s[ch]))) }
    }
}

/// The GGX conductor kernel written with AVX-512 intrinsics: sixteen pairs at a time, the
/// Fresnel term from the spline or, where the spline is refused, in the exact form with square
/// roots by reciprocal-square-root estimates refined with one Newton step (relative error ~1e-7,
/// like the hardware square root in f32, at a third of its cost), software prefetching of the
/// inputs, and non-temporal stores of the results, which are not read back soon and would
/// otherwise be fetched into the cache before being overwritten.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{ExactConductor, FresnelSpline, GgxKernel, SPLINE_COEFFS, SPLINE_SEGMENTS};
    use std::arch::x86_64::*;

    /// sqrt(x) for x > 0 from the 14-bit estimate of 1/sqrt(x) and one Newton step
    /// (callers keep x away from zero).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn fast_sqrt(x: __m512) -> __m512 {
        let y = _mm512_rsqrt14_ps(x);
        // y' = y (1.5 - 0.5 x y^2); sqrt(x) = x y'.
        let xy = _mm512_mul_ps(x, y);
        let h = _mm512_fnmadd_ps(_mm512_mul_ps(xy, y), _mm512_set1_ps(0.5), _mm512_set1_ps(1.5));
        _mm512_mul_ps(xy, h)
    }

    /// The geometric part of sixteen evaluations: |h|^2 for the unnormalised half vector
    /// h = wo + wi, t = hx^2/ax^2 + hy^2/ay^2 + hz^2 (GGX: D = |h|^4 / (pi ax ay t^2)), and the
    /// Smith denominator g with G / (4 cos_o cos_i) = 1 / g.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn geometry16(k: &GgxKernel, [ox, oy, oz, ix, iy, iz]: [__m512; 6]) -> (__m512, __m512, __m512) {
        let hx = _mm512_add_ps(ox, ix);
        let hy = _mm512_add_ps(oy, iy);
        let hz = _mm512_add_ps(oz, iz);
        // |h|^2 from the summed components keeps its precision near back-scattering, where
        // 1 + wo.wi would cancel.
        let len2 = _mm512_fmadd_ps(hx, hx, _mm512_fmadd_ps(hy, hy, _mm512_mul_ps(hz, hz)));
        let t = _mm512_fmadd_ps(
            _mm512_mul_ps(hx, hx),
            _mm512_set1_ps(k.inv_ax2),
            _mm512_fmadd_ps(_mm512_mul_ps(hy, hy), _mm512_set1_ps(k.inv_ay2), _mm512_mul_ps(hz, hz)),
        );
        let ax2 = _mm512_set1_ps(k.ax2);
        let ay2 = _mm512_set1_ps(k.ay2);
        let so = _mm512_sqrt_ps(_mm512_fmadd_ps(
            oz,
            oz,
            _mm512_fmadd_ps(_mm512_mul_ps(ax2, ox), ox, _mm512_mul_ps(_mm512_mul_ps(ay2, oy), oy)),
        ));
        let si = _mm512_sqrt_ps(_mm512_fmadd_ps(
            iz,
            iz,
            _mm512_fmadd_ps(_mm512_mul_ps(ax2, ix), ix, _mm512_mul_ps(_mm512_mul_ps(ay2, iy), iy)),
        ));
        let gden = if k.correlated {
            _mm512_mul_ps(_mm512_set1_ps(2.0), _mm512_fmadd_ps(iz, so, _mm512_mul_ps(oz, si)))
        } else {
            _mm512_mul_ps(_mm512_add_ps(oz, so), _mm512_add_ps(iz, si))
        };
        (len2, t, gden)
    }

    /// The Fresnel part of the kernel: f(wo, wi) for sixteen pairs of unit directions
    /// (wo x, y, z, wi x, y, z), in the exact form or from the spline.
    pub(super) trait Lanes {
        /// # Safety
        /// The CPU supports AVX-512F.
        unsafe fn eval(&self, k: &GgxKernel, d: [__m512; 6]) -> (__m512, __m512, __m512);
    }

    /// The valid pairs: both directions above the surface and a representable denominator.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn valid16(d: &[__m512; 6], den: __m512) -> __mmask16 {
        let zero = _mm512_setzero_ps();
        _mm512_cmp_ps_mask::<_CMP_GT_OQ>(d[2], zero)
            & _mm512_cmp_ps_mask::<_CMP_GT_OQ>(d[5], zero)
            & _mm512_cmp_ps_mask::<_CMP_GT_OQ>(den, _mm512_set1_ps(1e-37))
    }

    /// The spline, scaled by the kernel's per-channel factor.
    impl Lanes for FresnelSpline {
        #[inline]
        #[target_feature(enable = "avx512f")]
        unsafe fn eval(&self, k: &GgxKernel, d: [__m512; 6]) -> (__m512, __m512, __m512) {
            let sp = self;
            let (len2, t, gden) = geometry16(k, d);
            // 32 cos(theta_h) = 16 |h| for unit directions, its segment and the offset in it.
            let x = _mm512_min_ps(
                _mm512_mul_ps(fast_sqrt(_mm512_max_ps(len2, _mm512_set1_ps(1e-30))), _mm512_set1_ps(16.0)),
                _mm512_set1_ps(SPLINE_SEGMENTS as f32),
            );
            let seg = _mm512_min_epi32(_mm512_cvttps_epi32(x), _mm512_set1_epi32(SPLINE_SEGMENTS as i32 - 1));
            let u = _mm512_sub_ps(x, _mm512_cvtepi32_ps(seg));
            // Each coefficient table is 32 floats: two registers, one two-source permutation.
            let channel = |ch: usize| -> __m512 {
                let q = |p: usize| {
                    let row = sp.q[ch][p].as_ptr();
                    // SAFETY: each row holds 32 floats.
                    unsafe { _mm512_permutex2var_ps(_mm512_loadu_ps(row), seg, _mm512_loadu_ps(row.add(16))) }
                };
                let mut acc = q(SPLINE_COEFFS - 1);
                for p in (0..SPLINE_COEFFS - 1).rev() {
                    acc = _mm512_fmadd_ps(acc, u, q(p));
                }
                acc
            };
            let den = _mm512_mul_ps(_mm512_mul_ps(t, t), gden);
            let common = _mm512_div_ps(_mm512_mul_ps(len2, len2), den);
            let valid = valid16(&d, den);
            (
                _mm512_maskz_mul_ps(valid, channel(0), common),
                _mm512_maskz_mul_ps(valid, channel(1), common),
                _mm512_maskz_mul_ps(valid, channel(2), common),
            )
        }
    }

    /// The exact Fresnel form. Unit directions are assumed, so that the half-vector cosine is
    /// c^2 = |wo + wi|^2 / 4.
    impl Lanes for ExactConductor {
        #[inline]
        #[target_feature(enable = "avx512f")]
        unsafe fn eval(&self, k: &GgxKernel, d: [__m512; 6]) -> (__m512, __m512, __m512) {
            let (fa, fb) = (self.a, self.b);
            let one = _mm512_set1_ps(1.0);
            let tiny = _mm512_set1_ps(1e-30);
            let (len2, t, gden) = geometry16(k, d);
            let c2 = _mm512_min_ps(_mm512_mul_ps(_mm512_set1_ps(0.25), len2), one);
            let s2 = _mm512_sub_ps(one, c2);
            let s4 = _mm512_mul_ps(s2, s2);
            let two_c2 = _mm512_add_ps(c2, c2);
            // Exact conductor Fresnel (Born & Wolf 13.2) with p = a^2 + b^2 = |n^2 - sin^2| and
            // 2 a cos: F = num / den, num = (p + c^2 - 2ac)(c^2 p + s^4),
            // den = (p + c^2 + 2ac)(c^2 p + s^4 + 2ac s^2).
            let fresnel = |a: f32, b: f32| -> (__m512, __m512) {
                let t0 = _mm512_sub_ps(_mm512_set1_ps(a), s2);
                let p = fast_sqrt(_mm512_max_ps(_mm512_fmadd_ps(t0, t0, _mm512_set1_ps(b)), tiny));
                let ac2 = fast_sqrt(_mm512_max_ps(_mm512_mul_ps(_mm512_add_ps(p, t0), two_c2), tiny));
                let t1 = _mm512_add_ps(p, c2);
                let t3 = _mm512_fmadd_ps(c2, p, s4);
                (
                    _mm512_mul_ps(_mm512_sub_ps(t1, ac2), t3),
                    _mm512_mul_ps(_mm512_add_ps(t1, ac2), _mm512_fmadd_ps(ac2, s2, t3)),
                )
            };
            let (nr, dr) = fresnel(fa[0], fb[0]);
            let (ng, dg) = fresnel(fa[1], fb[1]);
            let (nb, db) = fresnel(fa[2], fb[2]);
            // One division: f_c = scale_c n_c |h|^4 / (t^2 G-denominator d_r d_g d_b / d_c).
            let dgb = _mm512_mul_ps(dg, db);
            let den = _mm512_mul_ps(_mm512_mul_ps(_mm512_mul_ps(t, t), gden), _mm512_mul_ps(dr, dgb));
            let len4 = _mm512_mul_ps(len2, len2);
            let inv = _mm512_div_ps(len4, den);
            let valid = valid16(&d, den);
            let r = _mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(k.scale[0]), nr), _mm512_mul_ps(dgb, inv));
            let g =
                _mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(k.scale[1]), ng), _mm512_mul_ps(_mm512_mul_ps(dr, db), inv));
            let b =
                _mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(k.scale[2]), nb), _mm512_mul_ps(_mm512_mul_ps(dr, dg), inv));
            (_mm512_maskz_mov_ps(valid, r), _mm512_maskz_mov_ps(valid, g), _mm512_maskz_mov_ps(valid, b))
        }
    }

    /// Software-prefetch distance of the input streams, in floats.
    const PREFETCH: usize = 1024;

    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn ggx_conductor<L: Lanes>(
        k: &GgxKernel,
        lanes: &L,
        wo: [&[f32]; 3],
        wi: [&[f32]; 3],
        out: [&mut [f32]; 3],
    ) {
        let n = wo[0].len();
        let [r, g, b] = out;
        let (pr, pg, pb) = (r.as_mut_ptr(), g.as_mut_ptr(), b.as_mut_ptr());
        let p = [wo[0].as_ptr(), wo[1].as_ptr(), wo[2].as_ptr(), wi[0].as_ptr(), wi[1].as_ptr(), wi[2].as_ptr()];
        // Streaming stores need 64-byte aligned destinations: process a masked head until the
        // outputs are aligned, if they share one alignment; otherwise store normally.
        let phase = |q: *mut f32| (q as usize) % 64;
        let stream = phase(pr) == phase(pg) && phase(pg) == phase(pb) && (pr as usize).is_multiple_of(4);
        let head = if stream { ((64 - phase(pr)) % 64 / 4).min(n) } else { 0 };
        unsafe {
            let run_masked = |i: usize, m: __mmask16| {
                let ld = |q: *const f32| _mm512_maskz_loadu_ps(m, q.add(i));
                let (vr, vg, vb) = lanes.eval(k, p.map(ld));
                _mm512_mask_storeu_ps(pr.add(i), m, vr);
                _mm512_mask_storeu_ps(pg.add(i), m, vg);
                _mm512_mask_storeu_ps(pb.add(i), m, vb);
            };
            if head > 0 {
                run_masked(0, ((1u32 << head) - 1) as __mmask16);
            }
            let mut i = head;
            while i + 16 <= n {
                // The hardware prefetchers stop at 4 KiB page boundaries; with six input
                // streams that leaves the loads waiting on memory after each crossing, so
                // each stream is also fetched PREFETCH floats ahead.
                if i + PREFETCH < n {
                    for q in p {
                        _mm_prefetch::<_MM_HINT_T0>(q.add(i + PREFETCH) as *const i8);
                    }
                }
                let ld = |q: *const f32| _mm512_loadu_ps(q.add(i));
                let (vr, vg, vb) = lanes.eval(k, p.map(ld));
                if stream {
                    _mm512_stream_ps(pr.add(i), vr);
                    _mm512_stream_ps(pg.add(i), vg);
                    _mm512_stream_ps(pb.add(i), vb);
                } else {
                    _mm512_storeu_ps(pr.add(i), vr);
                    _mm512_storeu_ps(pg.add(i), vg);
                    _mm512_storeu_ps(pb.add(i), vb);
                }
                i += 16;
            }
            if i < n {
                run_masked(i, ((1u32 << (n - i)) - 1) as __mmask16);
            }
            if stream {
                _mm_sfence();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fresnel::{SEED_CONDUCTORS, fr_conductor_real, metals_rgb::METALS};
    use crate::sampling::Sampler;

    fn spline_value(sp: &FresnelSpline, ch: usize, c: f64) -> f64 {
        let x = (c * SPLINE_SEGMENTS as f64).min(SPLINE_SEGMENTS as f64);
        let j = (x as usize).min(SPLINE_SEGMENTS - 1);
        let u = x - j as f64;
        (0..SPLINE_COEFFS).rev().fold(0.0, |acc, p| acc * u + sp.q[ch][p][j] as f64)
    }

    #[test]
    fn fresnel_spline_fits_every_metal_preset_within_tolerance() {
        let mut s = Sampler::new(3, 1);
        let presets =
            METALS.iter().map(|m| (m.symbol, m.eta, m.k)).chain(SEED_CONDUCTORS.iter().map(|m| (m.name, m.eta, m.k)));
        for (name, eta, k) in presets {
            let sp = FresnelSpline::fit(eta, k).unwrap_or_else(|| panic!("{name}: fit refused"));
            for i in 0..20_000 {
                // Random cosines, plus the ends and the segment boundaries.
                let c = if i < 33 { i as f64 / 32.0 } else { s.next_1d() };
                for ch in 0..3 {
                    let e = fr_conductor_real(c, eta[ch], k[ch]);
                    let got = spline_value(&sp, ch, c);
                    assert!((got - e).abs() <= 1.5e-6 * e, "{name} channel {ch} at cos {c}: {got} vs {e}");
                }
            }
        }
    }

    #[test]
    fn fresnel_spline_refuses_what_it_cannot_fit() {
        // A sharp Brewster-like dip (eta 10, k 0.5), and a reflectance that vanishes (eta 1, k 0).
        assert!(FresnelSpline::fit([10.0, 0.2, 0.2], [0.5, 3.0, 3.0]).is_none());
        assert!(FresnelSpline::fit([1.0, 0.2, 0.2], [0.0, 3.0, 3.0]).is_none());
        assert!(FresnelSpline::fit([0.2, 0.2, 0.2], [3.0, 3.0, 3.0]).is_some());
    }
}

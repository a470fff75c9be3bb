//! The suite run through a SIMD level: a BSDF whose f, pdf and sample_f are computed by the
//! generic implementation at a chosen lane width (f32 lanes of AVX-512, AVX2, SSE2 or NEON, or the
//! f64 scalar level), so that every identity the suite proves of the f64 model is proved of the
//! code the batch path and the renderer run.
//!
//! Each query is a batch of one through `batch::f_batch_at`, `pdf_batch_at` and
//! `sample_batch_flags_at`; directions that are not unit vectors are normalised in f64 first, as a
//! caller of the batch path passes unit vectors in f32.

use super::Scatter;
use crate::batch::{SampleOut, f_batch_at, pdf_batch_at, sample_batch_flags_at};
use crate::bsdf::Bsdf;
use crate::bxdf::{BsdfSample, BxdfFlags, Reciprocity, TransportMode};
use crate::geometry::{Vec2, Vec3};
use crate::lanes::Level;
use crate::spectrum::Rgb;

/// `bsdf` evaluated at `level` (the scalar level where this CPU lacks it: see `Level::available`).
#[derive(Clone, Copy)]
pub struct AtLevel<'a> {
    pub bsdf: &'a Bsdf,
    pub level: Level,
}

/// `w` as the batch path receives it: unchanged where it is a unit vector to f32 precision (a
/// sampled wi handed back, as a renderer does), else normalised in f64 first.
fn unit(w: Vec3) -> Option<Vec3> {
    let l = w.length();
    if (l - 1.0).abs() <= 1e-6 {
        return Some(w);
    }
    (l.is_finite() && l > 0.0).then(|| w / l).filter(|u| u.is_finite())
}

fn f32s(w: Vec3) -> [[f32; 1]; 3] {
    [[w.x as f32], [w.y as f32], [w.z as f32]]
}

fn one(w: &[[f32; 1]; 3]) -> [&[f32]; 3] {
    [&w[0], &w[1], &w[2]]
}

/// A canonical number in [0, 1) that stays below 1 after rounding to f32.
fn canonical(v: f64) -> f64 {
    const BELOW_ONE_F32: f64 = 1.0 - 1.0 / 16_777_216.0;
    if v.is_finite() { v.clamp(0.0, BELOW_ONE_F32) } else { 0.0 }
}

impl AtLevel<'_> {
    /// Whether queries run in f32 lanes (a SIMD level this CPU has), not the f64 scalar level.
    fn f32_lanes(&self) -> bool {
        self.level.available() && self.level != Level::Scalar
    }
}

impl Scatter for AtLevel<'_> {
    fn flags(&self) -> BxdfFlags {
        self.bsdf.flags()
    }
    fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb {
        let (Some(wo), Some(wi)) = (unit(wo), unit(wi)) else { return Rgb::ZERO };
        let (wo, wi) = (f32s(wo), f32s(wi));
        let mut v = [[0f32]; 3];
        let [r, g, b] = &mut v;
        f_batch_at(self.bsdf, self.level, one(&wo), one(&wi), mode, [r, g, b]);
        Rgb::new(v[0][0] as f64, v[1][0] as f64, v[2][0] as f64)
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        let (Some(wo), Some(wi)) = (unit(wo), unit(wi)) else { return 0.0 };
        let (wo, wi) = (f32s(wo), f32s(wi));
        let mut p = [0f32];
        pdf_batch_at(self.bsdf, self.level, one(&wo), one(&wi), &mut p);
        p[0] as f64
    }
    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        let wo = f32s(unit(wo)?);
        let (uc, u0, u1) = ([canonical(uc) as f32], [canonical(u.x) as f32], [canonical(u.y) as f32]);
        let (mut wi, mut weight, mut pdf, mut flags) = ([[0f32]; 3], [[0f32]; 3], [0f32], [BxdfFlags::empty()]);
        let [wx, wy, wz] = &mut wi;
        let [r, g, b] = &mut weight;
        let out = SampleOut { wi: [wx, wy, wz], weight: [r, g, b], pdf: &mut pdf };
        sample_batch_flags_at(self.bsdf, self.level, one(&wo), &uc, [&u0, &u1], mode, out, &mut flags);
        if flags[0].is_empty() {
            return None;
        }
        let wi = Vec3::new(wi[0][0] as f64, wi[1][0] as f64, wi[2][0] as f64);
        let pdf = pdf[0] as f64;
        // The batch path returns the weight f |cos| / pdf; f is recovered from it.
        let scale = if wi.z != 0.0 { pdf / wi.z.abs() } else { 0.0 };
        let f = Rgb::new(weight[0][0] as f64, weight[1][0] as f64, weight[2][0] as f64) * scale;
        // eta_i / eta_o of a crossing, from the interface's relative index (outside = +z).
        let eta = match (flags[0].contains(BxdfFlags::TRANSMISSION), self.bsdf.reciprocity()) {
            (true, Reciprocity::Interface { eta }) if wo[2][0] > 0.0 => eta,
            (true, Reciprocity::Interface { eta }) => 1.0 / eta,
            _ => 1.0,
        };
        Some(BsdfSample { wi, f, pdf, flags: flags[0], eta })
    }
    /// The reflectance comes from the f64 model (a quadrature, not a lane kernel); the energy
    /// check samples through `sample_f` above and so runs at the level.
    fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
        self.bsdf.rho_hd(wo, mode)
    }
    fn reciprocity(&self) -> Reciprocity {
        self.bsdf.reciprocity()
    }
    /// The f64 density of the same BSDF: sampling at the level is tested against it.
    fn quadrature_pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        self.bsdf.pdf(wo, wi)
    }
    /// f32 lanes agree with f64 to about 1e-5 relative (tests/batch.rs); the identities are
    /// held to 1e-4 there, 1e-6 at the f64 scalar level.
    fn tolerance(&self) -> f64 {
        if self.f32_lanes() { 1e-4 } else { 1e-6 }
    }
    /// A sampled direction computed in f32 (a reflection or refraction of wo about a facet normal)
    /// carries a few ulps of 1 in each component: 4 of 2^-24 here.
    fn direction_error(&self) -> f64 {
        if self.f32_lanes() { 4.0 / 16_777_216.0 } else { 0.0 }
    }
}

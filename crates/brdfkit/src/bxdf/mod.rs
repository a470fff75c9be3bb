//! The BxDF interface and the reflection models, one file a model.
//!
//! Every model works in the local shading frame (z = normal, x = tangent), with `wo` towards the
//! viewer and `wi` towards the light, both pointing away from the surface, and unit length.
//! `f` excludes the cosine factor. Reflection models are one-sided: they are zero unless both
//! directions are above the surface. Transmissive models handle both sides of the interface.
//!
//! Each model provides `f`, `sample_f`, `pdf` and the hemispherical-directional reflectance
//! `rho_hd` (analytic where a closed form exists, Monte Carlo otherwise); `rho_hh` follows.

mod blinn_phong;
mod dielectric;
mod fresnel_blend;
mod lafortune;
mod lambertian;
mod oren_nayar;
mod phong;
mod rough_dielectric;
mod specular_reflection;
mod specular_transmission;
mod torrance_sparrow;
mod ward;

pub use blinn_phong::BlinnPhong;
pub use dielectric::Dielectric;
pub use fresnel_blend::FresnelBlend;
pub use lafortune::{Lafortune, LafortuneLobe};
pub use lambertian::Lambertian;
pub use oren_nayar::OrenNayar;
pub use phong::Phong;
pub use rough_dielectric::RoughDielectric;
pub use specular_reflection::SpecularReflection;
pub use specular_transmission::SpecularTransmission;
pub use torrance_sparrow::{Masking, TorranceSparrow};
pub use ward::Ward;

use crate::geometry::{Vec2, Vec3};
use crate::sampling::{UNIFORM_HEMISPHERE_PDF, sample_uniform_hemisphere};
use crate::spectrum::Rgb;
use bitflags::bitflags;

bitflags! {
    /// What a BxDF (or one sampled lobe) does: which hemisphere, and how concentrated.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub struct BxdfFlags: u8 {
        const REFLECTION = 1;
        const TRANSMISSION = 2;
        const DIFFUSE = 4;
        const GLOSSY = 8;
        const SPECULAR = 16;
        const DIFFUSE_REFLECTION = Self::DIFFUSE.bits() | Self::REFLECTION.bits();
        const GLOSSY_REFLECTION = Self::GLOSSY.bits() | Self::REFLECTION.bits();
        const SPECULAR_REFLECTION = Self::SPECULAR.bits() | Self::REFLECTION.bits();
        const GLOSSY_TRANSMISSION = Self::GLOSSY.bits() | Self::TRANSMISSION.bits();
        const SPECULAR_TRANSMISSION = Self::SPECULAR.bits() | Self::TRANSMISSION.bits();
    }
}

impl BxdfFlags {
    pub fn is_specular(self) -> bool {
        self.contains(BxdfFlags::SPECULAR)
    }
    /// Whether the BxDF has any non-delta lobe (can be evaluated with `f`).
    pub fn has_non_specular(self) -> bool {
        self.intersects(BxdfFlags::DIFFUSE | BxdfFlags::GLOSSY)
    }
    pub fn names(self) -> String {
        let mut v = Vec::new();
        for (flag, name) in [
            (BxdfFlags::REFLECTION, "reflection"),
            (BxdfFlags::TRANSMISSION, "transmission"),
            (BxdfFlags::DIFFUSE, "diffuse"),
            (BxdfFlags::GLOSSY, "glossy"),
            (BxdfFlags::SPECULAR, "specular"),
        ] {
            if self.contains(flag) {
                v.push(name);
            }
        }
        v.join("+")
    }
}

/// What is transported along the path: radiance (from lights to the camera, the default of pbrt
/// and Mitsuba 3) or importance (the adjoint). Only transmission through an interface differs:
/// in radiance mode it is scaled by (eta_o / eta_i)^2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TransportMode {
    #[default]
    Radiance,
    Importance,
}

/// A sampled incident direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    pub wi: Vec3,
    /// f(wo, wi), without the cosine; for a delta lobe, the coefficient of the delta.
    pub f: Rgb,
    /// Solid-angle density of `wi`; for a delta lobe, the discrete probability of the lobe.
    pub pdf: f64,
    /// The lobe that was sampled.
    pub flags: BxdfFlags,
    /// Relative index of refraction eta_i / eta_o across the interface, 1 for reflection.
    pub eta: f64,
}

impl BsdfSample {
    pub fn is_specular(&self) -> bool {
        self.flags.is_specular()
    }
    pub fn is_transmission(&self) -> bool {
        self.flags.contains(BxdfFlags::TRANSMISSION)
    }
    /// The Monte Carlo weight f |cos theta_i| / pdf.
    pub fn weight(&self) -> Rgb {
        if self.pdf > 0.0 { self.f * (self.wi.z.abs() / self.pdf) } else { Rgb::ZERO }
    }
}

/// How a model behaves when its arguments are exchanged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reciprocity {
    /// f(wo, wi) = f(wi, wo).
    Reciprocal,
    /// Transmission through an interface of relative index `eta` (inside / outside): in radiance
    /// mode f(wo, wi) / f(wi, wo) = (eta on wo's side / eta on wi's side)^2; reflection is
    /// reciprocal.
    Interface { eta: f64 },
    /// Not reciprocal, with the reason.
    NotReciprocal(&'static str),
}

/// The common interface of every reflection model.
pub trait BxDF {
    /// The lobes the model has.
    fn flags(&self) -> BxdfFlags;
    /// The BSDF value f(wo, wi), excluding the cosine; zero for delta lobes.
    fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb;
    /// Sample wi given wo from canonical samples: `uc` picks a lobe, `u` the direction.
    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample>;
    /// Solid-angle density with which `sample_f` produces wi given wo (0 for delta lobes).
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64;
    /// Hemispherical-directional reflectance rho(wo) = ∫ f(wo, wi) |cos theta_i| dwi over every
    /// direction the model scatters to.
    fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
        rho_hd_monte_carlo(self, wo, mode, 4096)
    }
    /// Hemispherical-hemispherical reflectance: (1/pi) ∫∫ f |cos theta_o| |cos theta_i| dwo dwi
    /// over wo in the upper hemisphere.
    fn rho_hh(&self, mode: TransportMode) -> Rgb {
        rho_hh_monte_carlo(self, mode, 256, 1024)
    }
    fn reciprocity(&self) -> Reciprocity {
        Reciprocity::Reciprocal
    }
}

/// A fixed, stratified set of canonical samples, so that Monte Carlo reflectances are
/// deterministic.
fn stratified_samples(n: usize, seed: u64) -> impl Iterator<Item = (f64, Vec2)> {
    let side = (n as f64).sqrt().ceil().max(1.0) as usize;
    let mut s = crate::sampling::Sampler::new(seed, 0x5eed);
    let total = side * side;
    (0..total).map(move |i| {
        let (a, b) = (i % side, i / side);
        let u = Vec2::new(
            ((a as f64 + s.next_1d()) / side as f64).min(crate::math::ONE_MINUS_EPSILON),
            ((b as f64 + s.next_1d()) / side as f64).min(crate::math::ONE_MINUS_EPSILON),
        );
        // A permuted stratified value for the lobe choice.
        let uc = ((((i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 11) as f64 / (1u64 << 53) as f64
            + s.next_1d() / total as f64)
            % 1.0)
            .min(crate::math::ONE_MINUS_EPSILON);
        (uc, u)
    })
}

/// rho(wo) by importance sampling with the model's own `sample_f` (pbrt's estimator).
pub fn rho_hd_monte_carlo<B: BxDF + ?Sized>(b: &B, wo: Vec3, mode: TransportMode, n: usize) -> Rgb {
    let mut sum = Rgb::ZERO;
    let mut count = 0usize;
    for (uc, u) in stratified_samples(n, 1) {
        count += 1;
        if let Some(s) = b.sample_f(wo, uc, u, mode) {
            let w = s.weight();
            if w.is_finite() {
                sum += w;
            }
        }
    }
    sum / count.max(1) as f64
}

/// rho_hh with wo uniform on the upper hemisphere and wi from `sample_f`.
pub fn rho_hh_monte_carlo<B: BxDF + ?Sized>(b: &B, mode: TransportMode, n_wo: usize, n_wi: usize) -> Rgb {
    let mut sum = Rgb::ZERO;
    let mut count = 0usize;
    for (_, u) in stratified_samples(n_wo, 2) {
        let wo = sample_uniform_hemisphere(u);
        if wo.z <= 0.0 {
            count += 1;
            continue;
        }
        let r = rho_hd_monte_carlo(b, wo, mode, n_wi);
        // (1/pi) ∫ rho(wo) cos theta_o dwo, with density 1/(2 pi).
        sum += r * (wo.z / UNIFORM_HEMISPHERE_PDF * crate::math::FRAC_1_PI);
        count += 1;
    }
    sum / count.max(1) as f64
}

/// Replace non-finite channels by zero: the limit value at the singular configurations (exactly
/// grazing directions, degenerate half vectors) that the models' formulas reach.
#[inline]
pub(crate) fn finite_or_zero(c: Rgb) -> Rgb {
    c.map(|v| if v.is_finite() { v } else { 0.0 })
}

/// The sample of a reflection model whose lobes are combined in `pdf`: wi must be above the
/// surface and have a positive density; f and pdf come from the model itself, so that they agree
/// with `f` and `pdf` by construction.
#[inline]
pub(crate) fn reflection_sample<B: BxDF + ?Sized>(
    b: &B,
    wo: Vec3,
    wi: Vec3,
    mode: TransportMode,
) -> Option<BsdfSample> {
    if wi.z <= 0.0 {
        return None;
    }
    let pdf = b.pdf(wo, wi);
    if !(pdf > 0.0) {
        return None;
    }
    Some(BsdfSample { wi, f: b.f(wo, wi, mode), pdf, flags: b.flags(), eta: 1.0 })
}

/// Any reflection model of brdfkit.
#[derive(Clone, Debug, PartialEq)]
pub enum Bxdf {
    Lambertian(Lambertian),
    OrenNayar(OrenNayar),
    Phong(Phong),
    BlinnPhong(BlinnPhong),
    SpecularReflection(SpecularReflection),
    SpecularTransmission(SpecularTransmission),
    Dielectric(Dielectric),
    TorranceSparrow(TorranceSparrow),
    RoughDielectric(RoughDielectric),
    FresnelBlend(FresnelBlend),
    Lafortune(Lafortune),
    Ward(Ward),
    Measured(crate::measured::Measured),
}

macro_rules! dispatch {
    ($self:ident, $b:ident => $e:expr) => {
        match $self {
            Bxdf::Lambertian($b) => $e,
            Bxdf::OrenNayar($b) => $e,
            Bxdf::Phong($b) => $e,
            Bxdf::BlinnPhong($b) => $e,
            Bxdf::SpecularReflection($b) => $e,
            Bxdf::SpecularTransmission($b) => $e,
            Bxdf::Dielectric($b) => $e,
            Bxdf::TorranceSparrow($b) => $e,
            Bxdf::RoughDielectric($b) => $e,
            Bxdf::FresnelBlend($b) => $e,
            Bxdf::Lafortune($b) => $e,
            Bxdf::Ward($b) => $e,
            Bxdf::Measured($b) => $e,
        }
    };
}

impl Bxdf {
    /// The model's name as the material description spells it.
    pub fn model_name(&self) -> &'static str {
        match self {
            Bxdf::Lambertian(_) => "lambertian",
            Bxdf::OrenNayar(_) => "oren-nayar",
            Bxdf::Phong(_) => "phong",
            Bxdf::BlinnPhong(_) => "blinn-phong",
            Bxdf::SpecularReflection(_) => "specular-reflection",
            Bxdf::SpecularTransmission(_) => "specular-transmission",
            Bxdf::Dielectric(_) => "dielectric",
            Bxdf::TorranceSparrow(_) => "microfacet",
            Bxdf::RoughDielectric(_) => "rough-dielectric",
            Bxdf::FresnelBlend(_) => "fresnel-blend",
            Bxdf::Lafortune(_) => "lafortune",
            Bxdf::Ward(_) => "ward",
            Bxdf::Measured(_) => "measured",
        }
    }

    /// The ambient coefficient used by classic local shading (Phong and Blinn-Phong), else 0.
    pub fn ambient(&self) -> Rgb {
        match self {
            Bxdf::Phong(p) => p.ambient,
            Bxdf::BlinnPhong(p) => p.ambient,
            _ => Rgb::ZERO,
        }
    }
}

impl BxDF for Bxdf {
    #[inline]
    fn flags(&self) -> BxdfFlags {
        dispatch!(self, b => b.flags())
    }
    #[inline]
    fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb {
        dispatch!(self, b => b.f(wo, wi, mode))
    }
    #[inline]
    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        dispatch!(self, b => b.sample_f(wo, uc, u, mode))
    }
    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        dispatch!(self, b => b.pdf(wo, wi))
    }
    fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
        dispatch!(self, b => b.rho_hd(wo, mode))
    }
    fn rho_hh(&self, mode: TransportMode) -> Rgb {
        dispatch!(self, b => b.rho_hh(mode))
    }
    fn reciprocity(&self) -> Reciprocity {
        dispatch!(self, b => b.reciprocity())
    }
}

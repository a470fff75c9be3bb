//! The BxDF interface and the reflection models, one file a model.
//!
//! Every model works in the local shading frame (z = normal, x = tangent), with `wo` towards the
//! viewer and `wi` towards the light, both pointing away from the surface, and unit length.
//! `f` excludes the cosine factor. Reflection models are one-sided: they are zero unless both
//! directions are above the surface. Transmissive models handle both sides of the interface.
//!
//! A model is written once, as an implementation of [`Model`] generic over the number type
//! ([`crate::lanes::Real`]): `f64` for one pair at a time, f32 SIMD lanes for the batch path and
//! the renderer. A model's parameters are of their own type `P` ([`crate::lanes::Scalar`],
//! `f64` by default, dual numbers for derivatives with respect to them), derived from in `P`
//! and brought into the lanes with `Real::lift`. The scalar interface [`BxDF`] (f, sample_f,
//! pdf in `Vec3` and `Rgb`) follows
//! for every model. A model's file also holds its material description (the serde struct, its
//! parameter ranges and catalogue entry, and the validation that builds the model); adding a
//! model is that file plus its line in [`for_each_model!`].

mod blinn_phong;
mod dielectric;
mod fresnel_blend;
mod lafortune;
mod lambertian;
mod lobes;
mod oren_nayar;
mod phong;
mod rough_dielectric;
mod specular_reflection;
mod specular_transmission;
mod torrance_sparrow;
mod ward;

pub use blinn_phong::{BlinnPhong, BlinnPhongDesc};
pub use dielectric::{Dielectric, DielectricDesc};
pub use fresnel_blend::{FresnelBlend, FresnelBlendDesc};
pub use lafortune::{LOBE_FIELDS as LAFORTUNE_LOBE_FIELDS, Lafortune, LafortuneDesc, LafortuneLobe, LobeDesc};
pub use lambertian::{Lambertian, LambertianDesc};
pub use oren_nayar::{OrenNayar, OrenNayarDesc};
pub use phong::{Phong, PhongDesc};
pub use rough_dielectric::{RoughDielectric, RoughDielectricDesc};
pub use specular_reflection::{SpecularReflection, SpecularReflectionDesc};
pub use specular_transmission::{SpecularTransmission, SpecularTransmissionDesc};
pub use torrance_sparrow::{Masking, MaskingDesc, MicrofacetDesc, TorranceSparrow};
pub use ward::{Ward, WardDesc};

use crate::geometry::{Vec2, Vec3};
use crate::lanes::{C3, Mask, Real, Scalar, V3};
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
    /// The flags of one sampled lobe of a model with these flags: its side, and specular or the
    /// model's non-delta kinds.
    pub fn of_sample(self, specular: bool, transmission: bool) -> BxdfFlags {
        let side = if transmission { BxdfFlags::TRANSMISSION } else { BxdfFlags::REFLECTION };
        let kind = if specular { BxdfFlags::SPECULAR } else { self & (BxdfFlags::DIFFUSE | BxdfFlags::GLOSSY) };
        side | kind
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

/// A sampled incident direction (one pair, f64).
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

/// Samples of incident directions at one level: lane by lane, the direction, f, the density,
/// and which lanes have a sample and of which kind.
#[derive(Clone, Copy, Debug)]
pub struct Sampled<T: Real> {
    pub wi: V3<T>,
    /// f(wo, wi) without the cosine; for a delta lobe, the coefficient of the delta.
    pub f: C3<T>,
    /// Solid-angle density; for a delta lobe, the discrete probability of the lobe.
    pub pdf: T,
    /// eta_i / eta_o across the interface, 1 for reflection.
    pub eta: T,
    /// The lanes with a sample; in the others every field is 0.
    pub valid: T::Mask,
    /// The lanes whose sample is a delta lobe.
    pub specular: T::Mask,
    /// The lanes whose sample crosses the surface.
    pub transmission: T::Mask,
}

impl<T: Real> Sampled<T> {
    /// No sample in any lane.
    #[inline(always)]
    pub fn none() -> Sampled<T> {
        let no = T::Mask::splat(false);
        Sampled {
            wi: V3::c(0.0, 0.0, 0.0),
            f: C3::zero(),
            pdf: T::zero(),
            eta: T::one(),
            valid: no,
            specular: no,
            transmission: no,
        }
    }

    /// The lanes `valid` that also have a positive finite density and finite values, every
    /// field zeroed elsewhere: what every model's `sample` returns.
    #[inline(always)]
    pub fn checked(self) -> Sampled<T> {
        let valid = self.valid
            & self.pdf.gt(T::zero())
            & self.pdf.is_finite()
            & self.f.is_finite()
            & self.wi.is_finite()
            & self.eta.is_finite();
        Sampled {
            wi: V3::select(valid, self.wi, V3::c(0.0, 0.0, 0.0)),
            f: self.f.keep(valid),
            pdf: self.pdf.keep(valid),
            eta: T::select(valid, self.eta, T::one()),
            valid,
            specular: self.specular & valid,
            transmission: self.transmission & valid,
        }
    }

    /// `a` in the lanes `m`, else `b`.
    #[inline(always)]
    pub fn select(m: T::Mask, a: Sampled<T>, b: Sampled<T>) -> Sampled<T> {
        let pick = |x: T::Mask, y: T::Mask| T::Mask::select_mask(m, x, y);
        Sampled {
            wi: V3::select(m, a.wi, b.wi),
            f: C3::select(m, a.f, b.f),
            pdf: T::select(m, a.pdf, b.pdf),
            eta: T::select(m, a.eta, b.eta),
            valid: pick(a.valid, b.valid),
            specular: pick(a.specular, b.specular),
            transmission: pick(a.transmission, b.transmission),
        }
    }

    /// The Monte Carlo weight f |cos theta_i| / pdf (0 in the lanes without a sample).
    #[inline(always)]
    pub fn weight(&self) -> C3<T> {
        (self.f * (self.wi.z.abs() / self.pdf)).keep(self.valid)
    }

    /// Lane `i` as a scalar sample, with the sampled lobe's flags derived from `flags`, the
    /// flags of the model that was sampled.
    pub fn lane(&self, i: usize, flags: BxdfFlags) -> Option<BsdfSample> {
        if !self.valid.lane(i) {
            return None;
        }
        Some(BsdfSample {
            wi: self.wi.lane(i),
            f: self.f.lane(i),
            pdf: self.pdf.lane(i),
            flags: flags.of_sample(self.specular.lane(i), self.transmission.lane(i)),
            eta: self.eta.lane(i),
        })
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

/// A reflection model, written once over the number type `T`: `f64` scalars or f32 lanes.
///
/// Directions are unit vectors in the local frame (callers normalise). Every method returns
/// finite, non-negative values for any input, zero where the model does not scatter.
pub trait Model: Clone {
    /// The lobes the model has.
    fn flags(&self) -> BxdfFlags;
    /// f(wo, wi), excluding the cosine; zero for delta lobes.
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> C3<T>;
    /// Solid-angle density with which `sample` produces wi given wo (0 for delta lobes).
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T;
    /// `eval` and `density` of one pair together, the same numbers: for callers that need both
    /// (a light sample weighted by multiple importance sampling, a mixture's sample), and for
    /// models whose two share work (a microfacet model's D and masking of wo).
    #[inline(always)]
    fn eval_density<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> (C3<T>, T) {
        (self.eval(wo, wi, mode), self.density(wo, wi))
    }
    /// Sample wi given wo from canonical samples in [0, 1): `uc` picks a lobe, `u` the
    /// direction. The result is `Sampled::checked` (a BSDF of one component returns it as it
    /// is).
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T>;
    /// Hemispherical-directional reflectance rho(wo) = ∫ f(wo, wi) |cos theta_i| dwi over every
    /// direction the model scatters to (Monte Carlo unless the model has a closed form).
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

/// The scalar interface of every model, in `Vec3` and `Rgb` (pbrt's BxDF): the f64 level of
/// [`Model`], whose `flags`, `rho_hd`, `rho_hh` and `reciprocity` it shares.
pub trait BxDF: Model {
    /// The BSDF value f(wo, wi), excluding the cosine; zero for delta lobes.
    fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb;
    /// Sample wi given wo from canonical samples: `uc` picks a lobe, `u` the direction.
    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample>;
    /// Solid-angle density with which `sample_f` produces wi given wo (0 for delta lobes).
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64;
}

impl<M: Model + ?Sized> BxDF for M {
    #[inline]
    fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb {
        self.eval::<f64>(wo.into(), wi.into(), mode).into()
    }
    #[inline]
    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        self.sample::<f64>(wo.into(), uc, [u.x, u.y], mode).lane(0, self.flags())
    }
    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        self.density::<f64>(wo.into(), wi.into())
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

/// rho(wo) by importance sampling with the model's own `sample` (pbrt's estimator).
pub fn rho_hd_monte_carlo<B: Model + ?Sized>(b: &B, wo: Vec3, mode: TransportMode, n: usize) -> Rgb {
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

/// rho_hh with wo uniform on the upper hemisphere and wi from `sample`.
pub fn rho_hh_monte_carlo<B: Model + ?Sized>(b: &B, mode: TransportMode, n_wo: usize, n_wi: usize) -> Rgb {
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

/// Every model of the material description: the `Bxdf` variant, the model's type (of
/// parameters `P` where it has parameters to differentiate), its description type (with
/// `crate::catalog::Description`) and the name of its `type` field.
/// This list is the one place a model is registered; `callback!` receives it.
macro_rules! for_each_model {
    ($callback:ident) => {
        $callback! {
            Lambertian($crate::bxdf::Lambertian<P>, $crate::bxdf::LambertianDesc) = "lambertian",
            OrenNayar($crate::bxdf::OrenNayar<P>, $crate::bxdf::OrenNayarDesc) = "oren-nayar",
            Phong($crate::bxdf::Phong<P>, $crate::bxdf::PhongDesc) = "phong",
            BlinnPhong($crate::bxdf::BlinnPhong<P>, $crate::bxdf::BlinnPhongDesc) = "blinn-phong",
            TorranceSparrow($crate::bxdf::TorranceSparrow<P>, $crate::bxdf::MicrofacetDesc) = "microfacet",
            SpecularReflection($crate::bxdf::SpecularReflection, $crate::bxdf::SpecularReflectionDesc) = "specular-reflection",
            SpecularTransmission($crate::bxdf::SpecularTransmission, $crate::bxdf::SpecularTransmissionDesc) = "specular-transmission",
            Dielectric($crate::bxdf::Dielectric, $crate::bxdf::DielectricDesc) = "dielectric",
            RoughDielectric($crate::bxdf::RoughDielectric<P>, $crate::bxdf::RoughDielectricDesc) = "rough-dielectric",
            FresnelBlend($crate::bxdf::FresnelBlend<P>, $crate::bxdf::FresnelBlendDesc) = "fresnel-blend",
            Lafortune($crate::bxdf::Lafortune<P>, $crate::bxdf::LafortuneDesc) = "lafortune",
            Ward($crate::bxdf::Ward<P>, $crate::bxdf::WardDesc) = "ward",
            Measured($crate::measured::Measured, $crate::measured::MeasuredDesc) = "measured",
        }
    };
}
pub(crate) use for_each_model;

/// Work generic over the model, run by [`Bxdf::visit`] with the concrete model type, so that a
/// loop over many pairs is compiled for one model (its parameters hoisted out of the loop).
pub trait ModelVisitor {
    type Output;
    fn visit<M: Model>(self, m: &M) -> Self::Output;
}

macro_rules! bxdf_enum {
    ($($variant:ident($model:ty, $desc:ty) = $name:literal),* $(,)?) => {
        /// Any reflection model of brdfkit, of parameters `P` (`f64`, or dual numbers for
        /// derivatives with respect to them).
        #[derive(Clone, Debug, PartialEq)]
        pub enum Bxdf<P: Scalar = f64> {
            $($variant($model)),*
        }

        impl<P: Scalar> Bxdf<P> {
            /// The model's name as the material description spells it.
            pub fn model_name(&self) -> &'static str {
                match self {
                    $(Bxdf::$variant(_) => $name),*
                }
            }

            /// Run `v` with the concrete model.
            #[inline(always)]
            pub fn visit<V: ModelVisitor>(&self, v: V) -> V::Output {
                match self {
                    $(Bxdf::$variant(m) => v.visit(m)),*
                }
            }
        }

        impl<P: Scalar> Model for Bxdf<P> {
            #[inline]
            fn flags(&self) -> BxdfFlags {
                match self {
                    $(Bxdf::$variant(m) => m.flags()),*
                }
            }
            #[inline(always)]
            fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> C3<T> {
                match self {
                    $(Bxdf::$variant(m) => m.eval(wo, wi, mode)),*
                }
            }
            #[inline(always)]
            fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
                match self {
                    $(Bxdf::$variant(m) => m.density(wo, wi)),*
                }
            }
            #[inline(always)]
            fn eval_density<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> (C3<T>, T) {
                match self {
                    $(Bxdf::$variant(m) => m.eval_density(wo, wi, mode)),*
                }
            }
            #[inline(always)]
            fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
                match self {
                    $(Bxdf::$variant(m) => m.sample(wo, uc, u, mode)),*
                }
            }
            fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
                match self {
                    $(Bxdf::$variant(m) => m.rho_hd(wo, mode)),*
                }
            }
            fn rho_hh(&self, mode: TransportMode) -> Rgb {
                match self {
                    $(Bxdf::$variant(m) => m.rho_hh(mode)),*
                }
            }
            fn reciprocity(&self) -> Reciprocity {
                match self {
                    $(Bxdf::$variant(m) => m.reciprocity()),*
                }
            }
        }
    };
}
for_each_model!(bxdf_enum);

impl<P: Scalar> Bxdf<P> {
    /// The ambient coefficient used by classic local shading (Phong and Blinn-Phong), else 0.
    pub fn ambient(&self) -> Rgb {
        match self {
            Bxdf::Phong(p) => p.ambient,
            Bxdf::BlinnPhong(p) => p.ambient,
            _ => Rgb::ZERO,
        }
    }
}

pub(crate) use lobes::{TwoLobes, diffuse_or_glossy, reflection_sample, two_lobe_density};

//! A BSDF: weighted BxDFs combined in a shading frame.
//!
//! `f` is the weighted sum of the components; `sample_f` picks one component in proportion to its
//! weight, samples it, and (for non-delta lobes) returns the sum of every component's f and the
//! mixture density sum_j p_j pdf_j, the one-sample form of multiple importance sampling with the
//! balance heuristic. Over lanes, each lane picks its own component: every component is sampled
//! and the lanes select theirs. The local-frame methods take any non-zero vectors and normalise
//! them; `in_frame` evaluates in world space through a shading frame.

use crate::bxdf::{BsdfSample, Bxdf, BxdfFlags, Model, Reciprocity, Sampled, TransportMode};
use crate::geometry::{Frame, Vec2, Vec3, try_normalize};
use crate::lanes::{C3, Mask, Real, V3};
use crate::math::ONE_MINUS_EPSILON;
use crate::spectrum::Rgb;

/// One weighted component of a BSDF.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub weight: Rgb,
    pub bxdf: Bxdf,
}

/// A component seen as its concrete model type with its weight: the batch loops run a
/// single-component BSDF as this (through `Bxdf::visit`), so that the loop is compiled for one
/// model with its parameters hoisted, and `Bsdf::sample` samples such a BSDF with it.
pub(crate) struct Weighted<'a, M> {
    model: &'a M,
    weight: Rgb,
    /// Whether the weight is 1 in every channel (a BSDF of one component, as most are): f is
    /// then the model's as it is, and a sample needs no second check.
    unit: bool,
}

impl<'a, M> Weighted<'a, M> {
    pub(crate) fn new(model: &'a M, weight: Rgb) -> Weighted<'a, M> {
        Weighted { model, weight, unit: weight.0 == [1.0; 3] }
    }
}

/// What the batch loops evaluate: a whole BSDF, or one [`Weighted`] model.
pub(crate) trait BsdfLike {
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> C3<T>;
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T;
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T>;
}

impl<M: Model> BsdfLike for Weighted<'_, M> {
    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> C3<T> {
        // A branch on the parameters, the same for every lane and every group of a loop.
        let f = self.model.eval(wo, wi, mode);
        if self.unit { f } else { f.tint(self.weight) }
    }
    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        self.model.density(wo, wi)
    }
    /// One component is sampled with probability 1: its own sample, weighted.
    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
        let mut s = self.model.sample(wo, uc, u, mode);
        if self.unit {
            // Every model's sample is checked (`Sampled::checked`) already.
            return s;
        }
        s.f = s.f.tint(self.weight);
        s.checked()
    }
}

impl BsdfLike for Bsdf {
    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> C3<T> {
        Bsdf::eval(self, wo, wi, mode)
    }
    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        Bsdf::density(self, wo, wi)
    }
    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
        Bsdf::sample(self, wo, uc, u, mode)
    }
}

/// A weighted sum of BxDFs.
#[derive(Clone, Debug, PartialEq)]
pub struct Bsdf {
    components: Vec<Component>,
    /// Probability of sampling each component.
    select: Vec<f64>,
    flags: BxdfFlags,
}

impl Bsdf {
    /// A BSDF made of one BxDF with weight 1.
    pub fn single(bxdf: Bxdf) -> Bsdf {
        Bsdf::new(vec![Component { weight: Rgb::ONE, bxdf }])
    }

    /// A BSDF from weighted components. Components with zero weight are kept (for `f`) but never
    /// sampled; if every weight is zero, the first component is sampled.
    pub fn new(components: Vec<Component>) -> Bsdf {
        let mut select: Vec<f64> = components.iter().map(|c| c.weight.average().max(0.0)).collect();
        let total: f64 = select.iter().sum();
        if total > 0.0 {
            select.iter_mut().for_each(|p| *p /= total);
        } else if !select.is_empty() {
            select.iter_mut().for_each(|p| *p = 0.0);
            select[0] = 1.0;
        }
        let flags = components.iter().fold(BxdfFlags::empty(), |f, c| f | c.bxdf.flags());
        Bsdf { components, select, flags }
    }

    pub fn components(&self) -> &[Component] {
        &self.components
    }

    /// The probability with which `sample_f` picks each component.
    pub fn selection_probabilities(&self) -> &[f64] {
        &self.select
    }

    pub fn flags(&self) -> BxdfFlags {
        self.flags
    }

    /// Ambient coefficient for local shading: the weighted sum of the components'.
    pub fn ambient(&self) -> Rgb {
        self.components.iter().map(|c| c.weight * c.bxdf.ambient()).sum()
    }

    /// The reciprocity of the whole BSDF: reciprocal only if every component is.
    pub fn reciprocity(&self) -> Reciprocity {
        let mut out = Reciprocity::Reciprocal;
        for c in &self.components {
            match c.bxdf.reciprocity() {
                Reciprocity::Reciprocal => {}
                r @ Reciprocity::NotReciprocal(_) => return r,
                r @ Reciprocity::Interface { .. } => out = r,
            }
        }
        out
    }

    // ---- any number type: unit directions in the local frame ----

    /// f(wo, wi) for unit local directions, over any number type.
    #[inline(always)]
    pub fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> C3<T> {
        let mut sum = C3::zero();
        for c in &self.components {
            sum += c.bxdf.eval(wo, wi, mode).tint(c.weight);
        }
        sum
    }

    /// The mixture density sum_j p_j pdf_j(wo, wi), over any number type.
    #[inline(always)]
    pub fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        if let [c] = self.components.as_slice() {
            return c.bxdf.density(wo, wi);
        }
        let mut p = T::zero();
        for (c, &s) in self.components.iter().zip(&self.select) {
            if s > 0.0 {
                p += c.bxdf.density(wo, wi) * T::c(s);
            }
        }
        p
    }

    /// `eval` and `density` together, the same numbers, each component's from its own
    /// `Model::eval_density` (which shares work between the two).
    #[inline(always)]
    pub fn eval_density<T: Real>(&self, wo: V3<T>, wi: V3<T>, mode: TransportMode) -> (C3<T>, T) {
        if let [c] = self.components.as_slice() {
            let (f, p) = c.bxdf.eval_density(wo, wi, mode);
            // 0 + f as `eval` sums it.
            return (C3::zero() + f.tint(c.weight), p);
        }
        let (mut f, mut p) = (C3::zero(), T::zero());
        for (c, &s) in self.components.iter().zip(&self.select) {
            if s > 0.0 {
                let (fc, pc) = c.bxdf.eval_density(wo, wi, mode);
                f += fc.tint(c.weight);
                p += pc * T::c(s);
            } else {
                f += c.bxdf.eval(wo, wi, mode).tint(c.weight);
            }
        }
        (f, p)
    }

    /// Sample wi for unit wo, over any number type; `uc` and `u` in [0, 1).
    #[inline(always)]
    pub fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
        if let [c] = self.components.as_slice() {
            return Weighted::new(&c.bxdf, c.weight).sample(wo, uc, u, mode);
        }
        let mut out = Sampled::none();
        let mut lo = 0.0;
        for (i, (c, &p)) in self.components.iter().zip(&self.select).enumerate() {
            if p <= 0.0 {
                continue;
            }
            let hi = lo + p;
            // The lanes that pick this component, and uc remapped to [0, 1) within it (the last
            // positive component takes what rounding leaves past the end).
            let last = self.select[i + 1..].iter().all(|&q| q <= 0.0);
            let pick = uc.ge(T::c(lo)) & (uc.lt(T::c(hi)) | T::Mask::splat(last));
            if pick.any() {
                let ucr = ((uc - T::c(lo)) * T::c(1.0 / p)).clamp(T::zero(), T::c(ONE_MINUS_EPSILON));
                let mut s = c.bxdf.sample(wo, ucr, u, mode);
                s.f = s.f.tint(c.weight);
                s.pdf *= T::c(p);
                out = Sampled::select(pick, s, out);
            }
            lo = hi;
        }
        // Non-delta samples carry every component's f and the mixture density.
        let smooth = out.valid & !out.specular;
        if smooth.any() {
            let (f, pdf) = self.eval_density(wo, out.wi, mode);
            out.f = C3::select(smooth, f, out.f);
            out.pdf = T::select(smooth, pdf, out.pdf);
        }
        out.checked()
    }

    // ---- f64, any directions ----

    /// f(wo, wi) in the local frame; inputs need not be normalised. Zero-length or non-finite
    /// directions give 0.
    pub fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb {
        let (Some(wo), Some(wi)) = (try_normalize(wo), try_normalize(wi)) else {
            return Rgb::ZERO;
        };
        self.eval::<f64>(wo.into(), wi.into(), mode).into()
    }

    /// Solid-angle density of sampling wi given wo (local frame).
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        let (Some(wo), Some(wi)) = (try_normalize(wo), try_normalize(wi)) else {
            return 0.0;
        };
        self.density::<f64>(wo.into(), wi.into())
    }

    /// Sample wi given wo (local frame). `uc` and `u` are canonical samples in [0, 1).
    pub fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        let wo = try_normalize(wo)?;
        let canonical = |v: f64| if v.is_finite() { v.clamp(0.0, ONE_MINUS_EPSILON) } else { 0.0 };
        let s = self.sample::<f64>(wo.into(), canonical(uc), [canonical(u.x), canonical(u.y)], mode);
        s.lane(0, self.flags)
    }

    /// rho(wo): the BSDF's hemispherical-directional reflectance (all scattered directions).
    pub fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
        let Some(wo) = try_normalize(wo) else { return Rgb::ZERO };
        self.components.iter().map(|c| c.weight * c.bxdf.rho_hd(wo, mode)).sum()
    }

    /// The hemispherical-hemispherical reflectance.
    pub fn rho_hh(&self, mode: TransportMode) -> Rgb {
        self.components.iter().map(|c| c.weight * c.bxdf.rho_hh(mode)).sum()
    }

    /// This BSDF seen through a shading frame, for world-space directions.
    pub fn in_frame(&self, frame: Frame) -> WorldBsdf<'_> {
        WorldBsdf { bsdf: self, frame }
    }

    /// Batch evaluation in the local frame at the active SIMD level: structure-of-arrays
    /// directions in, RGB out. Directions are expected to be unit length. All slices must have
    /// the same length.
    pub fn f_batch(&self, wo: [&[f32]; 3], wi: [&[f32]; 3], mode: TransportMode, out: [&mut [f32]; 3]) {
        crate::batch::f_batch(self, wo, wi, mode, out)
    }
}

/// A BSDF placed in a shading frame: world-space directions in and out.
#[derive(Clone, Copy, Debug)]
pub struct WorldBsdf<'a> {
    pub bsdf: &'a Bsdf,
    pub frame: Frame,
}

impl WorldBsdf<'_> {
    pub fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb {
        self.bsdf.f(self.frame.to_local(wo), self.frame.to_local(wi), mode)
    }
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        self.bsdf.pdf(self.frame.to_local(wo), self.frame.to_local(wi))
    }
    pub fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        let mut s = self.bsdf.sample_f(self.frame.to_local(wo), uc, u, mode)?;
        s.wi = self.frame.to_world(s.wi);
        Some(s)
    }
}

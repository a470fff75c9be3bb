//! A BSDF: weighted BxDFs combined in a shading frame.
//!
//! `f` is the weighted sum of the components; `sample_f` picks one component in proportion to its
//! weight, samples it, and (for non-delta lobes) returns the sum of every component's f and the
//! mixture density sum_j p_j pdf_j, the one-sample form of multiple importance sampling with the
//! balance heuristic. The local-frame methods take any non-zero vectors and normalise them;
//! `in_frame` evaluates in world space through a shading frame.

use crate::bxdf::{BsdfSample, BxDF, Bxdf, BxdfFlags, Reciprocity, TransportMode};
use crate::geometry::{Frame, Vec2, Vec3, try_normalize};
use crate::math::ONE_MINUS_EPSILON;
use crate::spectrum::Rgb;

/// One weighted component of a BSDF.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub weight: Rgb,
    pub bxdf: Bxdf,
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

    /// f(wo, wi) in the local frame; inputs need not be normalised. Zero-length or non-finite
    /// directions give 0.
    pub fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb {
        let (Some(wo), Some(wi)) = (try_normalize(wo), try_normalize(wi)) else {
            return Rgb::ZERO;
        };
        self.f_unit(wo, wi, mode)
    }

    #[inline]
    fn f_unit(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb {
        match self.components.as_slice() {
            [c] => c.weight * c.bxdf.f(wo, wi, mode),
            cs => cs.iter().map(|c| c.weight * c.bxdf.f(wo, wi, mode)).sum(),
        }
    }

    #[inline]
    fn pdf_unit(&self, wo: Vec3, wi: Vec3) -> f64 {
        match self.components.as_slice() {
            [c] => c.bxdf.pdf(wo, wi),
            cs => cs.iter().zip(&self.select).map(|(c, p)| if *p > 0.0 { p * c.bxdf.pdf(wo, wi) } else { 0.0 }).sum(),
        }
    }

    /// Solid-angle density of sampling wi given wo (local frame).
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        let (Some(wo), Some(wi)) = (try_normalize(wo), try_normalize(wi)) else {
            return 0.0;
        };
        self.pdf_unit(wo, wi)
    }

    /// Sample wi given wo (local frame). `uc` and `u` are canonical samples in [0, 1).
    pub fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        let wo = try_normalize(wo)?;
        let uc = if uc.is_finite() { uc.clamp(0.0, ONE_MINUS_EPSILON) } else { 0.0 };
        let u = Vec2::new(
            if u.x.is_finite() { u.x.clamp(0.0, ONE_MINUS_EPSILON) } else { 0.0 },
            if u.y.is_finite() { u.y.clamp(0.0, ONE_MINUS_EPSILON) } else { 0.0 },
        );
        if let [c] = self.components.as_slice() {
            let mut s = c.bxdf.sample_f(wo, uc, u, mode)?;
            s.f *= c.weight;
            return valid(s);
        }
        let (i, p_i, uc) = crate::sampling::sample_discrete(&self.select, uc)?;
        let c = &self.components[i];
        let mut s = c.bxdf.sample_f(wo, uc, u, mode)?;
        if s.is_specular() {
            s.f *= c.weight;
            s.pdf *= p_i;
            return valid(s);
        }
        s.f = self.f_unit(wo, s.wi, mode);
        s.pdf = self.pdf_unit(wo, s.wi);
        valid(s)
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

    /// Batch evaluation in the local frame: structure-of-arrays directions in, RGB out.
    /// Directions are expected to be unit length. All slices must have the same length.
    pub fn f_batch(&self, wo: [&[f32]; 3], wi: [&[f32]; 3], mode: TransportMode, out: [&mut [f32]; 3]) {
        crate::batch::f_batch(self, wo, wi, mode, out)
    }
}

#[inline]
fn valid(s: BsdfSample) -> Option<BsdfSample> {
    if s.pdf > 0.0 && s.pdf.is_finite() && s.f.is_finite() && s.wi.is_finite() { Some(s) } else { None }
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

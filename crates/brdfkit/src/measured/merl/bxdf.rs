//! The BxDF over a MERL table.

use super::MerlTable;
use crate::bxdf::{BsdfSample, BxdfFlags, Model, Sampled, TransportMode, per_lane};
use crate::geometry::{Vec2, Vec3};
use crate::lanes::{C3, Real, V3};
use crate::spectrum::Rgb;
use std::sync::{Arc, OnceLock};

/// A measured isotropic BRDF over a MERL table (pbrt-v2's `RegularHalfangleBRDF`), importance
/// sampled through a tabulated half-vector distribution (see [`super::sampling`]).
#[derive(Clone)]
pub struct TableBxdf {
    table: Arc<MerlTable>,
    interpolate: bool,
    sampler: Arc<OnceLock<crate::measured::sampling::HalfVectorSampler>>,
}

impl std::fmt::Debug for TableBxdf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TableBxdf {{ {:?}, interpolate: {} }}", self.table, self.interpolate)
    }
}

impl PartialEq for TableBxdf {
    fn eq(&self, o: &TableBxdf) -> bool {
        self.interpolate == o.interpolate && (Arc::ptr_eq(&self.table, &o.table) || self.table == o.table)
    }
}

impl TableBxdf {
    pub fn new(table: Arc<MerlTable>, interpolate: bool) -> TableBxdf {
        TableBxdf { table, interpolate, sampler: Arc::new(OnceLock::new()) }
    }

    pub fn table(&self) -> &Arc<MerlTable> {
        &self.table
    }

    pub fn interpolates(&self) -> bool {
        self.interpolate
    }

    /// The sampling distribution, built on first use.
    pub fn sampler(&self) -> &crate::measured::sampling::HalfVectorSampler {
        self.sampler.get_or_init(|| crate::measured::sampling::HalfVectorSampler::build(&|wo, wi| self.eval(wo, wi)))
    }

    /// f for unit directions in the upper hemisphere; missing bins give 0.
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return Rgb::ZERO;
        }
        let v = if self.interpolate { self.table.lookup_interpolated(wi, wo) } else { self.table.lookup(wi, wo) };
        v.unwrap_or(Rgb::ZERO)
    }
}

impl TableBxdf {
    fn sample_scalar(&self, wo: Vec3, uc: f64, u: Vec2) -> Option<BsdfSample> {
        if !(wo.z > 0.0) {
            return None;
        }
        let (wi, pdf) = self.sampler().sample(wo, uc, u)?;
        Some(BsdfSample { wi, f: self.eval(wo, wi), pdf, flags: BxdfFlags::GLOSSY_REFLECTION, eta: 1.0 })
    }
    fn pdf_scalar(&self, wo: Vec3, wi: Vec3) -> f64 {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return 0.0;
        }
        self.sampler().pdf(wo, wi)
    }
}

impl Model for TableBxdf {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::GLOSSY_REFLECTION | BxdfFlags::DIFFUSE
    }
    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        per_lane::eval(wo, wi, |o, i| TableBxdf::eval(self, o, i))
    }
    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        per_lane::density(wo, wi, |o, i| self.pdf_scalar(o, i))
    }
    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], _mode: TransportMode) -> Sampled<T> {
        per_lane::sample(wo, uc, u, |o, c, u| self.sample_scalar(o, c, u))
    }
}

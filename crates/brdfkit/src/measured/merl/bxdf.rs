//! The BxDF over a MERL table.

use super::MerlTable;
use crate::bxdf::{BsdfSample, BxdfFlags, Model, Sampled, TransportMode};
use crate::geometry::{Vec2, Vec3};
use crate::lanes::{C3, Mask, Real, V3};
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

impl TableBxdf {
    /// f over lanes: the lane lookup ([`MerlTable::lookup_lanes`] or its interpolated form) for
    /// pairs above the surface, 0 elsewhere and where the bin is missing.
    #[inline(always)]
    fn eval_lanes<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> C3<T> {
        let above = wo.z.gt(T::zero()) & wi.z.gt(T::zero());
        let v = if self.interpolate {
            self.table.lookup_interpolated_lanes(wi, wo)
        } else {
            self.table.lookup_lanes(wi, wo)
        };
        v.keep(above)
    }
}

/// Over f64 (one lane) the model is the exact reference: MERL's bin for every input
/// ([`super::bin_of`]) and the f64 sampler. Over f32 lanes, the lookup, the density and sampling
/// are lane kernels (indices computed in lanes, tables read with `Real::gather`).
impl Model for TableBxdf {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::GLOSSY_REFLECTION | BxdfFlags::DIFFUSE
    }
    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        if T::LANES == 1 {
            let v = TableBxdf::eval(self, wo.lane(0), wi.lane(0));
            return C3([T::c(v[0]), T::c(v[1]), T::c(v[2])]);
        }
        self.eval_lanes(wo, wi)
    }
    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        if T::LANES == 1 {
            return T::c(self.pdf_scalar(wo.lane(0), wi.lane(0)));
        }
        let above = wo.z.gt(T::zero()) & wi.z.gt(T::zero());
        self.sampler().pdf_lanes(wo, wi).keep(above)
    }
    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], _mode: TransportMode) -> Sampled<T> {
        if T::LANES == 1 {
            return scalar_sampled(self.sample_scalar(wo.lane(0), uc.lane(0), Vec2::new(u[0].lane(0), u[1].lane(0))));
        }
        let (wi, pdf, ok) = self.sampler().sample_lanes(wo, uc, u);
        let ok = ok & wo.z.gt(T::zero());
        let no = T::Mask::splat(false);
        Sampled { wi, f: self.eval_lanes(wo, wi), pdf, eta: T::one(), valid: ok, specular: no, transmission: no }
            .checked()
    }
}

/// A one-lane [`Sampled`] from an f64 sample of a measured (reflection, non-delta) model.
#[inline(always)]
pub(crate) fn scalar_sampled<T: Real>(s: Option<BsdfSample>) -> Sampled<T> {
    let Some(s) = s else { return Sampled::none() };
    let no = T::Mask::splat(false);
    Sampled {
        wi: V3::new(T::c(s.wi.x), T::c(s.wi.y), T::c(s.wi.z)),
        f: C3([T::c(s.f[0]), T::c(s.f[1]), T::c(s.f[2])]),
        pdf: T::c(s.pdf),
        eta: T::one(),
        valid: T::Mask::splat(true),
        specular: no,
        transmission: no,
    }
    .checked()
}

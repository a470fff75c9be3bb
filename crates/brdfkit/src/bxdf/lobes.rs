//! Shapes that several reflection models share: a sample whose f and density come from the
//! model itself, and a diffuse lobe plus a glossy lobe picked by a probability (Phong,
//! Blinn-Phong, Ward, Fresnel blend, Lafortune).

use super::{Model, Sampled, TransportMode};
use crate::lanes::{Mask, Real, Scalar, V3};
use crate::sampling::{cosine_hemisphere, cosine_hemisphere_density};

/// The sample of a one-sided reflection model at `wi`, drawn by the caller in the lanes `ok`:
/// f and the density come from the model's `eval` and `density`, so that they agree with them
/// by construction (the density of a model with several lobes is their mixture).
#[inline(always)]
pub(crate) fn reflection_sample<T: Real, M: Model + ?Sized>(
    m: &M,
    wo: V3<T>,
    wi: V3<T>,
    ok: T::Mask,
    mode: TransportMode,
) -> Sampled<T> {
    let no = T::Mask::splat(false);
    Sampled {
        wi,
        f: m.eval(wo, wi, mode),
        pdf: m.density(wo, wi),
        eta: T::one(),
        valid: ok & wo.z.gt(T::zero()) & wi.z.gt(T::zero()),
        specular: no,
        transmission: no,
    }
    .checked()
}

/// A model made of a cosine-weighted diffuse lobe and a glossy lobe with its own sampler,
/// picked by a probability (Phong, Blinn-Phong, Ward, Fresnel blend).
pub(crate) trait TwoLobes: Model {
    /// The probability of sampling the diffuse lobe.
    /// The parameters' number type: the probability is one of them, so that the density has
    /// its derivatives.
    type P: Scalar;
    fn diffuse_probability(&self) -> Self::P;
    /// A direction from the glossy lobe, and the lanes where it exists.
    fn sample_glossy<T: Real>(&self, wo: V3<T>, u: [T; 2]) -> (V3<T>, T::Mask);
}

/// Sample a [`TwoLobes`] model: the diffuse lobe where `uc < p_diffuse`, else the glossy one.
#[inline(always)]
pub(crate) fn diffuse_or_glossy<T: Real, M: TwoLobes>(
    m: &M,
    wo: V3<T>,
    uc: T,
    u: [T; 2],
    mode: TransportMode,
) -> Sampled<T> {
    let p_diffuse = m.diffuse_probability().value();
    if p_diffuse >= 1.0 {
        return reflection_sample(m, wo, cosine_hemisphere(u), T::Mask::splat(true), mode);
    }
    let (g, ok) = m.sample_glossy(wo, u);
    if p_diffuse <= 0.0 {
        return reflection_sample(m, wo, g, ok, mode);
    }
    let pick = uc.lt(T::c(p_diffuse));
    let wi = V3::select(pick, cosine_hemisphere(u), g);
    reflection_sample(m, wo, wi, pick | ok, mode)
}

/// The density of `diffuse_or_glossy`: p_diffuse cos(theta_i)/pi + (1 - p_diffuse) glossy.
#[inline(always)]
pub(crate) fn two_lobe_density<P: Scalar, T: Real>(p_diffuse: P, cos_i: T, glossy: T) -> T {
    let d = cosine_hemisphere_density(cos_i);
    if p_diffuse.value() >= 1.0 {
        d
    } else if p_diffuse.value() <= 0.0 {
        glossy
    } else {
        d * T::lift(p_diffuse) + glossy * T::lift(P::one() - p_diffuse)
    }
}

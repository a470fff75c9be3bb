//! Lafortune's generalised cosine lobes.
//!
//! Parameters:
//! - `diffuse` (RGB): a Lambertian term;
//! - `lobes`: any number of lobes, each with RGB coefficients `cx`, `cy`, `cz` and an RGB
//!   `exponent`. cx = cy = -1, cz = 1 is a Phong lobe about the mirror direction; cx = cy > 0
//!   gives retro-reflection; |cx| != |cz| moves the lobe off-specular.
//!
//! Sampling: the diffuse term cosine-weighted, and each lobe as a cos^n lobe about its axis
//! (cx wo.x, cy wo.y, cz wo.z) with luminance-averaged coefficients, picked in proportion to
//! estimated albedos.

use super::{BsdfSample, BxDF, BxdfFlags, TransportMode};
use crate::geometry::{Frame, Vec2, Vec3};
use crate::math::{FRAC_1_PI, PI};
use crate::sampling::{
    cosine_hemisphere_pdf, cosine_power_pdf, sample_cosine_hemisphere, sample_cosine_power, sample_discrete,
};
use crate::spectrum::Rgb;

/// One lobe: (cx wo.x wi.x + cy wo.y wi.y + cz wo.z wi.z)^exponent per channel; zero where the
/// base is not positive.
#[derive(Clone, Debug, PartialEq)]
pub struct LafortuneLobe {
    pub cx: Rgb,
    pub cy: Rgb,
    pub cz: Rgb,
    pub exponent: Rgb,
}

/// Lafortune, Foo, Torrance & Greenberg 1997, "Non-linear approximation of reflectance
/// functions": f = diffuse/pi + sum over lobes of (cx wo.x wi.x + cy wo.y wi.y + cz wo.z wi.z)^n.
#[derive(Clone, Debug, PartialEq)]
pub struct Lafortune {
    pub diffuse: Rgb,
    pub lobes: Vec<LafortuneLobe>,
}

/// Sampling shape of a lobe for a given wo: its unit axis, exponent and magnitude.
struct LobeShape {
    axis: Vec3,
    exponent: f64,
    weight: f64,
}

const MAX_LOBES_ON_STACK: usize = 8;

impl Lafortune {
    fn shape(lobe: &LafortuneLobe, wo: Vec3) -> LobeShape {
        let a = Vec3::new(lobe.cx.luminance() * wo.x, lobe.cy.luminance() * wo.y, lobe.cz.luminance() * wo.z);
        let n = lobe.exponent.luminance().max(0.0);
        let len = a.length();
        if !(len > 0.0) || !len.is_finite() {
            return LobeShape { axis: Vec3::Z, exponent: n, weight: 0.0 };
        }
        // Peak value |a|^n times the lobe's solid angle 2 pi / (n + 1).
        let weight = len.powf(n) * 2.0 * PI / (n + 1.0);
        LobeShape { axis: a / len, exponent: n, weight: if weight.is_finite() { weight } else { 0.0 } }
    }

    /// Component weights: diffuse first, then each lobe.
    fn weights(&self, wo: Vec3, out: &mut Vec<f64>, shapes: &mut Vec<LobeShape>) {
        out.clear();
        shapes.clear();
        out.push(self.diffuse.luminance().max(0.0));
        for l in &self.lobes {
            let s = Self::shape(l, wo);
            out.push(s.weight);
            shapes.push(s);
        }
        if out.iter().all(|&w| w <= 0.0) {
            out[0] = 1.0;
        }
    }
}

impl BxDF for Lafortune {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION | BxdfFlags::GLOSSY
    }

    fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> Rgb {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::ZERO;
        }
        let mut v = self.diffuse * FRAC_1_PI;
        let (x, y, z) = (wo.x * wi.x, wo.y * wi.y, wo.z * wi.z);
        for l in &self.lobes {
            for c in 0..3 {
                let base = l.cx[c] * x + l.cy[c] * y + l.cz[c] * z;
                if base > 0.0 {
                    v[c] += base.powf(l.exponent[c]);
                }
            }
        }
        super::finite_or_zero(v)
    }

    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let mut w = Vec::with_capacity(MAX_LOBES_ON_STACK);
        let mut shapes = Vec::with_capacity(MAX_LOBES_ON_STACK);
        self.weights(wo, &mut w, &mut shapes);
        let (i, _, _) = sample_discrete(&w, uc)?;
        let wi = if i == 0 {
            sample_cosine_hemisphere(u)
        } else {
            let s = &shapes[i - 1];
            Frame::from_normal(s.axis).to_world(sample_cosine_power(u, s.exponent))
        };
        super::reflection_sample(self, wo, wi, mode)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let mut w = Vec::with_capacity(MAX_LOBES_ON_STACK);
        let mut shapes = Vec::with_capacity(MAX_LOBES_ON_STACK);
        self.weights(wo, &mut w, &mut shapes);
        let total: f64 = w.iter().sum();
        let mut p = w[0] * cosine_hemisphere_pdf(wi.z);
        for (wj, s) in w[1..].iter().zip(&shapes) {
            if *wj > 0.0 {
                p += wj * cosine_power_pdf(s.axis.dot(wi).min(1.0), s.exponent);
            }
        }
        let p = p / total;
        if p.is_finite() { p } else { 0.0 }
    }
}

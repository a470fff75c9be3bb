//! Lafortune's generalised cosine lobes (`"lafortune"`).
//!
//! Parameters:
//! - `diffuse` (RGB): a Lambertian term;
//! - `lobes`: up to 64 lobes, each with RGB coefficients `cx`, `cy`, `cz` and an RGB
//!   `exponent`. cx = cy = -1, cz = 1 is a Phong lobe about the mirror direction; cx = cy > 0
//!   gives retro-reflection; |cx| != |cz| moves the lobe off-specular.
//!
//! Sampling: the diffuse term cosine-weighted, and each lobe as a cos^n lobe about its axis
//! (cx wo.x, cy wo.y, cz wo.z) with luminance-averaged coefficients, picked in proportion to
//! estimated albedos.

use super::{BxdfFlags, Model, Sampled, TransportMode, reflection_sample};
use crate::catalog::{Description, Kind, MAX_EXPONENT, ModelInfo, Param, Seeds, nonneg_color};
use crate::lanes::{C3, Mask, Real, Scalar, V3};
use crate::material::{Color, DescError, err, join};
use crate::math::{FRAC_1_PI, PI};
use crate::sampling::{cosine_hemisphere, cosine_hemisphere_density, cosine_power, cosine_power_density};
use crate::spectrum::Rgb;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One lobe: (cx wo.x wi.x + cy wo.y wi.y + cz wo.z wi.z)^exponent per channel; zero where the
/// base is not positive.
#[derive(Clone, Debug, PartialEq)]
pub struct LafortuneLobe<P = f64> {
    pub cx: Rgb<P>,
    pub cy: Rgb<P>,
    pub cz: Rgb<P>,
    pub exponent: Rgb<P>,
}

/// Lafortune, Foo, Torrance & Greenberg 1997, "Non-linear approximation of reflectance
/// functions": f = diffuse/pi + sum over lobes of (cx wo.x wi.x + cy wo.y wi.y + cz wo.z wi.z)^n.
#[derive(Clone, Debug, PartialEq)]
pub struct Lafortune<P = f64> {
    pub diffuse: Rgb<P>,
    pub lobes: Vec<LafortuneLobe<P>>,
}

/// The sampling shape of a lobe for the lanes' wo: its unit axis, and its weight (peak value
/// |a|^n times the lobe's solid angle 2 pi / (n + 1)).
#[inline(always)]
fn shape<P: Scalar, T: Real>(lobe: &LafortuneLobe<P>, wo: V3<T>) -> (V3<T>, T) {
    let lum = |c: Rgb<P>| T::lift(c.luminance_p());
    let a = V3::new(wo.x * lum(lobe.cx), wo.y * lum(lobe.cy), wo.z * lum(lobe.cz));
    let n = sampling_exponent(lobe);
    let len = a.length();
    let w = (len.powf(T::lift(n)) * T::lift(P::c(2.0 * PI) / (n + P::one()))).keep(len.gt(T::zero())).finite_or_zero();
    (a * len.recip(), w)
}

/// The exponent a lobe is sampled with: its luminance-averaged exponent.
fn sampling_exponent<P: Scalar>(lobe: &LafortuneLobe<P>) -> P {
    lobe.exponent.luminance_p().max(P::zero())
}

impl<P: Scalar> Lafortune<P> {
    /// The diffuse term's sampling weight (1 when every weight vanishes).
    #[inline(always)]
    fn diffuse_weight<T: Real>(&self, lobes_total: T) -> T {
        let d = T::lift(self.diffuse.luminance_p().max(P::zero()));
        T::select((d + lobes_total).gt(T::zero()), d, T::one())
    }
}

impl<P: Scalar> Model for Lafortune<P> {
    fn flags(&self) -> BxdfFlags {
        BxdfFlags::DIFFUSE_REFLECTION | BxdfFlags::GLOSSY
    }

    #[inline(always)]
    fn eval<T: Real>(&self, wo: V3<T>, wi: V3<T>, _mode: TransportMode) -> C3<T> {
        let mut v = C3::c(self.diffuse.map_p(|d| d * P::c(FRAC_1_PI)));
        let (x, y, z) = (wo.x * wi.x, wo.y * wi.y, wo.z * wi.z);
        for l in &self.lobes {
            // A channel with the previous one's coefficients and exponent has its value: a grey
            // lobe costs one power, not three.
            let mut p = T::zero();
            for c in 0..3 {
                let same = c > 0
                    && (l.cx[c], l.cy[c], l.cz[c], l.exponent[c])
                        == (l.cx[c - 1], l.cy[c - 1], l.cz[c - 1], l.exponent[c - 1]);
                if !same {
                    let base = x * T::lift(l.cx[c]) + y * T::lift(l.cy[c]) + z * T::lift(l.cz[c]);
                    // The lanes of a base that is not positive are masked out; NaN, too.
                    p = base.powf_pos(T::lift(l.exponent[c])).keep(base.gt(T::zero()));
                }
                v.0[c] += p;
            }
        }
        v.keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero())).finite_or_zero()
    }

    #[inline(always)]
    fn sample<T: Real>(&self, wo: V3<T>, uc: T, u: [T; 2], mode: TransportMode) -> Sampled<T> {
        let mut lobes_total = T::zero();
        for l in &self.lobes {
            lobes_total += shape(l, wo).1;
        }
        let wd = self.diffuse_weight(lobes_total);
        let target = uc * (wd + lobes_total);
        // The diffuse lobe takes [0, wd), lobe j the next interval of its weight.
        let mut wi = cosine_hemisphere(u);
        let mut acc = wd;
        for l in &self.lobes {
            let (axis, w) = shape(l, wo);
            let pick = target.ge(acc) & w.gt(T::zero());
            wi = V3::select(pick, axis.from_basis(cosine_power(u, sampling_exponent(l))), wi);
            acc += w;
        }
        reflection_sample(self, wo, wi, T::Mask::splat(true), mode)
    }

    #[inline(always)]
    fn density<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        let mut lobes_total = T::zero();
        let mut p = T::zero();
        for l in &self.lobes {
            let (axis, w) = shape(l, wo);
            lobes_total += w;
            p += (w * cosine_power_density(axis.dot(wi).min(T::one()), sampling_exponent(l))).keep(w.gt(T::zero()));
        }
        let wd = self.diffuse_weight(lobes_total);
        let p = (wd * cosine_hemisphere_density(wi.z) + p) / (wd + lobes_total);
        p.keep(wo.z.gt(T::zero()) & wi.z.gt(T::zero())).finite_or_zero()
    }
}

/// Most lobes a description may have.
pub const MAX_LOBES: usize = 64;

const DIFFUSE: Param = nonneg_color("diffuse", "a Lambertian term").default(0.0);
const COEFFICIENT: Param = Param::color("cx", "a coefficient", -1e3, 1e3, "");
const LOBE_EXPONENT: Param = Param::color("exponent", "an exponent", 0.0, MAX_EXPONENT, "");
/// The fields of one lobe (`catalog::field`).
pub const LOBE_FIELDS: &[Param] = &[COEFFICIENT, COEFFICIENT.named("cy"), COEFFICIENT.named("cz"), LOBE_EXPONENT];

/// `{"type":"lafortune","diffuse":..,"lobes":[{"cx":..,"cy":..,"cz":..,"exponent":..}, ...]}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LafortuneDesc {
    #[serde(default)]
    pub diffuse: Color,
    pub lobes: Vec<LobeDesc>,
}

/// One lobe of a Lafortune model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LobeDesc {
    pub cx: Color,
    pub cy: Color,
    pub cz: Color,
    pub exponent: Color,
}

impl Description for LafortuneDesc {
    type Model<P: Scalar> = Lafortune<P>;
    const INFO: ModelInfo = ModelInfo {
        name: "lafortune",
        summary: "Lafortune 1997: diffuse/pi + sum of (cx x x' + cy y y' + cz z z')^n lobes",
        params: &[
            DIFFUSE,
            Param {
                name: "lobes",
                kind: Kind::List,
                doc: "up to 64 of {cx, cy, cz: RGB in [-1000, 1000], exponent: RGB in [0, 1e6]}",
            },
        ],
        example: r#"{"type":"lafortune","diffuse":0.2,"lobes":[{"cx":-1.0,"cy":-1.0,"cz":0.95,"exponent":20},{"cx":0.6,"cy":0.6,"cz":0.6,"exponent":5}]}"#,
    };

    fn build<P: Scalar>(&self, path: &str, _base: Option<&Path>, seeds: &Seeds) -> Result<Lafortune<P>, DescError> {
        let lp = join(path, "lobes");
        if self.lobes.len() > MAX_LOBES {
            return Err(err(&lp, format!("at most {MAX_LOBES} lobes, got {}", self.lobes.len())));
        }
        let mut lobes = Vec::with_capacity(self.lobes.len());
        for (i, l) in self.lobes.iter().enumerate() {
            let p = format!("{lp}[{i}]");
            let field = |name: &str, kind: &Param, c: &Color| {
                let f = join(&p, name);
                Ok::<Rgb<P>, DescError>(seeds.color(&f, kind.check_color(&f, c)?))
            };
            lobes.push(LafortuneLobe {
                cx: field("cx", &COEFFICIENT, &l.cx)?,
                cy: field("cy", &COEFFICIENT, &l.cy)?,
                cz: field("cz", &COEFFICIENT, &l.cz)?,
                exponent: field("exponent", &LOBE_EXPONENT, &l.exponent)?,
            });
        }
        let pd = join(path, "diffuse");
        Ok(Lafortune { diffuse: seeds.color(&pd, DIFFUSE.check_color(&pd, &self.diffuse)?), lobes })
    }
}

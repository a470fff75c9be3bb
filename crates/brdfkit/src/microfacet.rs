//! Microfacet normal distributions: D(wh), Smith masking, and importance sampling of wh, over
//! any number type; and their description (`{"type":"ggx","alpha":0.2}`).
//!
//! Every distribution is normalised so that the projected microfacet area covers the
//! macrosurface, ∫ D(wh) cos(theta_h) dwh = 1 (exactly for Blinn, Beckmann and GGX;
//! Ashikhmin-Shirley's anisotropic normalisation is their paper's approximation).
//!
//! Blinn and Ashikhmin-Shirley sample wh from their own cos^e lobes; Beckmann and GGX sample the
//! distribution of normals visible from wo (Heitz & d'Eon 2014; Heitz 2018), so the sampled
//! density is D_wo(wh) = G1(wo) max(0, wo.wh) D(wh) / cos(theta_o).

use crate::catalog::{Kind, Param, Seeds, alpha, exponent};
use crate::geometry::{Vec2, Vec3};
use crate::lanes::{Mask, Real, Scalar, V3};
use crate::material::{DescError, err, join, tagged_enum_deserialize};
use crate::math::{INV_2PI, PI};
use serde::{Deserialize, Serialize};

/// A microfacet normal distribution in the local frame (z = normal, x = tangent).
/// Its parameters are `P` (`f64`, or dual numbers for derivatives with respect to them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MicrofacetDistribution<P = f64> {
    /// Blinn 1977: D = (e + 2)/(2 pi) cos^e(theta_h).
    Blinn { exponent: P },
    /// Ashikhmin & Shirley 2000: D = sqrt((ex + 2)(ey + 2))/(2 pi) cos(theta_h)^(ex cos^2 phi_h + ey sin^2 phi_h).
    AshikhminShirley { exponent_x: P, exponent_y: P },
    /// Beckmann 1963: D = exp(-tan^2 theta_h (cos^2 phi/ax^2 + sin^2 phi/ay^2)) / (pi ax ay cos^4 theta_h).
    Beckmann { alpha_x: P, alpha_y: P },
    /// Trowbridge-Reitz 1975 / GGX (Walter et al. 2007): D = 1 / (pi ax ay (x^2/ax^2 + y^2/ay^2 + z^2)^2).
    Ggx { alpha_x: P, alpha_y: P },
}

use MicrofacetDistribution::*;

impl<P: Scalar> MicrofacetDistribution<P> {
    /// Whether the distribution has an exact Smith masking function (Beckmann and GGX).
    pub fn has_smith(&self) -> bool {
        matches!(self, Beckmann { .. } | Ggx { .. })
    }

    /// The microfacet normal density D per unit solid angle at the direction of `h`, which
    /// need not be normalised (a half vector wo + wi); 0 below the horizon.
    #[inline(always)]
    pub fn d<T: Real>(&self, h: V3<T>) -> T {
        let z = h.z;
        let len2 = h.length_squared();
        let v = match *self {
            Blinn { exponent } => {
                cos_power(h, len2, T::lift(exponent)) * T::lift((exponent + P::c(2.0)) * P::c(INV_2PI))
            }
            AshikhminShirley { exponent_x, exponent_y } => {
                let e = anisotropic_exponent(h, exponent_x, exponent_y);
                let norm = ((exponent_x + P::c(2.0)) * (exponent_y + P::c(2.0))).sqrt() * P::c(INV_2PI);
                cos_power(h, len2, e) * T::lift(norm)
            }
            Beckmann { alpha_x, alpha_y } => {
                // tan^2 theta (cos^2 phi/ax^2 + sin^2 phi/ay^2) and 1/cos^4 theta from h, with
                // one division.
                let inv_z2 = (z * z).recip();
                let e = ((h.x * T::lift(alpha_x.recip())).sqr() + (h.y * T::lift(alpha_y.recip())).sqr()) * inv_z2;
                let sec2 = len2 * inv_z2;
                (-e).exp() * (sec2 * sec2) * T::lift((P::c(PI) * alpha_x * alpha_y).recip())
            }
            Ggx { alpha_x, alpha_y } => {
                // 1 / (pi ax ay (x^2/ax^2 + y^2/ay^2 + z^2)^2) of the unit vector, from h.
                let t = (h.x * T::lift(alpha_x.recip())).sqr() + (h.y * T::lift(alpha_y.recip())).sqr() + z * z;
                (len2 * len2) / (t * t) * T::lift((P::c(PI) * alpha_x * alpha_y).recip())
            }
        };
        v.keep(z.gt(T::zero())).finite_or_zero()
    }

    /// |cos theta| (1 + Lambda(w)) of a unit direction, with Smith's Lambda (Smith 1967; Heitz
    /// 2014, "Understanding the masking-shadowing function"), the ratio of hidden to visible
    /// projected area; the masking terms derive from it: G1 = |cos| / A. For GGX it is
    /// (|cos| + sqrt(cos^2 + ax^2 x^2 + ay^2 y^2)) / 2, free of divisions and cancellation.
    /// |cos theta| for Blinn and Ashikhmin-Shirley, which have no Smith form (they use the
    /// V-groove term).
    #[inline(always)]
    pub fn cos_one_plus_lambda<T: Real>(&self, w: V3<T>) -> T {
        self.twice_cos_one_plus_lambda(w) * T::c(0.5)
    }

    /// 2 |cos theta| (1 + Lambda(w)), the form the masking terms use: the same numbers as twice
    /// `cos_one_plus_lambda` (scaling by two is exact), one multiplication fewer.
    #[inline(always)]
    pub fn twice_cos_one_plus_lambda<T: Real>(&self, w: V3<T>) -> T {
        let c = w.z.abs();
        match *self {
            Blinn { .. } | AshikhminShirley { .. } => c + c,
            Beckmann { alpha_x, alpha_y } => {
                let s = ((w.x * T::lift(alpha_x)).sqr() + (w.y * T::lift(alpha_y)).sqr()).sqrt();
                // a = 1 / (alpha tan(theta)); Lambda = (erf(a) - 1)/2 + exp(-a^2)/(2 a sqrt(pi)),
                // written with erfc for large a, so that 2 |cos| Lambda =
                // s exp(-a^2)/sqrt(pi) - |cos| erfc(a) = s phi(a).
                let a = c / s;
                let l2 = if T::EPSILON > 1e-10 {
                    s * beckmann_phi(a)
                } else {
                    let (gauss, erfc) = a.gauss_erfc();
                    s * gauss * T::c(1.0 / PI.sqrt()) - c * erfc
                };
                (c + c) + T::select(s.gt(T::zero()), l2.max(T::zero()), T::zero())
            }
            Ggx { alpha_x, alpha_y } => {
                let t = (w.x * T::lift(alpha_x)).sqr() + (w.y * T::lift(alpha_y)).sqr();
                c + (c * c + t).sqrt()
            }
        }
    }

    /// Smith's Lambda(w); infinite at grazing directions of Beckmann and GGX.
    #[inline(always)]
    pub fn lambda<T: Real>(&self, w: V3<T>) -> T {
        let c = w.z.abs();
        let v = (self.cos_one_plus_lambda(w) - c) / c;
        T::select(c.eq(T::zero()) & self.cos_one_plus_lambda(w).gt(T::zero()), T::c(f64::INFINITY), v.max(T::zero()))
    }

    /// Smith's monostatic masking G1(w) = 1 / (1 + Lambda(w)) = |cos| / A(w), without the
    /// facet-side test; 0 at grazing directions.
    #[inline(always)]
    pub fn g1<T: Real>(&self, w: V3<T>) -> T {
        let c = w.z.abs();
        (c / self.cos_one_plus_lambda(w)).keep(c.gt(T::zero()))
    }

    /// Sample a microfacet normal for outgoing direction `wo` (either hemisphere; the result is in
    /// the upper hemisphere).
    #[inline(always)]
    pub fn sample_wh<T: Real>(&self, wo: V3<T>, u: [T; 2]) -> V3<T> {
        match *self {
            Blinn { exponent } => crate::sampling::cosine_power(u, exponent),
            AshikhminShirley { exponent_x, exponent_y } => sample_ashikhmin_shirley(u, exponent_x, exponent_y),
            Beckmann { alpha_x, alpha_y } => sample_beckmann_visible(upper(wo), alpha_x, alpha_y, u),
            Ggx { alpha_x, alpha_y } => sample_ggx_visible(upper(wo), alpha_x, alpha_y, u),
        }
    }

    /// Density of `sample_wh(wo, .)` at `wh`, per unit solid angle of wh.
    #[inline(always)]
    pub fn pdf_wh<T: Real>(&self, wo: V3<T>, wh: V3<T>) -> T {
        let v = match *self {
            Blinn { exponent } => {
                cos_power(wh, wh.length_squared(), T::lift(exponent)) * T::lift((exponent + P::one()) * P::c(INV_2PI))
            }
            AshikhminShirley { exponent_x, exponent_y } => {
                let e = anisotropic_exponent(wh, exponent_x, exponent_y);
                let norm = ((exponent_x + P::one()) * (exponent_y + P::one())).sqrt() * P::c(INV_2PI);
                cos_power(wh, wh.length_squared(), e) * T::lift(norm)
            }
            Beckmann { .. } | Ggx { .. } => {
                return visible_pdf_wh(wo, wh, self.d(wh), self.twice_cos_one_plus_lambda(wo));
            }
        };
        v.keep(wh.z.gt(T::zero())).finite_or_zero()
    }

    /// The density of wi = reflect(wo, wh) when wh is drawn by `sample_wh`, per unit solid angle
    /// of wi: pdf_wh(wh) / (4 wo.wh) at the half vector of unit `wo` and `wi`, for wo above the
    /// surface (0 below it, or where wo.wh <= 0). For the visible normals of Beckmann and GGX,
    /// pdf_wh = (wo.wh) D(wh) / A(wo) with A(wo) = cos(theta_o) (1 + Lambda(wo)), so that the
    /// density is D(wh) / (4 A(wo)), with no normalised half vector needed.
    #[inline(always)]
    pub fn pdf_reflected<T: Real>(&self, wo: V3<T>, wi: V3<T>) -> T {
        let h = wo + wi;
        match *self {
            Beckmann { .. } | Ggx { .. } => visible_pdf_reflected(wo, h, self.d(h), self.twice_cos_one_plus_lambda(wo)),
            Blinn { .. } | AshikhminShirley { .. } => {
                let wh = h * h.length_squared().sqrt().recip();
                reflected_only(wo, h, self.pdf_wh(wo, wh) / (T::c(4.0) * wo.dot(wh)))
            }
        }
    }

    /// `d` of an f64 direction.
    pub fn d_f64(&self, wh: Vec3) -> f64 {
        self.d::<f64>(wh.into())
    }

    /// `lambda` of an f64 direction.
    pub fn lambda_f64(&self, w: Vec3) -> f64 {
        self.lambda::<f64>(w.into())
    }
}

/// `pdf_wh` of Beckmann and GGX, G1(w) max(0, w.wh) D(wh) / cos(theta_w) with G1 = cos / A(w)
/// and w = wo mirrored into the upper hemisphere, from D(wh) and 2 A(wo)
/// (`twice_cos_one_plus_lambda`), for a caller that has both (the microfacet model's sample
/// evaluates f with them). A(w) = A(wo): it depends on |cos| and the squares of x and y alone.
#[inline(always)]
pub fn visible_pdf_wh<T: Real>(wo: V3<T>, wh: V3<T>, d: T, a2o: T) -> T {
    let w = upper(wo);
    let v = (w.dot(wh).max(T::zero()) * d / (a2o * T::c(0.5))).keep(w.z.gt(T::zero()));
    v.keep(wh.z.gt(T::zero())).finite_or_zero()
}

/// `pdf_reflected` of Beckmann and GGX, D(h) / (4 A(wo)) for h = wo + wi, from D(h) and
/// 2 A(wo), for a caller that has both (the microfacet model's f uses them).
#[inline(always)]
pub fn visible_pdf_reflected<T: Real>(wo: V3<T>, h: V3<T>, d: T, a2o: T) -> T {
    reflected_only(wo, h, d / (T::c(2.0) * a2o))
}

/// phi(a) = exp(-a^2)/sqrt(pi) - a erfc(a) for a >= 0 in f32 lanes, the factor of Beckmann's
/// Smith term 2 |cos| Lambda = s phi(a) (`twice_cos_one_plus_lambda`): a rational function of
/// degrees (6, 6) fitted on [0, 3.5] (`tools/fit_beckmann_phi.py`), within 2.2e-8 of phi there
/// and within 1.3e-7 of 2 A = 2 |cos| + s phi evaluated in f32, and 0 beyond, where phi < 1e-7.
/// It takes the place of an exponential and erfc's polynomial (the f64 and dual-number levels
/// compute the exact form).
#[inline(always)]
fn beckmann_phi<T: Real>(a: T) -> T {
    const P: [f64; 7] = [
        4.5076035365e-04,
        -8.6733555874e-03,
        7.0108824582e-02,
        -3.0500558234e-01,
        7.5386780746e-01,
        -1.0045333713e+00,
        5.6418956186e-01,
    ];
    const Q: [f64; 7] = [
        4.0153816145e-03,
        7.2905155008e-03,
        3.8129780830e-02,
        3.7527832748e-02,
        3.2203698748e-01,
        -8.0398091439e-03,
        1.0,
    ];
    // Horner's rule, written out: everything that touches lanes is inlined into the kernel.
    let (mut p, mut q) = (T::c(P[0]), T::c(Q[0]));
    for k in 1..7 {
        p = p.mul_add(a, T::c(P[k]));
        q = q.mul_add(a, T::c(Q[k]));
    }
    (p / q).keep(a.lt(T::c(3.5)))
}

/// A reflected density `v` where wo is above the surface and on the front of h = wo + wi, else 0.
#[inline(always)]
fn reflected_only<T: Real>(wo: V3<T>, h: V3<T>, v: T) -> T {
    v.keep(wo.z.gt(T::zero()) & wo.dot(h).gt(T::zero())).finite_or_zero()
}

/// `w` mirrored into the upper hemisphere.
#[inline(always)]
fn upper<T: Real>(w: V3<T>) -> V3<T> {
    V3::select(w.z.lt(T::zero()), -w, w)
}

/// cos^e(theta_h) of the direction of h (of squared length `len2`, upper hemisphere; 0 below),
/// as exp(e/2 ln cos^2). Near the axis (sin^2 < 1/2) ln cos^2 = ln(1 - sin^2) with
/// sin^2 = (x^2 + y^2) / len2 and ln(1 + x) in Goldberg's form ln(u) x / (u - 1), u = 1 + x
/// (Goldberg 1991, "What every computer scientist should know about floating-point arithmetic",
/// thm. 4): cos itself, close to 1 in a sharp lobe, carries 2^-24 of relative rounding in f32,
/// which the power multiplies by e (1e-4 at e = 2000), and sin^2 does not. Away from the axis,
/// ln(z^2 / len2), where 1 - sin^2 would cancel instead.
#[inline(always)]
fn cos_power<T: Real>(h: V3<T>, len2: T, e: T) -> T {
    let x = -(h.x * h.x + h.y * h.y) / len2;
    let u = T::one() + x;
    // One logarithm a lane: of u near the axis (corrected to ln(1 + x)), of z^2 / len2 away.
    let near = x.gt(T::c(-0.5));
    let l = T::select(near, u, h.z * h.z / len2).ln();
    let ln_cos2 = T::select(near, T::select(u.eq(T::one()), x, l * x / (u - T::one())), l);
    (ln_cos2 * e * T::c(0.5)).exp().keep(h.z.gt(T::zero()))
}

/// The Ashikhmin-Shirley exponent ex cos^2 phi + ey sin^2 phi of a unit direction.
#[inline(always)]
fn anisotropic_exponent<P: Scalar, T: Real>(w: V3<T>, ex: P, ey: P) -> T {
    if ex == ey {
        return T::lift(ex);
    }
    let (x2, y2) = (w.x * w.x, w.y * w.y);
    let s2 = x2 + y2;
    T::select(s2.eq(T::zero()), T::lift(ex), (T::lift(ex) * x2 + T::lift(ey) * y2) / s2)
}

/// Ashikhmin & Shirley 2000, eq. 9: phi = atan(sqrt((ex+1)/(ey+1)) tan(pi u1 / 2)) in the first
/// quadrant, mirrored into the other three; cos theta = u2^(1/(ex cos^2 phi + ey sin^2 phi + 1)).
#[inline(always)]
fn sample_ashikhmin_shirley<P: Scalar, T: Real>(u: [T; 2], ex: P, ey: P) -> V3<T> {
    let q = (u[0] * T::c(4.0)).floor().min(T::c(3.0));
    let uq = (u[0] * T::c(4.0) - q).clamp(T::zero(), T::one());
    let a = uq * T::c(0.5 * PI);
    let phi0 = if ex == ey {
        a
    } else {
        // |tan| keeps the quadrant where the rounded angle lands just past pi/2.
        (T::lift(((ex + P::one()) / (ey + P::one())).sqrt()) * a.tan().abs()).atan()
    };
    let phi = T::select(
        q.lt(T::one()),
        phi0,
        T::select(q.lt(T::c(2.0)), T::c(PI) - phi0, T::select(q.lt(T::c(3.0)), T::c(PI) + phi0, T::c(2.0 * PI) - phi0)),
    );
    let (sp, cp) = phi.sin_cos();
    let e = T::lift(ex) * cp * cp + T::lift(ey) * sp * sp;
    let cos_t = u[1].powf((e + T::one()).recip());
    let sin_t = (T::one() - cos_t * cos_t).safe_sqrt();
    V3::new(sin_t * cp, sin_t * sp, cos_t)
}

/// Visible-normal sampling of GGX (Heitz 2018, "Sampling the GGX distribution of visible
/// normals"): stretch wo to the unit-roughness configuration, sample the projected hemisphere
/// seen from it, and unstretch the normal.
#[inline(always)]
fn sample_ggx_visible<P: Scalar, T: Real>(wo: V3<T>, ax: P, ay: P, u: [T; 2]) -> V3<T> {
    let (ax, ay) = (T::lift(ax), T::lift(ay));
    let vh = V3::new(wo.x * ax, wo.y * ay, wo.z).normalize_or(V3::c(0.0, 0.0, 1.0));
    let len2 = vh.x * vh.x + vh.y * vh.y;
    let inv = len2.sqrt().recip();
    let t1 = V3::select(len2.gt(T::zero()), V3::new(-vh.y * inv, vh.x * inv, T::zero()), V3::c(1.0, 0.0, 0.0));
    let t2 = vh.cross(t1);
    let r = u[0].sqrt();
    let (sp, cp) = (u[1] * T::c(2.0 * PI)).sin_cos();
    let p1 = r * cp;
    let s = T::c(0.5) * (T::one() + vh.z);
    let p2 = (T::one() - s) * (T::one() - p1 * p1).safe_sqrt() + s * (r * sp);
    let nz = (T::one() - p1 * p1 - p2 * p2).safe_sqrt();
    let nh = t1 * p1 + t2 * p2 + vh * nz;
    V3::new(nh.x * ax, nh.y * ay, nh.z.max(T::c(1e-9))).normalize()
}

/// Visible-normal sampling of Beckmann (Heitz & d'Eon 2014, "Importance sampling
/// microfacet-based BSDFs using the distribution of visible normals"). In the stretched,
/// unit-roughness configuration with wo at polar angle theta in the xz-plane, the visible slope
/// density is proportional to (cot theta - x) exp(-x^2 - y^2) for x < cot theta: y is Gaussian and
/// x is drawn by inverting its CDF (`sample_beckmann_slope_x`). The slopes are then rotated to
/// wo's azimuth and unstretched.
#[inline(always)]
fn sample_beckmann_visible<P: Scalar, T: Real>(wo: V3<T>, ax: P, ay: P, u: [T; 2]) -> V3<T> {
    let (ax, ay) = (T::lift(ax), T::lift(ay));
    let v = V3::new(wo.x * ax, wo.y * ay, wo.z).normalize_or(V3::c(0.0, 0.0, 1.0));
    let sin_t = (T::one() - v.z * v.z).safe_sqrt();
    let normal = sin_t.lt(T::c(1e-7));
    // Normal incidence: the visible slopes are the slopes, a 2D Gaussian (computed only where
    // some lane needs it: a logarithm and a sine and cosine).
    let (gx, gy) = if normal.any() {
        let r = (-(T::one() - u[0]).ln()).safe_sqrt();
        let (sp0, cp0) = (u[1] * T::c(2.0 * PI)).sin_cos();
        (r * cp0, r * sp0)
    } else {
        (T::zero(), T::zero())
    };
    // Elsewhere: x from the CDF, y Gaussian, rotated to wo's azimuth.
    let inv_sin = sin_t.recip();
    let cot = v.z * inv_sin;
    let x = sample_beckmann_slope_x(cot, u[0]);
    let lim = T::one() - T::c(T::EPSILON);
    let y = (u[1].mul_add(T::c(2.0), -T::one())).clamp(-lim, lim).erfinv();
    let (cp, sp) = (v.x * inv_sin, v.y * inv_sin);
    let sx = T::select(normal, gx, cp * x - sp * y) * ax;
    let sy = T::select(normal, gy, sp * x + cp * y) * ay;
    let m = V3::new(-sx, -sy, T::one()).normalize_or(V3::c(0.0, 0.0, 1.0));
    V3::select(m.is_finite(), m, V3::c(0.0, 0.0, 1.0))
}

/// The slope x of `sample_beckmann_visible` with CDF proportional to
///   F(x) = cot sqrt(pi)/2 erfc(-x) + exp(-x^2)/2,   x < cot = cot theta,
/// inverted in the variable y = erf(x) as Jakob 2014 does ("An improved visible normal
/// sampling routine for the Beckmann distribution"), where F is nearly linear:
///   H(y) = 2 F / sqrt(pi) = cot (1 + y) + exp(-erfinv(y)^2) / sqrt(pi),
///   H'(y) = cot - erfinv(y),   H''(y) = -sqrt(pi)/2 exp(erfinv(y)^2).
/// H(y) = u H(erf cot) is solved from Jakob's start y0 = y_max - (1 + y_max) erf(sqrt(-ln u)),
/// y_max = erf(cot), by Halley steps (Newton's with the curvature: cubic convergence; H'' costs
/// nothing, exp(-x^2) is already at hand) kept inside the bracket [-1, y_max] (a bisection where
/// a step would leave it).
#[inline(always)]
fn sample_beckmann_slope_x<T: Real>(cot: T, u: T) -> T {
    const INV_SQRT_PI: f64 = 0.5 * std::f64::consts::FRAC_2_SQRT_PI;
    let lim = T::one() - T::c(T::EPSILON);
    let erf_cot = cot.erf();
    let y_max = erf_cot.min(lim);
    // exp(-cot^2) as erf computes it, so that the two share one exponential.
    let target = u * cot.mul_add(T::one() + erf_cot, cot.gauss_erfc().0 * T::c(INV_SQRT_PI));
    let mut lo = -lim;
    let mut hi = y_max;
    let mut y = (y_max - (T::one() + y_max) * (-u.ln()).safe_sqrt().erf()).clamp(lo, hi);
    // f64 converges to 1e-13. In f32 two steps: in exact arithmetic they leave at most 6.1e-6 of
    // the CDF (relative) over cot in [0, 1000] and u in [1e-7, 1 - 1e-7], worst near u = 1 with
    // cot 2 to 3, where Jakob's start is farthest (Newton steps from the same start leave 1.9e-4
    // after two, 3.0e-6 after three); `beckmann_slope_inversion_in_lanes` checks 1e-5 in lanes
    // (6.5e-6 at AVX2 and SSE2).
    let tol = T::c((T::EPSILON * 4.0).max(1e-13));
    let max_iter = if T::EPSILON < 1e-10 { 64 } else { 2 };
    let mut done = T::Mask::splat(false);
    for _ in 0..max_iter {
        let x = y.erfinv();
        let e = (-x * x).exp();
        let g = cot.mul_add(T::one() + y, e * T::c(INV_SQRT_PI)) - target;
        let over = g.gt(T::zero());
        hi = T::select(over, y, hi);
        lo = T::select(over, lo, y);
        // Halley: y - 2 g H' / (2 H'^2 - g H''), multiplied through by exp(-x^2) / 2 so that one
        // division remains.
        let d1 = cot - x;
        let halley = y - g * d1 * e / (d1 * d1).mul_add(e, g * T::c(0.25 / INV_SQRT_PI));
        // Closed: a converged step lands on the end of the bracket that y itself became.
        let inside = halley.ge(lo) & halley.le(hi);
        let next = T::select(inside, halley, T::c(0.5) * (lo + hi));
        let conv = (next - y).abs().le(tol) | (hi - lo).le(tol);
        y = T::select(done, y, next);
        done = done | conv;
        if done.all() {
            break;
        }
    }
    y.erfinv()
}

// ---------------------------------------------------------------------------------------------
// Description

/// A microfacet distribution.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum DistributionDesc {
    Blinn(BlinnDesc),
    AshikhminShirley(AshikhminShirleyDesc),
    Beckmann(AlphaDesc),
    Ggx(AlphaDesc),
}

tagged_enum_deserialize!(DistributionDesc, "a distribution", {
    "blinn" => Blinn(BlinnDesc),
    "ashikhmin-shirley" => AshikhminShirley(AshikhminShirleyDesc),
    "beckmann" => Beckmann(AlphaDesc),
    "ggx" => Ggx(AlphaDesc),
});

/// `{"type":"blinn","exponent":e}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlinnDesc {
    pub exponent: f64,
}

/// `{"type":"ashikhmin-shirley","exponent_x":ex,"exponent_y":ey}`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AshikhminShirleyDesc {
    pub exponent_x: f64,
    pub exponent_y: f64,
}

/// Roughness: `alpha` (isotropic) or `alpha_x` and `alpha_y`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlphaDesc {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_x: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_y: Option<f64>,
}

impl AlphaDesc {
    pub fn isotropic(a: f64) -> AlphaDesc {
        AlphaDesc { alpha: Some(a), ..Default::default() }
    }
    pub fn anisotropic(ax: f64, ay: f64) -> AlphaDesc {
        AlphaDesc { alpha: None, alpha_x: Some(ax), alpha_y: Some(ay) }
    }
}

/// The fields of the distributions.
pub const EXPONENT: Param = exponent("exponent", "Blinn's cos^e exponent");
pub const EXPONENT_X: Param = exponent("exponent_x", "Ashikhmin-Shirley exponent along the tangent");
pub const EXPONENT_Y: Param = exponent("exponent_y", "Ashikhmin-Shirley exponent along the bitangent");
pub const ALPHA: Param = alpha("alpha", "isotropic roughness (or alpha_x and alpha_y)");
pub const ALPHA_X: Param = alpha("alpha_x", "roughness along the tangent");
pub const ALPHA_Y: Param = alpha("alpha_y", "roughness along the bitangent");

/// The numeric fields of each distribution type (`catalog::field`).
pub const DISTRIBUTION_FIELDS: &[(&str, &[Param])] = &[
    ("blinn", &[EXPONENT]),
    ("ashikhmin-shirley", &[EXPONENT_X, EXPONENT_Y]),
    ("beckmann", &[ALPHA, ALPHA_X, ALPHA_Y]),
    ("ggx", &[ALPHA, ALPHA_X, ALPHA_Y]),
];

/// The `distribution` field of the microfacet models.
pub const DISTRIBUTION: Param = Param {
    name: "distribution",
    kind: Kind::Object { types: &["blinn", "ashikhmin-shirley", "beckmann", "ggx"] },
    doc: "blinn {exponent} | ashikhmin-shirley {exponent_x, exponent_y} | beckmann/ggx {alpha | alpha_x, alpha_y in [0.0001, 10]}",
};

/// Resolve `alpha` or (`alpha_x`, `alpha_y`) into an anisotropic pair (`alpha` seeds both).
pub fn alpha_pair<P: Scalar>(
    path: &str,
    a: Option<f64>,
    ax: Option<f64>,
    ay: Option<f64>,
    seeds: &Seeds,
) -> Result<(P, P), DescError> {
    match (a, ax, ay) {
        (Some(a), None, None) => {
            let p = join(path, "alpha");
            let a = seeds.num(&p, ALPHA.check(&p, a)?);
            Ok((a, a))
        }
        (None, Some(x), Some(y)) => {
            let (px, py) = (join(path, "alpha_x"), join(path, "alpha_y"));
            Ok((seeds.num(&px, ALPHA_X.check(&px, x)?), seeds.num(&py, ALPHA_Y.check(&py, y)?)))
        }
        (Some(_), _, _) => Err(err(path, "give either `alpha` or both `alpha_x` and `alpha_y`, not both forms")),
        (None, Some(_), None) => {
            Err(err(path, "missing field `alpha_y` (anisotropic roughness needs both `alpha_x` and `alpha_y`)"))
        }
        (None, None, Some(_)) => {
            Err(err(path, "missing field `alpha_x` (anisotropic roughness needs both `alpha_x` and `alpha_y`)"))
        }
        (None, None, None) => Err(err(path, "missing field `alpha` (or `alpha_x` and `alpha_y`)")),
    }
}

impl DistributionDesc {
    /// The distribution, the fields `seeds` names as variables of `P`.
    pub fn build<P: Scalar>(&self, path: &str, seeds: &Seeds) -> Result<MicrofacetDistribution<P>, DescError> {
        Ok(match *self {
            DistributionDesc::Blinn(BlinnDesc { exponent: e }) => {
                let p = join(path, "exponent");
                MicrofacetDistribution::Blinn { exponent: seeds.num(&p, EXPONENT.check(&p, e)?) }
            }
            DistributionDesc::AshikhminShirley(AshikhminShirleyDesc { exponent_x, exponent_y }) => {
                let (px, py) = (join(path, "exponent_x"), join(path, "exponent_y"));
                MicrofacetDistribution::AshikhminShirley {
                    exponent_x: seeds.num(&px, EXPONENT_X.check(&px, exponent_x)?),
                    exponent_y: seeds.num(&py, EXPONENT_Y.check(&py, exponent_y)?),
                }
            }
            DistributionDesc::Beckmann(AlphaDesc { alpha, alpha_x, alpha_y }) => {
                let (ax, ay) = alpha_pair(path, alpha, alpha_x, alpha_y, seeds)?;
                MicrofacetDistribution::Beckmann { alpha_x: ax, alpha_y: ay }
            }
            DistributionDesc::Ggx(AlphaDesc { alpha, alpha_x, alpha_y }) => {
                let (ax, ay) = alpha_pair(path, alpha, alpha_x, alpha_y, seeds)?;
                MicrofacetDistribution::Ggx { alpha_x: ax, alpha_y: ay }
            }
        })
    }
}

/// `sample_wh` of an f64 direction (for tests and tools).
pub fn sample_wh_f64(d: &MicrofacetDistribution, wo: Vec3, u: Vec2) -> Vec3 {
    d.sample_wh::<f64>(wo.into(), [u.x, u.y]).into()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::spherical_direction;
    use crate::math::{erf, erfc, safe_sqrt};
    use crate::sampling::Sampler;

    fn all() -> Vec<MicrofacetDistribution> {
        vec![
            Blinn { exponent: 0.0 },
            Blinn { exponent: 20.0 },
            Blinn { exponent: 1000.0 },
            AshikhminShirley { exponent_x: 10.0, exponent_y: 100.0 },
            Beckmann { alpha_x: 0.3, alpha_y: 0.3 },
            Beckmann { alpha_x: 0.1, alpha_y: 0.5 },
            Ggx { alpha_x: 0.2, alpha_y: 0.2 },
            Ggx { alpha_x: 0.05, alpha_y: 0.6 },
            Ggx { alpha_x: 1.0, alpha_y: 1.0 },
        ]
    }

    /// ∫ f(theta, phi) over the hemisphere with the midpoint rule in (cos theta, phi), refined
    /// near the pole so that sharp lobes are resolved.
    fn integrate_hemisphere(f: impl Fn(Vec3) -> f64) -> f64 {
        let (nt, np) = (3000, 720);
        let mut sum = 0.0;
        for i in 0..nt {
            // t in (0,1) mapped so that cos theta = 1 - t^3 concentrates samples at the pole.
            let t0 = i as f64 / nt as f64;
            let t1 = (i + 1) as f64 / nt as f64;
            let tm = 0.5 * (t0 + t1);
            let cos_t = 1.0 - tm * tm * tm;
            let dcos = (t1 * t1 * t1) - (t0 * t0 * t0);
            let sin_t = safe_sqrt(1.0 - cos_t * cos_t);
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
                let w = Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t);
                sum += f(w) * dcos * (2.0 * PI / np as f64);
            }
        }
        sum
    }

    #[test]
    fn projected_area_is_normalised() {
        for d in all() {
            let v = integrate_hemisphere(|w| d.d_f64(w) * w.z);
            let tol = if matches!(d, AshikhminShirley { .. }) { 0.05 } else { 2e-3 };
            assert!((v - 1.0).abs() < tol, "{d:?}: {v}");
        }
    }

    #[test]
    fn wh_pdfs_integrate_to_one() {
        for d in all() {
            for theta in [0.0, 0.7, 1.4] {
                let wo = spherical_direction(theta, 0.3);
                let v = integrate_hemisphere(|w| d.pdf_wh::<f64>(wo.into(), w.into()));
                assert!((v - 1.0).abs() < 2e-3, "{d:?} theta {theta}: {v}");
            }
        }
    }

    /// The reflection density's short form equals pdf_wh(wh) / (4 wo.wh) at the normalised half
    /// vector, and is 0 for wo below the surface or wi = -wo.
    #[test]
    fn reflected_density_is_the_half_vector_density_over_four_cos() {
        let mut s = Sampler::new(3, 11);
        for d in all() {
            for _ in 0..2000 {
                let wo = spherical_direction(1.55 * s.next_1d(), 2.0 * PI * s.next_1d());
                let wi = spherical_direction(3.1 * s.next_1d(), 2.0 * PI * s.next_1d());
                let wh = (wo + wi).normalize();
                let oh = wo.dot(wh);
                let want = if oh > 0.0 { d.pdf_wh::<f64>(wo.into(), wh.into()) / (4.0 * oh) } else { 0.0 };
                let got = d.pdf_reflected::<f64>(wo.into(), wi.into());
                assert!((got - want).abs() <= 1e-12 * want.abs() + 1e-300, "{d:?} {wo:?} {wi:?}: {got} vs {want}");
                let below = Vec3::new(wo.x, wo.y, -wo.z);
                assert_eq!(d.pdf_reflected::<f64>(below.into(), wi.into()), 0.0);
                assert_eq!(d.pdf_reflected::<f64>(wo.into(), (-wo).into()), 0.0);
            }
        }
    }

    #[test]
    fn smith_g1_is_normalisation_of_visible_normals() {
        // ∫ G1(wo) max(0, wo.wh) D(wh) dwh = cos(theta_o): the visible projected area (Heitz 2014).
        for d in all().into_iter().filter(|d| d.has_smith()) {
            for theta in [0.2, 1.0, 1.5] {
                let wo = spherical_direction(theta, 1.1);
                let v = integrate_hemisphere(|w| d.g1::<f64>(wo.into()) * wo.dot(w).max(0.0) * d.d_f64(w));
                assert!((v - wo.z).abs() < 3e-3 * wo.z.max(0.1), "{d:?} theta {theta}: {v} vs {}", wo.z);
            }
        }
    }

    #[test]
    fn beckmann_lambda_closed_form() {
        // Lambda at a = 1: (erf(1) - 1)/2 + exp(-1)/(2 sqrt(pi)).
        let d = Beckmann { alpha_x: 0.5, alpha_y: 0.5 };
        let tan_t: f64 = 2.0; // a = 1/(0.5*2) = 1
        let w = Vec3::new(tan_t, 0.0, 1.0).normalize();
        let expect = 0.5 * (erf(1.0) - 1.0) + (-1.0f64).exp() / (2.0 * PI.sqrt());
        assert!((d.lambda::<f64>(w.into()) - expect).abs() < 1e-14);
        assert_eq!(d.lambda::<f64>(Vec3::Z.into()), 0.0);
        assert!(d.g1::<f64>(Vec3::X.into()) == 0.0);
    }

    #[test]
    fn samples_are_unit_and_upper() {
        let mut s = Sampler::new(11, 0);
        for d in all() {
            for theta in [0.0, 0.5, 1.2, crate::math::FRAC_PI_2, 2.5] {
                let wo = spherical_direction(theta, 0.4);
                for _ in 0..2000 {
                    let wh = sample_wh_f64(&d, wo, s.next_2d());
                    assert!(wh.is_finite() && (wh.length() - 1.0).abs() < 1e-9 && wh.z > 0.0, "{d:?} {wh}");
                }
            }
        }
    }

    /// The f32 inversion at every SIMD level this CPU has, against the f64 CDF.
    #[test]
    fn beckmann_slope_inversion_in_lanes() {
        use crate::lanes::{Kernel, Level, dispatch};
        struct Invert<'a>(&'a [f32], &'a [f32]);
        impl Kernel for Invert<'_> {
            type Output = Vec<f64>;
            fn run<T: Real>(self) -> Vec<f64> {
                let mut out = Vec::new();
                for k in (0..self.0.len()).step_by(T::LANES) {
                    let x = sample_beckmann_slope_x(T::load(&self.0[k..]), T::load(&self.1[k..]));
                    out.extend((0..T::LANES).map(|i| x.lane(i)));
                }
                out
            }
        }
        let sqrt_pi_2 = 0.5 * PI.sqrt();
        let (mut cots, mut us) = (Vec::new(), Vec::new());
        // The grid, and the corner where Jakob's start is farthest (u near 1, cot 2 to 3): 2,640
        // values, padded with the first ones to whole groups of the widest level's lanes.
        for cot in [0.0f32, 0.01, 0.1, 0.5, 1.0, 2.0, 2.5, 3.0, 5.0, 30.0] {
            for i in 0..256 {
                cots.push(cot);
                us.push((i as f32 + 0.5) / 256.0);
            }
            for u in [0.99f32, 0.995, 0.999, 0.9995, 0.9998, 0.9999, 0.99995, 0.99999] {
                cots.push(cot);
                us.push(u);
            }
        }
        let pad = cots.len().next_multiple_of(crate::lanes::MAX_LANES) - cots.len();
        cots.extend_from_within(..pad);
        us.extend_from_within(..pad);
        let levels: Vec<Level> = Level::ALL.iter().copied().filter(|l| l.available() && *l != Level::Scalar).collect();
        for level in levels {
            let xs = dispatch(level, Invert(&cots, &us));
            let mut worst = 0.0f64;
            for ((&cot, &u), x) in cots.iter().zip(&us).zip(xs) {
                let cot = cot as f64;
                let cdf = |x: f64| cot * sqrt_pi_2 * erfc(-x) + 0.5 * (-x * x).exp();
                let err = (cdf(x) / cdf(cot) - u as f64).abs();
                assert!(err < 1e-5, "{level}: cot {cot} u {u} x {x}: CDF off by {err}");
                worst = worst.max(err);
            }
            eprintln!("Beckmann slope inversion at {level}: largest CDF error {worst:.2e}");
        }
    }

    /// Beckmann's 2 A(w) = 2 |cos| (1 + Lambda) in f32 lanes (`beckmann_phi`'s fit) against the
    /// exact f64 form, over directions from normal to grazing and roughnesses 0.01 to 3.
    #[test]
    fn beckmann_masking_in_lanes_matches_f64() {
        use crate::lanes::{Kernel, Level, dispatch};
        struct TwiceA<'a>(&'a MicrofacetDistribution, &'a [[f32; 3]]);
        impl Kernel for TwiceA<'_> {
            type Output = Vec<f64>;
            fn run<T: Real>(self) -> Vec<f64> {
                let mut out = Vec::new();
                for k in (0..self.1.len()).step_by(T::LANES) {
                    let col = |j: usize| T::load(&self.1[k..k + T::LANES].iter().map(|w| w[j]).collect::<Vec<_>>());
                    let a = self.0.twice_cos_one_plus_lambda(V3::new(col(0), col(1), col(2)));
                    out.extend((0..T::LANES).map(|i| a.lane(i)));
                }
                out
            }
        }
        // 64 polar angles (cos from 1 down to 1e-6) by 16 azimuths.
        let mut dirs = Vec::new();
        for i in 0..64 {
            let cos = if i == 63 { 1e-6 } else { 1.0 - i as f64 / 63.0 };
            let sin = (1.0 - cos * cos).sqrt();
            for j in 0..16 {
                let p = j as f64 * 0.4;
                dirs.push([(sin * p.cos()) as f32, (sin * p.sin()) as f32, cos as f32]);
            }
        }
        let levels: Vec<Level> = Level::ALL.iter().copied().filter(|l| l.available() && *l != Level::Scalar).collect();
        assert!(!levels.is_empty(), "no SIMD level on this CPU: nothing vectorised was tested");
        for (ax, ay) in [(0.01, 0.01), (0.1, 0.1), (0.3, 0.3), (1.0, 1.0), (3.0, 3.0), (0.05, 0.6)] {
            let d = Beckmann { alpha_x: ax, alpha_y: ay };
            for &level in &levels {
                let got = dispatch(level, TwiceA(&d, &dirs));
                let mut worst = 0.0f64;
                for (w, g) in dirs.iter().zip(got) {
                    let want = d.twice_cos_one_plus_lambda(V3::new(w[0] as f64, w[1] as f64, w[2] as f64));
                    let err = (g - want).abs() / want;
                    assert!(err < 1e-6, "{level} alpha ({ax}, {ay}) w {w:?}: 2A {g} against {want}");
                    worst = worst.max(err);
                }
                eprintln!("Beckmann 2A at {level}, alpha ({ax}, {ay}): largest relative error {worst:.2e}");
            }
        }
    }

    #[test]
    fn beckmann_slope_inversion_hits_target() {
        let sqrt_pi_2 = 0.5 * PI.sqrt();
        for cot in [0.0, 0.01, 0.5, 2.0, 30.0] {
            let cdf = |x: f64| cot * sqrt_pi_2 * erfc(-x) + 0.5 * (-x * x).exp();
            for i in 1..100 {
                let u = i as f64 / 100.0;
                let x = sample_beckmann_slope_x::<f64>(cot, u);
                assert!((cdf(x) / cdf(cot) - u).abs() < 1e-9, "cot {cot} u {u} x {x}");
            }
        }
    }
}

//! Fresnel reflectance: exact dielectric and conductor equations, Schlick's approximation, and
//! tables of indices of refraction and of metals' optical constants.

mod desc;
pub use desc::{
    ConductorDesc, DielectricFresnelDesc, FRESNEL, FRESNEL_FIELDS, FresnelDesc, NoFresnelDesc, SchlickDesc,
};

use crate::lanes::{C3, Real, Scalar};
use crate::math::sqr;
use crate::spectrum::Rgb;

/// The cosines of a dielectric crossing: |cos_i|, the relative index eta_t / eta_i on the side
/// `cos_i` arrives from, cos_t by Snell's law, and the total-internal-reflection lanes.
#[inline(always)]
fn dielectric_cosines<P: Scalar, T: Real>(cos_i: T, eta: P) -> (T, T, T, T::Mask) {
    let cos_i = cos_i.clamp(-T::one(), T::one());
    let inside = cos_i.lt(T::zero());
    let inv_eta2 = T::select(inside, T::lift(eta * eta), T::lift((eta * eta).recip()));
    let eta = T::select(inside, T::lift(eta.recip()), T::lift(eta));
    let cos_i = cos_i.abs();
    // 1 / eta^2 from the parameter: a multiplication where a division was.
    let sin2_t = (T::one() - cos_i * cos_i) * inv_eta2;
    let tir = sin2_t.ge(T::one());
    let cos_t = (T::one() - sin2_t).safe_sqrt();
    (cos_i, eta, cos_t, tir)
}

/// Unpolarised Fresnel reflectance of a dielectric interface (Born & Wolf, "Principles of
/// Optics", 1.5.2): the mean of the squared s and p amplitude coefficients.
///
/// `cos_i` is the cosine of the incident direction with the normal, positive on the outside;
/// `eta` = eta_inside / eta_outside. A negative `cos_i` means the light arrives from inside, and
/// the relative index is inverted. Total internal reflection gives 1.
#[inline(always)]
pub fn fr_dielectric<P: Scalar, T: Real>(cos_i: T, eta: P) -> T {
    fresnel_dielectric(cos_i, eta).0
}

/// Unpolarised Fresnel transmittance of a dielectric interface, 1 - `fr_dielectric`, written as
/// (t_s + t_p) / 2 with 1 - r^2 = 4 x y / (x + y)^2 for r = (x - y) / (x + y), so that no
/// difference of nearly equal numbers is formed: accurate where F is close to 1 (grazing angles,
/// the edge of total internal reflection), which 1 - F in f32 is not. Same arguments as
/// `fr_dielectric`; total internal reflection gives 0.
#[inline(always)]
pub fn ft_dielectric<P: Scalar, T: Real>(cos_i: T, eta: P) -> T {
    fresnel_dielectric(cos_i, eta).1
}

/// (`fr_dielectric`, `ft_dielectric`) from one set of cosines, for a model that needs both.
#[inline(always)]
pub fn fresnel_dielectric<P: Scalar, T: Real>(cos_i: T, eta: P) -> (T, T) {
    let (cos_i, eta, cos_t, tir) = dielectric_cosines(cos_i, eta);
    let (parl, perp) = (eta * cos_i + cos_t, cos_i + eta * cos_t);
    // Two divisions, shared by r and t, where four were.
    let (inv_parl, inv_perp) = (parl.recip(), perp.recip());
    let r_parl = (eta * cos_i - cos_t) * inv_parl;
    let r_perp = (cos_i - eta * cos_t) * inv_perp;
    let r = (r_parl * r_parl + r_perp * r_perp) * T::c(0.5);
    let four_xy = T::c(4.0) * eta * cos_i * cos_t;
    let t = four_xy * (inv_parl * inv_parl + inv_perp * inv_perp) * T::c(0.5);
    (T::select(tir | r.is_nan(), T::one(), r), T::select(tir | t.is_nan(), T::zero(), t))
}

/// A complex number, just enough for the conductor Fresnel equations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Complex {
    pub re: f64,
    pub im: f64,
}

impl Complex {
    pub const fn new(re: f64, im: f64) -> Complex {
        Complex { re, im }
    }
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Complex) -> Complex {
        Complex::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
    fn scale(self, s: f64) -> Complex {
        Complex::new(self.re * s, self.im * s)
    }
    fn norm2(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    fn div(self, o: Complex) -> Complex {
        let d = o.norm2();
        Complex::new((self.re * o.re + self.im * o.im) / d, (self.im * o.re - self.re * o.im) / d)
    }
    /// Principal square root (non-negative real part).
    fn sqrt(self) -> Complex {
        let n = self.norm2().sqrt();
        if n == 0.0 {
            return Complex::new(0.0, 0.0);
        }
        let t1 = (0.5 * (n + self.re.abs())).sqrt();
        let t2 = 0.5 * self.im / t1;
        if self.re >= 0.0 { Complex::new(t1, t2) } else { Complex::new(t2.abs(), t1.copysign(self.im)) }
    }
}

/// Unpolarised Fresnel reflectance of an interface from a dielectric (index 1) into a medium with
/// complex index `eta + i k` (Born & Wolf 13.2): the same equations as for dielectrics, with a
/// complex refracted cosine. `cos_i` in [0, 1].
pub fn fr_complex(cos_i: f64, eta: f64, k: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let n = Complex::new(eta, k);
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = Complex::new(sin2_i, 0.0).div(n.mul(n));
    let cos_t = Complex::new(1.0, 0.0).sub(sin2_t).sqrt();
    let ci = Complex::new(cos_i, 0.0);
    let r_parl = n.scale(cos_i).sub(cos_t).div(n.scale(cos_i).add(cos_t));
    let r_perp = ci.sub(n.mul(cos_t)).div(ci.add(n.mul(cos_t)));
    let r = 0.5 * (r_parl.norm2() + r_perp.norm2());
    if r.is_finite() { r } else { 1.0 }
}

/// Conductor reflectance per RGB channel.
#[inline(always)]
pub fn fr_conductor<P: Scalar, T: Real>(cos_i: T, eta: Rgb<P>, k: Rgb<P>) -> C3<T> {
    C3([
        fr_conductor_real(cos_i, eta[0], k[0]),
        fr_conductor_real(cos_i, eta[1], k[1]),
        fr_conductor_real(cos_i, eta[2], k[2]),
    ])
}

/// The same reflectance as `fr_complex`, in real arithmetic (two square roots and one division
/// instead of complex ones): with p = a^2 + b^2 = |(eta + i k)^2 - sin^2|, a = Re sqrt of it,
/// Rs = (p + cos^2 - 2 a cos) / (p + cos^2 + 2 a cos) and
/// Rp = Rs (cos^2 p - 2 a cos sin^2 + sin^4) / (cos^2 p + 2 a cos sin^2 + sin^4)
/// (Born & Wolf 13.2; in this form, pbrt-v3 section 8.2.1), so that
/// F = (Rs + Rp)/2 = (p + cos^2 - 2 a cos)(cos^2 p + sin^4) / ((p + cos^2 + 2 a cos)(cos^2 p + sin^4 + 2 a cos sin^2)).
/// `cos_i` in [0, 1].
#[inline(always)]
pub fn fr_conductor_real<P: Scalar, T: Real>(cos_i: T, eta: P, k: P) -> T {
    let c = cos_i.clamp(T::zero(), T::one());
    fr_conductor_cos2(c * c, eta, k)
}

/// `fr_conductor_real` from the squared cosine, in [0, 1].
#[inline(always)]
pub fn fr_conductor_cos2<P: Scalar, T: Real>(cos2: T, eta: P, k: P) -> T {
    let sin2 = T::one() - cos2;
    let t0 = T::lift(eta * eta - k * k) - sin2;
    let p = t0.mul_add(t0, T::lift(P::c(4.0) * eta * eta * k * k)).sqrt();
    // 2 a cos = 2 sqrt((p + t0) / 2 cos^2) = sqrt((p + t0) 2 cos^2): the same number, since
    // scaling by a power of two commutes with rounding.
    let ac2 = ((p + t0) * (cos2 * T::c(2.0))).safe_sqrt();
    let t1 = p + cos2;
    let t3 = cos2.mul_add(p, sin2 * sin2);
    let r = (t1 - ac2) * t3 / ((t1 + ac2) * ac2.mul_add(sin2, t3));
    T::select(r.is_finite(), r, T::one())
}

/// Schlick's approximation (Schlick 1994): R0 + (1 - R0)(1 - cos)^5.
#[inline(always)]
pub fn fr_schlick<P: Scalar, T: Real>(cos_i: T, r0: Rgb<P>) -> C3<T> {
    let m = (T::one() - cos_i.abs().clamp(T::zero(), T::one())).powi(5);
    // Written out rather than mapped over the channels: the closure of a map was compiled outside
    // the kernel's target features, every fused multiply-add a call (written out, Fresnel
    // blend's f is 2.4 times faster at AVX2).
    let [a, b, c] = r0.0;
    C3([
        m.mul_add(T::lift(P::one() - a), T::lift(a)),
        m.mul_add(T::lift(P::one() - b), T::lift(b)),
        m.mul_add(T::lift(P::one() - c), T::lift(c)),
    ])
}

/// Normal-incidence reflectance of a dielectric: ((eta - 1) / (eta + 1))^2.
pub fn r0_from_eta(eta: f64) -> f64 {
    sqr((eta - 1.0) / (eta + 1.0))
}

/// The index of refraction of a non-absorbing interface (k = 0) whose normal-incidence
/// reflectance is `r`: eta = (1 + sqrt r) / (1 - sqrt r). `r` is clamped to [0, 0.999].
pub fn approx_eta(r: Rgb) -> Rgb {
    r.map(|r| {
        let s = r.clamp(0.0, 0.999).sqrt();
        (1.0 + s) / (1.0 - s)
    })
}

/// The absorption coefficient of an interface with eta = 1 whose normal-incidence reflectance is
/// `r`: k = 2 sqrt(r / (1 - r)). `r` is clamped to [0, 0.999].
pub fn approx_k(r: Rgb) -> Rgb {
    r.map(|r| {
        let r = r.clamp(0.0, 0.999);
        2.0 * (r / (1.0 - r)).sqrt()
    })
}

/// The Fresnel term of a reflecting interface, of parameters `P`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fresnel<P = f64> {
    /// Always 1: a perfect mirror.
    None,
    /// Exact dielectric, eta = inside / outside.
    Dielectric { eta: P },
    /// Exact conductor with complex index eta + i k per channel.
    Conductor { eta: Rgb<P>, k: Rgb<P> },
    /// Schlick's approximation with normal-incidence reflectance r0.
    Schlick { r0: Rgb<P> },
}

impl<P: Scalar> Fresnel<P> {
    /// Reflectance for light arriving at cosine `cos_i` to the (micro)normal.
    #[inline(always)]
    pub fn eval<T: Real>(&self, cos_i: T) -> C3<T> {
        match *self {
            Fresnel::None => C3::splat(T::one()),
            Fresnel::Dielectric { eta } => C3::splat(fr_dielectric(cos_i, eta)),
            Fresnel::Conductor { eta, k } => fr_conductor(cos_i.abs(), eta, k),
            Fresnel::Schlick { r0 } => fr_schlick(cos_i, r0),
        }
    }

    /// Reflectance at a non-negative cosine given by its square (conductors need only the
    /// square).
    #[inline(always)]
    pub fn eval_cos2<T: Real>(&self, cos2: T) -> C3<T> {
        match *self {
            Fresnel::Conductor { eta, k } => C3([
                fr_conductor_cos2(cos2, eta[0], k[0]),
                fr_conductor_cos2(cos2, eta[1], k[1]),
                fr_conductor_cos2(cos2, eta[2], k[2]),
            ]),
            Fresnel::None => C3::splat(T::one()),
            _ => self.eval(cos2.safe_sqrt()),
        }
    }

    /// `eval` in f64.
    pub fn eval_f64(&self, cos_i: f64) -> Rgb {
        self.eval(cos_i).into()
    }

    /// The values of the parameters, without derivatives.
    pub fn value(&self) -> Fresnel {
        match *self {
            Fresnel::None => Fresnel::None,
            Fresnel::Dielectric { eta } => Fresnel::Dielectric { eta: eta.value() },
            Fresnel::Conductor { eta, k } => Fresnel::Conductor { eta: eta.value(), k: k.value() },
            Fresnel::Schlick { r0 } => Fresnel::Schlick { r0: r0.value() },
        }
    }
}

/// A named index of refraction.
#[derive(Clone, Copy, Debug)]
pub struct IorPreset {
    pub name: &'static str,
    pub description: &'static str,
    pub eta: f64,
}

/// Indices of refraction of common dielectrics at visible wavelengths (the table of the
/// reflection chapter of Pharr & Humphreys, "Physically Based Rendering"; glass is given as
/// 1.5-1.6 there, 1.5 here).
pub const IOR_PRESETS: &[IorPreset] = &[
    IorPreset { name: "vacuum", description: "vacuum", eta: 1.0 },
    IorPreset { name: "air", description: "air at sea level", eta: 1.00029 },
    IorPreset { name: "ice", description: "ice", eta: 1.31 },
    IorPreset { name: "water", description: "water at 20 C", eta: 1.333 },
    IorPreset { name: "fused-quartz", description: "fused quartz", eta: 1.46 },
    IorPreset { name: "glass", description: "glass (1.5-1.6)", eta: 1.5 },
    IorPreset { name: "sapphire", description: "sapphire", eta: 1.77 },
    IorPreset { name: "diamond", description: "diamond", eta: 2.42 },
];

/// Look up a dielectric's index of refraction by name.
pub fn ior_preset(name: &str) -> Option<f64> {
    IOR_PRESETS.iter().find(|p| p.name.eq_ignore_ascii_case(name)).map(|p| p.eta)
}

/// A conductor's optical constants in RGB.
#[derive(Clone, Copy, Debug)]
pub struct ConductorPreset {
    pub name: &'static str,
    pub description: &'static str,
    pub eta: [f64; 3],
    pub k: [f64; 3],
}

/// Single-wavelength optical constants of four conductors, grey in RGB (the conductor table of
/// the reflection-models lectures that follow Pharr & Humphreys' chapter).
pub const SEED_CONDUCTORS: &[ConductorPreset] = &[
    ConductorPreset { name: "seed:gold", description: "gold, eta 0.370, k 2.820", eta: [0.370; 3], k: [2.820; 3] },
    ConductorPreset { name: "seed:silver", description: "silver, eta 0.177, k 3.638", eta: [0.177; 3], k: [3.638; 3] },
    ConductorPreset { name: "seed:copper", description: "copper, eta 0.617, k 2.63", eta: [0.617; 3], k: [2.63; 3] },
    ConductorPreset { name: "seed:steel", description: "steel, eta 2.485, k 3.433", eta: [2.485; 3], k: [3.433; 3] },
];

/// Look up a conductor by chemical symbol or name (RGB constants derived from measured spectra,
/// see `metals_rgb`), or one of the single-wavelength `seed:` presets ("steel" also names
/// `seed:steel`). Returns (eta, k).
pub fn conductor_preset(name: &str) -> Option<(Rgb, Rgb)> {
    let n = name.trim();
    if let Some(m) =
        metals_rgb::METALS.iter().find(|m| m.symbol.eq_ignore_ascii_case(n) || m.name.eq_ignore_ascii_case(n))
    {
        return Some((Rgb(m.eta), Rgb(m.k)));
    }
    let n = if n.eq_ignore_ascii_case("steel") { "seed:steel" } else { n };
    SEED_CONDUCTORS.iter().find(|p| p.name.eq_ignore_ascii_case(n)).map(|p| (Rgb(p.eta), Rgb(p.k)))
}

pub mod metals_rgb;

#[cfg(test)]
mod tests {
    #[test]
    fn real_and_complex_conductor_fresnel_agree() {
        for &(eta, k) in &[(0.2, 3.9), (1.5, 0.0), (0.08, 3.39), (1.4, 7.7), (3.0, 3.0), (1.0, 0.0), (0.5, 0.01)] {
            for i in 0..=200 {
                let c = i as f64 / 200.0;
                let (a, b) = (fr_complex(c, eta, k), fr_conductor_real(c, eta, k));
                assert!((a - b).abs() < 1e-12, "eta {eta} k {k} cos {c}: {a} vs {b}");
            }
        }
    }

    use super::*;

    #[test]
    fn dielectric_normal_incidence_closed_form() {
        for eta in [1.0, 1.00029, 1.33, 1.5, 2.42, 0.7] {
            let f = fr_dielectric(1.0, eta);
            assert!((f - r0_from_eta(eta)).abs() < 1e-15, "eta {eta}");
            // Same from inside.
            assert!((fr_dielectric(-1.0, 1.0 / eta) - r0_from_eta(eta)).abs() < 1e-15);
        }
    }

    #[test]
    fn transmittance_is_one_minus_reflectance() {
        for eta in [1.5, 1.33, 0.7, 2.4] {
            for i in -100..=100 {
                let c = i as f64 / 100.0;
                let (r, t) = (fr_dielectric(c, eta), ft_dielectric(c, eta));
                assert!((r + t - 1.0).abs() < 1e-12, "eta {eta} cos {c}: F {r} + T {t}");
                assert!((0.0..=1.0).contains(&t));
            }
        }
    }

    #[test]
    fn dielectric_total_internal_reflection_and_grazing() {
        // Critical angle for eta 1.5 from inside: sin = 1/1.5.
        let crit = (1.0f64 / 1.5).asin();
        assert_eq!(fr_dielectric(-(crit + 1e-6).cos(), 1.5), 1.0);
        assert!(fr_dielectric(-(crit - 1e-3).cos(), 1.5) < 1.0);
        assert!((fr_dielectric(0.0, 1.5) - 1.0).abs() < 1e-12);
        // Brewster angle: p-polarised reflectance vanishes, so R = R_s / 2.
        let tb = 1.5f64.atan();
        let (ci, ct) = (tb.cos(), (tb.sin() / 1.5).asin().cos());
        let rs = ((ci - 1.5 * ct) / (ci + 1.5 * ct)).powi(2);
        assert!((fr_dielectric(ci, 1.5) - 0.5 * rs).abs() < 1e-14);
    }

    #[test]
    fn conductor_reduces_to_dielectric_for_k_zero() {
        for i in 0..=20 {
            let c = i as f64 / 20.0;
            assert!((fr_complex(c, 1.5, 0.0) - fr_dielectric(c, 1.5)).abs() < 1e-13, "cos {c}");
        }
    }

    #[test]
    fn conductor_normal_incidence_closed_form() {
        for (eta, k) in [(0.37, 2.82), (0.177, 3.638), (2.485, 3.433), (1.0, 0.0)] {
            let expect = (sqr(eta - 1.0) + k * k) / (sqr(eta + 1.0) + k * k);
            assert!((fr_complex(1.0, eta, k) - expect).abs() < 1e-14);
            assert!((fr_complex(0.0, eta, k) - 1.0).abs() < 1e-12, "grazing is a mirror");
        }
    }

    #[test]
    fn approximations_reproduce_normal_incidence() {
        let r = Rgb::new(0.04, 0.5, 0.9);
        let eta = approx_eta(r);
        let k = approx_k(r);
        for c in 0..3 {
            assert!((fr_dielectric(1.0, eta[c]) - r[c]).abs() < 1e-12);
            assert!((fr_complex(1.0, 1.0, k[c]) - r[c]).abs() < 1e-12);
        }
    }

    #[test]
    fn schlick_ends() {
        let r0 = Rgb::splat(0.04);
        assert_eq!(Rgb::from(fr_schlick(1.0, r0)), r0);
        assert_eq!(Rgb::from(fr_schlick(0.0, r0)), Rgb::ONE);
    }

    #[test]
    fn presets_resolve() {
        assert_eq!(ior_preset("Water"), Some(1.333));
        assert!(conductor_preset("steel").is_some());
        assert!(conductor_preset("seed:gold").is_some());
        assert!(conductor_preset("unobtainium").is_none());
    }
}

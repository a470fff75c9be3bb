//! Single-precision elementary functions over f32 lanes, written once over [`Lanes`].
//!
//! Range reductions and minimax polynomials of Moshier's Cephes library (expf, logf, sinf,
//! cosf, atanf); erfc as exp(-x^2) times a polynomial for the scaled erfcx, fitted here
//! (`tools/fit_erfcx.py`) in the variable of Press et al.'s Chebyshev fit ("Numerical Recipes",
//! 2nd ed., 6.2); and Giles's single-precision erfinv ("Approximating the erfinv function", GPU
//! Computing Gems, 2011). Each is within a few ulp of the correctly rounded result on its range
//! (checked against f64 at every level in `tests.rs`).

use super::{Lanes, Real};

/// Horner's rule, highest coefficient first.
#[inline(always)]
fn horner<T: Real>(x: T, coeffs: &[f64]) -> T {
    let mut acc = T::c(coeffs[0]);
    for &c in &coeffs[1..] {
        acc = acc.mul_add(x, T::c(c));
    }
    acc
}

/// e^x: x = n ln 2 + r with |r| <= ln 2 / 2 (ln 2 in two parts), e^r by a degree-7 polynomial,
/// and 2^n applied in two halves so that results reach the largest finite float.
///
/// Results below the smallest normal float (x < ln 2^-126 = -87.3365) are flushed to 0, and the
/// lanes below it are computed at that bound: on x86 an operation that produces or reads a
/// subnormal takes a microcode assist of about a hundred cycles, and Beckmann's
/// exp(-tan^2/alpha^2) and its Smith term reach that range for most random pairs (the tails of
/// Blinn's, Ward's and Lafortune's lobes can too). An f32 subnormal carries fewer than 24
/// significant bits anyway.
#[inline(always)]
pub fn exp<T: Lanes>(x: T) -> T {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    const LN2_HI: f64 = 0.693_359_375;
    const LN2_LO: f64 = -2.121_944_4e-4;
    // ln of the largest finite f32; a float just above ln of the smallest normal one
    // (-87.336544...), so that e^LO with the polynomial's rounding stays normal.
    const HI: f64 = 88.722_839;
    const LO: f64 = -87.336_5;
    let xc = x.clamp(T::c(LO), T::c(HI));
    let n = (xc * T::c(LOG2E)).round();
    let r = n.mul_add(T::c(-LN2_LO), n.mul_add(T::c(-LN2_HI), xc));
    let p = horner(r, &[1.987_569_2e-4, 1.398_2e-3, 8.333_452e-3, 4.166_579_6e-2, 1.666_666_5e-1, 5.000_000_1e-1]);
    let er = p.mul_add(r * r, r) + T::one();
    let h = (n * T::c(0.5)).floor();
    let v = er * T::exp2i(h) * T::exp2i(n - h);
    let v = T::select(x.gt(T::c(HI)), T::c(f64::INFINITY), v);
    let v = T::select(x.lt(T::c(LO)), T::zero(), v);
    T::select(x.is_nan(), x, v)
}

/// ln x: x = m 2^e with m in [sqrt(1/2), sqrt(2)), ln(1 + f) by Cephes' polynomial in f = m - 1.
#[inline(always)]
pub fn ln<T: Lanes>(x: T) -> T {
    let v = ln_positive(x);
    let v = T::select(x.eq(T::zero()), T::c(f64::NEG_INFINITY), v);
    let v = T::select(x.eq(T::c(f64::INFINITY)), x, v);
    T::select(x.lt(T::zero()) | x.is_nan(), T::c(f64::NAN), v)
}

/// `ln` of a positive, finite x (subnormal ones included), without the cases at 0, infinity
/// and NaN.
#[inline(always)]
fn ln_positive<T: Lanes>(x: T) -> T {
    const SQRT2: f64 = std::f64::consts::SQRT_2;
    // Subnormal inputs are scaled into the normal range first.
    let tiny = x.lt(T::c(f32::MIN_POSITIVE as f64));
    let xs = T::select(tiny, x * T::c(8_388_608.0), x);
    let (m, e) = xs.frexp();
    let e = e - T::c(23.0).keep(tiny);
    let big = m.gt(T::c(SQRT2));
    let f = T::select(big, m * T::c(0.5), m) - T::one();
    let e = e + T::one().keep(big);
    let z = f * f;
    let p = horner(
        f,
        &[
            7.037_683_6e-2,
            -1.151_461e-1,
            1.167_699_9e-1,
            -1.242_014_1e-1,
            1.424_932_3e-1,
            -1.666_805_8e-1,
            2.000_071_5e-1,
            -2.499_999_4e-1,
            3.333_333_1e-1,
        ],
    );
    let y = p * f * z;
    let y = e.mul_add(T::c(-2.121_944_4e-4), y);
    let y = z.mul_add(T::c(-0.5), y);
    e.mul_add(T::c(0.693_359_375), f + y)
}

/// x^e for x >= 0: exp(e ln x), with 0^e = 0 for e > 0 and x^0 = 1.
#[inline(always)]
pub fn powf<T: Lanes>(x: T, e: T) -> T {
    let v = exp(e * ln(x));
    let v = T::select(x.eq(T::zero()), T::zero(), v);
    T::select(e.eq(T::zero()), T::one(), v)
}

/// x^e for a positive, finite x and a finite e: exp(e ln x) without the selects for x = 0,
/// infinity and NaN and for e = 0 (e ln x is finite, so exp gives 1 at e = 0), a fifth fewer
/// operations than `powf`.
#[inline(always)]
pub fn powf_pos<T: Lanes>(x: T, e: T) -> T {
    exp(e * ln_positive(x))
}

/// (sin x, cos x): x = q pi/2 + r with |r| <= pi/4 (pi/2 in three parts), polynomials of r,
/// and the quadrant's swaps and signs.
#[inline(always)]
pub fn sin_cos<T: Lanes>(x: T) -> (T, T) {
    const DP1: f64 = 1.570_312_5;
    const DP2: f64 = 4.837_512_969_970_703e-4;
    const DP3: f64 = 7.549_789_954_891_882e-8;
    let q = (x * T::c(std::f64::consts::FRAC_2_PI)).round();
    let r = q.mul_add(T::c(-DP3), q.mul_add(T::c(-DP2), q.mul_add(T::c(-DP1), x)));
    let z = r * r;
    let s = (horner(z, &[-1.951_529_6e-4, 8.332_161e-3, -1.666_665_5e-1]) * z).mul_add(r, r);
    let c = z.mul_add(T::c(-0.5), horner(z, &[2.443_315_7e-5, -1.388_731_6e-3, 4.166_664_6e-2]) * z * z) + T::one();
    // The quadrant q mod 4.
    let qm = q - T::c(4.0) * (q * T::c(0.25)).floor();
    let odd = qm.eq(T::one()) | qm.eq(T::c(3.0));
    let sin_neg = qm.ge(T::c(2.0));
    let cos_neg = qm.eq(T::one()) | qm.eq(T::c(2.0));
    let (sv, cv) = (T::select(odd, c, s), T::select(odd, s, c));
    (T::select(sin_neg, -sv, sv), T::select(cos_neg, -cv, cv))
}

/// atan on [0, 1]: reduced by tan(pi/8) to |x| <= 0.4142 and Cephes' polynomial.
#[inline(always)]
fn atan01<T: Lanes>(a: T) -> T {
    const TAN_PI_8: f64 = 0.414_213_562_373_095_1;
    let big = a.gt(T::c(TAN_PI_8));
    let x = T::select(big, (a - T::one()) / (a + T::one()), a);
    let y0 = T::c(std::f64::consts::FRAC_PI_4).keep(big);
    let z = x * x;
    let p = horner(z, &[8.053_744_5e-2, -1.387_768_6e-1, 1.997_771_1e-1, -3.333_294_9e-1]);
    y0 + (p * z).mul_add(x, x)
}

/// atan2(y, x) in [-pi, pi] from atan of min(|x|, |y|) / max(|x|, |y|) and the octant.
#[inline(always)]
pub fn atan2<T: Lanes>(y: T, x: T) -> T {
    let (ax, ay) = (x.abs(), y.abs());
    let hi = ax.max(ay);
    let lo = ax.min(ay);
    let a = atan01((lo / hi).keep(hi.gt(T::zero())));
    let a = T::select(ay.gt(ax), T::c(std::f64::consts::FRAC_PI_2) - a, a);
    let a = T::select(x.lt(T::zero()), T::c(std::f64::consts::PI) - a, a);
    let a = a.copysign(y);
    T::select(x.is_nan() | y.is_nan(), T::c(f64::NAN), a)
}

/// atan(x) in [-pi/2, pi/2].
#[inline(always)]
pub fn atan<T: Lanes>(x: T) -> T {
    atan2(x, T::one())
}

/// acos(x) = atan2(sqrt((1 - x)(1 + x)), x), argument clamped to [-1, 1].
#[inline(always)]
pub fn acos<T: Lanes>(x: T) -> T {
    let x = x.clamp(-T::one(), T::one());
    atan2(((T::one() - x) * (T::one() + x)).safe_sqrt(), x)
}

/// asin(x) = atan2(x, sqrt((1 - x)(1 + x))), argument clamped to [-1, 1].
#[inline(always)]
pub fn asin<T: Lanes>(x: T) -> T {
    let x = x.clamp(-T::one(), T::one());
    atan2(x, ((T::one() - x) * (T::one() + x)).safe_sqrt())
}

/// exp(-x^2) and erfc(x), which share the exponential. For z = |x|, erfc(z) = exp(-z^2)
/// erfcx(z), and the scaled function is erfcx(z) = t q(t) in Press et al.'s variable
/// t = 1 / (1 + z/2), with q a degree-10 polynomial fitted here to erfcx(z) / t on t in (0, 1]
/// (relative error 1.1e-8 in exact arithmetic; erfcx(z) is 1/(z sqrt(pi)) (1 + O(z^-2)) as
/// z grows, so q stays smooth at t = 0). The rounding of z^2 is carried into the exponential as
/// e^-(hi + lo) = e^-hi (1 - lo) where the level has FMA (lo = 0 without). erfc(-z) = 2 - erfc(z);
/// z is capped at 10, where both results are 0 in f32, so that infinities give no NaN.
#[inline(always)]
pub fn gauss_erfc<T: Lanes>(x: T) -> (T, T) {
    // `min` returns its argument when either is NaN: NaN stays NaN.
    let z = T::c(10.0).min(x.abs());
    let hi = z * z;
    let lo = z.mul_add(z, -hi);
    let e = exp(-hi);
    let e = e.mul_add(-lo, e);
    let t = (T::c(0.5).mul_add(z, T::one())).recip();
    let q = horner(
        t,
        &[
            4.236_319_020_1e-2,
            -2.309_037_148_1e-1,
            4.862_629_980_7e-1,
            -4.470_614_784e-1,
            1.271_395_081_4e-1,
            -5.725_067_054_5e-2,
            9.300_455_475_1e-2,
            1.753_763_389_8e-1,
            2.468_806_169_4e-1,
            2.820_938_519_3e-1,
            2.820_947_948e-1,
        ],
    );
    let v = e * (t * q);
    (e, T::select(x.lt(T::zero()), T::c(2.0) - v, v))
}

/// erfc(x) (`gauss_erfc`).
#[inline(always)]
pub fn erfc<T: Lanes>(x: T) -> T {
    gauss_erfc(x).1
}

/// erf(x): 1 - erfc(x), and its Taylor series below |x| = 1/2 where that difference would lose
/// the relative precision.
#[inline(always)]
pub fn erf<T: Lanes>(x: T) -> T {
    let z = x * x;
    // 2/sqrt(pi) (x - x^3/3 + x^5/10 - x^7/42 + x^9/216 - x^11/1320)
    let series = horner(z, &[-1.0 / 1320.0, 1.0 / 216.0, -1.0 / 42.0, 1.0 / 10.0, -1.0 / 3.0, 1.0])
        * x
        * T::c(std::f64::consts::FRAC_2_SQRT_PI);
    let far = (T::one() - erfc(x.abs())).copysign(x);
    T::select(x.abs().lt(T::c(0.5)), series, far)
}

/// erfinv(x) by Giles's single-precision approximation; +-infinity at +-1, NaN beyond.
#[inline(always)]
pub fn erfinv<T: Lanes>(x: T) -> T {
    let w = -ln((T::one() - x) * (T::one() + x));
    let central = horner(
        w - T::c(2.5),
        &[
            2.810_226_36e-08,
            3.432_739_39e-07,
            -3.523_387_7e-06,
            -4.391_506_54e-06,
            0.000_218_580_87,
            -0.001_253_725_03,
            -0.004_177_681_64,
            0.246_640_727,
            1.501_409_41,
        ],
    );
    let tail = horner(
        w.safe_sqrt() - T::c(3.0),
        &[
            -0.000_200_214_257,
            0.000_100_950_558,
            0.001_349_343_22,
            -0.003_673_428_44,
            0.005_739_507_73,
            -0.007_622_461_3,
            0.009_438_870_47,
            1.001_674_06,
            2.832_976_82,
        ],
    );
    let v = T::select(w.lt(T::c(5.0)), central, tail) * x;
    let v = T::select(x.abs().ge(T::one()), T::c(f64::INFINITY).copysign(x), v);
    T::select(x.abs().gt(T::one()) | x.is_nan(), T::c(f64::NAN), v)
}

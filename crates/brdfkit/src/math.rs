//! Scalar helpers shared by every model: constants, safe roots, error functions.

pub use std::f64::consts::{FRAC_1_PI, FRAC_PI_2, PI};

/// 1 / (2 pi).
pub const INV_2PI: f64 = 0.5 * FRAC_1_PI;
/// 1 / (4 pi).
pub const INV_4PI: f64 = 0.25 * FRAC_1_PI;
/// The largest f64 strictly below 1: the upper end of a canonical sample.
pub const ONE_MINUS_EPSILON: f64 = 1.0 - f64::EPSILON / 2.0;

#[inline]
pub fn sqr(x: f64) -> f64 {
    x * x
}

/// Square root clamped at zero, so that rounding never produces a NaN.
#[inline]
pub fn safe_sqrt(x: f64) -> f64 {
    x.max(0.0).sqrt()
}

/// asin with its argument clamped to [-1, 1].
#[inline]
pub fn safe_asin(x: f64) -> f64 {
    x.clamp(-1.0, 1.0).asin()
}

/// acos with its argument clamped to [-1, 1].
#[inline]
pub fn safe_acos(x: f64) -> f64 {
    x.clamp(-1.0, 1.0).acos()
}

#[inline]
pub fn lerp(t: f64, a: f64, b: f64) -> f64 {
    (1.0 - t) * a + t * b
}

/// The error function (libm's correctly rounded implementation).
#[inline]
pub fn erf(x: f64) -> f64 {
    libm::erf(x)
}

/// The complementary error function 1 - erf(x), accurate for large x.
#[inline]
pub fn erfc(x: f64) -> f64 {
    libm::erfc(x)
}

/// Inverse error function on (-1, 1), returning +-infinity at and beyond +-1 and NaN for NaN
/// (statrs' `erf_inv`, the rational approximations of Boost.Math).
pub fn erfinv(x: f64) -> f64 {
    if x.is_nan() {
        f64::NAN
    } else if x <= -1.0 {
        f64::NEG_INFINITY
    } else if x >= 1.0 {
        f64::INFINITY
    } else {
        statrs::function::erf::erf_inv(x)
    }
}

/// Luminance of a linear-sRGB triple (Rec. 709 weights).
#[inline]
pub fn luminance(r: f64, g: f64, b: f64) -> f64 {
    0.212_671 * r + 0.715_160 * g + 0.072_169 * b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erfinv_inverts_erf() {
        for i in 1..2000 {
            let x = -1.0 + i as f64 / 1000.0;
            let y = erfinv(x);
            assert!((erf(y) - x).abs() < 1e-14, "x={x} y={y}");
        }
        let x = 1.0 - 1e-15;
        assert!((erfc(erfinv(x)) / (1.0 - x) - 1.0).abs() < 1e-6);
        assert_eq!(erfinv(1.0), f64::INFINITY);
        assert_eq!(erfinv(-1.0), f64::NEG_INFINITY);
        assert_eq!(erfinv(0.0), 0.0);
    }

    #[test]
    fn safe_functions_never_nan() {
        assert_eq!(safe_sqrt(-1e-17), 0.0);
        assert_eq!(safe_acos(1.0 + 1e-12), 0.0);
        assert!((safe_asin(-2.0) + FRAC_PI_2).abs() < 1e-15);
    }
}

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

/// Inverse error function on (-1, 1), returning +-infinity at +-1.
///
/// Initial guess from Giles, "Approximating the erfinv function" (GPU Computing Gems, 2011),
/// refined by Newton steps to full double precision.
pub fn erfinv(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x <= -1.0 {
        return f64::NEG_INFINITY;
    }
    if x >= 1.0 {
        return f64::INFINITY;
    }
    let w = -((1.0 - x) * (1.0 + x)).ln();
    let mut y = if w < 5.0 {
        let w = w - 2.5;
        let mut p = 2.810_226_36e-08;
        p = 3.432_739_39e-07 + p * w;
        p = -3.523_387_7e-06 + p * w;
        p = -4.391_506_54e-06 + p * w;
        p = 0.000_218_580_87 + p * w;
        p = -0.001_253_725_03 + p * w;
        p = -0.004_177_681_64 + p * w;
        p = 0.246_640_727 + p * w;
        p = 1.501_409_41 + p * w;
        p * x
    } else {
        let w = w.sqrt() - 3.0;
        let mut p = -0.000_200_214_257;
        p = 0.000_100_950_558 + p * w;
        p = 0.001_349_343_22 + p * w;
        p = -0.003_673_428_44 + p * w;
        p = 0.005_739_507_73 + p * w;
        p = -0.007_622_461_3 + p * w;
        p = 0.009_438_870_47 + p * w;
        p = 1.001_674_06 + p * w;
        p = 2.832_976_82 + p * w;
        p * x
    };
    // Newton on erf(y) - x (d/dy erf(y) = 2/sqrt(pi) exp(-y^2)); in the tails on
    // erfc(|y|) - (1 - |x|), whose right-hand side is exact there.
    let (sign, xa) = (x.signum(), x.abs());
    let mut ya = y.abs();
    for _ in 0..8 {
        let d = 2.0 / PI.sqrt() * (-ya * ya).exp();
        if !(d > 0.0) {
            break;
        }
        let step = if xa > 0.5 {
            // Newton on ln erfc(y) = ln(1 - |x|), nearly linear in the far tail.
            let e = erfc(ya);
            -(e.ln() - (1.0 - xa).ln()) * e / d
        } else {
            (erf(ya) - xa) / d
        };
        ya -= step;
        if step.abs() < 1e-15 * ya.max(1.0) {
            break;
        }
    }
    y = sign * ya;
    y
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

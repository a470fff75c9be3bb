//! `f64` as a one-lane number type: the reference precision, with `std` and libm's elementary
//! functions.

use super::{Mask, Real, UInt};

impl Mask for bool {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(b: bool) -> bool {
        b
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
    #[inline(always)]
    fn lane(self, _i: usize) -> bool {
        self
    }
}

impl UInt for u32 {
    type Mask = bool;
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(v: u32) -> u32 {
        v
    }
    #[inline(always)]
    fn lane(self, _i: usize) -> u32 {
        self
    }
    #[inline(always)]
    fn iota() -> u32 {
        0
    }
    #[inline(always)]
    fn load(s: &[u32]) -> u32 {
        s[0]
    }
    #[inline(always)]
    fn wrapping_add(self, o: u32) -> u32 {
        u32::wrapping_add(self, o)
    }
    #[inline(always)]
    fn wrapping_sub(self, o: u32) -> u32 {
        u32::wrapping_sub(self, o)
    }
    #[inline(always)]
    fn wrapping_mul(self, o: u32) -> u32 {
        u32::wrapping_mul(self, o)
    }
    #[inline(always)]
    fn shr(self, n: u32) -> u32 {
        self >> (n & 31)
    }
    #[inline(always)]
    fn shl(self, n: u32) -> u32 {
        self << (n & 31)
    }
    #[inline(always)]
    fn eq(self, o: u32) -> bool {
        self == o
    }
    #[inline(always)]
    fn lt(self, o: u32) -> bool {
        self < o
    }
    #[inline(always)]
    fn min(self, o: u32) -> u32 {
        Ord::min(self, o)
    }
    #[inline(always)]
    fn select(m: bool, a: u32, b: u32) -> u32 {
        if m { a } else { b }
    }
    #[inline(always)]
    fn gather(table: &[u32], idx: u32) -> u32 {
        let i = (idx as usize).min(table.len().saturating_sub(1)).min(i32::MAX as usize);
        table.get(i).copied().unwrap_or(0)
    }
    #[inline(always)]
    fn mul_hi(self, o: u32) -> u32 {
        ((self as u64 * o as u64) >> 32) as u32
    }
    #[inline(always)]
    fn reverse_bits(self) -> u32 {
        u32::reverse_bits(self)
    }
}

impl Real for f64 {
    type Mask = bool;
    type U = u32;
    const LANES: usize = 1;
    const EPSILON: f64 = f64::EPSILON;

    #[inline(always)]
    fn c(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn lane(self, _i: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> f64 {
        f(0)
    }
    #[inline(always)]
    fn load(s: &[f32]) -> f64 {
        s[0] as f64
    }
    #[inline(always)]
    fn store(self, s: &mut [f32]) {
        s[0] = self as f32;
    }
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64) -> f64 {
        // Separate rounding: without FMA hardware f64::mul_add is a slow library call, and the
        // reference need not be fused.
        self * a + b
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn min(self, o: f64) -> f64 {
        if self < o { self } else { o }
    }
    #[inline(always)]
    fn max(self, o: f64) -> f64 {
        if self > o { self } else { o }
    }
    #[inline(always)]
    fn floor(self) -> f64 {
        f64::floor(self)
    }
    #[inline(always)]
    fn copysign(self, sign: f64) -> f64 {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn lt(self, o: f64) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: f64) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: f64) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: f64) -> bool {
        self >= o
    }
    #[inline(always)]
    fn eq(self, o: f64) -> bool {
        self == o
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m { a } else { b }
    }
    #[inline(always)]
    fn exp(self) -> f64 {
        f64::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> f64 {
        f64::ln(self)
    }
    #[inline(always)]
    fn powf(self, e: f64) -> f64 {
        f64::powf(self, e)
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn atan2(self, x: f64) -> f64 {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn atan(self) -> f64 {
        f64::atan(self)
    }
    #[inline(always)]
    fn acos(self) -> f64 {
        self.clamp(-1.0, 1.0).acos()
    }
    #[inline(always)]
    fn asin(self) -> f64 {
        self.clamp(-1.0, 1.0).asin()
    }
    #[inline(always)]
    fn erf(self) -> f64 {
        libm::erf(self)
    }
    #[inline(always)]
    fn erfc(self) -> f64 {
        libm::erfc(self)
    }
    #[inline(always)]
    fn gauss_erfc(self) -> (f64, f64) {
        ((-self * self).exp(), libm::erfc(self))
    }
    #[inline(always)]
    fn erfinv(self) -> f64 {
        crate::math::erfinv(self)
    }
    #[inline(always)]
    fn gather(table: &[f32], idx: f64) -> f64 {
        // `as` saturates and maps NaN to 0.
        let i = (idx as usize).min(table.len().saturating_sub(1));
        table.get(i).copied().unwrap_or(0.0) as f64
    }
    #[inline(always)]
    fn gather_u(table: &[f32], idx: u32) -> f64 {
        let i = (idx as usize).min(table.len().saturating_sub(1)).min(i32::MAX as usize);
        table.get(i).copied().unwrap_or(0.0) as f64
    }
    #[inline(always)]
    fn from_u(u: u32) -> f64 {
        u as f64
    }
    #[inline(always)]
    fn to_u(self) -> u32 {
        // `as` saturates and maps NaN to 0.
        self as u32
    }
    #[inline(always)]
    fn unit(u: u32) -> f64 {
        u as f64 * (1.0 / 4_294_967_296.0)
    }
    #[inline(always)]
    fn tan(self) -> f64 {
        f64::tan(self)
    }
    #[inline(always)]
    fn powi(self, n: u32) -> f64 {
        f64::powi(self, n as i32)
    }
}

//! Sixteen lanes of `f32` and `u32` in AVX-512 registers, with the elementary functions the
//! packet integrator needs (sine and cosine of pi x, arctangent) as polynomial approximations
//! accurate to a few units in the last place.
//!
//! The methods are `#[inline(always)]` wrappers of the intrinsics; they are only called from
//! functions compiled with `#[target_feature(enable = "avx512f,avx512dq,avx512bw,avx512vl,fma")]`
//! after `available()` has returned true, which makes the intrinsics sound to call.
#![allow(clippy::missing_safety_doc)]
// The polynomial coefficients are written as fitted, in double precision.
#![allow(clippy::excessive_precision)]

use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Sub};

/// Whether this CPU runs the sixteen-lane code (`BRDFKIT_SIMD=none` or `avx2` turns it off).
pub fn available() -> bool {
    static OK: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *OK.get_or_init(|| {
        let allowed = !matches!(std::env::var("BRDFKIT_SIMD").as_deref(), Ok("none" | "scalar" | "avx2"));
        allowed
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("avx512bw")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("fma")
    })
}

/// A lane mask.
pub type M = __mmask16;

/// All lanes.
pub const ALL: M = 0xffff;

/// Sixteen floats.
#[derive(Clone, Copy)]
pub struct F(pub __m512);

/// Sixteen unsigned 32-bit integers.
#[derive(Clone, Copy)]
pub struct U(pub __m512i);

macro_rules! v {
    ($e:expr) => {
        // SAFETY: see the module documentation.
        unsafe { $e }
    };
}

impl F {
    #[inline(always)]
    pub fn splat(x: f32) -> F {
        F(v!(_mm512_set1_ps(x)))
    }
    #[inline(always)]
    pub fn zero() -> F {
        F(v!(_mm512_setzero_ps()))
    }
    #[cfg(test)]
    #[inline(always)]
    pub fn from_array(a: [f32; 16]) -> F {
        F(v!(_mm512_loadu_ps(a.as_ptr())))
    }
    #[cfg(test)]
    #[inline(always)]
    pub fn to_array(self) -> [f32; 16] {
        let mut a = [0.0f32; 16];
        v!(_mm512_storeu_ps(a.as_mut_ptr(), self.0));
        a
    }
    /// self * a + b.
    #[inline(always)]
    pub fn mul_add(self, a: F, b: F) -> F {
        F(v!(_mm512_fmadd_ps(self.0, a.0, b.0)))
    }
    /// b - self * a.
    #[inline(always)]
    pub fn neg_mul_add(self, a: F, b: F) -> F {
        F(v!(_mm512_fnmadd_ps(self.0, a.0, b.0)))
    }
    #[inline(always)]
    pub fn sqrt(self) -> F {
        F(v!(_mm512_sqrt_ps(self.0)))
    }
    /// 1 / sqrt(x) to about 1e-7 (a 14-bit estimate and one Newton step); x > 0.
    #[inline(always)]
    pub fn rsqrt(self) -> F {
        let y = F(v!(_mm512_rsqrt14_ps(self.0)));
        let h = (self * y * y).neg_mul_add(F::splat(0.5), F::splat(1.5));
        y * h
    }
    /// 1 / x to about 1e-7 (a 14-bit estimate and one Newton step); x finite and non-zero.
    #[inline(always)]
    pub fn recip(self) -> F {
        let y = F(v!(_mm512_rcp14_ps(self.0)));
        y * self.neg_mul_add(y, F::splat(2.0))
    }
    /// sqrt(x) to about 1e-7 as x / sqrt(x) from `rsqrt`, for x >= 0 (0 for x = 0).
    #[inline(always)]
    pub fn sqrt_fast(self) -> F {
        let x = self.max(F::splat(1e-30));
        (x * x.rsqrt()).keep(self.gt(F::zero()))
    }
    #[inline(always)]
    pub fn min(self, o: F) -> F {
        F(v!(_mm512_min_ps(self.0, o.0)))
    }
    #[inline(always)]
    pub fn max(self, o: F) -> F {
        F(v!(_mm512_max_ps(self.0, o.0)))
    }
    #[inline(always)]
    pub fn abs(self) -> F {
        F(v!(_mm512_abs_ps(self.0)))
    }
    #[inline(always)]
    pub fn floor(self) -> F {
        F(v!(_mm512_roundscale_ps::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(self.0)))
    }
    #[inline(always)]
    pub fn round(self) -> F {
        F(v!(_mm512_roundscale_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(self.0)))
    }
    /// `a` where `m` is set, else `b`.
    #[inline(always)]
    pub fn select(m: M, a: F, b: F) -> F {
        F(v!(_mm512_mask_blend_ps(m, b.0, a.0)))
    }
    /// Self where `m` is set, else 0.
    #[inline(always)]
    pub fn keep(self, m: M) -> F {
        F(v!(_mm512_maskz_mov_ps(m, self.0)))
    }
    #[inline(always)]
    pub fn lt(self, o: F) -> M {
        v!(_mm512_cmp_ps_mask::<_CMP_LT_OQ>(self.0, o.0))
    }
    #[inline(always)]
    pub fn le(self, o: F) -> M {
        v!(_mm512_cmp_ps_mask::<_CMP_LE_OQ>(self.0, o.0))
    }
    #[inline(always)]
    pub fn gt(self, o: F) -> M {
        v!(_mm512_cmp_ps_mask::<_CMP_GT_OQ>(self.0, o.0))
    }
    #[inline(always)]
    pub fn ge(self, o: F) -> M {
        v!(_mm512_cmp_ps_mask::<_CMP_GE_OQ>(self.0, o.0))
    }
    /// Lanes that are finite (neither infinite nor NaN).
    #[inline(always)]
    pub fn finite(self) -> M {
        // |x| < inf is false for infinities and NaN.
        self.abs().lt(F::splat(f32::INFINITY))
    }
    /// Truncation towards zero (in range).
    #[inline(always)]
    pub fn to_u32(self) -> U {
        U(v!(_mm512_cvttps_epu32(self.0)))
    }
    #[inline(always)]
    pub fn to_bits(self) -> U {
        U(v!(_mm512_castps_si512(self.0)))
    }
    /// Gather `base[idx]` in the lanes of `m` (0 elsewhere).
    ///
    /// # Safety
    /// `base + idx` must be in bounds for every lane of `m`.
    #[inline(always)]
    pub unsafe fn gather(base: *const f32, idx: U, m: M) -> F {
        F(v!(_mm512_mask_i32gather_ps::<4>(_mm512_setzero_ps(), m, idx.0, base)))
    }
}

impl U {
    #[inline(always)]
    pub fn splat(x: u32) -> U {
        U(v!(_mm512_set1_epi32(x as i32)))
    }
    #[inline(always)]
    pub fn from_array(a: [u32; 16]) -> U {
        U(v!(_mm512_loadu_si512(a.as_ptr() as *const _)))
    }
    #[cfg(test)]
    #[inline(always)]
    pub fn to_array(self) -> [u32; 16] {
        let mut a = [0u32; 16];
        v!(_mm512_storeu_si512(a.as_mut_ptr() as *mut _, self.0));
        a
    }
    /// 0, 1, ..., 15.
    #[inline(always)]
    pub fn iota() -> U {
        U::from_array([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15])
    }
    #[inline(always)]
    pub fn wrapping_mul(self, o: U) -> U {
        U(v!(_mm512_mullo_epi32(self.0, o.0)))
    }
    /// The high 32 bits of the 64-bit products.
    #[inline(always)]
    pub fn mul_hi(self, o: U) -> U {
        let even = v!(_mm512_mul_epu32(self.0, o.0));
        let odd = v!(_mm512_mul_epu32(_mm512_srli_epi64::<32>(self.0), _mm512_srli_epi64::<32>(o.0)));
        U(v!(_mm512_mask_blend_epi32(0xaaaa, _mm512_srli_epi64::<32>(even), odd)))
    }
    #[inline(always)]
    pub fn shr(self, n: u32) -> U {
        U(v!(_mm512_srlv_epi32(self.0, _mm512_set1_epi32(n as i32))))
    }
    #[inline(always)]
    pub fn shl(self, n: u32) -> U {
        U(v!(_mm512_sllv_epi32(self.0, _mm512_set1_epi32(n as i32))))
    }
    #[inline(always)]
    pub fn shr_const<const N: u32>(self) -> U {
        U(v!(_mm512_srli_epi32::<N>(self.0)))
    }
    #[inline(always)]
    pub fn shl_const<const N: u32>(self) -> U {
        U(v!(_mm512_slli_epi32::<N>(self.0)))
    }
    #[inline(always)]
    pub fn min(self, o: U) -> U {
        U(v!(_mm512_min_epu32(self.0, o.0)))
    }
    #[inline(always)]
    pub fn lt(self, o: U) -> M {
        v!(_mm512_cmplt_epu32_mask(self.0, o.0))
    }
    #[inline(always)]
    pub fn eq(self, o: U) -> M {
        v!(_mm512_cmpeq_epu32_mask(self.0, o.0))
    }
    /// Lanes whose bits under `o` are not all zero.
    #[inline(always)]
    pub fn test(self, o: U) -> M {
        v!(_mm512_test_epi32_mask(self.0, o.0))
    }
    #[inline(always)]
    pub fn select(m: M, a: U, b: U) -> U {
        U(v!(_mm512_mask_blend_epi32(m, b.0, a.0)))
    }
    #[inline(always)]
    pub fn to_f32(self) -> F {
        F(v!(_mm512_cvtepu32_ps(self.0)))
    }
    #[inline(always)]
    pub fn cast_f32(self) -> F {
        F(v!(_mm512_castsi512_ps(self.0)))
    }
    /// The top 24 bits as a fraction in [0, 1).
    #[inline(always)]
    pub fn unit_f32(self) -> F {
        self.shr_const::<8>().to_f32() * F::splat(1.0 / 16_777_216.0)
    }
    /// `table[self & 15]` in each lane.
    #[inline(always)]
    pub fn lookup16(self, table: U) -> U {
        U(v!(_mm512_permutexvar_epi32(self.0, table.0)))
    }
    /// The bits in reverse order.
    #[inline(always)]
    pub fn reverse_bits(self) -> U {
        let x = self;
        let m = U::splat(0x5555_5555);
        let x = (x.shr_const::<1>() & m) | (x & m).shl_const::<1>();
        let m = U::splat(0x3333_3333);
        let x = (x.shr_const::<2>() & m) | (x & m).shl_const::<2>();
        let m = U::splat(0x0f0f_0f0f);
        let x = (x.shr_const::<4>() & m) | (x & m).shl_const::<4>();
        // Bytes reversed within each 32-bit lane.
        let idx = v!(_mm512_set4_epi32(0x0c0d_0e0f, 0x0809_0a0b, 0x0405_0607, 0x0001_0203));
        U(v!(_mm512_shuffle_epi8(x.0, idx)))
    }
    /// Gather `base[idx]` in the lanes of `m` (0 elsewhere).
    ///
    /// # Safety
    /// `base + idx` must be in bounds for every lane of `m`.
    #[inline(always)]
    pub unsafe fn gather(base: *const u32, idx: U, m: M) -> U {
        U(v!(_mm512_mask_i32gather_epi32::<4>(_mm512_setzero_si512(), m, idx.0, base as *const i32)))
    }
}

/// Eight doubles.
#[derive(Clone, Copy)]
pub struct D(pub __m512d);

impl D {
    #[inline(always)]
    pub fn zero() -> D {
        D(v!(_mm512_setzero_pd()))
    }
    /// The low and the high eight lanes of `x`.
    #[inline(always)]
    pub fn halves(x: F) -> (D, D) {
        let lo = v!(_mm512_cvtps_pd(_mm512_castps512_ps256(x.0)));
        let hi = v!(_mm512_cvtps_pd(_mm512_extractf32x8_ps::<1>(x.0)));
        (D(lo), D(hi))
    }
    /// self * a + b.
    #[inline(always)]
    pub fn mul_add(self, a: D, b: D) -> D {
        D(v!(_mm512_fmadd_pd(self.0, a.0, b.0)))
    }
    #[inline(always)]
    pub fn sum(self) -> f64 {
        v!(_mm512_reduce_add_pd(self.0))
    }
}

impl Add for D {
    type Output = D;
    #[inline(always)]
    fn add(self, o: D) -> D {
        D(v!(_mm512_add_pd(self.0, o.0)))
    }
}

macro_rules! binop {
    ($t:ident, $tr:ident, $f:ident, $intr:ident) => {
        impl $tr for $t {
            type Output = $t;
            #[inline(always)]
            fn $f(self, o: $t) -> $t {
                $t(v!($intr(self.0, o.0)))
            }
        }
    };
}
binop!(F, Add, add, _mm512_add_ps);
binop!(F, Sub, sub, _mm512_sub_ps);
binop!(F, Mul, mul, _mm512_mul_ps);
binop!(F, Div, div, _mm512_div_ps);
binop!(U, Add, add, _mm512_add_epi32);
binop!(U, Sub, sub, _mm512_sub_epi32);
binop!(U, BitXor, bitxor, _mm512_xor_si512);
binop!(U, BitAnd, bitand, _mm512_and_si512);
binop!(U, BitOr, bitor, _mm512_or_si512);

impl Mul<f32> for F {
    type Output = F;
    #[inline(always)]
    fn mul(self, o: f32) -> F {
        self * F::splat(o)
    }
}

impl Add<f32> for F {
    type Output = F;
    #[inline(always)]
    fn add(self, o: f32) -> F {
        self + F::splat(o)
    }
}

impl Sub<f32> for F {
    type Output = F;
    #[inline(always)]
    fn sub(self, o: f32) -> F {
        self - F::splat(o)
    }
}

impl Neg for F {
    type Output = F;
    #[inline(always)]
    fn neg(self) -> F {
        (self.to_bits() ^ U::splat(0x8000_0000)).cast_f32()
    }
}

/// Flip the sign of `x` in the lanes of `m`.
#[inline(always)]
pub fn negate_where(m: M, x: F) -> F {
    F::select(m, -x, x)
}

/// sin(pi x) and cos(pi x): x reduced to r in [-1/4, 1/4] about the nearest multiple of 1/2,
/// then minimax polynomials in r^2 (relative errors 3e-9 and 6e-11 before rounding).
#[inline(always)]
pub fn sincospi(x: F) -> (F, F) {
    let q = (x + x).round();
    let r = q.neg_mul_add(F::splat(0.5), x);
    let r2 = r * r;
    let s = r * r2
        .mul_add(F::splat(-0.589_012_209_484_344), F::splat(2.549_761_048_584_153_3))
        .mul_add(r2, F::splat(-5.167_707_681_865_34))
        .mul_add(r2, F::splat(3.141_592_643_416_68));
    let c = r2
        .mul_add(F::splat(0.231_260_923_024_798_8), F::splat(-1.335_035_905_939_496_3))
        .mul_add(r2, F::splat(4.058_706_921_543_323))
        .mul_add(r2, F::splat(-4.934_802_158_259_143))
        .mul_add(r2, F::splat(0.999_999_999_943_938_8));
    // q mod 4 selects the quadrant (two's complement keeps the low bits of negative q).
    let qi = U(v!(_mm512_cvtps_epi32(q.0)));
    let odd = qi.test(U::splat(1));
    let sin = F::select(odd, c, s);
    let cos = F::select(odd, s, c);
    let sin = negate_where(qi.test(U::splat(2)), sin);
    let cos = negate_where((qi + U::splat(1)).test(U::splat(2)), cos);
    (sin, cos)
}

/// atan(a) for a in [0, 1]: a P(a^2) with a minimax polynomial of degree 8 (relative error
/// 1.5e-8 before rounding).
#[inline(always)]
fn atan01(a: F) -> F {
    let s = a * a;
    let p = s
        .mul_add(F::splat(0.002_849_886_325_239_78), F::splat(-0.016_068_615_809_810_42))
        .mul_add(s, F::splat(0.042_691_497_962_087_63))
        .mul_add(s, F::splat(-0.075_042_927_418_224_03))
        .mul_add(s, F::splat(0.106_409_331_862_190_23))
        .mul_add(s, F::splat(-0.142_036_442_539_217_9))
        .mul_add(s, F::splat(0.199_926_193_652_360_47))
        .mul_add(s, F::splat(-0.333_330_733_438_028))
        .mul_add(s, F::splat(0.999_999_984_765_675_2));
    a * p
}

/// acos(x) for x in [-1, 1]: sqrt(1 - |x|) P(|x|) with a minimax polynomial of degree 7
/// (relative error 1.5e-8 before rounding), reflected for negative x.
#[inline(always)]
pub fn acos(x: F) -> F {
    let a = x.abs().min(F::splat(1.0));
    let p = a
        .mul_add(F::splat(-1.253_455_766_153_849_5e-3), F::splat(6.638_613_856_392_201_8e-3))
        .mul_add(a, F::splat(-1.704_509_589_156_238_6e-2))
        .mul_add(a, F::splat(3.086_274_731_729_704_6e-2))
        .mul_add(a, F::splat(-5.016_418_701_518_157e-2))
        .mul_add(a, F::splat(8.897_731_195_526_349_7e-2))
        .mul_add(a, F::splat(-2.145_986_965_973_679_4e-1))
        .mul_add(a, F::splat(1.570_796_303_920_633_6));
    let r = (F::splat(1.0) - a).sqrt_fast() * p;
    F::select(x.lt(F::zero()), F::splat(std::f32::consts::PI) - r, r)
}

/// atan2(y, x) in [-pi, pi]; 0 for x = y = 0.
#[inline(always)]
pub fn atan2(y: F, x: F) -> F {
    let (ax, ay) = (x.abs(), y.abs());
    let (mn, mx) = (ax.min(ay), ax.max(ay));
    let a = (mn * mx.max(F::splat(1e-30)).recip()).min(F::splat(1.0));
    let t = atan01(a);
    let t = F::select(ay.gt(ax), F::splat(std::f32::consts::FRAC_PI_2) - t, t);
    let t = F::select(x.lt(F::zero()), F::splat(std::f32::consts::PI) - t, t);
    // The sign of y (a negative zero included, as atan2 does).
    (t.to_bits() | (y.to_bits() & U::splat(0x8000_0000))).cast_f32()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[target_feature(enable = "avx512f,avx512dq,avx512bw,avx512vl,fma")]
    fn check_functions() {
        let mut worst = [0.0f64; 4];
        for k in 0..20_000 {
            let xs: [f32; 16] = std::array::from_fn(|i| -3.0 + 6.0 * ((k * 16 + i) as f32 / 320_000.0));
            let (s, c) = sincospi(F::from_array(xs));
            let (s, c) = (s.to_array(), c.to_array());
            for i in 0..16 {
                let x = xs[i] as f64 * std::f64::consts::PI;
                worst[0] = worst[0].max((s[i] as f64 - x.sin()).abs());
                worst[1] = worst[1].max((c[i] as f64 - x.cos()).abs());
            }
            let ys: [f32; 16] = std::array::from_fn(|i| ((k * 16 + i) as f32 * 0.618_034).sin() * 3.0);
            let zs: [f32; 16] = std::array::from_fn(|i| ((k * 16 + i) as f32 * 0.414_214).cos() * 2.0);
            let t = atan2(F::from_array(ys), F::from_array(zs)).to_array();
            for i in 0..16 {
                let e = (ys[i] as f64).atan2(zs[i] as f64);
                worst[2] = worst[2].max((t[i] as f64 - e).abs());
            }
            let u: [u32; 16] = std::array::from_fn(|i| ((k * 16 + i) as u32).wrapping_mul(0x9e37_79b9));
            let r = U::from_array(u).reverse_bits().to_array();
            let h = U::from_array(u).mul_hi(U::splat(1000 + k as u32)).to_array();
            for i in 0..16 {
                assert_eq!(r[i], u[i].reverse_bits());
                assert_eq!(h[i] as u64, (u[i] as u64 * (1000 + k as u64)) >> 32);
            }
            let x = F::from_array(std::array::from_fn(|i| 1e-3 + (k * 16 + i) as f32 * 0.01));
            let ys = F::from_array(std::array::from_fn(|i| -1.0 + 2.0 * ((k * 16 + i) as f32 / 320_000.0)));
            let ac = acos(ys).to_array();
            let ya = ys.to_array();
            for i in 0..16 {
                worst[2] = worst[2].max((ac[i] as f64 - (ya[i] as f64).acos()).abs());
            }
            let (rc, sq) = (x.recip().to_array(), x.sqrt_fast().to_array());
            let xb = x.to_array();
            for i in 0..16 {
                let e = (xb[i] as f64).sqrt();
                worst[3] = worst[3].max((rc[i] as f64 * xb[i] as f64 - 1.0).abs()).max(((sq[i] as f64 - e) / e).abs());
            }
            let rs = x.rsqrt().to_array();
            let xa = x.to_array();
            for i in 0..16 {
                let e = 1.0 / (xa[i] as f64).sqrt();
                worst[3] = worst[3].max(((rs[i] as f64 - e) / e).abs());
            }
        }
        assert!(worst[0] < 3e-7 && worst[1] < 3e-7, "sincospi {worst:?}");
        assert!(worst[2] < 6e-7, "atan2, acos (two units in the last place near pi) {worst:?}");
        assert!(
            acos(F::splat(1.0)).to_array()[0] == 0.0
                && (acos(F::splat(-1.0)).to_array()[0] - std::f32::consts::PI).abs() < 1e-6
        );
        assert!(worst[3] < 3e-7, "rsqrt {worst:?}");
        // atan2's special cases.
        let t = atan2(
            F::from_array([0.0, 1.0, -1.0, 0.0, 0.0, -0.0, 1.0, 1.0, 0., 0., 0., 0., 0., 0., 0., 0.]),
            F::from_array([0.0, 0.0, 0.0, 1.0, -1.0, -1.0, 1.0, -1.0, 0., 0., 0., 0., 0., 0., 0., 0.]),
        )
        .to_array();
        let pi = std::f32::consts::PI;
        let expect = [0.0, pi / 2.0, -pi / 2.0, 0.0, pi, -pi, pi / 4.0, 3.0 * pi / 4.0];
        for i in 0..8 {
            assert!((t[i] - expect[i]).abs() < 1e-6, "{i}: {} vs {}", t[i], expect[i]);
        }
    }

    #[test]
    fn elementary_functions_are_accurate() {
        if available() {
            // SAFETY: the CPU has the features.
            unsafe { check_functions() }
        }
    }
}

//! Four f32 lanes on aarch64 with NEON, on `pulp`'s safe intrinsic wrappers (see `x86.rs` for
//! why the feature token is created unchecked: a lane value only exists inside the kernel that
//! `dispatch` entered after checking for NEON).
//!
//! This file is compiled and type-checked for aarch64 (`cargo check --target
//! aarch64-unknown-linux-gnu -p brdfkit`) but has not run on an aarch64 machine.

use super::{Kernel, LaneKernel, Lanes, Mask, Real, UInt};
use core::arch::aarch64::*;
use pulp::core_arch::aarch64::Neon;
use std::ops::{Add, AddAssign, BitAnd, BitOr, BitXor, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

// SAFETY: see the module documentation.
const N: Neon = unsafe { Neon::new_unchecked() };

/// # Safety
/// The CPU supports NEON.
#[target_feature(enable = "neon")]
pub(super) unsafe fn run_neon<K: Kernel>(k: K) -> K::Output {
    k.run::<F32x4>()
}

/// [`Real::enter`] at NEON.
/// # Safety
/// As `run_neon`.
#[target_feature(enable = "neon")]
unsafe fn enter_neon<K: LaneKernel<F32x4>>(k: K) -> K::Output {
    k.run()
}

/// Four f32 lanes (NEON).
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct F32x4(float32x4_t);

/// A mask of four lanes, all ones or all zeros each.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct M4(uint32x4_t);

impl BitAnd for M4 {
    type Output = M4;
    #[inline(always)]
    fn bitand(self, o: M4) -> M4 {
        M4(N.vandq_u32(self.0, o.0))
    }
}
impl BitOr for M4 {
    type Output = M4;
    #[inline(always)]
    fn bitor(self, o: M4) -> M4 {
        M4(N.vorrq_u32(self.0, o.0))
    }
}
impl BitXor for M4 {
    type Output = M4;
    #[inline(always)]
    fn bitxor(self, o: M4) -> M4 {
        M4(N.veorq_u32(self.0, o.0))
    }
}
impl Not for M4 {
    type Output = M4;
    #[inline(always)]
    fn not(self) -> M4 {
        M4(N.vmvnq_u32(self.0))
    }
}
impl std::fmt::Debug for M4 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries((0..4).map(|i| self.lane(i))).finish()
    }
}
impl Mask for M4 {
    const LANES: usize = 4;
    #[inline(always)]
    fn splat(b: bool) -> M4 {
        M4(N.vdupq_n_u32(if b { u32::MAX } else { 0 }))
    }
    #[inline(always)]
    fn any(self) -> bool {
        N.vmaxvq_u32(self.0) != 0
    }
    #[inline(always)]
    fn all(self) -> bool {
        N.vminvq_u32(self.0) != 0
    }
    #[inline(always)]
    fn lane(self, i: usize) -> bool {
        // SAFETY: same size, every bit pattern valid.
        let a: [u32; 4] = unsafe { std::mem::transmute(self.0) };
        a[i] != 0
    }
}

impl F32x4 {
    #[inline(always)]
    fn array(self) -> [f32; 4] {
        // SAFETY: same size, every bit pattern valid.
        unsafe { std::mem::transmute(self.0) }
    }
    #[inline(always)]
    fn bits(self) -> int32x4_t {
        N.vreinterpretq_s32_f32(self.0)
    }
    #[inline(always)]
    fn from_bits(b: int32x4_t) -> F32x4 {
        F32x4(N.vreinterpretq_f32_s32(b))
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $atr:ident, $af:ident, $op:ident) => {
        impl $tr for F32x4 {
            type Output = F32x4;
            #[inline(always)]
            fn $f(self, o: F32x4) -> F32x4 {
                F32x4(N.$op(self.0, o.0))
            }
        }
        impl $atr for F32x4 {
            #[inline(always)]
            fn $af(&mut self, o: F32x4) {
                *self = $tr::$f(*self, o);
            }
        }
    };
}
binop!(Add, add, AddAssign, add_assign, vaddq_f32);
binop!(Sub, sub, SubAssign, sub_assign, vsubq_f32);
binop!(Mul, mul, MulAssign, mul_assign, vmulq_f32);
binop!(Div, div, DivAssign, div_assign, vdivq_f32);

impl Neg for F32x4 {
    type Output = F32x4;
    #[inline(always)]
    fn neg(self) -> F32x4 {
        F32x4(N.vnegq_f32(self.0))
    }
}

impl std::fmt::Debug for F32x4 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.array()).finish()
    }
}

impl Real for F32x4 {
    type Mask = M4;
    type U = U32x4;
    const LANES: usize = 4;
    const EPSILON: f64 = f32::EPSILON as f64;

    #[inline(always)]
    fn enter<K: LaneKernel<F32x4>>(k: K) -> K::Output {
        // SAFETY: an F32x4 exists only inside a kernel entered at NEON.
        unsafe { enter_neon(k) }
    }
    #[inline(always)]
    fn c(v: f64) -> F32x4 {
        F32x4(N.vdupq_n_f32(v as f32))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.array()[i] as f64
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> F32x4 {
        let a: [f32; 4] = std::array::from_fn(|i| f(i) as f32);
        F32x4::load(&a)
    }
    #[inline(always)]
    fn load(s: &[f32]) -> F32x4 {
        let s = &s[..4];
        // SAFETY: 4 readable floats.
        F32x4(unsafe { N.vld1q_f32(s.as_ptr()) })
    }
    #[inline(always)]
    fn store(self, s: &mut [f32]) {
        let s = &mut s[..4];
        // SAFETY: 4 writable floats.
        unsafe { N.vst1q_f32(s.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn mul_add(self, a: F32x4, b: F32x4) -> F32x4 {
        F32x4(N.vfmaq_f32(b.0, self.0, a.0))
    }
    #[inline(always)]
    fn sqrt(self) -> F32x4 {
        F32x4(N.vsqrtq_f32(self.0))
    }
    #[inline(always)]
    fn abs(self) -> F32x4 {
        F32x4(N.vabsq_f32(self.0))
    }
    #[inline(always)]
    fn min(self, o: F32x4) -> F32x4 {
        // `o` unless self < o, as the trait asks (vminq would propagate NaN).
        F32x4::select(self.lt(o), self, o)
    }
    #[inline(always)]
    fn max(self, o: F32x4) -> F32x4 {
        F32x4::select(self.gt(o), self, o)
    }
    #[inline(always)]
    fn floor(self) -> F32x4 {
        F32x4(N.vrndmq_f32(self.0))
    }
    #[inline(always)]
    fn copysign(self, sign: F32x4) -> F32x4 {
        let m = N.vdupq_n_u32(0x8000_0000);
        F32x4(N.vbslq_f32(m, sign.0, self.0))
    }
    #[inline(always)]
    fn lt(self, o: F32x4) -> M4 {
        M4(N.vcltq_f32(self.0, o.0))
    }
    #[inline(always)]
    fn le(self, o: F32x4) -> M4 {
        M4(N.vcleq_f32(self.0, o.0))
    }
    #[inline(always)]
    fn gt(self, o: F32x4) -> M4 {
        M4(N.vcgtq_f32(self.0, o.0))
    }
    #[inline(always)]
    fn ge(self, o: F32x4) -> M4 {
        M4(N.vcgeq_f32(self.0, o.0))
    }
    #[inline(always)]
    fn eq(self, o: F32x4) -> M4 {
        M4(N.vceqq_f32(self.0, o.0))
    }
    #[inline(always)]
    fn is_finite(self) -> M4 {
        M4(N.vcleq_f32(N.vabsq_f32(self.0), N.vdupq_n_f32(f32::MAX)))
    }
    #[inline(always)]
    fn is_nan(self) -> M4 {
        !M4(N.vceqq_f32(self.0, self.0))
    }
    #[inline(always)]
    fn select(m: M4, a: F32x4, b: F32x4) -> F32x4 {
        F32x4(N.vbslq_f32(m.0, a.0, b.0))
    }
    #[inline(always)]
    fn gather(table: &[f32], idx: F32x4) -> F32x4 {
        let a = idx.array();
        let n = table.len();
        let at = |v: f32| if n == 0 { 0.0 } else { table[(v.max(0.0) as usize).min(n - 1)] };
        F32x4::load(&[at(a[0]), at(a[1]), at(a[2]), at(a[3])])
    }
    #[inline(always)]
    fn gather_u(table: &[f32], idx: U32x4) -> F32x4 {
        let n = table.len();
        if n == 0 {
            return F32x4::zero();
        }
        let i = idx.min(U32x4::splat(((n - 1).min(i32::MAX as usize)) as u32)).array();
        F32x4::load(&[table[i[0] as usize], table[i[1] as usize], table[i[2] as usize], table[i[3] as usize]])
    }
    #[inline(always)]
    fn from_u(u: U32x4) -> F32x4 {
        F32x4(N.vcvtq_f32_u32(u.0))
    }
    #[inline(always)]
    fn to_u(self) -> U32x4 {
        // Rounds towards zero, saturating; NaN gives 0.
        U32x4(N.vcvtq_u32_f32(self.0))
    }
    #[inline(always)]
    fn unit(u: U32x4) -> F32x4 {
        F32x4::from_u(u.shr(8)) * F32x4::c(1.0 / 16_777_216.0)
    }
    #[inline(always)]
    fn exp(self) -> F32x4 {
        super::poly::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> F32x4 {
        super::poly::ln(self)
    }
    #[inline(always)]
    fn powf(self, e: F32x4) -> F32x4 {
        super::poly::powf(self, e)
    }
    #[inline(always)]
    fn powf_pos(self, e: F32x4) -> F32x4 {
        super::poly::powf_pos(self, e)
    }
    #[inline(always)]
    fn sin_cos(self) -> (F32x4, F32x4) {
        super::poly::sin_cos(self)
    }
    #[inline(always)]
    fn atan2(self, x: F32x4) -> F32x4 {
        super::poly::atan2(self, x)
    }
    #[inline(always)]
    fn atan(self) -> F32x4 {
        super::poly::atan(self)
    }
    #[inline(always)]
    fn acos(self) -> F32x4 {
        super::poly::acos(self)
    }
    #[inline(always)]
    fn asin(self) -> F32x4 {
        super::poly::asin(self)
    }
    #[inline(always)]
    fn erf(self) -> F32x4 {
        super::poly::erf(self)
    }
    #[inline(always)]
    fn erfc(self) -> F32x4 {
        super::poly::erfc(self)
    }
    #[inline(always)]
    fn gauss_erfc(self) -> (F32x4, F32x4) {
        super::poly::gauss_erfc(self)
    }
    #[inline(always)]
    fn erfinv(self) -> F32x4 {
        super::poly::erfinv(self)
    }
}

impl Lanes for F32x4 {
    #[inline(always)]
    fn round(self) -> F32x4 {
        F32x4(N.vrndnq_f32(self.0))
    }
    #[inline(always)]
    fn exp2i(n: F32x4) -> F32x4 {
        let i = N.vcvtq_s32_f32(n.0);
        F32x4::from_bits(N.vshlq_n_s32::<23>(N.vaddq_s32(i, N.vdupq_n_s32(127))))
    }
    #[inline(always)]
    fn frexp(self) -> (F32x4, F32x4) {
        let b = self.bits();
        let e = N.vsubq_s32(N.vshrq_n_s32::<23>(N.vandq_s32(b, N.vdupq_n_s32(0x7f80_0000))), N.vdupq_n_s32(127));
        let m = N.vorrq_s32(N.vandq_s32(b, N.vdupq_n_s32(0x007f_ffff)), N.vdupq_n_s32(0x3f80_0000));
        (F32x4::from_bits(m), F32x4(N.vcvtq_f32_s32(e)))
    }
}

/// Four u32 lanes (NEON).
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct U32x4(uint32x4_t);

impl U32x4 {
    #[inline(always)]
    fn array(self) -> [u32; 4] {
        // SAFETY: same size, every bit pattern valid.
        unsafe { std::mem::transmute(self.0) }
    }
}

impl BitAnd for U32x4 {
    type Output = U32x4;
    #[inline(always)]
    fn bitand(self, o: U32x4) -> U32x4 {
        U32x4(N.vandq_u32(self.0, o.0))
    }
}
impl BitOr for U32x4 {
    type Output = U32x4;
    #[inline(always)]
    fn bitor(self, o: U32x4) -> U32x4 {
        U32x4(N.vorrq_u32(self.0, o.0))
    }
}
impl BitXor for U32x4 {
    type Output = U32x4;
    #[inline(always)]
    fn bitxor(self, o: U32x4) -> U32x4 {
        U32x4(N.veorq_u32(self.0, o.0))
    }
}
impl Not for U32x4 {
    type Output = U32x4;
    #[inline(always)]
    fn not(self) -> U32x4 {
        U32x4(N.vmvnq_u32(self.0))
    }
}
impl std::fmt::Debug for U32x4 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.array()).finish()
    }
}

impl UInt for U32x4 {
    type Mask = M4;
    const LANES: usize = 4;
    #[inline(always)]
    fn splat(v: u32) -> U32x4 {
        U32x4(N.vdupq_n_u32(v))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> u32 {
        self.array()[i]
    }
    #[inline(always)]
    fn iota() -> U32x4 {
        U32x4::load(&[0, 1, 2, 3])
    }
    #[inline(always)]
    fn load(s: &[u32]) -> U32x4 {
        let s = &s[..4];
        // SAFETY: 4 readable values.
        U32x4(unsafe { N.vld1q_u32(s.as_ptr()) })
    }
    #[inline(always)]
    fn wrapping_add(self, o: U32x4) -> U32x4 {
        U32x4(N.vaddq_u32(self.0, o.0))
    }
    #[inline(always)]
    fn wrapping_sub(self, o: U32x4) -> U32x4 {
        U32x4(N.vsubq_u32(self.0, o.0))
    }
    #[inline(always)]
    fn wrapping_mul(self, o: U32x4) -> U32x4 {
        U32x4(N.vmulq_u32(self.0, o.0))
    }
    #[inline(always)]
    fn shr(self, n: u32) -> U32x4 {
        // A negative count shifts right.
        U32x4(N.vshlq_u32(self.0, N.vdupq_n_s32(-((n & 31) as i32))))
    }
    #[inline(always)]
    fn shl(self, n: u32) -> U32x4 {
        U32x4(N.vshlq_u32(self.0, N.vdupq_n_s32((n & 31) as i32)))
    }
    #[inline(always)]
    fn eq(self, o: U32x4) -> M4 {
        M4(N.vceqq_u32(self.0, o.0))
    }
    #[inline(always)]
    fn lt(self, o: U32x4) -> M4 {
        M4(N.vcltq_u32(self.0, o.0))
    }
    #[inline(always)]
    fn min(self, o: U32x4) -> U32x4 {
        U32x4(N.vminq_u32(self.0, o.0))
    }
    #[inline(always)]
    fn select(m: M4, a: U32x4, b: U32x4) -> U32x4 {
        U32x4(N.vbslq_u32(m.0, a.0, b.0))
    }
    #[inline(always)]
    fn gather(table: &[u32], idx: U32x4) -> U32x4 {
        let n = table.len();
        if n == 0 {
            return U32x4::splat(0);
        }
        let i = idx.min(U32x4::splat(((n - 1).min(i32::MAX as usize)) as u32)).array();
        U32x4::load(&[table[i[0] as usize], table[i[1] as usize], table[i[2] as usize], table[i[3] as usize]])
    }
    #[inline(always)]
    fn mul_hi(self, o: U32x4) -> U32x4 {
        let lo = N.vmull_u32(N.vget_low_u32(self.0), N.vget_low_u32(o.0));
        let hi = N.vmull_high_u32(self.0, o.0);
        U32x4(N.vcombine_u32(N.vshrn_n_u64::<32>(lo), N.vshrn_n_u64::<32>(hi)))
    }
    #[inline(always)]
    fn reverse_bits(self) -> U32x4 {
        // Bytes reversed within each lane, then bits within each byte.
        let b = N.vrev32q_u8(N.vreinterpretq_u8_u32(self.0));
        U32x4(N.vreinterpretq_u32_u8(N.vrbitq_u8(b)))
    }
}

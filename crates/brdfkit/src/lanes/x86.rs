//! f32 lanes on x86-64: sixteen with AVX-512, eight with AVX2 and FMA, four with SSE2 (every
//! level runs them in pairs, `super::Pair`), on the
//! vector types and the safe intrinsic wrappers of `pulp` (its feature tokens make each
//! intrinsic callable without `unsafe` once the feature is known to be present).
//!
//! The tokens are created unchecked in this module: a lane type is only ever produced inside
//! the kernel that [`super::dispatch`] enters after checking the CPU's features, in a function
//! compiled for them (`run_avx512`, `run_avx2`, `run_sse2`).

use super::{Kernel, LaneKernel, Lanes, Mask, Real, UInt};
use core::arch::x86_64::*;
use pulp::core_arch::x86::{Sse, Sse2};
use pulp::x86::{V3, V4};
use std::ops::{Add, AddAssign, BitAnd, BitOr, BitXor, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

// SAFETY (all three): see the module documentation.
const T4: V4 = unsafe { V4::new_unchecked() };
const T3: V3 = unsafe { V3::new_unchecked() };
const SSE: Sse = unsafe { Sse::new_unchecked() };
const SSE2: Sse2 = unsafe { Sse2::new_unchecked() };

/// # Safety
/// The CPU supports the AVX-512 features of pulp's `V4` (F, BW, CD, DQ, VL) and AVX2/FMA.
#[target_feature(
    enable = "avx512f,avx512bw,avx512cd,avx512dq,avx512vl,avx,avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse3,ssse3,sse4.1,sse4.2"
)]
pub(super) unsafe fn run_avx512<K: Kernel>(k: K) -> K::Output {
    k.run::<super::Pair<F32x16>>()
}

/// # Safety
/// The CPU supports AVX2 and FMA (pulp's `V3`).
#[target_feature(enable = "avx,avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse3,ssse3,sse4.1,sse4.2")]
pub(super) unsafe fn run_avx2<K: Kernel>(k: K) -> K::Output {
    k.run::<super::Pair<F32x8>>()
}

/// SSE2 is part of every x86-64 CPU.
pub(super) fn run_sse2<K: Kernel>(k: K) -> K::Output {
    k.run::<super::Pair<F32x4>>()
}

/// [`Real::enter`] at AVX-512.
/// # Safety
/// As `run_avx512`.
#[target_feature(
    enable = "avx512f,avx512bw,avx512cd,avx512dq,avx512vl,avx,avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse3,ssse3,sse4.1,sse4.2"
)]
unsafe fn enter_avx512<K: LaneKernel<F32x16>>(k: K) -> K::Output {
    k.run()
}

/// [`Real::enter`] at AVX2.
/// # Safety
/// As `run_avx2`.
#[target_feature(enable = "avx,avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse3,ssse3,sse4.1,sse4.2")]
unsafe fn enter_avx2<K: LaneKernel<F32x8>>(k: K) -> K::Output {
    k.run()
}

// ---------------------------------------------------------------------------------------------
// Operators shared by the three lane types

macro_rules! binops {
    ($t:ident, $add:expr, $sub:expr, $mul:expr, $div:expr) => {
        impl Add for $t {
            type Output = $t;
            #[inline(always)]
            fn add(self, o: $t) -> $t {
                $t($add(self.0, o.0))
            }
        }
        impl Sub for $t {
            type Output = $t;
            #[inline(always)]
            fn sub(self, o: $t) -> $t {
                $t($sub(self.0, o.0))
            }
        }
        impl Mul for $t {
            type Output = $t;
            #[inline(always)]
            fn mul(self, o: $t) -> $t {
                $t($mul(self.0, o.0))
            }
        }
        impl Div for $t {
            type Output = $t;
            #[inline(always)]
            fn div(self, o: $t) -> $t {
                $t($div(self.0, o.0))
            }
        }
        impl Neg for $t {
            type Output = $t;
            #[inline(always)]
            fn neg(self) -> $t {
                self.flip(<$t as Real>::c(-0.0))
            }
        }
        impl AddAssign for $t {
            #[inline(always)]
            fn add_assign(&mut self, o: $t) {
                *self = *self + o;
            }
        }
        impl SubAssign for $t {
            #[inline(always)]
            fn sub_assign(&mut self, o: $t) {
                *self = *self - o;
            }
        }
        impl MulAssign for $t {
            #[inline(always)]
            fn mul_assign(&mut self, o: $t) {
                *self = *self * o;
            }
        }
        impl DivAssign for $t {
            #[inline(always)]
            fn div_assign(&mut self, o: $t) {
                *self = *self / o;
            }
        }
        impl std::fmt::Debug for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.debug_list().entries((0..<$t as Real>::LANES).map(|i| self.lane(i))).finish()
            }
        }
    };
}

// ---------------------------------------------------------------------------------------------
// AVX-512: sixteen lanes, bit masks

/// Sixteen f32 lanes (AVX-512).
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct F32x16(__m512);

/// A mask of sixteen lanes, one bit each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct M16(u16);

impl BitAnd for M16 {
    type Output = M16;
    #[inline(always)]
    fn bitand(self, o: M16) -> M16 {
        M16(self.0 & o.0)
    }
}
impl BitOr for M16 {
    type Output = M16;
    #[inline(always)]
    fn bitor(self, o: M16) -> M16 {
        M16(self.0 | o.0)
    }
}
impl BitXor for M16 {
    type Output = M16;
    #[inline(always)]
    fn bitxor(self, o: M16) -> M16 {
        M16(self.0 ^ o.0)
    }
}
impl Not for M16 {
    type Output = M16;
    #[inline(always)]
    fn not(self) -> M16 {
        M16(!self.0)
    }
}
impl Mask for M16 {
    const LANES: usize = 16;
    #[inline(always)]
    fn splat(b: bool) -> M16 {
        M16(if b { 0xffff } else { 0 })
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0 != 0
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.0 == 0xffff
    }
    #[inline(always)]
    fn lane(self, i: usize) -> bool {
        self.0 >> i & 1 == 1
    }
}

impl F32x16 {
    #[inline(always)]
    fn cmp<const P: i32>(self, o: F32x16) -> M16 {
        M16(T4.avx512f._mm512_cmp_ps_mask::<P>(self.0, o.0))
    }
    #[inline(always)]
    fn bits(self) -> __m512i {
        T4.avx512f._mm512_castps_si512(self.0)
    }
    #[inline(always)]
    fn from_bits(b: __m512i) -> F32x16 {
        F32x16(T4.avx512f._mm512_castsi512_ps(b))
    }
    /// `self` with the sign bits of `s` toggled.
    #[inline(always)]
    fn flip(self, s: F32x16) -> F32x16 {
        F32x16::from_bits(T4.avx512f._mm512_xor_si512(self.bits(), s.bits()))
    }
    #[inline(always)]
    fn array(self) -> [f32; 16] {
        // SAFETY: same size, every bit pattern valid.
        unsafe { std::mem::transmute(self.0) }
    }
    /// A permute index vector.
    #[inline(always)]
    fn index(i: &[i32; 16]) -> __m512i {
        // SAFETY: 16 readable integers (a constant, which the compiler keeps in a register or
        // its constant pool).
        unsafe { T4.avx512f._mm512_loadu_epi32(i.as_ptr()) }
    }
    /// Three values as rows r0 g0 b0 r1 ... b15 in three registers, each by two two-source
    /// permutes (`ROWS_JOIN`).
    #[inline(always)]
    fn interleave(v: [F32x16; 3]) -> [__m512; 3] {
        // Written out: through `array::map` the permutes stayed calls (a closure is a function
        // of its own, compiled without the level's features, and `map` was not inlined).
        let [a, b, c] = [v[0].0, v[1].0, v[2].0];
        [
            F32x16::permute_3(a, b, c, &ROWS_JOIN[0]),
            F32x16::permute_3(a, b, c, &ROWS_JOIN[1]),
            F32x16::permute_3(a, b, c, &ROWS_JOIN[2]),
        ]
    }
    /// `c` merged into the permute of `a` and `b`: the two permutes of `ROWS_SPLIT` and
    /// `ROWS_JOIN`.
    #[inline(always)]
    fn permute_3(a: __m512, b: __m512, c: __m512, idx: &[[i32; 16]; 2]) -> __m512 {
        let t = T4.avx512f._mm512_permutex2var_ps(a, F32x16::index(&idx[0]), b);
        T4.avx512f._mm512_permutex2var_ps(t, F32x16::index(&idx[1]), c)
    }
}

/// The permute indices that split 16 rows of three, held in three registers r0 r1 r2 (floats
/// 0-15, 16-31, 32-47), into the x, y and z lanes: for component `j`, the first permute takes
/// the floats 3k + j below 32 from r0 and r1, the second keeps them and takes the rest from r2.
const ROWS_SPLIT: [[[i32; 16]; 2]; 3] = [rows_split(0), rows_split(1), rows_split(2)];

const fn rows_split(j: usize) -> [[i32; 16]; 2] {
    let (mut first, mut second) = ([0; 16], [0; 16]);
    let mut k = 0;
    while k < 16 {
        let g = 3 * k + j;
        if g < 32 {
            first[k] = g as i32;
            second[k] = k as i32;
        } else {
            second[k] = (16 + g - 32) as i32;
        }
        k += 1;
    }
    [first, second]
}

/// The inverse: output register `q` holds floats 16q..16q + 16 of the rows; float g is
/// component g % 3 of row g / 3. The first permute takes the x and y values from their two
/// registers, the second keeps them and takes the z values.
const ROWS_JOIN: [[[i32; 16]; 2]; 3] = [rows_join(0), rows_join(1), rows_join(2)];

const fn rows_join(q: usize) -> [[i32; 16]; 2] {
    let (mut first, mut second) = ([0; 16], [0; 16]);
    let mut i = 0;
    while i < 16 {
        let g = 16 * q + i;
        let (row, c) = ((g / 3) as i32, g % 3);
        first[i] = if c == 1 { 16 + row } else { row };
        second[i] = if c == 2 { 16 + row } else { i as i32 };
        i += 1;
    }
    [first, second]
}

binops!(
    F32x16,
    |a, b| T4.avx512f._mm512_add_ps(a, b),
    |a, b| T4.avx512f._mm512_sub_ps(a, b),
    |a, b| T4.avx512f._mm512_mul_ps(a, b),
    |a, b| T4.avx512f._mm512_div_ps(a, b)
);

impl Real for F32x16 {
    type Mask = M16;
    type U = U32x16;
    const LANES: usize = 16;
    const EPSILON: f64 = f32::EPSILON as f64;

    #[inline(always)]
    fn enter<K: LaneKernel<F32x16>>(k: K) -> K::Output {
        // SAFETY: an F32x16 exists only at AVX-512 (the module documentation).
        unsafe { enter_avx512(k) }
    }
    #[inline(always)]
    fn c(v: f64) -> F32x16 {
        F32x16(T4.avx512f._mm512_set1_ps(v as f32))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.array()[i] as f64
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> F32x16 {
        let a: [f32; 16] = std::array::from_fn(|i| f(i) as f32);
        F32x16::load(&a)
    }
    #[inline(always)]
    fn load(s: &[f32]) -> F32x16 {
        let s = &s[..16];
        // SAFETY: 16 readable floats.
        F32x16(unsafe { T4.avx512f._mm512_loadu_ps(s.as_ptr()) })
    }
    #[inline(always)]
    fn store(self, s: &mut [f32]) {
        let s = &mut s[..16];
        // SAFETY: 16 writable floats.
        unsafe { T4.avx512f._mm512_storeu_ps(s.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn load_rows(s: &[f32]) -> [F32x16; 3] {
        let s = &s[..48];
        let [r0, r1, r2] = [F32x16::load(s).0, F32x16::load(&s[16..]).0, F32x16::load(&s[32..]).0];
        [
            F32x16(F32x16::permute_3(r0, r1, r2, &ROWS_SPLIT[0])),
            F32x16(F32x16::permute_3(r0, r1, r2, &ROWS_SPLIT[1])),
            F32x16(F32x16::permute_3(r0, r1, r2, &ROWS_SPLIT[2])),
        ]
    }
    #[inline(always)]
    fn store_rows(v: [F32x16; 3], s: &mut [f32]) {
        let s = &mut s[..48];
        for (k, o) in F32x16::interleave(v).into_iter().enumerate() {
            F32x16(o).store(&mut s[16 * k..16 * k + 16]);
        }
    }
    #[inline(always)]
    fn stream_rows(v: [F32x16; 3], s: &mut [f32]) {
        let s = &mut s[..48];
        let p = s.as_mut_ptr();
        let o = F32x16::interleave(v);
        if (p as usize) % 64 == 0 {
            for (k, o) in o.into_iter().enumerate() {
                // SAFETY: 16 writable floats at a 64-byte aligned address.
                unsafe { T4.avx512f._mm512_stream_ps(p.add(16 * k), o) };
            }
        } else if (p as usize) % 16 == 0 {
            for (k, o) in o.into_iter().enumerate() {
                let quarters = [
                    T4.avx512f._mm512_extractf32x4_ps::<0>(o),
                    T4.avx512f._mm512_extractf32x4_ps::<1>(o),
                    T4.avx512f._mm512_extractf32x4_ps::<2>(o),
                    T4.avx512f._mm512_extractf32x4_ps::<3>(o),
                ];
                for (h, q) in quarters.into_iter().enumerate() {
                    // SAFETY: 4 writable floats at a 16-byte aligned address.
                    unsafe { SSE._mm_stream_ps(p.add(16 * k + 4 * h), q) };
                }
            }
        } else {
            F32x16::store_rows(v, s)
        }
    }
    #[inline(always)]
    fn mul_add(self, a: F32x16, b: F32x16) -> F32x16 {
        F32x16(T4.avx512f._mm512_fmadd_ps(self.0, a.0, b.0))
    }
    #[inline(always)]
    fn sqrt(self) -> F32x16 {
        F32x16(T4.avx512f._mm512_sqrt_ps(self.0))
    }
    #[inline(always)]
    fn abs(self) -> F32x16 {
        F32x16(T4.avx512f._mm512_abs_ps(self.0))
    }
    #[inline(always)]
    fn min(self, o: F32x16) -> F32x16 {
        F32x16(T4.avx512f._mm512_min_ps(self.0, o.0))
    }
    #[inline(always)]
    fn max(self, o: F32x16) -> F32x16 {
        F32x16(T4.avx512f._mm512_max_ps(self.0, o.0))
    }
    #[inline(always)]
    fn floor(self) -> F32x16 {
        F32x16(T4.avx512f._mm512_roundscale_ps::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(self.0))
    }
    #[inline(always)]
    fn copysign(self, sign: F32x16) -> F32x16 {
        let s = T4.avx512f._mm512_and_si512(sign.bits(), T4.avx512f._mm512_set1_epi32(i32::MIN));
        F32x16::from_bits(T4.avx512f._mm512_or_si512(self.abs().bits(), s))
    }
    #[inline(always)]
    fn lt(self, o: F32x16) -> M16 {
        self.cmp::<_CMP_LT_OQ>(o)
    }
    #[inline(always)]
    fn le(self, o: F32x16) -> M16 {
        self.cmp::<_CMP_LE_OQ>(o)
    }
    #[inline(always)]
    fn gt(self, o: F32x16) -> M16 {
        self.cmp::<_CMP_GT_OQ>(o)
    }
    #[inline(always)]
    fn ge(self, o: F32x16) -> M16 {
        self.cmp::<_CMP_GE_OQ>(o)
    }
    #[inline(always)]
    fn eq(self, o: F32x16) -> M16 {
        self.cmp::<_CMP_EQ_OQ>(o)
    }
    #[inline(always)]
    fn is_finite(self) -> M16 {
        self.abs().cmp::<_CMP_LE_OQ>(F32x16::c(f32::MAX as f64))
    }
    #[inline(always)]
    fn is_nan(self) -> M16 {
        self.cmp::<_CMP_UNORD_Q>(self)
    }
    #[inline(always)]
    fn select(m: M16, a: F32x16, b: F32x16) -> F32x16 {
        F32x16(T4.avx512f._mm512_mask_blend_ps(m.0, b.0, a.0))
    }
    #[inline(always)]
    fn gather(table: &[f32], idx: F32x16) -> F32x16 {
        if table.is_empty() {
            return F32x16::zero();
        }
        let hi = F32x16::c((table.len() - 1) as f64);
        // max(idx, 0) maps NaN to 0; the clamp keeps every index inside the table.
        let i = T4.avx512f._mm512_cvttps_epi32(idx.max(F32x16::zero()).min(hi).0);
        // SAFETY: every index lies in [0, len); the table is at most 2^24 long (f32 indices).
        F32x16(unsafe { T4.avx512f._mm512_i32gather_ps::<4>(i, table.as_ptr()) })
    }
    #[inline(always)]
    fn gather_u(table: &[f32], idx: U32x16) -> F32x16 {
        if table.is_empty() {
            return F32x16::zero();
        }
        let i = idx.min(U32x16::splat(gather_hi(table.len())));
        // SAFETY: every index lies in [0, len) and below 2^31.
        F32x16(unsafe { T4.avx512f._mm512_i32gather_ps::<4>(i.0, table.as_ptr()) })
    }
    #[inline(always)]
    fn from_u(u: U32x16) -> F32x16 {
        F32x16(T4.avx512f._mm512_cvtepu32_ps(u.0))
    }
    #[inline(always)]
    fn to_u(self) -> U32x16 {
        U32x16(T4.avx512f._mm512_cvttps_epu32(self.max(F32x16::zero()).0))
    }
    #[inline(always)]
    fn unit(u: U32x16) -> F32x16 {
        F32x16::from_u(u.shr(8)) * F32x16::c(1.0 / 16_777_216.0)
    }
    elementary!();
}

impl Lanes for F32x16 {
    #[inline(always)]
    fn round(self) -> F32x16 {
        F32x16(T4.avx512f._mm512_roundscale_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(self.0))
    }
    #[inline(always)]
    fn exp2i(n: F32x16) -> F32x16 {
        let i = T4.avx512f._mm512_cvttps_epi32(n.0);
        let e = T4.avx512f._mm512_add_epi32(i, T4.avx512f._mm512_set1_epi32(127));
        F32x16::from_bits(T4.avx512f._mm512_slli_epi32::<23>(e))
    }
    #[inline(always)]
    fn frexp(self) -> (F32x16, F32x16) {
        let b = self.bits();
        let e = T4.avx512f._mm512_srli_epi32::<23>(b);
        let e = T4.avx512f._mm512_sub_epi32(e, T4.avx512f._mm512_set1_epi32(127));
        let m = T4.avx512f._mm512_or_si512(
            T4.avx512f._mm512_and_si512(b, T4.avx512f._mm512_set1_epi32(0x007f_ffff)),
            T4.avx512f._mm512_set1_epi32(0x3f80_0000),
        );
        (F32x16::from_bits(m), F32x16(T4.avx512f._mm512_cvtepi32_ps(e)))
    }
}

// ---------------------------------------------------------------------------------------------
// AVX2 and SSE2: vector masks

macro_rules! vector_mask {
    ($m:ident, $lanes:expr, $v:ty, $and:expr, $or:expr, $xor:expr, $movemask:expr, $ones:expr, $zero:expr, $full:expr) => {
        #[derive(Clone, Copy)]
        #[repr(transparent)]
        pub struct $m($v);
        impl BitAnd for $m {
            type Output = $m;
            #[inline(always)]
            fn bitand(self, o: $m) -> $m {
                $m($and(self.0, o.0))
            }
        }
        impl BitOr for $m {
            type Output = $m;
            #[inline(always)]
            fn bitor(self, o: $m) -> $m {
                $m($or(self.0, o.0))
            }
        }
        impl BitXor for $m {
            type Output = $m;
            #[inline(always)]
            fn bitxor(self, o: $m) -> $m {
                $m($xor(self.0, o.0))
            }
        }
        impl Not for $m {
            type Output = $m;
            #[inline(always)]
            fn not(self) -> $m {
                $m($xor(self.0, $ones()))
            }
        }
        impl std::fmt::Debug for $m {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{:#b}", $movemask(self.0))
            }
        }
        impl Mask for $m {
            const LANES: usize = $lanes;
            #[inline(always)]
            fn splat(b: bool) -> $m {
                $m(if b { $ones() } else { $zero() })
            }
            #[inline(always)]
            fn any(self) -> bool {
                $movemask(self.0) != 0
            }
            #[inline(always)]
            fn all(self) -> bool {
                $movemask(self.0) == $full
            }
            #[inline(always)]
            fn lane(self, i: usize) -> bool {
                $movemask(self.0) >> i & 1 == 1
            }
        }
    };
}

/// Eight f32 lanes (AVX2 and FMA).
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct F32x8(__m256);

vector_mask!(
    M8,
    8,
    __m256,
    |a, b| T3.avx._mm256_and_ps(a, b),
    |a, b| T3.avx._mm256_or_ps(a, b),
    |a, b| T3.avx._mm256_xor_ps(a, b),
    |a| T3.avx._mm256_movemask_ps(a),
    || T3.avx._mm256_castsi256_ps(T3.avx._mm256_set1_epi32(-1)),
    || T3.avx._mm256_setzero_ps(),
    0xff
);

impl F32x8 {
    /// Three values as rows: r0 g0 b0 r1 g1 b1 r2 g2, b2 r3 ... r5, g5 b5 ... b7. In-lane
    /// shuffles build the 4-row blocks r0 g0 b0 r1 | g1 b1 r2 g2 | b2 r3 g3 b3 of rows 0-3 in
    /// the low halves and of rows 4-7 in the high halves; three half swaps put them in order.
    #[inline(always)]
    fn interleave(v: [F32x8; 3]) -> [__m256; 3] {
        let [a, b, c] = v.map(|x| x.0);
        let ab01 = T3.avx._mm256_unpacklo_ps(a, b); // a0 b0 a1 b1
        let ab23 = T3.avx._mm256_unpackhi_ps(a, b); // a2 b2 a3 b3
        let ca = T3.avx._mm256_shuffle_ps::<0b10_10_00_00>(c, ab01); // c0 c0 a1 a1
        let q0 = T3.avx._mm256_shuffle_ps::<0b10_00_01_00>(ab01, ca); // a0 b0 c0 a1
        let bc = T3.avx._mm256_shuffle_ps::<0b01_01_11_11>(ab01, c); // b1 b1 c1 c1
        let q1 = T3.avx._mm256_shuffle_ps::<0b01_00_10_00>(bc, ab23); // b1 c1 a2 b2
        let ca3 = T3.avx._mm256_shuffle_ps::<0b10_10_10_10>(c, ab23); // c2 c2 a3 a3
        let bc3 = T3.avx._mm256_shuffle_ps::<0b11_11_11_11>(ab23, c); // b3 b3 c3 c3
        let q2 = T3.avx._mm256_shuffle_ps::<0b10_00_10_00>(ca3, bc3); // c2 a3 b3 c3
        [
            T3.avx._mm256_permute2f128_ps::<0x20>(q0, q1),
            T3.avx._mm256_permute2f128_ps::<0x30>(q2, q0),
            T3.avx._mm256_permute2f128_ps::<0x31>(q1, q2),
        ]
    }
    #[inline(always)]
    fn cmp<const P: i32>(self, o: F32x8) -> M8 {
        M8(T3.avx._mm256_cmp_ps::<P>(self.0, o.0))
    }
    #[inline(always)]
    fn bits(self) -> __m256i {
        T3.avx._mm256_castps_si256(self.0)
    }
    #[inline(always)]
    fn from_bits(b: __m256i) -> F32x8 {
        F32x8(T3.avx._mm256_castsi256_ps(b))
    }
    #[inline(always)]
    fn flip(self, s: F32x8) -> F32x8 {
        F32x8(T3.avx._mm256_xor_ps(self.0, s.0))
    }
    #[inline(always)]
    fn array(self) -> [f32; 8] {
        // SAFETY: same size, every bit pattern valid.
        unsafe { std::mem::transmute(self.0) }
    }
}

binops!(
    F32x8,
    |a, b| T3.avx._mm256_add_ps(a, b),
    |a, b| T3.avx._mm256_sub_ps(a, b),
    |a, b| T3.avx._mm256_mul_ps(a, b),
    |a, b| T3.avx._mm256_div_ps(a, b)
);

impl Real for F32x8 {
    type Mask = M8;
    type U = U32x8;
    const LANES: usize = 8;
    const EPSILON: f64 = f32::EPSILON as f64;

    #[inline(always)]
    fn enter<K: LaneKernel<F32x8>>(k: K) -> K::Output {
        // SAFETY: an F32x8 exists only at AVX2 and FMA (the module documentation).
        unsafe { enter_avx2(k) }
    }
    #[inline(always)]
    fn c(v: f64) -> F32x8 {
        F32x8(T3.avx._mm256_set1_ps(v as f32))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.array()[i] as f64
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> F32x8 {
        let a: [f32; 8] = std::array::from_fn(|i| f(i) as f32);
        F32x8::load(&a)
    }
    #[inline(always)]
    fn load(s: &[f32]) -> F32x8 {
        let s = &s[..8];
        // SAFETY: 8 readable floats.
        F32x8(unsafe { T3.avx._mm256_loadu_ps(s.as_ptr()) })
    }
    #[inline(always)]
    fn store(self, s: &mut [f32]) {
        let s = &mut s[..8];
        // SAFETY: 8 writable floats.
        unsafe { T3.avx._mm256_storeu_ps(s.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn load_rows(s: &[f32]) -> [F32x8; 3] {
        let s = &s[..24];
        // Rows 0-3 go to the low halves and rows 4-7 to the high halves of m0 = x0 y0 z0 x1,
        // m1 = y1 z1 x2 y2, m2 = z2 x3 y3 z3; five in-lane shuffles then split them (cross-lane
        // permutes took nine, and six blends).
        let pair = |k: usize| {
            // SAFETY: floats 4k..4k + 4 and 4k + 12..4k + 16 of the 24 (k <= 2).
            let (lo, hi) =
                unsafe { (SSE._mm_loadu_ps(s.as_ptr().add(4 * k)), SSE._mm_loadu_ps(s.as_ptr().add(4 * k + 12))) };
            T3.avx._mm256_insertf128_ps::<1>(T3.avx._mm256_castps128_ps256(lo), hi)
        };
        let (m0, m1, m2) = (pair(0), pair(1), pair(2));
        let xy = T3.avx._mm256_shuffle_ps::<0b10_01_11_10>(m1, m2); // x2 y2 x3 y3
        let yz = T3.avx._mm256_shuffle_ps::<0b01_00_10_01>(m0, m1); // y0 z0 y1 z1
        [
            F32x8(T3.avx._mm256_shuffle_ps::<0b10_00_11_00>(m0, xy)),
            F32x8(T3.avx._mm256_shuffle_ps::<0b11_01_10_00>(yz, xy)),
            F32x8(T3.avx._mm256_shuffle_ps::<0b11_00_11_01>(yz, m2)),
        ]
    }
    #[inline(always)]
    fn store_rows(v: [F32x8; 3], s: &mut [f32]) {
        let s = &mut s[..24];
        for (k, o) in F32x8::interleave(v).into_iter().enumerate() {
            F32x8(o).store(&mut s[8 * k..8 * k + 8]);
        }
    }
    #[inline(always)]
    fn stream_rows(v: [F32x8; 3], s: &mut [f32]) {
        let s = &mut s[..24];
        let p = s.as_mut_ptr();
        let o = F32x8::interleave(v);
        if (p as usize) % 32 == 0 {
            for (k, o) in o.into_iter().enumerate() {
                // SAFETY: 8 writable floats at a 32-byte aligned address.
                unsafe { T3.avx._mm256_stream_ps(p.add(8 * k), o) };
            }
        } else if (p as usize) % 16 == 0 {
            for (k, o) in o.into_iter().enumerate() {
                // SAFETY: 2 x 4 writable floats at 16-byte aligned addresses.
                unsafe {
                    SSE._mm_stream_ps(p.add(8 * k), T3.avx._mm256_castps256_ps128(o));
                    SSE._mm_stream_ps(p.add(8 * k + 4), T3.avx._mm256_extractf128_ps::<1>(o));
                }
            }
        } else {
            F32x8::store_rows(v, s)
        }
    }
    #[inline(always)]
    fn mul_add(self, a: F32x8, b: F32x8) -> F32x8 {
        F32x8(T3.fma._mm256_fmadd_ps(self.0, a.0, b.0))
    }
    #[inline(always)]
    fn sqrt(self) -> F32x8 {
        F32x8(T3.avx._mm256_sqrt_ps(self.0))
    }
    #[inline(always)]
    fn abs(self) -> F32x8 {
        F32x8(T3.avx._mm256_andnot_ps(T3.avx._mm256_set1_ps(-0.0), self.0))
    }
    #[inline(always)]
    fn min(self, o: F32x8) -> F32x8 {
        F32x8(T3.avx._mm256_min_ps(self.0, o.0))
    }
    #[inline(always)]
    fn max(self, o: F32x8) -> F32x8 {
        F32x8(T3.avx._mm256_max_ps(self.0, o.0))
    }
    #[inline(always)]
    fn floor(self) -> F32x8 {
        F32x8(T3.avx._mm256_floor_ps(self.0))
    }
    #[inline(always)]
    fn copysign(self, sign: F32x8) -> F32x8 {
        let m = T3.avx._mm256_set1_ps(-0.0);
        F32x8(T3.avx._mm256_or_ps(T3.avx._mm256_andnot_ps(m, self.0), T3.avx._mm256_and_ps(m, sign.0)))
    }
    #[inline(always)]
    fn lt(self, o: F32x8) -> M8 {
        self.cmp::<_CMP_LT_OQ>(o)
    }
    #[inline(always)]
    fn le(self, o: F32x8) -> M8 {
        self.cmp::<_CMP_LE_OQ>(o)
    }
    #[inline(always)]
    fn gt(self, o: F32x8) -> M8 {
        self.cmp::<_CMP_GT_OQ>(o)
    }
    #[inline(always)]
    fn ge(self, o: F32x8) -> M8 {
        self.cmp::<_CMP_GE_OQ>(o)
    }
    #[inline(always)]
    fn eq(self, o: F32x8) -> M8 {
        self.cmp::<_CMP_EQ_OQ>(o)
    }
    #[inline(always)]
    fn is_finite(self) -> M8 {
        self.abs().cmp::<_CMP_LE_OQ>(F32x8::c(f32::MAX as f64))
    }
    #[inline(always)]
    fn is_nan(self) -> M8 {
        self.cmp::<_CMP_UNORD_Q>(self)
    }
    #[inline(always)]
    fn select(m: M8, a: F32x8, b: F32x8) -> F32x8 {
        F32x8(T3.avx._mm256_blendv_ps(b.0, a.0, m.0))
    }
    #[inline(always)]
    fn gather(table: &[f32], idx: F32x8) -> F32x8 {
        if table.is_empty() {
            return F32x8::zero();
        }
        let hi = F32x8::c((table.len() - 1) as f64);
        let i = T3.avx._mm256_cvttps_epi32(idx.max(F32x8::zero()).min(hi).0);
        // SAFETY: every index lies in [0, len).
        F32x8(unsafe { T3.avx2._mm256_i32gather_ps::<4>(table.as_ptr(), i) })
    }
    #[inline(always)]
    fn gather_u(table: &[f32], idx: U32x8) -> F32x8 {
        if table.is_empty() {
            return F32x8::zero();
        }
        let i = idx.min(U32x8::splat(gather_hi(table.len())));
        // SAFETY: every index lies in [0, len) and below 2^31.
        F32x8(unsafe { T3.avx2._mm256_i32gather_ps::<4>(table.as_ptr(), i.0) })
    }
    #[inline(always)]
    fn from_u(u: U32x8) -> F32x8 {
        // Signed conversion: lanes below 2^31.
        F32x8(T3.avx._mm256_cvtepi32_ps(u.0))
    }
    #[inline(always)]
    fn to_u(self) -> U32x8 {
        U32x8(T3.avx._mm256_cvttps_epi32(self.max(F32x8::zero()).0))
    }
    #[inline(always)]
    fn unit(u: U32x8) -> F32x8 {
        F32x8::from_u(u.shr(8)) * F32x8::c(1.0 / 16_777_216.0)
    }
    elementary!();
}

impl Lanes for F32x8 {
    #[inline(always)]
    fn round(self) -> F32x8 {
        F32x8(T3.avx._mm256_round_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(self.0))
    }
    #[inline(always)]
    fn exp2i(n: F32x8) -> F32x8 {
        let i = T3.avx._mm256_cvttps_epi32(n.0);
        let e = T3.avx2._mm256_add_epi32(i, T3.avx._mm256_set1_epi32(127));
        F32x8::from_bits(T3.avx2._mm256_slli_epi32::<23>(e))
    }
    #[inline(always)]
    fn frexp(self) -> (F32x8, F32x8) {
        let b = self.bits();
        let e = T3.avx2._mm256_sub_epi32(T3.avx2._mm256_srli_epi32::<23>(b), T3.avx._mm256_set1_epi32(127));
        let m = T3.avx2._mm256_or_si256(
            T3.avx2._mm256_and_si256(b, T3.avx._mm256_set1_epi32(0x007f_ffff)),
            T3.avx._mm256_set1_epi32(0x3f80_0000),
        );
        (F32x8::from_bits(m), F32x8(T3.avx._mm256_cvtepi32_ps(e)))
    }
}

/// Four f32 lanes (SSE2).
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct F32x4(__m128);

vector_mask!(
    M4,
    4,
    __m128,
    |a, b| SSE._mm_and_ps(a, b),
    |a, b| SSE._mm_or_ps(a, b),
    |a, b| SSE._mm_xor_ps(a, b),
    |a| SSE._mm_movemask_ps(a),
    || SSE2._mm_castsi128_ps(SSE2._mm_set1_epi32(-1)),
    || SSE._mm_setzero_ps(),
    0xf
);

impl F32x4 {
    /// Three values as rows: r0 g0 b0 r1 | g1 b1 r2 g2 | b2 r3 g3 b3 (the shuffles of
    /// `F32x8::interleave` on one 4-row block).
    #[inline(always)]
    fn interleave(v: [F32x4; 3]) -> [__m128; 3] {
        let [a, b, c] = v.map(|x| x.0);
        let ab01 = SSE._mm_unpacklo_ps(a, b);
        let ab23 = SSE._mm_unpackhi_ps(a, b);
        let ca = SSE._mm_shuffle_ps::<0b10_10_00_00>(c, ab01);
        let bc = SSE._mm_shuffle_ps::<0b01_01_11_11>(ab01, c);
        let ca3 = SSE._mm_shuffle_ps::<0b10_10_10_10>(c, ab23);
        let bc3 = SSE._mm_shuffle_ps::<0b11_11_11_11>(ab23, c);
        [
            SSE._mm_shuffle_ps::<0b10_00_01_00>(ab01, ca),
            SSE._mm_shuffle_ps::<0b01_00_10_00>(bc, ab23),
            SSE._mm_shuffle_ps::<0b10_00_10_00>(ca3, bc3),
        ]
    }
    #[inline(always)]
    fn bits(self) -> __m128i {
        SSE2._mm_castps_si128(self.0)
    }
    #[inline(always)]
    fn from_bits(b: __m128i) -> F32x4 {
        F32x4(SSE2._mm_castsi128_ps(b))
    }
    #[inline(always)]
    fn flip(self, s: F32x4) -> F32x4 {
        F32x4(SSE._mm_xor_ps(self.0, s.0))
    }
    #[inline(always)]
    fn array(self) -> [f32; 4] {
        // SAFETY: same size, every bit pattern valid.
        unsafe { std::mem::transmute(self.0) }
    }
    /// The lanes converted to integers and back, rounding as `cvt` does (truncating or to
    /// nearest); lanes of magnitude 2^23 or more are integers already and kept.
    #[inline(always)]
    fn integral(self, rounded: __m128i) -> F32x4 {
        let r = F32x4(SSE2._mm_cvtepi32_ps(rounded));
        F32x4::select(self.abs().lt(F32x4::c(8_388_608.0)), r, self)
    }
}

binops!(F32x4, |a, b| SSE._mm_add_ps(a, b), |a, b| SSE._mm_sub_ps(a, b), |a, b| SSE._mm_mul_ps(a, b), |a, b| SSE
    ._mm_div_ps(a, b));

impl Real for F32x4 {
    type Mask = M4;
    type U = U32x4;
    const LANES: usize = 4;
    const EPSILON: f64 = f32::EPSILON as f64;

    #[inline(always)]
    fn c(v: f64) -> F32x4 {
        F32x4(SSE._mm_set1_ps(v as f32))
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
        F32x4(unsafe { SSE._mm_loadu_ps(s.as_ptr()) })
    }
    #[inline(always)]
    fn store(self, s: &mut [f32]) {
        let s = &mut s[..4];
        // SAFETY: 4 writable floats.
        unsafe { SSE._mm_storeu_ps(s.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn load_rows(s: &[f32]) -> [F32x4; 3] {
        let s = &s[..12];
        // m0 = x0 y0 z0 x1, m1 = y1 z1 x2 y2, m2 = z2 x3 y3 z3, split by five shuffles (the
        // AVX2 level's, on one 4-row block).
        // SAFETY: 12 readable floats.
        let [m0, m1, m2] = std::array::from_fn(|k| unsafe { SSE._mm_loadu_ps(s.as_ptr().add(4 * k)) });
        let xy = SSE._mm_shuffle_ps::<0b10_01_11_10>(m1, m2); // x2 y2 x3 y3
        let yz = SSE._mm_shuffle_ps::<0b01_00_10_01>(m0, m1); // y0 z0 y1 z1
        [
            F32x4(SSE._mm_shuffle_ps::<0b10_00_11_00>(m0, xy)),
            F32x4(SSE._mm_shuffle_ps::<0b11_01_10_00>(yz, xy)),
            F32x4(SSE._mm_shuffle_ps::<0b11_00_11_01>(yz, m2)),
        ]
    }
    #[inline(always)]
    fn store_rows(v: [F32x4; 3], s: &mut [f32]) {
        let s = &mut s[..12];
        for (k, o) in F32x4::interleave(v).into_iter().enumerate() {
            F32x4(o).store(&mut s[4 * k..4 * k + 4]);
        }
    }
    #[inline(always)]
    fn stream_rows(v: [F32x4; 3], s: &mut [f32]) {
        let s = &mut s[..12];
        let p = s.as_mut_ptr();
        if (p as usize) % 16 != 0 {
            return F32x4::store_rows(v, s);
        }
        for (k, o) in F32x4::interleave(v).into_iter().enumerate() {
            // SAFETY: 4 writable floats at a 16-byte aligned address.
            unsafe { SSE._mm_stream_ps(p.add(4 * k), o) };
        }
    }
    #[inline(always)]
    fn mul_add(self, a: F32x4, b: F32x4) -> F32x4 {
        // No FMA at this level: a separately rounded product and sum.
        self * a + b
    }
    #[inline(always)]
    fn sqrt(self) -> F32x4 {
        F32x4(SSE._mm_sqrt_ps(self.0))
    }
    #[inline(always)]
    fn abs(self) -> F32x4 {
        F32x4(SSE._mm_andnot_ps(SSE._mm_set1_ps(-0.0), self.0))
    }
    #[inline(always)]
    fn min(self, o: F32x4) -> F32x4 {
        F32x4(SSE._mm_min_ps(self.0, o.0))
    }
    #[inline(always)]
    fn max(self, o: F32x4) -> F32x4 {
        F32x4(SSE._mm_max_ps(self.0, o.0))
    }
    #[inline(always)]
    fn floor(self) -> F32x4 {
        // SSE2 has no rounding instruction: truncate, then step down where that rounded up.
        let t = self.integral(SSE2._mm_cvttps_epi32(self.0));
        t - F32x4::one().keep(t.gt(self))
    }
    #[inline(always)]
    fn copysign(self, sign: F32x4) -> F32x4 {
        let m = SSE._mm_set1_ps(-0.0);
        F32x4(SSE._mm_or_ps(SSE._mm_andnot_ps(m, self.0), SSE._mm_and_ps(m, sign.0)))
    }
    #[inline(always)]
    fn lt(self, o: F32x4) -> M4 {
        M4(SSE._mm_cmplt_ps(self.0, o.0))
    }
    #[inline(always)]
    fn le(self, o: F32x4) -> M4 {
        M4(SSE._mm_cmple_ps(self.0, o.0))
    }
    #[inline(always)]
    fn gt(self, o: F32x4) -> M4 {
        M4(SSE._mm_cmpgt_ps(self.0, o.0))
    }
    #[inline(always)]
    fn ge(self, o: F32x4) -> M4 {
        M4(SSE._mm_cmpge_ps(self.0, o.0))
    }
    #[inline(always)]
    fn eq(self, o: F32x4) -> M4 {
        M4(SSE._mm_cmpeq_ps(self.0, o.0))
    }
    #[inline(always)]
    fn is_finite(self) -> M4 {
        M4(SSE._mm_cmple_ps(self.abs().0, SSE._mm_set1_ps(f32::MAX)))
    }
    #[inline(always)]
    fn is_nan(self) -> M4 {
        M4(SSE._mm_cmpunord_ps(self.0, self.0))
    }
    #[inline(always)]
    fn select(m: M4, a: F32x4, b: F32x4) -> F32x4 {
        F32x4(SSE._mm_or_ps(SSE._mm_and_ps(m.0, a.0), SSE._mm_andnot_ps(m.0, b.0)))
    }
    #[inline(always)]
    fn gather(table: &[f32], idx: F32x4) -> F32x4 {
        let a = idx.array();
        let n = table.len();
        let at = |v: f32| if n == 0 { 0.0 } else { table[(v.max(0.0) as usize).min(n - 1)] };
        F32x4(SSE._mm_set_ps(at(a[3]), at(a[2]), at(a[1]), at(a[0])))
    }
    #[inline(always)]
    fn gather_u(table: &[f32], idx: U32x4) -> F32x4 {
        let n = table.len();
        if n == 0 {
            return F32x4::zero();
        }
        let i = idx.min(U32x4::splat(gather_hi(n))).array();
        F32x4(SSE._mm_set_ps(table[i[3] as usize], table[i[2] as usize], table[i[1] as usize], table[i[0] as usize]))
    }
    #[inline(always)]
    fn from_u(u: U32x4) -> F32x4 {
        // Signed conversion: lanes below 2^31.
        F32x4(SSE2._mm_cvtepi32_ps(u.0))
    }
    #[inline(always)]
    fn to_u(self) -> U32x4 {
        U32x4(SSE2._mm_cvttps_epi32(self.max(F32x4::zero()).0))
    }
    #[inline(always)]
    fn unit(u: U32x4) -> F32x4 {
        F32x4::from_u(u.shr(8)) * F32x4::c(1.0 / 16_777_216.0)
    }
    elementary!();
}

impl Lanes for F32x4 {
    #[inline(always)]
    fn round(self) -> F32x4 {
        // cvtps2dq rounds to nearest even in the default rounding mode.
        self.integral(SSE2._mm_cvtps_epi32(self.0))
    }
    #[inline(always)]
    fn exp2i(n: F32x4) -> F32x4 {
        let i = SSE2._mm_cvttps_epi32(n.0);
        let e = SSE2._mm_add_epi32(i, SSE2._mm_set1_epi32(127));
        F32x4::from_bits(SSE2._mm_slli_epi32::<23>(e))
    }
    #[inline(always)]
    fn frexp(self) -> (F32x4, F32x4) {
        let b = self.bits();
        let e = SSE2._mm_sub_epi32(SSE2._mm_srli_epi32::<23>(b), SSE2._mm_set1_epi32(127));
        let m = SSE2
            ._mm_or_si128(SSE2._mm_and_si128(b, SSE2._mm_set1_epi32(0x007f_ffff)), SSE2._mm_set1_epi32(0x3f80_0000));
        (F32x4::from_bits(m), F32x4(SSE2._mm_cvtepi32_ps(e)))
    }
}

// ---------------------------------------------------------------------------------------------
// Unsigned 32-bit integer lanes

/// The largest index a gather may use in a table of `len` (> 0) entries: the intrinsics take
/// signed 32-bit offsets.
#[inline(always)]
fn gather_hi(len: usize) -> u32 {
    (len - 1).min(i32::MAX as usize) as u32
}

/// Bytes of each 32-bit lane in reverse order, for `pshufb` (the same in every 128-bit lane).
const BSWAP32: [u32; 4] = [0x0001_0203, 0x0405_0607, 0x0809_0a0b, 0x0c0d_0e0f];
/// The 16 nibbles bit-reversed, as a `pshufb` table.
const NIBBLE_REV: [u32; 4] = [0x0c04_0800, 0x0e06_0a02, 0x0d05_0901, 0x0f07_0b03];

macro_rules! int_bitops {
    ($t:ident, $n:literal, $and:expr, $or:expr, $xor:expr, $ones:expr) => {
        impl BitAnd for $t {
            type Output = $t;
            #[inline(always)]
            fn bitand(self, o: $t) -> $t {
                $t($and(self.0, o.0))
            }
        }
        impl BitOr for $t {
            type Output = $t;
            #[inline(always)]
            fn bitor(self, o: $t) -> $t {
                $t($or(self.0, o.0))
            }
        }
        impl BitXor for $t {
            type Output = $t;
            #[inline(always)]
            fn bitxor(self, o: $t) -> $t {
                $t($xor(self.0, o.0))
            }
        }
        impl Not for $t {
            type Output = $t;
            #[inline(always)]
            fn not(self) -> $t {
                $t($xor(self.0, $ones()))
            }
        }
        impl std::fmt::Debug for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.debug_list().entries(self.array()).finish()
            }
        }
        impl $t {
            #[inline(always)]
            fn array(self) -> [u32; $n] {
                // SAFETY: same size, every bit pattern valid.
                unsafe { std::mem::transmute(self.0) }
            }
        }
    };
}

/// Sixteen u32 lanes (AVX-512).
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct U32x16(__m512i);

int_bitops!(
    U32x16,
    16,
    |a, b| T4.avx512f._mm512_and_si512(a, b),
    |a, b| T4.avx512f._mm512_or_si512(a, b),
    |a, b| T4.avx512f._mm512_xor_si512(a, b),
    || T4.avx512f._mm512_set1_epi32(-1)
);

impl UInt for U32x16 {
    type Mask = M16;
    const LANES: usize = 16;
    #[inline(always)]
    fn splat(v: u32) -> U32x16 {
        U32x16(T4.avx512f._mm512_set1_epi32(v as i32))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> u32 {
        self.array()[i]
    }
    #[inline(always)]
    fn iota() -> U32x16 {
        U32x16::load(&[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15])
    }
    #[inline(always)]
    fn load(s: &[u32]) -> U32x16 {
        let s = &s[..16];
        // SAFETY: 16 readable values.
        U32x16(unsafe { T4.avx512f._mm512_loadu_epi32(s.as_ptr() as *const i32) })
    }
    #[inline(always)]
    fn wrapping_add(self, o: U32x16) -> U32x16 {
        U32x16(T4.avx512f._mm512_add_epi32(self.0, o.0))
    }
    #[inline(always)]
    fn wrapping_sub(self, o: U32x16) -> U32x16 {
        U32x16(T4.avx512f._mm512_sub_epi32(self.0, o.0))
    }
    #[inline(always)]
    fn wrapping_mul(self, o: U32x16) -> U32x16 {
        U32x16(T4.avx512f._mm512_mullo_epi32(self.0, o.0))
    }
    #[inline(always)]
    fn shr(self, n: u32) -> U32x16 {
        U32x16(T4.avx512f._mm512_srl_epi32(self.0, T4.sse2._mm_cvtsi32_si128((n & 31) as i32)))
    }
    #[inline(always)]
    fn shl(self, n: u32) -> U32x16 {
        U32x16(T4.avx512f._mm512_sll_epi32(self.0, T4.sse2._mm_cvtsi32_si128((n & 31) as i32)))
    }
    #[inline(always)]
    fn eq(self, o: U32x16) -> M16 {
        M16(T4.avx512f._mm512_cmpeq_epu32_mask(self.0, o.0))
    }
    #[inline(always)]
    fn lt(self, o: U32x16) -> M16 {
        M16(T4.avx512f._mm512_cmplt_epu32_mask(self.0, o.0))
    }
    #[inline(always)]
    fn min(self, o: U32x16) -> U32x16 {
        U32x16(T4.avx512f._mm512_min_epu32(self.0, o.0))
    }
    #[inline(always)]
    fn select(m: M16, a: U32x16, b: U32x16) -> U32x16 {
        U32x16(T4.avx512f._mm512_mask_blend_epi32(m.0, b.0, a.0))
    }
    #[inline(always)]
    fn gather(table: &[u32], idx: U32x16) -> U32x16 {
        if table.is_empty() {
            return U32x16::splat(0);
        }
        let i = idx.min(U32x16::splat(gather_hi(table.len())));
        // SAFETY: every index lies in [0, len) and below 2^31.
        U32x16(unsafe { T4.avx512f._mm512_i32gather_epi32::<4>(i.0, table.as_ptr() as *const i32) })
    }
    #[inline(always)]
    fn mul_hi(self, o: U32x16) -> U32x16 {
        // Even lanes' 64-bit products, and odd lanes' (their high halves already in place).
        let even = T4.avx512f._mm512_mul_epu32(self.0, o.0);
        let odd = T4
            .avx512f
            ._mm512_mul_epu32(T4.avx512f._mm512_srli_epi64::<32>(self.0), T4.avx512f._mm512_srli_epi64::<32>(o.0));
        U32x16(T4.avx512f._mm512_mask_blend_epi32(0xaaaa, T4.avx512f._mm512_srli_epi64::<32>(even), odd))
    }
    #[inline(always)]
    fn reverse_bits(self) -> U32x16 {
        // Bytes reversed, then each byte's two nibbles looked up in a table of reversed nibbles
        // and exchanged.
        let b = T4.avx512bw._mm512_shuffle_epi8(self.0, U32x16::quad(BSWAP32).0);
        let lut = U32x16::quad(NIBBLE_REV).0;
        let lo = U32x16(b) & U32x16::splat(0x0f0f_0f0f);
        let hi = U32x16(b).shr(4) & U32x16::splat(0x0f0f_0f0f);
        let rl = U32x16(T4.avx512bw._mm512_shuffle_epi8(lut, lo.0));
        let rh = U32x16(T4.avx512bw._mm512_shuffle_epi8(lut, hi.0));
        rl.shl(4) | rh
    }
}

impl U32x16 {
    /// Four values repeated in every 128-bit lane.
    #[inline(always)]
    fn quad(q: [u32; 4]) -> U32x16 {
        U32x16(T4.avx512f._mm512_set4_epi32(q[3] as i32, q[2] as i32, q[1] as i32, q[0] as i32))
    }
}

/// Eight u32 lanes (AVX2).
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct U32x8(__m256i);

int_bitops!(
    U32x8,
    8,
    |a, b| T3.avx2._mm256_and_si256(a, b),
    |a, b| T3.avx2._mm256_or_si256(a, b),
    |a, b| T3.avx2._mm256_xor_si256(a, b),
    || T3.avx._mm256_set1_epi32(-1)
);

impl UInt for U32x8 {
    type Mask = M8;
    const LANES: usize = 8;
    #[inline(always)]
    fn splat(v: u32) -> U32x8 {
        U32x8(T3.avx._mm256_set1_epi32(v as i32))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> u32 {
        self.array()[i]
    }
    #[inline(always)]
    fn iota() -> U32x8 {
        U32x8::load(&[0, 1, 2, 3, 4, 5, 6, 7])
    }
    #[inline(always)]
    fn load(s: &[u32]) -> U32x8 {
        let s = &s[..8];
        // SAFETY: 8 readable values.
        U32x8(unsafe { T3.avx._mm256_loadu_si256(s.as_ptr() as *const __m256i) })
    }
    #[inline(always)]
    fn wrapping_add(self, o: U32x8) -> U32x8 {
        U32x8(T3.avx2._mm256_add_epi32(self.0, o.0))
    }
    #[inline(always)]
    fn wrapping_sub(self, o: U32x8) -> U32x8 {
        U32x8(T3.avx2._mm256_sub_epi32(self.0, o.0))
    }
    #[inline(always)]
    fn wrapping_mul(self, o: U32x8) -> U32x8 {
        U32x8(T3.avx2._mm256_mullo_epi32(self.0, o.0))
    }
    #[inline(always)]
    fn shr(self, n: u32) -> U32x8 {
        U32x8(T3.avx2._mm256_srl_epi32(self.0, T3.sse2._mm_cvtsi32_si128((n & 31) as i32)))
    }
    #[inline(always)]
    fn shl(self, n: u32) -> U32x8 {
        U32x8(T3.avx2._mm256_sll_epi32(self.0, T3.sse2._mm_cvtsi32_si128((n & 31) as i32)))
    }
    #[inline(always)]
    fn eq(self, o: U32x8) -> M8 {
        M8(T3.avx._mm256_castsi256_ps(T3.avx2._mm256_cmpeq_epi32(self.0, o.0)))
    }
    #[inline(always)]
    fn lt(self, o: U32x8) -> M8 {
        // Unsigned order as the signed order of the values with their top bits flipped.
        let f = U32x8::splat(0x8000_0000);
        M8(T3.avx._mm256_castsi256_ps(T3.avx2._mm256_cmpgt_epi32((o ^ f).0, (self ^ f).0)))
    }
    #[inline(always)]
    fn min(self, o: U32x8) -> U32x8 {
        U32x8(T3.avx2._mm256_min_epu32(self.0, o.0))
    }
    #[inline(always)]
    fn select(m: M8, a: U32x8, b: U32x8) -> U32x8 {
        U32x8(T3.avx2._mm256_blendv_epi8(b.0, a.0, T3.avx._mm256_castps_si256(m.0)))
    }
    #[inline(always)]
    fn gather(table: &[u32], idx: U32x8) -> U32x8 {
        if table.is_empty() {
            return U32x8::splat(0);
        }
        let i = idx.min(U32x8::splat(gather_hi(table.len())));
        // SAFETY: every index lies in [0, len) and below 2^31.
        U32x8(unsafe { T3.avx2._mm256_i32gather_epi32::<4>(table.as_ptr() as *const i32, i.0) })
    }
    #[inline(always)]
    fn mul_hi(self, o: U32x8) -> U32x8 {
        let even = T3.avx2._mm256_mul_epu32(self.0, o.0);
        let odd =
            T3.avx2._mm256_mul_epu32(T3.avx2._mm256_srli_epi64::<32>(self.0), T3.avx2._mm256_srli_epi64::<32>(o.0));
        U32x8(T3.avx2._mm256_blend_epi32::<0b1010_1010>(T3.avx2._mm256_srli_epi64::<32>(even), odd))
    }
    #[inline(always)]
    fn reverse_bits(self) -> U32x8 {
        let b = U32x8(T3.avx2._mm256_shuffle_epi8(self.0, U32x8::quad(BSWAP32).0));
        let lut = U32x8::quad(NIBBLE_REV).0;
        let lo = b & U32x8::splat(0x0f0f_0f0f);
        let hi = b.shr(4) & U32x8::splat(0x0f0f_0f0f);
        let rl = U32x8(T3.avx2._mm256_shuffle_epi8(lut, lo.0));
        let rh = U32x8(T3.avx2._mm256_shuffle_epi8(lut, hi.0));
        rl.shl(4) | rh
    }
}

impl U32x8 {
    /// Four values repeated in both 128-bit lanes.
    #[inline(always)]
    fn quad(q: [u32; 4]) -> U32x8 {
        U32x8::load(&[q[0], q[1], q[2], q[3], q[0], q[1], q[2], q[3]])
    }
}

/// Four u32 lanes (SSE2).
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct U32x4(__m128i);

int_bitops!(
    U32x4,
    4,
    |a, b| SSE2._mm_and_si128(a, b),
    |a, b| SSE2._mm_or_si128(a, b),
    |a, b| SSE2._mm_xor_si128(a, b),
    || SSE2._mm_set1_epi32(-1)
);

impl U32x4 {
    /// The 64-bit products of lanes 0 and 2, and of lanes 1 and 3 (SSE2 has no 32-bit
    /// multiply of all four lanes).
    #[inline(always)]
    fn products(self, o: U32x4) -> (__m128i, __m128i) {
        let even = SSE2._mm_mul_epu32(self.0, o.0);
        let odd = SSE2._mm_mul_epu32(SSE2._mm_srli_epi64::<32>(self.0), SSE2._mm_srli_epi64::<32>(o.0));
        (even, odd)
    }
}

impl UInt for U32x4 {
    type Mask = M4;
    const LANES: usize = 4;
    #[inline(always)]
    fn splat(v: u32) -> U32x4 {
        U32x4(SSE2._mm_set1_epi32(v as i32))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> u32 {
        self.array()[i]
    }
    #[inline(always)]
    fn iota() -> U32x4 {
        U32x4(SSE2._mm_set_epi32(3, 2, 1, 0))
    }
    #[inline(always)]
    fn load(s: &[u32]) -> U32x4 {
        let s = &s[..4];
        // SAFETY: 4 readable values.
        U32x4(unsafe { SSE2._mm_loadu_si128(s.as_ptr() as *const __m128i) })
    }
    #[inline(always)]
    fn wrapping_add(self, o: U32x4) -> U32x4 {
        U32x4(SSE2._mm_add_epi32(self.0, o.0))
    }
    #[inline(always)]
    fn wrapping_sub(self, o: U32x4) -> U32x4 {
        U32x4(SSE2._mm_sub_epi32(self.0, o.0))
    }
    #[inline(always)]
    fn wrapping_mul(self, o: U32x4) -> U32x4 {
        // The low halves of the four products, back in lane order.
        let (even, odd) = self.products(o);
        let e = SSE2._mm_shuffle_epi32::<0b00_00_10_00>(even);
        let d = SSE2._mm_shuffle_epi32::<0b00_00_10_00>(odd);
        U32x4(SSE2._mm_unpacklo_epi32(e, d))
    }
    #[inline(always)]
    fn shr(self, n: u32) -> U32x4 {
        U32x4(SSE2._mm_srl_epi32(self.0, SSE2._mm_cvtsi32_si128((n & 31) as i32)))
    }
    #[inline(always)]
    fn shl(self, n: u32) -> U32x4 {
        U32x4(SSE2._mm_sll_epi32(self.0, SSE2._mm_cvtsi32_si128((n & 31) as i32)))
    }
    #[inline(always)]
    fn eq(self, o: U32x4) -> M4 {
        M4(SSE2._mm_castsi128_ps(SSE2._mm_cmpeq_epi32(self.0, o.0)))
    }
    #[inline(always)]
    fn lt(self, o: U32x4) -> M4 {
        let f = U32x4::splat(0x8000_0000);
        M4(SSE2._mm_castsi128_ps(SSE2._mm_cmplt_epi32((self ^ f).0, (o ^ f).0)))
    }
    #[inline(always)]
    fn min(self, o: U32x4) -> U32x4 {
        U32x4::select(self.lt(o), self, o)
    }
    #[inline(always)]
    fn select(m: M4, a: U32x4, b: U32x4) -> U32x4 {
        let m = SSE2._mm_castps_si128(m.0);
        U32x4(SSE2._mm_or_si128(SSE2._mm_and_si128(m, a.0), SSE2._mm_andnot_si128(m, b.0)))
    }
    #[inline(always)]
    fn gather(table: &[u32], idx: U32x4) -> U32x4 {
        let n = table.len();
        if n == 0 {
            return U32x4::splat(0);
        }
        let i = idx.min(U32x4::splat(gather_hi(n))).array();
        let (a, b, c, d) = (table[i[0] as usize], table[i[1] as usize], table[i[2] as usize], table[i[3] as usize]);
        U32x4(SSE2._mm_set_epi32(d as i32, c as i32, b as i32, a as i32))
    }
    #[inline(always)]
    fn mul_hi(self, o: U32x4) -> U32x4 {
        // The high halves of the four products, back in lane order.
        let (even, odd) = self.products(o);
        let e = SSE2._mm_shuffle_epi32::<0b00_00_11_01>(even);
        let d = SSE2._mm_shuffle_epi32::<0b00_00_11_01>(odd);
        U32x4(SSE2._mm_unpacklo_epi32(e, d))
    }
}

//! The number types every model is written over, and the run-time choice of SIMD level.
//!
//! A model's mathematics is written once, generic over [`Real`]: `f64` (one pair at a time, the
//! reference precision of validation and `eval`) or f32 SIMD lanes, thirty-two (AVX-512, as two
//! registers of sixteen, [`Pair`]), sixteen (AVX2 with FMA, two registers of eight), eight (SSE2,
//! two registers of four) or four (NEON) pairs at a time, as Mitsuba 3 writes each BSDF once over
//! Dr.Jit's `Float`.
//! Data-dependent branches are written as masks and selects (`T::select`); branches on a
//! model's parameters stay ordinary `if`s, since every lane shares them.
//!
//! The lane types wrap the vector types and safe intrinsic wrappers of the `pulp` crate; the
//! level is detected at run time (or forced with `BRDFKIT_SIMD`) and entered through
//! [`dispatch`], which runs a [`Kernel`] inside a function compiled for that level's
//! instruction set. Everything a kernel calls is `#[inline(always)]`, so that the whole model
//! is compiled for the level.
//!
//! Elementary functions (exp, ln, pow, sin, cos, atan2, erfc, erfinv, ...) are `std`/libm in
//! `f64` and single-precision polynomial approximations over the lanes (`poly`), written once
//! over [`Lanes`].

/// The elementary functions of an f32 lane type (`impl Real`), from the polynomials of `poly`;
/// defined before the modules that use it (x86, pair).
macro_rules! elementary {
    () => {
        #[inline(always)]
        fn exp(self) -> Self {
            super::poly::exp(self)
        }
        #[inline(always)]
        fn ln(self) -> Self {
            super::poly::ln(self)
        }
        #[inline(always)]
        fn powf(self, e: Self) -> Self {
            super::poly::powf(self, e)
        }
        #[inline(always)]
        fn powf_pos(self, e: Self) -> Self {
            super::poly::powf_pos(self, e)
        }
        #[inline(always)]
        fn sin_cos(self) -> (Self, Self) {
            super::poly::sin_cos(self)
        }
        #[inline(always)]
        fn atan2(self, x: Self) -> Self {
            super::poly::atan2(self, x)
        }
        #[inline(always)]
        fn atan(self) -> Self {
            super::poly::atan(self)
        }
        #[inline(always)]
        fn acos(self) -> Self {
            super::poly::acos(self)
        }
        #[inline(always)]
        fn asin(self) -> Self {
            super::poly::asin(self)
        }
        #[inline(always)]
        fn erf(self) -> Self {
            super::poly::erf(self)
        }
        #[inline(always)]
        fn erfc(self) -> Self {
            super::poly::erfc(self)
        }
        #[inline(always)]
        fn gauss_erfc(self) -> (Self, Self) {
            super::poly::gauss_erfc(self)
        }
        #[inline(always)]
        fn erfinv(self) -> Self {
            super::poly::erfinv(self)
        }
    };
}

mod dual;
#[cfg(target_arch = "aarch64")]
mod neon;
mod pair;
mod poly;
mod scalar;
mod vec;
#[cfg(target_arch = "x86_64")]
mod x86;

pub use dual::{DUAL_N, Dual};
pub use pair::Pair;
pub use vec::{C3, V3};

/// The most lanes of any level's number type (AVX-512's `Pair<F32x16>`), for buffers that hold
/// one value of any level on the stack.
pub const MAX_LANES: usize = 32;

use std::fmt::Debug;
use std::ops::{Add, AddAssign, BitAnd, BitOr, BitXor, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

/// A lane mask: which lanes a condition holds for (`bool` for scalars).
pub trait Mask:
    Copy + Debug + Send + Sync + BitAnd<Output = Self> + BitOr<Output = Self> + BitXor<Output = Self> + Not<Output = Self>
{
    /// Number of lanes.
    const LANES: usize;
    /// The same value in every lane.
    fn splat(b: bool) -> Self;
    /// Whether any lane is set.
    fn any(self) -> bool;
    /// Whether every lane is set.
    fn all(self) -> bool;
    /// Lane `i`.
    fn lane(self, i: usize) -> bool;
    /// Whether no lane is set.
    #[inline(always)]
    fn none(self) -> bool {
        !self.any()
    }
    /// `self & !o`.
    #[inline(always)]
    fn and_not(self, o: Self) -> Self {
        self & !o
    }
    /// `a` in the lanes of `m`, else `b`.
    #[inline(always)]
    fn select_mask(m: Self, a: Self, b: Self) -> Self {
        (m & a) | (!m & b)
    }
}

/// A real number, or a vector of them evaluated lane by lane: the type models are generic over.
///
/// Arithmetic follows IEEE 754 in the type's precision; comparisons are ordered (false for NaN).
#[allow(clippy::wrong_self_convention)]
pub trait Real:
    Copy
    + Debug
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    type Mask: Mask;
    /// Unsigned 32-bit integers, one per lane (`u32` for `f64`), sharing the lanes' masks.
    type U: UInt<Mask = Self::Mask>;
    /// Number of lanes (1 for scalars).
    const LANES: usize;
    /// Machine epsilon of one lane's precision.
    const EPSILON: f64;

    /// A constant in every lane.
    fn c(v: f64) -> Self;
    /// Runs `k` in a function of its own compiled for this type's level (with the level's
    /// `#[target_feature]`s). Code that holds a lane type already runs at its level (the type is
    /// only ever produced inside a kernel that `dispatch` entered after checking the CPU), so
    /// entering it again is sound. The batch loops enter each model's loop this way: the loop is
    /// compiled once for its model, in a stack frame of its own, also in unoptimised builds,
    /// where inlining every model's loops into one kernel gave frames of tens of megabytes.
    /// The default calls `k` directly, which is right for types without target features (f64,
    /// `Dual`, SSE2's lanes); every SIMD type with features of its own overrides it.
    fn enter<K: LaneKernel<Self>>(k: K) -> K::Output {
        k.run()
    }
    /// A model parameter in every lane: its value as a constant, or, where `Self` is the
    /// parameter type itself (`Dual`), the parameter with its derivatives.
    #[inline(always)]
    fn lift<P: Scalar>(p: P) -> Self {
        Self::c(p.value())
    }
    /// Lane `i` as f64.
    fn lane(self, i: usize) -> f64;
    /// A value whose lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// `LANES` consecutive f32 values.
    fn load(s: &[f32]) -> Self;
    /// Store `LANES` consecutive values as f32.
    fn store(self, s: &mut [f32]);

    /// `self * a + b` (fused where the level has FMA).
    fn mul_add(self, a: Self, b: Self) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// `self` if `self < o`, else `o` (as x86's `minps`: `o` when either is NaN), so that
    /// `x.max(lo).min(hi)` maps NaN to `lo`.
    fn min(self, o: Self) -> Self;
    /// `self` if `self > o`, else `o`.
    fn max(self, o: Self) -> Self;
    fn floor(self) -> Self;
    /// |self| with the sign of `sign`.
    fn copysign(self, sign: Self) -> Self;

    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    /// Lanes neither NaN nor infinite.
    fn is_finite(self) -> Self::Mask;
    /// Lanes that are NaN.
    fn is_nan(self) -> Self::Mask;
    /// `a` where `m` is set, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;

    fn exp(self) -> Self;
    /// Natural logarithm; NaN below 0, -inf at 0.
    fn ln(self) -> Self;
    /// `self^e` for `self >= 0` (0^0 = 1).
    fn powf(self, e: Self) -> Self;
    /// `self^e` for a positive, finite `self` and a finite `e`: `powf` without the cases at 0,
    /// infinity and NaN, for a caller that masks those lanes itself (a lobe's
    /// `base.powf(n).keep(base > 0)`); other lanes hold unspecified finite or NaN values.
    #[inline(always)]
    fn powf_pos(self, e: Self) -> Self {
        self.powf(e)
    }
    fn sin_cos(self) -> (Self, Self);
    fn atan2(self, x: Self) -> Self;
    fn atan(self) -> Self;
    /// Inverse cosine, argument clamped to [-1, 1].
    fn acos(self) -> Self;
    /// Inverse sine, argument clamped to [-1, 1].
    fn asin(self) -> Self;
    fn erf(self) -> Self;
    fn erfc(self) -> Self;
    /// exp(-x^2) and erfc(x) together (Beckmann's Smith term needs both): the lanes compute
    /// erfc as exp(-x^2) times a polynomial, so the two share one exponential.
    fn gauss_erfc(self) -> (Self, Self);
    /// Inverse error function on (-1, 1), +-infinity at +-1.
    fn erfinv(self) -> Self;
    /// Values of `table` at the indices `idx` (integer-valued; clamped into the table, NaN to 0).
    fn gather(table: &[f32], idx: Self) -> Self;
    /// Values of `table` at the integer indices `idx`, clamped into the table (and below 2^31);
    /// 0 for an empty table.
    fn gather_u(table: &[f32], idx: Self::U) -> Self;
    /// The integer lanes as numbers: exact below 2^24 for f32 lanes (and for any `u32` in f64);
    /// lanes of 2^31 or more are not supported by every level.
    fn from_u(u: Self::U) -> Self;
    /// The lanes truncated towards zero, for lanes in [0, 2^31) (negative lanes and NaN give 0).
    fn to_u(self) -> Self::U;
    /// A 32-bit integer as a number in [0, 1): `u / 2^32` exactly in f64, its 24 leading bits
    /// (`(u >> 8) / 2^24`) in f32 lanes, so that the result is always below 1.
    fn unit(u: Self::U) -> Self;

    /// `LANES` rows of three consecutive f32 values (x y z x y z ...) split into their x, y and
    /// z lanes. The default goes through the stack; a level with shuffles overrides it, since
    /// a wide load of values just stored one by one stalls (store-to-load forwarding fails),
    /// which dominated models that do little arithmetic.
    #[inline(always)]
    fn load_rows(s: &[f32]) -> [Self; 3] {
        let n = Self::LANES.max(1);
        let mut c = [[0.0f32; MAX_LANES]; 3];
        for (k, r) in s[..3 * n].chunks_exact(3).enumerate() {
            (c[0][k], c[1][k], c[2][k]) = (r[0], r[1], r[2]);
        }
        [Self::load(&c[0][..n]), Self::load(&c[1][..n]), Self::load(&c[2][..n])]
    }
    /// Store three values as `LANES` rows of three (the inverse of `load_rows`).
    #[inline(always)]
    fn store_rows(v: [Self; 3], s: &mut [f32]) {
        let n = Self::LANES.max(1);
        let mut c = [[0.0f32; MAX_LANES]; 3];
        for (j, ch) in c.iter_mut().enumerate() {
            v[j].store(&mut ch[..n]);
        }
        for (k, r) in s[..3 * n].chunks_exact_mut(3).enumerate() {
            (r[0], r[1], r[2]) = (c[0][k], c[1][k], c[2][k]);
        }
    }
    /// `store_rows` with non-temporal stores, which write past the cache without first reading
    /// each line, where the level has them and `s` is aligned for them (plain stores
    /// otherwise). The caller orders them with a fence (x86's `sfence`) before the rows are read.
    #[inline(always)]
    fn stream_rows(v: [Self; 3], s: &mut [f32]) {
        Self::store_rows(v, s)
    }

    // ---- derived operations ----

    #[inline(always)]
    fn zero() -> Self {
        Self::c(0.0)
    }
    #[inline(always)]
    fn one() -> Self {
        Self::c(1.0)
    }
    #[inline(always)]
    fn recip(self) -> Self {
        Self::one() / self
    }
    #[inline(always)]
    fn sqr(self) -> Self {
        self * self
    }
    /// Square root clamped at zero, so that rounding never gives a NaN.
    #[inline(always)]
    fn safe_sqrt(self) -> Self {
        self.max(Self::zero()).sqrt()
    }
    #[inline(always)]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }
    /// `self` where `m` is set, else 0.
    #[inline(always)]
    fn keep(self, m: Self::Mask) -> Self {
        Self::select(m, self, Self::zero())
    }
    /// `self` where it is finite, else 0: the limit value at the singular configurations
    /// (exactly grazing directions, degenerate half vectors) the formulas reach.
    #[inline(always)]
    fn finite_or_zero(self) -> Self {
        self.keep(self.is_finite())
    }
    #[inline(always)]
    fn tan(self) -> Self {
        let (s, c) = self.sin_cos();
        s / c
    }
    /// `self^n` for a small non-negative integer `n`, by repeated squaring.
    #[inline(always)]
    fn powi(self, n: u32) -> Self {
        let mut r = Self::one();
        let mut b = self;
        let mut n = n;
        while n > 0 {
            if n & 1 == 1 {
                r *= b;
            }
            b *= b;
            n >>= 1;
        }
        r
    }
    /// Linear interpolation (1 - t) a + t b.
    #[inline(always)]
    fn lerp(t: Self, a: Self, b: Self) -> Self {
        t.mul_add(b - a, a)
    }
}

/// The number type of a model's parameters: `f64`, or [`Dual`] for the derivatives of a model
/// with respect to its parameters (the fitter's Jacobian). Models store their parameters as `P`,
/// derive what they need from them in `P` (so that derivatives follow), and bring them into the
/// lanes with [`Real::lift`]; a model of `f64` parameters evaluates exactly as if it had been
/// written over `f64` alone.
pub trait Scalar: Real<Mask = bool, U = u32> + PartialEq {
    /// The value, without derivatives.
    fn value(self) -> f64;
    /// The value `v` as an independent variable with derivative 1 in `slot` (a constant where
    /// `slot` is `None`, and always for `f64`).
    fn seeded(v: f64, slot: Option<usize>) -> Self;
    /// As a dual number (a constant for `f64`).
    fn dual(self) -> Dual;
}

impl Scalar for f64 {
    #[inline(always)]
    fn value(self) -> f64 {
        self
    }
    #[inline(always)]
    fn seeded(v: f64, _slot: Option<usize>) -> f64 {
        v
    }
    #[inline(always)]
    fn dual(self) -> Dual {
        Dual::constant(self)
    }
}

/// Unsigned 32-bit integer lanes (`u32` for the scalar level): the integer arithmetic of
/// counter-based random numbers, hashing and table indices, modulo 2^32. Comparisons and
/// `min` are unsigned.
pub trait UInt:
    Copy
    + Debug
    + Send
    + Sync
    + 'static
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + BitXor<Output = Self>
    + Not<Output = Self>
{
    type Mask: Mask;
    /// Number of lanes.
    const LANES: usize;
    /// The same value in every lane.
    fn splat(v: u32) -> Self;
    /// Lane `i`.
    fn lane(self, i: usize) -> u32;
    /// Lane `i` holds `i`.
    fn iota() -> Self;
    /// `LANES` consecutive values.
    fn load(s: &[u32]) -> Self;
    fn wrapping_add(self, o: Self) -> Self;
    fn wrapping_sub(self, o: Self) -> Self;
    /// The low 32 bits of the product.
    fn wrapping_mul(self, o: Self) -> Self;
    /// Logical shift right by `n` < 32 bits (the same in every lane).
    fn shr(self, n: u32) -> Self;
    /// Shift left by `n` < 32 bits.
    fn shl(self, n: u32) -> Self;
    fn eq(self, o: Self) -> Self::Mask;
    /// Unsigned `self < o`.
    fn lt(self, o: Self) -> Self::Mask;
    /// Unsigned minimum.
    fn min(self, o: Self) -> Self;
    /// `a` where `m` is set, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Values of `table` at the indices `idx`, clamped into the table (and below 2^31); 0 for
    /// an empty table.
    fn gather(table: &[u32], idx: Self) -> Self;

    // ---- derived operations ----

    /// The high 32 bits of the 64-bit product, from 16-bit halves (Knuth, TAOCP vol. 2,
    /// 4.3.1): levels with a widening multiply override it.
    #[inline(always)]
    fn mul_hi(self, o: Self) -> Self {
        let lo16 = Self::splat(0xffff);
        let (ah, al) = (self.shr(16), self & lo16);
        let (bh, bl) = (o.shr(16), o & lo16);
        let (hh, hl, lh, ll) = (ah.wrapping_mul(bh), ah.wrapping_mul(bl), al.wrapping_mul(bh), al.wrapping_mul(bl));
        // The middle column: each term below 2^16, so the sum cannot wrap.
        let mid = (hl & lo16).wrapping_add(lh & lo16).wrapping_add(ll.shr(16));
        hh.wrapping_add(hl.shr(16)).wrapping_add(lh.shr(16)).wrapping_add(mid.shr(16))
    }
    /// The bits in reverse order, by swapping halves, bytes, nibbles, pairs and bits
    /// (Warren, Hacker's Delight, 7-1); levels with a faster form override it.
    #[inline(always)]
    fn reverse_bits(self) -> Self {
        let x = self.shr(16) | self.shl(16);
        let x = swap_bits(x, 8, 0x00ff_00ff);
        let x = swap_bits(x, 4, 0x0f0f_0f0f);
        let x = swap_bits(x, 2, 0x3333_3333);
        swap_bits(x, 1, 0x5555_5555)
    }
    /// The lanes of `m` as 1, else 0.
    #[inline(always)]
    fn from_mask(m: Self::Mask) -> Self {
        Self::select(m, Self::splat(1), Self::splat(0))
    }
}

/// The bit groups of `m` exchanged with those `s` bits above them.
#[inline(always)]
fn swap_bits<U: UInt>(x: U, s: u32, m: u32) -> U {
    (x.shr(s) & U::splat(m)) | (x & U::splat(m)).shl(s)
}

/// f32 lanes: the operations on their bit patterns that the polynomial elementary functions
/// need.
pub trait Lanes: Real {
    /// The lanes rounded to the nearest integer, ties to even.
    fn round(self) -> Self;
    /// 2^n for integer-valued lanes n in [-126, 127].
    fn exp2i(n: Self) -> Self;
    /// (m, e) with self = m 2^e, m in [1, 2), for finite positive normal lanes.
    fn frexp(self) -> (Self, Self);
}

// ---------------------------------------------------------------------------------------------
// Levels and dispatch

/// The SIMD levels a kernel can run at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Level {
    /// f64, one pair at a time: the reference.
    Scalar,
    /// f32 x 8, SSE2 (x86-64), as two registers of four (`Pair<F32x4>`).
    Sse2,
    /// f32 x 16, AVX2 with FMA (x86-64), as two registers of eight (`Pair<F32x8>`).
    Avx2,
    /// f32 x 32, AVX-512 (F, BW, CD, DQ, VL) (x86-64), as two registers of sixteen
    /// (`Pair<F32x16>`).
    Avx512,
    /// f32 x 4, NEON (aarch64).
    Neon,
}

impl Level {
    /// Every level, widest first.
    pub const ALL: [Level; 5] = [Level::Avx512, Level::Avx2, Level::Sse2, Level::Neon, Level::Scalar];

    /// The name `BRDFKIT_SIMD` and `brdfkit bench` use.
    pub fn name(self) -> &'static str {
        match self {
            Level::Scalar => "scalar",
            Level::Sse2 => "sse2",
            Level::Avx2 => "avx2",
            Level::Avx512 => "avx512",
            Level::Neon => "neon",
        }
    }

    /// Lanes of the number type `dispatch` runs the level with (`T::LANES`; 1 where this CPU
    /// lacks the level, which then runs at the scalar level).
    pub fn lanes(self) -> usize {
        struct LaneCount;
        impl Kernel for LaneCount {
            type Output = usize;
            fn run<T: Real>(self) -> usize {
                T::LANES
            }
        }
        dispatch(self, LaneCount)
    }

    /// Whether this CPU can run the level.
    pub fn available(self) -> bool {
        match self {
            Level::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            Level::Sse2 => true,
            #[cfg(target_arch = "x86_64")]
            Level::Avx2 => pulp::x86::V3::is_available(),
            #[cfg(target_arch = "x86_64")]
            Level::Avx512 => pulp::x86::V4::is_available(),
            #[cfg(target_arch = "aarch64")]
            Level::Neon => std::arch::is_aarch64_feature_detected!("neon"),
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }

    /// The levels this CPU can run, widest first (the scalar level last).
    pub fn available_levels() -> Vec<Level> {
        Level::ALL.into_iter().filter(|l| l.available()).collect()
    }

    /// The widest level this CPU can run.
    pub fn best() -> Level {
        Level::ALL.into_iter().find(|l| l.available()).unwrap_or(Level::Scalar)
    }

    /// Parse a `BRDFKIT_SIMD` value: `auto` or a level name. A level this CPU lacks is an error.
    pub fn parse(s: &str) -> Result<Level, String> {
        let s = s.trim();
        if s.is_empty() || s.eq_ignore_ascii_case("auto") {
            return Ok(Level::best());
        }
        let level = Level::ALL.into_iter().find(|l| l.name().eq_ignore_ascii_case(s)).ok_or_else(|| {
            format!(
                "BRDFKIT_SIMD: unknown SIMD level `{}` (known: auto, {})",
                crate::text::excerpt(s),
                Level::ALL.map(|l| l.name()).join(", ")
            )
        })?;
        if !level.available() {
            let have: Vec<&str> = Level::available_levels().iter().map(|l| l.name()).collect();
            return Err(format!(
                "BRDFKIT_SIMD: this CPU cannot run the {} level (available: {})",
                level.name(),
                have.join(", ")
            ));
        }
        Ok(level)
    }

    /// The level every batch path and the renderer use: `BRDFKIT_SIMD` (read once), else the
    /// widest level of this CPU. An invalid value is reported by [`Level::from_env`]; here it
    /// falls back to the widest level.
    pub fn active() -> Level {
        static ACTIVE: std::sync::OnceLock<Level> = std::sync::OnceLock::new();
        *ACTIVE.get_or_init(|| Level::from_env().unwrap_or_else(|_| Level::best()))
    }

    /// The level `BRDFKIT_SIMD` asks for, or an error line naming what is wrong with it.
    pub fn from_env() -> Result<Level, String> {
        match std::env::var("BRDFKIT_SIMD") {
            Ok(v) => Level::parse(&v),
            Err(std::env::VarError::NotPresent) => Ok(Level::best()),
            Err(std::env::VarError::NotUnicode(_)) => Err("BRDFKIT_SIMD: the value is not valid UTF-8".into()),
        }
    }
}

impl std::fmt::Display for Level {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Work generic over the number type, run at a chosen level by [`dispatch`].
/// Work over one number type `T`, run at `T`'s level by [`Real::enter`].
pub trait LaneKernel<T: Real> {
    type Output;
    /// The work. Everything it calls on `T` must be `#[inline(always)]`, as for [`Kernel`].
    fn run(self) -> Self::Output;
}

pub trait Kernel {
    type Output;
    /// The work with the level's number type `T`. Everything it calls on `T` must be
    /// `#[inline(always)]` to be compiled for the level.
    fn run<T: Real>(self) -> Self::Output;
}

/// Run `k` at `level` (the scalar level where the CPU lacks it).
#[inline]
pub fn dispatch<K: Kernel>(level: Level, k: K) -> K::Output {
    let level = if level.available() { level } else { Level::Scalar };
    match level {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the CPU has the features of each level (checked by `available`).
        Level::Avx512 => unsafe { x86::run_avx512(k) },
        #[cfg(target_arch = "x86_64")]
        Level::Avx2 => unsafe { x86::run_avx2(k) },
        #[cfg(target_arch = "x86_64")]
        Level::Sse2 => x86::run_sse2(k),
        #[cfg(target_arch = "aarch64")]
        Level::Neon => unsafe { neon::run_neon(k) },
        _ => k.run::<f64>(),
    }
}

#[cfg(test)]
mod tests;

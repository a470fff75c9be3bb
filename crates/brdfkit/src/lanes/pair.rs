//! Two lane values used as one of twice the width: `Pair<F32x16>` is thirty-two lanes in two
//! AVX-512 registers, `Pair<F32x8>` sixteen in two AVX2 registers, `Pair<F32x4>` eight in two
//! SSE2 registers.
//!
//! Every operation is done on both halves, one after the other, so the instruction stream
//! carries two independent dependency chains. A model's evaluation is a long chain of
//! dependent divisions, square roots and polynomial steps; with one register per value the
//! out-of-order core waits on their latencies, with two it fills them with the other half's
//! work (the same reason a scalar loop is unrolled with two accumulators). The elementary
//! functions come from `poly` over the pair, so their polynomials interleave too.

use super::{LaneKernel, Lanes, Mask, Real, UInt};
use std::marker::PhantomData;
use std::ops::{Add, AddAssign, BitAnd, BitOr, BitXor, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

/// Two values of a lane type: lanes `0..T::LANES` in `.0`, the next `T::LANES` in `.1`.
#[derive(Clone, Copy)]
pub struct Pair<T>(pub T, pub T);

impl<T: std::fmt::Debug> std::fmt::Debug for Pair<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entry(&self.0).entry(&self.1).finish()
    }
}

macro_rules! pair_binops {
    ($bound:ident: $($tr:ident $f:ident),*) => {$(
        impl<T: $bound> $tr for Pair<T> {
            type Output = Pair<T>;
            #[inline(always)]
            fn $f(self, o: Pair<T>) -> Pair<T> {
                Pair(self.0.$f(o.0), self.1.$f(o.1))
            }
        }
    )*};
}

macro_rules! pair_assign {
    ($($tr:ident $f:ident $op:ident),*) => {$(
        impl<T: Real> $tr for Pair<T> {
            #[inline(always)]
            fn $f(&mut self, o: Pair<T>) {
                *self = (*self).$op(o);
            }
        }
    )*};
}

pair_binops!(Real: Add add, Sub sub, Mul mul, Div div);
pair_assign!(AddAssign add_assign add, SubAssign sub_assign sub, MulAssign mul_assign mul, DivAssign div_assign div);

impl<T: Real> Neg for Pair<T> {
    type Output = Pair<T>;
    #[inline(always)]
    fn neg(self) -> Pair<T> {
        Pair(-self.0, -self.1)
    }
}

/// A pair of masks (or of integer lanes): the bit operations half by half.
macro_rules! pair_bits {
    ($bound:ident) => {
        pair_binops!($bound: BitAnd bitand, BitOr bitor, BitXor bitxor);
        impl<T: $bound> Not for Pair<T> {
            type Output = Pair<T>;
            #[inline(always)]
            fn not(self) -> Pair<T> {
                Pair(!self.0, !self.1)
            }
        }
    };
}

/// Types with the bit operators (masks and integer lanes), whose pairs have them too.
pub trait Bits:
    Copy + BitAnd<Output = Self> + BitOr<Output = Self> + BitXor<Output = Self> + Not<Output = Self>
{
}
impl<B: Copy + BitAnd<Output = B> + BitOr<Output = B> + BitXor<Output = B> + Not<Output = B>> Bits for B {}
pair_bits!(Bits);

impl<M: Mask> Mask for Pair<M> {
    const LANES: usize = 2 * M::LANES;
    #[inline(always)]
    fn splat(b: bool) -> Self {
        Pair(M::splat(b), M::splat(b))
    }
    #[inline(always)]
    fn any(self) -> bool {
        (self.0 | self.1).any()
    }
    #[inline(always)]
    fn all(self) -> bool {
        (self.0 & self.1).all()
    }
    #[inline(always)]
    fn lane(self, i: usize) -> bool {
        if i < M::LANES { self.0.lane(i) } else { self.1.lane(i - M::LANES) }
    }
}

impl<U: UInt> UInt for Pair<U> {
    type Mask = Pair<U::Mask>;
    const LANES: usize = 2 * U::LANES;
    #[inline(always)]
    fn splat(v: u32) -> Self {
        Pair(U::splat(v), U::splat(v))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> u32 {
        if i < U::LANES { self.0.lane(i) } else { self.1.lane(i - U::LANES) }
    }
    #[inline(always)]
    fn iota() -> Self {
        Pair(U::iota(), U::iota().wrapping_add(U::splat(U::LANES as u32)))
    }
    #[inline(always)]
    fn load(s: &[u32]) -> Self {
        Pair(U::load(&s[..U::LANES]), U::load(&s[U::LANES..2 * U::LANES]))
    }
    #[inline(always)]
    fn wrapping_add(self, o: Self) -> Self {
        Pair(self.0.wrapping_add(o.0), self.1.wrapping_add(o.1))
    }
    #[inline(always)]
    fn wrapping_sub(self, o: Self) -> Self {
        Pair(self.0.wrapping_sub(o.0), self.1.wrapping_sub(o.1))
    }
    #[inline(always)]
    fn wrapping_mul(self, o: Self) -> Self {
        Pair(self.0.wrapping_mul(o.0), self.1.wrapping_mul(o.1))
    }
    #[inline(always)]
    fn shr(self, n: u32) -> Self {
        Pair(self.0.shr(n), self.1.shr(n))
    }
    #[inline(always)]
    fn shl(self, n: u32) -> Self {
        Pair(self.0.shl(n), self.1.shl(n))
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self::Mask {
        Pair(self.0.eq(o.0), self.1.eq(o.1))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self::Mask {
        Pair(self.0.lt(o.0), self.1.lt(o.1))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Pair(self.0.min(o.0), self.1.min(o.1))
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        Pair(U::select(m.0, a.0, b.0), U::select(m.1, a.1, b.1))
    }
    #[inline(always)]
    fn gather(table: &[u32], idx: Self) -> Self {
        Pair(U::gather(table, idx.0), U::gather(table, idx.1))
    }
    #[inline(always)]
    fn mul_hi(self, o: Self) -> Self {
        Pair(self.0.mul_hi(o.0), self.1.mul_hi(o.1))
    }
    #[inline(always)]
    fn reverse_bits(self) -> Self {
        Pair(self.0.reverse_bits(), self.1.reverse_bits())
    }
}

/// `Real::enter` of a pair: the kernel runs inside the half type's entry (its level's target
/// features), as the kernel of a `T`.
struct Half<K, T>(K, PhantomData<T>);

impl<T: Real, K: LaneKernel<Pair<T>>> LaneKernel<T> for Half<K, T>
where
    Pair<T>: Real,
{
    type Output = K::Output;
    #[inline(always)]
    fn run(self) -> K::Output {
        self.0.run()
    }
}

impl<T: Lanes> Real for Pair<T> {
    type Mask = Pair<T::Mask>;
    type U = Pair<T::U>;
    const LANES: usize = 2 * T::LANES;
    const EPSILON: f64 = T::EPSILON;

    #[inline(always)]
    fn enter<K: LaneKernel<Self>>(k: K) -> K::Output {
        T::enter(Half(k, PhantomData))
    }
    #[inline(always)]
    fn c(v: f64) -> Self {
        let h = T::c(v);
        Pair(h, h)
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        if i < T::LANES { self.0.lane(i) } else { self.1.lane(i - T::LANES) }
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let a = T::from_fn(&mut f);
        Pair(a, T::from_fn(|i| f(i + T::LANES)))
    }
    #[inline(always)]
    fn load(s: &[f32]) -> Self {
        Pair(T::load(&s[..T::LANES]), T::load(&s[T::LANES..2 * T::LANES]))
    }
    #[inline(always)]
    fn store(self, s: &mut [f32]) {
        let (a, b) = s[..2 * T::LANES].split_at_mut(T::LANES);
        self.0.store(a);
        self.1.store(b);
    }
    #[inline(always)]
    fn load_rows(s: &[f32]) -> [Self; 3] {
        let n = 3 * T::LANES;
        let [a0, a1, a2] = T::load_rows(&s[..n]);
        let [b0, b1, b2] = T::load_rows(&s[n..2 * n]);
        [Pair(a0, b0), Pair(a1, b1), Pair(a2, b2)]
    }
    #[inline(always)]
    fn store_rows(v: [Self; 3], s: &mut [f32]) {
        let n = 3 * T::LANES;
        let (a, b) = s[..2 * n].split_at_mut(n);
        T::store_rows([v[0].0, v[1].0, v[2].0], a);
        T::store_rows([v[0].1, v[1].1, v[2].1], b);
    }
    #[inline(always)]
    fn stream_rows(v: [Self; 3], s: &mut [f32]) {
        let n = 3 * T::LANES;
        let (a, b) = s[..2 * n].split_at_mut(n);
        T::stream_rows([v[0].0, v[1].0, v[2].0], a);
        T::stream_rows([v[0].1, v[1].1, v[2].1], b);
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Pair(self.0.mul_add(a.0, b.0), self.1.mul_add(a.1, b.1))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Pair(self.0.sqrt(), self.1.sqrt())
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Pair(self.0.abs(), self.1.abs())
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Pair(self.0.min(o.0), self.1.min(o.1))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Pair(self.0.max(o.0), self.1.max(o.1))
    }
    #[inline(always)]
    fn floor(self) -> Self {
        Pair(self.0.floor(), self.1.floor())
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        Pair(self.0.copysign(sign.0), self.1.copysign(sign.1))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self::Mask {
        Pair(self.0.lt(o.0), self.1.lt(o.1))
    }
    #[inline(always)]
    fn le(self, o: Self) -> Self::Mask {
        Pair(self.0.le(o.0), self.1.le(o.1))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        Pair(self.0.gt(o.0), self.1.gt(o.1))
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Self::Mask {
        Pair(self.0.ge(o.0), self.1.ge(o.1))
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self::Mask {
        Pair(self.0.eq(o.0), self.1.eq(o.1))
    }
    #[inline(always)]
    fn is_finite(self) -> Self::Mask {
        Pair(self.0.is_finite(), self.1.is_finite())
    }
    #[inline(always)]
    fn is_nan(self) -> Self::Mask {
        Pair(self.0.is_nan(), self.1.is_nan())
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        Pair(T::select(m.0, a.0, b.0), T::select(m.1, a.1, b.1))
    }
    elementary!();
    #[inline(always)]
    fn gather(table: &[f32], idx: Self) -> Self {
        Pair(T::gather(table, idx.0), T::gather(table, idx.1))
    }
    #[inline(always)]
    fn gather_u(table: &[f32], idx: Self::U) -> Self {
        Pair(T::gather_u(table, idx.0), T::gather_u(table, idx.1))
    }
    #[inline(always)]
    fn from_u(u: Self::U) -> Self {
        Pair(T::from_u(u.0), T::from_u(u.1))
    }
    #[inline(always)]
    fn to_u(self) -> Self::U {
        Pair(self.0.to_u(), self.1.to_u())
    }
    #[inline(always)]
    fn unit(u: Self::U) -> Self {
        Pair(T::unit(u.0), T::unit(u.1))
    }
}

impl<T: Lanes> Lanes for Pair<T> {
    #[inline(always)]
    fn round(self) -> Self {
        Pair(self.0.round(), self.1.round())
    }
    #[inline(always)]
    fn exp2i(n: Self) -> Self {
        Pair(T::exp2i(n.0), T::exp2i(n.1))
    }
    #[inline(always)]
    fn frexp(self) -> (Self, Self) {
        let (m0, e0) = self.0.frexp();
        let (m1, e1) = self.1.frexp();
        (Pair(m0, m1), Pair(e0, e1))
    }
}

//! Directions and colours over any number type: `V3<T>` and `C3<T>`.

use super::{Real, Scalar};
use crate::geometry::Vec3;
use crate::spectrum::Rgb;
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A 3-vector of `T`: a direction in the local frame (z = normal, x = tangent).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Real> V3<T> {
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> V3<T> {
        V3 { x, y, z }
    }
    /// A constant vector in every lane.
    #[inline(always)]
    pub fn c(x: f64, y: f64, z: f64) -> V3<T> {
        V3 { x: T::c(x), y: T::c(y), z: T::c(z) }
    }
    #[inline(always)]
    pub fn dot(self, o: V3<T>) -> T {
        self.x.mul_add(o.x, self.y.mul_add(o.y, self.z * o.z))
    }
    #[inline(always)]
    pub fn cross(self, o: V3<T>) -> V3<T> {
        V3 {
            x: self.y.mul_add(o.z, -(self.z * o.y)),
            y: self.z.mul_add(o.x, -(self.x * o.z)),
            z: self.x.mul_add(o.y, -(self.y * o.x)),
        }
    }
    #[inline(always)]
    pub fn length_squared(self) -> T {
        self.dot(self)
    }
    #[inline(always)]
    pub fn length(self) -> T {
        self.dot(self).sqrt()
    }
    #[inline(always)]
    pub fn scale(self, s: T) -> V3<T> {
        V3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    /// The unit vector along `self`; non-finite (and masked by callers) for zero vectors.
    #[inline(always)]
    pub fn normalize(self) -> V3<T> {
        self.scale(self.length().recip())
    }
    /// The unit vector along `self`, or `fallback` where `self` has zero or non-finite length.
    #[inline(always)]
    pub fn normalize_or(self, fallback: V3<T>) -> V3<T> {
        let l2 = self.length_squared();
        let ok = l2.gt(T::zero()) & l2.is_finite();
        V3::select(ok, self.scale(l2.sqrt().recip()), fallback)
    }
    /// `a` where `m` is set, else `b`.
    #[inline(always)]
    pub fn select(m: T::Mask, a: V3<T>, b: V3<T>) -> V3<T> {
        V3 { x: T::select(m, a.x, b.x), y: T::select(m, a.y, b.y), z: T::select(m, a.z, b.z) }
    }
    /// Mirror of `self` about the unit normal `n`: 2 (self.n) n - self.
    #[inline(always)]
    pub fn reflect(self, n: V3<T>) -> V3<T> {
        let d = self.dot(n) * T::c(2.0);
        V3 { x: d.mul_add(n.x, -self.x), y: d.mul_add(n.y, -self.y), z: d.mul_add(n.z, -self.z) }
    }
    /// Refraction of `self` (pointing away from the surface) through an interface with normal
    /// `n` on its side and relative index `eta` = eta_transmitted / eta_incident: the refracted
    /// direction (pointing away on the other side) and the lanes without total internal
    /// reflection.
    #[inline(always)]
    pub fn refract(self, n: V3<T>, eta: T) -> (V3<T>, T::Mask) {
        let cos_i = self.dot(n);
        let sin2_i = (T::one() - cos_i * cos_i).max(T::zero());
        let inv_eta = eta.recip();
        let sin2_t = sin2_i * inv_eta * inv_eta;
        let ok = sin2_t.lt(T::one());
        let cos_t = (T::one() - sin2_t).safe_sqrt();
        let k = cos_i.mul_add(inv_eta, -cos_t);
        (
            V3::new(
                k.mul_add(n.x, -self.x * inv_eta),
                k.mul_add(n.y, -self.y * inv_eta),
                k.mul_add(n.z, -self.z * inv_eta),
            ),
            ok,
        )
    }
    /// Two unit vectors (s, t) completing the unit normal `self` to a right-handed orthonormal
    /// basis, continuous except where n.z changes sign (Duff et al. 2017, "Building an
    /// orthonormal basis, revisited").
    #[inline(always)]
    pub fn basis(self) -> (V3<T>, V3<T>) {
        let n = self;
        let sign = T::one().copysign(n.z);
        let a = -(sign + n.z).recip();
        let b = n.x * n.y * a;
        let s = V3::new((sign * n.x * n.x).mul_add(a, T::one()), sign * b, -sign * n.x);
        let t = V3::new(b, (n.y * n.y).mul_add(a, sign), -n.y);
        (s, t)
    }
    /// `v` given in the basis (s, t, n) of the unit normal `self`, in the frame `self` lives in.
    #[inline(always)]
    pub fn from_basis(self, v: V3<T>) -> V3<T> {
        let (s, t) = self.basis();
        s * v.x + t * v.y + self * v.z
    }
    /// Lanes whose components are all finite.
    #[inline(always)]
    pub fn is_finite(self) -> T::Mask {
        self.x.is_finite() & self.y.is_finite() & self.z.is_finite()
    }
    /// Lane `i` as an f64 vector.
    #[inline(always)]
    pub fn lane(self, i: usize) -> Vec3 {
        Vec3::new(self.x.lane(i), self.y.lane(i), self.z.lane(i))
    }
    /// `LANES` consecutive vectors from structure-of-arrays slices.
    #[inline(always)]
    pub fn load(s: [&[f32]; 3]) -> V3<T> {
        V3 { x: T::load(s[0]), y: T::load(s[1]), z: T::load(s[2]) }
    }
    #[inline(always)]
    pub fn store(self, s: [&mut [f32]; 3]) {
        let [a, b, c] = s;
        self.x.store(a);
        self.y.store(b);
        self.z.store(c);
    }
}

impl<T: Real> Add for V3<T> {
    type Output = V3<T>;
    #[inline(always)]
    fn add(self, o: V3<T>) -> V3<T> {
        V3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = V3<T>;
    #[inline(always)]
    fn sub(self, o: V3<T>) -> V3<T> {
        V3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

impl<T: Real> Neg for V3<T> {
    type Output = V3<T>;
    #[inline(always)]
    fn neg(self) -> V3<T> {
        V3 { x: -self.x, y: -self.y, z: -self.z }
    }
}

impl<T: Real> Mul<T> for V3<T> {
    type Output = V3<T>;
    #[inline(always)]
    fn mul(self, s: T) -> V3<T> {
        self.scale(s)
    }
}

impl From<Vec3> for V3<f64> {
    #[inline(always)]
    fn from(v: Vec3) -> V3<f64> {
        V3 { x: v.x, y: v.y, z: v.z }
    }
}

impl From<V3<f64>> for Vec3 {
    #[inline(always)]
    fn from(v: V3<f64>) -> Vec3 {
        Vec3::new(v.x, v.y, v.z)
    }
}

/// An RGB triple of `T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct C3<T>(pub [T; 3]);

impl<T: Real> C3<T> {
    #[inline(always)]
    pub fn splat(v: T) -> C3<T> {
        C3([v; 3])
    }
    #[inline(always)]
    pub fn zero() -> C3<T> {
        C3([T::zero(); 3])
    }
    /// A colour of parameters (or a constant) in every lane (`Real::lift`).
    #[inline(always)]
    pub fn c<P: Scalar>(rgb: Rgb<P>) -> C3<T> {
        C3([T::lift(rgb.0[0]), T::lift(rgb.0[1]), T::lift(rgb.0[2])])
    }
    #[inline(always)]
    pub fn map(self, f: impl Fn(T) -> T) -> C3<T> {
        C3([f(self.0[0]), f(self.0[1]), f(self.0[2])])
    }
    #[inline(always)]
    pub fn zip(self, o: C3<T>, f: impl Fn(T, T) -> T) -> C3<T> {
        C3([f(self.0[0], o.0[0]), f(self.0[1], o.0[1]), f(self.0[2], o.0[2])])
    }
    #[inline(always)]
    pub fn scale(self, s: T) -> C3<T> {
        let [a, b, c] = self.0;
        C3([a * s, b * s, c * s])
    }
    /// Each channel times a constant colour.
    #[inline(always)]
    pub fn tint<P: Scalar>(self, rgb: Rgb<P>) -> C3<T> {
        self * C3::c(rgb)
    }
    #[inline(always)]
    pub fn select(m: T::Mask, a: C3<T>, b: C3<T>) -> C3<T> {
        C3([T::select(m, a.0[0], b.0[0]), T::select(m, a.0[1], b.0[1]), T::select(m, a.0[2], b.0[2])])
    }
    /// The channels where `m` is set, else 0.
    #[inline(always)]
    pub fn keep(self, m: T::Mask) -> C3<T> {
        let [a, b, c] = self.0;
        C3([a.keep(m), b.keep(m), c.keep(m)])
    }
    /// Non-finite channels replaced by 0.
    #[inline(always)]
    pub fn finite_or_zero(self) -> C3<T> {
        let [a, b, c] = self.0;
        C3([a.finite_or_zero(), b.finite_or_zero(), c.finite_or_zero()])
    }
    /// Lanes whose three channels are finite.
    #[inline(always)]
    pub fn is_finite(self) -> T::Mask {
        self.0[0].is_finite() & self.0[1].is_finite() & self.0[2].is_finite()
    }
    /// Lane `i` as an f64 colour.
    #[inline(always)]
    pub fn lane(self, i: usize) -> Rgb {
        Rgb(self.0.map(|v| v.lane(i)))
    }
    #[inline(always)]
    pub fn store(self, s: [&mut [f32]; 3]) {
        let [a, b, c] = s;
        self.0[0].store(a);
        self.0[1].store(b);
        self.0[2].store(c);
    }
}

impl<T: Real> Add for C3<T> {
    type Output = C3<T>;
    #[inline(always)]
    fn add(self, o: C3<T>) -> C3<T> {
        C3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}

impl<T: Real> AddAssign for C3<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: C3<T>) {
        *self = *self + o;
    }
}

impl<T: Real> Sub for C3<T> {
    type Output = C3<T>;
    #[inline(always)]
    fn sub(self, o: C3<T>) -> C3<T> {
        C3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
}

impl<T: Real> Mul for C3<T> {
    type Output = C3<T>;
    #[inline(always)]
    fn mul(self, o: C3<T>) -> C3<T> {
        C3([self.0[0] * o.0[0], self.0[1] * o.0[1], self.0[2] * o.0[2]])
    }
}

impl<T: Real> Mul<T> for C3<T> {
    type Output = C3<T>;
    #[inline(always)]
    fn mul(self, s: T) -> C3<T> {
        self.scale(s)
    }
}

impl From<C3<f64>> for Rgb {
    #[inline(always)]
    fn from(c: C3<f64>) -> Rgb {
        Rgb(c.0)
    }
}

impl From<Rgb> for C3<f64> {
    #[inline(always)]
    fn from(c: Rgb) -> C3<f64> {
        C3(c.0)
    }
}

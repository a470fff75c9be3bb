//! Colour: linear-RGB triples (`Rgb`) and sampled spectra converted to RGB.
//!
//! brdfkit renders and evaluates in linear sRGB (Rec. 709 primaries, D65 white). Spectral data
//! (metals' eta/k, measured BRDF spectra) is converted once, at load time, by `sampled`.

pub mod sampled;

use crate::lanes::Scalar;
use serde::{Deserialize, Serialize};
use std::ops::{Add, AddAssign, Div, DivAssign, Index, IndexMut, Mul, MulAssign, Neg, Sub, SubAssign};

/// A linear-RGB triple: a reflectance, a radiance, a BSDF value or an index of refraction per
/// channel. The channels are `f64` but for a model's parameters, which may be any
/// [`Scalar`] (dual numbers for derivatives with respect to them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Rgb<S = f64>(pub [S; 3]);

impl<S: Scalar> Rgb<S> {
    /// The values, without derivatives.
    #[inline(always)]
    pub fn value(self) -> Rgb {
        Rgb(self.0.map(|v| v.value()))
    }
    /// Channel by channel.
    #[inline(always)]
    pub fn map_p(self, f: impl Fn(S) -> S) -> Rgb<S> {
        Rgb(self.0.map(f))
    }
    /// Channel by channel, of two colours.
    #[inline(always)]
    pub fn zip_p(self, o: Rgb<S>, f: impl Fn(S, S) -> S) -> Rgb<S> {
        Rgb([f(self.0[0], o.0[0]), f(self.0[1], o.0[1]), f(self.0[2], o.0[2])])
    }
    /// Luminance (Rec. 709 Y), as [`crate::math::luminance`] computes it.
    #[inline(always)]
    pub fn luminance_p(&self) -> S {
        S::c(0.212_671) * self.0[0] + S::c(0.715_160) * self.0[1] + S::c(0.072_169) * self.0[2]
    }
    /// Whether the three channels are equal (values and derivatives).
    #[inline(always)]
    pub fn is_grey(&self) -> bool {
        self.0[0] == self.0[1] && self.0[1] == self.0[2]
    }
}

impl Rgb {
    pub const ZERO: Rgb = Rgb([0.0; 3]);
    pub const ONE: Rgb = Rgb([1.0; 3]);

    #[inline]
    pub const fn new(r: f64, g: f64, b: f64) -> Rgb {
        Rgb([r, g, b])
    }
    #[inline]
    pub const fn splat(v: f64) -> Rgb {
        Rgb([v; 3])
    }
    #[inline]
    pub fn r(&self) -> f64 {
        self.0[0]
    }
    #[inline]
    pub fn g(&self) -> f64 {
        self.0[1]
    }
    #[inline]
    pub fn b(&self) -> f64 {
        self.0[2]
    }
    #[inline]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Rgb {
        Rgb([f(self.0[0]), f(self.0[1]), f(self.0[2])])
    }
    #[inline]
    pub fn zip(self, o: Rgb, f: impl Fn(f64, f64) -> f64) -> Rgb {
        Rgb([f(self.0[0], o.0[0]), f(self.0[1], o.0[1]), f(self.0[2], o.0[2])])
    }
    /// Luminance (Rec. 709 Y) of the triple.
    #[inline]
    pub fn luminance(&self) -> f64 {
        crate::math::luminance(self.0[0], self.0[1], self.0[2])
    }
    #[inline]
    pub fn max_component(&self) -> f64 {
        self.0[0].max(self.0[1]).max(self.0[2])
    }
    #[inline]
    pub fn min_component(&self) -> f64 {
        self.0[0].min(self.0[1]).min(self.0[2])
    }
    #[inline]
    pub fn average(&self) -> f64 {
        (self.0[0] + self.0[1] + self.0[2]) / 3.0
    }
    #[inline]
    pub fn is_black(&self) -> bool {
        self.0.iter().all(|&c| c == 0.0)
    }
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|c| c.is_finite())
    }
    #[inline]
    pub fn has_nan(&self) -> bool {
        self.0.iter().any(|c| c.is_nan())
    }
    #[inline]
    pub fn clamp(self, lo: f64, hi: f64) -> Rgb {
        self.map(|c| c.clamp(lo, hi))
    }
    #[inline]
    pub fn sqrt(self) -> Rgb {
        self.map(|c| c.max(0.0).sqrt())
    }
    #[inline]
    pub fn powf(self, e: Rgb) -> Rgb {
        self.zip(e, f64::powf)
    }
    #[inline]
    pub fn exp(self) -> Rgb {
        self.map(f64::exp)
    }
}

impl From<f64> for Rgb {
    fn from(v: f64) -> Rgb {
        Rgb::splat(v)
    }
}

impl From<[f64; 3]> for Rgb {
    fn from(v: [f64; 3]) -> Rgb {
        Rgb(v)
    }
}

impl<S> Index<usize> for Rgb<S> {
    type Output = S;
    fn index(&self, i: usize) -> &S {
        &self.0[i]
    }
}
impl<S> IndexMut<usize> for Rgb<S> {
    fn index_mut(&mut self, i: usize) -> &mut S {
        &mut self.0[i]
    }
}

macro_rules! rgb_binop {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt) => {
        impl $tr for Rgb {
            type Output = Rgb;
            #[inline]
            fn $f(self, o: Rgb) -> Rgb {
                Rgb([self.0[0] $op o.0[0], self.0[1] $op o.0[1], self.0[2] $op o.0[2]])
            }
        }
        impl $tr<f64> for Rgb {
            type Output = Rgb;
            #[inline]
            fn $f(self, o: f64) -> Rgb {
                Rgb([self.0[0] $op o, self.0[1] $op o, self.0[2] $op o])
            }
        }
        impl $tra for Rgb {
            #[inline]
            fn $fa(&mut self, o: Rgb) {
                *self = *self $op o;
            }
        }
        impl $tra<f64> for Rgb {
            #[inline]
            fn $fa(&mut self, o: f64) {
                *self = *self $op o;
            }
        }
    };
}
rgb_binop!(Add, add, AddAssign, add_assign, +);
rgb_binop!(Sub, sub, SubAssign, sub_assign, -);
rgb_binop!(Mul, mul, MulAssign, mul_assign, *);
rgb_binop!(Div, div, DivAssign, div_assign, /);

impl Mul<Rgb> for f64 {
    type Output = Rgb;
    #[inline]
    fn mul(self, o: Rgb) -> Rgb {
        o * self
    }
}

impl Neg for Rgb {
    type Output = Rgb;
    #[inline]
    fn neg(self) -> Rgb {
        self.map(|c| -c)
    }
}

impl std::iter::Sum for Rgb {
    fn sum<I: Iterator<Item = Rgb>>(iter: I) -> Rgb {
        iter.fold(Rgb::ZERO, |a, b| a + b)
    }
}

impl std::fmt::Display for Rgb {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({:.6}, {:.6}, {:.6})", self.0[0], self.0[1], self.0[2])
    }
}

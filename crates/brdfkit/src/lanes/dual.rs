//! Forward-mode dual numbers as a one-lane number type: an `f64` value carried together with its
//! partial derivatives, so that a model written over [`Real`] can be differentiated exactly.

use std::f64::consts::FRAC_2_SQRT_PI;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use super::{Real, Scalar};

/// The number of independent variables a [`Dual`] carries derivatives for.
pub const DUAL_N: usize = 8;

/// sqrt(pi) / 2, the derivative of erfinv at 0.
const SQRT_PI_2: f64 = 1.0 / FRAC_2_SQRT_PI;

/// A value and its partial derivatives with respect to up to [`DUAL_N`] independent variables:
/// forward-mode automatic differentiation (Griewank & Walther, "Evaluating Derivatives", 2nd
/// ed., SIAM 2008, ch. 3), one lane at `f64` precision.
///
/// Evaluating a model with its parameters and directions all `Dual`, the parameters to be
/// differentiated made variables ([`Dual::var`], one slot each) and everything else constants
/// ([`Dual::constant`]), gives the model's value exactly as the `f64` level computes it, and in
/// `d` its exact (to rounding) derivatives with respect to those parameters: the Jacobian a
/// least-squares fit or a sensitivity study needs, without finite differences.
///
/// Values are those of the `f64` implementation of [`Real`]; derivatives follow by the chain
/// rule. Comparisons, masks and `is_finite`/`is_nan` look at the value only, and `select`,
/// `min` and `max` take the whole chosen operand, so that a branch contributes the derivative
/// of the branch taken. Piecewise-constant functions (`floor`, `gather`, integer conversions)
/// have derivative 0. A zero derivative stays zero through every operation (0 times an
/// infinite factor is 0), so that constants stay constants.
///
/// At a singular point of an elementary function, where its derivative would be infinite or
/// NaN (`sqrt` and `ln` at 0, `powf` at a zero base, `acos`/`asin` at +-1, `erfinv` at +-1,
/// `atan2` at the origin), the derivative is taken as 0, so that a model's well-defined limit
/// values keep finite derivatives; `abs` has derivative 0 at 0. The arithmetic operators keep
/// IEEE 754 rules (dividing a variable by zero gives infinite or NaN derivatives, as it gives
/// an infinite or NaN value).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual {
    /// The value.
    pub v: f64,
    /// The partial derivatives of the value with respect to each variable slot.
    pub d: [f64; DUAL_N],
}

impl Dual {
    /// A constant: all derivatives 0.
    #[inline(always)]
    pub const fn constant(v: f64) -> Dual {
        Dual { v, d: [0.0; DUAL_N] }
    }

    /// The independent variable of slot `slot`, with value `v` (derivative 1 in that slot, 0 in
    /// the others); a constant when `slot >= DUAL_N`.
    #[inline(always)]
    pub const fn var(v: f64, slot: usize) -> Dual {
        let mut d = [0.0; DUAL_N];
        if slot < DUAL_N {
            d[slot] = 1.0;
        }
        Dual { v, d }
    }

    /// The value `v` of a function of `self` whose derivative there is `k`.
    #[inline(always)]
    fn chain(self, v: f64, k: f64) -> Dual {
        Dual { v, d: self.d.map(|x| scale(x, k)) }
    }

    /// The value `v` of a function of `a` and `b` whose partial derivatives there are `ka` and
    /// `kb`.
    #[inline(always)]
    fn chain2(v: f64, a: Dual, ka: f64, b: Dual, kb: f64) -> Dual {
        Dual { v, d: std::array::from_fn(|i| scale(a.d[i], ka) + scale(b.d[i], kb)) }
    }
}

/// A chain-rule factor, or 0 where it is infinite or NaN (a singular point).
#[inline(always)]
fn regular(k: f64) -> f64 {
    if k.is_finite() { k } else { 0.0 }
}

/// `d k`, but 0 where `d` is 0 whatever `k` is (infinite or NaN included): a zero derivative
/// stays zero, so that constants stay constants.
#[inline(always)]
fn scale(d: f64, k: f64) -> f64 {
    if d == 0.0 { 0.0 } else { d * k }
}

impl Add for Dual {
    type Output = Dual;
    #[inline(always)]
    fn add(self, o: Dual) -> Dual {
        Dual { v: self.v + o.v, d: std::array::from_fn(|i| self.d[i] + o.d[i]) }
    }
}

impl Sub for Dual {
    type Output = Dual;
    #[inline(always)]
    fn sub(self, o: Dual) -> Dual {
        Dual { v: self.v - o.v, d: std::array::from_fn(|i| self.d[i] - o.d[i]) }
    }
}

impl Mul for Dual {
    type Output = Dual;
    #[inline(always)]
    fn mul(self, o: Dual) -> Dual {
        Dual::chain2(self.v * o.v, self, o.v, o, self.v)
    }
}

impl Div for Dual {
    type Output = Dual;
    /// (a / b)' = a' / b - (a / b) b' / b.
    #[inline(always)]
    fn div(self, o: Dual) -> Dual {
        let q = self.v / o.v;
        Dual::chain2(q, self, 1.0 / o.v, o, -q / o.v)
    }
}

impl Neg for Dual {
    type Output = Dual;
    #[inline(always)]
    fn neg(self) -> Dual {
        Dual { v: -self.v, d: self.d.map(|x| -x) }
    }
}

impl AddAssign for Dual {
    #[inline(always)]
    fn add_assign(&mut self, o: Dual) {
        *self = *self + o;
    }
}

impl SubAssign for Dual {
    #[inline(always)]
    fn sub_assign(&mut self, o: Dual) {
        *self = *self - o;
    }
}

impl MulAssign for Dual {
    #[inline(always)]
    fn mul_assign(&mut self, o: Dual) {
        *self = *self * o;
    }
}

impl DivAssign for Dual {
    #[inline(always)]
    fn div_assign(&mut self, o: Dual) {
        *self = *self / o;
    }
}

impl Real for Dual {
    type Mask = bool;
    type U = u32;
    const LANES: usize = 1;
    const EPSILON: f64 = f64::EPSILON;

    #[inline(always)]
    fn c(v: f64) -> Dual {
        Dual::constant(v)
    }
    /// A parameter keeps its derivatives.
    #[inline(always)]
    fn lift<P: Scalar>(p: P) -> Dual {
        p.dual()
    }
    #[inline(always)]
    fn lane(self, _i: usize) -> f64 {
        self.v
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Dual {
        Dual::constant(f(0))
    }
    #[inline(always)]
    fn load(s: &[f32]) -> Dual {
        Dual::constant(s[0] as f64)
    }
    #[inline(always)]
    fn store(self, s: &mut [f32]) {
        s[0] = self.v as f32;
    }
    #[inline(always)]
    fn mul_add(self, a: Dual, b: Dual) -> Dual {
        let v = <f64 as Real>::mul_add(self.v, a.v, b.v);
        Dual { v, d: std::array::from_fn(|i| scale(self.d[i], a.v) + scale(a.d[i], self.v) + b.d[i]) }
    }
    /// Derivative 1 / (2 sqrt(x)), 0 at x = 0 (and below).
    #[inline(always)]
    fn sqrt(self) -> Dual {
        let v = <f64 as Real>::sqrt(self.v);
        self.chain(v, regular(0.5 / v))
    }
    /// Derivative sign(x), 0 at x = 0.
    #[inline(always)]
    fn abs(self) -> Dual {
        let k = if self.v > 0.0 {
            1.0
        } else if self.v < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.chain(<f64 as Real>::abs(self.v), k)
    }
    #[inline(always)]
    fn min(self, o: Dual) -> Dual {
        if self.v < o.v { self } else { o }
    }
    #[inline(always)]
    fn max(self, o: Dual) -> Dual {
        if self.v > o.v { self } else { o }
    }
    #[inline(always)]
    fn floor(self) -> Dual {
        Dual::constant(<f64 as Real>::floor(self.v))
    }
    /// Derivative +-1 with respect to `self` (+1 where `self` keeps its sign bit), 0 with
    /// respect to `sign`.
    #[inline(always)]
    fn copysign(self, sign: Dual) -> Dual {
        let k = if self.v.is_sign_negative() == sign.v.is_sign_negative() { 1.0 } else { -1.0 };
        self.chain(<f64 as Real>::copysign(self.v, sign.v), k)
    }
    #[inline(always)]
    fn lt(self, o: Dual) -> bool {
        self.v < o.v
    }
    #[inline(always)]
    fn le(self, o: Dual) -> bool {
        self.v <= o.v
    }
    #[inline(always)]
    fn gt(self, o: Dual) -> bool {
        self.v > o.v
    }
    #[inline(always)]
    fn ge(self, o: Dual) -> bool {
        self.v >= o.v
    }
    #[inline(always)]
    fn eq(self, o: Dual) -> bool {
        self.v == o.v
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        self.v.is_finite()
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        self.v.is_nan()
    }
    #[inline(always)]
    fn select(m: bool, a: Dual, b: Dual) -> Dual {
        if m { a } else { b }
    }
    #[inline(always)]
    fn exp(self) -> Dual {
        let v = <f64 as Real>::exp(self.v);
        self.chain(v, v)
    }
    /// Derivative 1 / x, 0 at x = 0.
    #[inline(always)]
    fn ln(self) -> Dual {
        self.chain(<f64 as Real>::ln(self.v), regular(1.0 / self.v))
    }
    /// d(x^e) = e x^(e-1) dx + x^e ln(x) de; a term that is infinite or NaN is 0, and the term
    /// in de is 0 at x = 0.
    #[inline(always)]
    fn powf(self, e: Dual) -> Dual {
        let (x, y) = (self.v, e.v);
        let v = <f64 as Real>::powf(x, y);
        let kx = regular(y * <f64 as Real>::powf(x, y - 1.0));
        let ke = if x == 0.0 { 0.0 } else { regular(v * <f64 as Real>::ln(x)) };
        Dual::chain2(v, self, kx, e, ke)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Dual, Dual) {
        let (s, c) = <f64 as Real>::sin_cos(self.v);
        (self.chain(s, c), self.chain(c, -s))
    }
    /// d atan2(y, x) = (x dy - y dx) / (x^2 + y^2), 0 at the origin.
    #[inline(always)]
    fn atan2(self, x: Dual) -> Dual {
        let v = <f64 as Real>::atan2(self.v, x.v);
        // Divided by the hypotenuse twice, so that x^2 + y^2 neither overflows nor underflows.
        let h = self.v.hypot(x.v);
        Dual::chain2(v, self, regular(x.v / h / h), x, regular(-self.v / h / h))
    }
    #[inline(always)]
    fn atan(self) -> Dual {
        let x = self.v;
        self.chain(<f64 as Real>::atan(x), 1.0 / (1.0 + x * x))
    }
    /// Derivative -1 / sqrt(1 - x^2) inside (-1, 1), 0 elsewhere (where the argument is clamped).
    #[inline(always)]
    fn acos(self) -> Dual {
        let x = self.v;
        let k = if x > -1.0 && x < 1.0 { -1.0 / ((1.0 - x) * (1.0 + x)).sqrt() } else { 0.0 };
        self.chain(<f64 as Real>::acos(x), k)
    }
    /// Derivative 1 / sqrt(1 - x^2) inside (-1, 1), 0 elsewhere (where the argument is clamped).
    #[inline(always)]
    fn asin(self) -> Dual {
        let x = self.v;
        let k = if x > -1.0 && x < 1.0 { 1.0 / ((1.0 - x) * (1.0 + x)).sqrt() } else { 0.0 };
        self.chain(<f64 as Real>::asin(x), k)
    }
    #[inline(always)]
    fn erf(self) -> Dual {
        let x = self.v;
        self.chain(<f64 as Real>::erf(x), FRAC_2_SQRT_PI * <f64 as Real>::exp(-x * x))
    }
    #[inline(always)]
    fn erfc(self) -> Dual {
        let x = self.v;
        self.chain(<f64 as Real>::erfc(x), -FRAC_2_SQRT_PI * <f64 as Real>::exp(-x * x))
    }
    /// (exp(-x^2), erfc(x)), with derivatives -2x exp(-x^2) and -2/sqrt(pi) exp(-x^2).
    #[inline(always)]
    fn gauss_erfc(self) -> (Dual, Dual) {
        let x = self.v;
        let (g, e) = <f64 as Real>::gauss_erfc(x);
        (self.chain(g, -2.0 * x * g), self.chain(e, -FRAC_2_SQRT_PI * g))
    }
    /// Derivative sqrt(pi)/2 exp(erfinv(x)^2), 0 at +-1 (and beyond).
    #[inline(always)]
    fn erfinv(self) -> Dual {
        let y = <f64 as Real>::erfinv(self.v);
        self.chain(y, regular(SQRT_PI_2 * <f64 as Real>::exp(y * y)))
    }
    #[inline(always)]
    fn gather(table: &[f32], idx: Dual) -> Dual {
        Dual::constant(<f64 as Real>::gather(table, idx.v))
    }
    #[inline(always)]
    fn gather_u(table: &[f32], idx: u32) -> Dual {
        Dual::constant(<f64 as Real>::gather_u(table, idx))
    }
    #[inline(always)]
    fn from_u(u: u32) -> Dual {
        Dual::constant(<f64 as Real>::from_u(u))
    }
    #[inline(always)]
    fn to_u(self) -> u32 {
        <f64 as Real>::to_u(self.v)
    }
    #[inline(always)]
    fn unit(u: u32) -> Dual {
        Dual::constant(<f64 as Real>::unit(u))
    }
    /// Derivative 1 + tan(x)^2 = 1 / cos(x)^2.
    #[inline(always)]
    fn tan(self) -> Dual {
        let t = <f64 as Real>::tan(self.v);
        self.chain(t, regular(1.0 + t * t))
    }
    /// Derivative n x^(n-1) (0 for n = 0).
    #[inline(always)]
    fn powi(self, n: u32) -> Dual {
        let x = self.v;
        let k = if n == 0 { 0.0 } else { n as f64 * <f64 as Real>::powi(x, n - 1) };
        self.chain(<f64 as Real>::powi(x, n), k)
    }
}

/// A dual number as a model parameter: the fitter seeds its fitted parameters as variables.
impl Scalar for Dual {
    #[inline(always)]
    fn value(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn seeded(v: f64, slot: Option<usize>) -> Dual {
        match slot {
            Some(s) => Dual::var(v, s),
            None => Dual::constant(v),
        }
    }
    #[inline(always)]
    fn dual(self) -> Dual {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fourth-order central difference (f(x-2h) - 8 f(x-h) + 8 f(x+h) - f(x+2h)) / 12h, with
    /// a step relative to |x| (at least 1e-6).
    fn fd(f: impl Fn(f64) -> f64, x: f64) -> f64 {
        let h = 1e-4 * x.abs().max(0.01);
        (f(x - 2.0 * h) - 8.0 * f(x - h) + 8.0 * f(x + h) - f(x + 2.0 * h)) / (12.0 * h)
    }

    /// Relative agreement 1e-6 (with a floor of 1e-3 on the scale, for derivatives near 0).
    fn close(what: &str, a: f64, b: f64) {
        let scale = a.abs().max(b.abs()).max(1e-3);
        assert!((a - b).abs() <= 1e-6 * scale, "{what}: dual {a}, finite difference {b}");
    }

    /// The same value as f64's, bit for bit (NaN matching NaN).
    fn same(what: &str, a: f64, b: f64) {
        assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{what}: dual value {a}, f64 {b}");
    }

    /// `fdual` (over `Dual`) against `ff` (over f64) at each point: the value exactly, the derivative
    /// within 1e-6; every other slot 0.
    fn check1(name: &str, fdual: impl Fn(Dual) -> Dual, ff: impl Fn(f64) -> f64, xs: &[f64]) {
        for &x in xs {
            let r = fdual(Dual::var(x, 2));
            same(&format!("{name}({x})"), r.v, ff(x));
            close(&format!("{name}'({x})"), r.d[2], fd(&ff, x));
            for (i, &di) in r.d.iter().enumerate() {
                assert!(i == 2 || di == 0.0, "{name}({x}): slot {i} is {di}");
            }
        }
    }

    /// A function of two variables, in slots 0 and 5: both partials against finite differences.
    fn check2(name: &str, fdual: impl Fn(Dual, Dual) -> Dual, ff: impl Fn(f64, f64) -> f64, pts: &[(f64, f64)]) {
        for &(x, y) in pts {
            let r = fdual(Dual::var(x, 0), Dual::var(y, 5));
            same(&format!("{name}({x}, {y})"), r.v, ff(x, y));
            close(&format!("d{name}/dx({x}, {y})"), r.d[0], fd(|t| ff(t, y), x));
            close(&format!("d{name}/dy({x}, {y})"), r.d[5], fd(|t| ff(x, t), y));
            for (i, &di) in r.d.iter().enumerate() {
                assert!(i == 0 || i == 5 || di == 0.0, "{name}({x}, {y}): slot {i} is {di}");
            }
        }
    }

    fn grid(xs: &[f64], ys: &[f64]) -> Vec<(f64, f64)> {
        xs.iter().flat_map(|&x| ys.iter().map(move |&y| (x, y))).collect()
    }

    const GENERAL: [f64; 7] = [-3.1, -1.2, -0.4, 0.0, 0.3, 1.7, 4.5];

    #[test]
    fn constructors() {
        let c = Dual::constant(2.5);
        assert_eq!(c, Dual { v: 2.5, d: [0.0; DUAL_N] });
        let x = Dual::var(1.5, 3);
        assert_eq!(x.v, 1.5);
        assert_eq!(x.d, [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(Dual::var(1.5, DUAL_N), Dual::constant(1.5));
        assert_eq!(Dual::var(1.5, usize::MAX), Dual::constant(1.5));
        assert_eq!(<Dual as Real>::c(0.25), Dual::constant(0.25));
        assert_eq!(Dual::from_fn(|i| 3.0 + i as f64), Dual::constant(3.0));
        assert_eq!(Dual::load(&[0.1f32, 7.0]), Dual::constant(0.1f32 as f64));
        let mut s = [0.0f32; 2];
        Dual::var(0.3, 0).store(&mut s);
        assert_eq!(s, [0.3f32, 0.0]);
        assert_eq!(Dual::var(4.0, 1).lane(0), 4.0);
        let rows = Dual::load_rows(&[1.0, 2.0, 3.0]);
        assert_eq!(rows.map(|r| r.v), [1.0, 2.0, 3.0]);
        let mut out = [0.0f32; 3];
        Dual::store_rows([Dual::var(4.0, 0), Dual::constant(5.0), Dual::constant(6.0)], &mut out);
        assert_eq!(out, [4.0, 5.0, 6.0]);
    }

    #[test]
    fn arithmetic() {
        let pts = grid(&[-2.3, -0.5, 0.7, 3.0], &[-1.9, -0.2, 0.6, 5.0]);
        check2("add", |a, b| a + b, |a, b| a + b, &pts);
        check2("sub", |a, b| a - b, |a, b| a - b, &pts);
        check2("mul", |a, b| a * b, |a, b| a * b, &pts);
        check2("div", |a, b| a / b, |a, b| a / b, &pts);
        check2("neg", |a, b| -a * b, |a, b| -a * b, &pts);
        check2(
            "assign",
            |a, b| {
                let mut r = a;
                r += b;
                r *= a;
                r -= b;
                r /= b;
                r
            },
            |a, b| ((a + b) * a - b) / b,
            &pts,
        );
        check2("mul_add", |a, b| a.mul_add(b, a), |a, b| <f64 as Real>::mul_add(a, b, a), &pts);
        check2("mul_add2", |a, b| b.mul_add(b, a * a), |a, b| <f64 as Real>::mul_add(b, b, a * a), &pts);
        check2("lerp", |a, b| Dual::lerp(a, b, a * b), |a, b| <f64 as Real>::lerp(a, b, a * b), &pts);
        check1("recip", Dual::recip, <f64 as Real>::recip, &[-3.0, -0.2, 0.1, 1.0, 40.0]);
        check1("sqr", Dual::sqr, <f64 as Real>::sqr, &GENERAL);
    }

    /// Independent slots stay independent through a product (and its square).
    #[test]
    fn slots() {
        let (x, y) = (Dual::var(1.7, 1), Dual::var(-0.6, 6));
        let p = x * y;
        assert_eq!(p.v, 1.7 * -0.6);
        assert_eq!(p.d, [0.0, -0.6, 0.0, 0.0, 0.0, 0.0, 1.7, 0.0]);
        let q = p * p + x;
        assert_eq!(q.d[1], 2.0 * p.v * -0.6 + 1.0);
        assert_eq!(q.d[6], 2.0 * p.v * 1.7);
        assert!(q.d.iter().enumerate().all(|(i, &di)| i == 1 || i == 6 || di == 0.0));
        // Two variables of the same value keep separate partials.
        let (a, b) = (Dual::var(2.0, 0), Dual::var(2.0, 7));
        let r = (a * b).exp();
        assert!((r.d[0] - 2.0 * r.v).abs() < 1e-12 * r.v && (r.d[7] - 2.0 * r.v).abs() < 1e-12 * r.v);
    }

    #[test]
    fn elementary() {
        check1("exp", Dual::exp, <f64 as Real>::exp, &GENERAL);
        check1("ln", Dual::ln, <f64 as Real>::ln, &[1e-3, 0.05, 0.3, 1.0, 7.0, 1e3]);
        check1("sqrt", Dual::sqrt, <f64 as Real>::sqrt, &[1e-3, 0.05, 0.25, 1.0, 2.0, 100.0]);
        check1("safe_sqrt", Dual::safe_sqrt, <f64 as Real>::safe_sqrt, &[1e-3, 0.25, 2.0]);
        check1("sin", |x| x.sin_cos().0, |x| <f64 as Real>::sin_cos(x).0, &GENERAL);
        check1("cos", |x| x.sin_cos().1, |x| <f64 as Real>::sin_cos(x).1, &GENERAL);
        check1("tan", Dual::tan, <f64 as Real>::tan, &[-1.2, -0.3, 0.0, 0.5, 1.0, 1.4]);
        check1("atan", Dual::atan, <f64 as Real>::atan, &[-5.0, -0.3, 0.0, 0.8, 2.0, 40.0]);
        let unit = [-0.99, -0.7, -0.2, 0.0, 0.3, 0.6, 0.9, 0.99];
        check1("acos", Dual::acos, <f64 as Real>::acos, &unit);
        check1("asin", Dual::asin, <f64 as Real>::asin, &unit);
        let e = [-3.0, -1.3, -0.7, 0.0, 0.4, 0.9, 1.5, 2.6, 4.0];
        check1("erf", Dual::erf, <f64 as Real>::erf, &e);
        check1("erfc", Dual::erfc, <f64 as Real>::erfc, &e);
        check1("gauss", |x| x.gauss_erfc().0, |x| <f64 as Real>::gauss_erfc(x).0, &e);
        check1("gauss_erfc", |x| x.gauss_erfc().1, |x| <f64 as Real>::gauss_erfc(x).1, &e);
        for &x in &e {
            // The erfc of `gauss_erfc` is `erfc`, derivative included.
            assert_eq!(Dual::var(x, 0).gauss_erfc().1, Dual::var(x, 0).erfc());
        }
        let inv = [-0.95, -0.6, -0.3, 0.0, 0.2, 0.45, 0.7, 0.9, 0.99];
        check1("erfinv", Dual::erfinv, <f64 as Real>::erfinv, &inv);
        for n in 0..7 {
            check1(&format!("powi{n}"), |x| x.powi(n), |x| <f64 as Real>::powi(x, n), &[-1.3, -0.4, 0.7, 2.0]);
        }
        // The trait's default powi (repeated squaring) agrees with the override's derivative.
        let x = Dual::var(1.3, 0);
        let (r, p) = (x.powi(5), x * x * x * x * x);
        assert!((r.d[0] - p.d[0]).abs() < 1e-12 * p.d[0]);
    }

    #[test]
    fn binary_functions() {
        let bases = [0.05, 0.5, 1.0, 2.3, 10.0];
        let exps = [-1.5, -0.5, 0.3, 1.0, 2.5, 7.0];
        check2("powf", Dual::powf, <f64 as Real>::powf, &grid(&bases, &exps));
        // Every quadrant, away from the branch cut on the negative x axis.
        let pts =
            [(0.3, 1.0), (1.0, -0.2), (-0.7, -0.5), (-2.0, 0.1), (1e-3, 1.0), (5.0, 0.0), (0.0, 2.0), (-0.4, 3.0)];
        check2("atan2", Dual::atan2, <f64 as Real>::atan2, &pts);
        // Tiny arguments: x^2 + y^2 would underflow.
        let r = Dual::var(3e-170, 0).atan2(Dual::var(4e-170, 1));
        close("atan2 tiny dy", r.d[0], 0.16e170);
        close("atan2 tiny dx", r.d[1], -0.12e170);
    }

    #[test]
    fn piecewise() {
        let pts = grid(&[-2.0, -0.5, 0.5, 3.0], &[-1.0, 0.25, 2.5]);
        check2("min", Dual::min, <f64 as Real>::min, &pts);
        check2("max", Dual::max, <f64 as Real>::max, &pts);
        check2("clamp", |x, y| x.clamp(y, y + Dual::c(1.0)), |x, y| <f64 as Real>::clamp(x, y, y + 1.0), &pts);
        check2("select", |x, y| Dual::select(x.lt(y), x * y, x + y), |x, y| if x < y { x * y } else { x + y }, &pts);
        check1("abs", Dual::abs, <f64 as Real>::abs, &[-3.0, -0.2, 0.1, 5.0]);
        check1("floor", Dual::floor, <f64 as Real>::floor, &[-2.7, -0.5, 0.3, 4.6]);
        for (x, s) in grid(&[-2.0, -0.3, 0.4, 1.5], &[-1.0, 3.0]) {
            let r = Dual::var(x, 0).copysign(Dual::var(s, 1));
            same("copysign", r.v, <f64 as Real>::copysign(x, s));
            close("copysign'", r.d[0], fd(|t| <f64 as Real>::copysign(t, s), x));
            assert_eq!(r.d[1], 0.0);
        }
        // Equal operands take `o`, and NaN takes `o`: x.max(lo).min(hi) maps NaN to lo, whole.
        let (a, b) = (Dual::var(1.0, 0), Dual::var(1.0, 1));
        assert_eq!(a.min(b), b);
        assert_eq!(a.max(b), b);
        let (nan, lo, hi) = (Dual::var(f64::NAN, 0), Dual::var(-1.0, 1), Dual::var(2.0, 2));
        assert_eq!(nan.max(lo).min(hi), lo);
        assert_eq!(nan.clamp(lo, hi), lo);
        assert_eq!(lo.min(nan).d, nan.d);
        // Comparisons and masks on the value only.
        let (x, y) = (Dual::var(1.0, 0), Dual::constant(1.0));
        assert!(x.eq(y) && x.le(y) && x.ge(y) && !x.lt(y) && !x.gt(y));
        assert!(x.is_finite() && !x.is_nan() && nan.is_nan() && !nan.is_finite());
        assert_eq!(Dual::var(f64::INFINITY, 0).finite_or_zero(), Dual::constant(0.0));
        assert_eq!(x.keep(false), Dual::constant(0.0));
        assert_eq!(x.keep(true), x);
    }

    #[test]
    fn integers_and_tables() {
        let table = [1.0f32, 2.5, -4.0];
        assert_eq!(Dual::gather(&table, Dual::var(1.0, 0)), Dual::constant(2.5));
        assert_eq!(Dual::gather(&table, Dual::var(9.0, 0)), Dual::constant(-4.0));
        assert_eq!(Dual::gather(&table, Dual::var(f64::NAN, 0)), Dual::constant(1.0));
        assert_eq!(Dual::gather(&[], Dual::var(0.0, 0)), Dual::constant(0.0));
        assert_eq!(Dual::gather_u(&table, 2), Dual::constant(-4.0));
        assert_eq!(Dual::gather_u(&table, u32::MAX), Dual::constant(-4.0));
        assert_eq!(Dual::from_u(77), Dual::constant(77.0));
        assert_eq!(Dual::var(7.9, 0).to_u(), 7);
        assert_eq!(Dual::var(-3.0, 0).to_u(), 0);
        assert_eq!(Dual::var(f64::NAN, 0).to_u(), 0);
        assert_eq!(Dual::unit(1 << 31), Dual::constant(0.5));
        assert_eq!(Dual::unit(u32::MAX).v, <f64 as Real>::unit(u32::MAX));
    }

    /// The derivatives at singular points are finite (0 by the convention, or the one-sided
    /// limit where that exists).
    #[test]
    fn singular_points() {
        let finite = |r: Dual| r.d.iter().all(|d| d.is_finite());
        let z = Dual::var(0.0, 0);
        let s = z.sqrt();
        assert_eq!((s.v, s.d[0]), (0.0, 0.0));
        assert!(finite(Dual::var(-0.0, 0).sqrt()) && finite(Dual::var(-1.0, 0).sqrt()));
        assert_eq!(Dual::var(-1e-300, 0).safe_sqrt(), Dual::constant(0.0));
        let a = z.abs();
        assert_eq!((a.v, a.d[0]), (0.0, 0.0));
        assert_eq!(Dual::var(-0.0, 0).abs().d[0], 0.0);
        let l = z.ln();
        assert_eq!((l.v, l.d[0]), (f64::NEG_INFINITY, 0.0));

        // powf at x = 0: 0^0 = 1, and both partials finite.
        for e in [-1.0, 0.0, 0.5, 1.0, 2.0, 3.5] {
            let r = z.powf(Dual::var(e, 1));
            same("0^e", r.v, <f64 as Real>::powf(0.0, e));
            assert!(finite(r), "powf(0, {e}): {:?}", r.d);
            assert_eq!(r.d[1], 0.0);
        }
        let one = z.powf(Dual::var(0.0, 1));
        assert_eq!((one.v, one.d[0], one.d[1]), (1.0, 0.0, 0.0));
        // x^1 and x^2 at 0 have their true derivatives 1 and 0; x^0.5 has 0 by the convention.
        assert_eq!(z.powf(Dual::constant(1.0)).d[0], 1.0);
        assert_eq!(z.powf(Dual::constant(2.0)).d[0], 0.0);
        assert_eq!(z.powf(Dual::constant(0.5)).d[0], 0.0);

        // acos and asin: 0 at +-1 and outside the clamp range, values as clamped.
        for x in [-1.5, -1.0, 1.0, 1.0 + 1e-12, 3.0] {
            let (c, s) = (Dual::var(x, 0).acos(), Dual::var(x, 0).asin());
            same("acos", c.v, <f64 as Real>::acos(x));
            same("asin", s.v, <f64 as Real>::asin(x));
            assert_eq!((c.d[0], s.d[0]), (0.0, 0.0), "acos/asin at {x}");
        }
        // erfinv: +-infinity at +-1 with derivative 0; large but finite just inside.
        for x in [-1.0, 1.0, 2.0] {
            let r = Dual::var(x, 0).erfinv();
            assert!(r.v.is_infinite() && r.d[0] == 0.0, "erfinv({x}) = {r:?}");
        }
        let r = Dual::var(1.0 - 1e-15, 0).erfinv();
        assert!(r.d[0].is_finite() && r.d[0] > 1e13);
        // atan2 at the origin.
        let r = Dual::var(0.0, 0).atan2(Dual::var(0.0, 1));
        assert_eq!((r.v, r.d[0], r.d[1]), (0.0, 0.0, 0.0));
        // NaN derivatives never come from the elementary functions of a constant.
        for x in [0.0, -0.0, 1.0, -1.0, f64::INFINITY] {
            let c = Dual::constant(x);
            for r in [c.sqrt(), c.ln(), c.acos(), c.asin(), c.erfinv(), c.powf(c), c.atan2(c), c.exp(), c.erfc()] {
                assert_eq!(r.d, [0.0; DUAL_N], "{x}");
            }
        }
    }
}

//! The environment's lookups and importance sampling, written once over any number type
//! (`f64` for one direction, f32 SIMD lanes for a packet of directions): the coordinates of a
//! direction, the bilinear lookup of the texels (gathers), and the two alias-table picks.

use super::{CELL_P_UNIT, EnvMap, PDF};
use brdfkit::lanes::{C3, Real, UInt, V3};
use std::f64::consts::PI;

/// Directions drawn by [`EnvMap::sample_lanes`], lane by lane.
#[derive(Clone, Copy, Debug)]
pub struct EnvSample<T: Real> {
    /// Unit world direction.
    pub dir: V3<T>,
    /// Radiance arriving from it.
    pub le: C3<T>,
    /// Its solid-angle density.
    pub pdf: T,
    /// The lanes with a sample (a positive, finite density).
    pub ok: T::Mask,
}

/// `frac` in [0, 1) remapped to [0, 1) after an alias table's choice: frac / p where the entry
/// was kept (frac < p), else (frac - p) / (1 - p).
#[inline(always)]
fn remap<T: Real>(keep: T::Mask, frac: T, p: T) -> T {
    let num = T::select(keep, frac, frac - p);
    let den = T::select(keep, p, T::one() - p);
    (num / den).clamp(T::zero(), T::one())
}

impl EnvMap {
    /// Texture coordinates (u, v) of unit world directions d = (x, y, z):
    /// u = atan2(x, -z) / (2 pi) wrapped to [0, 1), v = acos(y) / pi.
    #[inline(always)]
    pub(crate) fn uv<T: Real>(d: V3<T>) -> (T, T) {
        let u = d.x.atan2(-d.z) * T::c(0.5 / PI);
        let u = T::select(u.lt(T::zero()), u + T::one(), u);
        let u = T::select(u.ge(T::one()), u - T::one(), u);
        (u, d.y.acos() * T::c(1.0 / PI))
    }

    /// The world direction at texture coordinates (u, v), and sin(theta) = sin(pi v).
    #[inline(always)]
    pub(crate) fn direction<T: Real>(u: T, v: T) -> (V3<T>, T) {
        let (st, ct) = (v * T::c(PI)).sin_cos();
        let (sp, cp) = (u * T::c(2.0 * PI)).sin_cos();
        (V3::new(st * sp, ct, -(st * cp)), st)
    }

    /// The cell containing (u, v) (its top-left texel's column and row) and the fractions
    /// within it. Pixel column i sits at u = (i + 1/2) / W (wrapping), row j at v = j / (H - 1).
    #[inline(always)]
    pub(crate) fn locate<T: Real>(&self, u: T, v: T) -> (T::U, T::U, T, T) {
        let w = T::c(self.width as f64);
        let x = u.mul_add(w, T::c(-0.5));
        let x = T::select(x.lt(T::zero()), x + w, x);
        let y = v * T::c((self.height - 1) as f64);
        let i = x.floor().to_u().min(T::U::splat(self.width as u32 - 1));
        let j = y.floor().to_u().min(T::U::splat(self.height as u32 - 2));
        let fx = (x - T::from_u(i)).clamp(T::zero(), T::one());
        let fy = (y - T::from_u(j)).clamp(T::zero(), T::one());
        (i, j, fx, fy)
    }

    /// The bilinear interpolation in cell (`i`, `j`) at fractions (`fx`, `fy`), and (with
    /// `with_pdf`) the cell's density in (u, v).
    #[inline(always)]
    pub(crate) fn bilerp<T: Real>(&self, i: T::U, j: T::U, fx: T, fy: T, with_pdf: bool) -> (C3<T>, T) {
        let stride = self.width as u32 + 1;
        let flat = self.texels.as_flattened();
        // Float index of the cell's top-left texel, and of its neighbours right and below.
        let a = j.wrapping_mul(T::U::splat(stride)).wrapping_add(i).shl(2);
        let b = a.wrapping_add(T::U::splat(4));
        let c = a.wrapping_add(T::U::splat(4 * stride));
        let e = c.wrapping_add(T::U::splat(4));
        let mut out = [T::zero(); 3];
        let mut ch = 0;
        while ch < 3 {
            let k = T::U::splat(ch as u32);
            let (ta, tb) = (T::gather_u(flat, a.wrapping_add(k)), T::gather_u(flat, b.wrapping_add(k)));
            let (tc, te) = (T::gather_u(flat, c.wrapping_add(k)), T::gather_u(flat, e.wrapping_add(k)));
            let top = (tb - ta).mul_add(fx, ta);
            let bot = (te - tc).mul_add(fx, tc);
            out[ch] = (bot - top).mul_add(fy, top);
            ch += 1;
        }
        let pdf = if with_pdf { T::gather_u(flat, a.wrapping_add(T::U::splat(PDF as u32))) } else { T::zero() };
        (C3(out), pdf)
    }

    /// Radiance arriving from unit world directions `d`.
    #[inline(always)]
    pub fn eval_lanes<T: Real>(&self, d: V3<T>) -> C3<T> {
        let (u, v) = EnvMap::uv(d);
        let (i, j, fx, fy) = self.locate(u, v);
        self.bilerp(i, j, fx, fy, false).0
    }

    /// Radiance from unit directions `d` and the solid-angle density with which
    /// `sample_lanes` returns them: the cell's density in (u, v) over the Jacobian
    /// 2 pi^2 sin(theta).
    #[inline(always)]
    pub fn eval_pdf_lanes<T: Real>(&self, d: V3<T>) -> (C3<T>, T) {
        let (u, v) = EnvMap::uv(d);
        let (i, j, fx, fy) = self.locate(u, v);
        let (le, p) = self.bilerp(i, j, fx, fy, true);
        let sin_t = d.y.mul_add(-d.y, T::one()).safe_sqrt();
        let pdf = (p / (sin_t * T::c(2.0 * PI * PI))).keep(sin_t.gt(T::zero()));
        (le, pdf)
    }

    /// Directions drawn from the 32-bit canonical numbers (`ux`, `uy`): a row of cells from the
    /// row table (its index and the remapped fraction from `ux` in integer arithmetic, exact at
    /// every level), a cell from that row's table, then a point uniformly in (u, v) within the
    /// cell, `uy` placing it vertically.
    #[inline(always)]
    pub fn sample_lanes<T: Real>(&self, ux: T::U, uy: T::U) -> EnvSample<T> {
        let (w, nrows) = (self.width as u32, self.height as u32 - 1);
        let n = T::U::splat(nrows);
        let j0 = ux.mul_hi(n).min(T::U::splat(nrows - 1));
        let frac = T::unit(ux.wrapping_mul(n));
        let rp = T::gather_u(&self.row_p, j0);
        let keep = frac.lt(rp);
        let r = remap(keep, frac, rp);
        let j = T::U::select(keep, j0, T::U::gather(&self.row_alias, j0));
        let s2 = r * T::c(w as f64);
        let i0 = s2.floor().to_u().min(T::U::splat(w - 1));
        let f2 = s2 - T::from_u(i0);
        let cell = T::U::gather(&self.cols, j.wrapping_mul(T::U::splat(w)).wrapping_add(i0));
        let cp = T::from_u(cell.shr(16)) * T::c(1.0 / CELL_P_UNIT);
        let keep = f2.lt(cp);
        let fx = remap(keep, f2, cp);
        let i = T::U::select(keep, i0, cell & T::U::splat(0xffff));
        let fy = T::unit(uy);
        let uu = (T::from_u(i) + T::c(0.5) + fx) * T::c(1.0 / w as f64);
        let uu = T::select(uu.ge(T::one()), uu - T::one(), uu);
        let vv = (T::from_u(j) + fy) * T::c(1.0 / nrows as f64);
        let (dir, st) = EnvMap::direction(uu, vv);
        let dir = dir.normalize_or(V3::c(0.0, 1.0, 0.0));
        let (le, p) = self.bilerp(i, j, fx, fy, true);
        let pdf = p / (st * T::c(2.0 * PI * PI));
        let ok = st.gt(T::zero()) & pdf.gt(T::zero()) & pdf.is_finite();
        EnvSample { dir, le: le.keep(ok), pdf: pdf.keep(ok), ok }
    }
}

//! The loops behind `eval`, `pdf` and `sample`: chunks of pairs on all cores (rayon). Contiguous
//! float32 rows go to the batch path's row entry points in place; other float32 inputs
//! (strided, broadcast) are gathered into structure-of-arrays buffers that stay in cache,
//! evaluated by the batch path and scattered into the output rows; float64 inputs take the f64
//! path.

use super::arrays::{Src, direction_problem};
use brdfkit::batch::{STREAM_MIN_BYTES, f_batch, f_rows_at, f_rows_streamed_at, pdf_batch, pdf_rows_at};
use brdfkit::lanes::Level;
use brdfkit::{Bsdf, TransportMode, Vec2, Vec3};
use rayon::prelude::*;

/// Pairs a task works on: its structure-of-arrays buffers (9 x 16 KiB) stay in L2.
pub const CHUNK: usize = 4096;

/// Pairs a task of contiguous rows works on, which the batch path reads in place (no buffers):
/// as many as `brdfkit bench` hands a task, so that the tasks' overhead is as small.
const ROWS_CHUNK: usize = 16 * CHUNK;

/// A unit f32 direction from three numbers, or None when they are not finite or all zero.
/// Directions already unit to within 8 ulp are taken as they are (no square root).
#[inline(always)]
fn unit(a: f32, b: f32, c: f32) -> Option<[f32; 3]> {
    let l2 = a * a + b * b + c * c;
    if (l2 - 1.0).abs() <= 8.0 * f32::EPSILON {
        return Some([a, b, c]);
    }
    if l2 > 0.0 && l2.is_finite() {
        let inv = 1.0 / l2.sqrt();
        return Some([a * inv, b * inv, c * inv]);
    }
    // Large finite numbers overflow the f32 square: normalise in f64.
    let d = [a as f64, b as f64, c as f64];
    if direction_problem(d).is_some() {
        return None;
    }
    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    Some([(d[0] / l) as f32, (d[1] / l) as f32, (d[2] / l) as f32])
}

/// Directions unit to within this many ulp of 1 in |v|^2 are taken as they are.
const UNIT_TOLERANCE: f32 = 8.0 * f32::EPSILON;

/// Deinterleave rows of 3 into x, y, z; true when every row is unit to `UNIT_TOLERANCE`
/// (branch-free, so that it vectorises).
#[inline(always)]
fn gather_body(s: &[f32], x: &mut [f32], y: &mut [f32], z: &mut [f32]) -> bool {
    let mut ok = true;
    for (((r, x), y), z) in s.chunks_exact(3).zip(x.iter_mut()).zip(y.iter_mut()).zip(z.iter_mut()) {
        let (a, b, c) = (r[0], r[1], r[2]);
        ok &= (a * a + b * b + c * c - 1.0).abs() <= UNIT_TOLERANCE;
        (*x, *y, *z) = (a, b, c);
    }
    ok
}

/// Interleave r, g, b into rows of 3.
#[inline(always)]
fn scatter_body(o: &mut [f32], r: &[f32], g: &[f32], b: &[f32]) {
    for (((p, r), g), b) in o.chunks_exact_mut(3).zip(r).zip(g).zip(b) {
        (p[0], p[1], p[2]) = (*r, *g, *b);
    }
}

#[cfg(target_arch = "x86_64")]
mod wide {
    //! The gather and scatter compiled for AVX2 and AVX-512, chosen at run time.
    #[target_feature(enable = "avx2,fma")]
    pub fn gather_avx2(s: &[f32], x: &mut [f32], y: &mut [f32], z: &mut [f32]) -> bool {
        super::gather_body(s, x, y, z)
    }
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,avx2,fma")]
    pub fn gather_avx512(s: &[f32], x: &mut [f32], y: &mut [f32], z: &mut [f32]) -> bool {
        super::gather_body(s, x, y, z)
    }
    #[target_feature(enable = "avx2,fma")]
    pub fn scatter_avx2(o: &mut [f32], r: &[f32], g: &[f32], b: &[f32]) {
        super::scatter_body(o, r, g, b)
    }
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,avx2,fma")]
    pub fn scatter_avx512(o: &mut [f32], r: &[f32], g: &[f32], b: &[f32]) {
        super::scatter_body(o, r, g, b)
    }
}

fn gather_rows(s: &[f32], x: &mut [f32], y: &mut [f32], z: &mut [f32]) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512bw")
            && std::arch::is_x86_feature_detected!("avx512vl")
        {
            // SAFETY: the CPU has the features the function is compiled for.
            return unsafe { wide::gather_avx512(s, x, y, z) };
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: as above.
            return unsafe { wide::gather_avx2(s, x, y, z) };
        }
    }
    gather_body(s, x, y, z)
}

fn scatter_rows(o: &mut [f32], r: &[f32], g: &[f32], b: &[f32]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512bw")
            && std::arch::is_x86_feature_detected!("avx512vl")
        {
            // SAFETY: the CPU has the features the function is compiled for.
            return unsafe { wide::scatter_avx512(o, r, g, b) };
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: as above.
            return unsafe { wide::scatter_avx2(o, r, g, b) };
        }
    }
    scatter_body(o, r, g, b)
}

/// Rows `lo..lo + m` of `src` as unit directions into `out` (m = its length); false at a bad row.
#[inline]
fn gather_unit(src: &Src, lo: usize, out: [&mut [f32]; 3]) -> bool {
    let [x, y, z] = out;
    let m = x.len();
    if let Some(s) = src.f32_slice() {
        // Unit rows (the common case) are copied by the vectorised loop; a chunk with any other
        // row is normalised and checked row by row.
        if gather_rows(&s[3 * lo..3 * (lo + m)], x, y, z) {
            return true;
        }
    }
    for k in 0..m {
        match unit(src.get32(lo + k, 0), src.get32(lo + k, 1), src.get32(lo + k, 2)) {
            Some(v) => (x[k], y[k], z[k]) = (v[0], v[1], v[2]),
            None => return false,
        }
    }
    true
}

/// `K` slices of length `m` from the front of a buffer of at least `K * m`.
fn split<const K: usize>(buf: &mut [f32], m: usize) -> [&mut [f32]; K] {
    let mut rest = &mut buf[..K * m];
    std::array::from_fn(|_| {
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(m);
        rest = tail;
        head
    })
}

/// Run the pairs of `out` (`per` numbers a pair) in tasks on all cores. With contiguous rows,
/// `rows(lo, o)` evaluates the task of pairs `lo..` in place, in tasks of `ROWS_CHUNK`; a task
/// it refuses (a zero or non-finite row, or one whose square overflows f32) falls back, in
/// blocks of `CHUNK`, to `gathered(buf, lo, o)`, the checked gather into the buffers `buf`
/// (allocated once a thread, and only where a block needs them), which normalises large rows
/// in f64 and finds the bad ones. Other inputs take `gathered` alone. False at a bad direction.
fn in_tasks(
    out: &mut [f32],
    per: usize,
    rows: Option<impl Fn(usize, &mut [f32]) -> bool + Sync>,
    gathered: impl Fn(&mut Vec<f32>, usize, &mut [f32]) -> Option<()> + Sync,
) -> bool {
    let Some(rows) = rows else {
        let each = |buf: &mut Vec<f32>, (c, o): (usize, &mut [f32])| gathered(buf, c * CHUNK, o);
        return out.par_chunks_mut(per * CHUNK).enumerate().try_for_each_init(Vec::new, each).is_some();
    };
    // In place, the loads overlap the arithmetic (a gather into buffers first would not).
    let each = |buf: &mut Vec<f32>, (c, o): (usize, &mut [f32])| {
        let lo = c * ROWS_CHUNK;
        if rows(lo, o) {
            return Some(());
        }
        o.chunks_mut(per * CHUNK).enumerate().try_for_each(|(k, o)| gathered(buf, lo + k * CHUNK, o))
    };
    out.par_chunks_mut(per * ROWS_CHUNK).enumerate().try_for_each_init(Vec::new, each).is_some()
}

/// f for the pairs of `out` (3 numbers a pair) through the float32 batch path; false when a
/// direction is not finite or zero.
pub fn eval32(bsdf: &Bsdf, wo: &Src, wi: &Src, mode: TransportMode, out: &mut [f32]) -> bool {
    let level = Level::active();
    // A result much larger than the cache is written past it (non-temporal stores): it would
    // not stay there anyway, and the stores then do not read each line first.
    let rows_at = if 4 * out.len() >= STREAM_MIN_BYTES { f_rows_streamed_at } else { f_rows_at };
    let rows = rows_of(wo, wi).map(|(a, b)| {
        move |lo: usize, o: &mut [f32]| {
            let m = o.len() / 3;
            rows_at(bsdf, level, &a[3 * lo..3 * (lo + m)], &b[3 * lo..3 * (lo + m)], mode, o)
        }
    });
    let gathered = |buf: &mut Vec<f32>, lo: usize, o: &mut [f32]| {
        let m = o.len() / 3;
        buf.resize(9 * CHUNK, 0.0);
        let [ox, oy, oz, ix, iy, iz, r, g, b] = split::<9>(buf, m);
        if !gather_unit(wo, lo, [&mut *ox, &mut *oy, &mut *oz]) || !gather_unit(wi, lo, [&mut *ix, &mut *iy, &mut *iz])
        {
            return None;
        }
        f_batch(bsdf, [&*ox, &*oy, &*oz], [&*ix, &*iy, &*iz], mode, [&mut *r, &mut *g, &mut *b]);
        scatter_rows(o, r, g, b);
        Some(())
    };
    in_tasks(out, 3, rows, gathered)
}

/// The pdf for the pairs of `out` through the float32 batch path, as `eval32`.
pub fn pdf32(bsdf: &Bsdf, wo: &Src, wi: &Src, out: &mut [f32]) -> bool {
    let level = Level::active();
    let rows = rows_of(wo, wi).map(|(a, b)| {
        move |lo: usize, o: &mut [f32]| {
            let m = o.len();
            pdf_rows_at(bsdf, level, &a[3 * lo..3 * (lo + m)], &b[3 * lo..3 * (lo + m)], o)
        }
    });
    let gathered = |buf: &mut Vec<f32>, lo: usize, o: &mut [f32]| {
        let m = o.len();
        buf.resize(6 * CHUNK, 0.0);
        let [ox, oy, oz, ix, iy, iz] = split::<6>(buf, m);
        if !gather_unit(wo, lo, [&mut *ox, &mut *oy, &mut *oz]) || !gather_unit(wi, lo, [&mut *ix, &mut *iy, &mut *iz])
        {
            return None;
        }
        pdf_batch(bsdf, [&*ox, &*oy, &*oz], [&*ix, &*iy, &*iz], o);
        Some(())
    };
    in_tasks(out, 1, rows, gathered)
}

/// Both inputs as contiguous float32 rows, when they are (no broadcast, no strides).
fn rows_of<'a>(wo: &'a Src, wi: &'a Src) -> Option<(&'a [f32], &'a [f32])> {
    Some((wo.f32_slice()?, wi.f32_slice()?))
}

fn dir64(src: &Src, k: usize) -> Option<Vec3> {
    let v = src.row64(k);
    direction_problem(v).is_none().then(|| Vec3::from_array(v))
}

/// f for the pairs of `out` in f64 (`Bsdf::f`, what `brdfkit eval` computes).
pub fn eval64(bsdf: &Bsdf, wo: &Src, wi: &Src, mode: TransportMode, out: &mut [f64]) -> bool {
    out.par_chunks_mut(3 * CHUNK).enumerate().all(|(c, o)| {
        for (k, px) in o.chunks_exact_mut(3).enumerate() {
            let (Some(a), Some(b)) = (dir64(wo, c * CHUNK + k), dir64(wi, c * CHUNK + k)) else {
                return false;
            };
            let f = bsdf.f(a, b, mode);
            (px[0], px[1], px[2]) = (f[0], f[1], f[2]);
        }
        true
    })
}

/// The pdf for the pairs of `out` in f64 (`Bsdf::pdf`).
pub fn pdf64(bsdf: &Bsdf, wo: &Src, wi: &Src, out: &mut [f64]) -> bool {
    out.par_chunks_mut(CHUNK).enumerate().all(|(c, o)| {
        for (k, p) in o.iter_mut().enumerate() {
            let (Some(a), Some(b)) = (dir64(wo, c * CHUNK + k), dir64(wi, c * CHUNK + k)) else {
                return false;
            };
            *p = bsdf.pdf(a, b);
        }
        true
    })
}

/// The outputs of `sample`, rows in order.
pub struct Samples {
    pub wi: Vec<f64>,
    pub weight: Vec<f64>,
    pub pdf: Vec<f64>,
    pub flags: Vec<u32>,
}

/// One sample of wi for each of `n` rows of wo, from the numbers `u` (uc, u1, u2 per row), in
/// f64 (`Bsdf::sample_f`, what `brdfkit sample` computes).
pub fn sample64(bsdf: &Bsdf, wo: &Src, u: &[[f64; 3]], mode: TransportMode) -> Option<Samples> {
    let n = u.len();
    let mut s = Samples { wi: vec![0.0; 3 * n], weight: vec![0.0; 3 * n], pdf: vec![0.0; n], flags: vec![0; n] };
    let ok =
        s.wi.par_chunks_mut(3 * CHUNK)
            .zip(s.weight.par_chunks_mut(3 * CHUNK))
            .zip(s.pdf.par_chunks_mut(CHUNK))
            .zip(s.flags.par_chunks_mut(CHUNK))
            .enumerate()
            .all(|(c, (((wi, w), p), fl))| {
                for k in 0..p.len() {
                    let i = c * CHUNK + k;
                    let Some(o) = dir64(wo, i) else { return false };
                    let [uc, u1, u2] = u[i];
                    if let Some(smp) = bsdf.sample_f(o, uc, Vec2::new(u1, u2), mode) {
                        let wt = smp.weight();
                        (wi[3 * k], wi[3 * k + 1], wi[3 * k + 2]) = (smp.wi.x, smp.wi.y, smp.wi.z);
                        (w[3 * k], w[3 * k + 1], w[3 * k + 2]) = (wt[0], wt[1], wt[2]);
                        p[k] = smp.pdf;
                        fl[k] = smp.flags.bits() as u32;
                    }
                }
                true
            });
    ok.then_some(s)
}

//! Mixes in the batch loops. A mix of several components runs block by block: within a block,
//! each component's loop runs with the component's concrete model (`Bxdf::visit`), in a kernel of
//! its own (`Enter`) over its own copy of the model, as a single model's loop does, and adds its values into per-block
//! buffers of lanes that stay in the L1 cache. Every component is then compiled with its
//! parameters, and what it derives from them, kept in registers across the block, instead of
//! being reached through the `Bxdf` enum and the BSDF's heap for every group of lanes.
//!
//! The values are those of `Bsdf::eval`, `density` and `sample` bit for bit: the same
//! operations in the same order, with the partial sums kept in the level's own number type.
//! Everything here that touches lanes is `#[inline(always)]`, so that it is compiled inside the
//! level's kernel with the level's instructions (a function left out of line would be compiled
//! without them, and every lane operation in it would become a call).

use super::{Directions, Enter, RgbOut, SampleOut, load, load3, store_sample};
use crate::bsdf::{Bsdf, BsdfLike, Weighted};
use crate::bxdf::{BxdfFlags, Model, ModelVisitor, Sampled, TransportMode};
use crate::lanes::{C3, Mask, Real, V3};
use crate::math::ONE_MINUS_EPSILON;
use crate::spectrum::Rgb;

/// Pairs a block holds: a multiple of every level's lane count, small enough that a block's
/// directions, sums and samples (about 10 KiB at 16 lanes) stay in the L1 cache.
const BLOCK: usize = 128;

/// The number of groups of lanes in `len` pairs.
#[inline(always)]
fn groups<T: Real>(len: usize) -> usize {
    len.div_ceil(T::LANES)
}

/// The pairs of a block, a group of lanes an entry: wo and wi (unit; padding lanes hold the
/// normal).
struct Pairs<T: Real> {
    wo: Vec<V3<T>>,
    wi: Vec<V3<T>>,
}

impl<T: Real> Pairs<T> {
    #[inline(always)]
    fn new() -> Pairs<T> {
        let g = BLOCK / T::LANES;
        Pairs { wo: vec![V3::c(0.0, 0.0, 1.0); g], wi: vec![V3::c(0.0, 0.0, 1.0); g] }
    }
}

/// Adds each group's f (tinted by the component's weight) to `acc`: `Bsdf::eval`'s sum.
struct AddEval<'a, T: Real> {
    pairs: &'a Pairs<T>,
    groups: usize,
    weight: Rgb,
    mode: TransportMode,
    acc: &'a mut [C3<T>],
}

impl<T: Real> ModelVisitor for AddEval<'_, T> {
    type Output = ();
    #[inline(always)]
    fn visit<M: Model>(self, m: &M) {
        // A copy on this stack frame, which the stores to `acc` cannot alias (see `run_loop`).
        let local = m.clone();
        let w = Weighted::new(&local, self.weight);
        for g in 0..self.groups {
            self.acc[g] += w.eval::<T>(self.pairs.wo[g], self.pairs.wi[g], self.mode);
        }
    }
}

/// Adds each group's density times the component's selection probability to `acc`:
/// `Bsdf::density`'s sum.
struct AddDensity<'a, T: Real> {
    pairs: &'a Pairs<T>,
    groups: usize,
    select: f64,
    acc: &'a mut [T],
}

impl<T: Real> ModelVisitor for AddDensity<'_, T> {
    type Output = ();
    #[inline(always)]
    fn visit<M: Model>(self, m: &M) {
        let local = m.clone();
        for g in 0..self.groups {
            self.acc[g] += local.density::<T>(self.pairs.wo[g], self.pairs.wi[g]) * T::c(self.select);
        }
    }
}

/// `Bsdf::eval` of the first `groups` groups of `pairs`, into `f`.
#[inline(always)]
fn eval_into<T: Real>(bsdf: &Bsdf, pairs: &Pairs<T>, groups: usize, mode: TransportMode, f: &mut [C3<T>]) {
    for a in &mut f[..groups] {
        *a = C3::zero();
    }
    for c in bsdf.components() {
        c.bxdf.visit(Enter::<T, _>::new(AddEval { pairs, groups, weight: c.weight, mode, acc: &mut f[..groups] }));
    }
}

/// `Bsdf::density` of the first `groups` groups of `pairs`, into `pdf`.
#[inline(always)]
fn density_into<T: Real>(bsdf: &Bsdf, pairs: &Pairs<T>, groups: usize, pdf: &mut [T]) {
    for a in &mut pdf[..groups] {
        *a = T::zero();
    }
    for (c, &s) in bsdf.components().iter().zip(bsdf.selection_probabilities()) {
        if s > 0.0 {
            c.bxdf.visit(Enter::<T, _>::new(AddDensity { pairs, groups, select: s, acc: &mut pdf[..groups] }));
        }
    }
}

/// Adds each group's f (tinted by the component's weight) to `f` and its density times the
/// component's selection probability `select` (positive) to `pdf`: `Bsdf::eval_density`'s sums,
/// with the work the model's `eval_density` shares.
struct AddEvalDensity<'a, T: Real> {
    pairs: &'a Pairs<T>,
    groups: usize,
    weight: Rgb,
    select: f64,
    mode: TransportMode,
    f: &'a mut [C3<T>],
    pdf: &'a mut [T],
}

impl<T: Real> ModelVisitor for AddEvalDensity<'_, T> {
    type Output = ();
    #[inline(always)]
    fn visit<M: Model>(self, m: &M) {
        let local = m.clone();
        for g in 0..self.groups {
            let (f, p) = local.eval_density::<T>(self.pairs.wo[g], self.pairs.wi[g], self.mode);
            self.f[g] += f.tint(self.weight);
            self.pdf[g] += p * T::c(self.select);
        }
    }
}

/// `Bsdf::eval_density` of the first `groups` groups of `pairs`, into `f` and `pdf`.
#[inline(always)]
fn eval_density_into<T: Real>(
    bsdf: &Bsdf,
    pairs: &Pairs<T>,
    groups: usize,
    mode: TransportMode,
    f: &mut [C3<T>],
    pdf: &mut [T],
) {
    for (a, p) in f[..groups].iter_mut().zip(&mut pdf[..groups]) {
        *a = C3::zero();
        *p = T::zero();
    }
    for (c, &select) in bsdf.components().iter().zip(bsdf.selection_probabilities()) {
        let (weight, f, pdf) = (c.weight, &mut f[..groups], &mut pdf[..groups]);
        if select > 0.0 {
            c.bxdf.visit(Enter::<T, _>::new(AddEvalDensity { pairs, groups, weight, select, mode, f, pdf }));
        } else {
            // Never sampled: its f alone, as `Bsdf::eval_density` takes it.
            c.bxdf.visit(Enter::<T, _>::new(AddEval { pairs, groups, weight, mode, acc: f }));
        }
    }
}

/// The blocks of `n` pairs: (start, length).
#[inline(always)]
fn blocks(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).step_by(BLOCK).map(move |s| (s, BLOCK.min(n - s)))
}

/// Loads a block's directions into `pairs`; returns the lanes whose direction was bad.
#[inline(always)]
fn load_pairs<T: Real, D: Directions>(wo: D, wi: D, start: usize, len: usize, pairs: &mut Pairs<T>) -> T::Mask {
    let mut bad = T::Mask::splat(false);
    for g in 0..groups::<T>(len) {
        let i = g * T::LANES;
        let l = T::LANES.min(len - i);
        let ((o, bo), (w, bi)) = (wo.load::<T>(start + i, l), wi.load::<T>(start + i, l));
        bad = bad | bo | bi;
        pairs.wo[g] = o;
        pairs.wi[g] = w;
    }
    bad
}

/// `Bsdf::eval` of a mix for every pair; false when a direction was zero or not finite.
#[inline(always)]
pub(super) fn eval<T: Real, D: Directions, O: RgbOut>(
    bsdf: &Bsdf,
    wo: D,
    wi: D,
    mode: TransportMode,
    out: &mut O,
) -> bool {
    let mut pairs = Pairs::<T>::new();
    let mut acc = vec![C3::<T>::zero(); BLOCK / T::LANES];
    let mut bad = T::Mask::splat(false);
    for (start, len) in blocks(wo.count()) {
        bad = bad | load_pairs(wo, wi, start, len, &mut pairs);
        let n = groups::<T>(len);
        eval_into(bsdf, &pairs, n, mode, &mut acc);
        for (g, v) in acc[..n].iter().enumerate() {
            let i = g * T::LANES;
            out.store(*v, start + i, T::LANES.min(len - i));
        }
    }
    !bad.any()
}

/// `Bsdf::density` of a mix for every pair; false when a direction was zero or not finite.
#[inline(always)]
pub(super) fn density<T: Real, D: Directions>(bsdf: &Bsdf, wo: D, wi: D, out: &mut [f32]) -> bool {
    let mut pairs = Pairs::<T>::new();
    let mut acc = vec![T::zero(); BLOCK / T::LANES];
    let mut bad = T::Mask::splat(false);
    for (start, len) in blocks(wo.count()) {
        bad = bad | load_pairs(wo, wi, start, len, &mut pairs);
        let n = groups::<T>(len);
        density_into(bsdf, &pairs, n, &mut acc);
        for (g, v) in acc[..n].iter().enumerate() {
            let i = g * T::LANES;
            super::store(*v, out, start + i, T::LANES.min(len - i));
        }
    }
    !bad.any()
}

/// The canonical numbers of a block: uc and u per group of lanes.
struct Canonical<T> {
    uc: Vec<T>,
    u: Vec<[T; 2]>,
}

/// Samples one component into the lanes that pick it (uc in [lo, hi), or past `lo` for the
/// last component with a positive probability), with uc remapped to [0, 1) within it.
struct SampleInto<'a, T: Real> {
    wo: &'a [V3<T>],
    canon: &'a Canonical<T>,
    out: &'a mut [Sampled<T>],
    lo: f64,
    hi: f64,
    last: bool,
    select: f64,
    weight: Rgb,
    mode: TransportMode,
}

impl<T: Real> ModelVisitor for SampleInto<'_, T> {
    type Output = ();
    #[inline(always)]
    fn visit<M: Model>(self, m: &M) {
        let local = m.clone();
        let (lo, hi, p) = (self.lo, self.hi, self.select);
        for (g, out) in self.out.iter_mut().enumerate() {
            let uc = self.canon.uc[g];
            let pick = uc.ge(T::c(lo)) & (uc.lt(T::c(hi)) | T::Mask::splat(self.last));
            if pick.any() {
                let ucr = ((uc - T::c(lo)) * T::c(1.0 / p)).clamp(T::zero(), T::c(ONE_MINUS_EPSILON));
                let mut s = local.sample::<T>(self.wo[g], ucr, self.canon.u[g], self.mode);
                s.f = s.f.tint(self.weight);
                s.pdf *= T::c(p);
                *out = Sampled::select(pick, s, *out);
            }
        }
    }
}

/// `Bsdf::sample` of a mix for every wo: each lane samples the component its uc picks, and a
/// non-delta sample carries every component's f and the mixture density.
#[inline(always)]
pub(super) fn sample<T: Real>(
    bsdf: &Bsdf,
    wo: [&[f32]; 3],
    uc: &[f32],
    u: [&[f32]; 2],
    mode: TransportMode,
    out: &mut SampleOut,
    mut flags: Option<&mut [BxdfFlags]>,
) {
    let kinds = bsdf.flags();
    let select = bsdf.selection_probabilities();
    let g_max = BLOCK / T::LANES;
    let mut pairs = Pairs::<T>::new();
    let mut canon = Canonical { uc: vec![T::zero(); g_max], u: vec![[T::zero(); 2]; g_max] };
    let mut samples = vec![Sampled::<T>::none(); g_max];
    let mut f = vec![C3::<T>::zero(); g_max];
    let mut pdf = vec![T::zero(); g_max];
    for (start, len) in blocks(wo[0].len()) {
        let n = groups::<T>(len);
        for g in 0..n {
            let i = start + g * T::LANES;
            let l = T::LANES.min(len - g * T::LANES);
            pairs.wo[g] = load3(wo, i, l);
            canon.uc[g] = load(uc, i, l, 0.5);
            canon.u[g] = [load(u[0], i, l, 0.5), load(u[1], i, l, 0.5)];
        }
        for s in &mut samples[..n] {
            *s = Sampled::none();
        }
        let mut lo = 0.0;
        for (j, (c, &p)) in bsdf.components().iter().zip(select).enumerate() {
            if p <= 0.0 {
                continue;
            }
            let hi = lo + p;
            let last = select[j + 1..].iter().all(|&q| q <= 0.0);
            c.bxdf.visit(Enter::<T, _>::new(SampleInto {
                wo: &pairs.wo[..n],
                canon: &canon,
                out: &mut samples[..n],
                lo,
                hi,
                last,
                select: p,
                weight: c.weight,
                mode,
            }));
            lo = hi;
        }
        // Every component's f and the mixture density at the sampled directions; the lanes
        // with a non-delta sample take them.
        for g in 0..n {
            pairs.wi[g] = samples[g].wi;
        }
        eval_density_into(bsdf, &pairs, n, mode, &mut f, &mut pdf);
        for g in 0..n {
            let mut s = samples[g];
            let smooth = s.valid & !s.specular;
            s.f = C3::select(smooth, f[g], s.f);
            s.pdf = T::select(smooth, pdf[g], s.pdf);
            let i = g * T::LANES;
            store_sample(&s.checked(), out, flags.as_deref_mut(), kinds, start + i, T::LANES.min(len - i));
        }
    }
}

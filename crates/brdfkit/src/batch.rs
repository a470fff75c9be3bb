//! Batch evaluation, density and sampling: structure-of-arrays f32 slices in and out, run at
//! the active SIMD level (`BRDFKIT_SIMD`, else the widest this CPU has) by the models' one
//! implementation over lanes.
//!
//! A single-component BSDF runs every loop (f, pdf and sampling) with the concrete model type
//! (`Bxdf::visit`), so the model's parameters are prepared once outside the loop; a mix runs
//! block by block, each component's loop with its concrete model (`mix`).

use crate::bsdf::{Bsdf, BsdfLike, Weighted};
use crate::bxdf::{BxdfFlags, Model, ModelVisitor, Sampled, TransportMode};
use crate::lanes::{C3, Kernel, LaneKernel, Level, MAX_LANES, Mask, Real, V3, dispatch};
use crate::spectrum::Rgb;
use std::marker::PhantomData;

/// Evaluate f for every pair (wo[k], wi[k]) of unit local directions at the active level.
/// Panics if the slices differ in length.
pub fn f_batch(bsdf: &Bsdf, wo: [&[f32]; 3], wi: [&[f32]; 3], mode: TransportMode, out: [&mut [f32]; 3]) {
    f_batch_at(bsdf, Level::active(), wo, wi, mode, out)
}

/// `f_batch` at a chosen level (the scalar level where the CPU lacks it).
pub fn f_batch_at(
    bsdf: &Bsdf,
    level: Level,
    wo: [&[f32]; 3],
    wi: [&[f32]; 3],
    mode: TransportMode,
    out: [&mut [f32]; 3],
) {
    let n = wo[0].len();
    assert!(
        wo.iter().chain(wi.iter()).all(|s| s.len() == n) && out.iter().all(|s| s.len() == n),
        "f_batch: every slice must have the same length"
    );
    dispatch(level, Eval { bsdf, wo, wi, mode, out });
}

/// The density of sampling wi given wo for every pair, at the active level.
pub fn pdf_batch(bsdf: &Bsdf, wo: [&[f32]; 3], wi: [&[f32]; 3], out: &mut [f32]) {
    pdf_batch_at(bsdf, Level::active(), wo, wi, out)
}

/// `pdf_batch` at a chosen level.
pub fn pdf_batch_at(bsdf: &Bsdf, level: Level, wo: [&[f32]; 3], wi: [&[f32]; 3], out: &mut [f32]) {
    let n = wo[0].len();
    assert!(
        wo.iter().chain(wi.iter()).all(|s| s.len() == n) && out.len() == n,
        "pdf_batch: every slice must have the same length"
    );
    dispatch(level, Density { bsdf, wo, wi, out });
}

/// `f_batch_at` for directions held as rows of three numbers (x, y, z: numpy's (N, 3) arrays,
/// most renderers' vectors), read and written in place. Rows unit to within 8 ulp of 1 in
/// |v|^2 are taken as they are and others are normalised. Returns false, with `out` unspecified,
/// when a row is zero, not finite, or so long that its square overflows f32. Panics unless
/// `wo`, `wi` and `out` hold the same number of rows (three numbers each).
pub fn f_rows_at(bsdf: &Bsdf, level: Level, wo: &[f32], wi: &[f32], mode: TransportMode, out: &mut [f32]) -> bool {
    f_rows_with(bsdf, level, wo, wi, mode, RowsOut { rows: out, stream: false })
}

/// The size of a result (in bytes) from which its rows are best written with
/// `f_rows_streamed_at`: a few times the last-level cache of a desktop or laptop CPU, so that
/// the result would not stay in the cache anyway.
pub const STREAM_MIN_BYTES: usize = 64 << 20;

/// `f_rows_at` writing `out` with non-temporal stores where it can (an x86-64 CPU, rows that
/// start 16-byte aligned): for results far larger than the cache and not read again at once,
/// such as a new array of millions of rows, the stores then skip reading each line into the
/// cache before writing it. For Lambertian, which only reads the directions, that is 36 bytes of
/// memory traffic a pair instead of 48; Python's `eval` of 10 M pairs measured 0.66x of
/// `brdfkit bench` with it and 0.50x without. The values are the same as `f_rows_at`'s.
pub fn f_rows_streamed_at(
    bsdf: &Bsdf,
    level: Level,
    wo: &[f32],
    wi: &[f32],
    mode: TransportMode,
    out: &mut [f32],
) -> bool {
    let ok = f_rows_with(bsdf, level, wo, wi, mode, RowsOut { rows: out, stream: true });
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE is part of x86-64. The fence orders the streamed stores before whatever
    // follows (the thread that reads the result synchronises with this one after it).
    unsafe {
        std::arch::x86_64::_mm_sfence()
    };
    ok
}

fn f_rows_with(bsdf: &Bsdf, level: Level, wo: &[f32], wi: &[f32], mode: TransportMode, out: RowsOut) -> bool {
    assert!(
        wo.len() % 3 == 0 && wi.len() == wo.len() && out.rows.len() == wo.len(),
        "f_rows: wo, wi and out must hold the same number of rows of three"
    );
    dispatch(level, Eval { bsdf, wo: Rows(wo), wi: Rows(wi), mode, out })
}

/// `pdf_batch_at` for directions held as rows of three numbers, as `f_rows_at` reads them; one
/// density a row. Returns false when a row is zero or not finite.
pub fn pdf_rows_at(bsdf: &Bsdf, level: Level, wo: &[f32], wi: &[f32], out: &mut [f32]) -> bool {
    assert!(
        wo.len() % 3 == 0 && wi.len() == wo.len() && 3 * out.len() == wo.len(),
        "pdf_rows: wo and wi must hold one row of three for each value of out"
    );
    dispatch(level, Density { bsdf, wo: Rows(wo), wi: Rows(wi), out })
}

/// The outputs of `sample_batch`: the sampled direction, the weight f |cos theta_i| / pdf, and
/// the density (for a delta lobe, its discrete probability; 0 where no sample was produced, with
/// the direction and weight then 0 too).
pub struct SampleOut<'a> {
    pub wi: [&'a mut [f32]; 3],
    pub weight: [&'a mut [f32]; 3],
    pub pdf: &'a mut [f32],
}

/// One sample of wi for every wo[k], from the canonical numbers uc[k] (lobe) and u[k] (direction),
/// at the active level.
pub fn sample_batch(bsdf: &Bsdf, wo: [&[f32]; 3], uc: &[f32], u: [&[f32]; 2], mode: TransportMode, out: SampleOut) {
    sample_batch_at(bsdf, Level::active(), wo, uc, u, mode, out)
}

/// `sample_batch` at a chosen level.
pub fn sample_batch_at(
    bsdf: &Bsdf,
    level: Level,
    wo: [&[f32]; 3],
    uc: &[f32],
    u: [&[f32]; 2],
    mode: TransportMode,
    out: SampleOut,
) {
    sample(bsdf, level, wo, uc, u, mode, out, None)
}

/// `sample_batch_at` that also reports the kind of each sample (`BxdfFlags::of_sample`: the
/// side and whether it is a delta lobe; empty where there is no sample).
#[allow(clippy::too_many_arguments)]
pub fn sample_batch_flags_at(
    bsdf: &Bsdf,
    level: Level,
    wo: [&[f32]; 3],
    uc: &[f32],
    u: [&[f32]; 2],
    mode: TransportMode,
    out: SampleOut,
    flags: &mut [BxdfFlags],
) {
    assert_eq!(flags.len(), wo[0].len(), "sample_batch: every slice must have the same length");
    sample(bsdf, level, wo, uc, u, mode, out, Some(flags))
}

#[allow(clippy::too_many_arguments)]
fn sample(
    bsdf: &Bsdf,
    level: Level,
    wo: [&[f32]; 3],
    uc: &[f32],
    u: [&[f32]; 2],
    mode: TransportMode,
    out: SampleOut,
    flags: Option<&mut [BxdfFlags]>,
) {
    let n = wo[0].len();
    assert!(
        wo.iter().all(|s| s.len() == n)
            && uc.len() == n
            && u.iter().all(|s| s.len() == n)
            && out.wi.iter().chain(out.weight.iter()).all(|s| s.len() == n)
            && out.pdf.len() == n,
        "sample_batch: every slice must have the same length"
    );
    dispatch(level, Sample { bsdf, wo, uc, u, mode, out, flags });
}

/// Which level and path `f_batch` takes for a BSDF.
pub fn path_name(bsdf: &Bsdf) -> String {
    let level = Level::active();
    let kind = if bsdf.components().len() == 1 { "one model" } else { "mix" };
    format!(
        "{level} ({} lanes, {kind}: {})",
        level.lanes(),
        bsdf.components().iter().map(|c| c.bxdf.model_name()).collect::<Vec<_>>().join(" + ")
    )
}

// ---------------------------------------------------------------------------------------------
// The loops

/// Run `$body` with `$i` (start) and `$len` over `$n` items in chunks of `T::LANES`; the tail
/// (fewer than `LANES`) comes with `len < LANES` for the body to pad. A macro rather than a
/// function taking a closure: closures are not `#[inline(always)]`, and the body must be
/// compiled for the level's instruction set.
macro_rules! chunks {
    ($t:ty, $n:expr, |$i:ident, $len:ident| $body:block) => {{
        let n = $n;
        let mut $i = 0;
        while $i + <$t>::LANES <= n {
            let $len = <$t>::LANES;
            $body
            $i += <$t>::LANES;
        }
        if $i < n {
            let $len = n - $i;
            $body
        }
    }};
}

mod mix;

/// `LANES` values from `s[i..i + len]`, padded with `pad` past `len`.
#[inline(always)]
fn load<T: Real>(s: &[f32], i: usize, len: usize, pad: f32) -> T {
    if len == T::LANES {
        T::load(&s[i..i + len])
    } else {
        let mut buf = [pad; MAX_LANES];
        buf[..len].copy_from_slice(&s[i..i + len]);
        T::load(&buf[..T::LANES.max(1)])
    }
}

#[inline(always)]
fn load3<T: Real>(s: [&[f32]; 3], i: usize, len: usize) -> V3<T> {
    // Padding lanes hold the normal, a valid direction.
    V3::new(load(s[0], i, len, 0.0), load(s[1], i, len, 0.0), load(s[2], i, len, 1.0))
}

#[inline(always)]
fn store<T: Real>(v: T, s: &mut [f32], i: usize, len: usize) {
    if len == T::LANES {
        v.store(&mut s[i..i + len]);
    } else {
        let mut buf = [0.0f32; MAX_LANES];
        v.store(&mut buf[..T::LANES.max(1)]);
        s[i..i + len].copy_from_slice(&buf[..len]);
    }
}

/// Where a batch's directions come from: three slices (structure of arrays) or rows of three.
trait Directions: Copy {
    /// The number of directions.
    fn count(self) -> usize;
    /// Directions `i..i + len` as unit vectors (padding lanes hold the normal), and the lanes
    /// whose direction is zero or not finite.
    fn load<T: Real>(self, i: usize, len: usize) -> (V3<T>, T::Mask);
}

impl Directions for [&[f32]; 3] {
    #[inline(always)]
    fn count(self) -> usize {
        self[0].len()
    }
    #[inline(always)]
    fn load<T: Real>(self, i: usize, len: usize) -> (V3<T>, T::Mask) {
        // Unit directions by the batch functions' contract.
        (load3(self, i, len), T::Mask::splat(false))
    }
}

/// Directions as rows (x, y, z), normalised on the way in.
#[derive(Clone, Copy)]
struct Rows<'a>(&'a [f32]);

impl Directions for Rows<'_> {
    #[inline(always)]
    fn count(self) -> usize {
        self.0.len() / 3
    }
    #[inline(always)]
    fn load<T: Real>(self, i: usize, len: usize) -> (V3<T>, T::Mask) {
        let rows = &self.0[3 * i..3 * (i + len)];
        let [x, y, z] = if len == T::LANES {
            T::load_rows(rows)
        } else {
            // The tail, padded with the normal to whole lanes.
            let mut t = [0.0f32; 3 * MAX_LANES];
            t.chunks_exact_mut(3).for_each(|r| r[2] = 1.0);
            t[..3 * len].copy_from_slice(rows);
            T::load_rows(&t[..3 * T::LANES.max(1)])
        };
        let v = V3::new(x, y, z);
        let l2 = v.dot(v);
        let unit = (l2 - T::one()).abs().le(T::c(8.0 * f32::EPSILON as f64));
        if unit.all() {
            // The common case, tested first with the fewest instructions: a row within the
            // tolerance is neither zero nor infinite nor NaN.
            return (v, T::Mask::splat(false));
        }
        // A row whose square overflows f32 (finite, over about 1.8e19) counts as bad too: the
        // caller decides on such rows with a check in f64.
        let bad = !(l2.gt(T::zero()) & l2.is_finite());
        (V3::select(unit, v, v * l2.sqrt().recip()), bad)
    }
}

/// Where f goes: three slices or rows of three.
trait RgbOut {
    fn store<T: Real>(&mut self, v: C3<T>, i: usize, len: usize);
}

impl RgbOut for [&mut [f32]; 3] {
    #[inline(always)]
    fn store<T: Real>(&mut self, v: C3<T>, i: usize, len: usize) {
        store(v.0[0], self[0], i, len);
        store(v.0[1], self[1], i, len);
        store(v.0[2], self[2], i, len);
    }
}

/// f as rows (r, g, b), written with non-temporal stores where `stream` asks and can.
struct RowsOut<'a> {
    rows: &'a mut [f32],
    stream: bool,
}

impl RgbOut for RowsOut<'_> {
    #[inline(always)]
    fn store<T: Real>(&mut self, v: C3<T>, i: usize, len: usize) {
        let dst = &mut self.rows[3 * i..3 * (i + len)];
        if len == T::LANES {
            return if self.stream { T::stream_rows(v.0, dst) } else { T::store_rows(v.0, dst) };
        }
        // The tail, through whole lanes on the stack.
        let mut t = [0.0f32; 3 * MAX_LANES];
        T::store_rows(v.0, &mut t[..3 * T::LANES.max(1)]);
        dst.copy_from_slice(&t[..3 * len]);
    }
}

/// A loop over the pairs, run with the [`BsdfLike`] it evaluates, or over a mix.
trait Loop {
    type Output;
    fn run<T: Real, S: BsdfLike>(self, s: &S) -> Self::Output;
    /// The loop over a BSDF of several components (`mix`).
    fn run_mix<T: Real>(self, bsdf: &Bsdf) -> Self::Output;
}

/// Run `l` with the BSDF's one component as its concrete model (`Bxdf::visit`), so that the loop
/// is compiled for that model, or as a mix, block by block and component by component.
#[inline(always)]
fn run_loop<T: Real, L: Loop>(bsdf: &Bsdf, l: L) -> L::Output {
    struct One<T, L> {
        l: L,
        weight: Rgb,
        _t: PhantomData<T>,
    }
    impl<T: Real, L: Loop> ModelVisitor for One<T, L> {
        type Output = L::Output;
        #[inline(always)]
        fn visit<M: Model>(self, m: &M) -> L::Output {
            // A copy on this stack frame (cheap: measured data is shared through an `Arc`),
            // which the loop's stores cannot alias, so that the compiler keeps the model's
            // parameters, and what the model derives from them, in registers across the loop
            // instead of reloading and recomputing them for every group of lanes.
            let local = m.clone();
            self.l.run::<T, _>(&Weighted::new(&local, self.weight))
        }
    }
    match bsdf.components() {
        [c] => c.bxdf.visit(Enter::<T, _>::new(One::<T, L> { l, weight: c.weight, _t: PhantomData })),
        _ => l.run_mix::<T>(bsdf),
    }
}

/// A visitor that visits the concrete model in a kernel of its own, entered at `T`'s level
/// (`Real::enter`) with its own copy of the model: each model's loop is then one function,
/// compiled once and with a stack frame of its own, instead of every model's loops inlined into
/// the level's one kernel.
struct Enter<T, V> {
    v: V,
    _t: PhantomData<T>,
}

impl<T: Real, V: ModelVisitor> Enter<T, V> {
    #[inline(always)]
    fn new(v: V) -> Enter<T, V> {
        Enter { v, _t: PhantomData }
    }
}

/// The kernel `Enter` runs: the visitor and the model it visits.
struct Entered<T, V, M> {
    v: V,
    model: M,
    _t: PhantomData<T>,
}

impl<T: Real, V: ModelVisitor, M: Model> LaneKernel<T> for Entered<T, V, M> {
    type Output = V::Output;
    #[inline(always)]
    fn run(self) -> V::Output {
        self.v.visit(&self.model)
    }
}

impl<T: Real, V: ModelVisitor> ModelVisitor for Enter<T, V> {
    type Output = V::Output;
    #[inline(always)]
    fn visit<M: Model>(self, m: &M) -> V::Output {
        T::enter(Entered::<T, V, M> { v: self.v, model: m.clone(), _t: PhantomData })
    }
}

struct Eval<'a, D, O> {
    bsdf: &'a Bsdf,
    wo: D,
    wi: D,
    mode: TransportMode,
    out: O,
}

impl<D: Directions, O: RgbOut> Kernel for Eval<'_, D, O> {
    /// False when a direction was zero or not finite.
    type Output = bool;
    #[inline(always)]
    fn run<T: Real>(self) -> bool {
        run_loop::<T, _>(self.bsdf, self)
    }
}

impl<D: Directions, O: RgbOut> Loop for Eval<'_, D, O> {
    type Output = bool;
    #[inline(always)]
    fn run<T: Real, S: BsdfLike>(self, s: &S) -> bool {
        let Eval { wo, wi, mode, mut out, .. } = self;
        let mut bad = T::Mask::splat(false);
        chunks!(T, wo.count(), |i, len| {
            let ((o, bo), (w, bi)) = (wo.load::<T>(i, len), wi.load::<T>(i, len));
            bad = bad | bo | bi;
            out.store(s.eval::<T>(o, w, mode), i, len);
        });
        !bad.any()
    }
    #[inline(always)]
    fn run_mix<T: Real>(self, bsdf: &Bsdf) -> bool {
        let Eval { wo, wi, mode, mut out, .. } = self;
        mix::eval::<T, _, _>(bsdf, wo, wi, mode, &mut out)
    }
}

struct Density<'a, D> {
    bsdf: &'a Bsdf,
    wo: D,
    wi: D,
    out: &'a mut [f32],
}

impl<D: Directions> Kernel for Density<'_, D> {
    type Output = bool;
    #[inline(always)]
    fn run<T: Real>(self) -> bool {
        run_loop::<T, _>(self.bsdf, self)
    }
}

impl<D: Directions> Loop for Density<'_, D> {
    type Output = bool;
    #[inline(always)]
    fn run<T: Real, S: BsdfLike>(self, s: &S) -> bool {
        let Density { wo, wi, out, .. } = self;
        let mut bad = T::Mask::splat(false);
        chunks!(T, wo.count(), |i, len| {
            let ((o, bo), (w, bi)) = (wo.load::<T>(i, len), wi.load::<T>(i, len));
            bad = bad | bo | bi;
            store(s.density::<T>(o, w), out, i, len);
        });
        !bad.any()
    }
    #[inline(always)]
    fn run_mix<T: Real>(self, bsdf: &Bsdf) -> bool {
        let Density { wo, wi, out, .. } = self;
        mix::density::<T, _>(bsdf, wo, wi, out)
    }
}

struct Sample<'a> {
    bsdf: &'a Bsdf,
    wo: [&'a [f32]; 3],
    uc: &'a [f32],
    u: [&'a [f32]; 2],
    mode: TransportMode,
    out: SampleOut<'a>,
    flags: Option<&'a mut [BxdfFlags]>,
}

impl Kernel for Sample<'_> {
    type Output = ();
    #[inline(always)]
    fn run<T: Real>(self) {
        run_loop::<T, _>(self.bsdf, self)
    }
}

impl Loop for Sample<'_> {
    type Output = ();
    #[inline(always)]
    fn run<T: Real, S: BsdfLike>(self, sc: &S) {
        let Sample { bsdf, wo, uc, u, mode, mut out, mut flags } = self;
        let kinds = bsdf.flags();
        chunks!(T, wo[0].len(), |i, len| {
            let s: Sampled<T> = sc.sample::<T>(
                load3(wo, i, len),
                load(uc, i, len, 0.5),
                [load(u[0], i, len, 0.5), load(u[1], i, len, 0.5)],
                mode,
            );
            store_sample(&s, &mut out, flags.as_deref_mut(), kinds, i, len);
        });
    }
    #[inline(always)]
    fn run_mix<T: Real>(self, bsdf: &Bsdf) {
        let Sample { wo, uc, u, mode, mut out, flags, .. } = self;
        mix::sample::<T>(bsdf, wo, uc, u, mode, &mut out, flags)
    }
}

/// Stores samples `i..i + len`: the direction, the weight f |cos theta_i| / pdf, the density and,
/// where asked, each sample's kind (`kinds` the BSDF's flags).
#[inline(always)]
fn store_sample<T: Real>(
    s: &Sampled<T>,
    out: &mut SampleOut,
    flags: Option<&mut [BxdfFlags]>,
    kinds: BxdfFlags,
    i: usize,
    len: usize,
) {
    let w = s.weight();
    store(s.wi.x, out.wi[0], i, len);
    store(s.wi.y, out.wi[1], i, len);
    store(s.wi.z, out.wi[2], i, len);
    store(w.0[0], out.weight[0], i, len);
    store(w.0[1], out.weight[1], i, len);
    store(w.0[2], out.weight[2], i, len);
    store(s.pdf, out.pdf, i, len);
    if let Some(fl) = flags {
        for (j, f) in fl[i..i + len].iter_mut().enumerate() {
            *f = if s.valid.lane(j) {
                kinds.of_sample(s.specular.lane(j), s.transmission.lane(j))
            } else {
                BxdfFlags::empty()
            };
        }
    }
}

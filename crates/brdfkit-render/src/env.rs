//! Latitude-longitude environment maps: bilinear lookup, importance sampling by luminance, and
//! the built-in procedural "studio".
//!
//! Orientation is that of Mitsuba 3's `envmap` emitter with an identity `to_world`, checked
//! against Mitsuba numerically (see the tests and `tools/mitsuba/`): a world direction
//! d = (x, y, z) has texture coordinates
//!   u = atan2(x, -z) / (2 pi)  (wrapped to [0, 1)),   v = acos(y) / pi,
//! so +Y is the top row, -Z the left and right edges (u = 0), +Z the middle column (u = 1/2) and
//! +X a quarter of the way across. Bilinear lookup places pixel column i at u = (i + 1/2) / W,
//! wrapping around, and row j at v = j / (H - 1), the first and last rows on the poles.
//!
//! Sampling draws one of the W x (H - 1) cells between pixel centres with probability
//! proportional to its mean corner luminance times the solid angle of the cell, then a point
//! uniformly in (u, v) within the cell: a row from an alias table over the rows, then a cell from
//! that row's alias table (Walker 1977; Vose 1991), so that the tables of the bright rows, where
//! most samples go, stay in cache.

use crate::Error;
use crate::image::Image;
use brdfkit::{Rgb, Vec2, Vec3};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::Path;

/// One pixel of the map, with the sampling density of the cell whose top-left corner it is
/// (stored together: a lookup reads both from the same cache line).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(16))]
pub(crate) struct Texel {
    pub(crate) rgb: [f32; 3],
    /// Density in (u, v) of the cell spanning this texel and the next one right and down
    /// (integrating to 1 over the unit square); 0 on the last row.
    pub(crate) pdf: f32,
}

/// An entry of an alias table: the probability of keeping this entry, else its alias.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Alias {
    pub(crate) p: f32,
    pub(crate) alias: u32,
}

/// An entry of a row's alias table over its cells, in 32 bits: the alias column in the low
/// 16 bits, the probability of keeping this cell in units of 1/65535 in the high 16.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(transparent)]
pub(crate) struct CellAlias(pub(crate) u32);

/// The unit of `CellAlias` probabilities.
pub(crate) const CELL_P_UNIT: f64 = 65535.0;

impl CellAlias {
    #[inline]
    fn p(self) -> f64 {
        (self.0 >> 16) as f64 / CELL_P_UNIT
    }
    #[inline]
    fn alias(self) -> usize {
        (self.0 & 0xffff) as usize
    }
}

/// Widest map whose columns `CellAlias` can name.
pub const MAX_WIDTH: usize = 1 << 16;

/// A latitude-longitude environment map with its sampling distribution.
#[derive(Clone, Debug)]
pub struct EnvMap {
    pub(crate) width: usize,
    pub(crate) height: usize,
    /// Pixels, row-major, with one extra column (a copy of column 0) for wrapping.
    pub(crate) texels: Table<Texel>,
    /// Alias table over the H - 1 rows of cells.
    pub(crate) rows: Vec<Alias>,
    /// One alias table over the W cells of each row, row after row.
    pub(crate) cols: Table<CellAlias>,
    name: String,
}

/// The luminances of a row of texels.
fn luminances(t: &[Texel], l: &mut [f32]) {
    for (l, t) in l.iter_mut().zip(t) {
        *l = lum(t.rgb) as f32;
    }
}

/// Rec. 709 luminance.
#[inline]
fn lum(c: [f32; 3]) -> f64 {
    0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64
}

/// Pick an entry of an alias table with `u` in [0, 1); returns it and `u` remapped to [0, 1).
#[inline]
fn alias_pick(n: usize, entry: impl Fn(usize) -> (f64, usize), u: f64) -> (usize, f64) {
    let s = u * n as f64;
    let idx = (s as usize).min(n - 1);
    let frac = s - idx as f64;
    let (p, a) = entry(idx);
    if frac < p { (idx, frac / p) } else { (a, ((frac - p) / (1.0 - p)).clamp(0.0, 1.0)) }
}

/// The probability with which an alias table picks each of its entries.
fn realised(n: usize, entry: impl Fn(usize) -> (f64, usize), out: &mut Vec<f64>) {
    out.clear();
    out.resize(n, 0.0);
    for i in 0..n {
        let (p, a) = entry(i);
        out[i] += p;
        out[a] += 1.0 - p;
    }
    let inv = 1.0 / n as f64;
    for v in out.iter_mut() {
        *v *= inv;
    }
}

/// Types whose all-zero bit pattern is a valid value.
pub(crate) trait Zeroable: Copy + Default {}
impl Zeroable for Texel {}
impl Zeroable for CellAlias {}

/// A fixed-size table of `T`, allocated zeroed on a 2 MiB boundary. The environment's tables
/// are the random-access lookups of a render: on Linux their memory is asked for in huge pages
/// (where the kernel allows it: transparent huge pages in `madvise` mode), which spares the
/// misses of the translation buffer and most of the page faults of filling them.
pub(crate) struct Table<T: Zeroable> {
    ptr: std::ptr::NonNull<T>,
    len: usize,
}

// SAFETY: a `Table` owns its elements like a `Vec`.
unsafe impl<T: Zeroable + Send> Send for Table<T> {}
// SAFETY: as above.
unsafe impl<T: Zeroable + Sync> Sync for Table<T> {}

impl<T: Zeroable> Table<T> {
    /// The size of a huge page, and the alignment of the tables.
    const HUGE: usize = 1 << 21;

    fn bytes(len: usize) -> usize {
        std::mem::size_of::<T>().checked_mul(len.max(1)).expect("table size").next_multiple_of(Self::HUGE)
    }

    /// `len` zeroed values.
    pub(crate) fn zeroed(len: usize) -> Table<T> {
        let bytes = Self::bytes(len);
        #[cfg(target_os = "linux")]
        // SAFETY: an anonymous private mapping (zero-filled, not yet touched), one huge page
        // larger than needed so that a 2 MiB-aligned range of `bytes` lies within it; the rest
        // is unmapped. The advice only changes how the pages are backed, not their contents.
        let p = unsafe {
            let map = libc::mmap(
                std::ptr::null_mut(),
                bytes + Self::HUGE,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            );
            if map == libc::MAP_FAILED {
                std::alloc::handle_alloc_error(std::alloc::Layout::from_size_align_unchecked(bytes, Self::HUGE));
            }
            let start = (map as usize).next_multiple_of(Self::HUGE);
            let head = start - map as usize;
            if head > 0 {
                libc::munmap(map, head);
            }
            if Self::HUGE - head > 0 {
                libc::munmap((start + bytes) as *mut libc::c_void, Self::HUGE - head);
            }
            libc::madvise(start as *mut libc::c_void, bytes, libc::MADV_HUGEPAGE);
            start as *mut u8
        };
        #[cfg(not(target_os = "linux"))]
        // SAFETY: the layout has a non-zero size.
        let p = unsafe { std::alloc::alloc_zeroed(Self::layout(bytes)) };
        let Some(ptr) = std::ptr::NonNull::new(p as *mut T) else {
            std::alloc::handle_alloc_error(std::alloc::Layout::new::<T>())
        };
        Table { ptr, len }
    }

    #[cfg(not(target_os = "linux"))]
    fn layout(bytes: usize) -> std::alloc::Layout {
        std::alloc::Layout::from_size_align(bytes, std::mem::align_of::<T>()).expect("table size")
    }
}

impl<T: Zeroable> Drop for Table<T> {
    fn drop(&mut self) {
        let bytes = Self::bytes(self.len);
        #[cfg(target_os = "linux")]
        // SAFETY: mapped in `zeroed` with this size.
        unsafe {
            libc::munmap(self.ptr.as_ptr() as *mut libc::c_void, bytes);
        }
        #[cfg(not(target_os = "linux"))]
        // SAFETY: allocated in `zeroed` with this layout.
        unsafe {
            std::alloc::dealloc(self.ptr.as_ptr() as *mut u8, Self::layout(bytes))
        }
    }
}

impl<T: Zeroable> std::ops::Deref for Table<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        // SAFETY: `len` initialised (zeroed, `Zeroable`) values owned by the table.
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }
}

impl<T: Zeroable> std::ops::DerefMut for Table<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        // SAFETY: as in `deref`, borrowed mutably through `self`.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.as_ptr(), self.len) }
    }
}

impl<T: Zeroable> Clone for Table<T> {
    fn clone(&self) -> Table<T> {
        let mut t = Table::zeroed(self.len);
        t.copy_from_slice(self);
        t
    }
}

impl<T: Zeroable + PartialEq> PartialEq for Table<T> {
    fn eq(&self, o: &Table<T>) -> bool {
        **self == **o
    }
}

impl<T: Zeroable> std::fmt::Debug for Table<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Table({} entries)", self.len)
    }
}

/// The size checks of a lat-long map.
fn check_size(w: usize, h: usize, name: &str) -> Result<(), Error> {
    if w == 0 || h == 0 {
        return Err(Error::new(format!("environment '{name}' has no pixels")));
    }
    if w != 2 * h {
        return Err(Error::new(format!(
            "environment '{name}' is {w}x{h}: a latitude-longitude map must be twice as wide as high"
        )));
    }
    if h < 2 {
        return Err(Error::new(format!("environment '{name}' must be at least 4x2 pixels")));
    }
    if w > MAX_WIDTH {
        return Err(Error::new(format!(
            "environment '{name}' is {w} pixels wide, more than the {MAX_WIDTH} supported"
        )));
    }
    Ok(())
}

impl EnvMap {
    /// Build from a lat-long image (width = 2 x height). `name` is used in messages.
    pub fn from_image(image: &Image, name: &str) -> Result<EnvMap, Error> {
        let (w, h) = (image.width, image.height);
        check_size(w, h, name)?;
        if let Some(i) = image.data.iter().position(|p| p.iter().any(|v| !v.is_finite() || *v < 0.0)) {
            return Err(Error::new(format!(
                "environment '{name}' has a negative or non-finite pixel at x={}, y={}",
                i % w,
                i / w
            )));
        }
        let stride = w + 1;
        let mut texels: Table<Texel> = Table::zeroed(stride * h);
        texels.par_chunks_mut(stride).zip(image.data.par_chunks(w)).for_each(|(t, row)| {
            for (t, &rgb) in t.iter_mut().zip(row) {
                t.rgb = rgb;
            }
            t[w].rgb = row[0];
        });
        let mut lums = vec![0.0f32; stride * h];
        lums.par_chunks_mut(stride).zip(texels.par_chunks(stride)).for_each(|(l, t)| luminances(t, l));
        EnvMap::from_texels(texels, lums, w, h, name)
    }

    /// Build the sampling tables over texels laid out as in `EnvMap::texels` (the wrapping
    /// column filled in, radiance finite and non-negative), rows in parallel.
    /// `lums` are the texels' luminances, in single precision: the weights only shape the
    /// sampling distribution, whose densities are computed from the tables themselves.
    fn from_texels(mut texels: Table<Texel>, lums: Vec<f32>, w: usize, h: usize, name: &str) -> Result<EnvMap, Error> {
        let stride = w + 1;
        let nrows = h - 1;
        // Cell (i, j) spans columns i..i+1 (wrapping) and rows j..j+1 of pixel centres; its
        // weight is its mean corner luminance times its solid angle (up to 2 pi / W).
        let cell_weights = |j: usize, out: &mut Vec<f64>| -> f64 {
            let (c0, c1) = ((PI * j as f64 / nrows as f64).cos(), (PI * (j + 1) as f64 / nrows as f64).cos());
            let solid = c0 - c1;
            let (top, bot) = (&lums[j * stride..(j + 1) * stride], &lums[(j + 1) * stride..(j + 2) * stride]);
            out.clear();
            out.extend((0..w).map(|i| 0.25 * ((top[i] + top[i + 1]) as f64 + (bot[i] + bot[i + 1]) as f64) * solid));
            sum(out)
        };
        // The row sums, then (once the total is known) each row's densities and alias table,
        // rows in parallel.
        let row_sums: Vec<f64> =
            (0..nrows).into_par_iter().map_init(Vec::new, |scratch, j| cell_weights(j, scratch)).collect();
        let total = sum(&row_sums);
        if !(total > 0.0) {
            return Err(Error::new(format!("environment '{name}' is black everywhere")));
        }
        // Each texel's density is the probability with which the two tables pick its cell
        // (the tables' probabilities are rounded, so that of a cell differs from its share of
        // the weight by a few 1e-5 of the row's mean), over the cell's area in (u, v).
        let mut rows = vec![Alias { p: 1.0, alias: 0 }; nrows];
        build_alias_into(&row_sums, &mut rows, None, &mut AliasScratch::default());
        let mut row_p = Vec::new();
        realised(nrows, |j| (rows[j].p as f64, rows[j].alias as usize), &mut row_p);
        let cells = (w * nrows) as f64;
        let mut cols = Table::zeroed(w * nrows);
        texels.par_chunks_mut(stride).zip(cols.par_chunks_mut(w)).enumerate().for_each_init(
            || (Vec::new(), AliasScratch::default(), vec![Alias { p: 1.0, alias: 0 }; w], Vec::new()),
            |(weights, aux, table, prob), (j, (t, crow))| {
                cell_weights(j, weights);
                build_alias_into(weights, table, Some(CELL_P_UNIT), aux);
                for (c, a) in crow.iter_mut().zip(table.iter()) {
                    *c = CellAlias(((a.p as f64 * CELL_P_UNIT).round() as u32) << 16 | a.alias);
                }
                realised(w, |i| (crow[i].p(), crow[i].alias()), prob);
                for (t, p) in t.iter_mut().zip(prob.iter()) {
                    t.pdf = (p * row_p[j] * cells) as f32;
                }
            },
        );
        Ok(EnvMap { width: w, height: h, texels, rows, cols, name: name.to_string() })
    }

    /// Read a lat-long OpenEXR file (the RGB channels of its first layer that has them, largest
    /// resolution level; negative values read as zero).
    pub fn from_exr(path: &Path) -> Result<EnvMap, Error> {
        let name = path.display().to_string();
        if let Some((texels, lums, w, h)) = read_exr_texels(path) {
            return EnvMap::from_texels(texels, lums, w, h, &name);
        }
        // Everything else, and every error, goes through the general reader.
        let img = Image::read_exr(path)?;
        EnvMap::from_image(&img, &name)
    }

    /// A constant environment of radiance `c` everywhere.
    pub fn constant(c: Rgb) -> EnvMap {
        let px = [c[0] as f32, c[1] as f32, c[2] as f32];
        EnvMap::from_image(&Image::filled(64, 32, px), "constant").expect("a constant positive environment")
    }

    /// The built-in procedural studio: a dim grey room, lighter above, with a large soft key
    /// light high on the camera's left, a fill light on the right and a strip light behind.
    /// `height` is the resolution of the map (width = 2 x height).
    pub fn studio(height: usize) -> EnvMap {
        let img = studio_image(height.max(8));
        EnvMap::from_image(&img, "studio").expect("the studio environment is valid")
    }

    /// The name given when the map was built (a file path, "studio" or "constant").
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Texture coordinates (u, v) of a unit world direction. Computed in single precision, a
    /// few 1e-7 of a turn, far below a pixel of any map.
    #[inline]
    pub fn direction_to_uv(d: Vec3) -> (f64, f64) {
        let mut u = (d.x as f32).atan2(-d.z as f32) as f64 * (0.5 / PI);
        if u < 0.0 {
            u += 1.0;
        }
        if u >= 1.0 {
            u -= 1.0;
        }
        (u, (d.y.clamp(-1.0, 1.0) as f32).acos() as f64 / PI)
    }

    /// The unit world direction at texture coordinates (u, v).
    #[inline]
    pub fn uv_to_direction(u: f64, v: f64) -> Vec3 {
        let (st, ct) = (v * PI).sin_cos();
        let (sp, cp) = (u * 2.0 * PI).sin_cos();
        Vec3::new(st * sp, ct, -st * cp)
    }

    /// The bilinear interpolation in cell (`i`, `j`) at fractions (`fx`, `fy`), and the cell's
    /// density in (u, v).
    #[inline]
    fn bilerp(&self, i: usize, j: usize, fx: f32, fy: f32) -> (Rgb, f64) {
        let stride = self.width + 1;
        let k = j * stride + i;
        let (a, b, c, e) =
            (&self.texels[k], &self.texels[k + 1], &self.texels[k + stride], &self.texels[k + stride + 1]);
        let out: [f64; 3] = std::array::from_fn(|ch| {
            let top = a.rgb[ch] + (b.rgb[ch] - a.rgb[ch]) * fx;
            let bot = c.rgb[ch] + (e.rgb[ch] - c.rgb[ch]) * fx;
            (top + (bot - top) * fy) as f64
        });
        (Rgb(out), a.pdf as f64)
    }

    /// The cell containing (u, v) and the fractions within it.
    #[inline]
    fn locate(&self, u: f64, v: f64) -> (usize, usize, f32, f32) {
        let w = self.width;
        let mut x = u * w as f64 - 0.5;
        if x < 0.0 {
            x += w as f64;
        }
        let y = v * (self.height - 1) as f64;
        let i = (x as usize).min(w - 1);
        let j = (y as usize).min(self.height - 2);
        (i, j, (x - i as f64).clamp(0.0, 1.0) as f32, (y - j as f64).clamp(0.0, 1.0) as f32)
    }

    /// Radiance arriving from world direction `d` (unit), looked up bilinearly.
    #[inline]
    pub fn eval(&self, d: Vec3) -> Rgb {
        let (u, v) = EnvMap::direction_to_uv(d);
        self.lookup(u, v)
    }

    /// Bilinear lookup at texture coordinates.
    #[inline]
    pub fn lookup(&self, u: f64, v: f64) -> Rgb {
        let (i, j, fx, fy) = self.locate(u, v);
        self.bilerp(i, j, fx, fy).0
    }

    /// Radiance from direction `d` (unit) and the solid-angle density with which `sample`
    /// returns it, together (one coordinate conversion, one memory access).
    #[inline]
    pub fn eval_pdf(&self, d: Vec3) -> (Rgb, f64) {
        let (u, v) = EnvMap::direction_to_uv(d);
        let (i, j, fx, fy) = self.locate(u, v);
        let (l, p) = self.bilerp(i, j, fx, fy);
        let sin_t = (1.0 - d.y * d.y).max(0.0).sqrt();
        (l, if sin_t > 0.0 { p / (2.0 * PI * PI * sin_t) } else { 0.0 })
    }

    /// Solid-angle density with which `sample` returns direction `d` (unit).
    #[inline]
    pub fn pdf(&self, d: Vec3) -> f64 {
        self.eval_pdf(d).1
    }

    /// Sample a direction with density roughly proportional to the luminance arriving from it.
    /// Returns the direction, its radiance and its solid-angle density.
    #[inline]
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, Rgb, f64)> {
        let w = self.width;
        let nrows = self.height - 1;
        let (j, r) = alias_pick(nrows, |j| (self.rows[j].p as f64, self.rows[j].alias as usize), u.x);
        let cols = &self.cols[j * w..(j + 1) * w];
        let (i, fx) = alias_pick(w, |i| (cols[i].p(), cols[i].alias()), r);
        let fy = u.y;
        let mut uu = (i as f64 + 0.5 + fx) / w as f64;
        if uu >= 1.0 {
            uu -= 1.0;
        }
        let vv = (j as f64 + fy) / nrows as f64;
        // Single-precision trigonometry, as in `direction_to_uv`; the direction is renormalised.
        let (st, ct) = ((vv * PI) as f32).sin_cos();
        let (sp, cp) = ((uu * 2.0 * PI) as f32).sin_cos();
        let (st, ct, sp, cp) = (st as f64, ct as f64, sp as f64, cp as f64);
        if !(st > 0.0) {
            return None;
        }
        let d = Vec3::new(st * sp, ct, -st * cp).normalize();
        let (l, p) = self.bilerp(i, j, fx as f32, fy as f32);
        let pdf = p / (2.0 * PI * PI * st);
        if !(pdf > 0.0) {
            return None;
        }
        Some((d, l, pdf))
    }
}

/// Scratch space of `build_alias_into`.
#[derive(Default)]
struct AliasScratch {
    q: Vec<f64>,
    idx: Vec<u32>,
}

/// Walker's alias table (Walker 1977) for `weights`, into `table` (as long as `weights`), by
/// Vose's construction (1991): the entries below the mean are listed at the front and the
/// others at the back (without branches), then each small entry takes the remainder of its
/// probability from the current large one; a large entry that becomes small is paired next.
/// With `unit`, the probabilities are rounded to multiples of 1 / unit as they are set, and the
/// large entries give what the rounded values leave.
fn build_alias_into(weights: &[f64], table: &mut [Alias], unit: Option<f64>, scratch: &mut AliasScratch) {
    let n = weights.len();
    let total = sum(weights);
    for (i, t) in table.iter_mut().enumerate() {
        *t = Alias { p: 1.0, alias: i as u32 };
    }
    if !(total > 0.0) || n == 0 {
        // Never selected; any valid table will do.
        return;
    }
    let scale = n as f64 / total;
    let AliasScratch { q, idx } = scratch;
    q.clear();
    q.extend(weights.iter().map(|w| w * scale));
    idx.clear();
    idx.resize(n, 0);
    let (mut ns, mut nl) = (0usize, 0usize);
    for (k, &v) in q.iter().enumerate() {
        let small = v < 1.0;
        idx[ns] = k as u32;
        idx[n - 1 - nl] = k as u32;
        ns += small as usize;
        nl += !small as usize;
    }
    // Smalls are idx[..ns] in order, larges idx[ns..] from the back; `ql` is what remains of
    // the current large entry `l`.
    if ns == 0 || nl == 0 {
        return;
    }
    let round = |p: f64| match unit {
        Some(u) => (p * u).round().clamp(0.0, u) / u,
        None => p as f32 as f64,
    };
    let (mut si, mut li) = (1usize, n - 1);
    let mut c = idx[0] as usize;
    let mut l = idx[li] as usize;
    let mut ql = q[l];
    loop {
        let p = round(q[c]);
        table[c] = Alias { p: p as f32, alias: l as u32 };
        ql += p - 1.0;
        if ql < 1.0 {
            // The large entry is now small: it is paired next, with the following large one.
            q[l] = ql;
            c = l;
            if li == ns {
                break;
            }
            li -= 1;
            l = idx[li] as usize;
            ql = q[l];
        } else if si < ns {
            c = idx[si] as usize;
            si += 1;
        } else {
            break;
        }
    }
}

/// A sum in four interleaved parts (not bound by the latency of one chain of additions).
fn sum(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let rest: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for k in 0..4 {
            acc[k] += c[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest
}

/// The RGB pixels of a single-layer OpenEXR file, as texels with the wrapping column, its
/// blocks decompressed in parallel: `None` for any file that this does not cover (several
/// layers, subsampled or integer channels, deep data, non-finite values, a map that is not
/// lat-long, an unreadable or corrupt file), which the general reader then handles.
fn read_exr_texels(path: &Path) -> Option<(Table<Texel>, Vec<f32>, usize, usize)> {
    use exr::block::UncompressedBlock;
    use exr::block::chunk::{Chunk, CompressedBlock};
    use exr::meta::attribute::SampleType;
    use half::slice::{HalfBitsSliceExt, HalfFloatSliceExt};
    let bytes = std::fs::read(path).ok()?;
    let reader = exr::block::read(std::io::Cursor::new(&bytes[..]), false).ok()?;
    let meta = reader.meta_data().clone();
    let [header] = meta.headers.as_slice() else { return None };
    let list = &header.channels.list;
    let find = |n: &str| list.iter().position(|c| c.name == *n);
    let rgb = [find("R")?, find("G")?, find("B")?];
    if header.deep
        || list.iter().any(|c| c.sampling.x() != 1 || c.sampling.y() != 1)
        || rgb.iter().any(|&c| list[c].sample_type == SampleType::U32)
    {
        return None;
    }
    let (w, h) = (header.layer_size.width(), header.layer_size.height());
    if check_size(w, h, "").is_err() {
        return None;
    }
    // Scan-line blocks of `lines` rows (the last maybe fewer), each read once, in row order.
    let lines = header.compression.scan_lines_per_block();
    let origin = header.own_attributes.layer_position.y() as i64;
    let mut chunks: Vec<(usize, Chunk)> = reader
        .all_chunks(false)
        .ok()?
        .map(|c| {
            let c = c.ok()?;
            let CompressedBlock::ScanLine(b) = &c.compressed_block else { return None };
            let y = usize::try_from(b.y_coordinate as i64 - origin).ok()?;
            (y % lines == 0).then_some((y / lines, c))
        })
        .collect::<Option<_>>()?;
    chunks.sort_by_key(|c| c.0);
    if chunks.len() != h.div_ceil(lines) || chunks.iter().enumerate().any(|(k, c)| c.0 != k) {
        return None;
    }
    // Each block decompressed, converted and its luminances computed in one task.
    let stride = w + 1;
    let mut texels: Table<Texel> = Table::zeroed(stride * h);
    let mut lums = vec![0.0f32; stride * h];
    let ok = texels.par_chunks_mut(lines * stride).zip(lums.par_chunks_mut(lines * stride)).zip(chunks).all(
        |((t, l), (k, chunk))| {
            let Ok(b) = UncompressedBlock::decompress_chunk(chunk, &meta, false) else { return false };
            let ix = b.index;
            if ix.layer != 0
                || ix.level.x() != 0
                || ix.level.y() != 0
                || ix.pixel_position.x() != 0
                || ix.pixel_size.width() != w
                || ix.pixel_position.y() != k * lines
                || ix.pixel_size.height() * stride != t.len()
            {
                return false;
            }
            let (mut bits, mut vals) = (vec![0u16; w], vec![0.0f32; w]);
            let mut data = &b.data[..];
            for (row, lrow) in t.chunks_mut(stride).zip(l.chunks_mut(stride)) {
                for (ci, c) in list.iter().enumerate() {
                    let size = c.sample_type.bytes_per_sample() * w;
                    let Some(line) = data.get(..size) else { return false };
                    data = &data[size..];
                    let Some(k) = rgb.iter().position(|&r| r == ci) else { continue };
                    if c.sample_type == SampleType::F16 {
                        for (b, s) in bits.iter_mut().zip(line.chunks_exact(2)) {
                            *b = u16::from_ne_bytes([s[0], s[1]]);
                        }
                        bits.reinterpret_cast::<half::f16>().convert_to_f32_slice(&mut vals);
                    } else {
                        for (v, s) in vals.iter_mut().zip(line.chunks_exact(4)) {
                            *v = f32::from_ne_bytes([s[0], s[1], s[2], s[3]]);
                        }
                    }
                    if vals.iter().any(|v| !v.is_finite()) {
                        return false;
                    }
                    for (t, v) in row.iter_mut().zip(&vals) {
                        t.rgb[k] = v.max(0.0);
                    }
                }
                row[w].rgb = row[0].rgb;
                luminances(row, lrow);
            }
            true
        },
    );
    ok.then_some((texels, lums, w, h))
}

/// The studio environment as an image.
fn studio_image(h: usize) -> Image {
    let w = 2 * h;
    let mut img = Image::new(w, h);
    // Soft rectangular lights: (centre direction, half-extents in radians (azimuth, elevation),
    // radiance).
    let lights: [(Vec3, f64, f64, [f64; 3]); 3] = [
        (Vec3::new(-0.55, 0.65, 0.52).normalize(), 0.42, 0.30, [9.0, 8.6, 8.0]),
        (Vec3::new(0.85, 0.15, 0.5).normalize(), 0.22, 0.45, [2.2, 2.4, 2.6]),
        (Vec3::new(0.2, 0.35, -0.9).normalize(), 0.60, 0.08, [6.0, 6.0, 6.0]),
    ];
    for y in 0..h {
        for x in 0..w {
            let u = (x as f64 + 0.5) / w as f64;
            let v = y as f64 / (h - 1) as f64;
            let d = EnvMap::uv_to_direction(u, v);
            // Background: a floor of dark grey, walls rising to a lighter ceiling.
            let t = 0.5 * (d.y + 1.0);
            let base = if d.y < 0.0 { 0.05 + 0.06 * t } else { 0.11 + 0.27 * t * t };
            let mut c = [base, base, base * 1.05];
            for (centre, ha, he, rad) in lights {
                // Local coordinates of d about the light's centre.
                let up = Vec3::Y;
                let right = up.cross(centre).normalize();
                let top = centre.cross(right);
                let cos_c = d.dot(centre);
                if cos_c <= 0.0 {
                    continue;
                }
                let a = d.dot(right).atan2(cos_c);
                let e = d.dot(top).atan2(cos_c);
                // Smooth edges (a smoothstep over 15% of the extent).
                let edge = |q: f64, half: f64| {
                    let s = ((half - q.abs()) / (0.15 * half)).clamp(0.0, 1.0);
                    s * s * (3.0 - 2.0 * s)
                };
                let k = edge(a, ha) * edge(e, he);
                for ch in 0..3 {
                    c[ch] += k * rad[ch];
                }
            }
            img.set(x, y, c.map(|v| v as f32));
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;
    use brdfkit::sampling::Sampler;

    #[test]
    fn uv_direction_round_trip() {
        let mut s = Sampler::new(1, 1);
        for _ in 0..1000 {
            let (u, v) = (s.next_1d(), 0.001 + 0.998 * s.next_1d());
            let d = EnvMap::uv_to_direction(u, v);
            let (u2, v2) = EnvMap::direction_to_uv(d);
            let du = (u - u2).abs();
            assert!(du.min(1.0 - du) < 1e-6 && (v - v2).abs() < 1e-6);
        }
        // The landmarks of the orientation.
        assert!((EnvMap::uv_to_direction(0.5, 0.5) - Vec3::Z).length() < 1e-12);
        assert!((EnvMap::uv_to_direction(0.25, 0.5) - Vec3::X).length() < 1e-12);
        assert!((EnvMap::uv_to_direction(0.0, 0.0) - Vec3::Y).length() < 1e-12);
    }

    #[test]
    fn pdf_integrates_to_one_and_matches_sampling() {
        let env = EnvMap::studio(32);
        // Integrate the pdf over the sphere on a fine (u, v) grid aligned with the 64 x 31 cells.
        let (nu, nv) = (512, 248);
        let mut sum = 0.0;
        for j in 0..nv {
            for i in 0..nu {
                let (u, v) = ((i as f64 + 0.5) / nu as f64, (j as f64 + 0.5) / nv as f64);
                let d = EnvMap::uv_to_direction(u, v);
                sum += env.pdf(d) * (v * PI).sin() * 2.0 * PI * PI / (nu * nv) as f64;
            }
        }
        assert!((sum - 1.0).abs() < 1e-6, "{sum}");
        // Sampled directions report the density that pdf() gives them, and the radiance of eval().
        let mut s = Sampler::new(2, 3);
        for _ in 0..2000 {
            let (d, l, p) = env.sample(s.next_2d()).unwrap();
            assert!((d.length() - 1.0).abs() < 1e-9);
            let p2 = env.pdf(d);
            assert!((p - p2).abs() <= 1e-6 * p.max(1.0), "{p} {p2}");
            assert!((l - env.eval(d)).max_component().abs() < 1e-4);
        }
        // An estimator of the integral of luminance by sampling agrees with quadrature.
        let mut est = 0.0;
        let n = 200_000;
        for _ in 0..n {
            let (_, l, p) = env.sample(s.next_2d()).unwrap();
            est += l.luminance() / p;
        }
        est /= n as f64;
        let mut quad = 0.0;
        for j in 0..nv {
            for i in 0..nu {
                let (u, v) = ((i as f64 + 0.5) / nu as f64, (j as f64 + 0.5) / nv as f64);
                quad += env.lookup(u, v).luminance() * (v * PI).sin() * 2.0 * PI * PI / (nu * nv) as f64;
            }
        }
        assert!((est / quad - 1.0).abs() < 0.01, "{est} vs {quad}");
    }

    /// Whether two maps hold the same texels and tables.
    fn same(a: &EnvMap, b: &EnvMap) -> bool {
        (a.width, a.height) == (b.width, b.height) && a.texels == b.texels && a.rows == b.rows && a.cols == b.cols
    }

    #[test]
    fn exr_files_read_as_their_images() {
        // The parallel block reader gives the maps the general reader gives, for half (the
        // shared Grace Cathedral map) and float (written here) files; negative pixels read as
        // zero.
        let dir = std::env::temp_dir().join(format!("brdfkit-env-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut img = studio_image(32);
        img.set(5, 7, [-1.0, 0.5, 2.0]);
        let path = dir.join("studio.exr");
        img.save(&path, 0.0, Default::default()).unwrap();
        let grace = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/envmaps/grace_latlong.exr");
        let mut paths = vec![path.clone()];
        if grace.exists() {
            paths.push(grace);
        }
        for p in &paths {
            assert!(read_exr_texels(p).is_some(), "{}", p.display());
            let fast = EnvMap::from_exr(p).unwrap();
            let general = EnvMap::from_image(&Image::read_exr(p).unwrap(), "x").unwrap();
            assert!(same(&fast, &general), "{}", p.display());
        }
        assert_eq!(EnvMap::from_exr(&path).unwrap().lookup(5.5 / 64.0, 7.0 / 31.0)[0], 0.0);
        // Files it leaves to the general reader, which reports their errors.
        img.set(1, 1, [f32::NAN, 0.0, 0.0]);
        let nan = dir.join("nan.exr");
        img.save(&nan, 0.0, Default::default()).unwrap();
        assert!(read_exr_texels(&nan).is_none());
        assert!(EnvMap::from_exr(&nan).unwrap_err().to_string().contains("non-finite"));
        let square = dir.join("square.exr");
        Image::filled(8, 8, [1.0; 3]).save(&square, 0.0, Default::default()).unwrap();
        assert!(read_exr_texels(&square).is_none());
        assert!(EnvMap::from_exr(&square).unwrap_err().to_string().contains("twice as wide"));
        assert!(EnvMap::from_exr(&dir.join("missing.exr")).unwrap_err().to_string().contains("cannot read EXR"));
        // A tiled file goes through the general reader, to the same map.
        let tiled = dir.join("tiled.exr");
        let img = studio_image(32);
        let channels = exr::prelude::SpecificChannels::rgb(|p: exr::prelude::Vec2<usize>| {
            let c = img.get(p.x(), p.y());
            (c[0], c[1], c[2])
        });
        use exr::prelude::WritableImage;
        exr::prelude::Image::from_channels((64, 32), channels).write().to_file(&tiled).unwrap();
        assert!(read_exr_texels(&tiled).is_none());
        assert!(same(&EnvMap::from_exr(&tiled).unwrap(), &EnvMap::from_image(&img, "x").unwrap()));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn alias_tables_realise_their_weights() {
        // The probability of each entry, p_i plus the remainders of the entries aliased to it,
        // over n, is its share of the weight.
        let mut s = Sampler::new(3, 4);
        for n in [1usize, 2, 3, 10, 1000] {
            for kind in 0..4 {
                let weights: Vec<f64> = (0..n)
                    .map(|i| match kind {
                        0 => 1.0,
                        1 => s.next_1d(),
                        2 => {
                            if i % 97 == 5 {
                                1000.0
                            } else {
                                s.next_1d() * 1e-3
                            }
                        }
                        _ => {
                            if i % 3 == 0 {
                                0.0
                            } else {
                                s.next_1d().powi(8)
                            }
                        }
                    })
                    .collect();
                let total: f64 = weights.iter().sum();
                if total == 0.0 {
                    continue;
                }
                for (unit, tol) in [(None, 1e-6), (Some(CELL_P_UNIT), 1e-4)] {
                    let mut table = vec![Alias { p: 0.0, alias: 0 }; n];
                    build_alias_into(&weights, &mut table, unit, &mut AliasScratch::default());
                    let mut prob = Vec::new();
                    realised(n, |i| (table[i].p as f64, table[i].alias as usize), &mut prob);
                    for i in 0..n {
                        let want = weights[i] / total;
                        assert!(
                            (prob[i] - want).abs() < tol * (1.0 + want * n as f64) / n as f64,
                            "n {n} kind {kind} unit {unit:?} entry {i}: {} vs {want}",
                            prob[i]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn bad_maps_are_rejected() {
        assert!(EnvMap::from_image(&Image::new(6, 4), "x").unwrap_err().to_string().contains("twice as wide"));
        assert!(EnvMap::from_image(&Image::new(0, 0), "x").is_err());
        assert!(EnvMap::from_image(&Image::new(8, 4), "x").unwrap_err().to_string().contains("black"));
        let mut img = Image::filled(8, 4, [1.0; 3]);
        img.set(3, 2, [f32::NAN, 0.0, 0.0]);
        assert!(EnvMap::from_image(&img, "x").unwrap_err().to_string().contains("x=3, y=2"));
    }

    #[test]
    fn constant_map_is_constant() {
        let env = EnvMap::constant(Rgb::new(0.5, 1.0, 2.0));
        let mut s = Sampler::new(5, 5);
        for _ in 0..100 {
            let d = brdfkit::sampling::sample_uniform_sphere(s.next_2d());
            if d.y.abs() > 0.9 {
                continue;
            }
            let l = env.eval(d);
            assert!((l - Rgb::new(0.5, 1.0, 2.0)).max_component().abs() < 1e-6);
            // Uniform over the sphere up to the sin(theta) discretisation.
            let p = env.pdf(d) * 4.0 * PI;
            assert!(p > 0.5 && p < 2.0, "{p}");
        }
    }
}

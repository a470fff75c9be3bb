//! The canonical random numbers of a render: a pure function of the seed, the pixel, the sample
//! index and the dimension, so that an image never depends on the number of threads, and the
//! scalar and the vectorised integrators draw the same numbers.
//!
//! Dimensions: 0 and 1 place the sample in the pixel; bounce `b` (0 at the first surface hit)
//! uses `2 + 6 b + k`: k = 0, 1 the light sample, 2 the choice of a BSDF component, 3, 4 the
//! BSDF sample and 5 Russian roulette.
//!
//! Independent numbers hash the sample index and the dimension with two per-pixel keys. With
//! stratification, every pair of dimensions (the pixel position, and each bounce's light and
//! BSDF samples) comes from Owen-scrambled Sobol' points instead: the first two dimensions of
//! the Sobol' sequence (a (0, 2)-sequence in base 2: for 2^m samples, every elementary interval
//! of area 2^-m holds exactly one point), scrambled by a nested uniform random permutation of
//! the binary digits (Owen 1995) computed by hashing (Laine & Karras 2011; Burley 2020); the
//! single dimensions (component choice, Russian roulette) are scrambled van der Corput points.
//! Each pair and each single dimension has its own scramble and its own random permutation of
//! the sample indices, so that they are uncorrelated (the "padding" of Kollig & Keller 2002).
//!
//! Everything is written once over integer lanes (`brdfkit::lanes::UInt`): `u32` for one
//! sample, or the integer lanes of a SIMD level for a packet of samples of one pixel.

use brdfkit::lanes::{Mask, UInt};

/// First dimension of bounce `b`.
#[inline]
pub const fn bounce_dim(b: usize) -> u32 {
    (2 + 6 * b) as u32
}

/// Offsets within a bounce's dimensions.
pub const LIGHT: u32 = 0;
pub const COMPONENT: u32 = 2;
pub const BSDF: u32 = 3;
pub const ROULETTE: u32 = 5;

/// A 32-bit integer hash with full avalanche (multiply-xorshift; the constants are those of
/// C. Wellons' "lowbias32"), lane by lane.
#[inline(always)]
pub fn mix32<U: UInt>(x: U) -> U {
    let x = x ^ x.shr(16);
    let x = x.wrapping_mul(U::splat(0x7feb_352d));
    let x = x ^ x.shr(15);
    let x = x.wrapping_mul(U::splat(0x846c_a68b));
    x ^ x.shr(16)
}

/// A 64-bit hash (the SplitMix64 finaliser).
#[inline]
pub const fn mix64(mut x: u64) -> u64 {
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// Weyl increment that spreads dimensions over the 32-bit range.
pub const DIM_STEP: u32 = 0x9e37_79b9;

/// Even multipliers of the nested scramble (each output digit depends only on the digits above it).
pub const OWEN_MUL: [u32; 3] = [0x5a3c_e7d2, 0x2f91_b36c, 0xc4e6_1a58];

/// Odd multipliers of the index permutation.
pub const PERM_MUL: [u32; 3] = [0x2c1b_3c6d, 0x297a_2d39, 0x9e48_5565];

/// Bit-reversed direction numbers of the second Sobol' dimension (primitive polynomial x + 1):
/// v_0 = 2^31, v_k = v_(k-1) xor v_(k-1) >> 1, each reversed.
pub const SOBOL1_REV: [u32; 32] = {
    let mut t = [0u32; 32];
    let mut v = 1u32 << 31;
    let mut k = 0;
    while k < 32 {
        t[k] = v.reverse_bits();
        v ^= v >> 1;
        k += 1;
    }
    t
};

/// The per-pixel keys of the random numbers.
#[derive(Clone, Copy, Debug)]
pub struct PixelKeys {
    pub k1: u32,
    pub k2: u32,
}

impl PixelKeys {
    pub fn new(seed: u64, pixel: u64) -> PixelKeys {
        let h = mix64(mix64(seed ^ 0x6a09_e667_f3bc_c908).wrapping_add(pixel));
        PixelKeys { k1: h as u32, k2: (h >> 32) as u32 }
    }

    /// The per-sample half of an independent number (shared by all dimensions of a sample).
    #[inline(always)]
    pub fn sample_hash<U: UInt>(&self, i: U) -> U {
        mix32(i ^ U::splat(self.k1))
    }

    /// An independent 32-bit number for sample `i` (through `sample_hash`) and dimension `d`.
    #[inline(always)]
    pub fn independent<U: UInt>(&self, sample_hash: U, d: u32) -> U {
        mix32(sample_hash.wrapping_add(U::splat(d.wrapping_mul(DIM_STEP))) ^ U::splat(self.k2))
    }

    /// Key of the index permutation of the stratified dimension(s) starting at `d`.
    #[inline(always)]
    pub fn perm_key(&self, d: u32) -> u32 {
        mix32(self.k1 ^ mix32(d.wrapping_mul(DIM_STEP) ^ 0x3c6e_f372))
    }

    /// Seed of the digit scramble of stratified dimension `d`.
    #[inline(always)]
    pub fn scramble_seed(&self, d: u32) -> u32 {
        mix32(self.k2 ^ mix32(d.wrapping_mul(DIM_STEP) ^ 0xa54f_f53a))
    }
}

/// Number of binary digits of indices below `n`: the smallest `k` with 2^k >= n.
#[inline]
pub fn index_bits(n: u32) -> u32 {
    if n <= 1 { 0 } else { 32 - (n - 1).leading_zeros() }
}

/// One round of a keyed bijection of [0, 2^bits): odd multiplications and xorshifts modulo
/// 2^bits, with the key mixed in.
#[inline(always)]
pub fn perm_round<U: UInt>(x: U, key: u32, bits: u32, mask: u32) -> U {
    let s = bits.div_ceil(2).max(1);
    let m = U::splat(mask);
    let x = (x ^ U::splat(key)) & m;
    let x = x.wrapping_mul(U::splat(PERM_MUL[0])) & m;
    let x = x ^ x.shr(s);
    let x = x.wrapping_add(U::splat(key >> 8)).wrapping_mul(U::splat(PERM_MUL[1])) & m;
    let x = x ^ x.shr(s);
    let x = (x ^ U::splat(key >> 16)).wrapping_mul(U::splat(PERM_MUL[2])) & m;
    x ^ x.shr(s)
}

/// Element `i` of a random permutation of [0, n) chosen by `key` (a keyed bijection of the
/// enclosing power of two, iterated until it falls below n: cycle walking), lane by lane.
/// Every lane must hold an index below `n` (a cycle through a larger one may never fall below).
#[inline(always)]
pub fn permute<U: UInt>(i: U, n: u32, key: u32) -> U {
    let bits = index_bits(n);
    if bits == 0 {
        return U::splat(0);
    }
    let mask = if bits >= 32 { u32::MAX } else { (1u32 << bits) - 1 };
    let nn = U::splat(n);
    let mut x = perm_round(i, key, bits, mask);
    let mut pending = !x.lt(nn);
    while pending.any() {
        x = U::select(pending, perm_round(x, key, bits, mask), x);
        pending = !x.lt(nn);
    }
    x
}

/// Nested uniform scramble of a bit-reversed 32-bit fraction, returned in the natural order:
/// digit k of the result (from the most significant) is digit k of the input flipped by a
/// random function of the digits above it.
#[inline(always)]
pub fn owen_scramble_rev<U: UInt>(x: U, seed: u32) -> U {
    let x = x.wrapping_add(U::splat(seed));
    let x = x ^ x.wrapping_mul(U::splat(OWEN_MUL[0]));
    let x = x.wrapping_add(U::splat(seed.rotate_left(13) | 1));
    let x = x ^ x.wrapping_mul(U::splat(OWEN_MUL[1]));
    let x = x ^ x.wrapping_mul(U::splat(OWEN_MUL[2]));
    x.reverse_bits()
}

/// Bit-reversed second Sobol' coordinate of indices `j` below 2^bits: the XOR of the direction
/// numbers of j's set bits.
#[inline(always)]
pub fn sobol1_rev<U: UInt>(j: U, bits: u32) -> U {
    let mut x = U::splat(0);
    let one = U::splat(1);
    let mut k = 0;
    while k < bits {
        // All ones where bit k of j is set.
        let set = U::splat(0).wrapping_sub(j.shr(k) & one);
        x = x ^ (set & U::splat(SOBOL1_REV[k as usize]));
        k += 1;
    }
    x
}

/// Stratified 2D sample `i` of `n` for the dimension pair starting at `d`.
#[inline(always)]
pub fn stratified_2d<U: UInt>(keys: &PixelKeys, i: U, n: u32, d: u32) -> (U, U) {
    let j = permute(i, n, keys.perm_key(d));
    (
        owen_scramble_rev(j, keys.scramble_seed(d)),
        owen_scramble_rev(sobol1_rev(j, index_bits(n)), keys.scramble_seed(d + 1)),
    )
}

/// Stratified 1D sample `i` of `n` for dimension `d`.
#[inline(always)]
pub fn stratified_1d<U: UInt>(keys: &PixelKeys, i: U, n: u32, d: u32) -> U {
    let j = permute(i, n, keys.perm_key(d));
    owen_scramble_rev(j, keys.scramble_seed(d))
}

/// A 32-bit number as a double in [0, 1) (exactly).
#[inline]
pub fn to_f64(x: u32) -> f64 {
    x as f64 * (1.0 / 4_294_967_296.0)
}

/// How a dimension is stratified.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stratum {
    /// The first of a pair.
    First,
    /// The second of the pair that starts one dimension earlier.
    Second,
    /// A dimension on its own.
    Single,
}

/// The role of dimension `d` under stratification.
#[inline]
pub const fn stratum(d: u32) -> Stratum {
    if d < 2 {
        return if d == 0 { Stratum::First } else { Stratum::Second };
    }
    match (d - 2) % 6 {
        0 | 3 => Stratum::First,
        1 | 4 => Stratum::Second,
        _ => Stratum::Single,
    }
}

/// The random numbers of samples of one pixel, a sample a lane (`U = u32` for one sample).
#[derive(Clone, Copy, Debug)]
pub struct SampleNumbers<U> {
    keys: PixelKeys,
    i: U,
    n: u32,
    hash: U,
    stratified: bool,
}

impl<U: UInt> SampleNumbers<U> {
    /// Samples `i` of `n` (every lane below `n`) of the pixel with `keys`; `stratified`
    /// selects stratified dimensions.
    #[inline(always)]
    pub fn new(keys: PixelKeys, i: U, n: u32, stratified: bool) -> SampleNumbers<U> {
        SampleNumbers { keys, i, n, hash: keys.sample_hash(i), stratified }
    }

    /// Dimension `d` as 32-bit numbers.
    #[inline(always)]
    pub fn get(&self, d: u32) -> U {
        if !self.stratified {
            return self.keys.independent(self.hash, d);
        }
        match stratum(d) {
            Stratum::First => stratified_2d(&self.keys, self.i, self.n, d).0,
            Stratum::Second => stratified_2d(&self.keys, self.i, self.n, d - 1).1,
            Stratum::Single => stratified_1d(&self.keys, self.i, self.n, d),
        }
    }

    /// Dimensions `d`, `d + 1`, computed together when they are a stratified pair.
    #[inline(always)]
    pub fn get_2d(&self, d: u32) -> (U, U) {
        if self.stratified && stratum(d) == Stratum::First {
            return stratified_2d(&self.keys, self.i, self.n, d);
        }
        (self.get(d), self.get(d + 1))
    }
}

impl SampleNumbers<u32> {
    /// Dimension `d` in [0, 1).
    pub fn get_f64(&self, d: u32) -> f64 {
        to_f64(self.get(d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_are_bijections() {
        for n in [1u32, 2, 3, 5, 16, 63, 64, 100, 1000, 4096] {
            for key in [0u32, 1, 0xdead_beef, 0x1234_5678] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let p = permute::<u32>(i, n, key) as usize;
                    assert!(!seen[p], "n {n} key {key}: {p} twice");
                    seen[p] = true;
                }
            }
        }
    }

    #[test]
    fn scrambled_sobol_points_are_nets() {
        // For 2^m points, every elementary interval 2^-a x 2^-(m-a) holds exactly one point.
        for m in [2u32, 4, 6, 8] {
            let n = 1u32 << m;
            for seed in [3u64, 77] {
                let keys = PixelKeys::new(seed, 12345);
                let pts: Vec<(u32, u32)> = (0..n).map(|i| stratified_2d::<u32>(&keys, i, n, 2)).collect();
                for a in 0..=m {
                    let mut seen = vec![false; n as usize];
                    for &(x, y) in &pts {
                        let cx = if a == 0 { 0 } else { x >> (32 - a) };
                        let cy = if a == m { 0 } else { y >> (32 - (m - a)) };
                        let c = (cx << (m - a) | cy) as usize;
                        assert!(!seen[c], "m {m} a {a}: interval {c} twice");
                        seen[c] = true;
                    }
                }
                let strata: Vec<u32> =
                    (0..n).map(|i| stratified_1d::<u32>(&keys, i, n, bounce_dim(1) + ROULETTE) >> (32 - m)).collect();
                let mut sorted = strata.clone();
                sorted.sort();
                assert_eq!(sorted, (0..n).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn numbers_are_uniform_and_uncorrelated() {
        // Means, variances and the correlation of neighbouring dimensions and pixels.
        let n = 64u32;
        let (mut s, mut s2, mut sxy, mut count) = (0.0, 0.0, 0.0, 0.0);
        for strat in [false, true] {
            for pixel in 0..400u64 {
                let keys = PixelKeys::new(9, pixel);
                let next = PixelKeys::new(9, pixel + 1);
                for i in 0..n {
                    let a = SampleNumbers::new(keys, i, n, strat);
                    let b = SampleNumbers::new(next, i, n, strat);
                    for d in 0..20 {
                        let x = a.get_f64(d);
                        let y = a.get_f64(d + 1);
                        let z = b.get_f64(d);
                        assert!((0.0..1.0).contains(&x));
                        s += x;
                        s2 += x * x;
                        sxy += (x - 0.5) * (y - 0.5) + (x - 0.5) * (z - 0.5);
                        count += 1.0;
                    }
                }
            }
        }
        let mean = s / count;
        let var = s2 / count - mean * mean;
        assert!((mean - 0.5).abs() < 2e-3, "{mean}");
        assert!((var - 1.0 / 12.0).abs() < 2e-3, "{var}");
        assert!((sxy / count).abs() < 1e-3, "{}", sxy / count);
    }

    #[test]
    fn pairs_agree_with_single_dimensions() {
        let keys = PixelKeys::new(1, 2);
        for strat in [false, true] {
            let s = SampleNumbers::new(keys, 5, 16, strat);
            for d in [0, bounce_dim(0) + LIGHT, bounce_dim(0) + BSDF, bounce_dim(1) + LIGHT, bounce_dim(3) + BSDF] {
                assert_eq!(stratum(d), Stratum::First);
                assert_eq!(stratum(d + 1), Stratum::Second);
                assert_eq!(s.get_2d(d), (s.get(d), s.get(d + 1)), "d {d}");
            }
        }
    }
}

//! Warping canonical samples in [0,1)^2 to directions, their densities, and the random streams
//! that feed them.

use crate::geometry::{Vec2, Vec3};
use crate::lanes::{Real, Scalar, V3};
use crate::math::{FRAC_1_PI, INV_2PI, INV_4PI, ONE_MINUS_EPSILON, PI};
use rand_core::Rng;
use rand_pcg::Pcg64;

/// A deterministic random stream: PCG-XSL-RR 128/64 (O'Neill 2014) with a seed and a stream id,
/// so that parallel workers draw independent, reproducible sequences.
#[derive(Clone, Debug)]
pub struct Sampler {
    rng: Pcg64,
}

impl Sampler {
    pub fn new(seed: u64, stream: u64) -> Sampler {
        let state = (seed as u128) << 64 | 0x853c_49e6_748f_ea9b_u128;
        Sampler { rng: Pcg64::new(state, stream as u128) }
    }

    /// A uniform value in [0, 1).
    #[inline]
    pub fn next_1d(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)).min(ONE_MINUS_EPSILON)
    }

    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        Vec2::new(self.next_1d(), self.next_1d())
    }

    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }
}

/// Shirley & Chiu's concentric map from the square to the unit disk (J. Graphics Tools 1997).
#[inline(always)]
pub fn concentric_disk<T: Real>(u: [T; 2]) -> (T, T) {
    let ox = u[0].mul_add(T::c(2.0), -T::one());
    let oy = u[1].mul_add(T::c(2.0), -T::one());
    let wide = ox.abs().gt(oy.abs());
    let r = T::select(wide, ox, oy);
    // theta = pi/4 (oy/ox), or pi/2 - pi/4 (ox/oy); the centre maps to the centre.
    let q = T::select(wide, oy / ox, ox / oy).keep(r.abs().gt(T::zero()));
    let theta = T::select(wide, q * T::c(PI / 4.0), T::c(PI / 2.0) - q * T::c(PI / 4.0));
    let (s, c) = theta.sin_cos();
    (r * c, r * s)
}

/// `concentric_disk` in f64.
pub fn sample_concentric_disk(u: Vec2) -> Vec2 {
    let (x, y) = concentric_disk([u.x, u.y]);
    Vec2::new(x, y)
}

/// Cosine-weighted direction on the upper hemisphere (Malley's method); density cos(theta)/pi.
#[inline(always)]
pub fn cosine_hemisphere<T: Real>(u: [T; 2]) -> V3<T> {
    let (x, y) = concentric_disk(u);
    V3::new(x, y, (T::one() - x * x - y * y).safe_sqrt())
}

/// `cosine_hemisphere` in f64.
pub fn sample_cosine_hemisphere(u: Vec2) -> Vec3 {
    cosine_hemisphere([u.x, u.y]).into()
}

/// Density of `cosine_hemisphere`: max(0, cos theta) / pi.
#[inline(always)]
pub fn cosine_hemisphere_density<T: Real>(cos_theta: T) -> T {
    cos_theta.max(T::zero()) * T::c(FRAC_1_PI)
}

#[inline]
pub fn cosine_hemisphere_pdf(cos_theta: f64) -> f64 {
    cosine_hemisphere_density(cos_theta)
}

/// Uniform direction on the upper hemisphere; density 1/(2 pi).
#[inline(always)]
pub fn uniform_hemisphere<T: Real>(u: [T; 2]) -> V3<T> {
    let z = u[0];
    let r = (T::one() - z * z).safe_sqrt();
    let (s, c) = (T::c(2.0 * PI) * u[1]).sin_cos();
    V3::new(r * c, r * s, z)
}

/// `uniform_hemisphere` in f64.
pub fn sample_uniform_hemisphere(u: Vec2) -> Vec3 {
    uniform_hemisphere([u.x, u.y]).into()
}

pub const UNIFORM_HEMISPHERE_PDF: f64 = INV_2PI;

/// Uniform direction on the sphere; density 1/(4 pi).
#[inline(always)]
pub fn uniform_sphere<T: Real>(u: [T; 2]) -> V3<T> {
    let z = u[0].mul_add(T::c(-2.0), T::one());
    let r = (T::one() - z * z).safe_sqrt();
    let (s, c) = (T::c(2.0 * PI) * u[1]).sin_cos();
    V3::new(r * c, r * s, z)
}

/// `uniform_sphere` in f64.
pub fn sample_uniform_sphere(u: Vec2) -> Vec3 {
    uniform_sphere([u.x, u.y]).into()
}

pub const UNIFORM_SPHERE_PDF: f64 = INV_4PI;

/// Direction about +z with density (n + 1)/(2 pi) cos^n(theta) on the upper hemisphere: the
/// Phong lobe (Lafortune & Willems 1994, "Using the modified Phong reflectance model").
#[inline(always)]
pub fn cosine_power<P: Scalar, T: Real>(u: [T; 2], n: P) -> V3<T> {
    let cos_t = u[0].powf(T::lift((n + P::one()).recip()));
    let sin_t = (T::one() - cos_t * cos_t).safe_sqrt();
    let (s, c) = (T::c(2.0 * PI) * u[1]).sin_cos();
    V3::new(sin_t * c, sin_t * s, cos_t)
}

/// `cosine_power` in f64.
pub fn sample_cosine_power(u: Vec2, n: f64) -> Vec3 {
    cosine_power([u.x, u.y], n).into()
}

/// Density of `cosine_power` at a direction with the given cosine to the lobe axis.
#[inline(always)]
pub fn cosine_power_density<P: Scalar, T: Real>(cos_t: T, n: P) -> T {
    let norm = T::lift((n + P::one()) * P::c(INV_2PI));
    (cos_t.max(T::zero()).min(T::one()).powf(T::lift(n)) * norm).keep(cos_t.gt(T::zero()))
}

/// `cosine_power_density` in f64.
#[inline]
pub fn cosine_power_pdf(cos_t: f64, n: f64) -> f64 {
    cosine_power_density(cos_t, n)
}

/// Pick an index with probability proportional to `weights` using `u` in [0,1); returns the index
/// and `u` remapped to [0,1) for reuse. `None` when every weight is zero.
pub fn sample_discrete(weights: &[f64], u: f64) -> Option<(usize, f64, f64)> {
    let total: f64 = weights.iter().sum();
    if !(total > 0.0) {
        return None;
    }
    let target = u * total;
    let mut acc = 0.0;
    for (i, &w) in weights.iter().enumerate() {
        if w > 0.0 && (target < acc + w || i + 1 == weights.len()) {
            let remapped = ((target - acc) / w).clamp(0.0, ONE_MINUS_EPSILON);
            return Some((i, w / total, remapped));
        }
        acc += w;
    }
    // Rounding left us past the end: take the last positive weight.
    let i = weights.iter().rposition(|&w| w > 0.0)?;
    Some((i, weights[i] / total, 0.5))
}

/// Balance heuristic and power heuristic (beta 2) of Veach & Guibas 1995.
#[inline]
pub fn power_heuristic(nf: f64, f_pdf: f64, ng: f64, g_pdf: f64) -> f64 {
    let f = nf * f_pdf;
    let g = ng * g_pdf;
    if f.is_infinite() {
        return 1.0;
    }
    if f == 0.0 && g == 0.0 { 0.0 } else { f * f / (f * f + g * g) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warps_land_on_their_domain() {
        let mut s = Sampler::new(7, 0);
        for _ in 0..10_000 {
            let u = s.next_2d();
            let d = sample_concentric_disk(u);
            assert!(d.length() <= 1.0 + 1e-12);
            let w = sample_cosine_hemisphere(u);
            assert!((w.length() - 1.0).abs() < 1e-12 && w.z >= 0.0);
            let w = sample_uniform_sphere(u);
            assert!((w.length() - 1.0).abs() < 1e-12);
            let w = sample_cosine_power(u, 20.0);
            assert!((w.length() - 1.0).abs() < 1e-12 && w.z >= 0.0);
        }
    }

    #[test]
    fn cosine_power_pdf_integrates_to_one() {
        for n in [0.0, 1.0, 10.0, 300.0] {
            // Integrate over theta with the midpoint rule on a fine grid.
            let m = 200_000;
            let mut sum = 0.0;
            for i in 0..m {
                let t = (i as f64 + 0.5) / m as f64 * PI / 2.0;
                sum += cosine_power_pdf(t.cos(), n) * t.sin() * 2.0 * PI * (PI / 2.0 / m as f64);
            }
            assert!((sum - 1.0).abs() < 1e-6, "n {n}: {sum}");
        }
    }

    #[test]
    fn discrete_sampling_follows_weights() {
        let w = [0.0, 1.0, 3.0, 0.0];
        let mut counts = [0usize; 4];
        let mut s = Sampler::new(1, 2);
        for _ in 0..40_000 {
            let (i, p, r) = sample_discrete(&w, s.next_1d()).unwrap();
            assert!((0.0..1.0).contains(&r));
            assert!((p - w[i] / 4.0).abs() < 1e-15);
            counts[i] += 1;
        }
        assert_eq!(counts[0] + counts[3], 0);
        assert!((counts[2] as f64 / 40_000.0 - 0.75).abs() < 0.01);
        assert!(sample_discrete(&[0.0, 0.0], 0.3).is_none());
    }

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<f64> = {
            let mut s = Sampler::new(3, 1);
            (0..5).map(|_| s.next_1d()).collect()
        };
        let b: Vec<f64> = {
            let mut s = Sampler::new(3, 1);
            (0..5).map(|_| s.next_1d()).collect()
        };
        let c: Vec<f64> = {
            let mut s = Sampler::new(3, 2);
            (0..5).map(|_| s.next_1d()).collect()
        };
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}

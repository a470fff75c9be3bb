//! The mappings applied to every bin and channel before the reduction.
//!
//! - `log` (Matusik et al. 2003 work on log values): x = ln(rho + eps).
//! - `nielsen` (Nielsen et al. 2015, the log-relative mapping):
//!   x = ln((rho c + eps) / (rho_med c + eps)), with c = clamp(cos theta_i cos theta_o, 0.01, 1) at
//!   the bin's centre and rho_med the median of the bin and channel over the database (for an
//!   even number of tables, the mean of the two middle values, as numpy's median).
//!
//! eps = 0.001 in both. The inverses: rho = exp(x) - eps, and
//! rho = ((rho_med c + eps) exp(x) - eps) / c.

use brdfkit::measured::merl::{Bin, directions};

/// The epsilon of both mappings.
pub const EPSILON: f64 = 0.001;
/// The lower clamp of the cosine weight c of the Nielsen mapping.
pub const COS_MIN: f64 = 0.01;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mapping {
    Log,
    Nielsen,
}

impl Mapping {
    pub const NAMES: &'static [&'static str] = &["log", "nielsen"];

    pub fn from_name(s: &str) -> Option<Mapping> {
        match s {
            "log" => Some(Mapping::Log),
            "nielsen" => Some(Mapping::Nielsen),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Mapping::Log => "log",
            Mapping::Nielsen => "nielsen",
        }
    }

    /// x of a BRDF value `rho` in a bin of cosine weight `c` and median `med` (Nielsen only).
    #[inline]
    pub fn forward(self, rho: f64, c: f64, med: f64) -> f64 {
        match self {
            Mapping::Log => (rho + EPSILON).ln(),
            Mapping::Nielsen => ((rho * c + EPSILON) / (med * c + EPSILON)).ln(),
        }
    }

    /// `forward` rounded to f32, with the logarithm taken in f32 (of the f64 argument rounded
    /// to f32): within an ulp or two of `forward(..) as f32`. `Model::map` of a whole table
    /// takes 29 ms with it against 40 ms with `forward` (2 cores).
    #[inline]
    pub fn forward_f32(self, rho: f64, c: f64, med: f64) -> f32 {
        let arg = match self {
            Mapping::Log => rho + EPSILON,
            Mapping::Nielsen => (rho * c + EPSILON) / (med * c + EPSILON),
        };
        (arg as f32).ln()
    }

    /// The BRDF value of a mapped value `x` (not clamped: negative where x is below the image of 0).
    #[inline]
    pub fn inverse(self, x: f64, c: f64, med: f64) -> f64 {
        match self {
            Mapping::Log => x.exp() - EPSILON,
            Mapping::Nielsen => ((med * c + EPSILON) * x.exp() - EPSILON) / c,
        }
    }

    /// d rho / d x at `x`: the local scale from mapped to BRDF units.
    #[inline]
    pub fn slope(self, x: f64, c: f64, med: f64) -> f64 {
        match self {
            Mapping::Log => x.exp(),
            Mapping::Nielsen => (med * c + EPSILON) * x.exp() / c,
        }
    }
}

/// cos theta_i cos theta_o at the centre of a bin (0 when a direction is below the surface).
pub fn cos_product(bin: Bin) -> f64 {
    let (th, td, pd) = bin.centre();
    let (wi, wo) = directions(th, td, pd);
    (wi.z.max(0.0)) * (wo.z.max(0.0))
}

/// The Nielsen cosine weight c = clamp(cos theta_i cos theta_o, 0.01, 1) of a bin.
pub fn cos_weight(bin: Bin) -> f64 {
    cos_product(bin).clamp(COS_MIN, 1.0)
}

/// The Nielsen cosine weights of many bins (indices into a table), as `cos_weight` computes
/// them one by one. With the half vector at phi_h = 0, cos theta_i and cos theta_o at a bin's
/// centre are cos theta_d cos theta_h -+ sin theta_d cos phi_d sin theta_h, so the sines and
/// cosines of the 90 + 90 + 180 centre angles serve every bin (no trigonometry a bin: in a
/// profile of `db reconstruct`, the per-bin sincos and `cos_weight` were a tenth of the samples).
pub fn cos_weights(bins: &[u32]) -> Vec<f32> {
    use brdfkit::measured::merl::{PHI_D_RES, THETA_D_RES, THETA_H_RES};
    use rayon::prelude::*;
    let th: Vec<(f64, f64)> =
        (0..THETA_H_RES).map(|i| Bin { theta_h: i, theta_d: 0, phi_d: 0 }.centre().0.sin_cos()).collect();
    let td: Vec<(f64, f64)> =
        (0..THETA_D_RES).map(|i| Bin { theta_h: 0, theta_d: i, phi_d: 0 }.centre().1.sin_cos()).collect();
    let pd: Vec<f64> = (0..PHI_D_RES).map(|i| Bin { theta_h: 0, theta_d: 0, phi_d: i }.centre().2.cos()).collect();
    bins.par_iter()
        .map(|&i| {
            let b = Bin::from_index(i as usize);
            let ((sh, ch), (sd, cd)) = (th[b.theta_h], td[b.theta_d]);
            let (a, d) = (cd * ch, sd * pd[b.phi_d] * sh);
            ((a - d).max(0.0) * (a + d).max(0.0)).clamp(COS_MIN, 1.0) as f32
        })
        .collect()
}

/// The median of `v` (reordered): the middle value, or the mean of the two middle values.
pub fn median(v: &mut [f32]) -> f32 {
    let n = v.len();
    assert!(n > 0);
    let (_, m, _) = v.select_nth_unstable_by(n / 2, |a, b| a.total_cmp(b));
    let hi = *m as f64;
    if n % 2 == 1 {
        return hi as f32;
    }
    let lo = v[..n / 2].iter().copied().fold(f32::NEG_INFINITY, f32::max) as f64;
    (0.5 * (lo + hi)) as f32
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_f32_forward_mapping_is_within_two_ulps_of_the_f64_one() {
        for m in [super::Mapping::Log, super::Mapping::Nielsen] {
            for i in 0..20_000 {
                let rho = 10f64.powf(-8.0 + 12.0 * i as f64 / 20_000.0);
                let (c, med) = (0.01 + (i % 97) as f64 / 97.0, 10f64.powf(-4.0 + (i % 13) as f64 / 3.0));
                let (want, got) = (m.forward(rho, c, med) as f32, m.forward_f32(rho, c, med));
                let ulp = f32::EPSILON * want.abs().max(f32::MIN_POSITIVE);
                assert!((got - want).abs() <= 2.0 * ulp + 1e-7, "{m:?} rho {rho} c {c} med {med}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn cos_weights_equal_the_weights_from_the_bins_directions() {
        let bins: Vec<u32> = (0..brdfkit::measured::merl::BINS as u32).collect();
        let fast = super::cos_weights(&bins);
        for (&b, &w) in bins.iter().zip(&fast) {
            let want = super::cos_weight(super::Bin::from_index(b as usize));
            assert!((w as f64 - want).abs() <= 1e-6 * want, "bin {b}: {w} vs {want}");
        }
    }
}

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

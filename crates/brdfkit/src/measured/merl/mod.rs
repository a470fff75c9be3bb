//! MERL half-angle tables: the `.binary` files of the MERL BRDF database (Matusik, Pfister, Brand
//! and McMillan 2003, "A Data-Driven Reflectance Model", ACM TOG 22(3)).
//!
//! # Format
//! Three little-endian int32 dimensions (90, 90, 180), then three blocks (red, green, blue) of
//! 90 * 90 * 180 little-endian float64: phi_d varies fastest, then theta_d, then theta_h. A stored
//! value times the channel's scale (1/1500, 1.15/1500, 1.66/1500) is the BRDF in 1/sr; a negative
//! value marks a bin without data. brdfkit keeps the stored values in f32 (17.5 MB a table).
//!
//! # Lookup
//! The half vector h = normalize(wi + wo) and the difference vector d (wi rotated so that h is the
//! normal: by -phi_h about z, then by -theta_h about y, Rusinkiewicz 1998) give the bins
//! - theta_h: floor(90 sqrt(theta_h / (pi/2))), the square-root mapping that samples the
//!   specular peak finely;
//! - theta_d: floor(90 theta_d / (pi/2));
//! - phi_d: floor(180 phi_d / pi) after folding phi_d into [0, pi) (phi_d and phi_d + pi give the
//!   same value by reciprocity);
//!
//! each clamped to the table. [`reference_bin`] evaluates this mapping in the order of operations
//! of MERL's published reader (BRDFRead.cpp), which decides the bin where rounding puts a
//! direction on a bin boundary. [`bin_of`], used by the default lookup, gets the same bin for
//! every input without most of the trigonometry: theta_h through exact thresholds on h.z (the
//! reader's h.z is reproduced bit for bit), theta_d and phi_d from dot products, with a guard band
//! around each boundary, wide enough to cover the difference between the two evaluations, inside
//! which it falls back to the reference arithmetic.
//!
//! MERL's `in` direction is `wi` (towards the light) and `out` is `wo`.
//!
//! # Files of this module
//! - `reference.rs`: MERL's reference mapping, operation for operation;
//! - `exact.rs`: the fast f64 mapping that returns the reference bin for every input;
//! - `table.rs`: the table and its lookups (nearest bin, interpolation);
//! - `file.rs`: reading and writing `.binary` files;
//! - `bxdf.rs`: the BxDF over a table.

mod bxdf;
mod exact;
mod file;
mod reference;
mod table;

pub use bxdf::TableBxdf;
pub(crate) use bxdf::scalar_sampled;
pub use exact::{bin_of, bin_of_angles};
pub use reference::{
    reference_bin, reference_bin_angles, reference_direction, reference_half_diff, reference_phi_d_index,
    reference_theta_d_index, reference_theta_h_index,
};
pub use table::{MerlTable, half_diff, half_diff_lanes};

use crate::geometry::Vec3;
use crate::math::{FRAC_PI_2, PI};

/// Bins in theta_h.
pub const THETA_H_RES: usize = 90;
/// Bins in theta_d.
pub const THETA_D_RES: usize = 90;
/// Bins in phi_d (over [0, pi)).
pub const PHI_D_RES: usize = 180;
/// Bins of a table.
pub const BINS: usize = THETA_H_RES * THETA_D_RES * PHI_D_RES;
/// Stored value times this is the BRDF, per channel (MERL's RED/GREEN/BLUE_SCALE).
pub const SCALE: [f64; 3] = [1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0];
/// Size of a `.binary` file: the header and three blocks of f64.
pub const FILE_BYTES: u64 = 12 + 3 * 8 * BINS as u64;
/// The stored value of a bin without data.
pub const MISSING: f32 = -1.0;

pub(crate) const CHANNELS: [&str; 3] = ["red", "green", "blue"];

/// One bin of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Bin {
    pub theta_h: usize,
    pub theta_d: usize,
    pub phi_d: usize,
}

impl Bin {
    /// Position in a channel block.
    #[inline]
    pub fn index(self) -> usize {
        (self.theta_h * THETA_D_RES + self.theta_d) * PHI_D_RES + self.phi_d
    }

    pub fn from_index(i: usize) -> Bin {
        Bin { theta_h: i / (THETA_D_RES * PHI_D_RES), theta_d: (i / PHI_D_RES) % THETA_D_RES, phi_d: i % PHI_D_RES }
    }

    /// (theta_h, theta_d, phi_d) of the bin's centre, in radians: the centre in the square-root
    /// coordinate for theta_h.
    pub fn centre(self) -> (f64, f64, f64) {
        let u = (self.theta_h as f64 + 0.5) / THETA_H_RES as f64;
        (
            u * u * FRAC_PI_2,
            (self.theta_d as f64 + 0.5) / THETA_D_RES as f64 * FRAC_PI_2,
            (self.phi_d as f64 + 0.5) / PHI_D_RES as f64 * PI,
        )
    }
}

/// The unit directions (wi, wo) with half-vector polar angle `theta_h` (azimuth 0) and difference
/// angles `theta_d`, `phi_d`: the inverse of the half/difference change of coordinates.
pub fn directions(theta_h: f64, theta_d: f64, phi_d: f64) -> (Vec3, Vec3) {
    let (sd, cd) = theta_d.sin_cos();
    let (sp, cp) = phi_d.sin_cos();
    let d = Vec3::new(sd * cp, sd * sp, cd);
    let (sh, ch) = theta_h.sin_cos();
    // Rotate d by +theta_h about y: the difference frame back to the local frame.
    let wi = Vec3::new(d.x * ch + d.z * sh, d.y, d.z * ch - d.x * sh);
    let h = Vec3::new(sh, 0.0, ch);
    let wo = 2.0 * wi.dot(h) * h - wi;
    (wi, wo)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centres_map_back_to_their_bins() {
        for i in (0..BINS).step_by(97) {
            let b = Bin::from_index(i);
            let (th, td, pd) = b.centre();
            let (wi, wo) = directions(th, td, pd);
            assert_eq!(bin_of(wi, wo), b);
            let (a, c, d) = half_diff(wi, wo);
            assert!((a - th).abs() < 1e-9 && (c - td).abs() < 1e-9 && (d - pd).abs() < 1e-9, "{b:?}");
        }
    }
}

//! Error metrics. Each is a weighted root-mean-square of a per-sample residual r, over the
//! samples k (weights w_k summing to 1) and the three channels:
//!
//!   E = sqrt( (1/3) sum_c sum_k w_k r_ck^2 ),   E_c = sqrt( sum_k w_k r_ck^2 ) per channel,
//!
//! with f the model, d the measured value, c = cos theta_i:
//!
//! - `ngan` (Ngan, Durand and Matusik 2005, "Experimental analysis of BRDF models", sec. 4):
//!   r = (d - f) c, the cosine-weighted L2 difference, with the solid-angle weights of
//!   tabulated data.
//! - `log` (Löw, Kronander, Ynnerman and Unger 2012, "BRDF models for accurate and efficient
//!   rendering of glossy surfaces", the E2 metric): r = ln(1 + d c) - ln(1 + f c).
//! - `relative`: r = (f - d) / (d + delta) with delta = 0.001 1/sr, so that near-black samples
//!   do not dominate.
//! - `cube-root` (Forés, Ferwerda and Gu 2012, "Toward a perceptually based metric for BRDF
//!   modeling"): r = cbrt(d c) - cbrt(f c).

use brdfkit::lanes::Dual;

/// An error metric.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    Ngan,
    Log,
    Relative,
    CubeRoot,
}

/// The `relative` metric's floor, in 1/sr.
pub const RELATIVE_DELTA: f64 = 1e-3;

impl Metric {
    pub const NAMES: &'static [&'static str] = &["ngan", "log", "relative", "cube-root"];

    pub fn from_name(s: &str) -> Option<Metric> {
        match s {
            "ngan" => Some(Metric::Ngan),
            "log" => Some(Metric::Log),
            "relative" => Some(Metric::Relative),
            "cube-root" => Some(Metric::CubeRoot),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Metric::Ngan => "ngan",
            Metric::Log => "log",
            Metric::Relative => "relative",
            Metric::CubeRoot => "cube-root",
        }
    }

    /// The residual of one sample, before its weight: model `f`, measured `d`, `c` = cos theta_i.
    #[inline]
    pub fn residual(self, f: f64, d: f64, c: f64) -> f64 {
        match self {
            Metric::Ngan => (d - f) * c,
            Metric::Log => (d * c).ln_1p() - (f * c).ln_1p(),
            Metric::Relative => (f - d) / (d + RELATIVE_DELTA),
            Metric::CubeRoot => (d * c).cbrt() - (f * c).cbrt(),
        }
    }

    /// `residual` of a model value with derivatives: the same value, and the derivatives of f
    /// times dr/df (analytic; for `cube-root`, whose dr/df is infinite at f = 0, taken at
    /// f c = 1e-9 or more).
    #[inline]
    pub fn residual_dual(self, f: Dual, d: f64, c: f64) -> Dual {
        let v = self.residual(f.v, d, c);
        let k = match self {
            Metric::Ngan => -c,
            Metric::Log => -c / (1.0 + f.v * c),
            Metric::Relative => 1.0 / (d + RELATIVE_DELTA),
            Metric::CubeRoot => -c / (3.0 * (f.v * c).max(1e-9).cbrt().powi(2)),
        };
        Dual { v, d: f.d.map(|x| x * k) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn residuals_are_zero_at_equality_and_signed() {
        for m in [Metric::Ngan, Metric::Log, Metric::Relative, Metric::CubeRoot] {
            assert_eq!(m.residual(0.3, 0.3, 0.7), 0.0);
            assert!(m.residual(0.2, 0.3, 0.7) * m.residual(0.4, 0.3, 0.7) < 0.0);
            assert_eq!(Metric::from_name(m.name()), Some(m));
        }
        assert!((Metric::Ngan.residual(1.0, 3.0, 0.5) - 1.0).abs() < 1e-15);
        assert!((Metric::Log.residual(0.0, 2.0, 0.5) - 2f64.ln()).abs() < 1e-15);
        assert!((Metric::CubeRoot.residual(0.0, 16.0, 0.5) - 2.0).abs() < 1e-12);
    }
}

//! What a polar plot shows of a lobe: f along a great circle through the normal (`LobeCut`,
//! `lobe_curve`), over the whole circle for materials that transmit, and the directions of the
//! delta lobes that f cannot show (`delta_lobes`).
//!
//! Angles are those of the polar plot: from the normal (+z) towards +x, where the light is. The
//! upper half runs from -90 degrees (the horizon at -x, the mirror side) to 90 degrees; the
//! lower half, where wo is below the surface, goes on from 90 degrees down through -z at 180
//! degrees to the horizon at -x at 270 degrees.

use brdfkit::{Bsdf, BxdfFlags, TransportMode, Vec2, Vec3};
use std::f64::consts::PI;

/// Whether the material transmits (its plots cover the lower half too).
pub fn transmits(bsdf: &Bsdf) -> bool {
    bsdf.flags().contains(BxdfFlags::TRANSMISSION)
}

/// Whether every lobe of the material is a delta: f is zero for every pair of directions.
pub fn delta_only(bsdf: &Bsdf) -> bool {
    let f = bsdf.flags();
    f.is_specular() && !f.has_non_specular()
}

/// The incident direction at `theta_i` from the normal, towards +x.
fn incident(theta_i: f64) -> Vec3 {
    Vec3::new(theta_i.sin(), 0.0, theta_i.cos())
}

/// A great circle through the normal along which f(wo, wi) is plotted, wi fixed at `theta_i`:
/// the plane of incidence, or across it (the circle through the mirror direction and the y axis
/// above the surface, and through the peak of the transmission lobe in the plane of incidence
/// and the y axis below it).
#[derive(Clone, Debug)]
pub struct LobeCut {
    wi: Vec3,
    across: bool,
    /// Whether the cut goes on below the surface (the material transmits).
    below: bool,
    mirror: Vec3,
    /// The direction below the surface at 180 degrees of an `across` cut.
    down: Vec3,
}

impl LobeCut {
    /// The cut for light from `theta_i` (radians) through `bsdf`: in the plane of incidence or,
    /// with `across`, across it.
    pub fn new(bsdf: &Bsdf, theta_i: f64, across: bool) -> LobeCut {
        let wi = incident(theta_i);
        let mirror = Vec3::new(-wi.x, 0.0, wi.z);
        let below = transmits(bsdf);
        let mut cut = LobeCut { wi, across: false, below, mirror, down: -wi };
        if across && below {
            cut.down = cut.transmission_peak(bsdf);
        }
        cut.across = across;
        cut
    }

    /// The direction below the surface, in the plane of incidence, where f is largest: the
    /// transmission delta of a smooth interface, the straight-through direction if f is zero.
    fn transmission_peak(&self, bsdf: &Bsdf) -> Vec3 {
        let n = 720;
        let mut best = (0.0, -self.wi);
        for k in 1..n {
            let wo = self.direction(PI / 2.0 + PI * k as f64 / n as f64);
            let v = bsdf.f(wo, self.wi, TransportMode::Radiance).luminance();
            if v > best.0 {
                best = (v, wo);
            }
        }
        if best.0 > 0.0 {
            return best.1;
        }
        let theta_i = self.wi.x.atan2(self.wi.z);
        delta_lobes(bsdf, theta_i).into_iter().find(|d| d.transmission).map(|d| d.wo).unwrap_or(-self.wi)
    }

    /// Whether the cut covers the lower half.
    pub fn below(&self) -> bool {
        self.below
    }

    /// The direction at plot angle `t`.
    pub fn direction(&self, t: f64) -> Vec3 {
        if !self.across {
            return Vec3::new(t.sin(), 0.0, t.cos());
        }
        if t <= PI / 2.0 {
            (self.mirror * t.cos() + Vec3::Y * t.sin()).normalize()
        } else {
            let s = PI - t;
            (self.down * s.cos() + Vec3::Y * s.sin()).normalize()
        }
    }

    /// The plot angle of the direction `d`, if it lies on the cut (on the half that the cut
    /// covers).
    pub fn angle_of(&self, d: Vec3) -> Option<f64> {
        let d = d.try_normalize()?;
        if d.z < 0.0 && !self.below {
            return None;
        }
        let on = |c: Vec3| c.cross(Vec3::Y).normalize().dot(d).abs() < 1e-6;
        if !self.across {
            if d.y.abs() >= 1e-6 {
                return None;
            }
            let t = d.x.atan2(d.z);
            return Some(if t < -PI / 2.0 - 1e-12 { t + 2.0 * PI } else { t });
        }
        if d.z >= 0.0 {
            on(self.mirror).then(|| d.y.atan2(d.dot(self.mirror)))
        } else {
            on(self.down).then(|| PI - d.y.atan2(d.dot(self.down)))
        }
    }

    /// (angle, luminance of f) at `n` + 1 angles over the upper half and, if the cut goes on
    /// below, a gap (a NaN value) and `n` + 1 angles over the lower half; with `cosine`, f
    /// times |cos theta_o|.
    pub fn curve(&self, bsdf: &Bsdf, cosine: bool, n: usize) -> Vec<(f64, f64)> {
        let n = n.max(1);
        let eps = 1e-6;
        let value = |t: f64| {
            let wo = self.direction(t);
            let f = bsdf.f(wo, self.wi, TransportMode::Radiance).luminance();
            (t, if cosine { f * wo.z.abs() } else { f })
        };
        let mut out: Vec<(f64, f64)> = (0..=n)
            .map(|k| value((-PI / 2.0 + PI * k as f64 / n as f64).clamp(-PI / 2.0 + eps, PI / 2.0 - eps)))
            .collect();
        if self.below {
            out.push((PI / 2.0, f64::NAN));
            out.extend(
                (0..=n).map(|k| value((PI / 2.0 + PI * k as f64 / n as f64).clamp(PI / 2.0 + eps, 1.5 * PI - eps))),
            );
        }
        out
    }
}

/// f(wo, wi) as luminance along a cut through the lobe, wi at `theta_i` towards +x: the plane
/// of incidence or, with `perpendicular`, across it at the mirror direction (`LobeCut`).
/// Returns (angle, value) pairs: `n` + 1 angles from -90 to 90 degrees and, for materials that
/// transmit, a gap (a NaN value) and `n` + 1 angles from 90 to 270 degrees below the surface.
/// With `cosine`, f times |cos theta_o|.
pub fn lobe_curve(bsdf: &Bsdf, theta_i: f64, perpendicular: bool, cosine: bool, n: usize) -> Vec<(f64, f64)> {
    LobeCut::new(bsdf, theta_i, perpendicular).curve(bsdf, cosine, n)
}

/// A delta lobe seen from the light: the direction light from `theta_i` leaves in, and the
/// share of its power that goes there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeltaLobe {
    pub wo: Vec3,
    /// The fraction of the incident power scattered into this direction (luminance).
    pub share: f64,
    /// Below the surface (refraction) rather than above (mirror reflection).
    pub transmission: bool,
}

/// The delta lobes of `bsdf` for light arriving from `theta_i` (radians, towards +x): every
/// specular direction that sampling from the light reaches, with the share of the incident
/// power that it carries (the importance-mode sample weight averaged over 1024 strata of the
/// lobe choice, so that mixtures and Fresnel splits are weighted as sampling weighs them).
/// Empty for materials without a specular lobe.
pub fn delta_lobes(bsdf: &Bsdf, theta_i: f64) -> Vec<DeltaLobe> {
    if !bsdf.flags().is_specular() {
        return Vec::new();
    }
    let wi = incident(theta_i);
    let n = 1024;
    let mut out: Vec<DeltaLobe> = Vec::new();
    for k in 0..n {
        let uc = (k as f64 + 0.5) / n as f64;
        let Some(s) = bsdf.sample_f(wi, uc, Vec2::new(0.5, 0.5), TransportMode::Importance) else { continue };
        if !s.is_specular() || !(s.pdf > 0.0) {
            continue;
        }
        let w = s.weight().luminance() / n as f64;
        match out.iter_mut().find(|d| (d.wo - s.wi).length() < 1e-9) {
            Some(d) => d.share += w,
            None => out.push(DeltaLobe { wo: s.wi, share: w, transmission: s.wi.z < 0.0 }),
        }
    }
    out.retain(|d| d.share > 1e-4);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use brdfkit::material::MaterialDesc;

    fn bsdf(json: &str) -> Bsdf {
        MaterialDesc::from_json_str(json).unwrap().build().unwrap()
    }

    fn peak(points: &[(f64, f64)]) -> (f64, f64) {
        points.iter().copied().filter(|p| p.1.is_finite()).fold((0.0, 0.0), |a, p| if p.1 > a.1 { p } else { a })
    }

    #[test]
    fn lambertian_lobe_is_a_half_circle() {
        let b = bsdf(r#"{"type":"lambertian","reflectance":0.5}"#);
        let c = lobe_curve(&b, 0.5, false, false, 36);
        assert_eq!(c.len(), 37, "reflection only: the upper half alone");
        for (_, v) in c {
            assert!((v - 0.5 / PI).abs() < 1e-12);
        }
    }

    #[test]
    fn glossy_lobe_peaks_at_the_mirror_direction() {
        let b = bsdf(r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"none"}}"#);
        let c = lobe_curve(&b, 40f64.to_radians(), false, false, 180);
        let (t, _) = peak(&c);
        assert!((t.to_degrees() + 40.0).abs() <= 1.5, "peak at {}", t.to_degrees());
        let p = lobe_curve(&b, 40f64.to_radians(), true, false, 180);
        let (tp, _) = peak(&p);
        assert!(tp.abs() <= 1.5f64.to_radians());
    }

    #[test]
    fn rough_glass_lobe_goes_on_below_to_the_refracted_direction() {
        let b = bsdf(r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.1}}"#);
        let theta_i = 45f64.to_radians();
        let c = lobe_curve(&b, theta_i, false, false, 360);
        assert_eq!(c.len(), 2 * 361 + 1);
        assert!(c[361].1.is_nan(), "a gap between the halves");
        let (upper, lower) = (&c[..361], &c[362..]);
        assert!(upper.iter().all(|p| p.0.abs() <= PI / 2.0) && lower.iter().all(|p| p.0 > PI / 2.0));
        // Snell: sin(theta_t) = sin(45°) / 1.5, on the side away from the light: at 180° + theta_t.
        let theta_t = (theta_i.sin() / 1.5).asin();
        let (t, v) = peak(lower);
        assert!(v > 0.0);
        assert!((t - (PI + theta_t)).abs() < 3f64.to_radians(), "transmission peak at {}°", t.to_degrees());
        // Across: the lower half is centred on that peak.
        let across = lobe_curve(&b, theta_i, true, false, 360);
        let (ta, _) = peak(&across[362..]);
        assert!((ta - PI).abs() < 1f64.to_radians(), "{}", ta.to_degrees());
    }

    #[test]
    fn cuts_give_back_the_angles_of_their_directions() {
        let b = bsdf(r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.3}}"#);
        for across in [false, true] {
            let cut = LobeCut::new(&b, 0.6, across);
            for t in [-1.2, -0.3, 0.0, 0.9, 1.7, 3.0, 3.6, 4.5] {
                let back = cut.angle_of(cut.direction(t)).unwrap();
                assert!((back - t).abs() < 1e-9, "across {across}: {t} -> {back}");
            }
        }
        let cut = LobeCut::new(&b, 0.6, false);
        assert_eq!(cut.angle_of(Vec3::new(0.0, 1.0, 1.0)), None, "off the plane");
        let opaque = LobeCut::new(&bsdf(r#"{"type":"lambertian","reflectance":0.5}"#), 0.6, false);
        assert_eq!(opaque.angle_of(Vec3::new(0.3, 0.0, -1.0)), None, "no lower half");
    }

    #[test]
    fn delta_lobes_of_mirror_glass_and_mixtures() {
        let theta_i = 45f64.to_radians();
        assert!(delta_lobes(&bsdf(r#"{"type":"lambertian","reflectance":0.5}"#), theta_i).is_empty());
        let mirror = bsdf(r#"{"type":"specular-reflection","fresnel":{"type":"none"}}"#);
        assert!(delta_only(&mirror) && !transmits(&mirror));
        let d = delta_lobes(&mirror, theta_i);
        assert_eq!(d.len(), 1);
        assert!((d[0].wo - Vec3::new(-theta_i.sin(), 0.0, theta_i.cos())).length() < 1e-9);
        assert!((d[0].share - 1.0).abs() < 1e-9 && !d[0].transmission);
        // Smooth glass: F to the mirror direction, 1 - F refracted; together all of the power.
        let glass = bsdf(r#"{"type":"dielectric","eta":1.5}"#);
        assert!(delta_only(&glass) && transmits(&glass));
        let d = delta_lobes(&glass, theta_i);
        assert_eq!(d.len(), 2, "{d:?}");
        let (r, t) = if d[0].transmission { (d[1], d[0]) } else { (d[0], d[1]) };
        let f = brdfkit::fresnel::fr_dielectric(theta_i.cos(), 1.5);
        assert!((r.share - f).abs() < 2e-3 && (t.share - (1.0 - f)).abs() < 2e-3, "{r:?} {t:?}");
        let cut = LobeCut::new(&glass, theta_i, false);
        let theta_t = (theta_i.sin() / 1.5).asin();
        assert!((cut.angle_of(t.wo).unwrap() - (PI + theta_t)).abs() < 1e-9);
        assert!((cut.angle_of(r.wo).unwrap() + theta_i).abs() < 1e-9);
        // Across the plane of incidence the deltas are at 0 and 180 degrees.
        let across = LobeCut::new(&glass, theta_i, true);
        assert!(across.angle_of(r.wo).unwrap().abs() < 1e-9);
        assert!((across.angle_of(t.wo).unwrap() - PI).abs() < 1e-9);
        // A diffuse base under a 10% mirror: not delta-only, one delta of a tenth of the power.
        let varnish = bsdf(
            r#"{"type":"mix","components":[{"weight":0.9,"bsdf":{"type":"lambertian","reflectance":0.5}},{"weight":0.1,"bsdf":{"type":"specular-reflection","fresnel":{"type":"none"}}}]}"#,
        );
        assert!(!delta_only(&varnish));
        let d = delta_lobes(&varnish, theta_i);
        assert_eq!(d.len(), 1);
        assert!((d[0].share - 0.1).abs() < 2e-3, "{d:?}");
    }
}

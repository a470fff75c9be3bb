//! Closed forms per model: values and reflectances that follow from the formulas on paper.

use brdfkit::bxdf::{BxDF, Lambertian, OrenNayar};
use brdfkit::fresnel::{fr_dielectric, r0_from_eta};
use brdfkit::geometry::spherical_direction;
use brdfkit::material::MaterialDesc;
use brdfkit::math::{FRAC_1_PI, PI};
use brdfkit::sampling::{Sampler, sample_uniform_hemisphere};
use brdfkit::validation::albedo_estimate;
use brdfkit::{Bsdf, Rgb, TransportMode, Vec2, Vec3};

const R: TransportMode = TransportMode::Radiance;

fn bsdf(json: &str) -> Bsdf {
    MaterialDesc::from_json_str(json).unwrap().build().unwrap()
}

fn random_pairs(n: usize, seed: u64) -> Vec<(Vec3, Vec3)> {
    let mut s = Sampler::new(seed, 0);
    (0..n).map(|_| (sample_uniform_hemisphere(s.next_2d()), sample_uniform_hemisphere(s.next_2d()))).collect()
}

fn close(a: Rgb, b: Rgb, tol: f64) -> bool {
    (0..3).all(|c| (a[c] - b[c]).abs() <= tol * a[c].abs().max(b[c].abs()).max(1e-300))
}

/// ∫ g(w) over the upper hemisphere by the midpoint rule in (cos theta, phi).
fn hemisphere_integral(g: impl Fn(Vec3) -> f64, nt: usize, np: usize) -> f64 {
    let mut sum = 0.0;
    for i in 0..nt {
        let ct = (i as f64 + 0.5) / nt as f64;
        let st = (1.0 - ct * ct).sqrt();
        for j in 0..np {
            let phi = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
            sum += g(Vec3::new(st * phi.cos(), st * phi.sin(), ct));
        }
    }
    sum * 2.0 * PI / (nt * np) as f64
}

#[test]
fn lambertian_is_r_over_pi() {
    let b = bsdf(r#"{"type":"lambertian","reflectance":[0.2,0.5,0.8]}"#);
    for (wo, wi) in random_pairs(200, 1) {
        assert!(close(b.f(wo, wi, R), Rgb::new(0.2, 0.5, 0.8) * FRAC_1_PI, 1e-15));
    }
    assert_eq!(b.f(Vec3::Z, -Vec3::Z, R), Rgb::ZERO, "no transmission");
    assert_eq!(b.rho_hh(R), Rgb::new(0.2, 0.5, 0.8));
    let (m, e) = albedo_estimate(&b, spherical_direction(0.7, 0.0), R, 100_000, 3);
    assert!(close(m, Rgb::new(0.2, 0.5, 0.8), 1e-9) && e.max_component() < 1e-7, "cosine sampling is exact: {m} {e}");
}

#[test]
fn oren_nayar_with_sigma_zero_is_lambertian() {
    let on = OrenNayar::new(Rgb::splat(0.7), 0.0);
    let l = Lambertian::new(Rgb::splat(0.7));
    for (wo, wi) in random_pairs(500, 2) {
        assert!(close(on.f(wo, wi, R), l.f(wo, wi, R), 1e-15));
    }
}

#[test]
fn oren_nayar_matches_the_paper_formula() {
    // Written out directly from Oren & Nayar 1994 with explicit angles.
    let sigma: f64 = 25.0;
    let s2 = sigma.to_radians().powi(2);
    let (a, b) = (1.0 - 0.5 * s2 / (s2 + 0.33), 0.45 * s2 / (s2 + 0.09));
    let on = OrenNayar::new(Rgb::splat(1.0), sigma);
    let angles: [(f64, f64, f64, f64); 4] =
        [(0.3, 0.1, 1.1, 0.5), (1.2, 2.0, 0.4, 2.3), (0.9, 0.0, 0.9, 3.0), (0.5, 1.0, 1.4, 1.0)];
    for (ti, pi, to, po) in angles {
        let (alpha, beta): (f64, f64) = (f64::max(ti, to), f64::min(ti, to));
        let expect = FRAC_1_PI * (a + b * f64::max(0.0, (pi - po).cos()) * alpha.sin() * beta.tan());
        let got = on.f(spherical_direction(to, po), spherical_direction(ti, pi), R)[0];
        assert!((got - expect).abs() < 1e-12 * expect, "{got} vs {expect}");
    }
}

#[test]
fn normalized_phong_integrates_to_ks_at_normal_incidence() {
    // ∫ (n+2)/(2 pi) cos^n(alpha) cos(theta_i) dwi = 1 when wo = n (alpha = theta_i).
    for n in [1.0, 10.0, 100.0] {
        let b = bsdf(&format!(r#"{{"type":"phong","specular":1,"exponent":{n},"normalized":true}}"#));
        let v = hemisphere_integral(|wi| b.f(Vec3::Z, wi, R)[0] * wi.z, 4000, 8);
        assert!((v - 1.0).abs() < 2e-3, "n {n}: {v}");
    }
}

#[test]
fn unnormalized_phong_lobe_integral() {
    // ∫ cos^n cos dw = 2 pi / (n + 2) at normal incidence.
    let b = bsdf(r#"{"type":"phong","specular":1,"exponent":8}"#);
    let v = hemisphere_integral(|wi| b.f(Vec3::Z, wi, R)[0] * wi.z, 4000, 8);
    assert!((v - 2.0 * PI / 10.0).abs() < 2e-3, "{v}");
}

#[test]
fn phong_is_a_lafortune_lobe() {
    // Phong's (r.v)^n with r = mirror(wi) is Lafortune's lobe with cx = cy = -1, cz = 1.
    let p = bsdf(r#"{"type":"phong","diffuse":0.3,"specular":0.6,"exponent":17}"#);
    let l = bsdf(r#"{"type":"lafortune","diffuse":0.3,"lobes":[{"cx":-0.6,"cy":-0.6,"cz":0.6,"exponent":17}]}"#);
    // (0.6^(1/17) scaling would be needed for an exact ks; compare the shapes with ks = c^n.)
    let c: f64 = 0.6f64.powf(1.0 / 17.0);
    let l2 = bsdf(&format!(
        r#"{{"type":"lafortune","diffuse":0.3,"lobes":[{{"cx":-{c},"cy":-{c},"cz":{c},"exponent":17}}]}}"#
    ));
    for (wo, wi) in random_pairs(500, 4) {
        assert!(close(p.f(wo, wi, R), l2.f(wo, wi, R), 1e-12), "{} vs {}", p.f(wo, wi, R), l2.f(wo, wi, R));
    }
    assert!(l.f(Vec3::Z, Vec3::Z, R)[0] < p.f(Vec3::Z, Vec3::Z, R)[0]);
}

#[test]
fn blinn_distribution_integrates_to_one() {
    // ∫ D(wh) cos(theta_h) dwh = 1 for (e + 2)/(2 pi) cos^e.
    for e in [0.0, 5.0, 50.0, 500.0] {
        let d = brdfkit::microfacet::MicrofacetDistribution::Blinn { exponent: e };
        let v = hemisphere_integral(|w| d.d_f64(w) * w.z, 20000, 4);
        assert!((v - 1.0).abs() < 1e-3, "e {e}: {v}");
    }
}

#[test]
fn fresnel_at_normal_incidence() {
    for eta in [1.33, 1.5, 2.42] {
        assert!((fr_dielectric(1.0, eta) - ((eta - 1.0) / (eta + 1.0)).powi(2)).abs() < 1e-15);
        assert_eq!(r0_from_eta(eta), ((eta - 1.0) / (eta + 1.0)).powi(2));
    }
}

#[test]
fn smooth_dielectric_weights() {
    let b = bsdf(r#"{"type":"dielectric","eta":1.5}"#);
    let wo = spherical_direction(0.6, 0.2);
    let f = fr_dielectric(wo.z, 1.5);
    // Reflection: weight 1, probability F. Transmission (radiance): weight 1/eta^2, probability 1 - F.
    let r = b.sample_f(wo, 0.0, Vec2::splat(0.5), R).unwrap();
    assert!((r.pdf - f).abs() < 1e-15 && (r.weight()[0] - 1.0).abs() < 1e-12);
    assert!((r.wi - Vec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-15);
    let t = b.sample_f(wo, 0.999, Vec2::splat(0.5), R).unwrap();
    assert!((t.pdf - (1.0 - f)).abs() < 1e-15);
    assert!((t.weight()[0] - 1.0 / 2.25).abs() < 1e-12, "{}", t.weight());
    // Snell's law.
    let st = (1.0 - t.wi.z * t.wi.z).sqrt();
    assert!((wo.x.hypot(wo.y) - 1.5 * st).abs() < 1e-12);
    let ti = b.sample_f(wo, 0.999, Vec2::splat(0.5), TransportMode::Importance).unwrap();
    assert!((ti.weight()[0] - 1.0).abs() < 1e-12);
    // From inside beyond the critical angle: total internal reflection, always reflected.
    let inside = spherical_direction(PI - 0.9, 0.0);
    for uc in [0.0, 0.5, 0.999] {
        let s = b.sample_f(inside, uc, Vec2::splat(0.5), R).unwrap();
        assert!(s.wi.z < 0.0 && (s.pdf - 1.0).abs() < 1e-15);
    }
    assert!((b.rho_hd(wo, TransportMode::Importance)[0] - 1.0).abs() < 1e-15);
}

#[test]
fn specular_reflection_weight_is_fresnel() {
    let b =
        bsdf(r#"{"type":"specular-reflection","reflectance":0.9,"fresnel":{"type":"conductor","eta":0.2,"k":3.0}}"#);
    for t in [0.0, 0.5, 1.2, 1.55] {
        let wo = spherical_direction(t, 1.0);
        let s = b.sample_f(wo, 0.3, Vec2::splat(0.2), R).unwrap();
        let expect = 0.9 * brdfkit::fresnel::fr_complex(wo.z, 0.2, 3.0);
        assert!((s.weight()[0] - expect).abs() < 1e-12);
        assert!((b.rho_hd(wo, R)[0] - expect).abs() < 1e-12);
    }
}

#[test]
fn mix_is_linear() {
    let a = bsdf(r#"{"type":"lambertian","reflectance":0.5}"#);
    let c = bsdf(r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"none"}}"#);
    let m = bsdf(
        r#"{"type":"mix","components":[{"weight":[0.2,0.3,0.4],"bsdf":{"type":"lambertian","reflectance":0.5}},
        {"weight":0.6,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"none"}}}]}"#,
    );
    for (wo, wi) in random_pairs(300, 5) {
        let expect = a.f(wo, wi, R) * Rgb::new(0.2, 0.3, 0.4) + c.f(wo, wi, R) * 0.6;
        assert!(close(m.f(wo, wi, R), expect, 1e-13));
        // The mixture pdf is the selection-weighted sum.
        let (p1, p2) = (0.3 / (0.3 + 0.6), 0.6 / (0.3 + 0.6));
        let pe = p1 * a.pdf(wo, wi) + p2 * c.pdf(wo, wi);
        assert!((m.pdf(wo, wi) - pe).abs() < 1e-12 * pe.max(1e-300));
    }
}

#[test]
fn microfacet_with_white_fresnel_loses_only_masked_energy() {
    // With F = 1 and visible-normal sampling the sample weight is G1(wi) exactly (Heitz 2014),
    // so the albedo is below 1 and approaches 1 as the surface gets smooth.
    let smooth = bsdf(r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.01},"fresnel":{"type":"none"}}"#);
    let rough = bsdf(r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.8},"fresnel":{"type":"none"}}"#);
    let wo = spherical_direction(0.5, 0.0);
    let (s, _) = albedo_estimate(&smooth, wo, R, 50_000, 1);
    let (r, _) = albedo_estimate(&rough, wo, R, 50_000, 1);
    assert!(s[0] > 0.999 && s[0] <= 1.0 + 1e-9, "{s}");
    // The rough one loses much more; its sampled albedo equals a quadrature of f cos.
    let q = hemisphere_integral(|wi| rough.f(wo, wi, R)[0] * wi.z, 3000, 600);
    assert!(r[0] < 0.6 && (r[0] - q).abs() < 0.01, "sampled {r}, quadrature {q}");
}

#[test]
fn ward_specular_pdf_integrates_to_one() {
    // Walter 2005: the half-vector density integrates to 1; check through pdf(wo, .) of a
    // specular-only Ward at normal incidence (all sampled directions stay above the horizon for
    // small alpha).
    let b = bsdf(r#"{"type":"ward","specular":0.5,"alpha_x":0.1,"alpha_y":0.2}"#);
    let v = hemisphere_integral(|wi| b.pdf(Vec3::Z, wi), 4000, 256);
    assert!((v - 1.0).abs() < 2e-3, "{v}");
}

#[test]
fn torrance_sparrow_vgroove_matches_formula() {
    // f = D G F / (4 cos_o cos_i) with Blinn's D and the V-groove G, F = 1, written out here.
    let e = 30.0;
    let b = bsdf(&format!(
        r#"{{"type":"microfacet","distribution":{{"type":"blinn","exponent":{e}}},"fresnel":{{"type":"none"}}}}"#
    ));
    for (wo, wi) in random_pairs(300, 6) {
        let h = (wo + wi).normalize();
        let d = (e + 2.0) / (2.0 * PI) * h.z.powf(e);
        let g = (1.0f64).min(2.0 * h.z * wo.z / wo.dot(h)).min(2.0 * h.z * wi.z / wo.dot(h));
        let expect = d * g / (4.0 * wo.z * wi.z);
        assert!((b.f(wo, wi, R)[0] - expect).abs() < 1e-12 * expect.max(1e-300));
    }
}

#[test]
fn rough_dielectric_tends_to_smooth_fresnel() {
    // As alpha -> 0 the reflected energy approaches F(cos theta_o).
    let b = bsdf(r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.001}}"#);
    let wo = spherical_direction(1.0, 0.0);
    let mut s = Sampler::new(9, 0);
    let (mut refl, n) = (0.0, 200_000);
    for _ in 0..n {
        if let Some(x) = b.sample_f(wo, s.next_1d(), s.next_2d(), TransportMode::Importance)
            && x.wi.z > 0.0
        {
            refl += x.weight()[0];
        }
    }
    let refl = refl / n as f64;
    let f = fr_dielectric(wo.z, 1.5);
    assert!((refl - f).abs() < 3e-3, "{refl} vs {f}");
}

//! Importance sampling of MERL tables: the validation suite (chi-square of the sampled
//! directions against the pdf, consistency, energy, reciprocity) on tables of a diffuse, a glossy
//! and a near-specular material, and the variance reduction against cosine sampling.

use brdfkit::bsdf::Bsdf;
use brdfkit::bxdf::{Bxdf, TransportMode};
use brdfkit::geometry::spherical_direction;
use brdfkit::material::MaterialDesc;
use brdfkit::measured::Measured;
use brdfkit::measured::merl::TableBxdf;
use brdfkit::measured::tabulate::tabulate_fn;
use brdfkit::sampling::{Sampler, sample_cosine_hemisphere};
use brdfkit::validation::{CheckOptions, Status, check_bsdf};
use std::sync::Arc;

const DIFFUSE: &str = r#"{"type":"lambertian","reflectance":[0.7,0.5,0.3]}"#;
const GLOSSY: &str = r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":[0.2,0.3,0.5]}},{"weight":1,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.15},"fresnel":{"type":"dielectric","eta":1.5}}}]}"#;
const NEAR_SPECULAR: &str = r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.02},"fresnel":{"type":"conductor","material":"Ag"}}"#;

fn table_bsdf(json: &str) -> (Bsdf, Bsdf) {
    let analytic = MaterialDesc::from_json_str(json).unwrap().build().unwrap();
    let (table, _) = tabulate_fn(&|wo, wi| analytic.f(wo, wi, TransportMode::Radiance));
    let measured = Bsdf::single(Bxdf::Measured(Measured::Table(TableBxdf::new(Arc::new(table), false))));
    (analytic, measured)
}

#[test]
fn tables_pass_the_validation_suite() {
    let mut opts = CheckOptions { chi2_samples: 1_000_000, energy_samples: 50_000, pairs: 1000, ..Default::default() };
    opts.sidak_tests = 9;
    let mut failures = Vec::new();
    for (name, json) in [("diffuse", DIFFUSE), ("glossy", GLOSSY), ("near-specular", NEAR_SPECULAR)] {
        let (_, bsdf) = table_bsdf(json);
        let report = check_bsdf(&bsdf, &opts);
        for r in &report.results {
            eprintln!("{name}: {} {}: {}", r.name, r.status.label(), r.detail);
            if r.status == Status::Fail {
                failures.push(format!("{name}: {}: {}", r.name, r.detail));
            }
        }
        assert_eq!(report.get("chi2").unwrap().status, Status::Pass, "{name}");
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Per-sample variance of the estimator of rho(wo) (channel mean), from `n` samples.
fn variance(n: usize, mut weight: impl FnMut(&mut Sampler) -> f64) -> (f64, f64) {
    let mut s = Sampler::new(99, 4);
    let (mut sum, mut sum2) = (0.0, 0.0);
    for _ in 0..n {
        let w = weight(&mut s);
        sum += w;
        sum2 += w * w;
    }
    let mean = sum / n as f64;
    (mean, sum2 / n as f64 - mean * mean)
}

#[test]
fn half_vector_sampling_beats_cosine_sampling_on_a_near_specular_table() {
    let (analytic, bsdf) = table_bsdf(NEAR_SPECULAR);
    let n = 400_000;
    let mut ratios = Vec::new();
    for theta_o in [10.0f64, 30.0, 50.0, 70.0] {
        let wo = spherical_direction(theta_o.to_radians(), 0.4);
        let (m_is, v_is) = variance(n, |s| {
            bsdf.sample_f(wo, s.next_1d(), s.next_2d(), TransportMode::Radiance)
                .map(|x| x.weight().average())
                .unwrap_or(0.0)
        });
        let (m_cos, v_cos) = variance(n, |s| {
            let wi = sample_cosine_hemisphere(s.next_2d());
            bsdf.f(wo, wi, TransportMode::Radiance).average() * std::f64::consts::PI
        });
        // Both estimate the same albedo, close to the analytic model's.
        let reference = analytic.rho_hd(wo, TransportMode::Radiance).average();
        let se = (v_is / n as f64).sqrt();
        assert!((m_is - m_cos).abs() < 5.0 * (se + (v_cos / n as f64).sqrt()), "theta_o {theta_o}: {m_is} vs {m_cos}");
        assert!((m_is - reference).abs() < 0.03, "theta_o {theta_o}: table albedo {m_is}, analytic {reference}");
        let ratio = v_cos / v_is;
        eprintln!(
            "near-specular table, theta_o {theta_o:>4}: rho {m_is:.4}, variance per sample: half-vector {v_is:.3e}, cosine {v_cos:.3e}, reduction {ratio:.1}x"
        );
        ratios.push(ratio);
    }
    assert!(ratios.iter().all(|&r| r >= 10.0), "variance reductions {ratios:?}");
}

//! The validation suite over a spread of parameter configurations of every model, and proof
//! that each check catches the defect it is for.

use brdfkit::bxdf::{BsdfSample, BxdfFlags, Reciprocity};
use brdfkit::lanes::Level;
use brdfkit::material::MaterialDesc;
use brdfkit::validation::{AtLevel, CheckOptions, Scatter, Status, check_bsdf};
use brdfkit::{Bsdf, Rgb, TransportMode, Vec2, Vec3};
use rayon::prelude::*;

/// Configurations spread over every model and parameter regime.
fn configurations() -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for r in ["0", "0.3", "[0.9,0.5,0.1]", "1"] {
        v.push(format!(r#"{{"type":"lambertian","reflectance":{r}}}"#));
    }
    for s in [0, 10, 30, 60, 90] {
        v.push(format!(r#"{{"type":"oren-nayar","reflectance":0.8,"sigma":{s}}}"#));
    }
    for (kind, ns) in [("phong", [0.0, 5.0, 50.0, 500.0]), ("blinn-phong", [1.0, 20.0, 200.0, 2000.0])] {
        for n in ns {
            v.push(format!(
                r#"{{"type":"{kind}","diffuse":[0.4,0.3,0.2],"specular":0.5,"exponent":{n},"normalized":true}}"#
            ));
        }
        v.push(format!(r#"{{"type":"{kind}","diffuse":0.5,"specular":0.05,"exponent":10,"ambient":0.1}}"#));
        v.push(format!(r#"{{"type":"{kind}","specular":[0.02,0.03,0.04],"exponent":100}}"#));
    }
    let fresnels = [
        r#"{"type":"none"}"#,
        r#"{"type":"conductor","material":"Au"}"#,
        r#"{"type":"conductor","eta":[0.2,0.9,1.1],"k":[3.9,2.4,2.1]}"#,
        r#"{"type":"dielectric","eta":1.5}"#,
        r#"{"type":"schlick","r0":[0.9,0.6,0.3]}"#,
        r#"{"type":"conductor","material":"seed:steel"}"#,
        r#"{"type":"conductor","reflectance":[0.9,0.5,0.2]}"#,
    ];
    for f in &fresnels[..5] {
        v.push(format!(r#"{{"type":"specular-reflection","fresnel":{f}}}"#));
    }
    for eta in ["1.33", "1.5", "2.42", "0.8"] {
        v.push(format!(r#"{{"type":"specular-transmission","transmittance":0.9,"eta":{eta}}}"#));
    }
    for eta in ["1.0", "1.2", "1.5", "2.42", "0.7", "\"water\""] {
        v.push(format!(r#"{{"type":"dielectric","eta":{eta}}}"#));
    }
    let distributions = [
        r#"{"type":"blinn","exponent":2}"#,
        r#"{"type":"blinn","exponent":20}"#,
        r#"{"type":"blinn","exponent":200}"#,
        r#"{"type":"blinn","exponent":2000}"#,
        r#"{"type":"ashikhmin-shirley","exponent_x":5,"exponent_y":50}"#,
        r#"{"type":"ashikhmin-shirley","exponent_x":100,"exponent_y":10}"#,
        r#"{"type":"ashikhmin-shirley","exponent_x":300,"exponent_y":300}"#,
        r#"{"type":"beckmann","alpha":0.05}"#,
        r#"{"type":"beckmann","alpha":0.2}"#,
        r#"{"type":"beckmann","alpha":0.5}"#,
        r#"{"type":"beckmann","alpha":1.0}"#,
        r#"{"type":"beckmann","alpha_x":0.1,"alpha_y":0.5}"#,
        r#"{"type":"ggx","alpha":0.03}"#,
        r#"{"type":"ggx","alpha":0.1}"#,
        r#"{"type":"ggx","alpha":0.3}"#,
        r#"{"type":"ggx","alpha":0.7}"#,
        r#"{"type":"ggx","alpha":1.5}"#,
        r#"{"type":"ggx","alpha_x":0.05,"alpha_y":0.5}"#,
        r#"{"type":"ggx","alpha_x":0.6,"alpha_y":0.2}"#,
    ];
    for (i, d) in distributions.iter().enumerate() {
        let f = fresnels[i % fresnels.len()];
        v.push(format!(r#"{{"type":"microfacet","reflectance":0.95,"distribution":{d},"fresnel":{f}}}"#));
        if d.contains("beckmann") || d.contains("ggx") {
            let f2 = fresnels[(i + 3) % fresnels.len()];
            v.push(format!(
                r#"{{"type":"microfacet","distribution":{d},"fresnel":{f2},"masking":"smith-correlated"}}"#
            ));
            v.push(format!(r#"{{"type":"microfacet","distribution":{d},"fresnel":{f},"masking":"v-groove"}}"#));
        }
    }
    for d in [
        r#"{"type":"ggx","alpha":0.05}"#,
        r#"{"type":"ggx","alpha":0.2}"#,
        r#"{"type":"ggx","alpha":0.5}"#,
        r#"{"type":"ggx","alpha_x":0.1,"alpha_y":0.4}"#,
        r#"{"type":"beckmann","alpha":0.1}"#,
        r#"{"type":"beckmann","alpha":0.4}"#,
    ] {
        for eta in ["1.5", "1.33", "0.7"] {
            v.push(format!(r#"{{"type":"rough-dielectric","eta":{eta},"distribution":{d}}}"#));
        }
    }
    v.push(r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.3},"masking":"smith-correlated"}"#.into());
    v.push(r#"{"type":"rough-dielectric","eta":1.0,"distribution":{"type":"ggx","alpha":0.3}}"#.into());
    for d in [distributions[1], distributions[4], distributions[8], distributions[13], distributions[18]] {
        v.push(format!(r#"{{"type":"fresnel-blend","diffuse":[0.5,0.3,0.2],"specular":0.05,"distribution":{d}}}"#));
    }
    v.push(
        r#"{"type":"fresnel-blend","diffuse":0.8,"specular":[0.9,0.6,0.3],"distribution":{"type":"ggx","alpha":0.3}}"#
            .into(),
    );
    for l in [
        r#"{"diffuse":0.2,"lobes":[{"cx":-1.0,"cy":-1.0,"cz":0.95,"exponent":20}]}"#,
        r#"{"diffuse":0.1,"lobes":[{"cx":-1.0,"cy":-1.0,"cz":0.95,"exponent":20},{"cx":0.6,"cy":0.6,"cz":0.6,"exponent":5}]}"#,
        r#"{"diffuse":0.3,"lobes":[{"cx":-0.9,"cy":-0.9,"cz":0.5,"exponent":[10,12,14]}]}"#,
        r#"{"lobes":[{"cx":[-1.0,-1.01,-1.02],"cy":-0.8,"cz":1.0,"exponent":60}]}"#,
        r#"{"diffuse":0.5,"lobes":[]}"#,
    ] {
        v.push(format!(r#"{{"type":"lafortune",{}"#, &l[1..]));
    }
    for (ax, ay) in [(0.05, 0.05), (0.15, 0.15), (0.3, 0.3), (0.05, 0.2), (0.3, 0.1)] {
        v.push(format!(r#"{{"type":"ward","diffuse":0.3,"specular":0.15,"alpha_x":{ax},"alpha_y":{ay}}}"#));
    }
    // Measured data: the Cornell irregular samples (MERL tables are validated in measured_*.rs).
    let cornell = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/brdfs/cornell");
    assert!(std::path::Path::new(cornell).is_dir(), "measured data missing: expected {cornell}");
    for f in ["acryl_blue", "garnet_red"] {
        v.push(format!(r#"{{"type":"measured","file":"{cornell}/{f}.brdf"}}"#));
    }
    v.push(
        r#"{"type":"mix","components":[{"weight":0.5,"bsdf":{"type":"lambertian","reflectance":0.8}},{"weight":0.5,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Cu"}}}]}"#
            .into(),
    );
    v.push(
        r#"{"type":"mix","components":[{"weight":[0.8,0.6,0.4],"bsdf":{"type":"oren-nayar","reflectance":1,"sigma":30}},{"weight":0.2,"bsdf":{"type":"specular-reflection","fresnel":{"type":"schlick","r0":0.04}}}]}"#
            .into(),
    );
    v.push(
        r#"{"type":"mix","components":[{"weight":0.3,"bsdf":{"type":"dielectric","eta":1.5}},{"weight":0.7,"bsdf":{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.3}}}]}"#
            .into(),
    );
    v.push(
        r#"{"type":"mix","components":[{"weight":0.5,"bsdf":{"type":"mix","components":[{"weight":0.5,"bsdf":{"type":"ward","specular":0.3,"alpha":0.2}},{"weight":0.5,"bsdf":{"type":"lafortune","diffuse":0.6,"lobes":[]}}]}},{"weight":0.5,"bsdf":{"type":"fresnel-blend","diffuse":0.5,"specular":0.04,"distribution":{"type":"beckmann","alpha":0.2}}}]}"#
            .into(),
    );
    v
}

#[test]
fn every_configuration_passes_the_suite() {
    let configs = configurations();
    assert!(configs.len() >= 100, "only {} configurations", configs.len());
    let built: Vec<(String, Bsdf)> = configs
        .iter()
        .map(|c| {
            (c.clone(), MaterialDesc::from_json_str(c).and_then(|d| d.build()).unwrap_or_else(|e| panic!("{c}: {e}")))
        })
        .collect();
    // Every model of the schema is covered.
    for m in brdfkit::catalog::MODELS {
        assert!(
            configs.iter().any(|c| c.contains(&format!(r#""type":"{}""#, m.name))),
            "no configuration of {}",
            m.name
        );
    }
    let mut opts =
        CheckOptions { chi2_samples: 300_000, energy_samples: 20_000, pairs: 400, ..CheckOptions::default() };
    opts.sidak_tests = built.iter().map(|(_, b)| opts.chi2_tests_for(b)).sum();
    let failures: Vec<String> = built
        .par_iter()
        .flat_map(|(c, b)| {
            let r = check_bsdf(b, &opts);
            r.results
                .into_iter()
                .filter(|x| x.status == Status::Fail)
                .map(|x| format!("{c}\n    {}: {}", x.name, x.detail))
                .collect::<Vec<_>>()
        })
        .collect();
    eprintln!("{} configurations, {} chi-square tests", built.len(), opts.sidak_tests);
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

/// The same suite through the lane implementation at every SIMD level this CPU has: the code the
/// batch path and the renderer run proves the same identities (to f32 rounding) as the f64 model.
#[test]
fn every_configuration_passes_the_suite_at_every_simd_level() {
    let configs = configurations();
    let built: Vec<(String, Bsdf)> =
        configs.iter().map(|c| (c.clone(), MaterialDesc::from_json_str(c).and_then(|d| d.build()).unwrap())).collect();
    let levels = Level::available_levels();
    let missing: Vec<&str> = [Level::Avx512, Level::Avx2, Level::Sse2, Level::Neon]
        .into_iter()
        .filter(|l| !levels.contains(l))
        .map(|l| l.name())
        .collect();
    eprintln!(
        "SIMD levels checked: {}; not on this CPU, NOT checked: {}",
        levels.iter().map(|l| l.name()).collect::<Vec<_>>().join(", "),
        if missing.is_empty() { "none".to_string() } else { missing.join(", ") }
    );
    assert!(levels.contains(&Level::Scalar) && levels.len() >= 2, "no SIMD level to check: {levels:?}");
    let mut opts = CheckOptions {
        chi2_samples: 100_000,
        chi2_theta_o: vec![40.0, 80.0],
        energy_samples: 10_000,
        energy_theta_o: vec![0.0, 60.0, 85.0],
        pairs: 200,
        ..CheckOptions::default()
    };
    let work: Vec<(Level, &(String, Bsdf))> =
        levels.iter().filter(|&&l| l != Level::Scalar).flat_map(|&l| built.iter().map(move |b| (l, b))).collect();
    opts.sidak_tests = work.iter().map(|(_, (_, b))| opts.chi2_tests_for(b)).sum();
    let failures: Vec<String> = work
        .par_iter()
        .flat_map(|&(level, (c, b))| {
            let r = check_bsdf(&AtLevel { bsdf: b, level }, &opts);
            r.results
                .into_iter()
                .filter(|x| x.status == Status::Fail)
                .map(|x| format!("{level}: {c}\n    {}: {}", x.name, x.detail))
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

// ---------------------------------------------------------------------------------------------
// Each check catches its defect.

/// A BSDF with one deliberate defect.
struct Broken {
    inner: Bsdf,
    defect: Defect,
}

#[derive(Clone, Copy, PartialEq)]
enum Defect {
    /// pdf reports another roughness than the one sampled.
    WrongPdf,
    /// f is not symmetric.
    NonReciprocal,
    /// NaN near grazing.
    NanAtGrazing,
    /// sample_f returns f 1% off f().
    InconsistentSample,
    /// Drops 10% of samples without the pdf knowing.
    SilentlyLosesSamples,
    /// Importance mode identical to radiance mode for a transmissive model.
    WrongAdjoint,
}

impl Scatter for Broken {
    fn flags(&self) -> BxdfFlags {
        self.inner.flags()
    }
    fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> Rgb {
        let f = match (self.defect, mode) {
            (Defect::WrongAdjoint, TransportMode::Importance) => self.inner.f(wo, wi, TransportMode::Radiance),
            _ => self.inner.f(wo, wi, mode),
        };
        match self.defect {
            Defect::NonReciprocal => f * (1.0 + 0.2 * wo.z.abs()),
            Defect::NanAtGrazing if wi.z.abs() < 1e-6 && wi.z != 0.0 => Rgb::splat(f64::NAN),
            _ => f,
        }
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if self.defect == Defect::WrongPdf {
            let other = MaterialDesc::from_json_str(
                r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.33},"fresnel":{"type":"none"}}"#,
            )
            .unwrap()
            .build()
            .unwrap();
            return other.pdf(wo, wi);
        }
        self.inner.pdf(wo, wi)
    }
    fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if self.defect == Defect::SilentlyLosesSamples && (u.x * 7919.0).fract() < 0.1 {
            return None;
        }
        let mut s = self.inner.sample_f(wo, uc, u, mode)?;
        if self.defect == Defect::InconsistentSample {
            s.f *= 1.01;
        }
        if self.defect == Defect::WrongPdf {
            s.pdf = self.pdf(wo, s.wi);
        }
        Some(s)
    }
    fn rho_hd(&self, wo: Vec3, mode: TransportMode) -> Rgb {
        self.inner.rho_hd(wo, mode)
    }
    fn reciprocity(&self) -> Reciprocity {
        self.inner.reciprocity()
    }
}

fn ggx() -> Bsdf {
    MaterialDesc::from_json_str(
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"none"}}"#,
    )
    .unwrap()
    .build()
    .unwrap()
}

fn status_of(defect: Defect, inner: Bsdf, check: &str) -> Status {
    let b = Broken { inner, defect };
    let opts = CheckOptions::quick();
    let r = check_bsdf(&b, &opts);
    r.get(check).unwrap().status
}

#[test]
fn chi2_catches_a_wrong_pdf() {
    assert_eq!(status_of(Defect::WrongPdf, ggx(), "chi2"), Status::Fail);
}

#[test]
fn chi2_catches_silently_lost_samples() {
    assert_eq!(status_of(Defect::SilentlyLosesSamples, ggx(), "chi2"), Status::Fail);
}

#[test]
fn reciprocity_check_catches_asymmetry() {
    assert_eq!(status_of(Defect::NonReciprocal, ggx(), "reciprocity"), Status::Fail);
}

#[test]
fn finite_check_catches_nan() {
    assert_eq!(status_of(Defect::NanAtGrazing, ggx(), "finite"), Status::Fail);
}

#[test]
fn consistency_check_catches_mismatched_samples() {
    assert_eq!(status_of(Defect::InconsistentSample, ggx(), "sample-consistency"), Status::Fail);
}

#[test]
fn adjoint_check_catches_wrong_importance_mode() {
    let glass = MaterialDesc::from_json_str(
        r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.3}}"#,
    )
    .unwrap()
    .build()
    .unwrap();
    assert_eq!(status_of(Defect::WrongAdjoint, glass, "adjoint"), Status::Fail);
}

#[test]
fn energy_check_catches_gain() {
    for json in [
        r#"{"type":"lambertian","reflectance":1.2}"#,
        r#"{"type":"phong","specular":1,"exponent":1}"#,
        r#"{"type":"specular-reflection","reflectance":1.05}"#,
    ] {
        let b = MaterialDesc::from_json_str(json).unwrap().build().unwrap();
        let r = check_bsdf(&b, &CheckOptions::quick());
        assert_eq!(r.get("energy").unwrap().status, Status::Fail, "{json}");
    }
}

#[test]
fn unbroken_double_passes() {
    // The wrapper itself is faithful: without a defect nothing fails.
    struct Faithful(Bsdf);
    impl Scatter for Faithful {
        fn flags(&self) -> BxdfFlags {
            self.0.flags()
        }
        fn f(&self, wo: Vec3, wi: Vec3, m: TransportMode) -> Rgb {
            self.0.f(wo, wi, m)
        }
        fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
            self.0.pdf(wo, wi)
        }
        fn sample_f(&self, wo: Vec3, uc: f64, u: Vec2, m: TransportMode) -> Option<BsdfSample> {
            self.0.sample_f(wo, uc, u, m)
        }
        fn rho_hd(&self, wo: Vec3, m: TransportMode) -> Rgb {
            self.0.rho_hd(wo, m)
        }
        fn reciprocity(&self) -> Reciprocity {
            self.0.reciprocity()
        }
    }
    let r = check_bsdf(&Faithful(ggx()), &CheckOptions::quick());
    assert!(r.passed(), "{:?}", r.results);
}

//! Property tests: for any parameters in their allowed ranges and any input directions and
//! samples, f, pdf and sample_f are finite and non-negative, and sampled directions are unit.

use brdfkit::material::MaterialDesc;
use brdfkit::{Bsdf, TransportMode, Vec2, Vec3};
use proptest::prelude::*;

fn color() -> impl Strategy<Value = String> {
    prop_oneof![
        (0.0f64..=1.0).prop_map(|v| format!("{v}")),
        (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..=1.0).prop_map(|(r, g, b)| format!("[{r},{g},{b}]")),
    ]
}

fn alpha() -> impl Strategy<Value = f64> {
    prop_oneof![1e-4f64..0.01, 0.01f64..1.0, 1.0f64..10.0]
}

fn exponent() -> impl Strategy<Value = f64> {
    prop_oneof![0.0f64..10.0, 10.0f64..1e3, 1e3f64..1e6]
}

fn eta() -> impl Strategy<Value = f64> {
    prop_oneof![0.001f64..1.0, 1.0f64..3.0, 3.0f64..100.0]
}

fn distribution() -> impl Strategy<Value = String> {
    prop_oneof![
        exponent().prop_map(|e| format!(r#"{{"type":"blinn","exponent":{e}}}"#)),
        (exponent(), exponent())
            .prop_map(|(x, y)| format!(r#"{{"type":"ashikhmin-shirley","exponent_x":{x},"exponent_y":{y}}}"#)),
        (alpha(), alpha()).prop_map(|(x, y)| format!(r#"{{"type":"beckmann","alpha_x":{x},"alpha_y":{y}}}"#)),
        (alpha(), alpha()).prop_map(|(x, y)| format!(r#"{{"type":"ggx","alpha_x":{x},"alpha_y":{y}}}"#)),
    ]
}

fn smith_distribution() -> impl Strategy<Value = String> {
    prop_oneof![
        (alpha(), alpha()).prop_map(|(x, y)| format!(r#"{{"type":"beckmann","alpha_x":{x},"alpha_y":{y}}}"#)),
        (alpha(), alpha()).prop_map(|(x, y)| format!(r#"{{"type":"ggx","alpha_x":{x},"alpha_y":{y}}}"#)),
    ]
}

fn fresnel() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(r#"{"type":"none"}"#.to_string()),
        eta().prop_map(|e| format!(r#"{{"type":"dielectric","eta":{e}}}"#)),
        (eta(), 0.0f64..100.0).prop_map(|(e, k)| format!(r#"{{"type":"conductor","eta":{e},"k":{k}}}"#)),
        color().prop_map(|c| format!(r#"{{"type":"schlick","r0":{c}}}"#)),
    ]
}

fn material() -> impl Strategy<Value = String> {
    prop_oneof![
        color().prop_map(|c| format!(r#"{{"type":"lambertian","reflectance":{c}}}"#)),
        (color(), 0.0f64..=90.0).prop_map(|(c, s)| format!(r#"{{"type":"oren-nayar","reflectance":{c},"sigma":{s}}}"#)),
        (prop_oneof![Just("phong"), Just("blinn-phong")], color(), color(), exponent(), any::<bool>()).prop_map(
            |(k, d, s, n, norm)| format!(
                r#"{{"type":"{k}","diffuse":{d},"specular":{s},"exponent":{n},"normalized":{norm}}}"#
            )
        ),
        (distribution(), fresnel()).prop_map(|(d, f)| format!(
            r#"{{"type":"microfacet","distribution":{d},"fresnel":{f},"masking":"v-groove"}}"#
        )),
        (smith_distribution(), fresnel(), any::<bool>()).prop_map(|(d, f, c)| {
            let m = if c { "smith-correlated" } else { "smith" };
            format!(r#"{{"type":"microfacet","distribution":{d},"fresnel":{f},"masking":"{m}"}}"#)
        }),
        fresnel().prop_map(|f| format!(r#"{{"type":"specular-reflection","fresnel":{f}}}"#)),
        eta().prop_map(|e| format!(r#"{{"type":"specular-transmission","eta":{e}}}"#)),
        eta().prop_map(|e| format!(r#"{{"type":"dielectric","eta":{e}}}"#)),
        (eta(), smith_distribution())
            .prop_map(|(e, d)| format!(r#"{{"type":"rough-dielectric","eta":{e},"distribution":{d}}}"#)),
        (color(), color(), distribution()).prop_map(|(a, b, d)| format!(
            r#"{{"type":"fresnel-blend","diffuse":{a},"specular":{b},"distribution":{d}}}"#
        )),
        (color(), -2.0f64..2.0, -2.0f64..2.0, exponent()).prop_map(|(d, cx, cz, n)| format!(
            r#"{{"type":"lafortune","diffuse":{d},"lobes":[{{"cx":{cx},"cy":{cx},"cz":{cz},"exponent":{n}}}]}}"#
        )),
        (color(), color(), alpha(), alpha()).prop_map(|(d, s, x, y)| format!(
            r#"{{"type":"ward","diffuse":{d},"specular":{s},"alpha_x":{x},"alpha_y":{y}}}"#
        )),
    ]
}

fn direction() -> impl Strategy<Value = Vec3> {
    let comp = prop_oneof![
        -1.0f64..1.0,
        Just(0.0),
        Just(-0.0),
        -1e-300f64..1e-300,
        -1e300f64..1e300,
        prop_oneof![Just(1.0), Just(-1.0)],
    ];
    (comp.clone(), comp.clone(), comp).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn unit() -> impl Strategy<Value = f64> {
    prop_oneof![0.0f64..1.0, Just(0.0), Just(1.0 - f64::EPSILON / 2.0), Just(1.0)]
}

fn build(json: &str) -> Bsdf {
    MaterialDesc::from_json_str(json).and_then(|d| d.build()).unwrap_or_else(|e| panic!("{json}: {e}"))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn values_are_finite_and_non_negative(m in material(), wo in direction(), wi in direction(),
                                          uc in unit(), u0 in unit(), u1 in unit(), importance in any::<bool>()) {
        let b = build(&m);
        let mode = if importance { TransportMode::Importance } else { TransportMode::Radiance };
        let f = b.f(wo, wi, mode);
        prop_assert!(f.is_finite() && f.min_component() >= 0.0, "f = {f} for {m} wo {wo} wi {wi}");
        let p = b.pdf(wo, wi);
        prop_assert!(p.is_finite() && p >= 0.0, "pdf = {p} for {m}");
        if let Some(s) = b.sample_f(wo, uc, Vec2::new(u0, u1), mode) {
            prop_assert!(s.f.is_finite() && s.f.min_component() >= 0.0, "sampled f {} for {m}", s.f);
            prop_assert!(s.pdf.is_finite() && s.pdf > 0.0, "sampled pdf {} for {m}", s.pdf);
            prop_assert!((s.wi.length() - 1.0).abs() < 1e-9, "wi {} for {m}", s.wi);
            prop_assert!(s.weight().is_finite());
        }
    }
}

//! The catalogue of models and presets: what `brdfkit list` prints, one example per model (used
//! by the README and checked by the tests), and the built-in gallery that `brdfkit check` runs
//! on by default.

/// A model as the material description names it.
pub struct ModelInfo {
    pub name: &'static str,
    pub summary: &'static str,
    /// (field, meaning and allowed range)
    pub params: &'static [(&'static str, &'static str)],
    pub example: &'static str,
}

const COLOR: &str = "RGB triple or number, each channel in [0, 1e6] (<= 1 to conserve energy)";

pub const MODELS: &[ModelInfo] = &[
    ModelInfo {
        name: "lambertian",
        summary: "Lambert: f = R/pi",
        params: &[("reflectance", COLOR)],
        example: r#"{"type":"lambertian","reflectance":[0.8,0.6,0.4]}"#,
    },
    ModelInfo {
        name: "oren-nayar",
        summary: "Oren-Nayar 1994 rough diffuse (A, B approximation)",
        params: &[("reflectance", COLOR), ("sigma", "facet slope deviation in degrees, [0, 90]")],
        example: r#"{"type":"oren-nayar","reflectance":0.8,"sigma":20}"#,
    },
    ModelInfo {
        name: "phong",
        summary: "Phong 1975 as a BRDF: kd/pi + ks (r.v)^n, r the mirror of wi",
        params: &[
            ("diffuse", COLOR),
            ("specular", COLOR),
            ("exponent", "n in [0, 1e6]"),
            ("normalized", "bool, default false: scale the lobe by (n+2)/(2 pi)"),
            ("ambient", "ka, used only by local shading; default 0"),
        ],
        example: r#"{"type":"phong","diffuse":[0.5,0.2,0.1],"specular":0.3,"exponent":40,"normalized":true}"#,
    },
    ModelInfo {
        name: "blinn-phong",
        summary: "Blinn 1977 as a BRDF: kd/pi + ks (n.h)^n",
        params: &[
            ("diffuse", COLOR),
            ("specular", COLOR),
            ("exponent", "n in [0, 1e6]"),
            ("normalized", "bool, default false: scale the lobe by (n+8)/(8 pi)"),
            ("ambient", "ka, used only by local shading; default 0"),
        ],
        example: r#"{"type":"blinn-phong","diffuse":[0.1,0.2,0.5],"specular":0.3,"exponent":60,"normalized":true}"#,
    },
    ModelInfo {
        name: "microfacet",
        summary: "Torrance-Sparrow: R D G F / (4 cos_o cos_i) over any distribution",
        params: &[
            ("reflectance", "RGB scale, default 1"),
            (
                "distribution",
                "blinn {exponent} | ashikhmin-shirley {exponent_x, exponent_y} | beckmann/ggx {alpha | alpha_x, alpha_y in [0.0001, 10]}",
            ),
            ("fresnel", "conductor {eta, k | material | reflectance} | dielectric {eta} | schlick {r0} | none"),
            (
                "masking",
                "v-groove | smith | smith-correlated; default v-groove for blinn and ashikhmin-shirley, smith for beckmann and ggx",
            ),
        ],
        example: r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#,
    },
    ModelInfo {
        name: "specular-reflection",
        summary: "perfect mirror, Fresnel-modulated (delta lobe)",
        params: &[("reflectance", "RGB scale, default 1"), ("fresnel", "as for microfacet; default none")],
        example: r#"{"type":"specular-reflection","fresnel":{"type":"conductor","material":"Ag"}}"#,
    },
    ModelInfo {
        name: "specular-transmission",
        summary: "perfect refraction by Snell's law, weighted by T (1 - F) (delta lobe)",
        params: &[
            ("transmittance", "RGB scale, default 1"),
            ("eta", "inside/outside index in [0.001, 100] or a preset name"),
        ],
        example: r#"{"type":"specular-transmission","eta":"glass"}"#,
    },
    ModelInfo {
        name: "dielectric",
        summary: "smooth dielectric: specular reflection F and refraction 1 - F",
        params: &[("eta", "inside/outside index in [0.001, 100] or a preset name")],
        example: r#"{"type":"dielectric","eta":1.5}"#,
    },
    ModelInfo {
        name: "rough-dielectric",
        summary: "Walter et al. 2007 microfacet reflection and refraction",
        params: &[
            ("eta", "inside/outside index in [0.001, 100] or a preset name"),
            ("distribution", "beckmann or ggx"),
            ("masking", "smith (default) | smith-correlated"),
        ],
        example: r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.2}}"#,
    },
    ModelInfo {
        name: "fresnel-blend",
        summary: "Ashikhmin-Shirley 2000 coupled diffuse and glossy coat",
        params: &[
            ("diffuse", COLOR),
            ("specular", "Schlick R0, each channel in [0, 1]"),
            ("distribution", "any microfacet distribution"),
        ],
        example: r#"{"type":"fresnel-blend","diffuse":[0.6,0.1,0.1],"specular":0.05,"distribution":{"type":"ggx","alpha":0.15}}"#,
    },
    ModelInfo {
        name: "lafortune",
        summary: "Lafortune 1997: diffuse/pi + sum of (cx x x' + cy y y' + cz z z')^n lobes",
        params: &[
            ("diffuse", COLOR),
            ("lobes", "list of {cx, cy, cz: RGB in [-1000, 1000], exponent: RGB in [0, 1e6]}"),
        ],
        example: r#"{"type":"lafortune","diffuse":0.2,"lobes":[{"cx":-1.0,"cy":-1.0,"cz":0.95,"exponent":20},{"cx":0.6,"cy":0.6,"cz":0.6,"exponent":5}]}"#,
    },
    ModelInfo {
        name: "ward",
        summary: "Ward 1992 anisotropic Gaussian",
        params: &[
            ("diffuse", COLOR),
            ("specular", COLOR),
            ("alpha_x, alpha_y", "slope deviations in [0.0001, 10] (or alpha)"),
        ],
        example: r#"{"type":"ward","diffuse":0.1,"specular":0.2,"alpha_x":0.05,"alpha_y":0.3}"#,
    },
    ModelInfo {
        name: "measured",
        summary: "measured data: a MERL .binary table (Matusik et al. 2003) or irregular samples (.brdf, .csv)",
        params: &[
            ("file", "data file, relative to the description's folder: .binary, .brdf or .csv"),
            ("format", "merl | cornell | csv; default from the extension"),
            ("interpolate", "bool, default false: interpolate between MERL bins instead of the nearest-bin lookup"),
        ],
        example: r#"{"type":"measured","file":"../shared/data/brdfs/cornell/acryl_blue.brdf"}"#,
    },
    ModelInfo {
        name: "mix",
        summary: "weighted sum of materials, sampled in proportion to the weights",
        params: &[("components", "non-empty list of {weight: number or RGB >= 0, bsdf: material}")],
        example: r#"{"type":"mix","components":[{"weight":0.7,"bsdf":{"type":"lambertian","reflectance":[0.1,0.3,0.6]}},{"weight":0.3,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"dielectric","eta":1.5}}}]}"#,
    },
];

/// The built-in gallery: every model, with the variants that exercise each distribution and
/// masking term. (name, JSON)
pub const GALLERY: &[(&str, &str)] = &[
    ("lambertian", r#"{"type":"lambertian","reflectance":[0.8,0.6,0.4]}"#),
    ("oren-nayar", r#"{"type":"oren-nayar","reflectance":0.8,"sigma":20}"#),
    ("phong", r#"{"type":"phong","diffuse":[0.5,0.2,0.1],"specular":0.3,"exponent":40,"normalized":true}"#),
    ("phong-classic", r#"{"type":"phong","diffuse":0.5,"specular":0.1,"exponent":20,"ambient":0.1}"#),
    ("blinn-phong", r#"{"type":"blinn-phong","diffuse":[0.1,0.2,0.5],"specular":0.3,"exponent":60,"normalized":true}"#),
    ("mirror-silver", r#"{"type":"specular-reflection","fresnel":{"type":"conductor","material":"Ag"}}"#),
    ("specular-transmission", r#"{"type":"specular-transmission","eta":"glass"}"#),
    ("glass", r#"{"type":"dielectric","eta":1.5}"#),
    (
        "blinn-copper",
        r#"{"type":"microfacet","distribution":{"type":"blinn","exponent":100},"fresnel":{"type":"conductor","material":"Cu"}}"#,
    ),
    (
        "ashikhmin-shirley-aluminium",
        r#"{"type":"microfacet","distribution":{"type":"ashikhmin-shirley","exponent_x":20,"exponent_y":400},"fresnel":{"type":"conductor","material":"Al"}}"#,
    ),
    (
        "beckmann-gold",
        r#"{"type":"microfacet","distribution":{"type":"beckmann","alpha":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#,
    ),
    (
        "ggx-gold",
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#,
    ),
    (
        "ggx-aniso-silver",
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha_x":0.1,"alpha_y":0.4},"fresnel":{"type":"conductor","material":"Ag"},"masking":"smith-correlated"}"#,
    ),
    (
        "ggx-steel-vgroove",
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","material":"steel"},"masking":"v-groove"}"#,
    ),
    ("rough-glass", r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.2}}"#),
    ("rough-water", r#"{"type":"rough-dielectric","eta":"water","distribution":{"type":"beckmann","alpha":0.3}}"#),
    (
        "fresnel-blend",
        r#"{"type":"fresnel-blend","diffuse":[0.6,0.1,0.1],"specular":0.05,"distribution":{"type":"ggx","alpha":0.15}}"#,
    ),
    (
        "lafortune",
        r#"{"type":"lafortune","diffuse":0.2,"lobes":[{"cx":-1.0,"cy":-1.0,"cz":0.95,"exponent":20},{"cx":0.6,"cy":0.6,"cz":0.6,"exponent":5}]}"#,
    ),
    ("ward", r#"{"type":"ward","diffuse":[0.3,0.3,0.35],"specular":0.1,"alpha":0.15}"#),
    ("ward-aniso", r#"{"type":"ward","diffuse":0.1,"specular":0.2,"alpha_x":0.05,"alpha_y":0.3}"#),
    (
        "plastic-mix",
        r#"{"type":"mix","components":[{"weight":0.7,"bsdf":{"type":"lambertian","reflectance":[0.1,0.3,0.6]}},{"weight":0.3,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"dielectric","eta":1.5}}}]}"#,
    ),
    (
        "varnish-mix",
        r#"{"type":"mix","components":[{"weight":0.9,"bsdf":{"type":"lambertian","reflectance":0.5}},{"weight":0.1,"bsdf":{"type":"specular-reflection","fresnel":{"type":"schlick","r0":0.04}}}]}"#,
    ),
];

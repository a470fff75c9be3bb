//! Machine-readable parameters and ranges of every model, for the page's parameter panel.
//!
//! The limits (min, max) of every number come from the catalogue (`brdfkit::catalog::field`,
//! the `Param` each model's file declares and its description is checked against), as do the
//! summary, the example and each parameter's text. This module adds only what the panel needs
//! besides: the kind of control, the slider's range and scale, and the defaults. The tests check
//! this table against the library: every catalogue model and parameter has an entry here and
//! vice versa, every number served has its limits, and every limit is the one the library
//! enforces (the value at the limit builds, a value beyond it is refused).

use brdfkit::catalog::{GALLERY, MODELS, Place};
use brdfkit::fresnel::metals_rgb::METALS;
use brdfkit::fresnel::{IOR_PRESETS, SEED_CONDUCTORS};
use serde_json::{Value, json};

/// What a field holds, with the limits the library enforces and the range a slider spans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A colour: a number (grey) or `[r, g, b]`, each channel within the catalogue's limits.
    Color {
        ui_max: f64,
    },
    /// A number or `[r, g, b]` that is not a colour (Lafortune coefficients and exponents).
    Triple {
        ui_min: f64,
        ui_max: f64,
        log: bool,
    },
    /// A number within the catalogue's limits.
    Number {
        ui_min: f64,
        ui_max: f64,
        log: bool,
    },
    /// `alpha`, or `alpha_x` and `alpha_y` (fields of the enclosing object).
    Roughness {
        ui_min: f64,
        ui_max: f64,
    },
    Bool,
    /// An index of refraction: a number or a preset name.
    Eta {
        ui_min: f64,
        ui_max: f64,
    },
    /// A microfacet distribution object, of one of the `allowed` types.
    Distribution {
        allowed: &'static [&'static str],
    },
    /// A Fresnel term object.
    Fresnel,
    /// A masking term name, optional (the default depends on the distribution).
    Masking {
        allowed: &'static [&'static str],
    },
    /// The list of Lafortune lobes.
    Lobes,
    /// The list of weighted components of a mix.
    Components,
    /// A data file path (read-only in the panel).
    File,
    /// A measured-data format name, optional.
    Format,
}

/// One field of a model (or of a sub-object).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Field {
    pub name: &'static str,
    pub kind: Kind,
    /// The value the library takes when the field is left out, if it may be.
    pub default: Option<f64>,
}

const fn f(name: &'static str, kind: Kind) -> Field {
    Field { name, kind, default: None }
}

/// A field that may be left out, with the library's default.
const fn fd(name: &'static str, kind: Kind, default: f64) -> Field {
    Field { name, kind, default: Some(default) }
}

/// A `'static` list of fields (const-evaluated, so that a `match` arm can return it).
macro_rules! fields {
    ($($e:expr),* $(,)?) => {{
        const F: &[Field] = &[$($e),*];
        F
    }};
}

/// The sliders of the common kinds of field.
const COLOR: Kind = Kind::Color { ui_max: 1.0 };
const EXPONENT: Kind = Kind::Number { ui_min: 1.0, ui_max: 10000.0, log: true };
const ALPHA: Kind = Kind::Roughness { ui_min: 0.002, ui_max: 1.0 };
const ETA: Kind = Kind::Eta { ui_min: 1.0, ui_max: 3.0 };
const ALL_DISTRIBUTIONS: &[&str] = &["blinn", "ashikhmin-shirley", "beckmann", "ggx"];
const SMITH_DISTRIBUTIONS: &[&str] = &["beckmann", "ggx"];
const ALL_MASKING: &[&str] = &["v-groove", "smith", "smith-correlated"];
const SMITH_MASKING: &[&str] = &["smith", "smith-correlated"];

/// The fields of a model, in the catalogue's order.
pub fn model_fields(model: &str) -> Option<&'static [Field]> {
    const PHONG: &[Field] = &[
        fd("diffuse", COLOR, 0.0),
        f("specular", COLOR),
        f("exponent", EXPONENT),
        fd("normalized", Kind::Bool, 0.0),
        fd("ambient", COLOR, 0.0),
    ];
    Some(match model {
        "lambertian" => fields![f("reflectance", COLOR)],
        "oren-nayar" => {
            fields![f("reflectance", COLOR), f("sigma", Kind::Number { ui_min: 0.0, ui_max: 90.0, log: false }),]
        }
        "phong" | "blinn-phong" => PHONG,
        "microfacet" => fields![
            fd("reflectance", COLOR, 1.0),
            f("distribution", Kind::Distribution { allowed: ALL_DISTRIBUTIONS }),
            f("fresnel", Kind::Fresnel),
            f("masking", Kind::Masking { allowed: ALL_MASKING }),
        ],
        "specular-reflection" => fields![fd("reflectance", COLOR, 1.0), f("fresnel", Kind::Fresnel)],
        "specular-transmission" => fields![fd("transmittance", COLOR, 1.0), f("eta", ETA)],
        "dielectric" => fields![f("eta", ETA)],
        "rough-dielectric" => fields![
            f("eta", ETA),
            f("distribution", Kind::Distribution { allowed: SMITH_DISTRIBUTIONS }),
            f("masking", Kind::Masking { allowed: SMITH_MASKING }),
        ],
        "fresnel-blend" => fields![
            f("diffuse", COLOR),
            f("specular", COLOR),
            f("distribution", Kind::Distribution { allowed: ALL_DISTRIBUTIONS }),
        ],
        "lafortune" => fields![fd("diffuse", COLOR, 0.0), f("lobes", Kind::Lobes)],
        "ward" => fields![fd("diffuse", COLOR, 0.0), f("specular", COLOR), f("alpha", ALPHA)],
        "measured" => fields![f("file", Kind::File), f("format", Kind::Format), fd("interpolate", Kind::Bool, 0.0)],
        "mix" => fields![f("components", Kind::Components)],
        _ => return None,
    })
}

/// The fields of each distribution type.
pub fn distribution_fields(t: &str) -> Option<&'static [Field]> {
    Some(match t {
        "blinn" => fields![f("exponent", EXPONENT)],
        "ashikhmin-shirley" => fields![f("exponent_x", EXPONENT), f("exponent_y", EXPONENT)],
        "beckmann" | "ggx" => fields![f("alpha", ALPHA)],
        _ => return None,
    })
}

/// The fields of each Fresnel type; a conductor takes one of three forms (`conductor_forms`).
pub fn fresnel_fields(t: &str) -> Option<&'static [Field]> {
    Some(match t {
        "conductor" => fields![
            f("eta", Kind::Color { ui_max: 5.0 }),
            f("k", Kind::Color { ui_max: 10.0 }),
            f("reflectance", Kind::Color { ui_max: 0.999 }),
        ],
        "dielectric" => fields![f("eta", ETA)],
        "schlick" => fields![f("r0", COLOR)],
        "none" => fields![],
        _ => return None,
    })
}

/// The fields of a Lafortune lobe.
pub const LOBE_FIELDS: &[Field] = &[
    f("cx", Kind::Triple { ui_min: -2.0, ui_max: 2.0, log: false }),
    f("cy", Kind::Triple { ui_min: -2.0, ui_max: 2.0, log: false }),
    f("cz", Kind::Triple { ui_min: -2.0, ui_max: 2.0, log: false }),
    f("exponent", Kind::Triple { ui_min: 1.0, ui_max: 1000.0, log: true }),
];

/// The weight of a mix component.
pub const WEIGHT: Field = f("weight", COLOR);

/// What a new sub-object of each type starts as when the panel switches to it.
pub fn distribution_default(t: &str) -> Value {
    match t {
        "blinn" => json!({"type": "blinn", "exponent": 100}),
        "ashikhmin-shirley" => json!({"type": "ashikhmin-shirley", "exponent_x": 20, "exponent_y": 400}),
        "beckmann" => json!({"type": "beckmann", "alpha": 0.2}),
        _ => json!({"type": "ggx", "alpha": 0.2}),
    }
}

/// The catalogue's limits of field `fl` at `place` (`alpha` stands for `alpha_x` and `alpha_y`
/// too, which have the same limits).
pub fn limits(place: Place, fl: &Field) -> Option<(f64, f64)> {
    brdfkit::catalog::field(place, fl.name)?.range().map(|(lo, hi, _)| (lo, hi))
}

fn field_json(fl: &Field, place: Place, doc: Option<&str>) -> Value {
    let mut v = match fl.kind {
        Kind::Color { ui_max } => json!({"kind": "color", "ui_max": ui_max}),
        Kind::Triple { ui_min, ui_max, log } => {
            json!({"kind": "triple", "ui_min": ui_min, "ui_max": ui_max, "log": log})
        }
        Kind::Number { ui_min, ui_max, log } => {
            json!({"kind": "number", "ui_min": ui_min, "ui_max": ui_max, "log": log})
        }
        Kind::Roughness { ui_min, ui_max } => {
            json!({"kind": "roughness", "ui_min": ui_min, "ui_max": ui_max, "log": true})
        }
        Kind::Bool => json!({"kind": "bool"}),
        Kind::Eta { ui_min, ui_max } => {
            json!({"kind": "eta", "ui_min": ui_min, "ui_max": ui_max, "log": false})
        }
        Kind::Distribution { allowed } => json!({"kind": "distribution", "allowed": allowed}),
        Kind::Fresnel => json!({"kind": "fresnel", "allowed": ["conductor", "dielectric", "schlick", "none"]}),
        Kind::Masking { allowed } => json!({"kind": "masking", "allowed": allowed}),
        Kind::Lobes => json!({"kind": "lobes"}),
        Kind::Components => json!({"kind": "components"}),
        Kind::File => json!({"kind": "file"}),
        Kind::Format => json!({"kind": "format", "allowed": brdfkit::measured::MeasuredFormat::NAMES}),
    };
    if let Some((lo, hi)) = limits(place, fl) {
        v["min"] = json!(lo);
        v["max"] = json!(hi);
    }
    v["name"] = json!(fl.name);
    if let Some(d) = fl.default {
        v["default"] = json!(d);
    }
    if let Some(d) = doc {
        v["doc"] = json!(d);
    }
    v
}

/// The catalogue's text for a field: the entry whose name (or one of the comma-separated names)
/// is the field, or, for `alpha`, the entry of `alpha_x, alpha_y` that mentions it.
pub fn catalogue_doc(model: &str, field: &str) -> Option<&'static str> {
    let m = MODELS.iter().find(|m| m.name == model)?;
    m.params
        .iter()
        .find(|p| p.name.split(',').any(|n| n.trim() == field))
        .or_else(|| m.params.iter().find(|p| p.name.contains(&format!("{field}_")) && p.doc.contains(field)))
        .map(|p| p.doc)
}

fn fields_json(fields: &[Field], place: Place) -> Value {
    let doc = |fl: &Field| match place {
        Place::Model(m) => catalogue_doc(m, fl.name),
        _ => None,
    };
    Value::Array(fields.iter().map(|fl| field_json(fl, place, doc(fl))).collect())
}

/// Everything the panel needs, as served by `GET /api/models`.
pub fn models_json() -> Value {
    let models: Vec<Value> = MODELS
        .iter()
        .map(|m| {
            let fields = model_fields(m.name).unwrap_or(&[]);
            let example: Value = serde_json::from_str(m.example).unwrap_or(Value::Null);
            json!({"name": m.name, "summary": m.summary, "example": example, "params": fields_json(fields, Place::Model(m.name))})
        })
        .collect();
    let dist: serde_json::Map<String, Value> = ALL_DISTRIBUTIONS
        .iter()
        .map(|t| {
            let fl = distribution_fields(t).unwrap_or(&[]);
            (
                t.to_string(),
                json!({"params": fields_json(fl, Place::Distribution(t)), "default": distribution_default(t)}),
            )
        })
        .collect();
    let fresnel: serde_json::Map<String, Value> = ["conductor", "dielectric", "schlick", "none"]
        .iter()
        .map(|t| (t.to_string(), json!({"params": fields_json(fresnel_fields(t).unwrap_or(&[]), Place::Fresnel(t))})))
        .collect();
    let mut conductors: Vec<Value> =
        METALS.iter().map(|m| json!({"name": m.symbol, "label": format!("{} ({})", m.symbol, m.name)})).collect();
    conductors.extend(SEED_CONDUCTORS.iter().map(|p| json!({"name": p.name, "label": p.description})));
    conductors.push(json!({"name": "steel", "label": "steel (as seed:steel)"}));
    json!({
        "models": models,
        "distributions": dist,
        "fresnels": fresnel,
        "fresnel_defaults": {
            "conductor": {"type": "conductor", "material": "Au"},
            "dielectric": {"type": "dielectric", "eta": 1.5},
            "schlick": {"type": "schlick", "r0": 0.04},
            "none": {"type": "none"}
        },
        "lobe": fields_json(LOBE_FIELDS, Place::LafortuneLobe),
        "lobe_default": {"cx": -1.0, "cy": -1.0, "cz": 1.0, "exponent": 20},
        "weight": field_json(&WEIGHT, Place::MixComponent, None),
        "masking": ALL_MASKING,
        "ior_presets": IOR_PRESETS.iter().map(|p| json!({"name": p.name, "eta": p.eta})).collect::<Vec<_>>(),
        "conductors": conductors,
        "gallery": GALLERY.iter().map(|(n, _)| *n).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use brdfkit::material::MaterialDesc;

    fn builds(v: &Value) -> Result<(), String> {
        MaterialDesc::from_value(v.clone()).and_then(|d| d.build().map(|_| ())).map_err(|e| e.to_string())
    }

    #[test]
    fn every_catalogue_model_and_parameter_has_an_entry_and_back() {
        for m in MODELS {
            let fields = model_fields(m.name).unwrap_or_else(|| panic!("no adapter entry for model {}", m.name));
            for fl in fields {
                assert!(catalogue_doc(m.name, fl.name).is_some(), "{}.{} is not in the catalogue", m.name, fl.name);
            }
            for p in m.params {
                for name in p.name.split(',').map(str::trim) {
                    assert!(
                        fields.iter().any(|fl| fl.name == name)
                            || fields
                                .iter()
                                .any(|fl| matches!(fl.kind, Kind::Roughness { .. }) && name.starts_with("alpha")),
                        "catalogue parameter {}.{name} has no adapter field",
                        m.name
                    );
                }
            }
        }
        assert_eq!(MODELS.len(), models_json()["models"].as_array().unwrap().len());
    }

    /// Set a number at the limit the page is served and beyond it and check what the library
    /// says; every number has limits.
    fn check_limits(base: &Value, set: &dyn Fn(&mut Value, Value), what: &str, place: Place, fl: &Field) {
        let numeric = matches!(
            fl.kind,
            Kind::Color { .. } | Kind::Triple { .. } | Kind::Number { .. } | Kind::Roughness { .. } | Kind::Eta { .. }
        );
        let Some((lo, hi)) = limits(place, fl) else {
            assert!(!numeric, "{what}: a number with no limits in the catalogue");
            return;
        };
        for (v, ok) in [(lo, true), (hi, true), (lo - lo.abs().max(1e-3) * 0.5, false), (hi * 1.5 + 1e-3, false)] {
            let mut m = base.clone();
            set(&mut m, json!(v));
            let r = builds(&m);
            assert_eq!(r.is_ok(), ok, "{what} = {v}: {r:?} in {m}");
        }
    }

    #[test]
    fn every_limit_is_the_one_the_library_enforces() {
        for m in MODELS {
            let example: Value = serde_json::from_str(m.example).unwrap();
            for fl in model_fields(m.name).unwrap() {
                let name = fl.name;
                match fl.kind {
                    Kind::Roughness { .. } => {
                        let mut base = example.clone();
                        let o = base.as_object_mut().unwrap();
                        o.remove("alpha_x");
                        o.remove("alpha_y");
                        o.insert("alpha".into(), json!(0.2));
                        check_limits(
                            &base,
                            &|v, x| v["alpha"] = x,
                            &format!("{}.alpha", m.name),
                            Place::Model(m.name),
                            fl,
                        );
                    }
                    _ => check_limits(
                        &example,
                        &|v, x| v[name] = x,
                        &format!("{}.{name}", m.name),
                        Place::Model(m.name),
                        fl,
                    ),
                }
            }
        }
        let ggx = json!({"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"none"}});
        for t in ALL_DISTRIBUTIONS {
            let mut base = ggx.clone();
            base["distribution"] = distribution_default(t);
            builds(&base).unwrap();
            for fl in distribution_fields(t).unwrap() {
                let name = fl.name;
                let place = Place::Distribution(t);
                check_limits(&base, &|v, x| v["distribution"][name] = x, &format!("{t}.{name}"), place, fl);
            }
        }
        for (t, base_f) in [
            ("conductor", json!({"type":"conductor","eta":[0.2,0.3,0.4],"k":[3,2.5,2]})),
            ("dielectric", json!({"type":"dielectric","eta":1.5})),
            ("schlick", json!({"type":"schlick","r0":0.04})),
        ] {
            for fl in fresnel_fields(t).unwrap() {
                let name = fl.name;
                let mut base = ggx.clone();
                base["fresnel"] = if t == "conductor" && name == "reflectance" {
                    json!({"type":"conductor","reflectance":0.5})
                } else {
                    base_f.clone()
                };
                check_limits(&base, &|v, x| v["fresnel"][name] = x, &format!("{t}.{name}"), Place::Fresnel(t), fl);
            }
        }
        let laf = json!({"type":"lafortune","diffuse":0.2,"lobes":[{"cx":-1,"cy":-1,"cz":1,"exponent":20}]});
        for fl in LOBE_FIELDS {
            let name = fl.name;
            check_limits(&laf, &|v, x| v["lobes"][0][name] = x, &format!("lobe.{name}"), Place::LafortuneLobe, fl);
        }
        let mix = json!({"type":"mix","components":[{"weight":0.5,"bsdf":{"type":"lambertian","reflectance":0.5}}]});
        check_limits(&mix, &|v, x| v["components"][0]["weight"] = x, "weight", Place::MixComponent, &WEIGHT);
    }

    /// A field with a default may be left out, and leaving it out is the same as giving the default.
    #[test]
    fn defaults_are_the_library_defaults() {
        for m in MODELS {
            let example: Value = serde_json::from_str(m.example).unwrap();
            for fl in model_fields(m.name).unwrap() {
                let Some(d) = fl.default else { continue };
                let mut without = example.clone();
                without.as_object_mut().unwrap().remove(fl.name);
                let mut with = without.clone();
                with[fl.name] = if fl.kind == Kind::Bool { json!(d != 0.0) } else { json!(d) };
                if m.name == "measured" {
                    // Building needs the file; compare the parsed descriptions instead.
                    let a = MaterialDesc::from_value(without).unwrap();
                    let b = MaterialDesc::from_value(with).unwrap();
                    assert_eq!(a, b, "{}.{}", m.name, fl.name);
                    continue;
                }
                let a = MaterialDesc::from_value(without).unwrap().build().unwrap();
                let b = MaterialDesc::from_value(with).unwrap().build().unwrap();
                assert_eq!(a, b, "{}.{} default {d}", m.name, fl.name);
            }
        }
    }

    #[test]
    fn every_conductor_and_ior_preset_builds() {
        let j = models_json();
        for c in j["conductors"].as_array().unwrap() {
            let m = json!({"type":"specular-reflection","fresnel":{"type":"conductor","material":c["name"]}});
            builds(&m).unwrap();
        }
        for p in j["ior_presets"].as_array().unwrap() {
            builds(&json!({"type":"dielectric","eta":p["name"]})).unwrap();
        }
    }
}

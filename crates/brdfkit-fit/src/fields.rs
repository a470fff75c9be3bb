//! The numeric fields of the material schema that a fit can vary: which object owns each, whether
//! it is an RGB colour (fitted per channel) or one number, and its allowed range.
//!
//! Which fields are fittable, and what each means for choosing start values, is the fitter's
//! choice (the table below); the range and whether a field is a colour come from the catalogue
//! (`brdfkit::catalog::field`), the same `Param` that `MaterialDesc::build` checks and `brdfkit
//! list` prints. The test `field_ranges_match_the_schema` builds a description at each end of
//! every range and just outside it.

/// The object that holds a field, as the description spells it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Owner {
    /// A material object: its `type` (`lambertian`, `microfacet`, ...).
    Material(String),
    /// A `distribution` object: its `type` (`ggx`, `beckmann`, ...).
    Distribution(String),
    /// A `fresnel` object: its `type` (`conductor`, `dielectric`, `schlick`).
    Fresnel(String),
    /// One lobe of a Lafortune material.
    LafortuneLobe,
    /// One `{"weight": .., "bsdf": ..}` entry of a mix.
    MixComponent,
}

impl Owner {
    pub fn describe(&self) -> String {
        match self {
            Owner::Material(t) => format!("a {t} material"),
            Owner::Distribution(t) => format!("a {t} distribution"),
            Owner::Fresnel(t) => format!("a {t} Fresnel term"),
            Owner::LafortuneLobe => "a Lafortune lobe".into(),
            Owner::MixComponent => "a mix component".into(),
        }
    }
}

/// What a field means, for choosing start values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A reflectance or colour scale (diffuse, specular, weights).
    Reflectance,
    /// A normal-incidence reflectance in [0, 1] (Schlick's r0, fresnel-blend's specular).
    R0,
    /// A microfacet or Ward roughness alpha.
    Roughness,
    /// A Phong-like exponent.
    Exponent,
    /// An angle in degrees (Oren-Nayar's sigma).
    AngleDegrees,
    /// An index of refraction.
    Ior,
    /// A conductor's extinction coefficient k.
    Extinction,
    /// A Lafortune lobe coefficient (cx, cy: usually negative; cz: positive).
    LobeCoefficient,
}

/// A fittable field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldSpec {
    /// Colour (three channels, each fitted) or a single number.
    pub rgb: bool,
    pub lo: f64,
    pub hi: f64,
    pub kind: Kind,
}

impl Owner {
    /// Where the catalogue declares this owner's fields.
    fn place(&self) -> brdfkit::catalog::Place<'_> {
        use brdfkit::catalog::Place;
        match self {
            Owner::Material(t) => Place::Model(t),
            Owner::Distribution(t) => Place::Distribution(t),
            Owner::Fresnel(t) => Place::Fresnel(t),
            Owner::LafortuneLobe => Place::LafortuneLobe,
            Owner::MixComponent => Place::MixComponent,
        }
    }
}

/// The spec of `field` in an object owned by `owner`, or None if it cannot be fitted.
pub fn lookup(owner: &Owner, field: &str) -> Option<FieldSpec> {
    let kind = meaning(owner, field)?;
    let (lo, hi, rgb) = brdfkit::catalog::field(owner.place(), field)?.range()?;
    Some(FieldSpec { rgb, lo, hi, kind })
}

/// What a fittable field means; None for the fields a fit leaves alone (Phong's `ambient`, used
/// only by local shading, and every non-numeric field).
fn meaning(owner: &Owner, field: &str) -> Option<Kind> {
    use Kind::*;
    Some(match (owner, field) {
        (Owner::Material(t), f) => match (t.as_str(), f) {
            ("lambertian" | "oren-nayar" | "microfacet", "reflectance") => Reflectance,
            ("oren-nayar", "sigma") => AngleDegrees,
            ("phong" | "blinn-phong" | "ward", "diffuse" | "specular") => Reflectance,
            ("phong" | "blinn-phong", "exponent") => Exponent,
            ("rough-dielectric", "eta") => Ior,
            ("fresnel-blend", "diffuse") => Reflectance,
            ("fresnel-blend", "specular") => R0,
            ("lafortune", "diffuse") => Reflectance,
            ("ward", "alpha" | "alpha_x" | "alpha_y") => Roughness,
            _ => return None,
        },
        (Owner::Distribution(t), f) => match (t.as_str(), f) {
            ("blinn", "exponent") | ("ashikhmin-shirley", "exponent_x" | "exponent_y") => Exponent,
            ("beckmann" | "ggx", "alpha" | "alpha_x" | "alpha_y") => Roughness,
            _ => return None,
        },
        (Owner::Fresnel(t), f) => match (t.as_str(), f) {
            ("conductor" | "dielectric", "eta") => Ior,
            ("conductor", "k") => Extinction,
            ("conductor", "reflectance") | ("schlick", "r0") => R0,
            _ => return None,
        },
        (Owner::LafortuneLobe, "cx" | "cy" | "cz") => LobeCoefficient,
        (Owner::LafortuneLobe, "exponent") => Exponent,
        (Owner::MixComponent, "weight") => Reflectance,
        _ => return None,
    })
}

/// Every (owner, field) of the table, for the tests and `brdfkit list --templates`.
pub fn all() -> Vec<(Owner, &'static str)> {
    let m = |t: &str| Owner::Material(t.into());
    let d = |t: &str| Owner::Distribution(t.into());
    let f = |t: &str| Owner::Fresnel(t.into());
    vec![
        (m("lambertian"), "reflectance"),
        (m("oren-nayar"), "reflectance"),
        (m("oren-nayar"), "sigma"),
        (m("phong"), "diffuse"),
        (m("phong"), "specular"),
        (m("phong"), "exponent"),
        (m("blinn-phong"), "diffuse"),
        (m("blinn-phong"), "specular"),
        (m("blinn-phong"), "exponent"),
        (m("microfacet"), "reflectance"),
        (m("rough-dielectric"), "eta"),
        (m("fresnel-blend"), "diffuse"),
        (m("fresnel-blend"), "specular"),
        (m("lafortune"), "diffuse"),
        (m("ward"), "diffuse"),
        (m("ward"), "specular"),
        (m("ward"), "alpha"),
        (m("ward"), "alpha_x"),
        (m("ward"), "alpha_y"),
        (d("blinn"), "exponent"),
        (d("ashikhmin-shirley"), "exponent_x"),
        (d("ashikhmin-shirley"), "exponent_y"),
        (d("beckmann"), "alpha"),
        (d("beckmann"), "alpha_x"),
        (d("beckmann"), "alpha_y"),
        (d("ggx"), "alpha"),
        (d("ggx"), "alpha_x"),
        (d("ggx"), "alpha_y"),
        (f("conductor"), "eta"),
        (f("conductor"), "k"),
        (f("conductor"), "reflectance"),
        (f("dielectric"), "eta"),
        (f("schlick"), "r0"),
        (Owner::LafortuneLobe, "cx"),
        (Owner::LafortuneLobe, "cy"),
        (Owner::LafortuneLobe, "cz"),
        (Owner::LafortuneLobe, "exponent"),
        (Owner::MixComponent, "weight"),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use brdfkit::material::MaterialDesc;
    use serde_json::{Value, json};

    /// A description in which the field of `owner` is `v`, everything else valid.
    fn with(owner: &Owner, field: &str, v: Value) -> Value {
        let ggx = json!({"type":"ggx","alpha":0.2});
        let none = json!({"type":"none"});
        let mut m = match owner {
            Owner::Material(t) => match t.as_str() {
                "lambertian" => json!({"type":"lambertian","reflectance":0.5}),
                "oren-nayar" => json!({"type":"oren-nayar","reflectance":0.5,"sigma":10}),
                "phong" | "blinn-phong" => json!({"type":t,"diffuse":0.1,"specular":0.1,"exponent":10}),
                "microfacet" => json!({"type":"microfacet","distribution":ggx,"fresnel":none}),
                "rough-dielectric" => json!({"type":"rough-dielectric","eta":1.5,"distribution":ggx}),
                "fresnel-blend" => json!({"type":"fresnel-blend","diffuse":0.5,"specular":0.05,"distribution":ggx}),
                "lafortune" => json!({"type":"lafortune","diffuse":0.1,"lobes":[]}),
                "ward" => {
                    if field == "alpha" {
                        json!({"type":"ward","diffuse":0.1,"specular":0.1})
                    } else {
                        json!({"type":"ward","diffuse":0.1,"specular":0.1,"alpha_x":0.1,"alpha_y":0.1})
                    }
                }
                _ => unreachable!("{t}"),
            },
            Owner::Distribution(t) => {
                let d = match t.as_str() {
                    "blinn" => json!({"type":"blinn","exponent":10}),
                    "ashikhmin-shirley" => json!({"type":t,"exponent_x":10,"exponent_y":10}),
                    _ if field == "alpha" => json!({"type":t}),
                    _ => json!({"type":t,"alpha_x":0.1,"alpha_y":0.1}),
                };
                json!({"type":"microfacet","distribution":d,"fresnel":none})
            }
            Owner::Fresnel(t) => {
                let f = match t.as_str() {
                    "conductor" if field == "reflectance" => json!({"type":"conductor"}),
                    "conductor" => json!({"type":"conductor","eta":1.0,"k":1.0}),
                    "dielectric" => json!({"type":"dielectric","eta":1.5}),
                    _ => json!({"type":"schlick","r0":0.04}),
                };
                json!({"type":"microfacet","distribution":ggx,"fresnel":f})
            }
            Owner::LafortuneLobe => {
                json!({"type":"lafortune","diffuse":0.1,"lobes":[{"cx":-1,"cy":-1,"cz":1,"exponent":10}]})
            }
            Owner::MixComponent => {
                json!({"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":0.5}}]})
            }
        };
        let slot = match owner {
            Owner::Material(_) => &mut m,
            Owner::Distribution(_) => &mut m["distribution"],
            Owner::Fresnel(_) => &mut m["fresnel"],
            Owner::LafortuneLobe => &mut m["lobes"][0],
            Owner::MixComponent => &mut m["components"][0],
        };
        slot[field] = v;
        m
    }

    fn builds(v: Value) -> bool {
        MaterialDesc::from_value(v).and_then(|d| d.build()).is_ok()
    }

    #[test]
    fn field_ranges_match_the_schema() {
        for (owner, field) in all() {
            let s = lookup(&owner, field).unwrap();
            let rgb = |x: f64| json!([x, x, x]);
            for x in [s.lo, s.hi, 0.5 * (s.lo + s.hi)] {
                assert!(builds(with(&owner, field, json!(x))), "{owner:?}.{field} = {x} should build");
            }
            let step = |x: f64| 1e-9 * x.abs().max(1e-3);
            assert!(!builds(with(&owner, field, json!(s.lo - step(s.lo)))), "{owner:?}.{field} below {}", s.lo);
            assert!(!builds(with(&owner, field, json!(s.hi + step(s.hi)))), "{owner:?}.{field} above {}", s.hi);
            // A colour field takes a triple; a scalar field does not.
            assert_eq!(builds(with(&owner, field, rgb(s.lo))), s.rgb, "{owner:?}.{field}: rgb = {}", s.rgb);
        }
    }
}

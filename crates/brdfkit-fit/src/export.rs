//! Export of a material to other renderers: Mitsuba 3 (an XML `<bsdf>` element, or the Python
//! dict as JSON) and pbrt-v4 (`Material` statements).
//!
//! What each target has, and how brdfkit's models map onto it:
//!
//! | brdfkit | Mitsuba 3 | pbrt-v4 |
//! | --- | --- | --- |
//! | `lambertian` | `diffuse` | `diffuse` |
//! | `microfacet`, GGX or Beckmann, conductor Fresnel | `roughconductor` (`specular_reflectance` = reflectance) | `conductor` (GGX only, reflectance 1 only) |
//! | `microfacet`, dielectric Fresnel eta | `roughconductor` with eta, k = 0 (the conductor formula with k = 0 is the dielectric one) | `conductor`, eta, k = 0 |
//! | `specular-reflection`, conductor or dielectric Fresnel | `conductor` | `conductor`, roughness 0 |
//! | `dielectric` | `dielectric` (ext_ior 1) | `dielectric` |
//! | `rough-dielectric` | `roughdielectric` | `dielectric` with roughness (GGX only) |
//! | `mix` of components w_i f_i | nested `blendbsdf`: w1 A + w2 B = (w1 + w2) ((1 - t) A + t B), t = w2 / (w1 + w2), the factor w1 + w2 folded into the reflectances (as unbounded `srgb` textures where a channel exceeds 1) | `mix` with `amount` t, where the reflectances can absorb the factors (pbrt's reflectances are at most 1, its conductors have no scale) |
//!
//! Masking: Mitsuba 3's microfacet models use the separable Smith term G1(wo) G1(wi), brdfkit's
//! `smith`; pbrt-v4's use the height-correlated one, brdfkit's `smith-correlated`. Mitsuba's
//! Beckmann G1 is Walter et al.'s rational approximation of brdfkit's exact form (within 0.4%).
//! Directions: brdfkit's x axis (alpha_x) is Mitsuba's alpha_u and pbrt's uroughness; Mitsuba's
//! `eval` includes the cosine, f = eval / |cos theta_i|. Anything else (other models, v-groove
//! masking, Schlick or no Fresnel, colour mix weights) is an error naming the model and target.

use crate::FitError;
use brdfkit::material::MaterialDesc;
use serde_json::{Value, json};
use std::path::Path;

/// An export target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    Mitsuba,
    MitsubaDict,
    PbrtV4,
}

impl Target {
    pub const NAMES: &'static [&'static str] = &["mitsuba", "mitsuba-dict", "pbrt-v4"];
    pub fn from_name(s: &str) -> Option<Target> {
        match s {
            "mitsuba" => Some(Target::Mitsuba),
            "mitsuba-dict" => Some(Target::MitsubaDict),
            "pbrt-v4" => Some(Target::PbrtV4),
            _ => None,
        }
    }
    fn label(self) -> &'static str {
        match self {
            Target::Mitsuba | Target::MitsubaDict => "Mitsuba 3",
            Target::PbrtV4 => "pbrt-v4",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Dist {
    Ggx,
    Beckmann,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Rough {
    dist: Dist,
    ax: f64,
    ay: f64,
    correlated: bool,
}

/// The renderer-neutral form of an exportable material.
#[derive(Clone, Debug, PartialEq)]
enum Node {
    Diffuse {
        reflectance: [f64; 3],
    },
    Conductor {
        eta: [f64; 3],
        k: [f64; 3],
        rough: Option<Rough>,
        scale: [f64; 3],
    },
    Dielectric {
        eta: f64,
        rough: Option<Rough>,
        scale: f64,
    },
    /// (1 - t) a + t b.
    Blend {
        t: f64,
        a: Box<Node>,
        b: Box<Node>,
    },
}

fn lacks(target: Target, what: &str) -> FitError {
    FitError::new(format!("{} has no {what}: this material cannot be exported to it", target.label()))
}

fn rgb(v: &Value) -> Option<[f64; 3]> {
    match v {
        Value::Array(a) if a.len() == 3 => Some([a[0].as_f64()?, a[1].as_f64()?, a[2].as_f64()?]),
        v => v.as_f64().map(|x| [x; 3]),
    }
}

fn spectral(v: &Value, base: Option<&Path>) -> Result<[f64; 3], FitError> {
    if let Some(c) = rgb(v) {
        return Ok(c);
    }
    let f = v.as_str().ok_or_else(|| FitError::new("expected a number, a triple or an .spd file"))?;
    let p = match base {
        Some(b) if Path::new(f).is_relative() => b.join(f),
        _ => Path::new(f).to_path_buf(),
    };
    let s = brdfkit::spectrum::sampled::SampledSpectrum::from_spd_file(&p).map_err(|e| FitError::new(e.to_string()))?;
    Ok(s.to_rgb().0)
}

fn rough_of(d: &Value, masking: Option<&str>, target: Target) -> Result<Rough, FitError> {
    let dist = match d["type"].as_str() {
        Some("ggx") => Dist::Ggx,
        Some("beckmann") => Dist::Beckmann,
        Some(t) => return Err(lacks(target, &format!("{t} microfacet distribution"))),
        None => return Err(FitError::new("distribution without a type")),
    };
    let (ax, ay) = match (d["alpha"].as_f64(), d["alpha_x"].as_f64(), d["alpha_y"].as_f64()) {
        (Some(a), _, _) => (a, a),
        (None, Some(x), Some(y)) => (x, y),
        _ => return Err(FitError::new("distribution without alpha")),
    };
    let correlated = match masking.unwrap_or("smith") {
        "smith" => false,
        "smith-correlated" => true,
        m => return Err(lacks(target, &format!("{m} masking"))),
    };
    match (target, correlated) {
        (Target::Mitsuba | Target::MitsubaDict, true) => {
            return Err(lacks(
                target,
                "height-correlated Smith masking (its microfacet models use the separable form, brdfkit's \"smith\")",
            ));
        }
        (Target::PbrtV4, false) => {
            return Err(lacks(
                target,
                "separable Smith masking (its microfacet models use the height-correlated form, brdfkit's \"smith-correlated\")",
            ));
        }
        _ => {}
    }
    if target == Target::PbrtV4 && dist == Dist::Beckmann {
        return Err(lacks(target, "Beckmann distribution (its microfacet models are Trowbridge-Reitz, GGX)"));
    }
    Ok(Rough { dist, ax, ay, correlated })
}

/// eta and k of a conductor or dielectric Fresnel description.
fn fresnel_of(f: &Value, base: Option<&Path>, target: Target) -> Result<([f64; 3], [f64; 3]), FitError> {
    match f["type"].as_str() {
        Some("conductor") => {
            if let Some(m) = f["material"].as_str() {
                let (e, k) = brdfkit::fresnel::conductor_preset(m)
                    .ok_or_else(|| FitError::new(format!("unknown conductor `{m}`")))?;
                return Ok((e.0, k.0));
            }
            if let Some(r) = rgb(&f["reflectance"]) {
                let k = brdfkit::fresnel::approx_k(brdfkit::Rgb(r));
                return Ok(([1.0; 3], k.0));
            }
            Ok((spectral(&f["eta"], base)?, spectral(&f["k"], base)?))
        }
        Some("dielectric") => {
            let eta = eta_of(&f["eta"])?;
            Ok(([eta; 3], [0.0; 3]))
        }
        Some("schlick") => Err(lacks(target, "Schlick Fresnel term on a conductor")),
        Some("none") => Err(lacks(target, "Fresnel-free (F = 1) microfacet reflection")),
        _ => Err(FitError::new("unknown Fresnel term")),
    }
}

fn eta_of(v: &Value) -> Result<f64, FitError> {
    match v {
        Value::String(s) => brdfkit::fresnel::ior_preset(s)
            .ok_or_else(|| FitError::new(format!("unknown index-of-refraction preset `{s}`"))),
        v => v.as_f64().ok_or_else(|| FitError::new("eta must be a number")),
    }
}

fn to_node(v: &Value, base: Option<&Path>, target: Target) -> Result<Node, FitError> {
    let t = v["type"].as_str().unwrap_or_default();
    Ok(match t {
        "lambertian" => Node::Diffuse { reflectance: rgb(&v["reflectance"]).unwrap_or([0.0; 3]) },
        "microfacet" => {
            let rough = rough_of(&v["distribution"], v["masking"].as_str(), target)?;
            let (eta, k) = fresnel_of(&v["fresnel"], base, target)?;
            Node::Conductor { eta, k, rough: Some(rough), scale: rgb(&v["reflectance"]).unwrap_or([1.0; 3]) }
        }
        "specular-reflection" => {
            let (eta, k) = fresnel_of(&v["fresnel"], base, target)?;
            Node::Conductor { eta, k, rough: None, scale: rgb(&v["reflectance"]).unwrap_or([1.0; 3]) }
        }
        "dielectric" => Node::Dielectric { eta: eta_of(&v["eta"])?, rough: None, scale: 1.0 },
        "rough-dielectric" => Node::Dielectric {
            eta: eta_of(&v["eta"])?,
            rough: Some(rough_of(&v["distribution"], v["masking"].as_str(), target)?),
            scale: 1.0,
        },
        "mix" => {
            let cs = v["components"].as_array().cloned().unwrap_or_default();
            let mut parts = Vec::new();
            for c in &cs {
                let w = rgb(&c["weight"]).unwrap_or([0.0; 3]);
                if !(w[0] == w[1] && w[1] == w[2]) {
                    return Err(lacks(target, "blend with a colour weight (mix weights must be grey)"));
                }
                parts.push((w[0], to_node(&c["bsdf"], base, target)?));
            }
            sum(parts, target)?
        }
        other => return Err(lacks(target, &format!("{other} model"))),
    })
}

/// The sum of weighted nodes as nested blends.
fn sum(mut parts: Vec<(f64, Node)>, target: Target) -> Result<Node, FitError> {
    parts.retain(|(w, _)| *w > 0.0);
    match parts.len() {
        0 => Ok(Node::Diffuse { reflectance: [0.0; 3] }),
        1 => {
            let (w, n) = parts.pop().expect("one part");
            scale(n, w, target)
        }
        _ => {
            let (w1, a) = parts.remove(0);
            let w2: f64 = parts.iter().map(|p| p.0).sum();
            let b = if parts.len() == 1 {
                parts.pop().expect("one part").1
            } else {
                sum(parts.into_iter().map(|(w, n)| (w / w2, n)).collect(), target)?
            };
            blend(w1, a, w2, b, target)
        }
    }
}

/// w1 a + w2 b as a blend.
fn blend(w1: f64, a: Node, w2: f64, b: Node, target: Target) -> Result<Node, FitError> {
    match target {
        Target::Mitsuba | Target::MitsubaDict => {
            let s = w1 + w2;
            Ok(Node::Blend { t: w2 / s, a: Box::new(scale(a, s, target)?), b: Box::new(scale(b, s, target)?) })
        }
        Target::PbrtV4 => {
            // (1 - t) a' + t b' with a' = a w1 / (1 - t), b' = b w2 / t: a diffuse reflectance may
            // grow up to 1; anything else must keep its scale, which fixes t.
            let fixed =
                |n: &Node, w: f64| -> Option<f64> { if matches!(n, Node::Diffuse { .. }) { None } else { Some(w) } };
            let t = match (fixed(&a, w1), fixed(&b, w2)) {
                (None, None) => w2 / (w1 + w2),
                (None, Some(w)) => w,
                (Some(w), None) => 1.0 - w,
                (Some(x), Some(y)) if (x + y - 1.0).abs() < 1e-12 => y,
                _ => {
                    return Err(FitError::new(format!(
                        "pbrt-v4 cannot export this mix: its mix material blends two materials with weights summing to 1, and the weights here are {w1} and {w2}"
                    )));
                }
            };
            if !(t > 0.0 && t < 1.0) {
                return Err(FitError::new(format!(
                    "pbrt-v4 cannot export this mix: its mix material blends two materials with weights summing to 1, and the weights here are {w1} and {w2}"
                )));
            }
            Ok(Node::Blend {
                t,
                a: Box::new(scale(a, w1 / (1.0 - t), target)?),
                b: Box::new(scale(b, w2 / t, target)?),
            })
        }
    }
}

fn scale(n: Node, s: f64, target: Target) -> Result<Node, FitError> {
    if (s - 1.0).abs() < 1e-12 {
        return Ok(n);
    }
    Ok(match n {
        Node::Diffuse { reflectance } => {
            let r = reflectance.map(|c| c * s);
            if target == Target::PbrtV4 && r.iter().any(|c| *c > 1.0) {
                return Err(FitError::new(format!(
                    "pbrt-v4 cannot export this mix: a diffuse reflectance would exceed 1 ({:.4})",
                    r.iter().copied().fold(0.0, f64::max)
                )));
            }
            Node::Diffuse { reflectance: r }
        }
        Node::Conductor { eta, k, rough, scale } => {
            if target == Target::PbrtV4 {
                return Err(lacks(target, "reflectance scale on a conductor"));
            }
            Node::Conductor { eta, k, rough, scale: scale.map(|c| c * s) }
        }
        Node::Dielectric { eta, rough, scale } => {
            if target == Target::PbrtV4 {
                return Err(lacks(target, "reflectance scale on a dielectric"));
            }
            Node::Dielectric { eta, rough, scale: scale * s }
        }
        Node::Blend { t, a, b } => {
            Node::Blend { t, a: Box::new(scale(*a, s, target)?), b: Box::new(scale(*b, s, target)?) }
        }
    })
}

/// Export a material description (relative paths resolved against `base`).
pub fn export(desc: &Value, base: Option<&Path>, target: Target) -> Result<String, FitError> {
    let d = MaterialDesc::from_value(desc.clone()).map_err(|e| FitError::new(e.to_string()))?;
    // What the target cannot express (a measured table, a model it lacks) is said first, before
    // the description's files are read.
    let node = to_node(&d.to_value(), base, target)?;
    d.build_with_base(base).map_err(|e| FitError::new(e.to_string()))?;
    if target == Target::PbrtV4 {
        pbrt_check(&node)?;
    }
    Ok(match target {
        Target::Mitsuba => {
            let mut s = String::new();
            mitsuba_xml(&node, 0, true, &mut s);
            s
        }
        Target::MitsubaDict => serde_json::to_string_pretty(&mitsuba_dict(&node)).unwrap_or_default() + "\n",
        Target::PbrtV4 => pbrt(&node),
    })
}

/// pbrt-v4's conductors and dielectrics have no reflectance scale.
fn pbrt_check(n: &Node) -> Result<(), FitError> {
    match n {
        Node::Conductor { scale, .. } if scale.iter().any(|c| (c - 1.0).abs() > 1e-12) => Err(lacks(
            Target::PbrtV4,
            &format!("reflectance scale on a conductor (reflectance {scale:?}; fit with reflectance 1)"),
        )),
        Node::Dielectric { scale, .. } if (scale - 1.0).abs() > 1e-12 => {
            Err(lacks(Target::PbrtV4, "reflectance scale on a dielectric"))
        }
        Node::Blend { a, b, .. } => {
            pbrt_check(a)?;
            pbrt_check(b)
        }
        _ => Ok(()),
    }
}

fn num(x: f64) -> String {
    // Shortest representation that reads back to the same f64.
    let s = format!("{x}");
    if s.contains('e') || s.contains('.') { s } else { format!("{s}.0") }
}

fn triple(c: [f64; 3]) -> String {
    format!("{}, {}, {}", num(c[0]), num(c[1]), num(c[2]))
}

fn xml_rgb(name: &str, c: [f64; 3], bounded: bool, ind: &str, out: &mut String) {
    if bounded && c.iter().any(|v| *v > 1.0) {
        out.push_str(&format!(
            "{ind}<texture type=\"srgb\" name=\"{name}\">\n{ind}    <rgb name=\"color\" value=\"{}\"/>\n{ind}    <boolean name=\"unbounded\" value=\"true\"/>\n{ind}</texture>\n",
            triple(c)
        ));
    } else {
        out.push_str(&format!("{ind}<rgb name=\"{name}\" value=\"{}\"/>\n", triple(c)));
    }
}

fn xml_rough(r: &Rough, ind: &str, out: &mut String) {
    let d = if r.dist == Dist::Ggx { "ggx" } else { "beckmann" };
    out.push_str(&format!("{ind}<string name=\"distribution\" value=\"{d}\"/>\n"));
    if r.ax == r.ay {
        out.push_str(&format!("{ind}<float name=\"alpha\" value=\"{}\"/>\n", num(r.ax)));
    } else {
        out.push_str(&format!("{ind}<float name=\"alpha_u\" value=\"{}\"/>\n", num(r.ax)));
        out.push_str(&format!("{ind}<float name=\"alpha_v\" value=\"{}\"/>\n", num(r.ay)));
    }
}

fn mitsuba_xml(n: &Node, depth: usize, root: bool, out: &mut String) {
    let ind = "    ".repeat(depth);
    let inner = "    ".repeat(depth + 1);
    let version = if root { " version=\"3.0.0\"" } else { "" };
    let id = if root { " id=\"fitted\"" } else { "" };
    let open = |ty: &str| format!("{ind}<bsdf{version} type=\"{ty}\"{id}>\n");
    match n {
        Node::Diffuse { reflectance } => {
            out.push_str(&open("diffuse"));
            xml_rgb("reflectance", *reflectance, true, &inner, out);
        }
        Node::Conductor { eta, k, rough, scale } => {
            out.push_str(&open(if rough.is_some() { "roughconductor" } else { "conductor" }));
            if let Some(r) = rough {
                xml_rough(r, &inner, out);
            }
            xml_rgb("eta", *eta, false, &inner, out);
            xml_rgb("k", *k, false, &inner, out);
            xml_rgb("specular_reflectance", *scale, true, &inner, out);
        }
        Node::Dielectric { eta, rough, scale } => {
            out.push_str(&open(if rough.is_some() { "roughdielectric" } else { "dielectric" }));
            if let Some(r) = rough {
                xml_rough(r, &inner, out);
            }
            out.push_str(&format!("{inner}<float name=\"int_ior\" value=\"{}\"/>\n", num(*eta)));
            out.push_str(&format!("{inner}<float name=\"ext_ior\" value=\"1.0\"/>\n"));
            if *scale != 1.0 {
                xml_rgb("specular_reflectance", [*scale; 3], true, &inner, out);
                xml_rgb("specular_transmittance", [*scale; 3], true, &inner, out);
            }
        }
        Node::Blend { t, a, b } => {
            out.push_str(&open("blendbsdf"));
            out.push_str(&format!("{inner}<float name=\"weight\" value=\"{}\"/>\n", num(*t)));
            mitsuba_xml(a, depth + 1, false, out);
            mitsuba_xml(b, depth + 1, false, out);
        }
    }
    out.push_str(&format!("{ind}</bsdf>\n"));
}

fn dict_rgb(c: [f64; 3], bounded: bool) -> Value {
    if bounded && c.iter().any(|v| *v > 1.0) {
        json!({"type": "srgb", "color": c, "unbounded": true})
    } else {
        json!({"type": "rgb", "value": c})
    }
}

fn dict_rough(r: &Rough, d: &mut serde_json::Map<String, Value>) {
    d.insert("distribution".into(), json!(if r.dist == Dist::Ggx { "ggx" } else { "beckmann" }));
    if r.ax == r.ay {
        d.insert("alpha".into(), json!(r.ax));
    } else {
        d.insert("alpha_u".into(), json!(r.ax));
        d.insert("alpha_v".into(), json!(r.ay));
    }
}

fn mitsuba_dict(n: &Node) -> Value {
    let mut d = serde_json::Map::new();
    match n {
        Node::Diffuse { reflectance } => {
            d.insert("type".into(), json!("diffuse"));
            d.insert("reflectance".into(), dict_rgb(*reflectance, true));
        }
        Node::Conductor { eta, k, rough, scale } => {
            d.insert("type".into(), json!(if rough.is_some() { "roughconductor" } else { "conductor" }));
            if let Some(r) = rough {
                dict_rough(r, &mut d);
            }
            d.insert("eta".into(), dict_rgb(*eta, false));
            d.insert("k".into(), dict_rgb(*k, false));
            d.insert("specular_reflectance".into(), dict_rgb(*scale, true));
        }
        Node::Dielectric { eta, rough, scale } => {
            d.insert("type".into(), json!(if rough.is_some() { "roughdielectric" } else { "dielectric" }));
            if let Some(r) = rough {
                dict_rough(r, &mut d);
            }
            d.insert("int_ior".into(), json!(eta));
            d.insert("ext_ior".into(), json!(1.0));
            if *scale != 1.0 {
                d.insert("specular_reflectance".into(), dict_rgb([*scale; 3], true));
                d.insert("specular_transmittance".into(), dict_rgb([*scale; 3], true));
            }
        }
        Node::Blend { t, a, b } => {
            d.insert("type".into(), json!("blendbsdf"));
            d.insert("weight".into(), json!(t));
            d.insert("a".into(), mitsuba_dict(a));
            d.insert("b".into(), mitsuba_dict(b));
        }
    }
    Value::Object(d)
}

fn pbrt_rgb(c: [f64; 3]) -> String {
    format!("[ {} {} {} ]", num(c[0]), num(c[1]), num(c[2]))
}

fn pbrt_rough(r: &Option<Rough>, out: &mut Vec<String>) {
    let (ax, ay) = r.map(|r| (r.ax, r.ay)).unwrap_or((0.0, 0.0));
    out.push(format!("\"float uroughness\" {}", num(ax)));
    out.push(format!("\"float vroughness\" {}", num(ay)));
    out.push("\"bool remaproughness\" false".into());
}

/// pbrt-v4 parameters of a non-blend node: (type, parameter lines).
fn pbrt_params(n: &Node) -> (&'static str, Vec<String>) {
    let mut p = Vec::new();
    match n {
        Node::Diffuse { reflectance } => {
            p.push(format!("\"rgb reflectance\" {}", pbrt_rgb(*reflectance)));
            ("diffuse", p)
        }
        Node::Conductor { eta, k, rough, .. } => {
            p.push(format!("\"rgb eta\" {}", pbrt_rgb(*eta)));
            p.push(format!("\"rgb k\" {}", pbrt_rgb(*k)));
            pbrt_rough(rough, &mut p);
            ("conductor", p)
        }
        Node::Dielectric { eta, rough, .. } => {
            p.push(format!("\"float eta\" {}", num(*eta)));
            pbrt_rough(rough, &mut p);
            ("dielectric", p)
        }
        Node::Blend { .. } => unreachable!("blends are named materials"),
    }
}

fn pbrt_named(n: &Node, name: &str, out: &mut String) {
    match n {
        Node::Blend { t, a, b } => {
            let (na, nb) = (format!("{name}-a"), format!("{name}-b"));
            pbrt_named(a, &na, out);
            pbrt_named(b, &nb, out);
            out.push_str(&format!(
                "MakeNamedMaterial \"{name}\"\n    \"string type\" \"mix\"\n    \"string materials\" [ \"{na}\" \"{nb}\" ]\n    \"float amount\" {}\n",
                num(*t)
            ));
        }
        n => {
            let (ty, p) = pbrt_params(n);
            out.push_str(&format!("MakeNamedMaterial \"{name}\"\n    \"string type\" \"{ty}\"\n"));
            for l in p {
                out.push_str(&format!("    {l}\n"));
            }
        }
    }
}

fn pbrt(n: &Node) -> String {
    let mut out = String::from("# pbrt-v4 material exported by brdfkit\n");
    match n {
        Node::Blend { t, a, b } => {
            pbrt_named(a, "fitted-a", &mut out);
            pbrt_named(b, "fitted-b", &mut out);
            out.push_str(&format!(
                "Material \"mix\"\n    \"string materials\" [ \"fitted-a\" \"fitted-b\" ]\n    \"float amount\" {}\n",
                num(*t)
            ));
        }
        n => {
            let (ty, p) = pbrt_params(n);
            out.push_str(&format!("Material \"{ty}\"\n"));
            for l in p {
                out.push_str(&format!("    {l}\n"));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ex(v: &str, t: Target) -> Result<String, FitError> {
        export(&serde_json::from_str(v).unwrap(), None, t)
    }

    #[test]
    fn a_lambertian_plus_ggx_mix_becomes_a_blend_with_folded_weights() {
        let m = r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":[0.2,0.3,0.4]}},{"weight":1,"bsdf":{"type":"microfacet","reflectance":0.7,"distribution":{"type":"ggx","alpha":0.1},"fresnel":{"type":"dielectric","eta":1.5}}}]}"#;
        let x = ex(m, Target::Mitsuba).unwrap();
        assert!(x.starts_with("<bsdf version=\"3.0.0\" type=\"blendbsdf\" id=\"fitted\">"), "{x}");
        assert!(x.contains("<float name=\"weight\" value=\"0.5\"/>"));
        assert!(x.contains("<rgb name=\"reflectance\" value=\"0.4, 0.6, 0.8\"/>"), "{x}");
        assert!(x.contains("<texture type=\"srgb\" name=\"specular_reflectance\">"), "1.4 > 1: {x}");
        assert!(x.contains("<rgb name=\"k\" value=\"0.0, 0.0, 0.0\"/>"));
        let d: Value = serde_json::from_str(&ex(m, Target::MitsubaDict).unwrap()).unwrap();
        assert_eq!(d["type"], "blendbsdf");
        assert_eq!(d["b"]["specular_reflectance"]["unbounded"], true);
        let e = ex(m, Target::PbrtV4).unwrap_err().0;
        assert!(e.contains("pbrt-v4"), "{e}");
    }

    #[test]
    fn what_a_target_lacks_is_one_line_naming_it() {
        let e = ex(r#"{"type":"oren-nayar","reflectance":0.5,"sigma":20}"#, Target::Mitsuba).unwrap_err().0;
        assert_eq!(e, "Mitsuba 3 has no oren-nayar model: this material cannot be exported to it");
        let e = ex(
            r#"{"type":"microfacet","distribution":{"type":"beckmann","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#,
            Target::PbrtV4,
        )
        .unwrap_err()
        .0;
        assert!(e.contains("pbrt-v4 has no"), "{e}");
        let e = ex(
            r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"},"masking":"smith-correlated"}"#,
            Target::Mitsuba,
        )
        .unwrap_err()
        .0;
        assert!(e.contains("height-correlated"), "{e}");
    }

    #[test]
    fn pbrt_takes_correlated_ggx_conductors_diffuse_and_glass() {
        let p = ex(
            r#"{"type":"microfacet","distribution":{"type":"ggx","alpha_x":0.1,"alpha_y":0.3},"fresnel":{"type":"conductor","eta":[0.2,0.9,1.1],"k":[3.9,2.4,2.1]},"masking":"smith-correlated"}"#,
            Target::PbrtV4,
        )
        .unwrap();
        assert!(
            p.contains("Material \"conductor\"")
                && p.contains("\"float uroughness\" 0.1")
                && p.contains("\"float vroughness\" 0.3"),
            "{p}"
        );
        let p = ex(
            r#"{"type":"mix","components":[{"weight":0.5,"bsdf":{"type":"lambertian","reflectance":0.4}},{"weight":0.5,"bsdf":{"type":"dielectric","eta":1.5}}]}"#,
            Target::PbrtV4,
        )
        .unwrap();
        assert!(
            p.contains("Material \"mix\"")
                && p.contains("\"float amount\" 0.5")
                && p.contains("\"rgb reflectance\" [ 0.4 0.4 0.4 ]"),
            "{p}"
        );
    }
}

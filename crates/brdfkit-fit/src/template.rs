//! Templates: material descriptions in which the numbers to fit are marked, and the mapping
//! between a parameter vector and a complete description.
//!
//! A template is a description in the usual schema in which a number is written `"?"` (fit it
//! within the field's whole range) or `{"fit": [lo, hi]}` (fit it within those bounds, which must
//! lie inside the range). A marked colour field is fitted per channel: three parameters. All
//! other fields stay as written.

use crate::FitError;
use crate::fields::{self, FieldSpec, Kind, Owner};
use brdfkit::material::MaterialDesc;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// One marked field of a template.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// The field's path, as error messages of the schema spell it (`components[1].bsdf.distribution.alpha`).
    pub path: String,
    /// Where it is in the JSON tree.
    pub(crate) pointer: Vec<Step>,
    pub spec: FieldSpec,
    /// The bounds of the fit (the whole range for `"?"`).
    pub lo: f64,
    pub hi: f64,
}

impl Field {
    /// Parameters the field contributes: 3 for a colour, 1 for a number.
    pub fn len(&self) -> usize {
        if self.spec.rgb { 3 } else { 1 }
    }
    pub fn is_empty(&self) -> bool {
        false
    }
    /// The short name (last path element).
    pub fn name(&self) -> &str {
        self.path.rsplit('.').next().unwrap_or(&self.path)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Step {
    Key(String),
    Index(usize),
}

/// A parsed template.
#[derive(Clone, Debug)]
pub struct Template {
    /// The built-in name, or `custom`.
    pub name: String,
    /// The description with every marked field replaced by a valid placeholder.
    base: Value,
    /// Folder against which relative paths of the description resolve.
    pub base_dir: Option<PathBuf>,
    pub fields: Vec<Field>,
}

/// The built-in templates: (name, what it is, the template).
pub const BUILTIN: &[(&str, &str, &str)] = &[
    ("lambertian", "Lambert: reflectance per channel", r#"{"type":"lambertian","reflectance":{"fit":[0,1]}}"#),
    (
        "oren-nayar",
        "Oren-Nayar rough diffuse: reflectance per channel, sigma",
        r#"{"type":"oren-nayar","reflectance":{"fit":[0,1]},"sigma":"?"}"#,
    ),
    (
        "blinn-phong",
        "normalised Blinn-Phong: diffuse, specular per channel, exponent",
        r#"{"type":"blinn-phong","diffuse":{"fit":[0,1]},"specular":{"fit":[0,1]},"exponent":{"fit":[0,100000]},"normalized":true}"#,
    ),
    (
        "ward",
        "isotropic Ward: diffuse, specular per channel, alpha",
        r#"{"type":"ward","diffuse":{"fit":[0,1]},"specular":{"fit":[0,1]},"alpha":{"fit":[0.001,1]}}"#,
    ),
    (
        "lafortune",
        "Lafortune, diffuse and two lobes, every coefficient per channel",
        r#"{"type":"lafortune","diffuse":{"fit":[0,1]},"lobes":[{"cx":{"fit":[-5,0]},"cy":{"fit":[-5,0]},"cz":{"fit":[0,5]},"exponent":{"fit":[0,10000]}},{"cx":{"fit":[-5,5]},"cy":{"fit":[-5,5]},"cz":{"fit":[0,5]},"exponent":{"fit":[0,10000]}}]}"#,
    ),
    (
        "cook-torrance",
        "Lambertian + Cook-Torrance lobe (Beckmann, v-groove masking, dielectric Fresnel eta)",
        r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":{"fit":[0,1]}}},{"weight":1,"bsdf":{"type":"microfacet","reflectance":{"fit":[0,1]},"distribution":{"type":"beckmann","alpha":{"fit":[0.001,2]}},"masking":"v-groove","fresnel":{"type":"dielectric","eta":{"fit":[1.001,20]}}}}]}"#,
    ),
    (
        "ashikhmin-shirley",
        "Ashikhmin-Shirley 2000 (fresnel-blend: coupled diffuse, Schlick R0 per channel, exponents x and y)",
        r#"{"type":"fresnel-blend","diffuse":{"fit":[0,1]},"specular":"?","distribution":{"type":"ashikhmin-shirley","exponent_x":{"fit":[0,100000]},"exponent_y":{"fit":[0,100000]}}}"#,
    ),
    (
        "ggx",
        "Lambertian + GGX lobe (Smith masking, dielectric Fresnel eta)",
        r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":{"fit":[0,1]}}},{"weight":1,"bsdf":{"type":"microfacet","reflectance":{"fit":[0,1]},"distribution":{"type":"ggx","alpha":{"fit":[0.001,2]}},"fresnel":{"type":"dielectric","eta":{"fit":[1.001,20]}}}}]}"#,
    ),
    (
        "beckmann",
        "Lambertian + Beckmann lobe (Smith masking, dielectric Fresnel eta)",
        r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":{"fit":[0,1]}}},{"weight":1,"bsdf":{"type":"microfacet","reflectance":{"fit":[0,1]},"distribution":{"type":"beckmann","alpha":{"fit":[0.001,2]}},"fresnel":{"type":"dielectric","eta":{"fit":[1.001,20]}}}}]}"#,
    ),
    (
        "ggx-conductor",
        "Lambertian + GGX conductor lobe (Smith masking, eta and k per channel)",
        r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":{"fit":[0,1]}}},{"weight":1,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":{"fit":[0.001,2]}},"fresnel":{"type":"conductor","eta":{"fit":[0.01,10]},"k":{"fit":[0,20]}}}}]}"#,
    ),
];

/// The names of the built-in templates, in `BUILTIN` order.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|b| b.0).collect()
}

impl Template {
    /// A built-in template by name.
    pub fn builtin(name: &str) -> Option<Template> {
        let (n, _, json) = BUILTIN.iter().find(|b| b.0 == name)?;
        let v: Value = serde_json::from_str(json).ok()?;
        let mut t = Template::from_value(v, None).ok()?;
        t.name = n.to_string();
        Some(t)
    }

    /// A template from the command line: the name of a built-in template, inline JSON, or a
    /// `.json` file.
    pub fn load(arg: &str) -> Result<Template, FitError> {
        if let Some(t) = Template::builtin(arg) {
            return Ok(t);
        }
        let trimmed = arg.trim_start();
        let (v, base, source) = if trimmed.starts_with('{') {
            let v: Value = serde_json::from_str(trimmed)
                .map_err(|e| FitError::new(format!("template: invalid JSON (in inline JSON): {e}")))?;
            (v, None, "inline JSON".to_string())
        } else {
            let p = Path::new(arg);
            if p.extension().and_then(|e| e.to_str()).map(|e| e.eq_ignore_ascii_case("json")) != Some(true) {
                return Err(FitError::new(format!(
                    "--model '{arg}' is neither a built-in template ({}) nor a .json file nor inline JSON",
                    builtin_names().join(", ")
                )));
            }
            let text = std::fs::read_to_string(p).map_err(|e| {
                FitError::new(format!(
                    "cannot read template file '{}': {}",
                    p.display(),
                    brdfkit::material::io_reason(&e)
                ))
            })?;
            let v: Value = serde_json::from_str(&text)
                .map_err(|e| FitError::new(format!("template: invalid JSON (in {}): {e}", p.display())))?;
            let dir = p.parent().map(|d| if d.as_os_str().is_empty() { PathBuf::from(".") } else { d.to_path_buf() });
            (v, dir, p.display().to_string())
        };
        Template::from_value(v, base).map_err(|e| FitError::new(format!("{} (in template {source})", e.0)))
    }

    /// Parse a template from its JSON tree; `base_dir` resolves relative paths.
    pub fn from_value(mut v: Value, base_dir: Option<PathBuf>) -> Result<Template, FitError> {
        let mut fields = Vec::new();
        walk(&mut v, "", &mut Vec::new(), None, None, &mut fields)?;
        if fields.is_empty() {
            return Err(FitError::new(
                "the template has nothing to fit: write a number to fit as \"?\" or {\"fit\":[lo,hi]}",
            ));
        }
        let t = Template { name: "custom".into(), base: v, base_dir, fields };
        // The placeholders (each field at its start centre) must give a valid material, which
        // also rejects templates that are invalid apart from their marks.
        let x = t.centre();
        let m = t.material(&x);
        let desc = MaterialDesc::from_value(m).map_err(|e| FitError::new(format!("template: {e}")))?;
        if let Some(bad) = unfittable(&desc.to_value()) {
            return Err(FitError::new(bad));
        }
        desc.build_with_base(t.base_dir.as_deref()).map_err(|e| FitError::new(format!("template: {e}")))?;
        Ok(t)
    }

    /// Number of parameters.
    pub fn n_params(&self) -> usize {
        self.fields.iter().map(Field::len).sum()
    }

    /// Whether any fitted parameter is shared by the channels (a number rather than a colour):
    /// then the channels are fitted together, else each channel alone.
    pub fn has_shared(&self) -> bool {
        self.fields.iter().any(|f| !f.spec.rgb)
    }

    /// The bounds of each parameter, in parameter order.
    pub fn bounds(&self) -> Vec<(f64, f64)> {
        self.fields.iter().flat_map(|f| std::iter::repeat_n((f.lo, f.hi), f.len())).collect()
    }

    /// The channel of each parameter (None for a number shared by the channels).
    pub fn channels(&self) -> Vec<Option<usize>> {
        self.fields.iter().flat_map(|f| if f.spec.rgb { vec![Some(0), Some(1), Some(2)] } else { vec![None] }).collect()
    }

    /// The field index of each parameter.
    pub fn field_of_param(&self) -> Vec<usize> {
        self.fields.iter().enumerate().flat_map(|(i, f)| std::iter::repeat_n(i, f.len())).collect()
    }

    /// The complete description for a parameter vector (colours as triples).
    pub fn material(&self, x: &[f64]) -> Value {
        let mut v = self.base.clone();
        let mut k = 0;
        for f in &self.fields {
            let val = if f.spec.rgb {
                k += 3;
                json!([x[k - 3], x[k - 2], x[k - 1]])
            } else {
                k += 1;
                json!(x[k - 1])
            };
            *slot(&mut v, &f.pointer) = val;
        }
        v
    }

    /// The description for one channel's parameters in a fit of that channel alone (every
    /// field is a colour): each fitted colour is grey at the channel's value, so that the
    /// channel's output is the material's for those values.
    pub fn material_grey(&self, xc: &[f64]) -> Value {
        let mut v = self.base.clone();
        for (f, x) in self.fields.iter().zip(xc) {
            *slot(&mut v, &f.pointer) = json!(x);
        }
        v
    }

    /// Start-range centre of every parameter (see [`start_range`]).
    pub fn centre(&self) -> Vec<f64> {
        let mut x = Vec::new();
        for f in &self.fields {
            let (a, b, log) = start_range(f);
            let c = if log { (a * b).sqrt() } else { 0.5 * (a + b) };
            x.extend(std::iter::repeat_n(c, f.len()));
        }
        x
    }

    /// A point of the start box: `u[i]` in [0, 1] for field i (the same value for the three
    /// channels of a colour).
    pub fn start_point(&self, u: &[f64]) -> Vec<f64> {
        let mut x = Vec::new();
        for (f, &t) in self.fields.iter().zip(u) {
            let (a, b, log) = start_range(f);
            let v = if log { a * (b / a).powf(t) } else { a + (b - a) * t };
            x.extend(std::iter::repeat_n(v, f.len()));
        }
        x
    }
}

/// Where starts are drawn for a field: a typical interval of its kind, within its bounds, and
/// whether it is spread logarithmically.
pub fn start_range(f: &Field) -> (f64, f64, bool) {
    let (typ_lo, typ_hi, log): (f64, f64, bool) = match f.spec.kind {
        Kind::Reflectance => (0.02, 0.6, true),
        Kind::R0 => (0.02, 0.3, true),
        Kind::Roughness => (0.02, 0.5, true),
        Kind::Exponent => (3.0, 3000.0, true),
        Kind::AngleDegrees => (2.0, 40.0, false),
        Kind::Ior => (1.2, 3.0, false),
        Kind::Extinction => (0.5, 5.0, false),
        Kind::LobeCoefficient => {
            if f.name() == "cz" {
                (0.3, 1.1, false)
            } else {
                (-1.1, -0.3, false)
            }
        }
    };
    // Inside the bounds, away from their ends.
    let span = f.hi - f.lo;
    let (lo, hi) = (f.lo + 1e-3 * span, f.hi - 1e-3 * span);
    let a = typ_lo.clamp(lo, hi);
    let b = typ_hi.clamp(lo, hi);
    if a >= b {
        // The typical interval misses the bounds: their middle half.
        return (f.lo + 0.25 * span, f.lo + 0.75 * span, false);
    }
    (a, b, log && a > 0.0)
}

fn slot<'a>(v: &'a mut Value, pointer: &[Step]) -> &'a mut Value {
    let mut cur = v;
    for s in pointer {
        cur = match s {
            Step::Key(k) => &mut cur[k.as_str()],
            Step::Index(i) => &mut cur[*i],
        };
    }
    cur
}

/// A mark: `"?"` (whole range) or `{"fit":[lo, hi]}`; `Ok(None)` for anything else.
fn mark(v: &Value, path: &str) -> Result<Option<Option<(f64, f64)>>, FitError> {
    match v {
        Value::String(s) if s == "?" => Ok(Some(None)),
        Value::Object(m) if m.contains_key("fit") => {
            if m.len() != 1 {
                return Err(FitError::new(format!("{path}: a fit mark is {{\"fit\":[lo, hi]}} with nothing else")));
            }
            let b = m["fit"].as_array().filter(|a| a.len() == 2).and_then(|a| Some((a[0].as_f64()?, a[1].as_f64()?)));
            match b {
                Some((lo, hi)) if lo.is_finite() && hi.is_finite() => Ok(Some(Some((lo, hi)))),
                _ => Err(FitError::new(format!("{path}: \"fit\" must be [lo, hi], two finite numbers"))),
            }
        }
        _ => Ok(None),
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() { key.to_string() } else { format!("{path}.{key}") }
}

/// Find the marks below `v`, replacing each by a placeholder.
fn walk(
    v: &mut Value,
    path: &str,
    pointer: &mut Vec<Step>,
    parent_key: Option<&str>,
    in_array_of: Option<&str>,
    out: &mut Vec<Field>,
) -> Result<(), FitError> {
    match v {
        Value::Object(map) => {
            let owner = match map.get("type").and_then(Value::as_str) {
                Some(t) => match parent_key {
                    Some("distribution") => Owner::Distribution(t.to_string()),
                    Some("fresnel") => Owner::Fresnel(t.to_string()),
                    _ => Owner::Material(t.to_string()),
                },
                None => match in_array_of {
                    Some("lobes") => Owner::LafortuneLobe,
                    Some("components") => Owner::MixComponent,
                    _ => Owner::Material(String::new()),
                },
            };
            let keys: Vec<String> = map.keys().cloned().collect();
            for k in keys {
                let child_path = join(path, &k);
                let child = map.get_mut(&k).expect("key present");
                pointer.push(Step::Key(k.clone()));
                match mark(child, &child_path)? {
                    Some(bounds) => {
                        let spec = fields::lookup(&owner, &k).ok_or_else(|| {
                            FitError::new(format!(
                                "{child_path}: `{k}` of {} cannot be fitted (it is not a number of the schema that a fit can vary)",
                                owner.describe()
                            ))
                        })?;
                        let (lo, hi) = match bounds {
                            None => (spec.lo, spec.hi),
                            Some((lo, hi)) => {
                                if !(lo < hi) {
                                    return Err(FitError::new(format!(
                                        "{child_path}: fit bounds [{lo}, {hi}] are empty: lo must be below hi"
                                    )));
                                }
                                if lo < spec.lo || hi > spec.hi {
                                    return Err(FitError::new(format!(
                                        "{child_path}: fit bounds [{lo}, {hi}] lie outside the field's range [{}, {}]",
                                        spec.lo, spec.hi
                                    )));
                                }
                                (lo, hi)
                            }
                        };
                        out.push(Field { path: child_path, pointer: pointer.clone(), spec, lo, hi });
                        *child = json!(0.0); // replaced by `material`
                    }
                    None => walk(child, &child_path, pointer, Some(&k), None, out)?,
                }
                pointer.pop();
            }
        }
        Value::Array(items) => {
            for (i, item) in items.iter_mut().enumerate() {
                let p = format!("{path}[{i}]");
                pointer.push(Step::Index(i));
                if mark(item, &p)?.is_some() {
                    return Err(FitError::new(format!(
                        "{p}: mark a whole field, not one element (a colour field marked \"?\" is fitted per channel)"
                    )));
                }
                walk(item, &p, pointer, None, parent_key, out)?;
                pointer.pop();
            }
        }
        _ => {}
    }
    Ok(())
}

/// Models a fit cannot use: delta lobes (zero at every measured pair) and measured data.
fn unfittable(v: &Value) -> Option<String> {
    fn find(v: &Value, path: &str) -> Option<String> {
        match v {
            Value::Object(m) => {
                if let Some(t) = m.get("type").and_then(Value::as_str) {
                    match t {
                        "specular-reflection" | "specular-transmission" | "dielectric" => {
                            return Some(format!(
                                "{}: a {t} lobe is a delta function, zero at every measured pair: it cannot be fitted",
                                if path.is_empty() { "type" } else { path }
                            ));
                        }
                        "measured" => {
                            return Some(format!(
                                "{}: a template cannot contain measured data",
                                if path.is_empty() { "type" } else { path }
                            ));
                        }
                        _ => {}
                    }
                }
                m.iter().find_map(|(k, c)| if k == "fresnel" { None } else { find(c, &join(path, k)) })
            }
            Value::Array(a) => a.iter().enumerate().find_map(|(i, c)| find(c, &format!("{path}[{i}]"))),
            _ => None,
        }
    }
    find(v, "")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_templates_parse_and_build() {
        for (name, _, _) in BUILTIN {
            let t = Template::builtin(name).unwrap_or_else(|| panic!("{name}"));
            assert!(t.n_params() > 0);
            let m = t.material(&t.centre());
            MaterialDesc::from_value(m).unwrap().build().unwrap();
        }
    }

    #[test]
    fn marks_become_fields_with_paths_and_bounds() {
        let t = Template::load(
            r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":"?"}},{"weight":{"fit":[0,2]},"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":{"fit":[0.01,0.5]}},"fresnel":{"type":"none"}}}]}"#,
        )
        .unwrap();
        let paths: Vec<&str> = t.fields.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(
            paths,
            ["components[0].bsdf.reflectance", "components[1].weight", "components[1].bsdf.distribution.alpha"]
        );
        assert_eq!(t.n_params(), 7);
        assert!(t.has_shared());
        assert_eq!((t.fields[0].lo, t.fields[0].hi), (0.0, 1e6));
        assert_eq!((t.fields[2].lo, t.fields[2].hi), (0.01, 0.5));
        let m = t.material(&[0.1, 0.2, 0.3, 1.0, 1.0, 1.0, 0.25]);
        assert_eq!(m["components"][0]["bsdf"]["reflectance"], json!([0.1, 0.2, 0.3]));
        assert_eq!(m["components"][1]["bsdf"]["distribution"]["alpha"], json!(0.25));
    }

    #[test]
    fn bad_templates_are_refused_with_the_field_named() {
        let e = |s: &str| Template::load(s).unwrap_err().0;
        assert!(e(r#"{"type":"lambertian","reflectance":0.5}"#).contains("nothing to fit"));
        assert!(
            e(r#"{"type":"ward","diffuse":0.1,"specular":0.1,"alpha":{"fit":[0,2]}}"#)
                .contains("alpha: fit bounds [0, 2] lie outside the field's range [0.0001, 10]")
        );
        assert!(e(r#"{"type":"ward","diffuse":0.1,"specular":0.1,"alpha":{"fit":[0.5,0.1]}}"#).contains("empty"));
        assert!(
            e(r#"{"type":"phong","diffuse":0.1,"specular":0.1,"exponent":10,"normalized":"?"}"#).contains("normalized")
        );
        assert!(e(r#"{"type":"lambertian","reflectance":["?",0.1,0.1]}"#).contains("reflectance[0]"));
        assert!(e(r#"{"type":"specular-reflection","reflectance":"?"}"#).contains("cannot be fitted"));
        assert!(e("no-such-template").contains("neither a built-in template"));
        assert!(e(r#"{"type":"lambertian","reflectance":"?","extra":1}"#).contains("extra"));
    }
}

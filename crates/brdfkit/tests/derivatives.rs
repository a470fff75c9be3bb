//! Derivatives with respect to a model's parameters: every number field of every built-in
//! material (and a few more forms), seeded as a dual-number variable through the description,
//! gives the derivative of f and of the sampling density that central differences of the f64
//! model give, and the same value as the f64 model, bit for bit.

use brdfkit::bxdf::Model;
use brdfkit::catalog::{GALLERY, Seeds};
use brdfkit::geometry::spherical_direction;
use brdfkit::lanes::{Dual, V3};
use brdfkit::material::MaterialDesc;
use brdfkit::{Bxdf, TransportMode, Vec3};
use serde_json::Value;

/// Every number of a description with its schema path and, inside a colour triple, its channel.
fn numbers(v: &Value, path: &str, out: &mut Vec<(String, Option<usize>, Vec<usize>)>, ptr: &mut Vec<usize>) {
    let join = |k: &str| if path.is_empty() { k.to_string() } else { format!("{path}.{k}") };
    match v {
        Value::Object(m) => {
            for (i, (k, x)) in m.iter().enumerate() {
                ptr.push(i);
                match x {
                    Value::Number(_) => out.push((join(k), None, ptr.clone())),
                    Value::Array(a) if a.len() == 3 && a.iter().all(Value::is_number) => {
                        for c in 0..3 {
                            ptr.push(c);
                            out.push((join(k), Some(c), ptr.clone()));
                            ptr.pop();
                        }
                    }
                    Value::Array(a) => {
                        for (j, y) in a.iter().enumerate() {
                            ptr.push(j);
                            numbers(y, &format!("{}[{j}]", join(k)), out, ptr);
                            ptr.pop();
                        }
                    }
                    Value::Object(_) => numbers(x, &join(k), out, ptr),
                    _ => {}
                }
                ptr.pop();
            }
        }
        _ => {}
    }
}

/// The number at `ptr` (indices of object entries and array elements, as `numbers` made it).
fn at<'a>(v: &'a mut Value, ptr: &[usize]) -> &'a mut Value {
    let mut cur = v;
    for &i in ptr {
        cur = match cur {
            Value::Object(m) => m.iter_mut().nth(i).unwrap().1,
            Value::Array(a) => &mut a[i],
            _ => unreachable!(),
        };
    }
    cur
}

fn build(v: &Value) -> Option<Bxdf> {
    MaterialDesc::from_value(v.clone()).ok()?.build_bxdf::<f64>("", None, &Seeds::NONE).ok()
}

fn d3(w: Vec3) -> V3<Dual> {
    V3::new(Dual::constant(w.x), Dual::constant(w.y), Dual::constant(w.z))
}

fn pairs() -> Vec<(Vec3, Vec3)> {
    let mut p = Vec::new();
    for (k, to) in [0.1f64, 0.45, 0.8, 1.1, 1.35].iter().enumerate() {
        for (j, ti) in [0.2f64, 0.6, 1.0, 1.3, 2.2, 2.7].iter().enumerate() {
            let wo = spherical_direction(*to, 0.3 + k as f64);
            let wi = spherical_direction(*ti, 2.9 + 1.7 * j as f64);
            p.push((wo, wi));
        }
    }
    p
}

#[test]
fn every_parameter_derivative_equals_central_differences() {
    let extra = [
        r#"{"type":"ward","diffuse":[0.2,0.1,0.05],"specular":0.2,"alpha_x":0.15,"alpha_y":0.35}"#,
        r#"{"type":"microfacet","reflectance":[0.9,0.8,0.7],"distribution":{"type":"beckmann","alpha":0.3},"masking":"v-groove","fresnel":{"type":"dielectric","eta":1.6}}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha_x":0.2,"alpha_y":0.4},"masking":"smith-correlated","fresnel":{"type":"conductor","eta":[0.2,0.4,1.4],"k":[3.5,2.4,1.8]}}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.25},"fresnel":{"type":"schlick","r0":[0.9,0.6,0.3]}}"#,
        r#"{"type":"fresnel-blend","diffuse":[0.5,0.3,0.2],"specular":0.05,"distribution":{"type":"ashikhmin-shirley","exponent_x":30,"exponent_y":90}}"#,
        r#"{"type":"rough-dielectric","eta":1.45,"distribution":{"type":"beckmann","alpha":0.3}}"#,
    ];
    let mut checked = 0;
    let mut models = 0;
    for json in GALLERY.iter().map(|g| g.1).chain(extra) {
        let v: Value = serde_json::from_str(json).unwrap();
        if v["type"] == "mix" || v["type"] == "measured" {
            continue;
        }
        let mut fields = Vec::new();
        numbers(&v, "", &mut fields, &mut Vec::new());
        let base = build(&v).unwrap();
        models += 1;
        for (path, channel, ptr) in &fields {
            let x0 = at(&mut v.clone(), ptr).as_f64().unwrap();
            let mut seeds = Seeds::default();
            seeds.seed(path.clone(), *channel, 3);
            let dual: Bxdf<Dual> = MaterialDesc::from_value(v.clone()).unwrap().build_bxdf("", None, &seeds).unwrap();
            let h = 1e-5 * x0.abs().max(1e-2);
            let shifted = |s: f64| {
                let mut w = v.clone();
                *at(&mut w, ptr) = serde_json::json!(x0 + s * h);
                build(&w)
            };
            let (Some(up), Some(dn)) = (shifted(1.0), shifted(-1.0)) else {
                eprintln!("{json}: {path} at {x0} sits on a bound; skipped");
                continue;
            };
            for (wo, wi) in pairs() {
                let fd = dual.eval::<Dual>(d3(wo), d3(wi), TransportMode::Radiance);
                let f = base.eval::<f64>(wo.into(), wi.into(), TransportMode::Radiance);
                let (fu, fm) = (
                    up.eval::<f64>(wo.into(), wi.into(), TransportMode::Radiance),
                    dn.eval::<f64>(wo.into(), wi.into(), TransportMode::Radiance),
                );
                for c in 0..3 {
                    assert_eq!(fd.0[c].v, f.0[c], "{json}: value of f, channel {c}, {wo:?} {wi:?}");
                    let want = (fu.0[c] - fm.0[c]) / (2.0 * h);
                    let got = fd.0[c].d[3];
                    let tol = 1e-4 * want.abs().max(got.abs()) + 1e-6 * (f.0[c].abs() / x0.abs().max(1e-2) + 1e-3);
                    assert!(
                        (got - want).abs() <= tol,
                        "{json}: df/d{path}[{channel:?}] channel {c} at {wo:?} {wi:?}: {got} vs {want}"
                    );
                    assert!(fd.0[c].d.iter().enumerate().all(|(s, d)| s == 3 || *d == 0.0));
                }
                let pd = dual.density::<Dual>(d3(wo), d3(wi));
                let want =
                    (up.density::<f64>(wo.into(), wi.into()) - dn.density::<f64>(wo.into(), wi.into())) / (2.0 * h);
                let p = base.density::<f64>(wo.into(), wi.into());
                assert_eq!(pd.v, p, "{json}: value of the density at {wo:?} {wi:?}");
                let tol = 1e-4 * want.abs().max(pd.d[3].abs()) + 1e-6 * (p / x0.abs().max(1e-2) + 1e-3);
                assert!((pd.d[3] - want).abs() <= tol, "{json}: dpdf/d{path} at {wo:?} {wi:?}: {} vs {want}", pd.d[3]);
                checked += 1;
            }
        }
    }
    eprintln!("{checked} (parameter, direction pair) derivatives checked over {models} models");
    assert!(models >= 15 && checked > 2000, "{models} models, {checked} checks");
}

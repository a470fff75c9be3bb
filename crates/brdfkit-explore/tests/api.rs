//! The API against a server started on a free loopback port: every gallery material and every
//! measured format opens and agrees with the library; edits, validation, renders, export.

mod common;

use brdfkit::material::MaterialDesc;
use brdfkit::{TransportMode, Vec3};
use common::*;
use serde_json::{Value, json};

async fn post(c: &reqwest::Client, url: &str, body: Value) -> (u16, Value) {
    let r = c.post(url).json(&body).send().await.unwrap();
    let status = r.status().as_u16();
    let v: Value = r.json().await.unwrap_or(Value::Null);
    (status, v)
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()
}

fn library_f(desc: &Value, wo: Vec3, wi: Vec3) -> brdfkit::Rgb {
    MaterialDesc::from_value(desc.clone()).unwrap().build().unwrap().f(wo, wi, TransportMode::Radiance)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lists_every_gallery_material_and_every_measured_file() {
    let s = Server::with_data();
    let c = client();
    let list: Value = c.get(format!("{}/api/materials", s.url)).send().await.unwrap().json().await.unwrap();
    let list = list["materials"].as_array().unwrap();
    let ids: Vec<&str> = list.iter().map(|m| m["id"].as_str().unwrap()).collect();
    for (name, _) in brdfkit::catalog::GALLERY {
        assert!(ids.contains(&format!("gallery/{name}").as_str()), "gallery/{name} missing from {ids:?}");
    }
    for id in [
        "data/merl/copper.binary",
        "data/cornell/acryl_blue.brdf",
        "data/csv/grey.csv",
        "data/descriptions/rough.json",
        "data/descriptions/gold.toml",
        "data/descriptions/outside.json",
    ] {
        assert!(ids.contains(&id), "{id} missing from {ids:?}");
    }
    assert_eq!(ids.iter().filter(|i| i.starts_with("data/fits/three.jsonl#")).count(), 3, "{ids:?}");
    assert!(!ids.iter().any(|i| i.contains("link-out")), "a link leaving --data was listed");
    assert!(!ids.iter().any(|i| i.contains("notes")), "a non-material was listed");
    let by = |id: &str| list.iter().find(|m| m["id"] == id).unwrap();
    // A description under --data refers to its files relative to --data once listed.
    assert_eq!(by("data/descriptions/rough.json")["material"]["file"], "merl/copper.binary");
    assert!(by("data/descriptions/outside.json")["problem"].as_str().unwrap().contains("outside"));
    assert_eq!(by("data/fits/three.jsonl#alum-bronze")["group"], "fitted");
    // The models list covers the catalogue.
    let models: Value = c.get(format!("{}/api/models", s.url)).send().await.unwrap().json().await.unwrap();
    assert_eq!(models["models"].as_array().unwrap().len(), brdfkit::catalog::MODELS.len());
}

/// Every gallery material: all views come back, finite, shaped as asked, and the probe value
/// (through the batch path) agrees with the library's f.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_gallery_material_opens_and_agrees_with_the_library() {
    let s = Server::with_data();
    let c = client();
    for (name, json) in brdfkit::catalog::GALLERY {
        let desc: Value = serde_json::from_str(json).unwrap();
        let (st, v) = post(
            &c,
            &format!("{}/api/views", s.url),
            json!({"material": format!("gallery/{name}"), "theta_i_deg": 40, "phi_i_deg": 20, "lobe_n_theta": 12,
                   "lobe_n_phi": 24, "curve_n": 30, "slice_size": 16, "sphere_size": 24, "albedo": true,
                   "albedo_steps": 4, "probe": [35, 200]}),
        )
        .await;
        assert_eq!(st, 200, "{name}: {v}");
        let transmits = v["transmits"].as_bool().unwrap();
        let rings = if transmits { 24 } else { 12 };
        assert_eq!(f64s(&v["lobe"]["values"]).len(), (rings + 1) * 24, "{name}");
        assert!(f64s(&v["lobe"]["values"]).iter().all(|x| x.is_finite() && *x >= 0.0), "{name}");
        assert_eq!(v["curves"]["in_plane"].as_array().unwrap().len(), 31);
        assert_eq!(v["curves"]["in_plane_below"].is_array(), transmits, "{name}");
        assert_eq!(v["slice"]["rgb"].as_array().unwrap().len(), 3 * 16 * 16);
        assert_eq!(v["albedo"]["rgb"].as_array().unwrap().len(), 4);
        let sphere = base64_len(v["sphere"]["rgb_base64"].as_str().unwrap());
        assert_eq!(sphere, 3 * 24 * 24);
        let wo = Vec3::from_array(f64s(&v["probe"]["wo"]).try_into().unwrap());
        let wi = Vec3::from_array(f64s(&v["probe"]["wi"]).try_into().unwrap());
        let f: [f64; 3] = f64s(&v["probe"]["f"]).try_into().unwrap();
        let expect = library_f(&desc, wo, wi);
        assert!(rel_diff(f, expect) < 2e-4, "{name}: server {f:?}, library {expect:?}");
        // rho from the server is the library's rho_hd.
        let bsdf = MaterialDesc::from_value(desc.clone()).unwrap().build().unwrap();
        let rho0 = bsdf.rho_hd(Vec3::Z, TransportMode::Radiance);
        let r0: [f64; 3] = f64s(&v["albedo"]["rgb"][0]).try_into().unwrap();
        assert!(rel_diff(r0, rho0) < 1e-5, "{name}: rho {r0:?} vs {rho0:?}");
    }
}

fn base64_len(s: &str) -> usize {
    let pad = s.bytes().rev().take_while(|b| *b == b'=').count();
    s.len() / 4 * 3 - pad
}

/// The lobe is f cos(theta_i) on the grid the response describes, and eval agrees with f.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lobe_and_eval_are_the_library_values() {
    let s = Server::with_data();
    let c = client();
    let desc = json!({"type":"ward","diffuse":0.1,"specular":0.2,"alpha_x":0.05,"alpha_y":0.3});
    let (st, v) = post(
        &c,
        &format!("{}/api/lobe", s.url),
        json!({"material": desc, "theta_i_deg": 30, "phi_i_deg": 10, "n_theta": 10, "n_phi": 16}),
    )
    .await;
    assert_eq!(st, 200, "{v}");
    let values = f64s(&v["values"]);
    let wi = brdfkit::geometry::spherical_direction(30f64.to_radians(), 10f64.to_radians());
    for (t, p) in [(0usize, 0usize), (3, 5), (7, 11), (9, 15)] {
        let theta = std::f64::consts::FRAC_PI_2 * t as f64 / 10.0;
        let phi = 2.0 * std::f64::consts::PI * p as f64 / 16.0;
        let wo = brdfkit::geometry::spherical_direction(theta, phi);
        let expect = library_f(&desc, wo, wi).luminance() * wi.z;
        let got = values[t * 16 + p];
        assert!((got - expect).abs() <= 2e-4 * expect.abs() + 1e-7, "lobe({t},{p}) = {got}, library {expect}");
    }
    let pairs: Vec<[f64; 6]> = (0..50)
        .map(|k| {
            let a = k as f64 * 0.37;
            [a.cos() * 0.5, a.sin() * 0.5, 0.8, -0.3 * a.sin(), 0.4, 0.9]
        })
        .collect();
    let (st, v) = post(&c, &format!("{}/api/eval", s.url), json!({"material": desc, "pairs": pairs})).await;
    assert_eq!(st, 200, "{v}");
    for (k, p) in pairs.iter().enumerate() {
        let wo = Vec3::new(p[0], p[1], p[2]).normalize();
        let wi = Vec3::new(p[3], p[4], p[5]).normalize();
        let got: [f64; 3] = f64s(&v["f"][k]).try_into().unwrap();
        assert!(rel_diff(got, library_f(&desc, wo, wi)) < 2e-4, "pair {k}");
    }
    // rho(theta_o) with a sample count is `brdfkit albedo`'s estimate (seed 1 + angle index).
    let (st, v) =
        post(&c, &format!("{}/api/albedo", s.url), json!({"material": desc, "steps": 3, "samples": 500})).await;
    assert_eq!(st, 200, "{v}");
    let bsdf = MaterialDesc::from_value(desc.clone()).unwrap().build().unwrap();
    for k in 0..3 {
        let wo = brdfkit::geometry::spherical_direction((30.0 * k as f64).to_radians(), 0.0);
        let (m, e) = brdfkit::validation::albedo_estimate(&bsdf, wo, TransportMode::Radiance, 500, 1 + k as u64);
        let got: [f64; 3] = f64s(&v["rgb"][k]).try_into().unwrap();
        let err: [f64; 3] = f64s(&v["stderr"][k]).try_into().unwrap();
        assert!(rel_diff(got, m) < 1e-6 && rel_diff(err, e) < 1e-5, "angle {k}: {got:?} vs {m:?}");
    }
    assert_eq!(v["samples"], 500);
}

/// MERL, Cornell and CSV files (and a description that refers to one) open by id and, edited,
/// by description; values agree with the library reading the same files.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_measured_format_opens_and_agrees_with_the_library() {
    let s = Server::with_data();
    let c = client();
    let dir = data_dir();
    for (id, file, interpolate) in [
        ("data/merl/copper.binary", "merl/copper.binary", false),
        ("data/cornell/acryl_blue.brdf", "cornell/acryl_blue.brdf", false),
        ("data/csv/grey.csv", "csv/grey.csv", false),
        ("data/descriptions/rough.json", "merl/copper.binary", true),
    ] {
        let (st, v) = post(
            &c,
            &format!("{}/api/views", s.url),
            json!({"material": id, "lobe_n_theta": 6, "lobe_n_phi": 8, "curve_n": 10, "slice_size": 8,
                   "sphere_size": 8, "probe": [20, 170]}),
        )
        .await;
        assert_eq!(st, 200, "{id}: {v}");
        let full = dir.join(file).to_string_lossy().into_owned();
        let mut desc = json!({"type": "measured", "file": full});
        if interpolate {
            desc["interpolate"] = json!(true);
        }
        let wo = Vec3::from_array(f64s(&v["probe"]["wo"]).try_into().unwrap());
        let wi = Vec3::from_array(f64s(&v["probe"]["wi"]).try_into().unwrap());
        let f: [f64; 3] = f64s(&v["probe"]["f"]).try_into().unwrap();
        let expect = library_f(&desc, wo, wi);
        assert!(expect.max_component() > 0.0, "{id}: the probe should see a non-zero value");
        assert!(rel_diff(f, expect) < 2e-4, "{id}: server {f:?}, library {expect:?}");
    }
    // The MERL table is the GGX copper it was made from, near the specular direction.
    let (st, v) = post(
        &c,
        &format!("{}/api/views", s.url),
        json!({"material": {"type": "measured", "file": "merl/copper.binary", "interpolate": true},
               "probe": [45, 180], "lobe_n_theta": 4, "lobe_n_phi": 4, "slice_size": 4, "sphere_size": 4}),
    )
    .await;
    assert_eq!(st, 200, "{v}");
    let f: [f64; 3] = f64s(&v["probe"]["f"]).try_into().unwrap();
    let wo = Vec3::from_array(f64s(&v["probe"]["wo"]).try_into().unwrap());
    let wi = Vec3::from_array(f64s(&v["probe"]["wi"]).try_into().unwrap());
    let analytic = library_f(&serde_json::from_str(MERL_SOURCE).unwrap(), wo, wi);
    assert!(rel_diff(f, analytic) < 0.05, "table {f:?} vs the model it tabulates {analytic:?}");
}

/// Editing changes what is drawn; validation reports the library's message and path.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn edits_change_the_views_and_validation_names_the_field() {
    let s = Server::with_data();
    let c = client();
    let mut m: Value =
        serde_json::from_str(brdfkit::catalog::GALLERY.iter().find(|g| g.0 == "ggx-gold").unwrap().1).unwrap();
    let ask = |m: Value| json!({"material": m, "n_theta": 8, "n_phi": 8});
    let (_, a) = post(&c, &format!("{}/api/lobe", s.url), ask(m.clone())).await;
    m["distribution"]["alpha"] = json!(0.6);
    let (_, b) = post(&c, &format!("{}/api/lobe", s.url), ask(m.clone())).await;
    assert_ne!(a["values"], b["values"]);
    assert!(a["max"].as_f64().unwrap() > 2.0 * b["max"].as_f64().unwrap(), "a rougher lobe is lower");

    let (st, v) = post(&c, &format!("{}/api/validate", s.url), json!({"material": m})).await;
    assert_eq!(st, 200, "{v}");
    assert_eq!(v["normalized"]["distribution"]["alpha"], 0.6);
    m["distribution"]["alpha"] = json!(-0.1);
    let (st, v) = post(&c, &format!("{}/api/validate", s.url), json!({"material": m})).await;
    assert_eq!(st, 400);
    assert_eq!(v["path"], "distribution.alpha", "{v}");
    assert!(v["error"].as_str().unwrap().starts_with("distribution.alpha: must be a roughness alpha"), "{v}");
    let (st, v) = post(&c, &format!("{}/api/validate", s.url), json!({"text": "{\"type\": \"ggx\""})).await;
    assert_eq!(st, 400);
    assert!(v["error"].as_str().unwrap().contains("invalid JSON"), "{v}");
    let (st, v) = post(&c, &format!("{}/api/validate", s.url), json!({"text": "{\"type\": \"chrome\"}"})).await;
    assert_eq!(st, 400);
    assert!(v["error"].as_str().unwrap().contains("unknown variant `chrome`"), "{v}");
    // The same errors reach the views.
    let (st, v) = post(&c, &format!("{}/api/views", s.url), json!({"material": m})).await;
    assert_eq!(st, 400);
    assert!(v["error"].as_str().unwrap().contains("distribution.alpha"), "{v}");
}

/// Progressive renders: passes arrive in order, a new render of the same session cancels the
/// old one, and the last pass marks the job done.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn renders_are_progressive_and_superseded_ones_are_cancelled() {
    let s = Server::with_data();
    let c = client();
    let start = |m: &str, passes: u32| {
        let size = if passes > 100 { 64 } else { 32 };
        json!({"material": m, "size": size, "passes": passes, "spp": 1, "session": "test-session"})
    };
    let (st, a) = post(&c, &format!("{}/api/render", s.url), start("gallery/ggx-gold", 1000)).await;
    assert_eq!(st, 200, "{a}");
    let ja = a["job"].as_u64().unwrap();
    let r = c.get(format!("{}/api/render/{ja}?after=0", s.url)).send().await.unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.headers()["content-type"], "image/png");
    let pass: u32 = r.headers()["x-render-pass"].to_str().unwrap().parse().unwrap();
    assert!(pass >= 1);
    let png = r.bytes().await.unwrap();
    let (w, h, rgb) = brdfkit_render::image::decode_png_rgb8(&png).unwrap();
    assert_eq!((w, h), (64, 64));
    assert!(rgb.iter().any(|v| *v > 20), "the render is not blank");

    let (_, b) = post(&c, &format!("{}/api/render", s.url), start("gallery/lambertian", 3)).await;
    let jb = b["job"].as_u64().unwrap();
    let r = c.get(format!("{}/api/render/{ja}?after={pass}", s.url)).send().await.unwrap();
    assert_eq!(r.headers()["x-render-state"], "cancelled");
    let v: Value = r.json().await.unwrap();
    assert!(v["reason"].as_str().unwrap().contains(&format!("superseded by render {jb}")), "{v}");
    // The new one runs to the end.
    let mut after = 0;
    loop {
        let r = c.get(format!("{}/api/render/{jb}?after={after}", s.url)).send().await.unwrap();
        assert_eq!(r.status(), 200);
        let state = r.headers()["x-render-state"].to_str().unwrap().to_string();
        after = r.headers()["x-render-pass"].to_str().unwrap().parse().unwrap();
        if state == "done" {
            assert_eq!(after, 3);
            assert_eq!(r.headers()["x-render-spp"], "3");
            break;
        }
        assert_eq!(state, "running");
    }
    let r = c.delete(format!("{}/api/render/{jb}", s.url)).send().await.unwrap();
    assert_eq!(r.status(), 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sphere_is_a_png_and_export_gives_json_or_the_hook() {
    let s = Server::with_data();
    let c = client();
    let r = c
        .post(format!("{}/api/sphere", s.url))
        .json(&json!({"material": "gallery/lambertian", "size": 40, "theta_i_deg": 0}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let (w, _, rgb) = brdfkit_render::image::decode_png_rgb8(&r.bytes().await.unwrap()).unwrap();
    // The centre faces the light: white Lambertian 0.8/0.6/0.4 -> radiance = reflectance.
    let centre = &rgb[3 * (20 * w + 20)..3 * (20 * w + 20) + 3];
    let srgb = |x: f32| (brdfkit_render::image::linear_to_srgb(x) * 255.0).round() as i32;
    for (k, refl) in [0.8f32, 0.6, 0.4].iter().enumerate() {
        assert!((centre[k] as i32 - srgb(*refl)).abs() <= 3, "channel {k}: {} vs {}", centre[k], srgb(*refl));
    }
    let r = c
        .post(format!("{}/api/export", s.url))
        .json(&json!({"material": "data/descriptions/rough.json", "format": "json"}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert!(r.headers()["content-disposition"].to_str().unwrap().contains("measured.json"));
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["file"], "merl/copper.binary");
    // pbrt-v4's microfacet models mask with the height-correlated Smith term only.
    let correlated = json!({"type": "microfacet", "distribution": {"type": "ggx", "alpha": 0.2},
        "fresnel": {"type": "conductor", "material": "Au"}, "masking": "smith-correlated"});
    for (f, material, expect) in
        [("mitsuba", json!("gallery/ggx-gold"), "type=\"roughconductor\""), ("pbrt-v4", correlated, "conductor")]
    {
        let r = c
            .post(format!("{}/api/export", s.url))
            .json(&json!({"material": material, "format": f}))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200, "{f}");
        let text = r.text().await.unwrap();
        assert!(text.contains(expect), "{f}: {text}");
        // A measured table has no Mitsuba or pbrt counterpart: 422 naming the model.
        let (st, v) = post(
            &c,
            &format!("{}/api/export", s.url),
            json!({"material": "data/descriptions/rough.json", "format": f}),
        )
        .await;
        assert_eq!(st, 422, "{f}: {v}");
        assert!(v["error"].as_str().unwrap().contains("measured"), "{f}: {v}");
    }
    let info: Value = c.get(format!("{}/api/info", s.url)).send().await.unwrap().json().await.unwrap();
    let ex = info["exports"].as_array().unwrap();
    assert_eq!(ex.iter().filter(|e| e["available"] == true).count(), 3);
}

/// A material named on the command line may use the files it names, even outside --data, but
/// only those: an edit keeps them through `origin`; without it, or for any other file, no.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn command_line_materials_keep_their_own_files_and_no_others() {
    let outside = data_dir().parent().unwrap().join("outside");
    let desc_path = outside.join("mine.json");
    std::fs::write(&desc_path, r#"{"type":"measured","file":"secret.binary"}"#).unwrap();
    let s = Server::start(brdfkit_explore::Config {
        materials: vec![desc_path.to_string_lossy().into_owned(), MERL_SOURCE.to_string()],
        data: Some(data_dir().to_path_buf()),
        render_threads: 1,
        ..Default::default()
    });
    let c = client();
    let small = |m: Value, origin: Option<&str>| json!({"material": m, "origin": origin, "lobe_n_theta": 4, "lobe_n_phi": 4, "slice_size": 4, "sphere_size": 4});
    let (st, v) = post(&c, &format!("{}/api/views", s.url), small(json!("cli/0"), None)).await;
    assert_eq!(st, 200, "{v}");
    let edited = json!({"type":"measured","file":"secret.binary","interpolate":true});
    let (st, v) = post(&c, &format!("{}/api/views", s.url), small(edited.clone(), Some("cli/0"))).await;
    assert_eq!(st, 200, "{v}");
    let (st, v) = post(&c, &format!("{}/api/views", s.url), small(edited, None)).await;
    assert_eq!(st, 404, "{v}");
    let other = json!({"type":"measured","file":"../outside/secret.binary"});
    let (st, v) = post(&c, &format!("{}/api/views", s.url), small(other, Some("cli/0"))).await;
    assert_eq!(st, 403, "{v}");
    let (st, _) = post(&c, &format!("{}/api/views", s.url), small(json!("cli/1"), None)).await;
    assert_eq!(st, 200);
}

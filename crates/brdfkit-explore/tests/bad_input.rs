//! Bad requests get a 4xx with `{"error": "..."}` naming the problem (never a 500 or a dropped
//! connection); bodies and grids are size-limited (413); files are served only from under
//! --data: `..`, absolute paths and symbolic links leading outside are refused (403/404).

mod common;

use common::*;
use serde_json::{Value, json};
use std::io::{Read, Write};

/// Send a request and check that the answer is a JSON error with the status; return the message.
async fn expect_error(req: reqwest::RequestBuilder, status: u16, what: &str) -> String {
    let r = req.send().await.unwrap_or_else(|e| panic!("{what}: no response: {e}"));
    assert_eq!(r.status().as_u16(), status, "{what}");
    assert!(
        r.headers()["content-type"].to_str().unwrap().starts_with("application/json"),
        "{what}: content type {:?}",
        r.headers()["content-type"]
    );
    let v: Value = r.json().await.unwrap_or_else(|e| panic!("{what}: body is not JSON: {e}"));
    let msg = v["error"].as_str().unwrap_or_else(|| panic!("{what}: no error field in {v}")).to_string();
    assert!(!msg.is_empty() && !msg.contains('\n'), "{what}: {msg:?}");
    msg
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_requests_are_4xx_json_errors() {
    let s = Server::with_data();
    let c = client();
    let u = |p: &str| format!("{}{p}", s.url);
    let m = expect_error(c.post(u("/api/views")).body("not json"), 400, "not JSON").await;
    assert!(m.contains("invalid request body"), "{m}");
    expect_error(c.post(u("/api/views")), 400, "empty body").await;
    let m = expect_error(
        c.post(u("/api/views")).json(&json!({"material": "gallery/ggx-gold", "theta_i": 3})),
        400,
        "unknown field",
    )
    .await;
    assert!(m.contains("theta_i"), "{m}");
    let m = expect_error(c.post(u("/api/views")).json(&json!({"theta_i_deg": 3})), 400, "missing material").await;
    assert!(m.contains("material"), "{m}");
    let m =
        expect_error(c.post(u("/api/views")).json(&json!({"material": 5})), 400, "material of the wrong type").await;
    assert!(m.contains("material"), "{m}");
    let m = expect_error(c.post(u("/api/views")).json(&json!({"material": "nope"})), 404, "unknown id").await;
    assert!(m.contains("nope"), "{m}");
    let m = expect_error(
        c.post(u("/api/views")).json(&json!({"material": "gallery/ggx-gold", "theta_i_deg": 95})),
        400,
        "angle out of range",
    )
    .await;
    assert!(m.contains("theta_i_deg") && m.contains("95"), "{m}");
    expect_error(
        c.post(u("/api/views")).json(&json!({"material": "gallery/ggx-gold", "theta_i_deg": "x"})),
        400,
        "angle as text",
    )
    .await;
    expect_error(
        c.post(u("/api/views")).json(&json!({"material": "gallery/ggx-gold", "slice_size": 0})),
        400,
        "empty slice",
    )
    .await;
    expect_error(
        c.post(u("/api/views")).json(&json!({"material": "gallery/ggx-gold", "exposure": 100})),
        400,
        "exposure",
    )
    .await;
    let m = expect_error(
        c.post(u("/api/eval")).json(&json!({"material": "gallery/ggx-gold", "pairs": [[0, 0, 0, 0, 0, 1]]})),
        400,
        "zero vector",
    )
    .await;
    assert!(m.contains("pairs[0]") && m.contains("wo"), "{m}");
    expect_error(
        c.post(u("/api/eval")).json(&json!({"material": "gallery/ggx-gold", "pairs": [[0, 0, 1]]})),
        400,
        "short pair",
    )
    .await;
    expect_error(c.post(u("/api/eval")).json(&json!({"material": "gallery/ggx-gold", "pairs": []})), 400, "no pairs")
        .await;
    let m = expect_error(
        c.post(u("/api/views")).json(&json!({"material": {"type": "microfacet", "distribution": {"type": "ggx", "alpha": 20}, "fresnel": {"type": "none"}}})),
        400,
        "alpha out of range",
    )
    .await;
    assert!(m.starts_with("material.distribution.alpha: must be a roughness alpha in [0.0001, 10], got 20"), "{m}");
    expect_error(c.post(u("/api/validate")).json(&json!({})), 400, "validate nothing").await;
    expect_error(c.post(u("/api/validate")).json(&json!({"text": "{", "material": {}})), 400, "validate both").await;
    expect_error(
        c.post(u("/api/render")).json(&json!({"material": "gallery/ggx-gold", "size": 2})),
        400,
        "tiny render",
    )
    .await;
    expect_error(
        c.post(u("/api/render")).json(&json!({"material": "gallery/ggx-gold", "tonemap": "x"})),
        400,
        "tone map",
    )
    .await;
    expect_error(
        c.post(u("/api/render")).json(&json!({"material": "gallery/ggx-gold", "session": ""})),
        400,
        "empty session",
    )
    .await;
    expect_error(c.get(u("/api/render/abc")), 400, "render id").await;
    expect_error(c.get(u("/api/render/999999")), 404, "unknown render").await;
    expect_error(c.get(u("/api/render/1?after=x")), 400, "bad query").await;
    expect_error(
        c.post(u("/api/export")).json(&json!({"material": "gallery/ggx-gold", "format": "obj"})),
        400,
        "export format",
    )
    .await;
    expect_error(c.get(u("/api/nothing")), 404, "unknown route").await;
    expect_error(c.get(u("/assets/nothing.js")), 404, "unknown asset").await;
    expect_error(c.get(u("/api/views")), 405, "wrong method").await;
    expect_error(c.delete(u("/api/materials")), 405, "wrong method").await;
    let m = expect_error(
        c.post(u("/api/views")).json(&json!({"material": "data/descriptions/outside.json"})),
        400,
        "listed problem",
    )
    .await;
    assert!(m.contains("outside"), "{m}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bodies_and_grids_are_size_limited() {
    let s = Server::with_data();
    let c = client();
    let u = |p: &str| format!("{}{p}", s.url);
    let big = format!(
        "{{\"material\": \"gallery/ggx-gold\", \"pad\": \"{}\"}}",
        "x".repeat(brdfkit_explore::MAX_BODY_BYTES + 10)
    );
    let m =
        expect_error(c.post(u("/api/views")).header("content-type", "application/json").body(big), 413, "body").await;
    assert!(m.contains("limit"), "{m}");
    let pairs: Vec<[f64; 6]> = vec![[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]; brdfkit_explore::api::MAX_PAIRS + 1];
    let m = expect_error(
        c.post(u("/api/eval")).json(&json!({"material": "gallery/ggx-gold", "pairs": pairs})),
        413,
        "pairs",
    )
    .await;
    assert!(m.contains("65536"), "{m}");
    expect_error(
        c.post(u("/api/lobe")).json(&json!({"material": "gallery/ggx-gold", "n_theta": 1000, "n_phi": 2000})),
        413,
        "lobe grid",
    )
    .await;
    expect_error(c.post(u("/api/slice")).json(&json!({"material": "gallery/ggx-gold", "size": 4000})), 413, "slice")
        .await;
    expect_error(c.post(u("/api/sphere")).json(&json!({"material": "gallery/ggx-gold", "size": 4000})), 413, "sphere")
        .await;
    expect_error(c.post(u("/api/curves")).json(&json!({"material": "gallery/ggx-gold", "n": 100000})), 413, "curve")
        .await;
    expect_error(
        c.post(u("/api/albedo")).json(&json!({"material": "gallery/ggx-gold", "steps": 100000})),
        413,
        "albedo",
    )
    .await;
    expect_error(
        c.post(u("/api/albedo")).json(&json!({"material": "gallery/ggx-gold", "samples": 1 << 30})),
        413,
        "albedo samples",
    )
    .await;
    expect_error(
        c.post(u("/api/albedo")).json(&json!({"material": "gallery/ggx-gold", "samples": 0})),
        400,
        "no albedo samples",
    )
    .await;
    expect_error(
        c.post(u("/api/render")).json(&json!({"material": "gallery/ggx-gold", "size": 100000})),
        413,
        "render",
    )
    .await;
    expect_error(
        c.post(u("/api/render")).json(&json!({"material": "gallery/ggx-gold", "passes": 100000})),
        413,
        "passes",
    )
    .await;
    // The server still answers.
    let r = c.get(u("/api/info")).send().await.unwrap();
    assert_eq!(r.status(), 200);
}

/// A raw HTTP request, bytes exactly as given (no client-side path normalisation).
fn raw_get(url: &str, path: &str) -> (u16, String) {
    let addr = url.trim_start_matches("http://");
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(std::time::Duration::from_secs(30))).unwrap();
    write!(s, "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n").unwrap();
    let mut out = Vec::new();
    s.read_to_end(&mut out).unwrap();
    let text = String::from_utf8_lossy(&out).into_owned();
    let status: u16 = text.split_whitespace().nth(1).and_then(|c| c.parse().ok()).unwrap_or(0);
    let body = text.split("\r\n\r\n").nth(1).unwrap_or("").to_string();
    (status, body)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn files_are_served_only_from_under_data() {
    let s = Server::with_data();
    let c = client();
    let u = |p: &str| format!("{}{p}", s.url);
    // Inside: served.
    let r = c.get(u("/data/csv/grey.csv")).send().await.unwrap();
    assert_eq!(r.status(), 200);
    assert!(r.text().await.unwrap().starts_with("# theta_i"));
    // Outside, by every route: refused, and never the file.
    let secret = std::fs::read(data_dir().parent().unwrap().join("outside/secret.binary")).unwrap();
    for (path, status) in [
        ("/data/../outside/secret.binary", 403),
        ("/data/..%2Foutside%2Fsecret.binary", 403),
        ("/data/%2e%2e/outside/secret.binary", 403),
        ("/data/csv/..%2F..%2F..%2Foutside%2Fsecret.binary", 403),
        ("/data/%2Fetc%2Fpasswd", 403),
        ("/data//etc/passwd", 403),
        ("/data/link-out.binary", 403),
        ("/data/no-such-file.binary", 404),
        ("/data/csv", 404),
        ("/data/..\\outside\\secret.binary", 403),
    ] {
        let (st, body) = raw_get(&s.url, path);
        assert_eq!(st, status, "{path}: {body}");
        let v: Value = serde_json::from_str(&body).unwrap_or_else(|_| panic!("{path}: not JSON: {body}"));
        assert!(v["error"].is_string(), "{path}");
        assert!(body.len() < secret.len(), "{path} leaked the file");
    }
    // Materials whose files lead outside are refused the same way, wherever the reference sits.
    let views = |m: Value| c.post(u("/api/views")).json(&json!({"material": m, "lobe_n_theta": 4, "lobe_n_phi": 4}));
    for (m, status) in [
        (json!({"type":"measured","file":"../outside/secret.binary"}), 403),
        (json!({"type":"measured","file":"merl/../../outside/secret.binary"}), 403),
        (json!({"type":"measured","file":"/etc/passwd"}), 403),
        (json!({"type":"measured","file": data_dir().join("merl/copper.binary").to_string_lossy()}), 403),
        (json!({"type":"measured","file":"link-out.binary"}), 403),
        (json!({"type":"measured","file":"missing.binary"}), 404),
        (json!({"type":"mix","components":[{"weight":1,"bsdf":{"type":"measured","file":"../x.binary"}}]}), 403),
        (
            json!({"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","eta":"/etc/passwd","k":1}}),
            403,
        ),
        (
            json!({"type":"specular-reflection","fresnel":{"type":"conductor","eta":"../Au.eta.spd","k":"../Au.k.spd"}}),
            403,
        ),
    ] {
        let msg = expect_error(views(m.clone()), status, &m.to_string()).await;
        assert!(msg.starts_with("material") || msg.contains("refused") || msg.contains("no file"), "{m}: {msg}");
    }
    // Inside, through a description: fine.
    let r = views(json!({"type":"measured","file":"./merl/copper.binary"})).send().await.unwrap();
    assert_eq!(r.status(), 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn without_data_no_file_is_opened_or_served() {
    let s = Server::start(brdfkit_explore::Config { render_threads: 1, ..Default::default() });
    let c = client();
    let (st, body) = raw_get(&s.url, "/data/anything");
    assert_eq!(st, 404, "{body}");
    let m = expect_error(
        c.post(format!("{}/api/views", s.url)).json(&json!({"material": {"type":"measured","file":"x.binary"}})),
        403,
        "measured without --data",
    )
    .await;
    assert!(m.contains("--data"), "{m}");
}

//! The explorer's page in a real headless Chromium (Debian's `chromium`, driven through
//! `chromedriver` with fantoccini): it loads with no console error; every view draws; moving a
//! slider changes the lobe and the plots (pixels differ), and the time from each input event to
//! the frame drawn is printed; every model of the schema opens and edits through the panel; a
//! file of each measured format (MERL, Cornell, CSV) opens; editing the JSON to an invalid value shows the server's message; values
//! read back from the page agree with `brdfkit eval`; a screenshot goes to
//! docs/images/explore.png.
//!
//! Needs /usr/bin/chromium and /usr/bin/chromedriver (or on PATH); `.ci/run` installs them.
//! Without them the test fails, saying so.

mod explore_support;

use explore_support::*;
use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::*;

fn find_program(names: &[&str]) -> Option<PathBuf> {
    for n in names {
        for dir in ["/usr/bin", "/usr/local/bin", "/usr/lib/chromium"] {
            let p = Path::new(dir).join(n);
            if p.is_file() {
                return Some(p);
            }
        }
        if let Ok(path) = std::env::var("PATH") {
            for d in std::env::split_paths(&path) {
                let p = d.join(n);
                if p.is_file() {
                    return Some(p);
                }
            }
        }
    }
    None
}

/// chromedriver on a free loopback port; killed when dropped.
struct Driver {
    child: Child,
    url: String,
}

impl Driver {
    fn start(path: &Path) -> Driver {
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let child = Command::new(path)
            .args([format!("--port={port}"), "--allowed-ips=127.0.0.1".into()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        let addr = format!("127.0.0.1:{port}");
        let t = Instant::now();
        while std::net::TcpStream::connect(&addr).is_err() {
            assert!(t.elapsed() < Duration::from_secs(20), "chromedriver did not listen on {addr}");
            std::thread::sleep(Duration::from_millis(50));
        }
        Driver { child, url: format!("http://{addr}") }
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// chromedriver's browser log (console messages and failed loads) since the last call.
#[derive(Debug)]
struct GetBrowserLog;

impl fantoccini::wd::WebDriverCompatibleCommand for GetBrowserLog {
    fn endpoint(&self, base: &url::Url, session: Option<&str>) -> Result<url::Url, url::ParseError> {
        base.join(&format!("session/{}/se/log", session.unwrap_or("")))
    }
    fn method_and_body(&self, _: &url::Url) -> (http::Method, Option<String>) {
        (http::Method::POST, Some(r#"{"type":"browser"}"#.to_string()))
    }
}

async fn browser_log(c: &Client) -> Vec<Value> {
    match c.issue_cmd(GetBrowserLog).await.expect("chromedriver gives the browser log") {
        Value::Array(a) => a,
        other => panic!("unexpected log answer: {other}"),
    }
}

fn severe(log: &[Value]) -> Vec<String> {
    log.iter()
        .filter(|e| e["level"] == "SEVERE" || e["level"] == "ERROR")
        .map(|e| e["message"].as_str().unwrap_or("").to_string())
        .collect()
}

async fn js(c: &Client, script: &str) -> Value {
    c.execute(script, vec![]).await.unwrap_or_else(|e| panic!("script failed: {e}\n{script}"))
}

async fn wait_for(c: &Client, cond: &str, what: &str) {
    let t = Instant::now();
    loop {
        if js(c, &format!("return !!({cond});")).await == json!(true) {
            return;
        }
        if t.elapsed() > Duration::from_secs(60) {
            let status = js(c, "return document.getElementById('status').textContent + ' | ' + JSON.stringify(window.__exploreErrors) + ' | ' + JSON.stringify(window.__explore && window.__explore.errors);").await;
            panic!("timed out waiting for {what} ({cond}); page: {status}");
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Wait until every update asked for has been drawn.
async fn settle(c: &Client) {
    wait_for(
        c,
        "window.__explore && __explore.ready && !__explore.inflight && !__explore.dirty",
        "the views to settle",
    )
    .await;
}

const CANVASES: &[&str] = &[
    "lobe",
    "polar-in",
    "polar-across",
    "plot-theta-h",
    "plot-theta-d",
    "plot-theta-v",
    "slice",
    "albedo",
    "sphere-point",
    "sphere-env",
];

/// Per canvas: (pixels that differ from the top-left corner, a hash of every pixel).
async fn canvas_stats(c: &Client) -> Value {
    js(
        c,
        r#"
        const out = {};
        for (const id of arguments.length ? arguments[0] : IDS) {
          const src = document.getElementById(id);
          const tmp = document.createElement('canvas');
          tmp.width = src.width; tmp.height = src.height;
          const ctx = tmp.getContext('2d');
          ctx.drawImage(src, 0, 0);
          const d = ctx.getImageData(0, 0, tmp.width, tmp.height).data;
          let differ = 0, h = 2166136261;
          for (let i = 0; i < d.length; i += 4) {
            if (Math.abs(d[i] - d[0]) + Math.abs(d[i + 1] - d[1]) + Math.abs(d[i + 2] - d[2]) > 24) differ++;
            h = Math.imul(h ^ (d[i] + 7 * d[i + 1] + 131 * d[i + 2]), 16777619) >>> 0;
          }
          out[id] = { differ, total: d.length / 4, hash: h };
        }
        return out;
        "#
        .replace("IDS", &serde_json::to_string(CANVASES).unwrap())
        .as_str(),
    )
    .await
}

fn assert_all_drawn(stats: &Value, when: &str) {
    for id in CANVASES {
        let s = &stats[id];
        let (differ, total) = (s["differ"].as_f64().unwrap(), s["total"].as_f64().unwrap());
        assert!(differ > 0.01 * total, "{when}: canvas {id} is blank ({differ} of {total} pixels drawn)");
    }
}

/// `brdfkit eval MATERIAL --pairs -` on one pair: (r, g, b).
fn brdfkit_eval(material: &str, wo: &[f64], wi: &[f64]) -> [f64; 3] {
    let pair = format!("{} {} {} {} {} {}\n", wo[0], wo[1], wo[2], wi[0], wi[1], wi[2]);
    let out = ok(&brdfkit_stdin(&["eval", material, "--pairs", "-"], Some(&pair)));
    let v: Vec<f64> = out.split_whitespace().map(|x| x.parse().unwrap()).collect();
    [v[0], v[1], v[2]]
}

/// Read the probe as the page shows it (its text) and compare with `brdfkit eval` of the
/// material the page holds, at the directions the page used.
async fn probe_agrees_with_eval(c: &Client, material_arg: Option<&str>, what: &str) -> ([f64; 3], [f64; 3]) {
    let shown = js(c, "const o = document.getElementById('probe-value'); return [o.textContent, o.dataset.wo, o.dataset.wi, o.dataset.material];").await;
    let text = shown[0].as_str().unwrap();
    let page: Vec<f64> = text.trim_start_matches("f = ").split_whitespace().map(|x| x.parse().unwrap()).collect();
    let wo: Vec<f64> = serde_json::from_str(shown[1].as_str().unwrap()).unwrap();
    let wi: Vec<f64> = serde_json::from_str(shown[2].as_str().unwrap()).unwrap();
    let material = material_arg.map(str::to_string).unwrap_or_else(|| shown[3].as_str().unwrap().to_string());
    let cli = brdfkit_eval(&material, &wo, &wi);
    for k in 0..3 {
        let tol = 2e-4 * cli[k].abs() + 1e-7;
        assert!((page[k] - cli[k]).abs() <= tol, "{what}: page shows {text:?}, brdfkit eval gives {cli:?}");
    }
    let delta_only =
        js(c, "return !!(__explore.views[__explore.solo || __explore.active] || {}).delta_only;").await == json!(true);
    if !delta_only {
        assert!(cli.iter().any(|v| *v > 0.0), "{what}: the probe should see light ({cli:?})");
    }
    ([page[0], page[1], page[2]], cli)
}

fn write_atomic(path: &Path, bytes: &[u8]) {
    let tmp = path.with_extension("png.tmp");
    std::fs::write(&tmp, bytes).unwrap();
    std::fs::rename(&tmp, path).unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_page_in_headless_chromium() {
    let chromium = find_program(&["chromium", "chromium-browser"])
        .expect("Chromium is not installed: install Debian's chromium and chromium-driver (.ci/run does)");
    let chromedriver = find_program(&["chromedriver"])
        .expect("ChromeDriver is not installed: install Debian's chromium-driver (.ci/run does)");

    // A data folder with a Cornell file and an angle CSV; a command-line material beside them.
    common::sweep_stale("brdfkit-explore-browser-");
    let dir = std::env::temp_dir().join(format!("brdfkit-explore-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("data")).unwrap();
    let acryl = dir.join("data/acryl_blue.brdf");
    std::fs::copy(shared_data().join("brdfs/cornell/acryl_blue.brdf"), &acryl).unwrap();
    // A MERL table of a GGX copper and an angle CSV of a constant BRDF: every measured format.
    let merl = dir.join("data/copper.binary");
    let source = r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","material":"Cu"}}"#;
    let bsdf = brdfkit::material::MaterialDesc::from_json_str(source).unwrap().build().unwrap();
    let (table, _) =
        brdfkit::measured::tabulate::tabulate_fn(&|wo, wi| bsdf.f(wo, wi, brdfkit::TransportMode::Radiance));
    std::fs::write(&merl, table.to_bytes()).unwrap();
    let csv = dir.join("data/grey.csv");
    let mut rows = String::from("# theta_i,phi_i,theta_o,phi_o,r,g,b\n");
    for ti in 0..9 {
        for to in 0..9 {
            for po in 0..12 {
                let (ti, to, po) = (ti as f64 * 0.17, to as f64 * 0.17, po as f64 * 0.52);
                rows += &format!("{ti},0,{to},{po},0.15,0.12,0.09\n");
            }
        }
    }
    std::fs::write(&csv, rows).unwrap();
    let mut server = Explorer::start(&["--data", dir.join("data").to_str().unwrap()]);

    let driver = Driver::start(&chromedriver);
    let profile = dir.join("profile");
    let mut caps = serde_json::Map::new();
    caps.insert(
        "goog:chromeOptions".into(),
        json!({
            "binary": chromium.to_string_lossy(),
            "args": [
                "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--window-size=1600,1240",
                "--hide-scrollbars", format!("--user-data-dir={}", profile.display()),
            ]
        }),
    );
    caps.insert("goog:loggingPrefs".into(), json!({"browser": "ALL"}));
    let connector = hyper_util::client::legacy::connect::HttpConnector::new();
    let c = ClientBuilder::new(connector).capabilities(caps).connect(&driver.url).await.expect("a Chromium session");

    // 1. The page loads with no console error, and every view draws.
    c.goto(&server.url).await.unwrap();
    wait_for(&c, "window.__explore && __explore.ready && __explore.frames >= 1", "the first frame").await;
    wait_for(&c, "__explore.renderPasses >= 2", "two passes of the path-traced sphere").await;
    settle(&c).await;
    let errors = severe(&browser_log(&c).await);
    assert!(errors.is_empty(), "console errors on load: {errors:?}");
    assert_eq!(js(&c, "return window.__exploreErrors;").await, json!([]));
    assert_eq!(js(&c, "return !!document.getElementById('lobe').getContext('webgl2');").await, json!(true), "WebGL2");
    let before = canvas_stats(&c).await;
    assert_all_drawn(&before, "after loading");

    // 2. A value read back from the page agrees with `brdfkit eval`.
    let (page, cli) = probe_agrees_with_eval(&c, None, "GGX gold").await;
    println!("read back: page f = {page:?}, brdfkit eval f = {cli:?}");
    // And a point of the plotted in-plane curve (luminance of f at theta_v = -45 degrees).
    let curve =
        js(&c, "const v = __explore.views[__explore.active]; return [v.curves.in_plane[45], __explore.theta_i];").await;
    let (lum, ti) = (curve[0].as_f64().unwrap(), curve[1].as_f64().unwrap().to_radians());
    let t = (-90.0 + 180.0 * 45.0 / 180.0f64).to_radians();
    let gold = js(&c, "return JSON.stringify(__explore.byId['gallery/ggx-gold'].material);").await;
    let f = brdfkit_eval(gold.as_str().unwrap(), &[t.sin(), 0.0, t.cos()], &[ti.sin(), 0.0, ti.cos()]);
    let expect = 0.212671 * f[0] + 0.715160 * f[1] + 0.072169 * f[2];
    assert!((lum - expect).abs() <= 2e-4 * expect, "plotted {lum} vs brdfkit eval {expect}");

    // 3. Moving a slider (keyboard on the roughness slider: real input events) changes the lobe
    //    and the plots; each input event's time to the frame drawn is recorded by the page.
    let slider = c.find(Locator::Css(r#"input[type=range][data-path="distribution.alpha"]"#)).await.unwrap();
    let n0 = js(&c, "return __explore.latencies.length;").await.as_u64().unwrap();
    let mut latencies = Vec::new();
    for k in 0..12 {
        let frames = js(&c, "return __explore.frames;").await.as_u64().unwrap();
        slider.send_keys(&fantoccini::key::Key::Right).await.unwrap();
        wait_for(&c, &format!("__explore.frames > {frames} && !__explore.inflight && !__explore.dirty"), "a redraw")
            .await;
        let l = js(&c, "return __explore.latencies[__explore.latencies.length - 1];").await.as_f64().unwrap();
        if k > 0 {
            latencies.push(l); // the first also builds the render job and the albedo cache entry
        }
    }
    assert!(js(&c, "return __explore.latencies.length;").await.as_u64().unwrap() > n0);
    let timings = js(&c, "return __explore.timings.slice(-11);").await;
    let t = |k: &str| {
        let mut v: Vec<f64> = timings.as_array().unwrap().iter().map(|x| x[k].as_f64().unwrap()).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "  medians: waiting {:.1} ms, requests {:.1} ms (server computing {:.1} ms), drawing {:.1} ms",
        t("queued"),
        t("fetch"),
        t("server"),
        t("draw")
    );
    println!("  drawing, last move: {}", timings.as_array().unwrap().last().unwrap()["parts"]);
    println!("  load average: {}", std::fs::read_to_string("/proc/loadavg").unwrap_or_default().trim());
    latencies.sort_by(f64::total_cmp);
    println!(
        "slider (GGX alpha, one analytic material, every view): input event to frame drawn, {} moves: median {:.1} ms, max {:.1} ms",
        latencies.len(),
        latencies[latencies.len() / 2],
        latencies[latencies.len() - 1]
    );
    let alpha = js(&c, "return __explore.edits['gallery/ggx-gold'].distribution.alpha;").await.as_f64().unwrap();
    assert!(alpha > 0.2, "the slider moved alpha up, to {alpha}");
    wait_for(&c, "__explore.renderPasses >= 1", "a render").await;
    let after = canvas_stats(&c).await;
    assert_all_drawn(&after, "after the slider");
    for id in
        ["lobe", "polar-in", "polar-across", "plot-theta-h", "plot-theta-d", "plot-theta-v", "slice", "sphere-point"]
    {
        assert_ne!(before[id]["hash"], after[id]["hash"], "view {id} did not change when the slider moved");
    }
    probe_agrees_with_eval(&c, None, "GGX gold, edited").await;

    // 4. Every model of the schema opens and edits through the panel's model choice.
    let models = js(&c, "return __explore.models.models.map(m => m.name);").await;
    for m in models.as_array().unwrap() {
        let m = m.as_str().unwrap();
        if m == "measured" {
            continue; // its example names a file outside --data; measured files are opened below
        }
        let frames = js(&c, "return __explore.frames;").await.as_u64().unwrap();
        js(&c, &format!(r#"const s = document.querySelector('select[data-path="type"]'); s.value = "{m}"; s.dispatchEvent(new Event('change'));"#)).await;
        wait_for(&c, &format!("__explore.frames > {frames} && !__explore.inflight && !__explore.dirty"), m).await;
        let st = js(&c, "return [__explore.edits[__explore.active].type, JSON.stringify(__explore.errors), document.querySelectorAll('#params input, #params select').length];").await;
        assert_eq!(st[0], m, "model {m}");
        assert_eq!(st[1], "{}", "model {m}: {}", st[1]);
        assert!(st[2].as_u64().unwrap() >= 2, "model {m}: no controls in the panel");
        let stats = canvas_stats(&c).await;
        for id in ["polar-in", "plot-theta-v", "sphere-point"] {
            assert!(stats[id]["differ"].as_f64().unwrap() > 0.0, "model {m}: {id} is blank");
        }
        // Edit one slider of the model, if it has one, and check the page follows.
        let edited = js(&c, r#"
            const s = document.querySelector('#params input[type=range]');
            if (!s) return false;
            s.value = String(Math.min(1000, Number(s.value) + 150)); s.dispatchEvent(new Event('input')); return true;"#).await;
        if edited == json!(true) {
            settle(&c).await;
            assert_eq!(js(&c, "return JSON.stringify(__explore.errors);").await, "{}", "model {m} after an edit");
        }
        probe_agrees_with_eval(&c, None, m).await;
    }

    // 5. A measured file opens from the list; several materials are compared at once.
    let frames = js(&c, "return __explore.frames;").await.as_u64().unwrap();
    js(&c, r#"document.querySelector('.mat[data-id="data/acryl_blue.brdf"] .name').click();"#).await;
    wait_for(
        &c,
        &format!("__explore.frames > {frames} && !__explore.inflight && !__explore.dirty"),
        "the measured file",
    )
    .await;
    js(&c, r#"const cb = document.querySelector('.mat[data-id="gallery/lambertian"] input'); cb.click();"#).await;
    settle(&c).await;
    assert_eq!(js(&c, "return JSON.stringify(__explore.errors);").await, "{}");
    let shown = js(&c, "return __explore.shown.length;").await.as_u64().unwrap();
    assert!(shown >= 3, "three materials shown, got {shown}");
    let measured = format!(r#"{{"type":"measured","file":"{}"}}"#, acryl.display());
    probe_agrees_with_eval(&c, Some(&measured), "Cornell acryl_blue").await;
    let stats = canvas_stats(&c).await;
    assert_all_drawn(&stats, "with the measured file");
    for (id, path) in [("data/copper.binary", &merl), ("data/grey.csv", &csv)] {
        let frames = js(&c, "return __explore.frames;").await.as_u64().unwrap();
        js(&c, &format!(r#"document.querySelector('.mat[data-id="{id}"] .name').click();"#)).await;
        wait_for(&c, &format!("__explore.frames > {frames} && !__explore.inflight && !__explore.dirty"), id).await;
        assert_eq!(js(&c, "return JSON.stringify(__explore.errors);").await, "{}", "{id}");
        let m = format!(r#"{{"type":"measured","file":"{}"}}"#, path.display());
        probe_agrees_with_eval(&c, Some(&m), id).await;
        let stats = canvas_stats(&c).await;
        for v in ["lobe", "polar-in", "plot-theta-v", "slice", "sphere-point"] {
            assert!(stats[v]["differ"].as_f64().unwrap() > 0.0, "{id}: {v} is blank");
        }
    }
    // Back to three materials compared (gold, the Cornell file, the Lambertian) for the picture.
    js(&c, r#"for (const id of ['data/copper.binary', 'data/grey.csv']) document.querySelector(`.mat[data-id="${id}"] input`).click();"#).await;
    settle(&c).await;

    // 6. Editing the JSON to an invalid value shows the server's message beside it.
    js(&c, r#"document.querySelector('.mat[data-id="gallery/ggx-gold"] .name').click();"#).await;
    settle(&c).await;
    browser_log(&c).await; // start a fresh log
    let ta = c.find(Locator::Id("json")).await.unwrap();
    ta.clear().await.unwrap();
    ta.send_keys(r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":-0.1},"fresnel":{"type":"none"}}"#)
        .await
        .unwrap();
    wait_for(
        &c,
        "document.getElementById('json-error').textContent.startsWith('distribution.alpha')",
        "the validation message",
    )
    .await;
    let msg = js(&c, "return document.getElementById('json-error').textContent;").await;
    assert_eq!(
        msg.as_str().unwrap(),
        "distribution.alpha: must be a roughness alpha in [0.0001, 10], got -0.1",
        "the page shows the server's message"
    );
    // The only console entry is the 400 of that validation request.
    let errors = severe(&browser_log(&c).await);
    assert!(
        errors.iter().all(|e| e.contains("/api/validate") && e.contains("400")),
        "unexpected console errors: {errors:?}"
    );
    // Fixing it applies it.
    ta.clear().await.unwrap();
    ta.send_keys(r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.35},"fresnel":{"type":"conductor","material":"Au"}}"#).await.unwrap();
    wait_for(&c, "document.getElementById('json-error').textContent === '' && __explore.edits['gallery/ggx-gold'].distribution.alpha === 0.35", "the fixed JSON").await;
    settle(&c).await;

    // 7. A screenshot for the README: gold, the Cornell file and the Lambertian compared.
    js(&c, "document.activeElement.blur();").await;
    let frames = js(&c, "return __explore.renderPasses;").await.as_u64().unwrap();
    wait_for(
        &c,
        &format!(
            "__explore.renderPasses >= {} && document.getElementById('env-status').textContent.startsWith('pass 24/')",
            frames + 1
        ),
        "the finished render",
    )
    .await;
    settle(&c).await;
    let errors = severe(&browser_log(&c).await);
    assert!(errors.is_empty(), "console errors: {errors:?}");
    let png = c.screenshot().await.unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/images/explore.png");
    write_atomic(&out, &png);
    println!("screenshot: {} ({} bytes)", out.display(), png.len());

    c.close().await.unwrap();
    drop(driver);
    assert!(server.interrupt().success());
    let _ = std::fs::remove_dir_all(&dir);
}

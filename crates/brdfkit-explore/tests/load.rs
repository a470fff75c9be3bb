//! Load: 1,000 requests over the mixed endpoints of the page, 64 at a time, against a server on
//! a loopback port. Every request must succeed (0 errors); the latency percentiles are printed
//! (run with `-- --nocapture` to see them), not asserted: speed is not a test's business.

mod common;

use common::*;
use serde_json::json;
use std::sync::Arc;
use std::time::{Duration, Instant};

const REQUESTS: usize = 1000;
const CONCURRENCY: usize = 64;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_thousand_mixed_requests_64_at_a_time_without_an_error() {
    let s = Server::with_data();
    let c = client();
    let url = Arc::new(s.url.clone());
    let gallery: Vec<String> = brdfkit::catalog::GALLERY.iter().map(|(n, _)| format!("gallery/{n}")).collect();
    let gallery = Arc::new(gallery);
    let sem = Arc::new(tokio::sync::Semaphore::new(CONCURRENCY));
    let mut tasks = tokio::task::JoinSet::new();
    let start = Instant::now();
    for i in 0..REQUESTS {
        let permit = sem.clone().acquire_owned().await.unwrap();
        let (c, url, gallery) = (c.clone(), url.clone(), gallery.clone());
        tasks.spawn(async move {
            let _permit = permit;
            let m = &gallery[i % gallery.len()];
            let theta = (i * 7 % 90) as f64;
            let t0 = Instant::now();
            let kind = i % 12;
            let req = match kind {
                0 => c.get(format!("{url}/")),
                1 => c.get(format!("{url}/assets/app.js")),
                2 => c.get(format!("{url}/api/materials")),
                3 => c.get(format!("{url}/api/models")),
                4 | 5 => c.post(format!("{url}/api/views")).json(&json!({
                    "material": m, "theta_i_deg": theta, "phi_i_deg": i % 360, "albedo": i % 24 == 4, "probe": [30, 180]
                })),
                6 => {
                    let pairs: Vec<[f64; 6]> =
                        (0..256).map(|k| [0.1 * (k % 7) as f64, 0.2, 1.0, -0.3, 0.1 * (k % 5) as f64, 1.0]).collect();
                    c.post(format!("{url}/api/eval")).json(&json!({"material": m, "pairs": pairs}))
                }
                7 => c.post(format!("{url}/api/lobe")).json(&json!({"material": m, "theta_i_deg": theta})),
                8 => c.post(format!("{url}/api/curves")).json(&json!({"material": m, "theta_i_deg": theta})),
                9 => c.post(format!("{url}/api/slice")).json(&json!({"material": m})),
                10 => c.post(format!("{url}/api/validate")).json(&json!({"material": m})),
                _ => {
                    if i % 48 == 11 {
                        // A measured table (loaded once, then cached) and a render start.
                        c.post(format!("{url}/api/views")).json(&json!({"material": "data/merl/copper.binary", "theta_i_deg": theta}))
                    } else if i % 48 == 23 {
                        c.post(format!("{url}/api/render"))
                            .json(&json!({"material": m, "size": 32, "passes": 2, "spp": 1, "session": format!("load-{}", i % 4)}))
                    } else {
                        c.post(format!("{url}/api/sphere")).json(&json!({"material": m, "theta_i_deg": theta}))
                    }
                }
            };
            let result = match req.send().await {
                Ok(r) => {
                    let st = r.status();
                    match r.bytes().await {
                        Ok(b) if st.is_success() && !b.is_empty() => Ok(()),
                        Ok(b) => Err(format!("request {i} (kind {kind}): {st} {}", String::from_utf8_lossy(&b))),
                        Err(e) => Err(format!("request {i} (kind {kind}): body: {e}")),
                    }
                }
                Err(e) => Err(format!("request {i} (kind {kind}): {e}")),
            };
            (t0.elapsed(), result)
        });
    }
    let mut latencies = Vec::with_capacity(REQUESTS);
    let mut errors = Vec::new();
    while let Some(r) = tasks.join_next().await {
        let (dt, res) = r.expect("a request task panicked");
        latencies.push(dt);
        if let Err(e) = res {
            errors.push(e);
        }
    }
    let wall = start.elapsed();
    latencies.sort();
    let pct = |p: f64| latencies[((latencies.len() as f64 * p).ceil() as usize).clamp(1, latencies.len()) - 1];
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "load: {REQUESTS} requests, {CONCURRENCY} concurrent, {} errors, {:.2} s, {:.0} requests/s; latency p50 {:.1} ms, p90 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
        errors.len(),
        wall.as_secs_f64(),
        REQUESTS as f64 / wall.as_secs_f64(),
        ms(pct(0.50)),
        ms(pct(0.90)),
        ms(pct(0.99)),
        ms(*latencies.last().unwrap())
    );
    assert_eq!(latencies.len(), REQUESTS);
    assert!(
        errors.is_empty(),
        "{} of {REQUESTS} requests failed; first: {:?}",
        errors.len(),
        &errors[..errors.len().min(5)]
    );
}

//! `brdfkit explore` as a program: the `listening:` line, a page and an API answer on the
//! loopback port, a clean stop on SIGINT (Ctrl-C), and one-line errors for bad arguments.

mod explore_support;

use explore_support::*;

mod common;
use common::*;

#[test]
fn serves_the_page_and_stops_cleanly_on_ctrl_c() {
    let mut e = Explorer::start(&[]);
    let (st, body) = http(&e.addr, "GET", "/", "");
    assert_eq!(st, 200);
    assert!(body.contains("<title>brdfkit explore</title>"), "{body}");
    let (st, body) = http(&e.addr, "GET", "/assets/app.js", "");
    assert_eq!(st, 200);
    assert!(body.contains("/api/views"));
    let (st, body) = http(&e.addr, "POST", "/api/validate", r#"{"material":{"type":"lambertian","reflectance":2e7}}"#);
    assert_eq!(st, 400, "{body}");
    assert!(body.contains("reflectance: must be a non-negative colour"), "{body}");
    // A render in progress does not hold up the stop.
    let (st, _) = http(&e.addr, "POST", "/api/render", r#"{"material":"gallery/ggx-gold","passes":1000,"size":256}"#);
    assert_eq!(st, 200);
    let status = e.interrupt();
    assert!(status.success(), "exit status {status:?}");
}

fn fails_with(args: &[&str], needle: &str) {
    one_line_error(&brdfkit(&[&["explore"], args].concat()), needle);
}

#[test]
fn bad_arguments_are_one_line_errors() {
    fails_with(&["--host", "localhost-ish", "--port", "0"], "--host must be an IP address");
    fails_with(&["--port", "0", "no-such-material.json"], "cannot read material file 'no-such-material.json'");
    fails_with(&["--port", "0", r#"{"type":"ggx"}"#], "unknown variant `ggx`");
    fails_with(&["--port", "0", "--data", "/no/such/folder"], "--data '/no/such/folder'");
    fails_with(&["--port", "0", "--env", "/no/such.exr"], "--env");
    fails_with(&["--port", "70000"], "70000");
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    fails_with(&["--port", &port], "cannot listen on 127.0.0.1:");
}

#[test]
fn lists_what_the_command_line_names() {
    let data = shared_data();
    let acryl = data.join("brdfs/cornell/acryl_blue.brdf");
    let fits = data.join("merl-fits/materials.jsonl");
    let e = Explorer::start(&[
        acryl.to_str().unwrap(),
        fits.to_str().unwrap(),
        r#"{"type":"lambertian","reflectance":0.3}"#,
    ]);
    let (st, body) = http(&e.addr, "GET", "/api/materials", "");
    assert_eq!(st, 200);
    let v: serde_json::Value = serde_json::from_str(&body).unwrap();
    let list = v["materials"].as_array().unwrap();
    let group = |g: &str| list.iter().filter(|m| m["group"] == g).count();
    assert_eq!(group("command-line"), 2, "{body}");
    assert_eq!(group("fitted"), 100);
    assert_eq!(group("gallery"), brdfkit::catalog::GALLERY.len());
    let (st, body) = http(&e.addr, "POST", "/api/views", r#"{"material":"cli/0","lobe_n_theta":4,"lobe_n_phi":4}"#);
    assert_eq!(st, 200, "{body}");
    let (st, body) = http(&e.addr, "POST", "/api/views", r#"{"material":"cli/1#42","lobe_n_theta":4,"lobe_n_phi":4}"#);
    assert_eq!(st, 200, "{body}");
}

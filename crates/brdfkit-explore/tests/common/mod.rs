//! What the explorer's tests share: a data folder with every measured format, and a server
//! started in-process on a free loopback port.
#![allow(dead_code)]

use brdfkit::material::MaterialDesc;
use brdfkit::measured::tabulate::tabulate_fn;
use brdfkit::{Rgb, TransportMode};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The shared measured data beside the repository; the tests fail loudly without it.
pub fn shared_data() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data");
    assert!(
        p.join("brdfs/cornell/acryl_blue.brdf").is_file(),
        "the shared measured data is missing: expected ../shared/data beside the repository (at {})",
        p.display()
    );
    p
}

/// The GGX material tabulated into the test's MERL file.
pub const MERL_SOURCE: &str =
    r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","material":"Cu"}}"#;

/// A folder laid out once per test binary:
///   merl/copper.binary        MERL table of MERL_SOURCE
///   cornell/acryl_blue.brdf   copied from the shared data
///   csv/grey.csv              angle CSV of a Lambertian 0.5
///   descriptions/rough.json   a description referring to ../merl/copper.binary
///   descriptions/gold.toml    a TOML description
///   descriptions/outside.json a description referring to a file outside the folder
///   fits/three.jsonl          three fitted materials ({"name", "material"} lines)
///   link-out.binary           a symbolic link to a file outside the folder
///   notes.txt                 not a material
/// and beside it, outside the folder: outside/secret.binary (a copy of the MERL table).
pub fn data_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        // The folder outlives the run (a static is never dropped): remove those of earlier runs.
        sweep_stale("brdfkit-explore-test-");
        let base = std::env::temp_dir().join(format!("brdfkit-explore-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let d = base.join("data");
        for sub in ["merl", "cornell", "csv", "descriptions", "fits"] {
            std::fs::create_dir_all(d.join(sub)).unwrap();
        }
        std::fs::create_dir_all(base.join("outside")).unwrap();
        let bsdf = MaterialDesc::from_json_str(MERL_SOURCE).unwrap().build().unwrap();
        let (table, _) = tabulate_fn(&|wo, wi| bsdf.f(wo, wi, TransportMode::Radiance));
        let bytes = table.to_bytes();
        std::fs::write(d.join("merl/copper.binary"), &bytes).unwrap();
        std::fs::write(base.join("outside/secret.binary"), &bytes).unwrap();
        std::fs::copy(shared_data().join("brdfs/cornell/acryl_blue.brdf"), d.join("cornell/acryl_blue.brdf")).unwrap();
        std::fs::write(d.join("csv/grey.csv"), angle_csv(0.5)).unwrap();
        std::fs::write(
            d.join("descriptions/rough.json"),
            r#"{"type":"measured","file":"../merl/copper.binary","interpolate":true}"#,
        )
        .unwrap();
        std::fs::write(
            d.join("descriptions/gold.toml"),
            "type = \"microfacet\"\n[distribution]\ntype = \"ggx\"\nalpha = 0.1\n[fresnel]\ntype = \"conductor\"\nmaterial = \"Au\"\n",
        )
        .unwrap();
        std::fs::write(
            d.join("descriptions/outside.json"),
            r#"{"type":"measured","file":"../../outside/secret.binary"}"#,
        )
        .unwrap();
        let fits = std::fs::read_to_string(shared_data().join("merl-fits/materials.jsonl")).unwrap();
        let three: Vec<&str> = fits.lines().take(3).collect();
        std::fs::write(d.join("fits/three.jsonl"), three.join("\n") + "\n").unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink(base.join("outside/secret.binary"), d.join("link-out.binary")).unwrap();
        std::fs::write(d.join("notes.txt"), "not a material\n").unwrap();
        d
    })
}

/// Rows theta_i, phi_i, theta_o, phi_o, r, g, b of a constant BRDF (a Lambertian of albedo
/// `rho`) on a grid of angles.
fn angle_csv(rho: f64) -> String {
    let f = rho / std::f64::consts::PI;
    let mut s = String::from("# theta_i,phi_i,theta_o,phi_o,r,g,b\n");
    for ti in 0..9 {
        for to in 0..9 {
            for po in 0..12 {
                let (ti, to, po) = (ti as f64 * 0.17, to as f64 * 0.17, po as f64 * 0.52);
                s += &format!("{ti},0,{to},{po},{f},{f},{f}\n");
            }
        }
    }
    s
}

/// A running server: its base URL; stopped when dropped.
pub struct Server {
    pub url: String,
    pub app: std::sync::Arc<brdfkit_explore::api::App>,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Server {
    pub fn start(config: brdfkit_explore::Config) -> Server {
        let app = brdfkit_explore::build(&config).expect("the server's state builds");
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        let (addr_tx, addr_rx) = std::sync::mpsc::channel();
        let a = app.clone();
        let thread = std::thread::spawn(move || {
            let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
            rt.block_on(async move {
                let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
                addr_tx.send(listener.local_addr().unwrap()).unwrap();
                brdfkit_explore::serve(listener, a, async move {
                    let _ = rx.await;
                })
                .await
                .unwrap();
            });
        });
        let addr = addr_rx.recv().expect("the server binds");
        Server { url: format!("http://{addr}"), app, stop: Some(tx), thread: Some(thread) }
    }

    /// With the test data folder and nothing on the command line.
    pub fn with_data() -> Server {
        Server::start(brdfkit_explore::Config {
            data: Some(data_dir().to_path_buf()),
            render_threads: 1,
            ..Default::default()
        })
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

pub fn client() -> reqwest::Client {
    reqwest::Client::builder().no_proxy().timeout(std::time::Duration::from_secs(60)).build().unwrap()
}

/// Relative difference of two RGB values, with an absolute floor.
pub fn rel_diff(a: [f64; 3], b: Rgb) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).abs() / (b[k].abs().max(1e-6))).fold(0.0, f64::max)
}

/// Remove the folders `PREFIX-PID` of the system's temporary folder whose process has exited
/// (no `/proc/PID`); where there is no `/proc`, nothing.
fn sweep_stale(prefix: &str) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else { return };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = name.strip_prefix(prefix).and_then(|p| p.parse::<u32>().ok()) else { continue };
        if pid != std::process::id() && !Path::new("/proc").join(pid.to_string()).exists() {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

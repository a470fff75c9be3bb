//! brdfkit-explore: the interactive BRDF explorer of `brdfkit explore`.
//!
//! An HTTP server (axum on tokio) that serves one page (plain HTML, CSS and JavaScript embedded
//! in the binary; nothing is loaded from elsewhere) and the JSON API behind it. Every value the
//! page shows is computed here by the library's own models: f through the batch path
//! (`Bsdf::f_batch`), albedos through `Bsdf::rho_hd`, the environment-lit sphere by the
//! renderer's path tracer. The page's WebGL2 only draws the geometry (the lobe's radii come
//! from the server) and the 2D plots draw the server's curves.
//!
//! * `api` — routes and handlers (the API is documented in the README).
//! * `materials` — the list of materials, resolving a client's material, the BSDF cache.
//! * `paths` — path-safe access to the `--data` folder.
//! * `views` — the computations behind each view.
//! * `render_jobs` — progressive, cancellable renders.
//! * `schema` — machine-readable parameters and ranges (an adapter over `brdfkit::catalog`).
//! * `export` — export formats (JSON; the hook for Mitsuba and pbrt-v4).
//! * `assets` — the page.

pub mod api;
pub mod assets;
pub mod error;
pub mod export;
pub mod materials;
pub mod paths;
pub mod render_jobs;
pub mod schema;
pub mod views;

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;

/// Largest request body, in bytes (413 beyond).
pub const MAX_BODY_BYTES: usize = 8 << 20;

/// How the server is set up.
#[derive(Clone, Debug, Default)]
pub struct Config {
    /// Materials named on the command line: description files, inline JSON, measured files,
    /// fitted-material files (`.json` with a `material` field, or `.jsonl`).
    pub materials: Vec<String>,
    /// The data folder: every measured file and description under it is listed, and material
    /// descriptions may refer only to files under it.
    pub data: Option<PathBuf>,
    /// Environment map (lat-long EXR) for the path-traced sphere; the built-in studio if none.
    pub env: Option<PathBuf>,
    /// Threads of the render pool (0: one less than the cores, at least one).
    pub render_threads: usize,
}

/// Build the application state: the material list, the environment, the render pool.
pub fn build(config: &Config) -> Result<Arc<api::App>, String> {
    api::App::new(config).map(Arc::new)
}

/// Serve on a bound listener until `shutdown` completes; renders are cancelled on the way out.
pub async fn serve(
    listener: tokio::net::TcpListener,
    app: Arc<api::App>,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let router = api::router(app.clone());
    let result = axum::serve(listener, router.into_make_service_with_connect_info::<SocketAddr>())
        .with_graceful_shutdown(shutdown)
        .await;
    app.jobs.cancel_all();
    result
}

/// Whether an address is a loopback address (127.0.0.0/8 or ::1).
pub fn is_loopback(addr: &std::net::IpAddr) -> bool {
    addr.is_loopback()
}

/// Run the server until Ctrl-C (SIGINT) or SIGTERM: build the state, bind `addr`, call
/// `announce` with the bound address (port 0 picks a free one), serve. Errors are one line.
pub fn run(config: &Config, addr: SocketAddr, announce: impl FnOnce(SocketAddr)) -> Result<(), String> {
    let app = build(config)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("explore-io")
        .build()
        .map_err(|e| format!("cannot start the server's runtime: {e}"))?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(addr)
            .await
            .map_err(|e| format!("cannot listen on {addr}: {}", brdfkit::material::io_reason(&e)))?;
        let local = listener.local_addr().map_err(|e| format!("cannot read the bound address: {e}"))?;
        announce(local);
        serve(listener, app, shutdown_signal()).await.map_err(|e| format!("server error: {e}"))
    })
}

/// Completes on Ctrl-C (SIGINT) or, on Unix, SIGTERM.
pub async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = term => {},
    }
}

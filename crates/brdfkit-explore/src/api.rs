//! Routes and handlers. Every request body is JSON (`ApiJson`), every failure a 4xx with
//! `{"error": "..."}`; the work of a request runs on tokio's blocking threads, at most
//! `compute_permits` at a time, so that a burst of requests queues instead of starving the
//! event loop. Angles in requests are degrees, in fields whose names end in `_deg`.

use crate::error::{ApiError, ApiJson};
use crate::materials::{BsdfCache, Catalogue, Resolved};
use crate::paths::DataRoot;
use crate::render_jobs::{JobState, Jobs, RenderSpec};
use crate::views;
use crate::{Config, MAX_BODY_BYTES, assets, export, schema};
use axum::Router;
use axum::extract::{DefaultBodyLimit, Path as UrlPath, Query, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use brdfkit::Bsdf;
use brdfkit::material::MaterialDesc;
use brdfkit_render::EnvMap;
use serde::Deserialize;
use serde_json::{Value, json};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::Semaphore;

/// Largest number of direction pairs of one `/api/eval`.
pub const MAX_PAIRS: usize = 65_536;
/// Largest number of directions of one grid (lobe, slice, sphere).
pub const MAX_GRID: usize = 1 << 18;
/// Largest number of points of a curve.
pub const MAX_CURVE: usize = 4096;
/// Largest number of albedo angles.
pub const MAX_ALBEDO_STEPS: usize = 360;
/// Largest number of albedo samples of one request (all angles together).
pub const MAX_ALBEDO_SAMPLES: usize = 1 << 22;
/// Largest side of a path-traced render, passes and samples per pass.
pub const MAX_RENDER_SIZE: usize = 512;
pub const MAX_RENDER_PASSES: u32 = 1024;
pub const MAX_RENDER_SPP: u32 = 64;
/// Largest file served from `--data`.
pub const MAX_DATA_FILE: u64 = 256 << 20;

/// The application state.
pub struct App {
    pub catalogue: Catalogue,
    pub cache: BsdfCache,
    pub jobs: Jobs,
    permits: Arc<Semaphore>,
    albedo: Mutex<HashMap<String, Arc<views::AlbedoOut>>>,
}

impl App {
    pub fn new(config: &Config) -> Result<App, String> {
        let data = match &config.data {
            Some(d) => Some(DataRoot::open(d)?),
            None => None,
        };
        let catalogue = Catalogue::new(&config.materials, data)?;
        let env = match &config.env {
            Some(p) => Arc::new(EnvMap::from_exr(p).map_err(|e| format!("--env: {e}"))?),
            None => Arc::new(EnvMap::studio(256)),
        };
        let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(2);
        let threads = if config.render_threads > 0 { config.render_threads } else { cores.saturating_sub(1).max(1) };
        Ok(App {
            catalogue,
            cache: BsdfCache::default(),
            jobs: Jobs::new(threads, env)?,
            permits: Arc::new(Semaphore::new(cores.max(2))),
            albedo: Mutex::new(HashMap::new()),
        })
    }

    /// The BSDF of a client's material, from the cache or built.
    pub fn bsdf(&self, material: &Value, origin: Option<&str>) -> Result<(Arc<Bsdf>, Resolved), ApiError> {
        let r = self.catalogue.resolve(material, origin)?;
        let b = self.cache.get_or_build(&r)?;
        Ok((b, r))
    }
}

/// Run `f` on a blocking thread once a compute permit is free.
async fn compute<T: Send + 'static>(
    app: &Arc<App>,
    f: impl FnOnce(&App) -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    let _permit = app
        .permits
        .clone()
        .acquire_owned()
        .await
        .map_err(|_| ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "the server is stopping"))?;
    let a = app.clone();
    tokio::task::spawn_blocking(move || f(&a))
        .await
        .map_err(|_| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "internal error while computing the request"))?
}

/// The request's material (built once, then cached) and `f` of it, on a blocking thread once a
/// compute permit is free: every view's handler is this with its own `f`.
async fn on_material<T: Send + 'static>(
    app: &Arc<App>,
    material: Value,
    origin: Option<String>,
    f: impl FnOnce(&App, &Bsdf, &str) -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    compute(app, move |app| {
        let (bsdf, res) = app.bsdf(&material, origin.as_deref())?;
        f(app, &bsdf, &res.key)
    })
    .await
}

/// All routes.
pub fn router(app: Arc<App>) -> Router {
    Router::new()
        .route("/", get(|| async { static_asset("index.html") }))
        .route("/assets/{name}", get(|UrlPath(name): UrlPath<String>| async move { static_asset(&name) }))
        .route("/api/info", get(info))
        .route("/api/models", get(|| async { axum::Json(schema::models_json()) }))
        .route("/api/materials", get(list_materials))
        .route("/api/validate", post(validate))
        .route("/api/eval", post(eval))
        .route("/api/lobe", post(lobe))
        .route("/api/curves", post(curves))
        .route("/api/slice", post(slice))
        .route("/api/albedo", post(albedo))
        .route("/api/sphere", post(sphere))
        .route("/api/views", post(views_all))
        .route("/api/render", post(render_start))
        .route("/api/render/{id}", get(render_get).delete(render_cancel))
        .route("/api/export", post(export_material))
        .route("/data/{*path}", get(data_file))
        .fallback(|| async { ApiError::not_found("no such route (see the API in the README)") })
        .method_not_allowed_fallback(|| async {
            ApiError::new(StatusCode::METHOD_NOT_ALLOWED, "method not allowed on this route")
        })
        .layer(DefaultBodyLimit::max(MAX_BODY_BYTES))
        .with_state(app)
}

fn static_asset(name: &str) -> Response {
    match assets::get(name) {
        Some((mime, body)) => (
            [
                (header::CONTENT_TYPE, HeaderValue::from_static(mime)),
                (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
            ],
            body,
        )
            .into_response(),
        None => ApiError::not_found(format!("no asset '{name}'")).into_response(),
    }
}

async fn info(State(app): State<Arc<App>>) -> axum::Json<Value> {
    let exports: Vec<Value> = export::FORMATS
        .iter()
        .map(|f| json!({"format": f.name, "label": f.label, "available": f.available, "reason": f.reason}))
        .collect();
    axum::Json(json!({
        "name": "brdfkit explore",
        "version": env!("CARGO_PKG_VERSION"),
        "data": app.catalogue.data.is_some(),
        "environment": app.jobs.env_name(),
        "exports": exports,
        "limits": {
            "body_bytes": MAX_BODY_BYTES, "pairs": MAX_PAIRS, "grid": MAX_GRID, "curve": MAX_CURVE,
            "albedo_steps": MAX_ALBEDO_STEPS, "albedo_samples": MAX_ALBEDO_SAMPLES, "render_size": MAX_RENDER_SIZE,
            "render_passes": MAX_RENDER_PASSES, "render_spp": MAX_RENDER_SPP
        }
    }))
}

async fn list_materials(State(app): State<Arc<App>>) -> axum::Json<Value> {
    let list: Vec<Value> = app.catalogue.entries.iter().map(|e| e.to_json()).collect();
    axum::Json(json!({ "materials": list }))
}

// ---------------------------------------------------------------------------------------------
// Checks of request values

fn angle(name: &str, v: f64, lo: f64, hi: f64) -> Result<f64, ApiError> {
    if !v.is_finite() || v < lo || v > hi {
        return Err(ApiError::bad_request(format!("{name}: must be an angle in degrees in [{lo}, {hi}], got {v}")));
    }
    Ok(v.to_radians())
}

fn count(name: &str, v: usize, lo: usize, hi: usize) -> Result<usize, ApiError> {
    if v < lo {
        return Err(ApiError::bad_request(format!("{name}: must be at least {lo}, got {v}")));
    }
    if v > hi {
        return Err(ApiError::too_large(format!("{name}: {v} is more than the limit of {hi}")));
    }
    Ok(v)
}

fn grid(name: &str, n: usize) -> Result<(), ApiError> {
    if n > MAX_GRID {
        return Err(ApiError::too_large(format!(
            "{name}: a grid of {n} directions is more than the limit of {MAX_GRID}"
        )));
    }
    Ok(())
}

fn exposure(v: f64) -> Result<f64, ApiError> {
    if !v.is_finite() || v.abs() > 20.0 {
        return Err(ApiError::bad_request(format!("exposure: must be a number of stops in [-20, 20], got {v}")));
    }
    Ok(v)
}

fn d45() -> f64 {
    45.0
}
fn d90() -> f64 {
    90.0
}

// ---------------------------------------------------------------------------------------------
// Requests

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ValidateReq {
    #[serde(default)]
    material: Option<Value>,
    /// The description as text (so that a syntax error is reported as the library reports it).
    #[serde(default)]
    text: Option<String>,
    #[serde(default)]
    origin: Option<String>,
}

/// Parse a validate/export request's material: text or value.
fn material_of(material: Option<Value>, text: Option<String>) -> Result<Value, ApiError> {
    match (material, text) {
        (Some(m), None) => Ok(m),
        (None, Some(t)) => {
            let desc = MaterialDesc::from_json_str(&t).map_err(|e| ApiError::from_desc("", e))?;
            // Keep the text's own spelling (file paths as written) for resolution.
            let v: Value = serde_json::from_str(&t).unwrap_or_else(|_| desc.to_value());
            Ok(v)
        }
        (Some(_), Some(_)) => Err(ApiError::bad_request("give either `material` or `text`, not both")),
        (None, None) => Err(ApiError::bad_request("missing field `material` (or `text`)")),
    }
}

async fn validate(
    State(app): State<Arc<App>>,
    ApiJson(req): ApiJson<ValidateReq>,
) -> Result<axum::Json<Value>, ApiError> {
    let material = material_of(req.material, req.text)?;
    let out = compute(&app, move |app| {
        let desc = match &material {
            Value::Object(_) => {
                Some(MaterialDesc::from_value(material.clone()).map_err(|e| ApiError::from_desc("", e))?)
            }
            _ => None,
        };
        let (bsdf, _) = app.bsdf(&material, req.origin.as_deref()).map_err(strip_prefix)?;
        Ok(json!({
            "ok": true,
            "normalized": desc.map(|d| d.to_value()).unwrap_or(Value::Null),
            "transmits": views::transmits(&bsdf),
            "delta_only": views::delta_only(&bsdf),
        }))
    })
    .await?;
    Ok(axum::Json(out))
}

/// Validation reports paths of the description itself, without the `material.` prefix.
fn strip_prefix(mut e: ApiError) -> ApiError {
    if let Some(p) = &e.path {
        let stripped = p.strip_prefix("material.").unwrap_or(p).to_string();
        e.message = e.message.replacen(&format!("{p}:"), &format!("{stripped}:"), 1);
        e.path = Some(stripped);
    }
    e
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EvalReq {
    material: Value,
    #[serde(default)]
    origin: Option<String>,
    /// `[wo_x, wo_y, wo_z, wi_x, wi_y, wi_z]` per pair, local frame (normalised here).
    pairs: Vec<[f64; 6]>,
}

async fn eval(State(app): State<Arc<App>>, ApiJson(req): ApiJson<EvalReq>) -> Result<axum::Json<Value>, ApiError> {
    count("pairs", req.pairs.len(), 1, MAX_PAIRS)?;
    let out = compute(&app, move |app| {
        let mut pairs = views::Pairs::with_capacity(req.pairs.len());
        for (i, p) in req.pairs.iter().enumerate() {
            let unit = |v: brdfkit::Vec3, what: &str| {
                brdfkit::geometry::try_normalize(v).filter(|d| d.is_finite()).ok_or_else(|| {
                    ApiError::bad_request(format!("pairs[{i}]: {what} must be a finite, non-zero vector"))
                })
            };
            let wo = unit(brdfkit::Vec3::new(p[0], p[1], p[2]), "wo")?;
            let wi = unit(brdfkit::Vec3::new(p[3], p[4], p[5]), "wi")?;
            pairs.push(wo, wi);
        }
        let (bsdf, _) = app.bsdf(&req.material, req.origin.as_deref())?;
        Ok(json!({ "f": pairs.eval(&bsdf) }))
    })
    .await?;
    Ok(axum::Json(out))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LobeReq {
    material: Value,
    #[serde(default)]
    origin: Option<String>,
    #[serde(default = "d45")]
    theta_i_deg: f64,
    #[serde(default)]
    phi_i_deg: f64,
    #[serde(default = "lobe_n_theta")]
    n_theta: usize,
    #[serde(default = "lobe_n_phi")]
    n_phi: usize,
}

fn lobe_n_theta() -> usize {
    48
}
fn lobe_n_phi() -> usize {
    96
}

async fn lobe(
    State(app): State<Arc<App>>,
    ApiJson(r): ApiJson<LobeReq>,
) -> Result<axum::Json<views::LobeOut>, ApiError> {
    let ti = angle("theta_i_deg", r.theta_i_deg, 0.0, 90.0)?;
    let pi = angle("phi_i_deg", r.phi_i_deg, -360.0, 360.0)?;
    count("n_theta", r.n_theta, 2, 1024)?;
    count("n_phi", r.n_phi, 3, 2048)?;
    grid("n_theta x n_phi", (2 * r.n_theta + 1) * r.n_phi)?;
    let out = on_material(&app, r.material, r.origin, move |_, bsdf, _| {
        Ok(views::lobe_out(bsdf, ti, pi, r.n_theta, r.n_phi))
    })
    .await?;
    Ok(axum::Json(out))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CurvesReq {
    material: Value,
    #[serde(default)]
    origin: Option<String>,
    #[serde(default = "d45")]
    theta_i_deg: f64,
    #[serde(default)]
    phi_i_deg: f64,
    /// theta_h of the f(theta_d) curve.
    #[serde(default)]
    theta_h_deg: f64,
    /// theta_d of the f(theta_h) curve.
    #[serde(default = "d45")]
    theta_d_deg: f64,
    #[serde(default = "d90")]
    phi_d_deg: f64,
    #[serde(default = "curve_n")]
    n: usize,
}

fn curve_n() -> usize {
    180
}

fn curve_params(ti: f64, pi: f64, th: f64, td: f64, pd: f64, n: usize) -> Result<views::CurveParams, ApiError> {
    Ok(views::CurveParams {
        theta_i: angle("theta_i_deg", ti, 0.0, 90.0)?,
        phi_i: angle("phi_i_deg", pi, -360.0, 360.0)?,
        theta_h: angle("theta_h_deg", th, 0.0, 90.0)?,
        theta_d: angle("theta_d_deg", td, 0.0, 90.0)?,
        phi_d: angle("phi_d_deg", pd, -360.0, 360.0)?,
        n: count("n", n, 2, MAX_CURVE)?,
    })
}

async fn curves(
    State(app): State<Arc<App>>,
    ApiJson(r): ApiJson<CurvesReq>,
) -> Result<axum::Json<views::Curves>, ApiError> {
    let p = curve_params(r.theta_i_deg, r.phi_i_deg, r.theta_h_deg, r.theta_d_deg, r.phi_d_deg, r.n)?;
    let out = on_material(&app, r.material, r.origin, move |_, bsdf, _| Ok(views::curves(bsdf, &p))).await?;
    Ok(axum::Json(out))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SliceReq {
    material: Value,
    #[serde(default)]
    origin: Option<String>,
    #[serde(default = "d90")]
    phi_d_deg: f64,
    #[serde(default = "slice_size")]
    size: usize,
}

fn slice_size() -> usize {
    64
}

async fn slice(
    State(app): State<Arc<App>>,
    ApiJson(r): ApiJson<SliceReq>,
) -> Result<axum::Json<views::SliceOut>, ApiError> {
    let pd = angle("phi_d_deg", r.phi_d_deg, -360.0, 360.0)?;
    count("size", r.size, 1, 4096)?;
    grid("size x size", r.size * r.size)?;
    let out = on_material(&app, r.material, r.origin, move |_, bsdf, _| Ok(views::slice_out(bsdf, pd, r.size))).await?;
    Ok(axum::Json(out))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AlbedoReq {
    material: Value,
    #[serde(default)]
    origin: Option<String>,
    #[serde(default = "albedo_steps")]
    steps: usize,
    #[serde(default)]
    phi_deg: f64,
    /// Samples per angle (an estimate with its standard error); by default `Bsdf::rho_hd`.
    #[serde(default)]
    samples: Option<usize>,
}

fn albedo_steps() -> usize {
    24
}

/// rho(theta_o), cached per material (it does not depend on the incident direction).
fn albedo_cached(
    app: &App,
    bsdf: &Bsdf,
    key: &str,
    steps: usize,
    phi: f64,
    samples: Option<usize>,
) -> Arc<views::AlbedoOut> {
    let k = format!("{steps}:{phi}:{samples:?}:{key}");
    if let Some(v) = app.albedo.lock().unwrap_or_else(|p| p.into_inner()).get(&k) {
        return v.clone();
    }
    let v = Arc::new(views::albedo_out(bsdf, steps, phi, samples));
    let mut c = app.albedo.lock().unwrap_or_else(|p| p.into_inner());
    if c.len() >= 512 {
        c.clear();
    }
    c.insert(k, v.clone());
    v
}

async fn albedo(
    State(app): State<Arc<App>>,
    ApiJson(r): ApiJson<AlbedoReq>,
) -> Result<axum::Json<Arc<views::AlbedoOut>>, ApiError> {
    count("steps", r.steps, 1, MAX_ALBEDO_STEPS)?;
    let phi = angle("phi_deg", r.phi_deg, -360.0, 360.0)?;
    if let Some(n) = r.samples {
        count("samples", n, 1, MAX_ALBEDO_SAMPLES)?;
        count("steps x samples", n * r.steps, 1, MAX_ALBEDO_SAMPLES)?;
    }
    let out = on_material(&app, r.material, r.origin, move |app, bsdf, key| {
        Ok(albedo_cached(app, bsdf, key, r.steps, phi, r.samples))
    })
    .await?;
    Ok(axum::Json(out))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereReq {
    material: Value,
    #[serde(default)]
    origin: Option<String>,
    #[serde(default = "d45")]
    theta_i_deg: f64,
    #[serde(default)]
    phi_i_deg: f64,
    #[serde(default = "sphere_size")]
    size: usize,
    #[serde(default)]
    exposure: f64,
}

fn sphere_size() -> usize {
    160
}

async fn sphere(State(app): State<Arc<App>>, ApiJson(r): ApiJson<SphereReq>) -> Result<Response, ApiError> {
    let ti = angle("theta_i_deg", r.theta_i_deg, 0.0, 90.0)?;
    let pi = angle("phi_i_deg", r.phi_i_deg, -360.0, 360.0)?;
    count("size", r.size, 1, 4096)?;
    grid("size x size", r.size * r.size)?;
    let ev = exposure(r.exposure)?;
    let png = on_material(&app, r.material, r.origin, move |_, bsdf, _| {
        let rgb = views::lit_sphere(bsdf, ti, pi, r.size, ev);
        brdfkit_render::image::encode_png_rgb8(r.size, r.size, &rgb)
            .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))
    })
    .await?;
    Ok(([(header::CONTENT_TYPE, "image/png")], png).into_response())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ViewsReq {
    material: Value,
    #[serde(default)]
    origin: Option<String>,
    #[serde(default = "d45")]
    theta_i_deg: f64,
    #[serde(default)]
    phi_i_deg: f64,
    #[serde(default)]
    theta_h_deg: f64,
    #[serde(default = "d45")]
    theta_d_deg: f64,
    #[serde(default = "d90")]
    phi_d_deg: f64,
    #[serde(default = "lobe_n_theta")]
    lobe_n_theta: usize,
    #[serde(default = "lobe_n_phi")]
    lobe_n_phi: usize,
    #[serde(default = "curve_n")]
    curve_n: usize,
    #[serde(default = "slice_size")]
    slice_size: usize,
    #[serde(default = "sphere_size")]
    sphere_size: usize,
    #[serde(default)]
    exposure: f64,
    /// Include rho(theta_o) (it depends only on the material).
    #[serde(default)]
    albedo: bool,
    #[serde(default = "albedo_steps")]
    albedo_steps: usize,
    /// A probe direction wo as [theta_o_deg, phi_o_deg]: f(wo, wi) is returned as RGB.
    #[serde(default)]
    probe: Option<[f64; 2]>,
}

/// Every view of one material at one incident direction, in one response (what the page asks
/// for when a slider moves).
async fn views_all(
    State(app): State<Arc<App>>,
    ApiJson(r): ApiJson<ViewsReq>,
) -> Result<axum::Json<views::ViewsOut>, ApiError> {
    let curves = curve_params(r.theta_i_deg, r.phi_i_deg, r.theta_h_deg, r.theta_d_deg, r.phi_d_deg, r.curve_n)?;
    count("lobe_n_theta", r.lobe_n_theta, 2, 1024)?;
    count("lobe_n_phi", r.lobe_n_phi, 3, 2048)?;
    grid("lobe_n_theta x lobe_n_phi", (2 * r.lobe_n_theta + 1) * r.lobe_n_phi)?;
    count("slice_size", r.slice_size, 1, 4096)?;
    grid("slice_size x slice_size", r.slice_size * r.slice_size)?;
    count("sphere_size", r.sphere_size, 1, 4096)?;
    grid("sphere_size x sphere_size", r.sphere_size * r.sphere_size)?;
    count("albedo_steps", r.albedo_steps, 1, MAX_ALBEDO_STEPS)?;
    let params = views::ViewParams {
        curves,
        lobe_n_theta: r.lobe_n_theta,
        lobe_n_phi: r.lobe_n_phi,
        slice_size: r.slice_size,
        sphere_size: r.sphere_size,
        exposure: exposure(r.exposure)?,
        probe: match r.probe {
            Some([t, ph]) => Some((angle("probe[0]", t, 0.0, 180.0)?, angle("probe[1]", ph, -360.0, 360.0)?)),
            None => None,
        },
    };
    let out = compute(&app, move |app| {
        let start = Instant::now();
        let (bsdf, res) = app.bsdf(&r.material, r.origin.as_deref())?;
        let mut out = views::all(&bsdf, &params);
        if r.albedo {
            out.albedo = Some(albedo_cached(app, &bsdf, &res.key, r.albedo_steps, 0.0, None));
        }
        out.compute_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(out)
    })
    .await?;
    Ok(axum::Json(out))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RenderReq {
    material: Value,
    #[serde(default)]
    origin: Option<String>,
    #[serde(default = "render_size")]
    size: usize,
    #[serde(default = "render_passes")]
    passes: u32,
    #[serde(default = "render_spp")]
    spp: u32,
    #[serde(default)]
    max_depth: Option<usize>,
    #[serde(default)]
    exposure: f64,
    #[serde(default)]
    tonemap: Option<String>,
    /// A client's session: a new render of the same session cancels the previous one.
    #[serde(default)]
    session: Option<String>,
}

fn render_size() -> usize {
    128
}
fn render_passes() -> u32 {
    32
}
fn render_spp() -> u32 {
    2
}

async fn render_start(
    State(app): State<Arc<App>>,
    ApiJson(r): ApiJson<RenderReq>,
) -> Result<axum::Json<Value>, ApiError> {
    count("size", r.size, 8, MAX_RENDER_SIZE)?;
    count("passes", r.passes as usize, 1, MAX_RENDER_PASSES as usize)?;
    count("spp", r.spp as usize, 1, MAX_RENDER_SPP as usize)?;
    if let Some(d) = r.max_depth {
        count("max_depth", d, 1, 64)?;
    }
    if let Some(s) = &r.session
        && (s.is_empty() || s.len() > 128)
    {
        return Err(ApiError::bad_request("session: must be a string of 1 to 128 characters"));
    }
    let ev = exposure(r.exposure)?;
    let tm = crate::render_jobs::tonemap(r.tonemap.as_deref())?;
    let (bsdf, _) = compute(&app, {
        let (m, o) = (r.material.clone(), r.origin.clone());
        move |app| app.bsdf(&m, o.as_deref())
    })
    .await?;
    let depth = r.max_depth.unwrap_or(if views::transmits(&bsdf) { 8 } else { 3 });
    let spec = RenderSpec { size: r.size, passes: r.passes, spp: r.spp, max_depth: depth, exposure: ev, tonemap: tm };
    let job = app.jobs.start(bsdf, spec, r.session.as_deref());
    Ok(axum::Json(json!({"job": job.id, "passes": r.passes, "spp_per_pass": r.spp, "size": r.size})))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RenderGetQuery {
    #[serde(default)]
    after: u32,
    /// Longest wait in milliseconds for a pass later than `after` (default 10 s, at most 30 s).
    #[serde(default)]
    wait_ms: Option<u64>,
}

fn job_id(s: &str) -> Result<u64, ApiError> {
    s.parse::<u64>().map_err(|_| ApiError::bad_request(format!("render id must be a number, got '{s}'")))
}

/// The latest picture of a job after pass `after` (PNG), waiting for it; headers carry the
/// progress. 202 with JSON while no pass is done yet; JSON with `state` `cancelled` or `failed`
/// once the job has stopped without finishing.
async fn render_get(
    State(app): State<Arc<App>>,
    UrlPath(id): UrlPath<String>,
    q: Result<Query<RenderGetQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, ApiError> {
    let Query(q) =
        q.map_err(|e| ApiError::bad_request(format!("invalid query: {}", crate::error::one_line(&e.body_text()))))?;
    let id = job_id(&id)?;
    let job = app.jobs.get(id).ok_or_else(|| ApiError::not_found(format!("no render {id}")))?;
    let wait = Duration::from_millis(q.wait_ms.unwrap_or(10_000).min(30_000));
    let s = crate::render_jobs::wait_for(&job, q.after, wait).await;
    if let JobState::Cancelled(why) | JobState::Failed(why) = &s.state {
        // Not an error of this request: the job stopped (superseded, or the render failed).
        let mut resp =
            axum::Json(json!({"job": id, "state": s.state.name(), "reason": why, "pass": s.pass})).into_response();
        resp.headers_mut().insert("x-render-state", HeaderValue::from_static(s.state.name()));
        return Ok(resp);
    }
    let headers = [
        ("x-render-pass", s.pass.to_string()),
        ("x-render-passes", s.passes.to_string()),
        ("x-render-spp", s.spp.to_string()),
        ("x-render-state", s.state.name().to_string()),
        ("x-render-ms", format!("{:.1}", s.elapsed_ms)),
    ];
    let mut resp = match s.png {
        Some(png) => ([(header::CONTENT_TYPE, "image/png")], png).into_response(),
        None => {
            (StatusCode::ACCEPTED, axum::Json(json!({"job": id, "pass": 0, "state": s.state.name()}))).into_response()
        }
    };
    for (k, v) in headers {
        if let Ok(v) = HeaderValue::from_str(&v) {
            resp.headers_mut().insert(k, v);
        }
    }
    Ok(resp)
}

async fn render_cancel(
    State(app): State<Arc<App>>,
    UrlPath(id): UrlPath<String>,
) -> Result<axum::Json<Value>, ApiError> {
    let id = job_id(&id)?;
    let job = app.jobs.get(id).ok_or_else(|| ApiError::not_found(format!("no render {id}")))?;
    job.cancel("cancelled by the client");
    Ok(axum::Json(json!({"job": id, "cancelled": true})))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExportReq {
    #[serde(default)]
    material: Option<Value>,
    #[serde(default)]
    text: Option<String>,
    #[serde(default)]
    origin: Option<String>,
    format: String,
}

async fn export_material(State(app): State<Arc<App>>, ApiJson(r): ApiJson<ExportReq>) -> Result<Response, ApiError> {
    let material = material_of(r.material, r.text)?;
    let (mime, name, bytes) = compute(&app, move |app| {
        // Validate fully (files included), then export the description as the client wrote it.
        app.bsdf(&material, r.origin.as_deref()).map_err(strip_prefix)?;
        let desc = match &material {
            Value::String(id) => {
                let e =
                    app.catalogue.get(id).ok_or_else(|| ApiError::not_found(format!("no material with id '{id}'")))?;
                MaterialDesc::from_value(e.material.clone()).map_err(|e| ApiError::from_desc("", e))?
            }
            _ => MaterialDesc::from_value(material.clone()).map_err(|e| ApiError::from_desc("", e))?,
        };
        export::export(&desc, &r.format)
    })
    .await?;
    let disposition = format!("attachment; filename=\"{name}\"");
    let mut resp = ([(header::CONTENT_TYPE, mime)], bytes).into_response();
    if let Ok(v) = HeaderValue::from_str(&disposition) {
        resp.headers_mut().insert(header::CONTENT_DISPOSITION, v);
    }
    Ok(resp)
}

/// A file from under `--data`, path-checked.
async fn data_file(State(app): State<Arc<App>>, UrlPath(path): UrlPath<String>) -> Result<Response, ApiError> {
    let root = app
        .catalogue
        .data
        .clone()
        .ok_or_else(|| ApiError::not_found("no --data folder was given, so no files are served"))?;
    let bytes = compute(&app, move |_| {
        let p = root.resolve(&path)?;
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        if len > MAX_DATA_FILE {
            return Err(ApiError::forbidden(format!(
                "'{path}' is larger than {MAX_DATA_FILE} bytes and is not served"
            )));
        }
        std::fs::read(&p)
            .map_err(|e| ApiError::not_found(format!("cannot read '{path}': {}", brdfkit::material::io_reason(&e))))
    })
    .await?;
    Ok(([(header::CONTENT_TYPE, "application/octet-stream")], bytes).into_response())
}

//! Progressive renders of a sphere under the environment map, by the renderer's path tracer
//! (`brdfkit_render::render`), on a thread pool of their own so that they never hold up the
//! interactive views.
//!
//! A job renders `passes` passes of `spp` samples per pixel, each with its own seed, and keeps
//! the running mean (weighted by samples), so that the picture sharpens pass by pass. A client
//! waits for the next pass with `GET /api/render/{id}?after=N`. Starting a job for a `session`
//! that already has one cancels the older job (a superseded render stops after the pass it is
//! in, which is a few tens of milliseconds at the page's sizes); at most `MAX_RUNNING` jobs run
//! at once, the oldest being cancelled first.

use crate::error::ApiError;
use brdfkit::Bsdf;
use brdfkit_render::{EnvMap, Image, Integrator, Scene, Settings, ToneMap};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::watch;

/// Jobs that may run at the same time.
pub const MAX_RUNNING: usize = 4;
/// Jobs kept (running or finished) for clients to fetch.
pub const MAX_KEPT: usize = 64;
/// How long a finished job's picture is kept.
pub const KEEP_FINISHED: Duration = Duration::from_secs(120);

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum JobState {
    Running,
    Done,
    Cancelled(String),
    Failed(String),
}

impl JobState {
    pub fn name(&self) -> &'static str {
        match self {
            JobState::Running => "running",
            JobState::Done => "done",
            JobState::Cancelled(_) => "cancelled",
            JobState::Failed(_) => "failed",
        }
    }
}

/// What a client sees of a job.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub pass: u32,
    pub passes: u32,
    /// Samples per pixel so far.
    pub spp: u32,
    pub png: Option<axum::body::Bytes>,
    pub state: JobState,
    /// Milliseconds since the job started, at this pass.
    pub elapsed_ms: f64,
}

pub struct Job {
    pub id: u64,
    cancel: AtomicBool,
    tx: watch::Sender<Snapshot>,
    started: Instant,
    finished: Mutex<Option<Instant>>,
}

impl Job {
    pub fn subscribe(&self) -> watch::Receiver<Snapshot> {
        self.tx.subscribe()
    }
    pub fn cancel(&self, why: &str) {
        if !self.cancel.swap(true, Ordering::SeqCst) {
            self.tx.send_modify(|s| {
                if s.state == JobState::Running {
                    s.state = JobState::Cancelled(why.to_string());
                }
            });
        }
    }
    fn is_running(&self) -> bool {
        self.tx.borrow().state == JobState::Running
    }
}

/// What to render.
#[derive(Clone, Debug)]
pub struct RenderSpec {
    pub size: usize,
    pub passes: u32,
    pub spp: u32,
    pub max_depth: usize,
    pub exposure: f64,
    pub tonemap: ToneMap,
}

pub struct Jobs {
    next: AtomicU64,
    jobs: Mutex<Vec<Arc<Job>>>,
    sessions: Mutex<HashMap<String, u64>>,
    pool: Arc<rayon::ThreadPool>,
    env: Arc<EnvMap>,
}

impl Jobs {
    pub fn new(threads: usize, env: Arc<EnvMap>) -> Result<Jobs, String> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .thread_name(|i| format!("explore-render-{i}"))
            .build()
            .map_err(|e| format!("cannot start the render threads: {e}"))?;
        Ok(Jobs {
            next: AtomicU64::new(1),
            jobs: Mutex::new(Vec::new()),
            sessions: Mutex::new(HashMap::new()),
            pool: Arc::new(pool),
            env,
        })
    }

    pub fn env_name(&self) -> &str {
        self.env.name()
    }

    pub fn get(&self, id: u64) -> Option<Arc<Job>> {
        self.jobs.lock().unwrap_or_else(|p| p.into_inner()).iter().find(|j| j.id == id).cloned()
    }

    /// Start a job; the session's previous job, and the oldest running ones beyond
    /// `MAX_RUNNING`, are cancelled.
    pub fn start(&self, bsdf: Arc<Bsdf>, spec: RenderSpec, session: Option<&str>) -> Arc<Job> {
        let id = self.next.fetch_add(1, Ordering::SeqCst);
        let (tx, _) = watch::channel(Snapshot {
            pass: 0,
            passes: spec.passes,
            spp: 0,
            png: None,
            state: JobState::Running,
            elapsed_ms: 0.0,
        });
        let job = Arc::new(Job {
            id,
            cancel: AtomicBool::new(false),
            tx,
            started: Instant::now(),
            finished: Mutex::new(None),
        });
        if let Some(s) = session {
            let old = self.sessions.lock().unwrap_or_else(|p| p.into_inner()).insert(s.to_string(), id);
            if let Some(old) = old.and_then(|o| self.get(o)) {
                old.cancel(&format!("superseded by render {id}"));
            }
        }
        {
            let mut jobs = self.jobs.lock().unwrap_or_else(|p| p.into_inner());
            let now = Instant::now();
            jobs.retain(|j| {
                let f = *j.finished.lock().unwrap_or_else(|p| p.into_inner());
                f.is_none_or(|t| now.duration_since(t) <= KEEP_FINISHED)
            });
            let running: Vec<Arc<Job>> = jobs.iter().filter(|j| j.is_running()).cloned().collect();
            if running.len() >= MAX_RUNNING {
                for j in &running[..running.len() + 1 - MAX_RUNNING] {
                    j.cancel(&format!("more than {MAX_RUNNING} renders at once; superseded by render {id}"));
                }
            }
            while jobs.len() >= MAX_KEPT {
                let j = jobs.remove(0);
                j.cancel("dropped: too many renders kept");
            }
            jobs.push(job.clone());
        }
        let pool = self.pool.clone();
        let env = self.env.clone();
        let j = job.clone();
        let spawned = std::thread::Builder::new()
            .name(format!("explore-job-{id}"))
            .spawn(move || run_job(&j, &bsdf, &spec, env, &pool));
        if let Err(e) = spawned {
            job.tx.send_modify(|s| s.state = JobState::Failed(format!("cannot start a render thread: {e}")));
        }
        job
    }

    /// Cancel every job (on shutdown).
    pub fn cancel_all(&self) {
        for j in self.jobs.lock().unwrap_or_else(|p| p.into_inner()).iter() {
            j.cancel("the server is stopping");
        }
    }
}

fn run_job(job: &Job, bsdf: &Bsdf, spec: &RenderSpec, env: Arc<EnvMap>, pool: &rayon::ThreadPool) {
    let n = spec.size;
    let scene = Scene::single(bsdf.clone(), Some(env), n, n);
    let mut acc = vec![[0f64; 3]; n * n];
    let mut total = 0u32;
    for pass in 0..spec.passes {
        if job.cancel.load(Ordering::SeqCst) {
            break;
        }
        let settings = Settings {
            integrator: Integrator::Path,
            spp: spec.spp as usize,
            max_depth: spec.max_depth,
            seed: pass as u64,
            stratify: true,
            clamp: None,
        };
        let rendered = match pool.install(|| brdfkit_render::render(&scene, &settings, None)) {
            Ok(r) => r,
            Err(e) => {
                job.tx.send_modify(|s| s.state = JobState::Failed(e.to_string()));
                break;
            }
        };
        total += spec.spp;
        for (a, p) in acc.iter_mut().zip(&rendered.image.data) {
            for k in 0..3 {
                a[k] += p[k] as f64 * spec.spp as f64;
            }
        }
        let mut mean = Image::new(n, n);
        for (m, a) in mean.data.iter_mut().zip(&acc) {
            *m = [0, 1, 2].map(|k| (a[k] / total as f64) as f32);
        }
        let png = match mean.encode_png(spec.exposure, spec.tonemap) {
            Ok(b) => axum::body::Bytes::from(b),
            Err(e) => {
                job.tx.send_modify(|s| s.state = JobState::Failed(e.to_string()));
                break;
            }
        };
        let last = pass + 1 == spec.passes;
        let elapsed_ms = job.started.elapsed().as_secs_f64() * 1e3;
        job.tx.send_modify(|s| {
            if s.state != JobState::Running {
                return;
            }
            s.pass = pass + 1;
            s.spp = total;
            s.png = Some(png);
            s.elapsed_ms = elapsed_ms;
            if last {
                s.state = JobState::Done;
            }
        });
    }
    *job.finished.lock().unwrap_or_else(|p| p.into_inner()) = Some(Instant::now());
}

/// Wait until the job has a pass later than `after`, or has stopped, or `timeout` passes.
pub async fn wait_for(job: &Job, after: u32, timeout: Duration) -> Snapshot {
    let mut rx = job.subscribe();
    let _ = tokio::time::timeout(timeout, rx.wait_for(|s| s.pass > after || s.state != JobState::Running)).await;
    rx.borrow().clone()
}

/// Parse a tone map name for the API.
pub fn tonemap(name: Option<&str>) -> Result<ToneMap, ApiError> {
    match name {
        None => Ok(ToneMap::Aces),
        Some(n) => ToneMap::from_name(n).ok_or_else(|| {
            ApiError::bad_request(format!("tonemap: must be one of {}, got '{n}'", ToneMap::NAMES.join(", ")))
        }),
    }
}

//! `brdfkit render MATERIAL --out F`: a sphere under the studio, an environment map or lights,
//! written as EXR (linear) or PNG (sRGB). Also the options and helpers that `sweep` and
//! `gallery` share.

use crate::common;
use anyhow::{Result, anyhow};
use brdfkit::Rgb;
use brdfkit_render::compose::{CellLighting, parse_light, parse_numbers};
use brdfkit_render::image::{OutputKind, output_kind};
use brdfkit_render::render::{LARGE_SIDE, MAX_DEPTH, MAX_SIDE, MAX_SPP, memory_estimate, tile_count};
use brdfkit_render::{EnvMap, Integrator, Light, Rendered, Scene, Settings, ToneMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Resolution (rows) of the built-in studio environment.
pub const STUDIO_HEIGHT: usize = 256;

/// Lighting and sampling options shared by `render`, `sweep` and `gallery`.
#[derive(clap::Args, Clone, Debug)]
pub struct LightArgs {
    /// Environment: a latitude-longitude .exr file (twice as wide as high, oriented as Mitsuba
    /// 3's envmap), `studio` (built in) or `none`
    #[arg(long)]
    pub env: Option<String>,
    /// A light, repeatable: point:x,y,z:r,g,b (intensity, W/sr) or dir:x,y,z:r,g,b (towards the
    /// light; irradiance). One number may stand for a grey colour
    #[arg(long = "light", value_name = "SPEC", allow_hyphen_values = true)]
    pub lights: Vec<String>,
    /// Ambient intensity Ia for local shading (r,g,b or one number); multiplies each material's ka
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    pub ambient: String,
    /// Integrator: local (point/directional lights and ambient only), direct or path
    #[arg(long, default_value = "path")]
    pub integrator: String,
    /// Samples per pixel
    #[arg(long, default_value_t = 64, value_parser = crate::args::whole(1, MAX_SPP), allow_negative_numbers = true)]
    pub spp: usize,
    /// Longest path in segments (1 = background only, 2 = direct light, 3 = one bounce, ...)
    #[arg(long, default_value_t = 3, value_parser = crate::args::whole(1, MAX_DEPTH), allow_negative_numbers = true)]
    pub max_depth: usize,
    /// Random seed: the same seed gives the same image on any number of threads
    #[arg(long, default_value_t = 0, value_parser = crate::args::whole_u64(0, u64::MAX), allow_negative_numbers = true)]
    pub seed: u64,
    /// Hide the environment behind the spheres (black background)
    #[arg(long)]
    pub no_background: bool,
    /// Scale down any camera sample whose radiance has a channel above this value (a biased
    /// preview without fireflies, as pbrt-v4's maxcomponentvalue); unbiased by default
    #[arg(long, value_parser = crate::args::real(1e-6, 1e30), allow_negative_numbers = true)]
    pub clamp: Option<f64>,
}

/// Output options shared by the image commands.
#[derive(clap::Args, Clone, Debug)]
pub struct OutputArgs {
    /// Exposure in stops for PNG output (multiplies the values by 2^EV); by default render,
    /// sweep and gallery choose it from the environment map's mean radiance (0 under the studio
    /// and lights), and slice puts the 99.9th percentile of f at the top of its colour bar
    #[arg(long, value_parser = crate::args::real(-64.0, 64.0), allow_negative_numbers = true)]
    pub exposure: Option<f64>,
    /// Tone mapping for PNG output: clamp (default), reinhard or aces
    #[arg(long)]
    pub tonemap: Option<String>,
    /// No progress bar, no notes on stderr
    #[arg(long, short)]
    pub quiet: bool,
}

/// What `OutputArgs` resolve to for one output file.
#[derive(Clone, Copy, Debug)]
pub struct Exposure {
    /// The stops given with `--exposure`, or None for the command's automatic choice.
    pub stops: Option<f64>,
    pub tonemap: ToneMap,
}

impl OutputArgs {
    /// The checked exposure and tone map for `out`. Both apply to PNG only: given for an EXR
    /// (linear data, written as computed) they are refused rather than silently ignored.
    pub fn parse(&self, out: &Path) -> Result<Exposure> {
        if output_kind(out).map_err(|e| anyhow!("{e}"))? == OutputKind::Exr {
            for (given, name) in [(self.exposure.is_some(), "--exposure"), (self.tonemap.is_some(), "--tonemap")] {
                if given {
                    return Err(anyhow!(
                        "{name} applies to PNG output only; '{}' is EXR, written as linear radiance",
                        out.display()
                    ));
                }
            }
        }
        let name = self.tonemap.as_deref().unwrap_or("clamp");
        let tonemap = ToneMap::from_name(name)
            .ok_or_else(|| anyhow!("--tonemap must be one of {}, got '{name}'", ToneMap::NAMES.join(", ")))?;
        Ok(Exposure { stops: self.exposure, tonemap })
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file or inline JSON
    material: String,
    #[command(flatten)]
    light: LightArgs,
    /// Image width in pixels (over 16384, or an image over a quarter of the memory, needs --force)
    #[arg(long, default_value_t = 512, value_parser = crate::args::whole(1, MAX_SIDE), allow_negative_numbers = true)]
    width: usize,
    /// Image height in pixels
    #[arg(long, default_value_t = 512, value_parser = crate::args::whole(1, MAX_SIDE), allow_negative_numbers = true)]
    height: usize,
    /// Render an image with a side over 16384 pixels or whose buffers exceed a quarter of this
    /// machine's memory
    #[arg(long)]
    force: bool,
    /// Output file: .exr (linear radiance) or .png (sRGB)
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    output: OutputArgs,
}

/// What `LightArgs` resolve to.
pub struct Lighting {
    pub env: Option<Arc<EnvMap>>,
    pub lights: Vec<Light>,
    pub ambient: Rgb,
    pub settings: Settings,
    pub show_background: bool,
}

impl LightArgs {
    /// The environment map file, when one is given: an input no output may overwrite.
    pub fn input(&self) -> Option<PathBuf> {
        self.env.as_ref().map(PathBuf::from).filter(|p| p.is_file())
    }

    /// Parse and load everything; `default_env` is used when `--env` is not given (the local
    /// integrator ignores the environment's light, and shows it only when asked for).
    pub fn resolve(&self) -> Result<Lighting> {
        let integrator = Integrator::from_name(&self.integrator).ok_or_else(|| {
            anyhow!("--integrator must be one of {}, got '{}'", Integrator::NAMES.join(", "), self.integrator)
        })?;
        let mut lights = Vec::new();
        for l in &self.lights {
            lights.push(parse_light(l).map_err(|e| anyhow!("--light: {e}"))?);
        }
        let amb = parse_numbers(&self.ambient, 0, &self.ambient).map_err(|e| anyhow!("--ambient: {e}"))?;
        let ambient = match amb.as_slice() {
            [v] => Rgb::splat(*v),
            [r, g, b] => Rgb::new(*r, *g, *b),
            _ => return Err(anyhow!("--ambient must be one number or r,g,b")),
        };
        if ambient.min_component() < 0.0 {
            return Err(anyhow!("--ambient must not be negative"));
        }
        let env_name = match (&self.env, integrator) {
            (Some(e), _) => e.as_str(),
            (None, Integrator::Local) => "none",
            (None, _) => "studio",
        };
        let env = load_env(env_name)?;
        if integrator == Integrator::Local && lights.is_empty() {
            // A key light above, left and in front of the sphere.
            lights.push(Light::Point { position: brdfkit::Vec3::new(-4.0, 4.0, 6.0), intensity: Rgb::splat(100.0) });
        }
        let settings = Settings {
            integrator,
            spp: self.spp,
            max_depth: self.max_depth,
            seed: self.seed,
            clamp: self.clamp,
            ..Settings::default()
        };
        Ok(Lighting { env, lights, ambient, settings, show_background: !self.no_background })
    }
}

/// `studio`, `none` or a lat-long EXR file.
pub fn load_env(name: &str) -> Result<Option<Arc<EnvMap>>> {
    Ok(match name {
        "none" => None,
        "studio" => Some(Arc::new(EnvMap::studio(STUDIO_HEIGHT))),
        path => Some(Arc::new(EnvMap::from_exr(Path::new(path)).map_err(|e| anyhow!("--env: {e}"))?)),
    })
}

impl Lighting {
    /// The exposure of a PNG: the stops given, else those that bring a map file's mean
    /// luminance to middle grey (`EnvMap::auto_exposure`), said on stderr unless `quiet`;
    /// 0 under the studio (made to be seen at 0) or lights alone.
    pub fn exposure(&self, given: Option<f64>, out: &Path, quiet: bool) -> f64 {
        if let Some(s) = given {
            return s;
        }
        let Some(env) = self.env.as_ref().filter(|e| e.name() != "studio") else { return 0.0 };
        let ev = env.auto_exposure();
        if !quiet && output_kind(out).ok() == Some(OutputKind::Png) {
            eprintln!(
                "note: exposure {ev:+.2} stops, chosen from the environment's mean luminance {:.4} (--exposure sets it)",
                env.mean_luminance()
            );
        }
        ev
    }

    /// The part that the cells of a grid share.
    pub fn cells(&self) -> CellLighting {
        CellLighting {
            env: self.env.clone(),
            lights: self.lights.clone(),
            ambient: self.ambient,
            show_background: self.show_background,
        }
    }
}

/// Fail early, before a long render, when the output cannot be written: an unknown extension,
/// a folder, a missing or read-only folder, or the same file as one of `inputs`.
pub fn check_output(path: &Path, allowed: &[&str], inputs: &[PathBuf]) -> Result<()> {
    let inputs: Vec<&Path> = inputs.iter().map(|p| p.as_path()).collect();
    common::check_output_as(path, "output", allowed, &inputs).map(|_| ())
}

/// Run `work` (given a counter of finished tiles, `total` in all), showing a progress bar with
/// the time left once it has taken more than a second (never with `quiet`).
pub fn with_progress<T: Send>(
    total: usize,
    quiet: bool,
    what: &str,
    work: impl FnOnce(&AtomicUsize) -> Result<T> + Send,
) -> Result<T> {
    let done = AtomicUsize::new(0);
    if quiet {
        return work(&done);
    }
    let finished = std::sync::atomic::AtomicBool::new(false);
    let start = Instant::now();
    std::thread::scope(|s| {
        let watcher = s.spawn(|| {
            let mut bar: Option<indicatif::ProgressBar> = None;
            while !finished.load(Ordering::Acquire) {
                // Woken early when the work is done.
                std::thread::park_timeout(Duration::from_millis(50));
                if finished.load(Ordering::Acquire) {
                    break;
                }
                if bar.is_none() && start.elapsed() > Duration::from_secs(1) {
                    bar = Some(common::progress(total as u64, quiet, what));
                }
                if let Some(b) = &bar {
                    b.set_position(done.load(Ordering::Relaxed) as u64);
                }
            }
            if let Some(b) = bar {
                b.finish_and_clear();
            }
        });
        let r = work(&done);
        finished.store(true, Ordering::Release);
        watcher.thread().unpark();
        let _ = watcher.join();
        r
    })
}

/// Render a scene on all threads, with `with_progress`.
pub fn render_with_progress(scene: &Scene, settings: &Settings, quiet: bool, what: &str) -> Result<Rendered> {
    settings.validate(scene.camera.width, scene.camera.height).map_err(|e| anyhow!("{e}"))?;
    let total = tile_count(scene.camera.width, scene.camera.height);
    with_progress(total, quiet, what, |done| {
        brdfkit_render::render(scene, settings, Some(done)).map_err(|e| anyhow!("{e}"))
    })
}

/// The total memory of this machine in bytes, where the system says (Linux: /proc/meminfo).
fn total_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Refuse, unless forced, an image with a side over `LARGE_SIDE` or whose buffers would take
/// more than a quarter of the machine's memory: a typo (`--width 100000`) should not swap the
/// machine for minutes before failing.
fn check_large(width: usize, height: usize) -> Result<()> {
    if width > LARGE_SIDE || height > LARGE_SIDE {
        return Err(anyhow!(
            "{width}x{height} pixels: a side over {LARGE_SIDE} needs --force (the image takes {:.1} GB)",
            memory_estimate(width, height) as f64 / 1e9
        ));
    }
    let need = memory_estimate(width, height);
    if let Some(total) = total_memory()
        && need > total / 4
    {
        return Err(anyhow!(
            "{width}x{height} pixels need about {:.1} GB, more than a quarter of this machine's {:.1} GB: add --force to render it",
            need as f64 / 1e9,
            total as f64 / 1e9
        ));
    }
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    let (_, bsdf) = common::material(&a.material)?;
    let mut inputs = common::material_inputs(&a.material);
    inputs.extend(a.light.input());
    check_output(&a.out, &["exr", "png"], &inputs)?;
    output_kind(&a.out).map_err(|e| anyhow!("{e}"))?;
    let ex = a.output.parse(&a.out)?;
    let lit = a.light.resolve()?;
    lit.settings.validate(a.width, a.height).map_err(|e| anyhow!("{e}"))?;
    if !a.force {
        check_large(a.width, a.height)?;
    }
    let exposure = lit.exposure(ex.stops, &a.out, a.output.quiet);
    let mut scene = Scene::single(bsdf, lit.env, a.width, a.height);
    scene.lights = lit.lights;
    scene.ambient = lit.ambient;
    scene.show_background = lit.show_background;
    let out = render_with_progress(&scene, &lit.settings, a.output.quiet, "render")?;
    out.image.save(&a.out, exposure, ex.tonemap).map_err(|e| anyhow!("{e}"))
}

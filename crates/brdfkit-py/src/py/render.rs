//! `brdfkit.render`: a sphere of the material, the scene and settings of `brdfkit render`.

use super::material::Material;
use super::value_error;
use brdfkit::{Rgb, Vec3};
use brdfkit_render::compose::parse_light;
use brdfkit_render::{EnvMap, Image, Integrator, Light, Scene, Settings};
use numpy::IntoPyArray;
use numpy::ndarray::Array3;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::Path;
use std::sync::Arc;

/// Rows of the built-in studio environment (as the command line builds it).
const STUDIO_HEIGHT: usize = 256;

/// An image as an (H, W, 3) float32 array.
pub fn image_array<'py>(py: Python<'py>, img: &Image) -> Bound<'py, PyAny> {
    let flat: Vec<f32> = img.data.iter().flat_map(|p| p.iter().copied()).collect();
    Array3::from_shape_vec((img.height, img.width, 3), flat).expect("h x w x 3").into_pyarray(py).into_any()
}

/// Render a unit sphere of `material` seen by the default camera, as `brdfkit render` does
/// with the same options (the same seed gives the same image, on any number of threads).
///
/// env: None (the studio, or nothing for the local integrator), "studio", "none" or the path
/// of a latitude-longitude .exr. lights: specs as `--light` takes them (point:x,y,z:r,g,b or
/// dir:x,y,z:r,g,b). ambient: one number or (r, g, b). integrator: "local", "direct" or "path".
/// Returns the linear radiance as an (height, width, 3) float32 array.
#[pyfunction]
#[pyo3(signature = (material, env = None, width = 256, height = 256, spp = 64, lights = Vec::new(), ambient = None,
    integrator = "path", max_depth = 3, seed = 0, background = true))]
#[allow(clippy::too_many_arguments)]
pub fn render<'py>(
    py: Python<'py>,
    material: &Bound<'py, PyAny>,
    env: Option<std::path::PathBuf>,
    width: usize,
    height: usize,
    spp: usize,
    lights: Vec<String>,
    ambient: Option<&Bound<'py, PyAny>>,
    integrator: &str,
    max_depth: usize,
    seed: u64,
    background: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let m = Material::from_any(material)?;
    let integrator = Integrator::from_name(integrator).ok_or_else(|| {
        value_error(format!("integrator must be one of {}, got '{integrator}'", Integrator::NAMES.join(", ")))
    })?;
    let mut parsed = Vec::new();
    for l in &lights {
        parsed.push(parse_light(l).map_err(|e| value_error(format!("lights: {e}")))?);
    }
    let ambient = match ambient {
        None => Rgb::splat(1.0),
        Some(a) => match (a.extract::<f64>(), a.extract::<Vec<f64>>()) {
            (Ok(v), _) => Rgb::splat(v),
            (_, Ok(v)) if v.len() == 3 => Rgb::new(v[0], v[1], v[2]),
            _ => return Err(value_error("ambient must be one number or (r, g, b)")),
        },
    };
    if !(ambient.min_component() >= 0.0 && ambient.max_component().is_finite()) {
        return Err(value_error("ambient must be finite and not negative"));
    }
    let env_name = match (&env, integrator) {
        (Some(e), _) => e.display().to_string(),
        (None, Integrator::Local) => "none".to_string(),
        (None, _) => "studio".to_string(),
    };
    let settings = Settings { integrator, spp, max_depth, seed, ..Settings::default() };
    settings.validate(width, height).map_err(value_error)?;
    let bsdf = (*m.bsdf).clone();
    let img = py.detach(|| -> Result<Image, String> {
        let env = match env_name.as_str() {
            "none" => None,
            "studio" => Some(Arc::new(EnvMap::studio(STUDIO_HEIGHT))),
            path => Some(Arc::new(EnvMap::from_exr(Path::new(path)).map_err(|e| format!("env: {e}"))?)),
        };
        if integrator == Integrator::Local && parsed.is_empty() {
            // The command line's key light: above, left and in front of the sphere.
            parsed.push(Light::Point { position: Vec3::new(-4.0, 4.0, 6.0), intensity: Rgb::splat(100.0) });
        }
        let mut scene = Scene::single(bsdf, env, width, height);
        scene.lights = parsed;
        scene.ambient = ambient;
        scene.show_background = background;
        brdfkit_render::render(&scene, &settings, None).map(|r| r.image).map_err(|e| e.to_string())
    });
    let img = img.map_err(PyValueError::new_err)?;
    Ok(image_array(py, &img))
}

//! Scenes: spheres with one material each, a pinhole camera, point and directional lights, an
//! ambient term and an environment map.

use crate::env::EnvMap;
use brdfkit::{Bsdf, Frame, Rgb, Vec3};
use std::sync::Arc;

/// A pinhole camera with a box pixel filter.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub position: Vec3,
    /// Unit viewing direction.
    pub forward: Vec3,
    /// Unit image-right direction.
    pub right: Vec3,
    /// Unit image-up direction.
    pub up: Vec3,
    /// tan(vertical field of view / 2).
    pub tan_half_fov: f64,
    pub width: usize,
    pub height: usize,
}

impl Camera {
    /// A camera at `position` looking at `target`, `up` roughly upwards, with the given vertical
    /// field of view in degrees and image size.
    pub fn look_at(position: Vec3, target: Vec3, up: Vec3, vfov_deg: f64, width: usize, height: usize) -> Camera {
        let forward = (target - position).normalize();
        let right = forward.cross(up).normalize();
        let up = right.cross(forward);
        Camera { position, forward, right, up, tan_half_fov: (0.5 * vfov_deg.to_radians()).tan(), width, height }
    }

    /// The default camera: at (0, 0, 4) looking at the origin, +Y up, 30 degrees vertical field
    /// of view.
    pub fn default_view(width: usize, height: usize) -> Camera {
        Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 30.0, width, height)
    }

    /// The unit direction of the ray through film position (`px`, `py`) in pixels, (0, 0) the
    /// top-left corner of the image.
    #[inline]
    pub fn ray_direction(&self, px: f64, py: f64) -> Vec3 {
        let aspect = self.width as f64 / self.height as f64;
        let sx = (2.0 * px / self.width as f64 - 1.0) * self.tan_half_fov * aspect;
        let sy = (1.0 - 2.0 * py / self.height as f64) * self.tan_half_fov;
        (self.forward + self.right * sx + self.up * sy).normalize()
    }

    /// Film position in pixels of a world point in front of the camera.
    pub fn project(&self, p: Vec3) -> Option<(f64, f64)> {
        let d = p - self.position;
        let z = d.dot(self.forward);
        if z <= 0.0 {
            return None;
        }
        let aspect = self.width as f64 / self.height as f64;
        let sx = d.dot(self.right) / z / (self.tan_half_fov * aspect);
        let sy = d.dot(self.up) / z / self.tan_half_fov;
        Some(((sx + 1.0) * 0.5 * self.width as f64, (1.0 - sy) * 0.5 * self.height as f64))
    }
}

/// A sphere with the index of its material in `Scene::materials`.
#[derive(Clone, Copy, Debug)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: f64,
    pub material: usize,
}

/// A light with no area.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A point light of radiant intensity `intensity` (W/sr per channel): irradiance I / r^2.
    Point { position: Vec3, intensity: Rgb },
    /// A light at infinity shining along `-direction` (`direction` points towards the light),
    /// with irradiance `irradiance` on a surface facing it.
    Directional { direction: Vec3, irradiance: Rgb },
}

/// What a ray hit.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f64,
    pub point: Vec3,
    /// The outward unit normal.
    pub normal: Vec3,
    pub sphere: usize,
}

/// Everything a render needs besides its settings.
#[derive(Clone, Debug)]
pub struct Scene {
    pub camera: Camera,
    pub spheres: Vec<Sphere>,
    pub materials: Vec<Bsdf>,
    pub lights: Vec<Light>,
    /// Ambient intensity Ia of local shading (multiplied by each material's `ambient()`).
    pub ambient: Rgb,
    /// The environment, shared (several scenes may light their spheres with one map).
    pub env: Option<Arc<EnvMap>>,
    /// Whether camera rays that miss every sphere see the environment (else black).
    pub show_background: bool,
}

impl Scene {
    /// The default scene: a unit sphere at the origin seen by `Camera::default_view`.
    pub fn single(material: Bsdf, env: Option<Arc<EnvMap>>, width: usize, height: usize) -> Scene {
        Scene {
            camera: Camera::default_view(width, height),
            spheres: vec![Sphere { center: Vec3::ZERO, radius: 1.0, material: 0 }],
            materials: vec![material],
            lights: Vec::new(),
            ambient: Rgb::ZERO,
            env,
            show_background: true,
        }
    }

    /// A grid of unit spheres, `cols` across, in the plane z = 0, filled row by row from the top
    /// left, each `cell` pixels square in the image. The camera looks down -Z from far away
    /// (a narrow field of view), so that every sphere is seen nearly head-on.
    pub fn grid(materials: Vec<Bsdf>, cols: usize, cell: usize, env: Option<Arc<EnvMap>>) -> Scene {
        let n = materials.len().max(1);
        let cols = cols.clamp(1, n);
        let rows = n.div_ceil(cols);
        let spacing = GRID_SPACING;
        let (gw, gh) = (cols as f64 * spacing, rows as f64 * spacing);
        let distance = 6.0 * gw.max(gh);
        let vfov = 2.0 * (0.5 * gh / distance).atan().to_degrees();
        let camera =
            Camera::look_at(Vec3::new(0.0, 0.0, distance), Vec3::ZERO, Vec3::Y, vfov, cols * cell, rows * cell);
        let spheres = (0..materials.len())
            .map(|i| {
                let (c, r) = ((i % cols) as f64, (i / cols) as f64);
                let center = Vec3::new((c + 0.5) * spacing - 0.5 * gw, 0.5 * gh - (r + 0.5) * spacing, 0.0);
                Sphere { center, radius: 1.0, material: i }
            })
            .collect();
        Scene { camera, spheres, materials, lights: Vec::new(), ambient: Rgb::ZERO, env, show_background: true }
    }

    /// The nearest hit along `o + t d`, t in (t_min, t_max); `skip` is a sphere that the ray
    /// leaves from, intersected exactly at its far side only.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f64, skip: Option<usize>) -> Option<Hit> {
        let mut best: Option<(f64, usize)> = None;
        let mut t_best = t_max;
        for (i, s) in self.spheres.iter().enumerate() {
            let oc = o - s.center;
            let b = oc.dot(d);
            let t = if Some(i) == skip {
                // The origin lies on this sphere: the other root is -2 b (for unit d).
                if b < 0.0 { -2.0 * b } else { continue }
            } else {
                let c = oc.length_squared() - s.radius * s.radius;
                // Stable discriminant (Hearn & Baker / pbrt-v4 style): b^2 - c via the
                // perpendicular distance.
                let perp = oc - d * b;
                let disc = s.radius * s.radius - perp.length_squared();
                if disc < 0.0 {
                    continue;
                }
                let sq = disc.sqrt();
                let q = if b > 0.0 { -b - sq } else { -b + sq };
                let (t0, t1) = {
                    let a0 = c / q;
                    if a0 < q { (a0, q) } else { (q, a0) }
                };
                if t0 > 1e-9 {
                    t0
                } else if t1 > 1e-9 {
                    t1
                } else {
                    continue;
                }
            };
            if t > 0.0 && t < t_best {
                t_best = t;
                best = Some((t, i));
            }
        }
        let (t, i) = best?;
        let s = &self.spheres[i];
        let point = o + d * t;
        let normal = (point - s.center) / s.radius;
        Some(Hit { t, point, normal, sphere: i })
    }

    /// Whether anything blocks the segment from `o` (on sphere `skip`, or in free space) along
    /// unit `d` up to distance `t_max`.
    #[inline]
    pub fn occluded(&self, o: Vec3, d: Vec3, t_max: f64, skip: Option<usize>) -> bool {
        self.spheres.iter().enumerate().any(|(i, s)| {
            let oc = o - s.center;
            let b = oc.dot(d);
            if Some(i) == skip {
                // Leaving the surface: blocked only when heading inwards, by the far side.
                return b < 0.0 && -2.0 * b < t_max;
            }
            let c = oc.length_squared() - s.radius * s.radius;
            if c > 0.0 && b > 0.0 {
                // Outside and moving away.
                return false;
            }
            let perp = oc - d * b;
            let disc = s.radius * s.radius - perp.length_squared();
            if disc < 0.0 {
                return false;
            }
            let sq = disc.sqrt();
            let (t0, t1) = (-b - sq, -b + sq);
            (t0 > 1e-9 && t0 < t_max) || (t0 <= 1e-9 && t1 > 1e-9 && t1 < t_max)
        })
    }
}

/// Distance between neighbouring sphere centres in `Scene::grid`.
pub const GRID_SPACING: f64 = 2.4;

/// The shading frame at a point of a sphere: the outward normal, and a tangent along the
/// circles of latitude about the world Y axis (the direction of `alpha_x` of anisotropic models).
#[inline]
pub fn sphere_frame(normal: Vec3) -> Frame {
    // Y x n = (n.z, 0, -n.x), already orthogonal to n.
    let len2 = normal.z * normal.z + normal.x * normal.x;
    if len2 > 1e-12 {
        let s = Vec3::new(normal.z, 0.0, -normal.x) / len2.sqrt();
        Frame { s, t: normal.cross(s), n: normal }
    } else {
        Frame::from_normal(normal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_rays_and_projection_agree() {
        let cam = Camera::default_view(64, 48);
        let d = cam.ray_direction(32.0, 24.0);
        assert!((d - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
        // The top edge is at half the field of view above the axis.
        let top = cam.ray_direction(32.0, 0.0);
        assert!((top.y.atan2(-top.z).to_degrees() - 15.0).abs() < 1e-9);
        // Image right is world +X for this view.
        assert!(cam.ray_direction(63.0, 24.0).x > 0.0);
        let (px, py) = cam.project(cam.position + cam.ray_direction(10.5, 7.25) * 3.0).unwrap();
        assert!((px - 10.5).abs() < 1e-9 && (py - 7.25).abs() < 1e-9);
    }

    #[test]
    fn sphere_hits_from_outside_and_inside() {
        let s = Scene::single(
            Bsdf::single(brdfkit::Bxdf::Lambertian(brdfkit::bxdf::Lambertian::new(Rgb::ONE))),
            None,
            4,
            4,
        );
        let h = s.intersect(Vec3::new(0.0, 0.0, 4.0), -Vec3::Z, f64::INFINITY, None).unwrap();
        assert!((h.t - 3.0).abs() < 1e-12 && (h.normal - Vec3::Z).length() < 1e-12);
        // Leaving the surface inwards reaches the far side exactly.
        let h2 = s.intersect(h.point, -Vec3::Z, f64::INFINITY, Some(0)).unwrap();
        assert!((h2.point - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
        // Leaving outwards misses.
        assert!(s.intersect(h.point, Vec3::Z, f64::INFINITY, Some(0)).is_none());
        assert!(s.intersect(Vec3::new(0.0, 2.0, 4.0), -Vec3::Z, f64::INFINITY, None).is_none());
        let f = sphere_frame(Vec3::new(0.0, 0.0, 1.0));
        assert!((f.s - Vec3::X).length() < 1e-12);
    }
}

//! Scenes: spheres with one material each, a pinhole camera, point and directional lights, an
//! ambient term and an environment map.

use crate::env::EnvMap;
use brdfkit::lanes::{Mask, Real, UInt, V3};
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

    /// The nearest hit along `o + t d`, t in (0, t_max); `skip` is a sphere that the ray
    /// leaves from, intersected exactly at its far side only.
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f64, skip: Option<usize>) -> Option<Hit> {
        let skip = skip.map_or(NO_SPHERE, |s| s as u32);
        let h = self.intersect_lanes::<f64>(o.into(), d.into(), t_max, skip, true);
        h.hit.then(|| Hit { t: h.t, point: h.point.into(), normal: h.normal.into(), sphere: h.sphere as usize })
    }

    /// Whether anything blocks the segment from `o` (on sphere `skip`, or in free space) along
    /// unit `d` up to distance `t_max`.
    pub fn occluded(&self, o: Vec3, d: Vec3, t_max: f64, skip: Option<usize>) -> bool {
        let skip = skip.map_or(NO_SPHERE, |s| s as u32);
        self.occluded_lanes::<f64>(o.into(), d.into(), t_max, skip, true)
    }

    /// The nearest hits of the rays `o + t d` (unit `d`) of the lanes `active`, t in
    /// (0, t_max); `skip` is the sphere each ray leaves from ([`NO_SPHERE`] for none), which it
    /// can only hit at its far side, at t = -2 (o - c).d.
    ///
    /// The roots are found with the stable discriminant r^2 - |oc - (oc.d) d|^2 (the squared
    /// distance of the centre from the line; Haines et al., "Precision improvements for ray /
    /// sphere intersection", Ray Tracing Gems, 2019) and the stable quadratic formula.
    #[inline(always)]
    pub fn intersect_lanes<T: Real>(&self, o: V3<T>, d: V3<T>, t_max: T, skip: T::U, active: T::Mask) -> Hits<T> {
        let eps = T::c(1e-9);
        let mut best_t = t_max;
        let mut hit = T::Mask::splat(false);
        let mut sphere = T::U::splat(NO_SPHERE);
        let mut material = T::U::splat(0);
        let mut centre = V3::c(0.0, 0.0, 0.0);
        let mut inv_r = T::zero();
        for (k, s) in self.spheres.iter().enumerate() {
            let c = V3::c(s.center.x, s.center.y, s.center.z);
            let oc = o - c;
            let b = oc.dot(d);
            let own = skip.eq(T::U::splat(k as u32));
            // Leaving this sphere: the other root.
            let t_own = -(b + b);
            let r2 = T::c(s.radius * s.radius);
            let cc = oc.length_squared() - r2;
            let perp = oc - d * b;
            let disc = r2 - perp.length_squared();
            let sq = disc.safe_sqrt();
            let q = T::select(b.gt(T::zero()), -b - sq, sq - b);
            let a0 = cc / q;
            let (t0, t1) = (a0.min(q), a0.max(q));
            let t_other = T::select(t0.gt(eps), t0, t1);
            let other_ok = disc.ge(T::zero()) & t_other.gt(eps);
            let t = T::select(own, t_own, t_other);
            let ok = active & ((own & b.lt(T::zero())) | (!own & other_ok));
            let better = ok & t.gt(T::zero()) & t.lt(best_t);
            if better.none() {
                continue;
            }
            best_t = T::select(better, t, best_t);
            hit = hit | better;
            sphere = T::U::select(better, T::U::splat(k as u32), sphere);
            material = T::U::select(better, T::U::splat(s.material as u32), material);
            centre = V3::select(better, c, centre);
            inv_r = T::select(better, T::c(1.0 / s.radius), inv_r);
        }
        let point = o + d * best_t;
        let normal = ((point - centre) * inv_r).normalize_or(V3::c(0.0, 0.0, 1.0));
        Hits { hit, t: best_t, point, normal, sphere, material }
    }

    /// The lanes `active` whose segment from `o` (on sphere `skip`, or [`NO_SPHERE`]) along
    /// unit `d` is blocked before distance `t_max`.
    #[inline(always)]
    pub fn occluded_lanes<T: Real>(&self, o: V3<T>, d: V3<T>, t_max: T, skip: T::U, active: T::Mask) -> T::Mask {
        let eps = T::c(1e-9);
        let mut blocked = T::Mask::splat(false);
        for (k, s) in self.spheres.iter().enumerate() {
            let oc = o - V3::c(s.center.x, s.center.y, s.center.z);
            let b = oc.dot(d);
            let own = skip.eq(T::U::splat(k as u32));
            // Leaving the surface: blocked only when heading inwards, by the far side.
            let own_blocked = own & b.lt(T::zero()) & (-(b + b)).lt(t_max);
            let r2 = T::c(s.radius * s.radius);
            let cc = oc.length_squared() - r2;
            // Outside and moving away.
            let away = cc.gt(T::zero()) & b.gt(T::zero());
            let perp = oc - d * b;
            let disc = r2 - perp.length_squared();
            let sq = disc.safe_sqrt();
            let (t0, t1) = (-b - sq, sq - b);
            let crosses = (t0.gt(eps) & t0.lt(t_max)) | (t0.le(eps) & t1.gt(eps) & t1.lt(t_max));
            let other = !own & !away & disc.ge(T::zero()) & crosses;
            blocked = blocked | (active & (own_blocked | other));
        }
        blocked
    }
}

/// The sphere index of "no sphere".
pub const NO_SPHERE: u32 = u32::MAX;

/// What the rays of a packet hit, lane by lane (meaningful in the lanes `hit`).
#[derive(Clone, Copy, Debug)]
pub struct Hits<T: Real> {
    pub hit: T::Mask,
    pub t: T,
    pub point: V3<T>,
    /// The outward unit normal.
    pub normal: V3<T>,
    /// The index of the sphere hit ([`NO_SPHERE`] where none).
    pub sphere: T::U,
    /// The index of its material.
    pub material: T::U,
}

/// A shading frame over any number type: tangent `s`, bitangent `t`, normal `n`.
#[derive(Clone, Copy, Debug)]
pub struct LaneFrame<T: Real> {
    pub s: V3<T>,
    pub t: V3<T>,
    pub n: V3<T>,
}

impl<T: Real> LaneFrame<T> {
    /// The shading frame at a point of a sphere with unit outward normal `n`: a tangent along
    /// the circles of latitude about the world Y axis (the direction of `alpha_x` of anisotropic
    /// models), Y x n normalised; at the poles, where that vanishes, the world X axis made
    /// orthogonal to n.
    #[inline(always)]
    pub fn sphere(n: V3<T>) -> LaneFrame<T> {
        let len2 = n.z.mul_add(n.z, n.x * n.x);
        let ok = len2.gt(T::c(1e-12));
        let along = V3::new(n.z, T::zero(), -n.x) * len2.max(T::c(1e-30)).sqrt().recip();
        let pole = (V3::c(1.0, 0.0, 0.0) - n * n.x).normalize_or(V3::c(1.0, 0.0, 0.0));
        let s = V3::select(ok, along, pole);
        LaneFrame { s, t: n.cross(s), n }
    }
    /// World-space `v` in the frame.
    #[inline(always)]
    pub fn to_local(&self, v: V3<T>) -> V3<T> {
        V3::new(v.dot(self.s), v.dot(self.t), v.dot(self.n))
    }
    /// Local `v` in world space.
    #[inline(always)]
    pub fn to_world(&self, v: V3<T>) -> V3<T> {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
}

/// Distance between neighbouring sphere centres in `Scene::grid`.
pub const GRID_SPACING: f64 = 2.4;

/// The shading frame at a point of a sphere with outward unit `normal`
/// ([`LaneFrame::sphere`] for one direction).
pub fn sphere_frame(normal: Vec3) -> Frame {
    let f = LaneFrame::<f64>::sphere(normal.into());
    Frame { s: f.s.into(), t: f.t.into(), n: f.n.into() }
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

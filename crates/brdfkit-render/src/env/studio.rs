//! The built-in procedural "studio" environment.

use super::EnvMap;
use crate::image::Image;
use brdfkit::Vec3;

/// The studio environment as an image.
pub(crate) fn studio_image(h: usize) -> Image {
    let w = 2 * h;
    let mut img = Image::new(w, h);
    // Soft rectangular lights: (centre direction, half-extents in radians (azimuth, elevation),
    // radiance).
    let lights: [(Vec3, f64, f64, [f64; 3]); 3] = [
        (Vec3::new(-0.55, 0.65, 0.52).normalize(), 0.42, 0.30, [9.0, 8.6, 8.0]),
        (Vec3::new(0.85, 0.15, 0.5).normalize(), 0.22, 0.45, [2.2, 2.4, 2.6]),
        (Vec3::new(0.2, 0.35, -0.9).normalize(), 0.60, 0.08, [6.0, 6.0, 6.0]),
    ];
    for y in 0..h {
        for x in 0..w {
            let u = (x as f64 + 0.5) / w as f64;
            let v = y as f64 / (h - 1) as f64;
            let d = EnvMap::uv_to_direction(u, v);
            // Background: a floor of dark grey, walls rising to a lighter ceiling.
            let t = 0.5 * (d.y + 1.0);
            let base = if d.y < 0.0 { 0.05 + 0.06 * t } else { 0.11 + 0.27 * t * t };
            let mut c = [base, base, base * 1.05];
            for (centre, ha, he, rad) in lights {
                // Local coordinates of d about the light's centre.
                let up = Vec3::Y;
                let right = up.cross(centre).normalize();
                let top = centre.cross(right);
                let cos_c = d.dot(centre);
                if cos_c <= 0.0 {
                    continue;
                }
                let a = d.dot(right).atan2(cos_c);
                let e = d.dot(top).atan2(cos_c);
                // Smooth edges (a smoothstep over 15% of the extent).
                let edge = |q: f64, half: f64| {
                    let s = ((half - q.abs()) / (0.15 * half)).clamp(0.0, 1.0);
                    s * s * (3.0 - 2.0 * s)
                };
                let k = edge(a, ha) * edge(e, he);
                for ch in 0..3 {
                    c[ch] += k * rad[ch];
                }
            }
            img.set(x, y, c.map(|v| v as f32));
        }
    }
    img
}

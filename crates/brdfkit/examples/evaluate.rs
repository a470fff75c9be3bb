//! The library in one page: a material description to a BSDF, then f, pdf and a sample in f64,
//! and f for many pairs at once through the batch path (f32 lanes at the best SIMD level).
//!
//! ```text
//! cargo run --release -p brdfkit --example evaluate
//! cargo run --release -p brdfkit --example evaluate -- '{"type":"oren-nayar","reflectance":0.5,"sigma":20}'
//! ```
//!
//! Directions are in the local shading frame (z = normal), both pointing away from the surface;
//! f excludes the cosine.

use brdfkit::geometry::spherical_direction;
use brdfkit::lanes::Level;
use brdfkit::material::MaterialDesc;
use brdfkit::{TransportMode, Vec2};

const GOLD: &str =
    r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#;

fn main() {
    let text = std::env::args().nth(1).unwrap_or_else(|| GOLD.to_string());
    // Every error of a description is one line naming the field, e.g. `distribution.alpha: ...`.
    let bsdf = match MaterialDesc::from_json_str(&text).and_then(|d| d.build()) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };

    // One pair: wo at 30 degrees, wi at 45 degrees on the other side of the normal.
    let wo = spherical_direction(30f64.to_radians(), 0.0);
    let wi = spherical_direction(45f64.to_radians(), std::f64::consts::PI);
    let f = bsdf.f(wo, wi, TransportMode::Radiance);
    println!("f(wo, wi)   = {:.6} {:.6} {:.6}", f[0], f[1], f[2]);
    println!("pdf(wo, wi) = {:.6}", bsdf.pdf(wo, wi));

    // One sample of wi given wo, from three canonical random numbers.
    match bsdf.sample_f(wo, 0.3, Vec2::new(0.25, 0.75), TransportMode::Radiance) {
        Some(s) => println!(
            "sample: wi = ({:.4}, {:.4}, {:.4}), pdf {:.6}, f {:.6} {:.6} {:.6}",
            s.wi.x, s.wi.y, s.wi.z, s.pdf, s.f[0], s.f[1], s.f[2]
        ),
        None => println!("sample: none for this wo"),
    }

    // Many pairs: structure-of-arrays f32 slices in and out. Here wi sweeps the plane of
    // incidence from -89 to 89 degrees.
    let n = 179;
    let (ox, oy, oz) = (vec![wo.x as f32; n], vec![wo.y as f32; n], vec![wo.z as f32; n]);
    let (mut ix, mut iy, mut iz) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
    for k in 0..n {
        let d = spherical_direction(
            ((k as f64) - 89.0).abs().to_radians(),
            if k < 89 { std::f64::consts::PI } else { 0.0 },
        );
        (ix[k], iy[k], iz[k]) = (d.x as f32, d.y as f32, d.z as f32);
    }
    let (mut r, mut g, mut b) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
    bsdf.f_batch([&ox, &oy, &oz], [&ix, &iy, &iz], TransportMode::Radiance, [&mut r, &mut g, &mut b]);
    let peak = (0..n).max_by(|&i, &j| r[i].total_cmp(&r[j])).unwrap_or(0);
    println!(
        "batch ({}): {n} pairs, red channel largest at theta_i = {} degrees ({:.4})",
        Level::active(),
        peak as i64 - 89,
        r[peak]
    );
}

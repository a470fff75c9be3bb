//! What one slider move costs the server: every view of `/api/views` at the page's sizes (lobe
//! 36 x 72, curves of 181 points, a 64 x 64 slice, a 200 x 200 lit sphere, the probe), and the
//! albedo (24 angles of `Bsdf::rho_hd`, and the page's preview of 256 samples an angle), per
//! gallery material (large batches and the angles run on rayon's threads).
//!
//! `cargo bench -p brdfkit-explore --bench views`

use brdfkit::material::MaterialDesc;
use brdfkit_explore::views::{self, CurveParams, ViewParams};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

const MATERIALS: &[&str] = &["lambertian", "ggx-gold", "beckmann-gold", "rough-glass", "plastic-mix", "ward-aniso"];

fn page_params() -> ViewParams {
    ViewParams {
        curves: CurveParams {
            theta_i: 45f64.to_radians(),
            phi_i: 0.0,
            theta_h: 0.0,
            theta_d: 45f64.to_radians(),
            phi_d: 90f64.to_radians(),
            n: 180,
        },
        lobe_n_theta: 36,
        lobe_n_phi: 72,
        slice_size: 64,
        sphere_size: 200,
        exposure: 0.0,
        probe: Some((30f64.to_radians(), 180f64.to_radians())),
    }
}

fn bench(c: &mut Criterion) {
    let p = page_params();
    for name in MATERIALS {
        let json = brdfkit::catalog::GALLERY.iter().find(|g| g.0 == *name).unwrap().1;
        let bsdf = MaterialDesc::from_json_str(json).unwrap().build().unwrap();
        c.bench_function(&format!("views/{name}"), |b| {
            b.iter(|| {
                let v = views::all(black_box(&bsdf), &p);
                black_box(serde_json::to_vec(&v).unwrap())
            })
        });
        c.bench_function(&format!("albedo/{name}"), |b| b.iter(|| black_box(views::albedo_out(&bsdf, 24, 0.0, None))));
        c.bench_function(&format!("albedo-preview/{name}"), |b| {
            b.iter(|| black_box(views::albedo_out(&bsdf, 24, 0.0, Some(256))))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);

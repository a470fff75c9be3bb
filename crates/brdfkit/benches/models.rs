//! Criterion benchmarks of f and sample_f for every model of the gallery, and of the batch path.
//!
//! Run with `cargo bench -p brdfkit --bench models`.

use brdfkit::catalog::GALLERY;
use brdfkit::material::MaterialDesc;
use brdfkit::sampling::{Sampler, sample_uniform_hemisphere};
use brdfkit::{TransportMode, Vec2, Vec3};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

const N: usize = 1024;

fn directions(seed: u64) -> Vec<(Vec3, Vec3, f64, Vec2)> {
    let mut s = Sampler::new(seed, 0);
    (0..N)
        .map(|_| {
            (sample_uniform_hemisphere(s.next_2d()), sample_uniform_hemisphere(s.next_2d()), s.next_1d(), s.next_2d())
        })
        .collect()
}

fn models(c: &mut Criterion) {
    let dirs = directions(1);
    let mut g = c.benchmark_group("f");
    g.throughput(Throughput::Elements(N as u64));
    for (name, json) in GALLERY {
        let b = MaterialDesc::from_json_str(json).unwrap().build().unwrap();
        g.bench_function(*name, |bench| {
            bench.iter(|| {
                for (wo, wi, _, _) in &dirs {
                    black_box(b.f(black_box(*wo), black_box(*wi), TransportMode::Radiance));
                }
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("sample_f");
    g.throughput(Throughput::Elements(N as u64));
    for (name, json) in GALLERY {
        let b = MaterialDesc::from_json_str(json).unwrap().build().unwrap();
        g.bench_function(*name, |bench| {
            bench.iter(|| {
                for (wo, _, uc, u) in &dirs {
                    black_box(b.sample_f(black_box(*wo), *uc, *u, TransportMode::Radiance));
                }
            })
        });
    }
    g.finish();
}

/// The batch path at the active SIMD level (`BRDFKIT_SIMD`), per model and operation, on 4096
/// pairs that stay in cache: `cargo bench -p brdfkit --bench models -- batch/`.
fn batch(c: &mut Criterion) {
    let n = 4096;
    let mut s = Sampler::new(2, 0);
    let mut d: Vec<Vec<f32>> = (0..9).map(|_| vec![0f32; n]).collect();
    for k in 0..n {
        let (a, b) = (sample_uniform_hemisphere(s.next_2d()), sample_uniform_hemisphere(s.next_2d()));
        let u = [s.next_1d(), s.next_1d(), s.next_1d()];
        for (col, v) in d.iter_mut().zip([a.x, a.y, a.z, b.x, b.y, b.z, u[0], u[1], u[2]]) {
            col[k] = v as f32;
        }
    }
    let mut out: Vec<Vec<f32>> = (0..7).map(|_| vec![0f32; n]).collect();
    let level = brdfkit::lanes::Level::active();
    for op in ["f", "pdf", "sample"] {
        let mut g = c.benchmark_group(format!("batch/{op}/{level}"));
        g.throughput(Throughput::Elements(n as u64));
        g.warm_up_time(std::time::Duration::from_millis(300));
        g.measurement_time(std::time::Duration::from_millis(1000));
        for (name, json) in GALLERY.iter().chain(EXTRA.iter()) {
            let b = MaterialDesc::from_json_str(json).unwrap().build().unwrap();
            let (wo, wi) = ([&d[0][..], &d[1], &d[2]], [&d[3][..], &d[4], &d[5]]);
            g.bench_function(*name, |bench| {
                bench.iter(|| {
                    let [x, y, z, r, gg, bb, p] = &mut out[..] else { unreachable!() };
                    match op {
                        "f" => b.f_batch(wo, wi, TransportMode::Radiance, [r, gg, bb]),
                        "pdf" => brdfkit::batch::pdf_batch(&b, wo, wi, p),
                        _ => brdfkit::batch::sample_batch(
                            &b,
                            wo,
                            &d[6],
                            [&d[7], &d[8]],
                            TransportMode::Radiance,
                            brdfkit::batch::SampleOut { wi: [x, y, z], weight: [r, gg, bb], pdf: p },
                        ),
                    }
                })
            });
        }
        g.finish();
    }
}

/// Configurations beside the gallery that the Mitsuba comparison uses.
const EXTRA: &[(&str, &str)] = &[
    (
        "beckmann-gold-aniso",
        r#"{"type":"microfacet","distribution":{"type":"beckmann","alpha_x":0.1,"alpha_y":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#,
    ),
    (
        "ggx-gold-aniso",
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha_x":0.1,"alpha_y":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#,
    ),
];

criterion_group!(benches, models, batch);
criterion_main!(benches);

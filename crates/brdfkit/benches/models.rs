//! Criterion benchmarks of f and sample_f for every model of the gallery, and of the batch path.
//!
//! Run with `cargo bench -p brdfkit --bench models`.

use brdfkit::catalog::GALLERY;
use brdfkit::material::MaterialDesc;
use brdfkit::sampling::{Sampler, sample_uniform_hemisphere};
use brdfkit::{TransportMode, Vec2, Vec3};
use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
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

fn batch(c: &mut Criterion) {
    let n = 4096;
    let mut s = Sampler::new(2, 0);
    let mut d: Vec<Vec<f32>> = (0..6).map(|_| vec![0f32; n]).collect();
    for k in 0..n {
        let (a, b) = (sample_uniform_hemisphere(s.next_2d()), sample_uniform_hemisphere(s.next_2d()));
        for (col, v) in d.iter_mut().zip([a.x, a.y, a.z, b.x, b.y, b.z]) {
            col[k] = v as f32;
        }
    }
    let mut g = c.benchmark_group("f_batch");
    g.throughput(Throughput::Elements(n as u64));
    for (name, json) in [
        (
            "ggx-gold",
            r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#,
        ),
        (
            "ggx-aniso-schlick",
            r#"{"type":"microfacet","distribution":{"type":"ggx","alpha_x":0.1,"alpha_y":0.3},"fresnel":{"type":"schlick","r0":0.04}}"#,
        ),
        (
            "beckmann-gold",
            r#"{"type":"microfacet","distribution":{"type":"beckmann","alpha":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#,
        ),
    ] {
        let b = MaterialDesc::from_json_str(json).unwrap().build().unwrap();
        g.bench_function(name, |bench| {
            bench.iter_batched_ref(
                || (vec![0f32; n], vec![0f32; n], vec![0f32; n]),
                |(r, gg, bb)| {
                    b.f_batch([&d[0], &d[1], &d[2]], [&d[3], &d[4], &d[5]], TransportMode::Radiance, [r, gg, bb])
                },
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, models, batch);
criterion_main!(benches);

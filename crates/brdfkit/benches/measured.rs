//! Benchmarks of measured data: loading a MERL table, random lookups (compared, when
//! `MERL_REFERENCE_BIN` names the harness built by tools/merl_reference/run.sh, with the C
//! reference lookup on the same inputs in the same run), and tabulating 20 M raw samples.
//!
//! `cargo bench -p brdfkit --bench measured` (criterion), or tools/merl_reference/run.sh.

use brdfkit::Vec3;
use brdfkit::bxdf::{BxDF, TransportMode};
use brdfkit::material::MaterialDesc;
use brdfkit::measured::merl::{self, MerlTable, TableBxdf};
use brdfkit::measured::tabulate::{RawSample, TabulateOptions, tabulate_file, tabulate_fn, write_binary_samples};
use criterion::{Criterion, Throughput};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

const GOLD: &str =
    r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#;

/// splitmix64, shared with tools/merl_reference/merl_ref.c.
fn next(s: &mut u64) -> u64 {
    *s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *s;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

fn unit_double(s: &mut u64) -> f64 {
    (next(s) >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

/// Input k (as the C harness draws it): (theta_in, phi_in, theta_out, phi_out).
fn input(k: u64) -> [f64; 4] {
    let mut s = k * 4;
    let ci = unit_double(&mut s);
    let pi = 2.0 * std::f64::consts::PI * unit_double(&mut s);
    let co = unit_double(&mut s);
    let po = 2.0 * std::f64::consts::PI * unit_double(&mut s);
    [ci.acos(), pi, co.acos(), po]
}

struct Fixture {
    dir: PathBuf,
    table_path: PathBuf,
    table: Arc<MerlTable>,
}

fn fixture() -> Fixture {
    let dir = std::env::temp_dir().join(format!("brdfkit-bench-measured-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let b = MaterialDesc::from_json_str(GOLD).unwrap().build().unwrap();
    let table = Arc::new(tabulate_fn(&|wo, wi| b.f(wo, wi, TransportMode::Radiance)).0);
    let table_path = dir.join("gold.binary");
    table.write(&table_path).unwrap();
    Fixture { dir, table_path, table }
}

fn bench_load(c: &mut Criterion, fx: &Fixture) {
    let mut g = c.benchmark_group("measured/load");
    g.sample_size(20);
    g.bench_function("merl_table_read", |b| b.iter(|| black_box(MerlTable::read(&fx.table_path).unwrap())));
    g.finish();
}

const LOOKUPS: usize = 1 << 20;

fn bench_lookup(c: &mut Criterion, fx: &Fixture) {
    let angles: Vec<[f64; 4]> = (0..LOOKUPS as u64).map(input).collect();
    let dirs: Vec<(Vec3, Vec3)> =
        angles.iter().map(|a| (merl::reference_direction(a[0], a[1]), merl::reference_direction(a[2], a[3]))).collect();
    let bxdf = TableBxdf::new(fx.table.clone(), false);
    let mut g = c.benchmark_group("measured/lookup");
    g.throughput(Throughput::Elements(LOOKUPS as u64));
    g.sample_size(20);
    g.bench_function("bxdf_f_vectors", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &(wi, wo) in &dirs {
                sum += bxdf.f(wo, wi, TransportMode::Radiance)[0];
            }
            black_box(sum)
        })
    });
    g.bench_function("bin_of_vectors", |b| {
        b.iter(|| {
            let mut sum = 0usize;
            for &(wi, wo) in &dirs {
                sum += merl::bin_of(wi, wo).index();
            }
            black_box(sum)
        })
    });
    g.bench_function("table_lookup_angles", |b| b.iter(|| black_box(lookup_angles(&fx.table, &angles))));
    g.bench_function("reference_arithmetic_angles", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for a in &angles {
                let bin = merl::reference_bin_angles(a[0], a[1], a[2], a[3]);
                sum += fx.table.stored(bin)[0] as f64;
            }
            black_box(sum)
        })
    });
    g.finish();
}

/// Lookups from angles, converted to vectors inside the loop as the reference reader does.
fn lookup_angles(t: &MerlTable, angles: &[[f64; 4]]) -> f64 {
    angles.iter().map(|a| t.lookup_angles(a[0], a[1], a[2], a[3])[0]).sum()
}

const RAW_SAMPLES: usize = 20_000_000;

fn raw_file(fx: &Fixture) -> PathBuf {
    let p = fx.dir.join("raw.bin");
    let b = MaterialDesc::from_json_str(GOLD).unwrap().build().unwrap();
    let mut k = 7u64;
    let samples = (0..RAW_SAMPLES).map(move |_| {
        let wi =
            brdfkit::sampling::sample_cosine_hemisphere(brdfkit::Vec2::new(unit_double(&mut k), unit_double(&mut k)));
        let wo =
            brdfkit::sampling::sample_cosine_hemisphere(brdfkit::Vec2::new(unit_double(&mut k), unit_double(&mut k)));
        let noise = 1.0 + 0.05 * (unit_double(&mut k) - 0.5);
        RawSample { wi, wo, value: b.f(wo, wi, TransportMode::Radiance) * noise }
    });
    write_binary_samples(&p, samples).unwrap();
    p
}

fn bench_tabulate(c: &mut Criterion, fx: &Fixture, raw: &Path) {
    let mut g = c.benchmark_group("measured/tabulate");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(30));
    g.throughput(Throughput::Elements(RAW_SAMPLES as u64));
    g.bench_function("raw_samples_20M_binary", |b| {
        b.iter(|| {
            let opts = TabulateOptions { spill_dir: fx.dir.clone(), ..Default::default() };
            black_box(tabulate_file(raw, opts, &mut |_| {}).unwrap())
        })
    });
    g.finish();
}

/// Lookups per second of `f` over inputs 0..n split among `threads` threads, best of 5.
fn rate(threads: usize, n: usize, f: &(dyn Fn(std::ops::Range<usize>) -> f64 + Sync)) -> f64 {
    let mut best: f64 = 0.0;
    for _ in 0..5 {
        let t = Instant::now();
        let per = n.div_ceil(threads);
        let sum: f64 = std::thread::scope(|s| {
            let hs: Vec<_> = (0..threads).map(|k| s.spawn(move || f(k * per..((k + 1) * per).min(n)))).collect();
            hs.into_iter().map(|h| h.join().unwrap()).sum()
        });
        black_box(sum);
        best = best.max(n as f64 / t.elapsed().as_secs_f64());
    }
    best
}

/// The comparison with the C reference harness, printed as plain lines.
fn compare_with_reference(fx: &Fixture) {
    let Ok(bin) = std::env::var("MERL_REFERENCE_BIN") else {
        println!(
            "measured/compare: set MERL_REFERENCE_BIN (tools/merl_reference/run.sh does) to compare with the C reference"
        );
        return;
    };
    let n = 4_000_000usize;
    let angles: Vec<[f64; 4]> = (0..n as u64).map(input).collect();
    let dirs: Vec<(Vec3, Vec3)> =
        angles.iter().map(|a| (merl::reference_direction(a[0], a[1]), merl::reference_direction(a[2], a[3]))).collect();
    let index_sum: u64 = angles[..1_000_000]
        .iter()
        .map(|a| {
            merl::bin_of(merl::reference_direction(a[0], a[1]), merl::reference_direction(a[2], a[3])).index() as u64
        })
        .sum();
    let bxdf = TableBxdf::new(fx.table.clone(), false);
    let vectors =
        |r: std::ops::Range<usize>| dirs[r].iter().map(|&(wi, wo)| bxdf.f(wo, wi, TransportMode::Radiance)[0]).sum();
    let from_angles = |r: std::ops::Range<usize>| lookup_angles(&fx.table, &angles[r]);
    let batch_angles = |r: std::ops::Range<usize>| {
        let mut out = vec![brdfkit::Rgb::ZERO; 4096];
        let mut sum = 0.0;
        for c in angles[r].chunks(4096) {
            fx.table.lookup_angles_batch(c, &mut out[..c.len()]);
            sum += out[..c.len()].iter().map(|v| v[0]).sum::<f64>();
        }
        sum
    };
    for threads in [1usize, 2] {
        let out = std::process::Command::new(&bin)
            .args([fx.table_path.to_str().unwrap(), &n.to_string(), &threads.to_string()])
            .output()
            .expect("run the C reference harness");
        let text = String::from_utf8_lossy(&out.stdout);
        let field =
            |k: &str| text.lines().find_map(|l| l.strip_prefix(k)).map(|v| v.trim().to_string()).unwrap_or_default();
        let c_rate: f64 = field("lookups_per_second:").parse().unwrap_or(f64::NAN);
        let c_index: u64 = field("index_checksum:").parse().unwrap_or(0);
        let ours_v = rate(threads, n, &vectors);
        let ours_a = rate(threads, n, &from_angles);
        let ours_b = rate(threads, n, &batch_angles);
        println!(
            "measured/compare threads={threads}: C reference (gcc -O2) {c_rate:.3e} lookups/s; brdfkit BxDF f(wo, wi) {ours_v:.3e} ({:.2}x); brdfkit from angles {ours_a:.3e} ({:.2}x); brdfkit from angles, batch {ours_b:.3e} ({:.2}x); bins agree on 1e6 inputs: {}",
            ours_v / c_rate,
            ours_a / c_rate,
            ours_b / c_rate,
            c_index == index_sum
        );
    }
}

fn main() {
    let fx = fixture();
    let mut c = Criterion::default().configure_from_args();
    bench_load(&mut c, &fx);
    bench_lookup(&mut c, &fx);
    let filter = std::env::args().skip(1).find(|a| !a.starts_with('-')).unwrap_or_default();
    if filter.is_empty() || "measured/tabulate/raw_samples_20M_binary".contains(&filter) {
        let raw = raw_file(&fx);
        bench_tabulate(&mut c, &fx, &raw);
    }
    c.final_summary();
    compare_with_reference(&fx);
    std::fs::remove_dir_all(&fx.dir).ok();
}

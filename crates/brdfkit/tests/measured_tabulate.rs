//! Tabulation: a simulated acquisition (20 M noisy samples with gross outliers) reproduces the
//! material through the robust average; sample files (CSV and binary) stream with bounded memory
//! and give the same table; bad sample files give one clear error; tables re-tabulate exactly.

use brdfkit::bsdf::Bsdf;
use brdfkit::bxdf::{Bxdf, TransportMode};
use brdfkit::material::MaterialDesc;
use brdfkit::measured::Measured;
use brdfkit::measured::merl::{self, BINS, Bin, MerlTable, TableBxdf};
use brdfkit::measured::synth;
use brdfkit::measured::tabulate::{
    RawSample, SampleTabulator, TabulateOptions, tabulate_file, tabulate_fn, trimmed_mean, write_binary_samples,
};
use brdfkit::sampling::Sampler;
use brdfkit::{Rgb, Vec3};
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

const PLASTIC: &str = r#"{"type":"mix","components":[{"weight":1,"bsdf":{"type":"lambertian","reflectance":[0.5,0.3,0.2]}},{"weight":1,"bsdf":{"type":"microfacet","distribution":{"type":"ggx","alpha":0.25},"fresnel":{"type":"dielectric","eta":1.5}}}]}"#;

fn material(json: &str) -> Bsdf {
    MaterialDesc::from_json_str(json).unwrap().build().unwrap()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("brdfkit-measured-tab-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A sample in bin `b`, at a uniformly random position inside it, rotated about the normal.
fn sample_in_bin(b: Bin, s: &mut Sampler) -> (Vec3, Vec3) {
    let u = (b.theta_h as f64 + s.next_1d()) / 90.0;
    let th = u * u * std::f64::consts::FRAC_PI_2;
    let td = (b.theta_d as f64 + s.next_1d()) / 90.0 * std::f64::consts::FRAC_PI_2;
    let pd = (b.phi_d as f64 + s.next_1d()) / 180.0 * std::f64::consts::PI;
    let (wi, wo) = merl::directions(th, td, pd);
    let (sp, cp) = (s.next_1d() * 2.0 * std::f64::consts::PI).sin_cos();
    let rot = |w: Vec3| Vec3::new(w.x * cp - w.y * sp, w.x * sp + w.y * cp, w.z);
    (rot(wi), rot(wo))
}

/// A measurement: 2% noise, and with probability 5% a gross outlier (a glint up to 10x, or a
/// dropout).
fn measure(f: Rgb, s: &mut Sampler) -> Rgb {
    let u = s.next_1d();
    if u < 0.025 {
        f * (3.0 + 7.0 * s.next_1d())
    } else if u < 0.05 {
        f * (0.2 * s.next_1d())
    } else {
        // Box-Muller.
        let g = (-2.0 * s.next_1d().max(1e-300).ln()).sqrt() * (2.0 * std::f64::consts::PI * s.next_1d()).cos();
        f * (1.0 + 0.02 * g)
    }
}

#[test]
fn simulated_acquisition_reproduces_the_material() {
    let bsdf = material(PLASTIC);
    let (truth, _) = tabulate_fn(&|wo, wi| bsdf.f(wo, wi, TransportMode::Radiance));
    let valid: Vec<Bin> = (0..BINS).map(Bin::from_index).filter(|&b| truth.value(b).is_some()).collect();
    let total = 20_000_000usize;
    let dir = temp_dir("acq");
    let mut tab = SampleTabulator::new(
        TabulateOptions { run_records: 6_000_000, spill_dir: dir.clone(), ..Default::default() },
        "simulated acquisition",
    );
    let chunk = 1_000_000;
    for c in 0..total / chunk {
        let samples: Vec<RawSample> = (0..chunk)
            .into_par_iter()
            .with_min_len(10_000)
            .map(|k| {
                let j = c * chunk + k;
                let mut s = Sampler::new(j as u64, 77);
                let (wi, wo) = sample_in_bin(valid[j % valid.len()], &mut s);
                RawSample { wi, wo, value: measure(bsdf.f(wo, wi, TransportMode::Radiance), &mut s) }
            })
            .collect();
        tab.add(&samples, (c * chunk + 1) as u64, "sample").unwrap();
    }
    let (table, report) = tab.finish().unwrap();
    assert_eq!(report.records, total as u64);
    assert!(report.spilled_runs >= 3, "{report:?}");
    let (mut sum2, mut n) = (0.0, 0usize);
    let mut worst: f64 = 0.0;
    for &b in &valid {
        let (Some(est), Some(want)) = (table.value(b), truth.value(b)) else { continue };
        for c in 0..3 {
            if want[c] > 1e-6 {
                let r = (est[c] - want[c]) / want[c];
                sum2 += r * r;
                n += 1;
                worst = worst.max(r.abs());
            }
        }
    }
    let rms = (sum2 / n as f64).sqrt();
    eprintln!("simulated acquisition: {report:?}; relative RMS {rms:.4} over {n} bin channels, worst {worst:.3}");
    assert!(n > 3 * valid.len() * 9 / 10);
    assert!(rms < 0.02, "relative RMS {rms}");
    // No temporary runs are left behind.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn trimmed_mean_drops_a_quarter_at_each_end() {
    let mut v = [1.0f32, 100.0, 2.0, 3.0, -50.0, 4.0, 5.0, 6.0];
    assert_eq!(trimmed_mean(&mut v), 3.5);
    assert_eq!(trimmed_mean(&mut [7.0f32]), 7.0);
    assert_eq!(trimmed_mean(&mut [1.0f32, 2.0, 9.0]), 4.0);
    assert_eq!(trimmed_mean(&mut []), 0.0);
}

fn small_samples(n: usize, seed: u64) -> Vec<RawSample> {
    let bsdf = material(PLASTIC);
    let mut s = Sampler::new(seed, 1);
    (0..n)
        .map(|_| {
            let wi = brdfkit::sampling::sample_uniform_sphere(s.next_2d());
            let wo = brdfkit::sampling::sample_cosine_hemisphere(s.next_2d());
            let f = bsdf.f(wo, wi, TransportMode::Radiance);
            // Non-unit directions are normalised by the reader.
            RawSample { wi: wi * 2.5, wo, value: measure(f, &mut s) }
        })
        .collect()
}

#[test]
fn sample_files_stream_to_the_same_table() {
    let dir = temp_dir("files");
    let samples = small_samples(300_000, 4);
    // Binary and CSV of the same records (f32 values, so that both hold the same numbers).
    let rounded: Vec<RawSample> = samples
        .iter()
        .map(|s| {
            let r = |v: Vec3| Vec3::new(v.x as f32 as f64, v.y as f32 as f64, v.z as f32 as f64);
            RawSample { wi: r(s.wi), wo: r(s.wo), value: s.value.map(|c| c as f32 as f64) }
        })
        .collect();
    write_binary_samples(&dir.join("s.bin"), rounded.iter().copied()).unwrap();
    let mut csv = String::from("wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b\n");
    for s in &rounded {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            s.wi.x, s.wi.y, s.wi.z, s.wo.x, s.wo.y, s.wo.z, s.value[0], s.value[1], s.value[2]
        ));
    }
    std::fs::write(dir.join("s.csv"), csv).unwrap();
    let in_memory = {
        let mut t = SampleTabulator::new(TabulateOptions { spill_dir: dir.clone(), ..Default::default() }, "memory");
        t.add(&rounded, 1, "sample").unwrap();
        t.finish().unwrap()
    };
    let mut last = 0;
    let small_runs = TabulateOptions { run_records: 10_000, spill_dir: dir.clone(), ..Default::default() };
    let bin = tabulate_file(&dir.join("s.bin"), small_runs.clone(), &mut |d| last = d).unwrap();
    assert_eq!(last, std::fs::metadata(dir.join("s.bin")).unwrap().len());
    let csv = tabulate_file(&dir.join("s.csv"), small_runs, &mut |_| {}).unwrap();
    assert!(bin.1.spilled_runs >= 15, "{:?}", bin.1);
    assert_eq!(bin.0, in_memory.0);
    assert_eq!(csv.0, in_memory.0);
    let r = &in_memory.1;
    assert_eq!(r.records, 300_000);
    assert!(r.below_horizon > 140_000 && r.below_horizon < 160_000, "{r:?}");
    assert_eq!(r.records, r.used + r.below_horizon);
    assert!(r.empty_bins > 0 && r.empty_bins - r.filled_bins == in_memory.0.missing_bins(), "{r:?}");
    assert!(r.filled_bins > 0 && r.filled_bins == r.empty_bins_above_horizon, "{r:?}");
    assert_eq!((bin.1.empty_bins, csv.1.empty_bins), (r.empty_bins, r.empty_bins));
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "temporary runs left: {names:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_sample_files_give_one_clear_error() {
    let dir = temp_dir("bad");
    let run = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        let e = tabulate_file(&p, TabulateOptions { spill_dir: dir.clone(), ..Default::default() }, &mut |_| {})
            .unwrap_err();
        assert_eq!(e.file, p.display().to_string());
        e.problem
    };
    let mut b = b"BRDFSMP1".to_vec();
    b.extend_from_slice(&[0u8; 36 * 3 + 5]);
    assert!(run("bad.bin", &b).contains("do not divide into 36-byte records (5 left over)"));
    let mut b = b"BRDFSMP1".to_vec();
    for x in [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0, f32::NAN, 0.1, 0.1] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    let p = run("nan.bin", &b);
    assert!(p.starts_with("record 1: red value: NaN"), "{p}");
    let p = run("nan.csv", b"0,0,1,0,0,1,0.1,0.1,0.1\n0,0,1,0,0,1,0.1,nan,0.1\n");
    assert!(p.starts_with("line 2: green value: NaN"), "{p}");
    let p = run("big.csv", b"0,0,1,0,0,1,0.1,0.1,0.1\n0,0,1,0,0,1,0.1,0.1,1e300\n");
    assert!(p.starts_with("line 2: blue value: 1e300 is beyond the range"), "{p}");
    let mut b = b"BRDFSMP1".to_vec();
    for x in [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0, 3e38, 0.1, 0.1] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    let p = run("big.bin", &b);
    assert!(p.starts_with("record 1: red value:") && p.contains("beyond the range"), "{p}");
    assert!(run("empty.csv", b"").starts_with("no records"));
    assert!(run("header.csv", b"wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b\n").starts_with("no records"));
    assert!(run("magic.bin", b"BRDFSMP1").starts_with("no records"));
    assert!(run("below.csv", b"0,0,-1,0,0,1,0.1,0.1,0.1\n").starts_with("no valid record"));
    let p = run("inf.csv", b"# c\n0,0,1,0,inf,1,0.1,0.1,0.1\n");
    assert!(p.starts_with("line 2:") && p.contains("direction is not finite"), "{p}");
    let p = run("fields.csv", b"wi_x,wi_y\n0,0,1,0,0,1,0.1,0.1\n");
    assert!(p.starts_with("line 2: 8 fields"), "{p}");
    let p = run("zero.csv", b"0,0,0,0,0,1,0.1,0.1,0.1\n");
    assert!(p.contains("zero length"), "{p}");
    let p = run("text.csv", b"0,0,1,0,0,1,0.1,0.1,x\n");
    assert!(p.contains("'x' is not a number"), "{p}");
    let e = tabulate_file(&dir.join("missing.csv"), TabulateOptions::default(), &mut |_| {}).unwrap_err();
    assert!(e.problem.starts_with("cannot read"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn tables_retabulate_exactly_and_synth_writes_a_manifest() {
    let dir = temp_dir("synth");
    let entries = synth::generate(&dir, 4, 9, &mut |_| {}).unwrap();
    assert_eq!(entries.iter().map(|e| e.kind).collect::<Vec<_>>(), synth::KINDS);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["tables"].as_array().unwrap().len(), 4);
    for (e, m) in entries.iter().zip(manifest["tables"].as_array().unwrap()) {
        let t = Arc::new(MerlTable::read(&dir.join(&e.file)).unwrap());
        // The manifest's material, tabulated again, gives the file.
        let d = MaterialDesc::from_value(m["material"].clone()).unwrap().build().unwrap();
        assert_eq!(tabulate_fn(&|wo, wi| d.f(wo, wi, TransportMode::Radiance)).0, *t);
        // A table tabulated from the table's own BxDF is the same table.
        let b = Bsdf::single(Bxdf::Measured(Measured::Table(TableBxdf::new(t.clone(), false))));
        assert_eq!(tabulate_fn(&|wo, wi| b.f(wo, wi, TransportMode::Radiance)).0, *t, "{}", e.file);
        assert_eq!(t.missing_bins(), e.missing_bins);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Hole filling: bins emptied around normal incidence (theta_h < 6 bins) and a band of theta_d
/// take the nearest bins' values; a constant table stays constant, a smooth one stays within the
/// range of its data, bins below the horizon stay missing, and a table with no data is left as is.
#[test]
fn fill_missing_takes_the_nearest_bins_values() {
    use brdfkit::measured::tabulate::fill_missing;
    let lambert = material(r#"{"type":"lambertian","reflectance":[0.6,0.4,0.2]}"#);
    let plastic = material(PLASTIC);
    for (name, bsdf) in [("lambertian", &lambert), ("plastic", &plastic)] {
        let (truth, _) = tabulate_fn(&|wo, wi| bsdf.f(wo, wi, TransportMode::Radiance));
        let below = truth.missing_bins();
        let mut holed = truth.clone();
        let mut punched = 0;
        for i in 0..BINS {
            let b = Bin::from_index(i);
            if (b.theta_h < 6 || (40..44).contains(&b.theta_d)) && truth.value(b).is_some() {
                holed.set(b, None);
                punched += 1;
            }
        }
        assert_eq!(holed.missing_bins(), below + punched);
        let filled = fill_missing(&mut holed);
        assert_eq!(filled, punched, "{name}");
        assert_eq!(holed.missing_bins(), below, "{name}: only the bins below the horizon stay missing");
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [0f64; 3]);
        for v in (0..BINS).filter_map(|i| truth.value(Bin::from_index(i))) {
            for c in 0..3 {
                lo[c] = lo[c].min(v[c]);
                hi[c] = hi[c].max(v[c]);
            }
        }
        for i in 0..BINS {
            let b = Bin::from_index(i);
            let (Some(got), Some(want)) = (holed.value(b), truth.value(b)) else { continue };
            for c in 0..3 {
                assert!(got[c] >= lo[c] * (1.0 - 1e-6) && got[c] <= hi[c] * (1.0 + 1e-6), "{name} {b:?}");
                if name == "lambertian" {
                    assert!((got[c] - want[c]).abs() <= 1e-6 * want[c], "{name} {b:?}: {} vs {}", got[c], want[c]);
                }
            }
        }
        // Normal incidence reads the nearest data, close to the model there.
        let f0 = holed.lookup(Vec3::Z, Vec3::Z).expect("normal incidence filled");
        let want = bsdf.f(Vec3::Z, Vec3::Z, TransportMode::Radiance);
        eprintln!("{name}: normal incidence after filling {f0}, model {want}");
        assert!((0..3).all(|c| (f0[c] - want[c]).abs() <= 0.1 * want[c]), "{name}: {f0} vs {want}");
    }
    let mut empty = MerlTable::empty();
    assert_eq!(fill_missing(&mut empty), 0);
    assert_eq!(empty.missing_bins(), BINS);
}

/// Every kind `synth` writes is physical: over 256 random materials (64 of each kind) the whole
/// validation suite passes (energy conservation with it), at one family-wise level over all of
/// their chi-square tests.
#[test]
fn synthesised_materials_pass_the_validation_suite() {
    use brdfkit::validation::{CheckOptions, check_bsdf};
    let materials: Vec<(String, Bsdf)> = (0..256u64)
        .map(|i| {
            let kind = synth::KINDS[i as usize % synth::KINDS.len()];
            let mut s = Sampler::new(1000 + i, 0);
            let v = synth::random_material(kind, &mut s);
            let b = MaterialDesc::from_value(v.clone()).and_then(|d| d.build()).unwrap_or_else(|e| panic!("{v}: {e}"));
            (v.to_string(), b)
        })
        .collect();
    // Fewer chi-square samples than `check --quick`: 256 materials, and energy conservation (the
    // check a badly built kind fails) keeps its sample count.
    let mut opts = CheckOptions { chi2_samples: 40_000, pairs: 200, ..CheckOptions::quick() };
    opts.sidak_tests = materials.iter().map(|(_, b)| opts.chi2_tests_for(b)).sum::<usize>().max(1);
    let failures: Vec<String> = materials
        .par_iter()
        .filter_map(|(json, b)| {
            let r = check_bsdf(b, &opts);
            (!r.passed()).then(|| {
                let why: Vec<String> = r
                    .results
                    .iter()
                    .filter(|c| c.status == brdfkit::validation::Status::Fail)
                    .map(|c| c.detail.clone())
                    .collect();
                format!("{json}: {}", why.join("; "))
            })
        })
        .collect();
    assert!(failures.is_empty(), "{} of 256 synthesised materials fail:\n{}", failures.len(), failures.join("\n"));
}

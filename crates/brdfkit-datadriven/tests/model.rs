//! The linear model on the first 12 materials of merl-fits: its singular values against numpy's,
//! exact reconstruction of a member, a held-out table's error against the number of components,
//! the model file, the sparse reconstruction and the embedding.

mod common;

use brdfkit_datadriven::embed::{EmbedOptions, Embedding, leave_one_out};
use brdfkit_datadriven::metrics::{AlbedoQuadrature, BinGeometry, errors, validity};
use brdfkit_datadriven::source::Source;
use brdfkit_datadriven::sparse;
use brdfkit_datadriven::{BuildOptions, Mapping, Model, Progress};
use std::sync::OnceLock;

struct Db {
    _dir: tempfile::TempDir,
    jsonl: std::path::PathBuf,
    model: Model,
}

fn first12() -> &'static Db {
    static DB: OnceLock<Db> = OnceLock::new();
    DB.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tempdir");
        let jsonl = common::subset(dir.path(), "m12.jsonl", |i| i < 12);
        let src = Source::open(&jsonl, &[]).expect("source");
        let opts = BuildOptions { mapping: Mapping::Nielsen, components: 45, embed: None };
        let (model, report) = Model::build(&src, &opts, &Progress::none()).expect("build");
        assert_eq!(report.components_kept, 11);
        Db { _dir: dir, jsonl, model }
    })
}

fn reference() -> serde_json::Value {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/svd_reference.json");
    serde_json::from_str(&std::fs::read_to_string(p).expect("svd_reference.json")).expect("json")
}

fn check_singular_values(model: &Model, mapping: &str) {
    let r = reference();
    let want: Vec<f64> = r["mappings"][mapping].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let names: Vec<String> =
        r["materials"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect();
    assert_eq!(names, model.names);
    assert_eq!(r["bins_used"].as_u64().unwrap() as usize, model.bins.len());
    assert_eq!(want.len(), model.singular_values.len());
    for (i, (a, b)) in model.singular_values.iter().zip(&want).enumerate() {
        let rel = (a - b).abs() / b;
        assert!(rel < 1e-4, "{mapping}: singular value {} is {a}, numpy {b} (relative {rel:e})", i + 1);
    }
}

#[test]
fn singular_values_match_numpy_nielsen() {
    check_singular_values(&first12().model, "nielsen");
}

#[test]
fn singular_values_match_numpy_log() {
    let src = Source::open(&first12().jsonl, &[]).unwrap();
    let opts = BuildOptions { mapping: Mapping::Log, components: 45, embed: None };
    let (model, _) = Model::build(&src, &opts, &Progress::none()).unwrap();
    check_singular_values(&model, "log");
}

#[test]
fn a_member_reconstructs_to_f32_rounding_with_all_components() {
    let db = first12();
    let m = &db.model;
    let src = Source::open(&db.jsonl, &[]).unwrap();
    assert_eq!(src.candidates(), m.bins, "no bin left out: the candidates are the model's bins");
    for i in [0, 5, 11] {
        let rho = src.row(i).unwrap();
        let x = m.map(&rho);
        let c = m.project_mapped(&x, m.k).unwrap();
        for (a, b) in c.iter().zip(m.coords_of(i)) {
            assert!((a - b).abs() <= 1e-5 * m.singular_values[0], "coordinate {a} against stored {b}");
        }
        let xr = m.reconstruct_mapped(&c).unwrap();
        let worst = x.iter().zip(&xr).map(|(a, b)| (a - b).abs() as f64).fold(0.0, f64::max);
        // f32 rounding of sums of 11 terms of size up to |c| |u| ~ 1.
        assert!(worst < 1e-5, "material {i}: largest mapped difference {worst:e}");
        let rr = m.unmap(&xr);
        let worst_rel = rho
            .iter()
            .zip(&rr)
            .map(|(a, b)| ((a - b).abs() as f64) / (*a as f64 + brdfkit_datadriven::mapping::EPSILON))
            .fold(0.0, f64::max);
        assert!(worst_rel < 1e-4, "material {i}: largest relative BRDF difference {worst_rel:e}");
        // With fewer components it is not exact: the test can fail.
        let x5 = m.reconstruct_mapped(&c[..5]).unwrap();
        let worst5 = x.iter().zip(&x5).map(|(a, b)| (a - b).abs() as f64).fold(0.0, f64::max);
        assert!(worst5 > 1e-2, "5 components reconstruct too well ({worst5:e}): is the test measuring anything?");
    }
}

#[test]
fn a_held_out_tables_error_falls_with_components() {
    let db = first12();
    let src = Source::open(&db.jsonl, &["blue-fabric".to_string()]).unwrap();
    let (m, _) = Model::build(&src, &BuildOptions::default(), &Progress::none()).unwrap();
    assert_eq!(m.k, 10);
    let full = Source::open(&db.jsonl, &[]).unwrap();
    let i = full.names.iter().position(|n| n == "blue-fabric").unwrap();
    let rho = full.row(i).unwrap();
    let x = m.map(&rho);
    let c = m.project_mapped(&x, m.k).unwrap();
    let geo = BinGeometry::of(&m.bins);
    let errs: Vec<_> = (0..=m.k)
        .map(|k| {
            let xr = m.reconstruct_mapped(&c[..k]).unwrap();
            let mut rr = m.unmap(&xr);
            rr.iter_mut().for_each(|v| *v = v.max(0.0));
            errors(&geo, &rho, &rr, &x, &xr)
        })
        .collect();
    for w in errs.windows(2) {
        assert!(w[1].mapped <= w[0].mapped * (1.0 + 1e-9), "mapped error rose: {:?}", errs);
    }
    assert!(errs[m.k].mapped < 0.5 * errs[0].mapped, "{errs:?}");
    assert!(errs[m.k].ngan < 0.5 * errs[0].ngan, "{errs:?}");
    assert!(errs[m.k].log < 0.5 * errs[0].log, "{errs:?}");
    // Held out, it does not reconstruct exactly.
    assert!(errs[m.k].mapped > 1e-3, "{errs:?}");
}

#[test]
fn the_model_file_round_trips_and_corruption_is_an_error() {
    let m = &first12().model;
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.safetensors");
    m.save(&p).unwrap();
    let l = Model::load(&p).unwrap();
    assert_eq!(l.names, m.names);
    assert_eq!(l.bins, m.bins);
    assert_eq!(l.mean, m.mean);
    assert_eq!(l.median, m.median);
    assert_eq!(l.basis(), m.basis());
    assert_eq!(l.singular_values, m.singular_values);
    assert_eq!(l.coordinates, m.coordinates);
    // Only the model file is left in the folder (no temporary file).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    // numpy-readable layout: the header is JSON with the documented tensors.
    let bytes = std::fs::read(&p).unwrap();
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
    for t in ["mask", "mean", "basis", "median", "singular_values", "coordinates"] {
        assert!(header.get(t).is_some(), "tensor {t} missing from the header");
    }
    assert_eq!(header["basis"]["shape"], serde_json::json!([m.columns(), m.k]));
    // Corruptions.
    let bad = dir.path().join("bad.safetensors");
    for (what, data) in [
        ("garbage", b"this is not a model".to_vec()),
        ("truncated", bytes[..bytes.len() / 2].to_vec()),
        ("empty", Vec::new()),
    ] {
        std::fs::write(&bad, &data).unwrap();
        let e = Model::load(&bad).err().unwrap_or_else(|| panic!("{what} loaded"));
        assert!(e.0.contains("not a valid brdfkit model file"), "{what}: {e}");
    }
    let mut flipped = bytes.clone();
    let key = "components\\\":11";
    let meta_at =
        std::str::from_utf8(&bytes[8..8 + n]).unwrap().find(key).expect("the component count in the metadata") + 8;
    flipped[meta_at + key.len() - 2] = b'9';
    std::fs::write(&bad, &flipped).unwrap();
    assert!(Model::load(&bad).is_err(), "a wrong component count in the metadata loaded");
    // A non-finite value in the basis: found by the first pass that reads its row.
    let at = 8 + n + header["basis"]["data_offsets"][0].as_u64().unwrap() as usize;
    let row = m.columns() / 2;
    let src = Source::open(&first12().jsonl, &[]).unwrap();
    let x = m.map(&src.row(3).unwrap());
    for (what, value) in [("NaN", f32::NAN), ("infinity", f32::INFINITY)] {
        let mut poisoned = bytes.clone();
        poisoned[at + 4 * row * m.k..][..4].copy_from_slice(&value.to_le_bytes());
        std::fs::write(&bad, &poisoned).unwrap();
        let l = Model::load(&bad).unwrap();
        let expect = |r: Result<(), brdfkit_datadriven::Error>, call: &str| {
            let e = r.err().unwrap_or_else(|| panic!("{what}: {call} passed"));
            assert!(e.0.contains("non-finite values in the basis") && e.0.contains("bad.safetensors"), "{what}: {e}");
        };
        expect(l.check_basis(), "check_basis");
        expect(l.project_mapped(&x, l.k).map(|_| ()), "project_mapped");
        // A zero coefficient still meets the value (0 times NaN or infinity is NaN).
        expect(l.reconstruct_mapped(&vec![0.0; l.k]).map(|_| ()), "reconstruct_mapped");
        expect(l.decode(l.coords_of(0)).map(|_| ()), "decode");
        // The same calls on the intact model pass: the test measures the poisoned value.
        assert!(m.project_mapped(&x, m.k).is_ok() && m.decode(m.coords_of(0)).is_ok() && m.check_basis().is_ok());
    }
}

#[test]
fn a_member_reconstructs_from_a_few_samples_at_the_chosen_directions() {
    let db = first12();
    let m = &db.model;
    let src = Source::open(&db.jsonl, &[]).unwrap();
    let i = 7;
    let rho = src.row(i).unwrap();
    let index: std::collections::HashMap<u32, usize> = m.bins.iter().enumerate().map(|(j, &b)| (b, j)).collect();
    let lambda = 1e-4;
    let bins = sparse::choose_bins(m, 20, m.k, lambda, 3000, 1);
    let random = sparse::random_bins(m, 20, 2);
    let chosen_cond = sparse::design_condition(m, &bins, m.k, lambda);
    let random_cond = sparse::design_condition(m, &random, m.k, lambda);
    assert!(chosen_cond < random_cond, "chosen {chosen_cond:e} against random {random_cond:e}");
    let fit_at = |bins: &[u32]| {
        let samples: Vec<sparse::Sample> = bins
            .iter()
            .map(|&b| {
                let (wi, wo) = sparse::bin_directions(b);
                let j = index[&b];
                sparse::Sample {
                    wi,
                    wo,
                    value: brdfkit::Rgb::new(rho[3 * j] as f64, rho[3 * j + 1] as f64, rho[3 * j + 2] as f64),
                }
            })
            .collect();
        let fit = sparse::fit_samples(m, &samples, m.k, lambda).unwrap();
        assert_eq!(fit.used, bins.len());
        let x = m.map(&rho);
        let xr = m.reconstruct_mapped(&fit.coords).unwrap();
        (x.iter().zip(&xr).map(|(a, b)| ((a - b) as f64).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
    };
    let e_chosen = fit_at(&bins);
    let x = m.map(&rho);
    let spread = (x.iter().zip(&m.mean).map(|(a, b)| ((a - b) as f64).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
    assert!(
        e_chosen < 0.05 * spread,
        "20 chosen samples: mapped RMS {e_chosen} against the material's spread {spread}"
    );
}

#[test]
fn charting_embeds_the_database_and_decodes_valid_tables() {
    let m = &first12().model;
    let y = m.coordinate_matrix(m.k);
    let e = Embedding::learn(&y, &EmbedOptions::new(3)).unwrap();
    assert_eq!(e.points.nrows(), 12);
    let quad = AlbedoQuadrature::of(m);
    let mut worst = 0.0f64;
    for i in 0..12 {
        let yi: Vec<f64> = (0..m.k).map(|c| y[(i, c)]).collect();
        let z = e.encode(&yi);
        assert!(z.iter().all(|v| v.is_finite()));
        let back = e.decode(&z);
        let err = yi.iter().zip(&back).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        let norm = yi.iter().map(|a| a * a).sum::<f64>().sqrt();
        worst = worst.max(err / norm);
        let rho = m.unmap(&m.reconstruct_mapped(&back).unwrap());
        let v = validity(&quad, &rho);
        assert!(v.max_albedo.is_finite());
    }
    assert!(worst < 1.0, "a training material decodes further from itself than from the mean: {worst}");
    let rows = leave_one_out(&m.coordinate_matrix(m.rank()), m.k, &[2, 3], m.columns(), &Progress::none());
    for r in rows {
        assert!(r.pca_rms.is_finite() && r.pca_rms > 0.0, "{r:?}");
        assert!(r.embed_rms.is_finite() && r.embed_rms > 0.0, "{r:?}");
        assert_eq!(r.failures, 0);
    }
    // The database's own tables are valid BRDFs by the same check.
    let src = Source::open(&first12().jsonl, &[]).unwrap();
    let rho = src.row(3).unwrap();
    let v = validity(&quad, &rho);
    assert!(v.valid, "{v:?}");
}

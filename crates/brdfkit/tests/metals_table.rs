//! The committed RGB metal table (`fresnel::metals_rgb`) is what the measured spectra give.
//!
//! Every entry is re-derived from `../shared/data/spectra/metals` (relative to the workspace
//! root) with the same function the generator (`examples/derive_metals.rs`) uses. A missing data
//! folder is a failure, not a skip.

use std::path::{Path, PathBuf};

use brdfkit::Rgb;
use brdfkit::fresnel::metals_rgb::METALS;
use brdfkit::spectrum::sampled::{SampledSpectrum, metal_rgb_from_files};

const TOLERANCE: f64 = 1e-9;

fn data_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/spectra/metals");
    assert!(
        dir.is_dir(),
        "metal spectra folder not found: looked in {} (../shared/data/spectra/metals from the \
         workspace root); the metals table cannot be checked without it",
        dir.display()
    );
    dir
}

fn spd_paths(dir: &Path, stem: &str) -> (PathBuf, PathBuf) {
    (dir.join(format!("{stem}.eta.spd")), dir.join(format!("{stem}.k.spd")))
}

#[test]
fn committed_table_matches_the_spectra() {
    let dir = data_dir();
    assert!(!METALS.is_empty(), "the metals table is empty");
    let mut failures = Vec::new();
    for m in METALS {
        let (eta_path, k_path) = spd_paths(&dir, m.source_file);
        let (eta, k) = match metal_rgb_from_files(&eta_path, &k_path) {
            Ok(v) => v,
            Err(e) => {
                failures.push(format!("{} ({}): {e}", m.symbol, m.name));
                continue;
            }
        };
        for (what, got, want) in [("eta", eta, m.eta), ("k", k, m.k)] {
            if (0..3).any(|c| (got[c] - want[c]).abs() > TOLERANCE) {
                failures.push(format!(
                    "{} ({}): {what} from {} is {:?}, the table has {:?}",
                    m.symbol, m.name, m.source_file, got.0, want
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "metals table out of date (regenerate with the command in metals_rgb.rs):\n{}",
        failures.join("\n")
    );
}

#[test]
fn table_entries_are_unique_and_complete() {
    for required in ["Au", "Ag", "Cu", "Al", "Cr", "Ni", "W"] {
        assert!(METALS.iter().any(|m| m.symbol == required), "{required} missing from the table");
    }
    for (i, a) in METALS.iter().enumerate() {
        for b in &METALS[i + 1..] {
            assert_ne!(a.symbol, b.symbol, "duplicate symbol");
            assert!(!a.name.eq_ignore_ascii_case(b.name), "duplicate name {}", a.name);
        }
        assert!(a.eta.iter().chain(&a.k).all(|v| v.is_finite() && *v > 0.0), "{}: {:?} {:?}", a.symbol, a.eta, a.k);
    }
    let ni = METALS.iter().find(|m| m.symbol == "Ni").unwrap();
    assert_eq!(ni.source_file, "Ni_palik");
}

/// Normal-incidence reflectance of a conductor, ((eta - 1)^2 + k^2) / ((eta + 1)^2 + k^2).
fn f0(eta: f64, k: f64) -> f64 {
    ((eta - 1.0) * (eta - 1.0) + k * k) / ((eta + 1.0) * (eta + 1.0) + k * k)
}

/// The RGB constants are a projection, not an exact reduction, but the normal-incidence
/// reflectance they give should stay close to that of the spectra themselves (reflectance
/// computed per wavelength, then converted with the same D65 convention).
#[test]
fn rgb_constants_reproduce_spectral_normal_reflectance() {
    let dir = data_dir();
    for m in METALS {
        let (eta_path, k_path) = spd_paths(&dir, m.source_file);
        let eta = SampledSpectrum::from_spd_file(&eta_path).unwrap();
        let k = SampledSpectrum::from_spd_file(&k_path).unwrap();
        // Per-wavelength F0 on the union of both files' wavelengths, at 1 nm where they are sparse.
        let mut w: Vec<f64> = eta.wavelengths().iter().chain(k.wavelengths()).copied().collect();
        w.extend((360..=830).map(f64::from));
        w.sort_by(f64::total_cmp);
        w.dedup();
        let r: Vec<f64> = w.iter().map(|&l| f0(eta.eval(l), k.eval(l))).collect();
        let spectral = SampledSpectrum::new(w, r).unwrap().to_rgb();
        let from_rgb = Rgb::new(f0(m.eta[0], m.k[0]), f0(m.eta[1], m.k[1]), f0(m.eta[2], m.k[2]));
        for c in 0..3 {
            assert!(
                (spectral[c] - from_rgb[c]).abs() < 0.06,
                "{}: F0 from RGB constants {from_rgb}, from the spectra {spectral}",
                m.symbol
            );
        }
    }
}

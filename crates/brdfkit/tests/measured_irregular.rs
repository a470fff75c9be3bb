//! Irregular isotropic samples: the Cornell measurements in ../shared/data/brdfs/cornell load and
//! behave (albedo below 1, reciprocity, finite and piecewise-continuous lookups, the validation
//! suite), the CSV format reads the same data, and bad input gives one clear error.

use brdfkit::bsdf::Bsdf;
use brdfkit::bxdf::{Bxdf, TransportMode};
use brdfkit::geometry::spherical_direction;
use brdfkit::measured::irregular::{IrregularBxdf, IrregularSamples, Sample, remap};
use brdfkit::measured::{Measured, MeasuredError};
use brdfkit::sampling::{Sampler, sample_uniform_hemisphere};
use brdfkit::validation::{CheckOptions, Status, albedo_estimate, check_bsdf};
use brdfkit::{Rgb, Vec3};
use std::path::PathBuf;
use std::sync::Arc;

const FILES: [&str; 3] = ["acryl_blue.brdf", "garnet_red.brdf", "krylon_blue.brdf"];

fn cornell(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/brdfs/cornell").join(name);
    assert!(
        p.is_file(),
        "measured data missing: {} (the tests need ../shared/data next to the repository)",
        p.display()
    );
    p
}

fn load(name: &str) -> Arc<IrregularSamples> {
    Arc::new(IrregularSamples::read_cornell(&cornell(name)).unwrap_or_else(|e| panic!("{e}")))
}

fn bsdf(data: &Arc<IrregularSamples>) -> Bsdf {
    Bsdf::single(Bxdf::Measured(Measured::Irregular(IrregularBxdf::new(data.clone()))))
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("brdfkit-measured-irr-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn cornell_files_load_with_plausible_values() {
    for name in FILES {
        let d = load(name);
        assert!(d.len() > 1400, "{name}: {} samples", d.len());
        let max = d.values().iter().map(|v| v.max_component()).fold(0.0, f64::max);
        assert!(max > 0.05 && max < 1000.0, "{name}: max value {max}");
        // Blue materials are blue, the red one red, on average.
        let mean: Rgb = d.values().iter().copied().sum::<Rgb>() / d.len() as f64;
        if name.contains("blue") {
            assert!(mean[2] > mean[0], "{name}: {mean}");
        } else {
            assert!(mean[0] > mean[2], "{name}: {mean}");
        }
    }
}

#[test]
fn cornell_albedo_is_below_one() {
    for name in FILES {
        let b = bsdf(&load(name));
        for theta in [0.0f64, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0] {
            let wo = spherical_direction(theta.to_radians(), 0.3);
            let (m, e) = albedo_estimate(&b, wo, TransportMode::Radiance, 40_000, 7);
            for c in 0..3 {
                assert!(m[c] > 0.0 && m[c] + 4.0 * e[c] < 1.0, "{name} theta_o {theta}: albedo {m} +- {e}");
            }
        }
    }
}

#[test]
fn cornell_lookups_are_reciprocal_within_the_data() {
    for name in FILES {
        let d = load(name);
        // The data's own reciprocity: records whose reciprocal configurations map to nearly the
        // same remapped point, and how much their measured values differ.
        let pts = d.points();
        let mut data_diffs = Vec::new();
        for i in 0..pts.len() {
            for j in i + 1..pts.len() {
                let d2: f64 = (0..3).map(|k| (pts[i][k] - pts[j][k]).powi(2)).sum();
                if d2 < 1e-4 {
                    let (a, b) = (d.values()[i].average(), d.values()[j].average());
                    data_diffs.push((a - b).abs() / a.abs().max(b.abs()).max(1e-9));
                }
            }
        }
        data_diffs.sort_by(f64::total_cmp);
        let data_median = data_diffs.get(data_diffs.len() / 2).copied().unwrap_or(0.0);
        // Lookups: f(wo, wi) and f(wi, wo) query the same point, so they agree exactly, which is
        // within any disagreement of the data.
        let b = bsdf(&d);
        let mut s = Sampler::new(1, 1);
        let mut worst: f64 = 0.0;
        for _ in 0..20_000 {
            let wo = sample_uniform_hemisphere(s.next_2d());
            let wi = sample_uniform_hemisphere(s.next_2d());
            let (x, y) = (b.f(wo, wi, TransportMode::Radiance), b.f(wi, wo, TransportMode::Radiance));
            for c in 0..3 {
                worst = worst.max((x[c] - y[c]).abs() / x[c].abs().max(y[c].abs()).max(1e-12));
            }
        }
        eprintln!(
            "{name}: {} near-coincident record pairs, median relative difference {data_median:.3}; lookup reciprocity error {worst:e}",
            data_diffs.len()
        );
        assert!(worst <= data_median, "{name}: {worst} vs data {data_median}");
        assert_eq!(worst, 0.0);
    }
}

#[test]
fn cornell_lookups_are_finite_and_piecewise_continuous() {
    for name in FILES {
        let d = load(name);
        let b = bsdf(&d);
        let max = d.values().iter().map(|v| v.max_component()).fold(0.0, f64::max);
        // Finite, non-negative and bounded by the data over a grid of the hemisphere pairs.
        let n = 24;
        for a in 0..n {
            for c in 0..n {
                for pd in [0.0, 1.0, 2.0, std::f64::consts::PI] {
                    let wo = spherical_direction((a as f64 + 0.5) / n as f64 * std::f64::consts::FRAC_PI_2, 0.0);
                    let wi = spherical_direction((c as f64 + 0.5) / n as f64 * std::f64::consts::FRAC_PI_2, pd);
                    let v = b.f(wo, wi, TransportMode::Radiance);
                    assert!(
                        v.is_finite() && v.min_component() >= 0.0 && v.max_component() <= max + 1e-9,
                        "{name}: {v}"
                    );
                }
            }
        }
        // A small step changes the value little, except across the few boundaries where a sample
        // enters or leaves the search radius.
        let mut s = Sampler::new(5, 5);
        let (mut steps, mut jumps) = (0, 0);
        for _ in 0..4000 {
            let wo = sample_uniform_hemisphere(s.next_2d());
            let mut wi = sample_uniform_hemisphere(s.next_2d());
            let step = Vec3::new(s.next_1d() - 0.5, s.next_1d() - 0.5, 0.0) * 2e-5;
            let mut prev = b.f(wo, wi, TransportMode::Radiance);
            for _ in 0..10 {
                wi = (wi + step).normalize();
                if wi.z <= 0.0 {
                    break;
                }
                let v = b.f(wo, wi, TransportMode::Radiance);
                steps += 1;
                if (v - prev).max_component().abs() > 0.05 * prev.max_component().max(v.max_component()) + 1e-6 {
                    jumps += 1;
                }
                prev = v;
            }
        }
        assert!(steps > 30_000);
        assert!((jumps as f64) < 0.01 * steps as f64, "{name}: {jumps} jumps in {steps} steps");
    }
}

#[test]
fn cornell_materials_pass_the_validation_suite() {
    let mut opts = CheckOptions { chi2_samples: 300_000, energy_samples: 20_000, pairs: 500, ..Default::default() };
    opts.sidak_tests = 9;
    for name in FILES {
        let report = check_bsdf(&bsdf(&load(name)), &opts);
        for r in &report.results {
            assert_ne!(r.status, Status::Fail, "{name}: {}: {}", r.name, r.detail);
        }
    }
}

/// Importance sampling through the tabulated proxy: the chi-square test of the sampled directions
/// against the pdf passes at several outgoing angles for every file (with the same significance
/// correction as the suite), and the sampling reduces the variance of the albedo estimator
/// against cosine sampling on the glossy acrylic.
#[test]
fn cornell_importance_sampling_matches_its_pdf_and_beats_cosine_sampling() {
    use brdfkit::validation::{chi2_test, sidak};
    let mut opts = CheckOptions { chi2_samples: 1_000_000, ..Default::default() };
    opts.chi2_theta_o = vec![5.0, 30.0, 60.0, 80.0];
    let alpha = sidak(opts.significance, 3 * opts.chi2_theta_o.len());
    for name in FILES {
        let b = bsdf(&load(name));
        for (k, &t) in opts.chi2_theta_o.iter().enumerate() {
            let wo = spherical_direction(t.to_radians(), 0.7);
            let o = chi2_test(&b, wo, &opts, 11 + k as u64);
            eprintln!("{name}: theta_o {t}: chi-square p-value {:.3e} (alpha {alpha:.2e}): {o:?}", o.p_value);
            assert!(o.p_value > alpha, "{name} theta_o {t}: p-value {} ({o:?})", o.p_value);
        }
    }
    let b = bsdf(&load("acryl_blue.brdf"));
    let n = 200_000;
    let mut ratios = Vec::new();
    for t in [10.0f64, 40.0, 70.0] {
        let wo = spherical_direction(t.to_radians(), 0.3);
        let mut s = Sampler::new(5, 9);
        let (mut a, mut a2, mut c, mut c2) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let w = b
                .sample_f(wo, s.next_1d(), s.next_2d(), TransportMode::Radiance)
                .map(|x| x.weight().average())
                .unwrap_or(0.0);
            a += w;
            a2 += w * w;
            let wi = brdfkit::sampling::sample_cosine_hemisphere(s.next_2d());
            let v = b.f(wo, wi, TransportMode::Radiance).average() * std::f64::consts::PI;
            c += v;
            c2 += v * v;
        }
        let (ma, mc) = (a / n as f64, c / n as f64);
        let (va, vc) = (a2 / n as f64 - ma * ma, c2 / n as f64 - mc * mc);
        let se = ((va + vc) / n as f64).sqrt();
        eprintln!(
            "acryl_blue theta_o {t}: rho {ma:.4} (cosine {mc:.4}), variance proxy {va:.3e}, cosine {vc:.3e}, reduction {:.2}x",
            vc / va
        );
        assert!((ma - mc).abs() < 5.0 * se, "theta_o {t}: {ma} vs {mc}");
        ratios.push(vc / va);
    }
    assert!(ratios.iter().all(|&r| r > 1.0), "variance reductions {ratios:?}");
}

#[test]
fn angle_csv_reads_the_same_data() {
    let d = load("garnet_red.brdf");
    let dir = temp_dir("csv");
    // Rebuild records from the Cornell file's angles and the converted RGB values.
    let text = std::fs::read_to_string(cornell("garnet_red.brdf")).unwrap();
    let nums: Vec<f64> = text
        .lines()
        .flat_map(|l| {
            l.split('#').next().unwrap().split_whitespace().map(|t| t.parse::<f64>().unwrap()).collect::<Vec<_>>()
        })
        .collect();
    let w = nums[0] as usize;
    let mut csv = String::from("theta_i,phi_i,theta_o,phi_o,r,g,b\n# converted\n");
    for (k, rec) in nums[1 + w..].chunks(4 + w).enumerate() {
        let v = d.values()[k];
        csv.push_str(&format!("{},{},{},{},{},{},{}\n", rec[0], rec[1], rec[2], rec[3], v[0], v[1], v[2]));
    }
    std::fs::write(dir.join("garnet.csv"), csv).unwrap();
    let c = IrregularSamples::read_angle_csv(&dir.join("garnet.csv")).unwrap();
    assert_eq!(c.len(), d.len());
    let mut s = Sampler::new(2, 2);
    for _ in 0..2000 {
        let (wo, wi) = (sample_uniform_hemisphere(s.next_2d()), sample_uniform_hemisphere(s.next_2d()));
        let (x, y) = (c.lookup(wo, wi), d.lookup(wo, wi));
        assert!((x - y).max_component().abs() <= 1e-12 * x.max_component().max(1e-9), "{x} vs {y}");
    }
    // Through the material description.
    std::fs::write(dir.join("m.json"), r#"{"type":"measured","file":"garnet.csv"}"#).unwrap();
    let m = brdfkit::material::load_material(dir.join("m.json").to_str().unwrap()).unwrap().build().unwrap();
    let (wo, wi) = (Vec3::new(0.0, 0.6, 0.8), Vec3::new(0.3, -0.5, 0.8).normalize());
    let (x, y) = (m.f(wo, wi, TransportMode::Radiance), d.lookup(wo, wi));
    assert!((x - y).max_component().abs() <= 1e-12 * x.max_component().max(1e-9), "{x} vs {y}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn negative_channels_are_averaged_before_clamping() {
    let wo = spherical_direction(0.5, 0.0);
    let wi = spherical_direction(0.4, 2.0);
    let mk = |r: f64| Sample { wo, wi, value: Rgb::new(r, 0.2, 0.2) };
    // Three samples at the query point itself: equal weights.
    let d = IrregularSamples::new(&[mk(-0.3), mk(0.5), mk(0.1)], "test").unwrap();
    let v = d.lookup(wo, wi);
    assert!((v[0] - 0.1).abs() < 1e-12, "{v}: the mean of -0.3, 0.5, 0.1 is 0.1 (0.2 if clamped first)");
    let d = IrregularSamples::new(&[mk(-0.3), mk(-0.5), mk(0.1)], "test").unwrap();
    assert_eq!(d.lookup(wo, wi)[0], 0.0, "a negative mean is clamped");
    // Far from every sample (beyond the largest radius), the nearest sample's value.
    let one =
        IrregularSamples::new(&[Sample { wo: Vec3::Z, wi: Vec3::Z, value: Rgb::new(0.3, 0.4, 0.5) }], "t").unwrap();
    let far = one.lookup_point([1.0, 1.0, 0.0]);
    assert_eq!(far, Rgb::new(0.3, 0.4, 0.5));
    assert_eq!(remap(wo, wi), remap(wi, wo));
}

fn parse_err(text: &str) -> MeasuredError {
    IrregularSamples::parse_cornell(text, "bad.brdf").unwrap_err()
}

#[test]
fn bad_irregular_input_gives_one_clear_error() {
    let e = parse_err("# only a comment\n");
    assert!(e.problem.contains("no data"), "{e}");
    let e = parse_err("2\n500 600\n0.1 0 0.2 3.1 0.5 0.6\n0.1 0 0.2\n");
    assert!(e.problem.contains("do not divide") && e.problem.contains("3 left over"), "{e}");
    let e = parse_err("2\n500 600\n0.1 0 0.2 3.1 nan 0.6\n");
    assert!(e.problem.contains("line 3") && e.problem.contains("NaN"), "{e}");
    let e = parse_err("2\n500 600\n0.1 0 0.2 3.1 inf 0.6\n");
    assert!(e.problem.contains("not finite"), "{e}");
    // The validity rule: magnitude at most MAX_VALUE (what a MERL table stores in f32).
    for big in ["1e300", "1e39", "-1e36"] {
        let e = parse_err(&format!("2\n500 600\n0.1 0 0.2 3.1 {big} 0.6\n"));
        assert!(e.problem.contains("line 3: spectral value") && e.problem.contains("beyond the range"), "{e}");
    }
    let e = parse_err("2\n500 600\nnan 0 0.2 3.1 0.5 0.6\n");
    assert!(e.problem.contains("angle NaN is not finite"), "{e}");
    let e = parse_err("2.5\n500 600\n");
    assert!(e.problem.contains("whole number"), "{e}");
    let e = parse_err("1000000000\n500\n");
    assert!(e.problem.contains("whole number"), "{e}");
    let e = parse_err("2\n600 500\n0.1 0 0.2 3.1 0.5 0.6\n");
    assert!(e.problem.contains("wavelength"), "{e}");
    let e = parse_err("2\n500 600\n0.1 0 0.2 3.1 0.5 x6\n");
    assert!(e.problem.contains("'x6' is not a number") && e.problem.contains("line 3"), "{e}");
    let e = parse_err("2\n500 600\n2.1 0 0.2 3.1 0.5 0.6\n");
    assert!(e.problem.contains("theta_i"), "{e}");
    let e = parse_err("2\n500\n");
    assert!(e.problem.contains("1 of the 2 wavelengths"), "{e}");
    assert_eq!(e.file, "bad.brdf");
    let c = |t: &str| IrregularSamples::parse_angle_csv(t, "bad.csv").unwrap_err();
    assert!(c("0.1,0,0.2,3.1,0.5,0.6\n").problem.contains("6 fields"));
    assert!(c("0.1,0,0.2,3.1,0.5,0.6,NaN\n").problem.contains("blue: NaN"));
    assert!(c("0.1,0,0.2,3.1,1e300,0.6,0.1\n").problem.contains("line 1: red: 1e300 is beyond the range"));
    assert!(c("theta_i,phi_i,theta_o,phi_o,r,g,b\n").problem.contains("no data"));
    assert!(c("").problem.contains("no data"));
    assert!(c("a,b,c\n").problem.contains("no data"));
    assert!(c("0.1,0,0.2,3.1,0.5,0.6,0.7\nfoo,0,0,0,0,0,0\n").problem.contains("line 2"));
    let e = IrregularSamples::read_cornell(std::path::Path::new("/nonexistent/x.brdf")).unwrap_err();
    assert!(e.to_string().starts_with("'/nonexistent/x.brdf': cannot read"), "{e}");
    let e = IrregularSamples::read_cornell(&std::env::temp_dir()).unwrap_err();
    assert!(e.problem.contains("folder"), "{e}");
}

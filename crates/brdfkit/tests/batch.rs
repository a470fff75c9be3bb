//! The batch path agrees with the scalar models at every instruction-set level, including
//! lengths that are not multiples of the vector width, grazing and below-horizon directions.

use brdfkit::batch::{SimdLevel, f_batch_at_level};
use brdfkit::material::MaterialDesc;
use brdfkit::sampling::{Sampler, sample_uniform_sphere};
use brdfkit::{TransportMode, Vec3};

fn pairs(n: usize) -> Vec<(Vec3, Vec3)> {
    let mut s = Sampler::new(5, 0);
    let mut v: Vec<(Vec3, Vec3)> =
        (0..n).map(|_| (sample_uniform_sphere(s.next_2d()), sample_uniform_sphere(s.next_2d()))).collect();
    // Mostly upper-hemisphere pairs, plus special ones.
    for (a, b) in v.iter_mut().take(n * 3 / 4) {
        a.z = a.z.abs();
        b.z = b.z.abs();
    }
    v.push((Vec3::Z, Vec3::Z));
    v.push((Vec3::new(1.0, 0.0, 1e-4).normalize(), Vec3::new(-1.0, 0.0, 1e-4).normalize()));
    v.push((Vec3::new(0.0, 1.0, 1e-3).normalize(), Vec3::new(0.0, 1.0, 1e-3).normalize()));
    v.push((Vec3::X, Vec3::Z));
    v
}

#[test]
fn batch_matches_scalar_at_every_level() {
    let materials = [
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#,
        r#"{"type":"microfacet","reflectance":[0.9,0.8,0.7],"distribution":{"type":"ggx","alpha_x":0.05,"alpha_y":0.6},"fresnel":{"type":"conductor","eta":[2.5,1.0,0.2],"k":[3.4,0.5,4.0]},"masking":"smith-correlated"}"#,
        // Aluminium, the hardest metal preset for the AVX-512 kernel's Fresnel spline, and an
        // index whose Brewster-like dip the spline refuses (the exact Fresnel form instead).
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.5},"fresnel":{"type":"conductor","material":"Al"}}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","eta":[10.0,1.0,0.2],"k":[0.5,0.5,4.0]}}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.02},"fresnel":{"type":"schlick","r0":[0.04,0.5,0.9]}}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":1.5},"fresnel":{"type":"dielectric","eta":1.5}}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.4},"fresnel":{"type":"none"}}"#,
        r#"{"type":"lambertian","reflectance":0.5}"#,
        r#"{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.3}}"#,
    ];
    let p = pairs(1021);
    let n = p.len();
    let col = |f: fn(&(Vec3, Vec3)) -> f64| -> Vec<f32> { p.iter().map(|x| f(x) as f32).collect() };
    let (ox, oy, oz) = (col(|x| x.0.x), col(|x| x.0.y), col(|x| x.0.z));
    let (ix, iy, iz) = (col(|x| x.1.x), col(|x| x.1.y), col(|x| x.1.z));
    for m in materials {
        let b = MaterialDesc::from_json_str(m).unwrap().build().unwrap();
        for level in [SimdLevel::Scalar, SimdLevel::Baseline, SimdLevel::Avx2, SimdLevel::Avx512] {
            if !level.available() {
                eprintln!("{level:?} not available on this CPU");
                continue;
            }
            // Unaligned, odd-length outputs exercise the heads and tails of the vector loops.
            let (mut r, mut g, mut bb) = (vec![0f32; n + 1], vec![0f32; n + 1], vec![0f32; n + 1]);
            f_batch_at_level(
                &b,
                level,
                [&ox, &oy, &oz],
                [&ix, &iy, &iz],
                TransportMode::Radiance,
                [&mut r[1..], &mut g[1..], &mut bb[1..]],
            );
            for (k, (wo, wi)) in p.iter().enumerate() {
                // The f32 inputs, evaluated in f64.
                let wo32 = Vec3::new(ox[k] as f64, oy[k] as f64, oz[k] as f64);
                let wi32 = Vec3::new(ix[k] as f64, iy[k] as f64, iz[k] as f64);
                let expect = b.f(wo32, wi32, TransportMode::Radiance);
                let got = [r[k + 1], g[k + 1], bb[k + 1]];
                for c in 0..3 {
                    let e = expect[c];
                    let tol = 2e-5 * e.abs() + 1e-6;
                    assert!(got[c].is_finite(), "{m} {level:?}: non-finite at {wo} {wi}");
                    assert!(
                        (got[c] as f64 - e).abs() <= tol,
                        "{m} {level:?} at wo {wo} wi {wi} channel {c}: {} vs {e}",
                        got[c]
                    );
                }
            }
        }
    }
}

#[test]
fn conductor_kernel_takes_the_spline_only_where_it_fits() {
    if !SimdLevel::Avx512.available() {
        eprintln!("AVX-512 not available on this CPU: the spline is not used");
        return;
    }
    let build = |m: &str| MaterialDesc::from_json_str(m).unwrap().build().unwrap();
    let gold = build(
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","material":"Au"}}"#,
    );
    let dip = build(
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","eta":[10,1,1],"k":[0.5,3,3]}}"#,
    );
    assert!(brdfkit::batch::path_name(&gold).contains("spline"));
    assert!(!brdfkit::batch::path_name(&dip).contains("spline"));
}

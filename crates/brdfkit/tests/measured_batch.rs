//! Measured materials through the batch path, at every SIMD level this CPU has, against the f64
//! scalar path on the same (f32) inputs: a MERL table (nearest bin and interpolated) tabulated from
//! the published fit of a MERL material (../shared/data/merl-fits), and a Cornell material
//! (../shared/data/brdfs/cornell). f, pdf and sample_f.
//!
//! Over f32 lanes the bin of a pair within rounding of a bin boundary (of the table, or of the
//! sampling distribution's cells) may be the neighbouring one: such pairs must be rare (at most
//! 1%), and for the table's nearest-bin lookup the value read must be that of a neighbouring bin.

use brdfkit::Bsdf;
use brdfkit::batch::{SampleOut, f_batch_at, pdf_batch_at, sample_batch_at};
use brdfkit::bxdf::Bxdf;
use brdfkit::lanes::Level;
use brdfkit::material::MaterialDesc;
use brdfkit::measured::merl::{Bin, MerlTable, PHI_D_RES, THETA_D_RES, THETA_H_RES, TableBxdf, bin_of};
use brdfkit::measured::tabulate::tabulate_fn;
use brdfkit::measured::{IrregularBxdf, IrregularSamples, Measured};
use brdfkit::sampling::{Sampler, sample_uniform_sphere};
use brdfkit::{TransportMode, Vec2, Vec3};
use std::path::PathBuf;
use std::sync::Arc;

fn shared(rel: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data").join(rel);
    assert!(
        p.exists(),
        "measured data missing: {} (these tests need ../shared/data next to the repository; nothing was tested)",
        p.display()
    );
    p
}

/// The MERL table of the fit of MERL's alum-bronze (glossy, Beckmann alpha 0.068).
fn merl_table() -> Arc<MerlTable> {
    let text = std::fs::read_to_string(shared("merl-fits/materials.jsonl")).unwrap();
    let line = text.lines().find(|l| l.contains("\"alum-bronze\"")).expect("alum-bronze in materials.jsonl");
    let v: serde_json::Value = serde_json::from_str(line).unwrap();
    let analytic = MaterialDesc::from_value(v["material"].clone()).unwrap().build().unwrap();
    let (table, _) = tabulate_fn(&|wo, wi| analytic.f(wo, wi, TransportMode::Radiance));
    Arc::new(table)
}

fn cornell() -> Bsdf {
    let data = IrregularSamples::read_cornell(&shared("brdfs/cornell/acryl_blue.brdf")).unwrap();
    Bsdf::single(Bxdf::Measured(Measured::Irregular(IrregularBxdf::new(Arc::new(data)))))
}

fn table_bsdf(t: &Arc<MerlTable>, interpolate: bool) -> Bsdf {
    Bsdf::single(Bxdf::Measured(Measured::Table(TableBxdf::new(t.clone(), interpolate))))
}

fn simd_levels() -> Vec<Level> {
    let levels: Vec<Level> = Level::available_levels().into_iter().filter(|l| *l != Level::Scalar).collect();
    let missing: Vec<&str> = Level::ALL.iter().filter(|l| !l.available()).map(|l| l.name()).collect();
    eprintln!("measured batch: SIMD levels tested {levels:?}; not on this CPU (not tested): {missing:?}");
    assert!(!levels.is_empty(), "no SIMD level on this CPU: nothing vectorised was tested");
    levels
}

/// Pairs: mostly above the surface, with a specular-ish cluster and edge cases.
fn pairs(n: usize) -> Vec<(Vec3, Vec3)> {
    let mut s = Sampler::new(17, 3);
    let mut v: Vec<(Vec3, Vec3)> = (0..n)
        .map(|k| {
            let mut a = sample_uniform_sphere(s.next_2d());
            let mut b = sample_uniform_sphere(s.next_2d());
            if k % 8 != 0 {
                a.z = a.z.abs();
                b.z = b.z.abs();
            }
            if k % 3 == 0 {
                // Near the mirror direction.
                b = (Vec3::new(-a.x, -a.y, a.z) + 0.05 * b).normalize();
            }
            (a, b)
        })
        .collect();
    v.push((Vec3::Z, Vec3::Z));
    v.push((Vec3::X, Vec3::Z));
    v.push((Vec3::Z, -Vec3::Z));
    v.push((Vec3::new(1.0, 0.0, 1e-4).normalize(), Vec3::new(-1.0, 0.0, 1e-4).normalize()));
    v
}

struct Soa {
    o: [Vec<f32>; 3],
    i: [Vec<f32>; 3],
    wo: Vec<Vec3>,
    wi: Vec<Vec3>,
}

fn soa(p: &[(Vec3, Vec3)]) -> Soa {
    let col = |f: &dyn Fn(&(Vec3, Vec3)) -> f64| -> Vec<f32> { p.iter().map(|x| f(x) as f32).collect() };
    let o = [col(&|x| x.0.x), col(&|x| x.0.y), col(&|x| x.0.z)];
    let i = [col(&|x| x.1.x), col(&|x| x.1.y), col(&|x| x.1.z)];
    let n = p.len();
    let wo = (0..n).map(|k| Vec3::new(o[0][k] as f64, o[1][k] as f64, o[2][k] as f64)).collect();
    let wi = (0..n).map(|k| Vec3::new(i[0][k] as f64, i[1][k] as f64, i[2][k] as f64)).collect();
    Soa { o, i, wo, wi }
}

fn close(got: f64, want: f64, rel: f64, floor: f64) -> bool {
    got.is_finite() && (got - want).abs() <= rel * want.abs() + floor
}

/// The values of the bins within one step of `b` in each index (phi_d periodic), missing as 0.
fn neighbour_values(t: &MerlTable, b: Bin) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for dh in -1i64..=1 {
        for dd in -1i64..=1 {
            for dp in -1i64..=1 {
                let h = b.theta_h as i64 + dh;
                let d = b.theta_d as i64 + dd;
                if !(0..THETA_H_RES as i64).contains(&h) || !(0..THETA_D_RES as i64).contains(&d) {
                    continue;
                }
                let p = (b.phi_d as i64 + dp).rem_euclid(PHI_D_RES as i64);
                let bin = Bin { theta_h: h as usize, theta_d: d as usize, phi_d: p as usize };
                out.push(t.value(bin).map(|v| v.0).unwrap_or([0.0; 3]));
            }
        }
    }
    out
}

/// Evaluate f and pdf in batches at `level`.
fn batch_f_pdf(b: &Bsdf, level: Level, s: &Soa) -> ([Vec<f32>; 3], Vec<f32>) {
    let n = s.wo.len();
    let (mut r, mut g, mut bb) = (vec![0f32; n + 1], vec![0f32; n + 1], vec![0f32; n + 1]);
    let ([ox, oy, oz], [ix, iy, iz]) = (&s.o, &s.i);
    f_batch_at(b, level, [ox, oy, oz], [ix, iy, iz], TransportMode::Radiance, [&mut r[1..], &mut g[1..], &mut bb[1..]]);
    let mut pdf = vec![0f32; n + 1];
    pdf_batch_at(b, level, [ox, oy, oz], [ix, iy, iz], &mut pdf[1..]);
    ([r[1..].to_vec(), g[1..].to_vec(), bb[1..].to_vec()], pdf[1..].to_vec())
}

/// Check pdf at a level against f64; pairs in a different cell are counted (at most 1%).
fn check_pdf(name: &str, level: Level, b: &Bsdf, s: &Soa, pdf: &[f32]) {
    let n = s.wo.len();
    let mut differ = 0;
    for k in 0..n {
        let want = b.pdf(s.wo[k], s.wi[k]);
        let got = pdf[k] as f64;
        assert!(got.is_finite() && got >= 0.0, "{name} {level}: pdf {got}");
        if !close(got, want, 1e-4, 1e-6) {
            differ += 1;
        }
    }
    eprintln!("{name} {level}: pdf differs from f64 (cell boundary) at {differ} of {n} pairs");
    assert!(differ * 100 <= n, "{name} {level}: pdf differs from f64 at {differ} of {n} pairs");
}

#[test]
fn merl_table_f_and_pdf_match_f64_at_every_level() {
    let table = merl_table();
    let s = soa(&pairs(20_011));
    let n = s.wo.len();
    for interpolate in [false, true] {
        let b = table_bsdf(&table, interpolate);
        let name = if interpolate { "merl interpolated" } else { "merl" };
        let want: Vec<[f64; 3]> = (0..n).map(|k| b.f(s.wo[k], s.wi[k], TransportMode::Radiance).0).collect();
        let scale = want.iter().flatten().fold(0.0f64, |m, v| m.max(*v));
        assert!(scale > 0.0);
        for level in simd_levels() {
            let (f, pdf) = batch_f_pdf(&b, level, &s);
            let mut boundary = 0;
            for k in 0..n {
                let got = [f[0][k] as f64, f[1][k] as f64, f[2][k] as f64];
                let same = (0..3).all(|c| close(got[c], want[k][c], 1e-4, 1e-6 * scale));
                if same {
                    continue;
                }
                boundary += 1;
                let (wo, wi) = (s.wo[k], s.wi[k]);
                if !interpolate {
                    // The value read must be a neighbouring bin's.
                    assert!(wo.z > 0.0 && wi.z > 0.0, "{name} {level}: below the surface f = {got:?}");
                    let near = neighbour_values(&table, bin_of(wi, wo));
                    assert!(
                        near.iter().any(|v| (0..3).all(|c| close(got[c], v[c], 1e-6, 1e-9))),
                        "{name} {level} at wo {wo} wi {wi}: {got:?} is no neighbouring bin's value (f64 {:?})",
                        want[k]
                    );
                } else {
                    assert!(
                        (0..3).all(|c| close(got[c], want[k][c], 2e-2, 1e-4 * scale)),
                        "{name} {level} at wo {wo} wi {wi}: {got:?} vs {:?}",
                        want[k]
                    );
                }
            }
            eprintln!("{name} {level}: f differs from f64 (bin boundary) at {boundary} of {n} pairs");
            assert!(boundary * 100 <= n, "{name} {level}: {boundary} of {n} pairs differ from f64");
            check_pdf(name, level, &b, &s, &pdf);
        }
    }
}

#[test]
fn cornell_f_and_pdf_match_f64_at_every_level() {
    let b = cornell();
    let s = soa(&pairs(4001));
    let n = s.wo.len();
    let want: Vec<[f64; 3]> = (0..n).map(|k| b.f(s.wo[k], s.wi[k], TransportMode::Radiance).0).collect();
    for level in simd_levels() {
        let (f, pdf) = batch_f_pdf(&b, level, &s);
        for k in 0..n {
            for c in 0..3 {
                // The lookup runs in f64 on each lane: equal to f32 rounding.
                assert!(
                    close(f[c][k] as f64, want[k][c], 1e-6, 1e-9),
                    "cornell {level} f at wo {} wi {} channel {c}: {} vs {}",
                    s.wo[k],
                    s.wi[k],
                    f[c][k],
                    want[k][c]
                );
            }
        }
        check_pdf("cornell", level, &b, &s, &pdf);
    }
}

fn check_sample(name: &str, b: &Bsdf) {
    let n = 20_003;
    let mut s = Sampler::new(23, 2);
    let wo: Vec<Vec3> = (0..n)
        .map(|k| {
            let w = sample_uniform_sphere(s.next_2d());
            if k % 7 == 0 { w } else { Vec3::new(w.x, w.y, w.z.abs()) }
        })
        .collect();
    let o: [Vec<f32>; 3] = [
        wo.iter().map(|w| w.x as f32).collect(),
        wo.iter().map(|w| w.y as f32).collect(),
        wo.iter().map(|w| w.z as f32).collect(),
    ];
    let rnd: [Vec<f32>; 3] = [0, 1, 2].map(|_| (0..n).map(|_| s.next_1d() as f32).collect());
    for level in simd_levels() {
        let mut out: Vec<Vec<f32>> = (0..7).map(|_| vec![0f32; n]).collect();
        let [wx, wy, wz, r, g, bb, pdf] = &mut out[..] else { unreachable!() };
        sample_batch_at(
            b,
            level,
            [&o[0], &o[1], &o[2]],
            &rnd[0],
            [&rnd[1], &rnd[2]],
            TransportMode::Radiance,
            SampleOut { wi: [wx, wy, wz], weight: [r, g, bb], pdf },
        );
        let (mut differ, mut valid) = (0, 0);
        for k in 0..n {
            let wo32 = Vec3::new(o[0][k] as f64, o[1][k] as f64, o[2][k] as f64);
            let want = b.sample_f(
                wo32,
                rnd[0][k] as f64,
                Vec2::new(rnd[1][k] as f64, rnd[2][k] as f64),
                TransportMode::Radiance,
            );
            assert!(out.iter().all(|c| c[k].is_finite()), "{name} {level}: non-finite sample output");
            let got_valid = out[6][k] > 0.0;
            match want {
                Some(w) if got_valid => {
                    valid += 1;
                    let gwi = Vec3::new(out[0][k] as f64, out[1][k] as f64, out[2][k] as f64);
                    assert!((gwi.length() - 1.0).abs() < 1e-4 && gwi.z > 0.0, "{name} {level}: wi {gwi}");
                    let ww = w.weight();
                    let same = (gwi - w.wi).length() < 2e-3
                        && close(out[6][k] as f64, w.pdf, 2e-3, 1e-6)
                        && (0..3).all(|c| close(out[3 + c][k] as f64, ww[c], 2e-3, 1e-5));
                    if !same {
                        differ += 1;
                    }
                }
                None if !got_valid => {}
                _ => differ += 1,
            }
        }
        eprintln!("{name} {level}: {valid} samples, {differ} of {n} differ from f64 (cell boundary)");
        assert!(valid * 2 > n, "{name} {level}: only {valid} of {n} valid samples");
        assert!(differ * 100 <= n, "{name} {level}: {differ} of {n} samples differ from f64");
    }
}

#[test]
fn merl_table_sample_matches_f64_at_every_level() {
    let table = merl_table();
    check_sample("merl", &table_bsdf(&table, false));
    check_sample("merl interpolated", &table_bsdf(&table, true));
}

#[test]
fn cornell_sample_matches_f64_at_every_level() {
    check_sample("cornell", &cornell());
}

//! MERL tables: round trips through the file format, agreement of the lookup with an independent
//! implementation of MERL's reference lookup, interpolation, and bad input.

use brdfkit::bsdf::Bsdf;
use brdfkit::bxdf::{BxDF, Bxdf, TransportMode};
use brdfkit::material::MaterialDesc;
use brdfkit::measured::merl::{self, BINS, Bin, FILE_BYTES, MerlTable, SCALE, TableBxdf};
use brdfkit::measured::tabulate::tabulate_fn;
use brdfkit::measured::{Measured, MeasuredError};
use brdfkit::sampling::{Sampler, sample_uniform_hemisphere};
use brdfkit::{Rgb, Vec3};
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("brdfkit-measured-merl-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const GOLD: &str =
    r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","material":"Au"}}"#;

fn analytic(json: &str) -> Bsdf {
    MaterialDesc::from_json_str(json).unwrap().build().unwrap()
}

/// A table of the gold material, shared by the tests.
fn gold_table() -> &'static Arc<MerlTable> {
    static T: OnceLock<Arc<MerlTable>> = OnceLock::new();
    T.get_or_init(|| {
        let b = analytic(GOLD);
        Arc::new(tabulate_fn(&|wo, wi| b.f(wo, wi, TransportMode::Radiance)).0)
    })
}

// ---------------------------------------------------------------------------------------------
// An independent implementation of MERL's published reference lookup (BRDFRead.cpp): angles to
// vectors, half vector from the raw sum, difference vector by two Rodrigues rotations, then the
// three index functions. Written with plain arrays, separately from `brdfkit::measured::merl`.

type V = [f64; 3];

fn norm(v: V) -> V {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

fn cross(a: V, b: V) -> V {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn rotate(v: V, axis: V, angle: f64) -> V {
    let (c, s) = (angle.cos(), angle.sin());
    let mut o = [v[0] * c, v[1] * c, v[2] * c];
    let t = (axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2]) * (1.0 - c);
    for k in 0..3 {
        o[k] += axis[k] * t;
    }
    let x = cross(axis, v);
    for k in 0..3 {
        o[k] += x[k] * s;
    }
    o
}

/// (theta_half, theta_diff, phi_diff) from the raw direction vectors.
fn ref_coords(inv: V, outv: V) -> (f64, f64, f64) {
    let i = norm(inv);
    let half = norm([(inv[0] + outv[0]) / 2.0, (inv[1] + outv[1]) / 2.0, (inv[2] + outv[2]) / 2.0]);
    let th = half[2].acos();
    let ph = half[1].atan2(half[0]);
    let t = rotate(i, [0.0, 0.0, 1.0], -ph);
    let d = rotate(t, [0.0, 1.0, 0.0], -th);
    (th, d[2].acos(), d[1].atan2(d[0]))
}

fn c_int(x: f64) -> i64 {
    // x86-64's conversion: out-of-range and NaN give i32::MIN.
    if x.is_nan() || !(-2147483648.0..2147483648.0).contains(&x) { i32::MIN as i64 } else { x.trunc() as i64 }
}

fn ref_th_index(th: f64) -> usize {
    if th <= 0.0 {
        return 0;
    }
    let deg = (th / (std::f64::consts::PI / 2.0)) * 90.0;
    let r = c_int((deg * 90.0).sqrt());
    r.clamp(0, 89) as usize
}

fn ref_td_index(td: f64) -> usize {
    c_int(td / (std::f64::consts::PI * 0.5) * 90.0).clamp(0, 89) as usize
}

fn ref_pd_index(pd: f64) -> usize {
    let p = if pd < 0.0 { pd + std::f64::consts::PI } else { pd };
    c_int(p / std::f64::consts::PI * 360.0 / 2.0).clamp(0, 179) as usize
}

fn ref_index_vectors(inv: V, outv: V) -> usize {
    let (th, td, pd) = ref_coords(inv, outv);
    ref_pd_index(pd) + ref_td_index(td) * 180 + ref_th_index(th) * 180 * 90
}

fn angles_to_vector(theta: f64, phi: f64) -> V {
    let s = theta.sin();
    [s * phi.cos(), s * phi.sin(), theta.cos()]
}

/// MERL's `lookup_brdf_val`: the RGB value for the angles, with the table's stored values.
fn ref_lookup(table: &MerlTable, ti: f64, pi: f64, to: f64, po: f64) -> Rgb {
    let idx = ref_index_vectors(angles_to_vector(ti, pi), angles_to_vector(to, po));
    let s = table.stored_values()[idx];
    Rgb::new(s[0] as f64 * SCALE[0], s[1] as f64 * SCALE[1], s[2] as f64 * SCALE[2])
}

fn v3(v: V) -> Vec3 {
    Vec3::new(v[0], v[1], v[2])
}

fn check_pair(inv: V, outv: V, what: &str) {
    let ours = merl::bin_of(v3(inv), v3(outv)).index();
    let theirs = ref_index_vectors(inv, outv);
    assert_eq!(
        ours,
        theirs,
        "{what}: in {inv:?} out {outv:?}: {:?} vs {:?}",
        Bin::from_index(ours),
        Bin::from_index(theirs)
    );
}

#[test]
fn lookup_matches_the_reference_on_random_directions() {
    let mut s = Sampler::new(17, 3);
    for _ in 0..1_000_000 {
        let a = sample_uniform_hemisphere(s.next_2d());
        let b = sample_uniform_hemisphere(s.next_2d());
        check_pair(a.to_array(), b.to_array(), "random vectors");
    }
    // Through MERL's angle interface: random angles, including phi outside [0, 2 pi).
    let t = gold_table();
    for _ in 0..200_000 {
        let ti = s.next_1d() * std::f64::consts::FRAC_PI_2;
        let to = s.next_1d() * std::f64::consts::FRAC_PI_2;
        let pi = (s.next_1d() - 0.5) * 4.0 * std::f64::consts::PI;
        let po = (s.next_1d() - 0.5) * 4.0 * std::f64::consts::PI;
        let (wi, wo) = (angles_to_vector(ti, pi), angles_to_vector(to, po));
        check_pair(wi, wo, "random angles");
        assert_eq!(t.lookup_raw(v3(wi), v3(wo)), ref_lookup(t, ti, pi, to, po));
        assert_eq!(t.lookup_angles(ti, pi, to, po), ref_lookup(t, ti, pi, to, po));
    }
}

#[test]
fn lookup_matches_the_reference_near_theta_h_zero() {
    // wo close to the mirror direction of wi: theta_h from 0 up to a few bins, where the
    // square-root mapping is steepest and phi_h is ill-conditioned.
    let mut s = Sampler::new(23, 1);
    let mut first_bins = [0usize; 4];
    for k in 0..400_000 {
        let ti = s.next_1d() * 1.5;
        let pi = s.next_1d() * 2.0 * std::f64::consts::PI;
        let eps = 10f64.powf(-1.0 - 12.0 * s.next_1d());
        let dt = eps * (s.next_1d() - 0.5);
        let dp = eps * (s.next_1d() - 0.5);
        let (wi, wo) = if k % 2 == 0 {
            (angles_to_vector(ti, pi), angles_to_vector(ti + dt, pi + std::f64::consts::PI + dp))
        } else {
            // Exactly mirrored angles and the normal itself.
            let t2 = if k % 4 == 1 { ti } else { 0.0 };
            (angles_to_vector(t2, pi), angles_to_vector(t2, pi + std::f64::consts::PI))
        };
        check_pair(wi, wo, "theta_h near 0");
        if k % 2 == 0 {
            let want = ref_index_vectors(wi, wo);
            assert_eq!(merl::bin_of_angles(ti, pi, ti + dt, pi + std::f64::consts::PI + dp).index(), want);
        }
        let b = merl::bin_of(v3(wi), v3(wo)).theta_h;
        if b < 4 {
            first_bins[b] += 1;
        }
    }
    assert!(first_bins.iter().all(|&n| n > 100), "bins near theta_h = 0 exercised: {first_bins:?}");
}

#[test]
fn lookup_matches_the_reference_near_phi_d_zero_and_pi() {
    let mut s = Sampler::new(29, 2);
    let mut folded = [0usize; 2];
    for k in 0..400_000 {
        let th = s.next_1d() * 0.7;
        let td = 0.05 + s.next_1d() * 0.8;
        let eps = 10f64.powf(-2.0 - 12.0 * s.next_1d()) * if s.next_1d() < 0.5 { -1.0 } else { 1.0 };
        let pd = if k % 2 == 0 { eps } else { std::f64::consts::PI + eps };
        let phi_h = s.next_1d() * 2.0 * std::f64::consts::PI;
        let (wi, wo) = merl::directions(th, td, pd);
        // Rotate the pair about the normal.
        let (sp, cp) = phi_h.sin_cos();
        let rot = |w: Vec3| [w.x * cp - w.y * sp, w.x * sp + w.y * cp, w.z];
        check_pair(rot(wi), rot(wo), "phi_d near 0 or pi");
        let b = merl::bin_of(v3(rot(wi)), v3(rot(wo))).phi_d;
        if b == 0 {
            folded[0] += 1;
        } else if b == 179 {
            folded[1] += 1;
        }
    }
    // Exactly in the plane of incidence (phi = 0 and pi): the fold's sign decides.
    for ti in 0..90 {
        for to in 0..90 {
            let (a, b) = (ti as f64 * 0.0174, to as f64 * 0.0174);
            for (pi, po) in [(0.0, 0.0), (0.0, std::f64::consts::PI), (std::f64::consts::PI, 0.0), (1.0, 1.0)] {
                check_pair(angles_to_vector(a, pi), angles_to_vector(b, po), "in-plane");
                let want = ref_index_vectors(angles_to_vector(a, pi), angles_to_vector(b, po));
                assert_eq!(merl::bin_of_angles(a, pi, b, po).index(), want, "in-plane angles");
            }
        }
    }
    assert!(folded[0] > 1000 && folded[1] > 1000, "{folded:?}");
}

#[test]
fn analytic_material_round_trips_at_bin_centres() {
    let dir = temp_dir("roundtrip");
    let path = dir.join("gold.binary");
    let table = gold_table();
    table.write(&path).unwrap();
    assert_eq!(std::fs::metadata(&path).unwrap().len(), FILE_BYTES);
    let read = MerlTable::read(&path).unwrap();
    assert_eq!(&read, table.as_ref());
    assert_eq!(read.to_bytes(), std::fs::read(&path).unwrap());
    let bxdf = TableBxdf::new(Arc::new(read), false);
    let gold = analytic(GOLD);
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for i in (0..BINS).step_by(7) {
        let b = Bin::from_index(i);
        let (th, td, pd) = b.centre();
        let (wi, wo) = merl::directions(th, td, pd);
        if !(wi.z > 1e-9 && wo.z > 1e-9) {
            assert_eq!(table.value(b), None, "{b:?} below the horizon is missing");
            continue;
        }
        let want = gold.f(wo, wi, TransportMode::Radiance);
        let got = bxdf.f(wo, wi, TransportMode::Radiance);
        for c in 0..3 {
            let rel = (got[c] - want[c]).abs() / want[c].abs().max(1e-12);
            worst = worst.max(rel);
        }
        compared += 1;
    }
    assert!(compared > 150_000, "{compared}");
    // f32 storage: relative error at most 2^-24 (and the f64 scale).
    assert!(worst < 1.5e-7, "worst relative error {worst:e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn interpolation_agrees_at_centres_and_is_continuous() {
    let t = gold_table().clone();
    let interp = TableBxdf::new(t.clone(), true);
    let exact = TableBxdf::new(t.clone(), false);
    let mut s = Sampler::new(3, 3);
    for _ in 0..20_000 {
        let i = (s.next_u64() % BINS as u64) as usize;
        let b = Bin::from_index(i);
        let (th, td, pd) = b.centre();
        if b.theta_h == 0 || b.theta_h > 60 || b.theta_d > 60 {
            continue;
        }
        let (wi, wo) = merl::directions(th, td, pd);
        let (Some(a), Some(c)) = (t.lookup_interpolated(wi, wo), t.value(b)) else { continue };
        for k in 0..3 {
            assert!((a[k] - c[k]).abs() <= 1e-6 * c[k].abs() + 1e-9, "{b:?}: {a} vs {c}");
        }
    }
    // Continuity: a small move changes the interpolated value a little, the nearest-bin value
    // can jump.
    let mut jumps = 0;
    let mut max_rel: f64 = 0.0;
    for _ in 0..20_000 {
        let wo = sample_uniform_hemisphere(s.next_2d());
        let wi = sample_uniform_hemisphere(s.next_2d());
        if wo.z < 0.3 || wi.z < 0.3 {
            continue;
        }
        let wi2 = (wi + Vec3::new(1e-5, -1e-5, 0.0)).normalize();
        let (a, b) = (interp.f(wo, wi, TransportMode::Radiance), interp.f(wo, wi2, TransportMode::Radiance));
        let rel = (a[0] - b[0]).abs() / a[0].max(1e-6);
        max_rel = max_rel.max(rel);
        let (c, d) = (exact.f(wo, wi, TransportMode::Radiance), exact.f(wo, wi2, TransportMode::Radiance));
        if c != d {
            jumps += 1;
        }
    }
    assert!(max_rel < 0.02, "interpolated value moved by {max_rel} for a 1e-5 step");
    assert!(jumps > 0, "nearest-bin lookup never changed bin");
}

#[test]
fn measured_material_description_loads_tables() {
    let dir = temp_dir("desc");
    gold_table().write(&dir.join("gold.binary")).unwrap();
    std::fs::write(dir.join("m.json"), r#"{"type":"measured","file":"gold.binary"}"#).unwrap();
    let m = brdfkit::material::load_material(dir.join("m.json").to_str().unwrap()).unwrap();
    let bsdf = m.build().unwrap();
    assert_eq!(bsdf.components()[0].bxdf.model_name(), "measured");
    let wo = Vec3::new(0.3, 0.2, 0.9).normalize();
    let wi = Vec3::new(-0.3, -0.1, 0.9).normalize();
    let want = analytic(GOLD).f(wo, wi, TransportMode::Radiance);
    let got = bsdf.f(wo, wi, TransportMode::Radiance);
    assert!((got[0] - want[0]).abs() < 0.1 * want[0], "{got} vs {want}");
    // Clones share the data.
    let clone = bsdf.clone();
    match (&bsdf.components()[0].bxdf, &clone.components()[0].bxdf) {
        (Bxdf::Measured(Measured::Table(a)), Bxdf::Measured(Measured::Table(b))) => {
            assert!(Arc::ptr_eq(a.table(), b.table()))
        }
        _ => panic!("not a table"),
    }
    // Round trip of the description, and its errors.
    let d = MaterialDesc::from_json_str(r#"{"type":"measured","file":"gold.binary","interpolate":true}"#).unwrap();
    assert_eq!(MaterialDesc::from_json_str(&d.to_json()).unwrap(), d);
    let e = MaterialDesc::from_json_str(r#"{"type":"measured","file":"nope.binary"}"#).unwrap().build().unwrap_err();
    assert!(e.to_string().starts_with("file: 'nope.binary': cannot read"), "{e}");
    let e = MaterialDesc::from_json_str(r#"{"type":"measured","file":"x.binary","format":"exr"}"#)
        .unwrap()
        .build()
        .unwrap_err();
    assert!(e.to_string().starts_with("format: unknown format `exr`"), "{e}");
    let e = MaterialDesc::from_json_str(r#"{"type":"measured","file":"x.dat"}"#).unwrap().build().unwrap_err();
    assert!(e.to_string().contains("unknown measured-data format"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

fn header(d: [i32; 3]) -> Vec<u8> {
    d.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn error_for(bytes: &[u8], dir: &std::path::Path, name: &str) -> MeasuredError {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    let e = MerlTable::read(&p).unwrap_err();
    assert_eq!(e.file, p.display().to_string());
    assert!(!e.to_string().contains('\n'));
    e
}

#[test]
fn bad_tables_give_one_clear_error() {
    let dir = temp_dir("bad");
    let good = gold_table().to_bytes();
    let e = error_for(&good[..good.len() - 8], &dir, "truncated.binary");
    assert!(e.problem.starts_with("truncated:"), "{e}");
    let e = error_for(&good[..5], &dir, "short.binary");
    assert!(e.problem.contains("header"), "{e}");
    let e = error_for(&[], &dir, "empty.binary");
    assert!(e.problem.contains("truncated"), "{e}");
    let mut long = good.clone();
    long.extend_from_slice(&[0; 3]);
    let e = error_for(&long, &dir, "long.binary");
    assert!(e.problem.starts_with("oversized:") && e.problem.contains("3 trailing"), "{e}");
    let e = error_for(&header([90, 90, 360]), &dir, "dims.binary");
    assert!(e.problem.contains("90 x 90 x 360"), "{e}");
    let e = error_for(&header([-90, 90, 180]), &dir, "negative.binary");
    assert!(e.problem.contains("dimension 1 is -90"), "{e}");
    let e = error_for(&header([i32::MAX, i32::MAX, i32::MAX]), &dir, "overflow.binary");
    assert!(e.problem.contains("overflow"), "{e}");
    for (k, bad) in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300].into_iter().enumerate() {
        let mut b = good.clone();
        let at = 12 + 8 * (BINS + 1234);
        b[at..at + 8].copy_from_slice(&bad.to_le_bytes());
        let e = error_for(&b, &dir, &format!("value{k}.binary"));
        assert!(e.problem.starts_with("green value #1234"), "{e}");
    }
    let e = MerlTable::read(&dir.join("missing.binary")).unwrap_err();
    assert!(e.problem.starts_with("cannot read"), "{e}");
    let e = MerlTable::read(&dir).unwrap_err();
    assert!(e.problem.contains("folder"), "{e}");
    // Negative values are missing bins, not errors, and evaluate to 0.
    let mut b = good.clone();
    let bin = merl::bin_of(Vec3::new(0.0, 0.6, 0.8), Vec3::new(0.0, -0.6, 0.8));
    for c in 0..3 {
        let at = 12 + 8 * (c * BINS + bin.index());
        b[at..at + 8].copy_from_slice(&(-1.0f64).to_le_bytes());
    }
    let t = MerlTable::from_bytes(&b, "m").unwrap();
    assert_eq!(t.missing_bins(), gold_table().missing_bins() + 1);
    assert!(t.lookup_raw(Vec3::new(0.0, 0.6, 0.8), Vec3::new(0.0, -0.6, 0.8))[0] < 0.0);
    let bx = TableBxdf::new(Arc::new(t), false);
    assert_eq!(bx.f(Vec3::new(0.0, -0.6, 0.8), Vec3::new(0.0, 0.6, 0.8), TransportMode::Radiance), Rgb::ZERO);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn writes_leave_no_partial_file() {
    let dir = temp_dir("atomic");
    let p = dir.join("t.binary");
    gold_table().write(&p).unwrap();
    let names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(names, vec!["t.binary".to_string()], "temporary files left: {names:?}");
    // Writing into a missing folder fails cleanly.
    let e = gold_table().write(&dir.join("no/such/t.binary")).unwrap_err();
    assert!(e.problem.starts_with("cannot write"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn lookup_matches_the_reference_at_bin_boundaries() {
    // Directions placed on theta_h, theta_d and phi_d bin boundaries, offset by 0 to 1e-2 rad:
    // where rounding decides, and where the fast mapping falls back to the reference arithmetic.
    let mut s = Sampler::new(31, 4);
    let pi = std::f64::consts::PI;
    for k in 0..600_000 {
        let eps = if k % 7 == 0 { 0.0 } else { 10f64.powf(-2.0 - 14.0 * s.next_1d()) * (s.next_1d() - 0.5) };
        let u = (1 + (s.next_u64() % 80) as usize) as f64 / 90.0;
        let mut th = u * u * pi / 2.0;
        let mut td = (1 + (s.next_u64() % 70)) as f64 / 90.0 * pi / 2.0;
        let mut pd = (s.next_u64() % 180) as f64 / 180.0 * pi;
        match k % 3 {
            0 => th += eps,
            1 => td += eps,
            _ => pd += eps,
        }
        if k % 5 == 0 {
            th = s.next_1d() * 0.8;
        }
        let (wi, wo) = merl::directions(th.max(0.0), td, pd);
        let (sp, cp) = (s.next_1d() * 2.0 * pi).sin_cos();
        let rot = |w: Vec3| [w.x * cp - w.y * sp, w.x * sp + w.y * cp, w.z];
        check_pair(rot(wi), rot(wo), "bin boundary");
        // Through the angle interface.
        let ang = |v: V| (v[2].clamp(-1.0, 1.0).acos(), v[1].atan2(v[0]));
        let ((ti, pi), (to, po)) = (ang(rot(wi)), ang(rot(wo)));
        let want = ref_index_vectors(angles_to_vector(ti, pi), angles_to_vector(to, po));
        assert_eq!(merl::bin_of_angles(ti, pi, to, po).index(), want, "bin boundary, angles");
    }
}

#[test]
fn batch_lookups_equal_single_lookups() {
    let t = gold_table();
    let mut s = Sampler::new(41, 1);
    let angles: Vec<[f64; 4]> = (0..10_000)
        .map(|_| [s.next_1d().acos(), s.next_1d() * 7.0, s.next_1d().acos(), s.next_1d() * 7.0 - 3.0])
        .collect();
    let mut out = vec![Rgb::ZERO; angles.len()];
    t.lookup_angles_batch(&angles, &mut out);
    let wi: Vec<Vec3> = angles.iter().map(|a| merl::reference_direction(a[0], a[1])).collect();
    let wo: Vec<Vec3> = angles.iter().map(|a| merl::reference_direction(a[2], a[3])).collect();
    let mut out2 = vec![Rgb::ZERO; angles.len()];
    t.lookup_raw_batch(&wi, &wo, &mut out2);
    for (k, a) in angles.iter().enumerate() {
        let want = ref_lookup(t, a[0], a[1], a[2], a[3]);
        assert_eq!(out[k], want);
        assert_eq!(out2[k], want);
    }
}

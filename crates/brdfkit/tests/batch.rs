//! The batch path agrees with the f64 models at every SIMD level this CPU has, for every model
//! of the gallery and for edge configurations: f and pdf to 1e-4 relative (lengths that are not
//! multiples of the lane count, grazing and below-horizon directions included), and sample_f
//! draws the same directions and weights from the same random numbers.

use brdfkit::Bsdf;
use brdfkit::batch::{
    SampleOut, f_batch_at, f_rows_at, f_rows_streamed_at, pdf_batch_at, pdf_rows_at, sample_batch_at,
};
use brdfkit::bsdf::Component;
use brdfkit::catalog::GALLERY;
use brdfkit::lanes::{Kernel, LaneKernel, Level, Real, V3, dispatch};
use brdfkit::material::MaterialDesc;
use brdfkit::sampling::{Sampler, sample_uniform_sphere};
use brdfkit::{TransportMode, Vec2, Vec3};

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
    v.push((Vec3::Z, -Vec3::Z));
    v
}

/// The materials: the gallery, and configurations that stress the lane code.
fn materials() -> Vec<(String, Bsdf)> {
    let extra = [
        r#"{"type":"microfacet","reflectance":[0.9,0.8,0.7],"distribution":{"type":"ggx","alpha_x":0.05,"alpha_y":0.6},"fresnel":{"type":"conductor","eta":[2.5,1.0,0.2],"k":[3.4,0.5,4.0]},"masking":"smith-correlated"}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.2},"fresnel":{"type":"conductor","eta":[10.0,1.0,0.2],"k":[0.5,0.5,4.0]}}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":0.02},"fresnel":{"type":"schlick","r0":[0.04,0.5,0.9]}}"#,
        r#"{"type":"microfacet","distribution":{"type":"beckmann","alpha_x":0.1,"alpha_y":0.5},"fresnel":{"type":"dielectric","eta":1.5}}"#,
        r#"{"type":"microfacet","distribution":{"type":"ggx","alpha":1.5},"fresnel":{"type":"none"}}"#,
        r#"{"type":"rough-dielectric","eta":0.8,"distribution":{"type":"beckmann","alpha":0.4},"masking":"smith-correlated"}"#,
        r#"{"type":"oren-nayar","reflectance":[0.9,0.5,0.1],"sigma":60}"#,
        // Mixes of three components: coloured weights, transmission, a delta lobe, a component
        // of weight zero (evaluated, never sampled).
        r#"{"type":"mix","components":[{"weight":[0.2,0.3,0.1],"bsdf":{"type":"lambertian","reflectance":[0.1,0.3,0.6]}},{"weight":0.3,"bsdf":{"type":"microfacet","distribution":{"type":"beckmann","alpha":0.2},"fresnel":{"type":"conductor","material":"Cu"}}},{"weight":0.4,"bsdf":{"type":"rough-dielectric","eta":1.5,"distribution":{"type":"ggx","alpha":0.3}}}]}"#,
        r#"{"type":"mix","components":[{"weight":0.0,"bsdf":{"type":"oren-nayar","reflectance":0.5,"sigma":30}},{"weight":0.6,"bsdf":{"type":"dielectric","eta":1.5}},{"weight":0.5,"bsdf":{"type":"ward","diffuse":0.1,"specular":0.2,"alpha_x":0.05,"alpha_y":0.3}}]}"#,
    ];
    GALLERY
        .iter()
        .map(|(n, j)| (n.to_string(), *j))
        .chain(extra.iter().map(|j| (j.to_string(), *j)))
        .map(|(n, j)| (n, MaterialDesc::from_json_str(j).unwrap().build().unwrap()))
        .collect()
}

fn simd_levels() -> Vec<Level> {
    let levels: Vec<Level> = Level::available_levels().into_iter().filter(|l| *l != Level::Scalar).collect();
    let missing: Vec<&str> = Level::ALL.iter().filter(|l| !l.available()).map(|l| l.name()).collect();
    eprintln!("batch: SIMD levels tested {levels:?}; not on this CPU (not tested): {missing:?}");
    assert!(!levels.is_empty(), "no SIMD level on this CPU: nothing vectorised was tested");
    levels
}

/// |got - want| within f32 precision of the inputs' conditioning: 1e-4 relative, with an
/// absolute floor at 1e-5 of the largest value of the batch (where values cancel or vanish).
fn close(got: f32, want: f64, scale: f64) -> bool {
    got.is_finite() && (got as f64 - want).abs() <= 1e-4 * want.abs() + 1e-5 * scale + 1e-12
}

#[test]
fn rows_equal_the_structure_of_arrays_path_and_are_normalised_and_checked() {
    let p = pairs(1021);
    let n = p.len();
    // Rows of three, the even ones scaled away from unit length (normalised on the way in).
    let rows = |w: fn(&(Vec3, Vec3)) -> Vec3| -> (Vec<f32>, Vec<f32>) {
        let unit: Vec<f32> = p.iter().flat_map(|x| w(x).to_array().map(|v| v as f32)).collect();
        let scaled = unit
            .chunks(3)
            .enumerate()
            .flat_map(|(k, r)| r.iter().map(move |v| if k % 2 == 0 { v * 3.5 } else { *v }))
            .collect();
        (unit, scaled)
    };
    let ((wo, wo_scaled), (wi, wi_scaled)) = (rows(|x| x.0), rows(|x| x.1));
    let soa = |r: &[f32], j: usize| -> Vec<f32> { r.chunks(3).map(|c| c[j]).collect() };
    let (ox, oy, oz) = (soa(&wo, 0), soa(&wo, 1), soa(&wo, 2));
    let (ix, iy, iz) = (soa(&wi, 0), soa(&wi, 1), soa(&wi, 2));
    // The scalar level too (its row loop reads each row as three numbers).
    let mut levels = simd_levels();
    levels.push(Level::Scalar);
    for (name, b) in materials() {
        for &level in &levels {
            let (mut r, mut g, mut bb) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
            f_batch_at(&b, level, [&ox, &oy, &oz], [&ix, &iy, &iz], TransportMode::Radiance, [&mut r, &mut g, &mut bb]);
            let mut pdf = vec![0f32; n];
            pdf_batch_at(&b, level, [&ox, &oy, &oz], [&ix, &iy, &iz], &mut pdf);
            // Unit rows: exactly the structure-of-arrays results.
            let mut out = vec![0f32; 3 * n];
            assert!(f_rows_at(&b, level, &wo, &wi, TransportMode::Radiance, &mut out));
            let mut pdf_rows = vec![0f32; n];
            assert!(pdf_rows_at(&b, level, &wo, &wi, &mut pdf_rows));
            for k in 0..n {
                assert_eq!(&out[3 * k..3 * k + 3], &[r[k], g[k], bb[k]], "{name} {level} f row {k}");
                assert_eq!(pdf_rows[k].to_bits(), pdf[k].to_bits(), "{name} {level} pdf row {k}");
            }
            // One row off unit length (normalised alone): every other row exactly as before.
            let mut w = wi.clone();
            w[3 * (n / 2)..3 * (n / 2) + 3].iter_mut().for_each(|v| *v *= 2.0);
            let mut one_off = vec![0f32; 3 * n];
            assert!(f_rows_at(&b, level, &wo, &w, TransportMode::Radiance, &mut one_off));
            let mut pdf_off = vec![0f32; n];
            assert!(pdf_rows_at(&b, level, &wo, &w, &mut pdf_off));
            for k in (0..n).filter(|&k| k != n / 2) {
                assert_eq!(&one_off[3 * k..3 * k + 3], &out[3 * k..3 * k + 3], "{name} {level} f row {k}, one row off");
                assert_eq!(pdf_off[k].to_bits(), pdf_rows[k].to_bits(), "{name} {level} pdf row {k}, one row off");
            }
            // Streamed stores give the same rows, at every alignment of a float within 32 bytes
            // (aligned ones stream, others take plain stores).
            let mut streamed = vec![0f32; 3 * n + 16];
            let base = (32 - streamed.as_ptr() as usize % 32) % 32 / 4;
            for at in base..base + 8 {
                streamed.fill(-1.0);
                let dst = &mut streamed[at..at + 3 * n];
                assert!(f_rows_streamed_at(&b, level, &wo, &wi, TransportMode::Radiance, dst));
                assert_eq!(dst, &out[..], "{name} {level} streamed at {at}");
            }
            // Scaled rows: the same values to f32 rounding of the normalisation.
            assert!(f_rows_at(&b, level, &wo_scaled, &wi_scaled, TransportMode::Radiance, &mut out));
            assert!(pdf_rows_at(&b, level, &wo_scaled, &wi_scaled, &mut pdf_rows));
            let fscale = r.iter().chain(&g).chain(&bb).fold(0f32, |m, v| m.max(v.abs())) as f64;
            let pscale = pdf.iter().fold(0f32, |m, v| m.max(v.abs())) as f64;
            for k in 0..n {
                for (c, want) in [r[k], g[k], bb[k]].into_iter().enumerate() {
                    // The scaled direction's normalisation differs from the unit one by an ulp,
                    // which grazing and peaked configurations amplify: 1e-3 here, 1e-4 above.
                    let got = out[3 * k + c] as f64;
                    assert!(
                        (got - want as f64).abs() <= 1e-3 * (want as f64).abs() + 1e-4 * fscale,
                        "{name} {level} scaled f row {k} channel {c}: {got} vs {want}"
                    );
                }
                let got = pdf_rows[k] as f64;
                assert!(
                    (got - pdf[k] as f64).abs() <= 1e-3 * (pdf[k] as f64).abs() + 1e-4 * pscale,
                    "{name} {level} scaled pdf row {k}: {got} vs {}",
                    pdf[k]
                );
            }
            // A zero or non-finite row anywhere, the tail included, is refused.
            for (k, bad) in [(0, 0.0), (n / 2, f32::NAN), (n - 1, f32::INFINITY)] {
                let mut w = wi.clone();
                w[3 * k..3 * k + 3].fill(bad);
                assert!(!f_rows_at(&b, level, &wo, &w, TransportMode::Radiance, &mut out), "{name} {level} row {k}");
                assert!(!pdf_rows_at(&b, level, &w, &wi, &mut pdf_rows), "{name} {level} row {k}");
            }
        }
    }
}

/// A mix runs block by block and component by component (`batch::mix`); its f and pdf are the
/// same f32 numbers as the sums, in component order, of each component's own batch values (f
/// tinted by the weight, the density times the selection probability), at every SIMD level.
/// `Bsdf::eval_density`, which the renderer's light samples and a mixture's samples use, gives the
/// numbers of `eval` and `density`, bit for bit, for every material at every level (f64
/// included) and in both transport modes.
/// Every group's f and density as f64 lane values, from `Bsdf::eval_density` (`TOGETHER`) or
/// from `Bsdf::eval` and `Bsdf::density`. Each way is a function of its own at the level
/// (`Real::enter`): inlining both ways, both modes and the comparison into one kernel made a
/// function of megabytes a level, which took most of this file's build time.
struct Values<'a, const TOGETHER: bool> {
    b: &'a Bsdf,
    wo: [&'a [f32]; 3],
    wi: [&'a [f32]; 3],
    mode: TransportMode,
}

impl<T: Real, const TOGETHER: bool> LaneKernel<T> for Values<'_, TOGETHER> {
    type Output = Vec<[f64; 4]>;
    fn run(self) -> Vec<[f64; 4]> {
        let n = self.wo[0].len() / T::LANES * T::LANES;
        let load = |s: [&[f32]; 3], k: usize| V3::new(T::load(&s[0][k..]), T::load(&s[1][k..]), T::load(&s[2][k..]));
        let mut out = Vec::with_capacity(n);
        for k in (0..n).step_by(T::LANES) {
            let (wo, wi) = (load(self.wo, k), load(self.wi, k));
            let (f, p) = if TOGETHER {
                self.b.eval_density(wo, wi, self.mode)
            } else {
                (self.b.eval(wo, wi, self.mode), self.b.density(wo, wi))
            };
            out.extend((0..T::LANES).map(|i| [f.0[0].lane(i), f.0[1].lane(i), f.0[2].lane(i), p.lane(i)]));
        }
        out
    }
}

#[test]
fn eval_density_equals_eval_and_density_bit_for_bit() {
    struct Both<'a> {
        b: &'a Bsdf,
        name: &'a str,
        wo: [&'a [f32]; 3],
        wi: [&'a [f32]; 3],
    }
    impl Kernel for Both<'_> {
        type Output = usize;
        fn run<T: Real>(self) -> usize {
            let mut compared = usize::MAX;
            for mode in [TransportMode::Radiance, TransportMode::Importance] {
                let (b, wo, wi) = (self.b, self.wo, self.wi);
                let together = T::enter(Values::<true> { b, wo, wi, mode });
                let apart = T::enter(Values::<false> { b, wo, wi, mode });
                assert_eq!(together.len(), apart.len());
                for (k, (x, y)) in together.iter().zip(&apart).enumerate() {
                    for (j, what) in ["f red", "f green", "f blue", "pdf"].iter().enumerate() {
                        let (a, b) = (x[j], y[j]);
                        assert_eq!(a.to_bits(), b.to_bits(), "{} {mode:?}: {what} {a} != {b}, pair {k}", self.name);
                    }
                }
                compared = compared.min(together.len());
            }
            compared
        }
    }
    let p = pairs(1021);
    let col = |w: fn(&(Vec3, Vec3)) -> Vec3, j: usize| -> Vec<f32> { p.iter().map(|x| w(x)[j] as f32).collect() };
    let (ox, oy, oz) = (col(|x| x.0, 0), col(|x| x.0, 1), col(|x| x.0, 2));
    let (ix, iy, iz) = (col(|x| x.1, 0), col(|x| x.1, 1), col(|x| x.1, 2));
    let mut levels = simd_levels();
    levels.push(Level::Scalar);
    for (name, b) in materials() {
        for &level in &levels {
            let k = Both { b: &b, name: &name, wo: [&ox, &oy, &oz], wi: [&ix, &iy, &iz] };
            let compared = dispatch(level, k);
            assert!(compared >= 1000, "{name} {level}: {compared} pairs compared");
        }
    }
}

#[test]
fn mix_batch_equals_the_sum_of_its_components_bit_for_bit() {
    let p = pairs(1021);
    let n = p.len();
    let col = |w: fn(&(Vec3, Vec3)) -> Vec3, j: usize| -> Vec<f32> { p.iter().map(|x| w(x)[j] as f32).collect() };
    let (ox, oy, oz) = (col(|x| x.0, 0), col(|x| x.0, 1), col(|x| x.0, 2));
    let (ix, iy, iz) = (col(|x| x.1, 0), col(|x| x.1, 1), col(|x| x.1, 2));
    let (wo, wi) = ([&ox[..], &oy, &oz], [&ix[..], &iy, &iz]);
    let mut mixes = 0;
    for (name, b) in materials() {
        if b.components().len() < 2 {
            continue;
        }
        mixes += 1;
        for level in simd_levels() {
            let mut f = [vec![0f32; n], vec![0f32; n], vec![0f32; n]];
            let [r, g, bb] = &mut f;
            f_batch_at(&b, level, wo, wi, TransportMode::Radiance, [r, g, bb]);
            let mut pdf = vec![0f32; n];
            pdf_batch_at(&b, level, wo, wi, &mut pdf);
            let mut f_sum = [vec![0f32; n], vec![0f32; n], vec![0f32; n]];
            let mut pdf_sum = vec![0f32; n];
            for (c, &s) in b.components().iter().zip(b.selection_probabilities()) {
                let one = Bsdf::new(vec![Component { weight: c.weight, bxdf: c.bxdf.clone() }]);
                let mut fc = [vec![0f32; n], vec![0f32; n], vec![0f32; n]];
                let [r, g, bb] = &mut fc;
                f_batch_at(&one, level, wo, wi, TransportMode::Radiance, [r, g, bb]);
                for ch in 0..3 {
                    for k in 0..n {
                        f_sum[ch][k] += fc[ch][k];
                    }
                }
                if s > 0.0 {
                    let mut pc = vec![0f32; n];
                    pdf_batch_at(&one, level, wo, wi, &mut pc);
                    for k in 0..n {
                        pdf_sum[k] += pc[k] * s as f32;
                    }
                }
            }
            for k in 0..n {
                for ch in 0..3 {
                    assert_eq!(f[ch][k].to_bits(), f_sum[ch][k].to_bits(), "{name} {level} f pair {k} channel {ch}");
                }
                assert_eq!(pdf[k].to_bits(), pdf_sum[k].to_bits(), "{name} {level} pdf pair {k}");
            }
        }
    }
    assert!(mixes >= 4, "only {mixes} mixes were tested");
}

#[test]
fn f_and_pdf_match_f64_at_every_level() {
    let p = pairs(1021);
    let n = p.len();
    let col = |f: fn(&(Vec3, Vec3)) -> f64| -> Vec<f32> { p.iter().map(|x| f(x) as f32).collect() };
    let (ox, oy, oz) = (col(|x| x.0.x), col(|x| x.0.y), col(|x| x.0.z));
    let (ix, iy, iz) = (col(|x| x.1.x), col(|x| x.1.y), col(|x| x.1.z));
    // The f32 inputs, evaluated in f64.
    let wo32: Vec<Vec3> = (0..n).map(|k| Vec3::new(ox[k] as f64, oy[k] as f64, oz[k] as f64)).collect();
    let wi32: Vec<Vec3> = (0..n).map(|k| Vec3::new(ix[k] as f64, iy[k] as f64, iz[k] as f64)).collect();
    let levels = simd_levels();
    for (name, b) in materials() {
        let want_f: Vec<[f64; 3]> = (0..n).map(|k| b.f(wo32[k], wi32[k], TransportMode::Radiance).0).collect();
        let want_p: Vec<f64> = (0..n).map(|k| b.pdf(wo32[k], wi32[k])).collect();
        let fscale = want_f.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let pscale = want_p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for &level in &levels {
            // Unaligned, odd-length outputs exercise the tails of the lane loops.
            let (mut r, mut g, mut bb) = (vec![0f32; n + 1], vec![0f32; n + 1], vec![0f32; n + 1]);
            f_batch_at(
                &b,
                level,
                [&ox, &oy, &oz],
                [&ix, &iy, &iz],
                TransportMode::Radiance,
                [&mut r[1..], &mut g[1..], &mut bb[1..]],
            );
            let mut pdf = vec![0f32; n + 1];
            pdf_batch_at(&b, level, [&ox, &oy, &oz], [&ix, &iy, &iz], &mut pdf[1..]);
            for k in 0..n {
                let got = [r[k + 1], g[k + 1], bb[k + 1]];
                for c in 0..3 {
                    assert!(
                        close(got[c], want_f[k][c], fscale),
                        "{name} {level} f at wo {} wi {} channel {c}: {} vs {}",
                        wo32[k],
                        wi32[k],
                        got[c],
                        want_f[k][c]
                    );
                }
                assert!(
                    close(pdf[k + 1], want_p[k], pscale),
                    "{name} {level} pdf at wo {} wi {}: {} vs {}",
                    wo32[k],
                    wi32[k],
                    pdf[k + 1],
                    want_p[k]
                );
            }
        }
    }
}

#[test]
fn sample_matches_f64_at_every_level() {
    let n = 2003;
    let mut s = Sampler::new(9, 1);
    let wo: Vec<Vec3> = (0..n)
        .map(|k| {
            let w = sample_uniform_sphere(s.next_2d());
            if k % 5 == 0 { w } else { Vec3::new(w.x, w.y, w.z.abs()) }
        })
        .collect();
    let rnd: Vec<[f32; 3]> = (0..n).map(|_| [s.next_1d() as f32, s.next_1d() as f32, s.next_1d() as f32]).collect();
    let (ox, oy, oz): (Vec<f32>, Vec<f32>, Vec<f32>) = (
        wo.iter().map(|w| w.x as f32).collect(),
        wo.iter().map(|w| w.y as f32).collect(),
        wo.iter().map(|w| w.z as f32).collect(),
    );
    let uc: Vec<f32> = rnd.iter().map(|r| r[0]).collect();
    let (u0, u1): (Vec<f32>, Vec<f32>) = (rnd.iter().map(|r| r[1]).collect(), rnd.iter().map(|r| r[2]).collect());
    let levels = simd_levels();
    for (name, b) in materials() {
        for &level in &levels {
            let mut o: Vec<Vec<f32>> = (0..7).map(|_| vec![0f32; n]).collect();
            let [wx, wy, wz, r, g, bb, pdf] = &mut o[..] else { unreachable!() };
            sample_batch_at(
                &b,
                level,
                [&ox, &oy, &oz],
                &uc,
                [&u0, &u1],
                TransportMode::Radiance,
                SampleOut { wi: [wx, wy, wz], weight: [r, g, bb], pdf },
            );
            let mut mismatched = 0;
            for k in 0..n {
                let wo32 = Vec3::new(ox[k] as f64, oy[k] as f64, oz[k] as f64);
                let want =
                    b.sample_f(wo32, uc[k] as f64, Vec2::new(u0[k] as f64, u1[k] as f64), TransportMode::Radiance);
                let got_valid = o[6][k] > 0.0;
                for v in o.iter().map(|c| c[k]) {
                    assert!(v.is_finite(), "{name} {level}: non-finite sample output");
                }
                match want {
                    Some(w) if got_valid => {
                        let gwi = Vec3::new(o[0][k] as f64, o[1][k] as f64, o[2][k] as f64);
                        let ww = w.weight();
                        let same_dir = (gwi - w.wi).length() < 2e-3;
                        let same_weight =
                            (0..3).all(|c| (o[3 + c][k] as f64 - ww[c]).abs() <= 2e-3 * ww[c].abs() + 1e-5);
                        if !(same_dir && same_weight) {
                            mismatched += 1;
                        }
                    }
                    None if !got_valid => {}
                    // A sample on the boundary of a lobe choice or of the hemisphere may go
                    // either way in f32.
                    _ => mismatched += 1,
                }
            }
            assert!(mismatched * 200 <= n, "{name} {level}: {mismatched} of {n} samples differ from f64");
        }
    }
}

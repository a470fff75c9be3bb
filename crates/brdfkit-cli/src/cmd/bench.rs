//! `brdfkit bench MATERIAL [--n N] [--op f|pdf|sample]`: throughput of the batch path on all
//! cores, at the active SIMD level.

use crate::common;
use anyhow::Result;
use brdfkit::TransportMode;
use brdfkit::batch::{
    STREAM_MIN_BYTES, SampleOut, f_rows_at, f_rows_streamed_at, pdf_batch, pdf_rows_at, sample_batch,
};
use brdfkit::lanes::Level;
use brdfkit::sampling::{Sampler, sample_uniform_hemisphere};
use rayon::prelude::*;
use std::io::Write;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file or inline JSON
    material: String,
    /// Number of (wo, wi) pairs, uniform on the upper hemisphere
    #[arg(long, visible_alias = "pairs", default_value_t = 10_000_000, value_parser = crate::args::whole(1, 500_000_000), allow_negative_numbers = true)]
    n: usize,
    /// Timed repetitions (the median is reported)
    #[arg(long, default_value_t = 7, value_parser = crate::args::whole(1, 1000), allow_negative_numbers = true)]
    reps: usize,
    /// The operation: f (evaluate), pdf (density) or sample (one sample of wi per wo, from
    /// pre-generated random numbers, storing wi, the weight and the pdf)
    #[arg(long, default_value = "f", value_parser = ["f", "pdf", "sample"])]
    op: String,
    /// How directions and results are held: soa (three arrays, `f_batch`) or rows (rows of
    /// three, as numpy's (N, 3) arrays: `f_rows_at` / `pdf_rows_at`, the path of the Python
    /// module's eval and pdf; f and pdf only)
    #[arg(long, default_value = "soa", value_parser = ["soa", "rows"])]
    layout: String,
    /// One JSON object on stdout instead of `key: value` lines
    #[arg(long)]
    json: bool,
    /// Nothing on stderr but errors (bench prints no progress)
    #[arg(long, short)]
    quiet: bool,
}

/// Pairs handed to one task.
const CHUNK: usize = 1 << 16;

pub fn run(a: Args) -> Result<()> {
    let (_, bsdf) = common::material(&a.material)?;
    let n = a.n;
    if a.layout == "rows" && a.op == "sample" {
        anyhow::bail!("--layout rows is for --op f and --op pdf (sampling takes three arrays)");
    }
    // Directions, structure of arrays, generated outside the timed region.
    let mut dirs: Vec<Vec<f32>> = (0..6).map(|_| vec![0f32; n]).collect();
    {
        let [ox, oy, oz, ix, iy, iz] = &mut dirs[..] else { unreachable!() };
        ox.par_chunks_mut(CHUNK)
            .zip(oy.par_chunks_mut(CHUNK))
            .zip(oz.par_chunks_mut(CHUNK))
            .zip(ix.par_chunks_mut(CHUNK))
            .zip(iy.par_chunks_mut(CHUNK))
            .zip(iz.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, (((((ox, oy), oz), ix), iy), iz))| {
                let mut s = Sampler::new(7, c as u64);
                for k in 0..ox.len() {
                    let o = sample_uniform_hemisphere(s.next_2d());
                    let i = sample_uniform_hemisphere(s.next_2d());
                    (ox[k], oy[k], oz[k]) = (o.x as f32, o.y as f32, o.z as f32);
                    (ix[k], iy[k], iz[k]) = (i.x as f32, i.y as f32, i.z as f32);
                }
            });
    }
    // Outputs: f (3), pdf (1), or wi, weight and pdf (7). For sampling, the inputs' wi arrays
    // hold the random numbers uc, u1, u2 (uniform in [0, 1)).
    let n_out = match a.op.as_str() {
        "f" => 3,
        "pdf" => 1,
        _ => 7,
    };
    if a.op == "sample" {
        let [_, _, _, uc, u1, u2] = &mut dirs[..] else { unreachable!() };
        uc.par_chunks_mut(CHUNK).zip(u1.par_chunks_mut(CHUNK)).zip(u2.par_chunks_mut(CHUNK)).enumerate().for_each(
            |(c, ((uc, u1), u2))| {
                let mut s = Sampler::new(11, c as u64);
                for k in 0..uc.len() {
                    (uc[k], u1[k], u2[k]) = (s.next_1d() as f32, s.next_1d() as f32, s.next_1d() as f32);
                }
            },
        );
    }
    if a.layout == "rows" {
        return run_rows(&a, &bsdf, dirs);
    }
    let mut outs: Vec<Vec<f32>> = (0..n_out).map(|_| vec![0f32; n]).collect();
    let op = a.op.as_str();
    let pass = |outs: &mut Vec<Vec<f32>>| {
        let mut cols: Vec<std::slice::ChunksMut<f32>> = outs.iter_mut().map(|v| v.chunks_mut(CHUNK)).collect();
        let mut tasks: Vec<Vec<&mut [f32]>> = Vec::new();
        loop {
            let t: Vec<&mut [f32]> = cols.iter_mut().filter_map(|c| c.next()).collect();
            if t.len() < n_out {
                break;
            }
            tasks.push(t);
        }
        tasks.into_par_iter().enumerate().for_each(|(c, mut t)| {
            let lo = c * CHUNK;
            let hi = lo + t[0].len();
            let wo = [&dirs[0][lo..hi], &dirs[1][lo..hi], &dirs[2][lo..hi]];
            let wi = [&dirs[3][lo..hi], &dirs[4][lo..hi], &dirs[5][lo..hi]];
            match op {
                "f" => {
                    let [r, g, b] = &mut t[..] else { unreachable!() };
                    bsdf.f_batch(wo, wi, TransportMode::Radiance, [r, g, b]);
                }
                "pdf" => pdf_batch(&bsdf, wo, wi, t[0]),
                _ => {
                    let [x, y, z, r, g, b, p] = &mut t[..] else { unreachable!() };
                    let out = SampleOut { wi: [x, y, z], weight: [r, g, b], pdf: p };
                    sample_batch(&bsdf, wo, wi[0], [wi[1], wi[2]], TransportMode::Radiance, out);
                }
            }
        });
    };
    let rates = timed(&a, || pass(&mut outs));
    report(&a, &bsdf, n, rates, &outs.iter().map(|v| &v[..]).collect::<Vec<_>>())
}

/// The timed passes of `--layout rows`: the directions as rows of three, the results as rows
/// (f) or one value a pair (pdf).
fn run_rows(a: &Args, bsdf: &brdfkit::Bsdf, dirs: Vec<Vec<f32>>) -> Result<()> {
    let n = a.n;
    // Rows start on a 64-byte boundary, as numpy's large arrays and the Python module's result
    // arrays do (a vector's loads and non-temporal stores then do not straddle cache lines).
    let aligned = |len: usize| {
        let v = vec![0f32; len + 16];
        let at = (64 - v.as_ptr() as usize % 64) % 64 / 4;
        (v, at)
    };
    let interleave = |k: usize| {
        let (mut v, at) = aligned(3 * n);
        for (j, x) in v[at..at + 3 * n].iter_mut().enumerate() {
            *x = dirs[3 * k + j % 3][j / 3];
        }
        (v, at)
    };
    let ((wo, o_at), (wi, i_at)) = (interleave(0), interleave(1));
    let (wo, wi) = (&wo[o_at..o_at + 3 * n], &wi[i_at..i_at + 3 * n]);
    drop(dirs);
    let per = if a.op == "f" { 3 } else { 1 };
    let (mut out, at) = aligned(per * n);
    let level = Level::active();
    // Large results are written with non-temporal stores, the choice the Python module's eval
    // makes.
    let rows_at = if 4 * per * n >= STREAM_MIN_BYTES { f_rows_streamed_at } else { f_rows_at };
    let pass = |out: &mut [f32]| {
        out.par_chunks_mut(per * CHUNK).enumerate().for_each(|(c, o)| {
            let (lo, m) = (c * CHUNK, o.len() / per);
            let (wo, wi) = (&wo[3 * lo..3 * (lo + m)], &wi[3 * lo..3 * (lo + m)]);
            let ok = if per == 3 {
                rows_at(bsdf, level, wo, wi, TransportMode::Radiance, o)
            } else {
                pdf_rows_at(bsdf, level, wo, wi, o)
            };
            debug_assert!(ok, "unit directions are accepted");
        });
    };
    let out = &mut out[at..at + per * n];
    let rates = timed(a, || pass(out));
    report(a, bsdf, n, rates, &[out])
}

/// One untimed pass, then the rates (pairs a second) of `a.reps` timed ones.
fn timed(a: &Args, mut pass: impl FnMut()) -> Vec<f64> {
    if !a.quiet {
        eprintln!(
            "note: {} pairs, {} timed repetitions after a warm-up, {} at {} on {} threads, {} layout",
            a.n,
            a.reps,
            a.op,
            Level::active(),
            rayon::current_num_threads(),
            a.layout
        );
    }
    pass(); // warm-up
    (0..a.reps)
        .map(|_| {
            let t = Instant::now();
            pass();
            a.n as f64 / t.elapsed().as_secs_f64()
        })
        .collect()
}

/// Print the median and best rates and the checksum of the results.
fn report(a: &Args, bsdf: &brdfkit::Bsdf, n: usize, mut rates: Vec<f64>, outs: &[&[f32]]) -> Result<()> {
    let op = a.op.as_str();
    rates.sort_by(|x, y| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal));
    let median = rates[rates.len() / 2];
    let best = rates[rates.len() - 1];
    let checksum: f64 = outs.iter().map(|v| v.iter().map(|&x| x as f64).sum::<f64>()).sum();
    let mut out = common::stdout();
    if a.json {
        let v = serde_json::json!({
            "evals_per_second": median,
            "op": op,
            "simd": Level::active().to_string(),
            "best_evals_per_second": best,
            "pairs": n,
            "repetitions": a.reps,
            "threads": rayon::current_num_threads(),
            "path": brdfkit::batch::path_name(bsdf),
            "layout": a.layout,
            "checksum": checksum,
        });
        writeln!(out, "{v}")?;
        return common::flush(out);
    }
    writeln!(out, "evals_per_second: {median:.4e}")?;
    writeln!(out, "op: {op}")?;
    writeln!(out, "simd: {}", Level::active())?;
    writeln!(out, "best_evals_per_second: {best:.4e}")?;
    writeln!(out, "pairs: {n}")?;
    writeln!(out, "repetitions: {}", a.reps)?;
    writeln!(out, "threads: {}", rayon::current_num_threads())?;
    writeln!(out, "path: {}", brdfkit::batch::path_name(bsdf))?;
    writeln!(out, "layout: {}", a.layout)?;
    writeln!(out, "checksum: {checksum:.6e}")?;
    common::flush(out)
}
